//! Reading a run CSV (`rspm simulate`'s, [`rsp_experiment::results::CSV_HEADER`]) into a
//! [`Recorder`], one line at a time.

use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use rsp_runtime::Vec3;
use rsp_sim::Sample;

use super::{Recorder, ReplayError};
use rsp_experiment::results::CSV_HEADER;

/// The longest line read [bytes]; a row of 19 numbers has at most about 480.
const MAX_LINE: usize = 4096;

/// Feeds every row of the run CSV at `path` to `recorder`. An error names the file, the
/// line and, where one column is at fault, its number and name.
pub fn read_csv(path: &Path, recorder: &mut Recorder) -> Result<(), ReplayError> {
    let file = path.display().to_string();
    let io = |source| ReplayError::Io {
        file: file.clone(),
        source,
    };
    let mut reader = BufReader::new(std::fs::File::open(path).map_err(io)?);
    let names: Vec<&str> = CSV_HEADER.split(',').collect();
    let mut buf = Vec::new();
    let mut line = 0;
    loop {
        buf.clear();
        let n = (&mut reader)
            .take(MAX_LINE as u64 + 1)
            .read_until(b'\n', &mut buf)
            .map_err(io)?;
        if n == 0 {
            break;
        }
        line += 1;
        let error = |column: Option<usize>, message: String| ReplayError::Csv {
            file: file.clone(),
            line,
            column: column.map(|c| (c + 1, names.get(c).unwrap_or(&"?").to_string())),
            message,
        };
        if buf.last() != Some(&b'\n') && buf.len() > MAX_LINE {
            return Err(error(
                None,
                format!("longer than {MAX_LINE} bytes: not a run CSV"),
            ));
        }
        let text =
            std::str::from_utf8(&buf).map_err(|e| error(None, format!("not UTF-8 text ({e})")))?;
        let text = text.trim_end_matches('\n').trim_end_matches('\r');
        let fields: Vec<&str> = text.split(',').collect();
        if line == 1 {
            if let Some(c) = (0..names.len().max(fields.len()))
                .find(|&c| fields.get(c).map(|f| f.trim()) != names.get(c).copied())
            {
                return Err(error(
                    Some(c),
                    format!(
                        "the header must be rspm's run CSV header ({} columns, `{CSV_HEADER}`); found `{}`",
                        names.len(),
                        clip(fields.get(c).unwrap_or(&"(missing)"))
                    ),
                ));
            }
            continue;
        }
        if fields.len() != names.len() {
            return Err(error(
                None,
                format!("{} columns, the header has {}", fields.len(), names.len()),
            ));
        }
        let mut values = Vec::with_capacity(fields.len());
        for (c, field) in fields.iter().enumerate() {
            values.push(match field.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => v,
                Ok(_) => return Err(error(Some(c), format!("`{}` is not finite", clip(field)))),
                Err(_) => return Err(error(Some(c), format!("`{}` is not a number", clip(field)))),
            });
        }
        let v = |i: usize| Vec3::new(values[i], values[i + 1], values[i + 2]);
        let sample = Sample {
            t: values[0],
            x_d: v(1),
            x: v(4),
            e: v(7),
            xdot: v(10),
            tau: v(13),
            disturbance: v(16),
            ..Sample::default()
        };
        recorder
            .push(&sample)
            .map_err(|message| error(Some(0), message))?;
    }
    if line == 0 {
        return Err(ReplayError::Csv {
            file,
            line: 1,
            column: None,
            message: "empty file: a run CSV starts with its header".into(),
        });
    }
    Ok(())
}

/// At most 40 characters of `s`, for messages.
fn clip(s: &str) -> String {
    match s.char_indices().nth(40) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_owned(),
    }
}
