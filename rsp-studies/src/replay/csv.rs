//! Reading a run CSV (`rspm simulate`'s, [`rsp_experiment::results::CSV_HEADER`], and a
//! supervised run's [`SUPERVISOR_COLUMNS`] after it; or one written before its measured
//! columns, without them) into a [`Recorder`], one line at a time; the supervisor's columns are checked, not replayed. A UTF-8 byte order mark before the header and blank
//! lines at the end (as editors leave them) are accepted; a blank line before a row is
//! not.

use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use rsp_runtime::Vec3;
use rsp_sim::Sample;

use super::{Recorder, ReplayError};
use rsp_experiment::results::{CSV_HEADER, SUPERVISOR_COLUMNS};
use rsp_runtime::bounds::{self, Bound};
use rsp_runtime::safety::{Fault, State};

/// The longest line read [bytes]; a row of 25 numbers has at most about 630.
const MAX_LINE: usize = 4096;

/// The UTF-8 byte order mark, which some editors put at the start of a file.
const BOM: &[u8] = b"\xEF\xBB\xBF";

/// The bound of the CSV's 0-based `column`: `t` within `bounds::TIME`, the poses `x_d`,
/// `x` and `xm`, the rates `xdot` and `xmdot`, and the torques and disturbances within the
/// model's input bounds (`rsp_runtime::bounds`), the pose error `e` within twice the pose
/// bound.
fn bound(column: usize) -> Bound {
    match column {
        0 => bounds::TIME,
        1..=6 | 19..=21 => bounds::POSE,
        7..=9 => Bound {
            max_abs: 2.0 * bounds::POSE.max_abs,
            text: "4π rad",
            ..bounds::POSE
        },
        10..=12 | 22..=24 => bounds::RATE,
        _ => bounds::TORQUE,
    }
}

/// The number in `field` of the 0-based `column`, or why it is refused: not a number, not
/// finite, or beyond the column's [`bound`] (the value written compactly, `1e308`).
fn value(column: usize, field: &str) -> Result<f64, String> {
    let v = match field.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => v,
        Ok(_) => return Err(format!("`{}` is not finite", clip(field))),
        Err(_) => return Err(format!("`{}` is not a number", clip(field))),
    };
    let bound = bound(column);
    if v.abs() > bound.max_abs {
        let hint = if bound.maybe_degrees(v) {
            " (is it in degrees? a run CSV is in radians)"
        } else {
            ""
        };
        return Err(format!(
            "{v:?} {} lies outside ±{}{hint}",
            bound.unit, bound.text
        ));
    }
    Ok(v)
}

