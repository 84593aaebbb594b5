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

/// A number in a message, shortest (the fewest digits that read back as `v`): as written
/// for ordinary magnitudes, in exponent form for extreme ones (Rust prints 1e308 with 309
/// digits otherwise). Every number an input file's message quotes goes through it.
pub fn num(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e15).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// The range a number of an input file must lie in, with its unit and the reason for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Whether `min` itself is refused (a quantity that must be positive).
    pub min_excluded: bool,
    /// The unit in messages (`""` for a pure number).
    pub unit: &'static str,
    /// Why the range is what it is, for the message of a value outside it.
    pub reason: &'static str,
}

impl Range {
    /// `[min, max]`.
    pub const fn closed(min: f64, max: f64, unit: &'static str, reason: &'static str) -> Self {
        Self {
            min,
            max,
            min_excluded: false,
            unit,
            reason,
        }
    }

    /// `(min, max]`.
    pub const fn above(min: f64, max: f64, unit: &'static str, reason: &'static str) -> Self {
        Self {
            min_excluded: true,
            ..Self::closed(min, max, unit, reason)
        }
    }

    /// Whether `v` lies in it (never for a non-finite `v`).
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite() && v <= self.max && (v > self.min || (!self.min_excluded && v == self.min))
    }

    /// `v` with the unit, for messages.
    fn with_unit(&self, v: f64) -> String {
        if self.unit.is_empty() {
            num(v)
        } else {
            format!("{} {}", num(v), self.unit)
        }
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.min_excluded { '(' } else { '[' };
        write!(f, "{open}{}, {}]", num(self.min), num(self.max))?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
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

    /// Each entry of `values` as [`Self::finite`], named `field[i]`; whether all are.
    pub fn finite_vec(&mut self, field: &str, values: &[f64]) -> bool {
        let before = self.len();
        for (i, v) in values.iter().enumerate() {
            self.finite(&format!("{field}[{i}]"), *v);
        }
        self.len() == before
    }

    /// Records a problem unless `v` lies in `range`, naming the value and the range; whether
    /// it does. A non-finite value is reported as such.
    pub fn in_range(&mut self, field: &str, v: f64, range: &Range) -> bool {
        if range.contains(v) {
            return true;
        }
        let reason = if v.is_finite() {
            format!(
                "{} is outside the allowed range {range}: {}",
                range.with_unit(v),
                range.reason
            )
        } else {
            format!("is not finite ({}); the allowed range is {range}", num(v))
        };
        self.push(field, reason);
        false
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
