//! `rspm eval`: JSON lines in, JSON lines out.

use std::io::{BufRead, BufWriter, Read, Write};
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, anyhow};
use rsp_model::{NumericModel, shipped};
use rsp_runtime::{Mat3, Model, ModelError, Vec3};
use serde::{Deserialize, Serialize};

use super::{Implementation, ModelArgs};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Read from FILE instead of standard input.
    #[arg(long, value_name = "FILE")]
    input: Option<PathBuf>,
    /// Which implementation evaluates.
    #[arg(long = "impl", value_enum, default_value_t = Implementation::Numeric)]
    implementation: Implementation,
}

/// One input line: a state [rad, rad/s] and an acceleration [rad/s²].
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Input {
    #[serde(deserialize_with = "rsp_model::exact_length::array")]
    x: [f64; 3],
    #[serde(deserialize_with = "rsp_model::exact_length::array")]
    xdot: [f64; 3],
    #[serde(deserialize_with = "rsp_model::exact_length::array")]
    xddot: [f64; 3],
}

impl Input {
    /// Refuses a component beyond its bound (`rsp_runtime::bounds`), before any
    /// arithmetic.
    fn check_range(&self) -> Result<(), ModelError> {
        use rsp_runtime::bounds::{ACCELERATION, POSE, RATE};
        POSE.check("x", &self.x)?;
        RATE.check("xdot", &self.xdot)?;
        ACCELERATION.check("xddot", &self.xddot)
    }
}

/// One output line, SI, matrices as arrays of rows.
#[derive(Debug, Serialize)]
struct Output {
    theta: [f64; 3],
    beta: [f64; 3],
    j_sigma: [[f64; 3]; 3],
    h: [[f64; 3]; 3],
    c: [[f64; 3]; 3],
    c_xdot: [f64; 3],
    g: [f64; 3],
    hdot_xdot: [f64; 3],
    tau: [f64; 3],
}

impl Output {
    /// The first output, in the order written, that holds a non-finite number.
    fn non_finite(&self) -> Option<&'static str> {
        [
            ("theta", &self.theta[..]),
            ("beta", &self.beta[..]),
            ("j_sigma", self.j_sigma.as_flattened()),
            ("h", self.h.as_flattened()),
            ("c", self.c.as_flattened()),
            ("c_xdot", &self.c_xdot[..]),
            ("g", &self.g[..]),
            ("hdot_xdot", &self.hdot_xdot[..]),
            ("tau", &self.tau[..]),
        ]
        .into_iter()
        .find(|(_, values)| values.iter().any(|v| !v.is_finite()))
        .map(|(name, _)| name)
    }
}

#[derive(Debug, Serialize)]
struct Failure {
    line: usize,
    error: String,
}

fn rows(m: &Mat3) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| m[(r, c)]))
}

/// One input line's output, every number of it finite, or why there is none.
fn evaluate(model: &impl Model, line: &str) -> anyhow::Result<Output> {
    let input: Input = serde_json::from_str(line).context("not a valid input line")?;
    input.check_range()?;
    let (x, xdot, xddot) = (
        Vec3::from(input.x),
        Vec3::from(input.xdot),
        Vec3::from(input.xddot),
    );
    let k = model.kinematics(&x)?;
    let d = model.dynamics(&x, &xdot)?;
    let c_xdot = d.c * xdot;
    let output = Output {
        theta: k.theta.into(),
        beta: k.beta.into(),
        j_sigma: rows(&k.j_sigma),
        h: rows(&d.h),
        c: rows(&d.c),
        c_xdot: c_xdot.into(),
        g: d.g.into(),
        hdot_xdot: (d.hdot * xdot).into(),
        tau: (d.h * xddot + c_xdot + d.g).into(),
    };
    match output.non_finite() {
        Some(name) => Err(ModelError::NonFiniteOutput { output: name }.into()),
        None => Ok(output),
    }
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let params = args.model.load()?;
    match args.implementation {
        Implementation::Numeric => stream(args, &NumericModel::new(params)),
        // The baked functions are the default robot's; any other model file is evaluated
        // by the parametric functions, which take its parameters.
        Implementation::Generated if args.model.is_default() => {
            stream(args, &shipped::ankle_3rcc::model())
        }
        Implementation::Generated => stream(args, &shipped::parametric(&params)),
    }
}

/// The longest input line read [bytes]; a valid line has about a hundred. A longer line
/// ends the run with an error: its end may never come (`/dev/zero`), so it cannot be
/// skipped, and input with such a line is not JSON lines.
pub const MAX_LINE_BYTES: usize = 1 << 16;

/// Reads the next line, with its ending, into `line`, keeping at most
/// [`MAX_LINE_BYTES`] + 1 bytes of it and reading no further. `None` at the end of the
/// input; `Some(true)` if the line is longer than [`MAX_LINE_BYTES`] (its rest unread).
fn next_line<R: BufRead + ?Sized>(
    reader: &mut R,
    line: &mut Vec<u8>,
) -> std::io::Result<Option<bool>> {
    line.clear();
    let read = Read::take(&mut *reader, MAX_LINE_BYTES as u64 + 1).read_until(b'\n', line)?;
    if read == 0 {
        return Ok(None);
    }
    Ok(Some(line.len() > MAX_LINE_BYTES && !line.ends_with(b"\n")))
}

/// The UTF-8 byte order mark, which some editors put at the start of a file.
const BOM: &[u8] = b"\xEF\xBB\xBF";

