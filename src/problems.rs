//! What is wrong with an input file: every check records a [`Problem`] naming its field
//! in a [`Problems`] collector, and the file is refused with all of them at once. One
//! collector serves model files, scenario files and sweep files; each adds its own
//! checks in its own module (`model_file::checks`, `scenario`).

use std::fmt;

/// One thing wrong with an input file.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Dotted path of the field, e.g. `bodies.proximal.mass_kg`.
    pub field: String,
    /// What is wrong with it.
    pub reason: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}`: {}", self.field, self.reason)
    }
}

/// A number in a message: as written for ordinary magnitudes, in scientific notation for
/// extreme ones (Rust prints 1e308 with 309 digits otherwise).
pub fn num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// The problems found so far.
#[derive(Debug, Default)]
pub struct Problems(Vec<Problem>);

/// The rule for the names of scenarios and sweeps, which become file names under an output
/// folder.
pub const NAME_RULE: &str =
    "1 to 64 characters from A-Z, a-z, 0-9, `.`, `_`, `-`, starting with a letter or digit";

/// Whether `name` follows [`NAME_RULE`].
pub fn valid_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphanumeric())
        && name.len() <= 64
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'))
}

impl Problems {
    /// Records a problem unless `name` (a scenario's or a sweep's) follows [`NAME_RULE`].
    pub fn file_name(&mut self, name: &str) {
        self.check(
            valid_name(name),
            "name",
            format!(
                "{name:?} is not a valid scenario name ({NAME_RULE}): it names the output files"
            ),
        );
    }

    /// Records that `field` is wrong for `reason`.
    pub fn push(&mut self, field: impl Into<String>, reason: impl Into<String>) {
        self.0.push(Problem {
            field: field.into(),
            reason: reason.into(),
        });
    }

    /// Records `reason` against `field` unless `ok`.
    pub fn check(&mut self, ok: bool, field: &str, reason: String) {
        if !ok {
            self.push(field, reason);
        }
    }

    /// How many problems have been found.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether none has been found.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// `Ok` if none has been found, else all of them in the order found.
    pub fn into_result(self) -> Result<(), Vec<Problem>> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(self.0)
        }
    }

    /// `value`, after recording a problem if it is not finite.
    pub fn finite(&mut self, field: &str, value: f64) -> f64 {
        self.check(
            value.is_finite(),
            field,
            format!("must be a finite number, got {}", num(value)),
        );
        value
    }

    /// Each entry of `values` as [`Self::finite`], named `field[i]`.
    pub fn finite_vec(&mut self, field: &str, values: &[f64]) {
        for (i, v) in values.iter().enumerate() {
            self.finite(&format!("{field}[{i}]"), *v);
        }
    }

    /// Records a problem unless `v` is finite and positive.
    pub fn positive(&mut self, field: &str, v: f64) {
        self.check(
            v.is_finite() && v > 0.0,
            field,
            format!("must be a positive finite number, got {}", num(v)),
        );
    }

    /// Records a problem unless `v` is finite and not negative.
    pub fn non_negative(&mut self, field: &str, v: f64) {
        self.check(
            v.is_finite() && v >= 0.0,
            field,
            format!("must be a finite number ≥ 0, got {}", num(v)),
        );
    }
}
