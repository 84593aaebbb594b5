//! The ranges a model's inputs must lie in at the project's front doors: the `rspm`
//! command, the Python bindings and a replay's run CSV check their numbers against these
//! same bounds before any arithmetic.
//!
//! Each bound is far beyond any motion of an ankle robot, so that only a unit slip (degrees
//! for radians) or garbage trips it: such a number would make the model's trigonometry an
//! overflow or a silently wrong answer. A bound is on each component's magnitude.

use crate::error::ModelError;

/// The largest accepted magnitude of each component of one input, with its unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// The largest accepted `|v_i|`, in `unit`.
    pub max_abs: f64,
    /// The SI unit of the input.
    pub unit: &'static str,
    /// The bound as messages write it (`2π rad`).
    pub text: &'static str,
}

/// Poses `x` [rad]: one turn either way.
pub const POSE: Bound = Bound {
    max_abs: core::f64::consts::TAU,
    unit: "rad",
    text: "2π rad",
};

/// Rates `xdot` [rad/s]: hundreds of times any ankle motion.
pub const RATE: Bound = Bound {
    max_abs: 1e3,
    unit: "rad/s",
    text: "1e3 rad/s",
};

/// Accelerations `xddot` [rad/s²]: as far beyond any ankle motion.
pub const ACCELERATION: Bound = Bound {
    max_abs: 1e6,
    unit: "rad/s²",
    text: "1e6 rad/s²",
};

/// Torques and moments (`tau`, an external `moment`) [N·m]: far beyond any actuator.
pub const TORQUE: Bound = Bound {
    max_abs: 1e6,
    unit: "N·m",
    text: "1e6 N·m",
};

/// Sample times of a run's log [s]: far beyond any run's duration, and small enough that
/// the time arithmetic of a replay's frames stays exact.
pub const TIME: Bound = Bound {
    max_abs: 1e9,
    unit: "s",
    text: "1e9 s",
};

impl Bound {
    /// `Err(OutOfRange)` naming the first component of `input` beyond the bound. A NaN is
    /// not beyond it: finiteness is the model's own check ([`ModelError::NonFiniteInput`]).
    ///
    /// # Errors
    /// [`ModelError::OutOfRange`].
    pub fn check(&'static self, input: &'static str, values: &[f64]) -> Result<(), ModelError> {
        match values.iter().position(|v| v.abs() > self.max_abs) {
            Some(index) => Err(ModelError::OutOfRange {
                input,
                index,
                value: values.get(index).copied().unwrap_or(f64::NAN),
                bound: self,
            }),
            None => Ok(()),
        }
    }

    /// Whether a value beyond this bound may be degrees given for radians: an angle bound
    /// and a magnitude of at most one turn in degrees.
    #[must_use]
    pub fn maybe_degrees(&self, value: f64) -> bool {
        self.unit == "rad" && value.abs() <= 360.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bound_names_the_first_component_beyond_it() {
        let turn = core::f64::consts::TAU;
        assert_eq!(POSE.check("x", &[0.1, -turn, turn]), Ok(()));
        assert!(POSE.check("x", &[0.0, turn.next_up(), 0.0]).is_err());
        let e = POSE.check("x", &[0.1, 30.0, -7.0]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "`x[1]` = 30.0 rad lies outside ±2π rad (is it in degrees? the model takes radians)"
        );
        let e = RATE.check("xdot", &[1e300, 0.0, 0.0]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "`xdot[0]` = 1e300 rad/s lies outside ±1e3 rad/s"
        );
        assert_eq!(
            TORQUE
                .check("tau", &[0.0, 0.0, -2e6])
                .unwrap_err()
                .to_string(),
            "`tau[2]` = -2000000.0 N·m lies outside ±1e6 N·m"
        );
        // NaN is the finiteness check's; an infinity is beyond every bound.
        assert_eq!(ACCELERATION.check("xddot", &[f64::NAN, 0.0, 0.0]), Ok(()));
        assert!(
            ACCELERATION
                .check("xddot", &[f64::INFINITY, 0.0, 0.0])
                .is_err()
        );
    }
}