/// A line's text without its line ending (and, on line 1, a byte order mark), or why it
/// is not text.
fn text_of(number: usize, mut bytes: &[u8]) -> anyhow::Result<&str> {
    bytes = bytes.strip_suffix(b"\n").unwrap_or(bytes);
    bytes = bytes.strip_suffix(b"\r").unwrap_or(bytes);
    if number == 1 {
        bytes = bytes.strip_prefix(BOM).unwrap_or(bytes);
    }
    std::str::from_utf8(bytes).map_err(|e| {
        let at = e.valid_up_to();
        anyhow!(
            "not UTF-8 text: byte 0x{:02x} at column {}",
            bytes[at],
            at + 1
        )
    })
}

fn stream(args: &Args, model: &impl Model) -> anyhow::Result<ExitCode> {
    let mut reader: Box<dyn BufRead> = match &args.input {
        Some(path) => Box::new(std::io::BufReader::new(
            std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?,
        )),
        None => Box::new(std::io::stdin().lock()),
    };
    let mut out = BufWriter::new(super::stdio::stdout()?);
    let mut failed = 0usize;
    let mut bytes = Vec::new();
    for number in 1.. {
        let Some(too_long) = next_line(&mut reader, &mut bytes)
            .with_context(|| format!("reading input line {number}"))?
        else {
            break;
        };
        if too_long {
            out.flush()?;
            return Err(anyhow!(
                "input line {number} is longer than {MAX_LINE_BYTES} bytes, so the input is \
                 not JSON lines; stopped reading there"
            ));
        }
        let result = match text_of(number, &bytes) {
            Ok(line) if line.trim().is_empty() => continue,
            Ok(line) => evaluate(model, line),
            Err(e) => Err(e),
        };
        let written = match result {
            Ok(output) => serde_json::to_string(&output),
            Err(e) => {
                failed += 1;
                serde_json::to_string(&Failure {
                    line: number,
                    error: format!("{e:#}"),
                })
            }
        }?;
        writeln!(out, "{written}")?;
    }
    out.flush()?;
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn output() -> Output {
        Output {
            theta: [0.1; 3],
            beta: [0.2; 3],
            j_sigma: [[1.0; 3]; 3],
            h: [[2.0; 3]; 3],
            c: [[3.0; 3]; 3],
            c_xdot: [4.0; 3],
            g: [5.0; 3],
            hdot_xdot: [6.0; 3],
            tau: [7.0; 3],
        }
    }

    #[test]
    fn every_written_output_is_checked_for_finiteness() {
        assert_eq!(output().non_finite(), None);
        type Spoil = fn(&mut Output);
        let spoilt: [(&str, Spoil); 9] = [
            ("theta", |o| o.theta[2] = f64::NAN),
            ("beta", |o| o.beta[0] = f64::INFINITY),
            ("j_sigma", |o| o.j_sigma[2][1] = f64::NAN),
            ("h", |o| o.h[1][1] = f64::NEG_INFINITY),
            ("c", |o| o.c[0][2] = f64::NAN),
            ("c_xdot", |o| o.c_xdot[1] = f64::INFINITY),
            ("g", |o| o.g[2] = f64::NAN),
            ("hdot_xdot", |o| o.hdot_xdot[0] = f64::NAN),
            ("tau", |o| o.tau[1] = f64::INFINITY),
        ];
        for (name, spoil) in spoilt {
            let mut o = output();
            spoil(&mut o);
            assert_eq!(o.non_finite(), Some(name));
        }
        // The first in the order written is named.
        let mut o = output();
        o.tau[0] = f64::NAN;
        o.c[0][0] = f64::NAN;
        assert_eq!(o.non_finite(), Some("c"));
    }

    #[test]
    fn a_line_longer_than_the_limit_is_cut_and_read_no_further() {
        let mut input = vec![b'x'; MAX_LINE_BYTES];
        input.push(b'\n');
        input.extend(vec![b'y'; 3 * MAX_LINE_BYTES]);
        input.extend_from_slice(b"\nlast");
        let mut reader = std::io::BufReader::with_capacity(1000, input.as_slice());
        let mut line = Vec::new();
        // At the limit, with its ending: whole.
        assert_eq!(next_line(&mut reader, &mut line).unwrap(), Some(false));
        assert_eq!(line.len(), MAX_LINE_BYTES + 1);
        // Beyond: cut after one byte more, and nothing more of it read.
        assert_eq!(next_line(&mut reader, &mut line).unwrap(), Some(true));
        assert_eq!(line, vec![b'y'; MAX_LINE_BYTES + 1]);
        let mut rest = Vec::new();
        reader.read_to_end(&mut rest).unwrap();
        assert_eq!(rest.len(), 2 * MAX_LINE_BYTES - 1 + b"\nlast".len());
    }

    #[test]
    fn a_line_is_text_without_its_ending_and_a_leading_byte_order_mark() {
        assert_eq!(text_of(1, b"\xEF\xBB\xBF{}\r\n").unwrap(), "{}");
        assert_eq!(text_of(2, b"{}\n").unwrap(), "{}");
        // A mark anywhere but at the start of the input is not stripped.
        assert_eq!(text_of(2, b"\xEF\xBB\xBF{}").unwrap(), "\u{feff}{}");
        let e = text_of(3, b"{\"x\":\xff}\n").unwrap_err().to_string();
        assert_eq!(e, "not UTF-8 text: byte 0xff at column 6");
    }
}