/// Feeds every row of the run CSV at `path` to `recorder`. An error names the file, the
/// line and, where one column is at fault, its number and name.
pub fn read_csv(path: &Path, recorder: &mut Recorder) -> Result<(), ReplayError> {
    let file = path.display().to_string();
    let io = |source| ReplayError::Io {
        file: file.clone(),
        source,
    };
    let mut reader = BufReader::new(std::fs::File::open(path).map_err(io)?);
    let plain: Vec<&str> = CSV_HEADER.split(',').collect();
    let supervised: Vec<&str> = plain
        .iter()
        .copied()
        .chain(SUPERVISOR_COLUMNS.split(','))
        .collect();
    // A run CSV from before the measured columns (`xm_*`, `xmdot_*`): the columns before
    // them alone.
    let measured = plain
        .iter()
        .position(|c| *c == "xm_phi_rad")
        .unwrap_or(plain.len());
    let earlier: Vec<&str> = plain.iter().copied().take(measured).collect();
    let earlier_supervised: Vec<&str> = earlier
        .iter()
        .copied()
        .chain(SUPERVISOR_COLUMNS.split(','))
        .collect();
    // The header's columns, once read, and how many of them are numbers.
    let mut names = &plain;
    let mut numbers = plain.len();
    let mut buf = Vec::new();
    let mut line = 0;
    let mut header = false;
    // The first of the blank lines since the last row: an error if a row follows.
    let mut blank = None;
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
        let error = |line: usize, column: Option<usize>, message: String| ReplayError::Csv {
            file: file.clone(),
            line,
            column: column.map(|c| (c + 1, names.get(c).unwrap_or(&"?").to_string())),
            message,
        };
        if buf.last() != Some(&b'\n') && buf.len() > MAX_LINE {
            return Err(error(
                line,
                None,
                format!("longer than {MAX_LINE} bytes: not a run CSV"),
            ));
        }
        let bytes = if line == 1 {
            buf.strip_prefix(BOM).unwrap_or(&buf)
        } else {
            &buf
        };
        let text = std::str::from_utf8(bytes)
            .map_err(|e| error(line, None, format!("not UTF-8 text ({e})")))?;
        let text = text.trim_end_matches('\n').trim_end_matches('\r');
        if text.trim().is_empty() {
            blank.get_or_insert(line);
            continue;
        }
        if let Some(at) = blank {
            return Err(error(
                at,
                None,
                "a blank line between lines: a run CSV has blank lines only at its end".into(),
            ));
        }
        let fields: Vec<&str> = text.split(',').collect();
        if !header {
            let trimmed: Vec<&str> = fields.iter().map(|f| f.trim()).collect();
            if let Some((found, n)) = [
                (&earlier, earlier.len()),
                (&earlier_supervised, earlier.len()),
            ]
            .into_iter()
            .find(|(h, _)| **h == trimmed)
            {
                names = found;
                numbers = n;
                header = true;
                continue;
            }
            let expected = if fields.len() > plain.len() {
                &supervised
            } else {
                &plain
            };
            if let Some(c) = (0..expected.len().max(fields.len()))
                .find(|&c| fields.get(c).map(|f| f.trim()) != expected.get(c).copied())
            {
                return Err(ReplayError::Csv {
                    file: file.clone(),
                    line,
                    column: Some((c + 1, expected.get(c).unwrap_or(&"?").to_string())),
                    message: format!(
                        "the header must be rspm's run CSV header ({} columns, `{CSV_HEADER}`, \
                         with `{SUPERVISOR_COLUMNS}` after them in a supervised run); found `{}`",
                        plain.len(),
                        clip(fields.get(c).unwrap_or(&"(missing)"))
                    ),
                });
            }
            names = expected;
            header = true;
            continue;
        }
        if fields.len() != names.len() {
            return Err(error(
                line,
                None,
                format!("{} columns, the header has {}", fields.len(), names.len()),
            ));
        }
        let mut values = Vec::with_capacity(fields.len());
        for (c, field) in fields.iter().enumerate().take(numbers) {
            values.push(value(c, field).map_err(|message| error(line, Some(c), message))?);
        }
        if let [_, .., state, fault] = fields.as_slice()
            && fields.len() > numbers
        {
            supervisor_columns(state.trim(), fault.trim())
                .map_err(|(c, message)| error(line, Some(numbers + c), message))?;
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
            .map_err(|message| error(line, Some(0), message))?;
    }
    if !header {
        return Err(ReplayError::Csv {
            file,
            line: 1,
            column: None,
            message: "empty file: a run CSV starts with its header".into(),
        });
    }
    Ok(())
}

/// Checks a supervised row's state and fault names; the 0-based supervisor column at fault
/// and why otherwise.
fn supervisor_columns(state: &str, fault: &str) -> Result<(), (usize, String)> {
    if !State::EVERY.iter().any(|s| s.name() == state) {
        let names: Vec<&str> = State::EVERY.iter().map(|s| s.name()).collect();
        return Err((
            0,
            format!(
                "`{}` is not a supervisor state ({})",
                clip(state),
                names.join(", ")
            ),
        ));
    }
    if !fault.is_empty() && !Fault::NAMES.contains(&fault) {
        return Err((
            1,
            format!(
                "`{}` is not a supervisor fault ({}, or empty)",
                clip(fault),
                Fault::NAMES.join(", ")
            ),
        ));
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
