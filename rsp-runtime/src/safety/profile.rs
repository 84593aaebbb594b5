//! A patient's limits: what the supervisor keeps the motion and the torques within.

use crate::real::Real;
use crate::types::{Vec3, axes};

/// A per-axis interval of the task-space pose `x = [phi, theta, psi]` [rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// The lower end of each axis [rad].
    pub lower: Vec3,
    /// The upper end of each axis [rad].
    pub upper: Vec3,
}

impl Range {
    /// `[-half, half]` on every axis.
    #[must_use]
    pub fn symmetric(half: Vec3) -> Self {
        Self {
            lower: -half,
            upper: half,
        }
    }

    /// The first axis where `x` lies outside, with its value there and the end it passed
    /// (a NaN is outside).
    #[must_use]
    pub fn beyond(&self, x: &Vec3) -> Option<Beyond> {
        axes([x, &self.lower, &self.upper])
            .into_iter()
            .enumerate()
            .find_map(|(axis, [value, lower, upper])| {
                let inside = value >= lower && value <= upper;
                let limit = if value < lower { lower } else { upper };
                (!inside).then_some(Beyond { axis, value, limit })
            })
    }

    /// `x` moved inside, axis by axis.
    #[must_use]
    pub fn clamp(&self, x: &Vec3) -> Vec3 {
        x.zip_zip_map(&self.lower, &self.upper, |v, lower, upper| {
            v.max(lower).min(upper)
        })
    }
}

/// Where a pose lies outside a [`Range`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Beyond {
    /// The axis, 0-based.
    pub axis: usize,
    /// The pose there [rad].
    pub value: f64,
    /// The end it passed [rad].
    pub limit: f64,
}

/// The spasm detector's thresholds on the interaction estimate (the supervisor's momentum
/// observer): a spasm is an estimate beyond `magnitude` on some actuator whose rate of
/// change there exceeds `rate`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpasmThresholds {
    /// |estimate| [N·m] above which a fast rise is a spasm.
    pub magnitude: f64,
    /// |d estimate / dt| [N·m/s] above which a rise is fast.
    pub rate: f64,
}

/// One patient's limits, per axis in task space and per actuator in joint space. The
/// supervisor keeps the motion inside `soft` (shaping the torques), stops at a fault, and
/// never lets a stop leave `hard`: [`Profile::validate`] checks that `hard` leaves room for
/// a stop begun at the edge of `soft` at full speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Profile {
    /// The range of motion the motion stays in [rad].
    pub soft: Range,
    /// The range of motion never left [rad]: reaching beyond it is a fault.
    pub hard: Range,
    /// The largest angular speed per axis `|xdot_i|` [rad/s].
    pub max_speed: Vec3,
    /// The largest angular acceleration per axis `|xddot_i|` [rad/s²], also the controlled
    /// stop's deceleration.
    pub max_acceleration: Vec3,
    /// The largest actuator torque `|tau_i|` [N·m].
    pub max_torque: Vec3,
    /// The largest actuator torque rate `|dtau_i/dt|` [N·m/s].
    pub max_torque_rate: Vec3,
    /// The largest interaction torque per actuator [N·m], as the supervisor's momentum
    /// observer estimates it: beyond it, a protective stop.
    pub max_interaction: Vec3,
    /// When a rise of the interaction estimate is a spasm.
    pub spasm: SpasmThresholds,
}

/// What is wrong with a profile: the field (as the profile file names it), the axis where
/// there is one, and why.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("patient profile: `{field}`{axis}: {problem}", axis = AxisText(*.axis))]
pub struct ProfileError {
    /// The field, as the profile file names it (`soft.lower`, `max_speed`, …).
    pub field: &'static str,
    /// The axis or actuator, 0-based, where the problem is one component's.
    pub axis: Option<usize>,
    /// Why.
    pub problem: Problem,
}

struct AxisText(Option<usize>);

impl core::fmt::Display for AxisText {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self.0 {
            Some(axis) => write!(f, "[{axis}]"),
            None => Ok(()),
        }
    }
}

/// Why a profile's field is refused.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum Problem {
    /// NaN or an infinity.
    #[error("{value} is not a finite number")]
    NotFinite {
        /// The value.
        value: f64,
    },
    /// A limit that must be positive is not.
    #[error("{value} must be positive")]
    NotPositive {
        /// The value.
        value: f64,
    },
    /// A range's lower end is not below its upper end.
    #[error("the lower end {lower} rad is not below the upper end {upper} rad")]
    Empty {
        /// The lower end [rad].
        lower: f64,
        /// The upper end [rad].
        upper: f64,
    },
    /// The soft range reaches beyond the hard range.
    #[error("the soft limit {soft} rad lies beyond the hard limit {hard} rad")]
    SoftBeyondHard {
        /// The soft end [rad].
        soft: f64,
        /// The hard end [rad].
        hard: f64,
    },
    /// The hard range reaches beyond the robot's workspace.
    #[error("{value} rad lies beyond the robot's workspace (±{workspace} rad)")]
    BeyondWorkspace {
        /// The hard end [rad].
        value: f64,
        /// The workspace's half-width on that axis [rad].
        workspace: f64,
    },
    /// The gap between the soft and hard ends is shorter than a stop from full speed.
    #[error(
        "{gap} rad between the soft and hard limits is shorter than a stop from full speed \
         ({needed} rad: max_speed²/(2·max_acceleration) plus max_speed times the torque's \
         ramp, 2·max_torque/max_torque_rate, the largest of the three actuators')"
    )]
    NoRoomToStop {
        /// The gap [rad].
        gap: f64,
        /// The stopping distance [rad].
        needed: f64,
    },
}

impl Profile {
    /// The distance [rad] a stop begun at full speed may travel on each axis: braking at
    /// `max_acceleration` from `max_speed`, after the torque has ramped (at
    /// `max_torque_rate`) through its whole range `2·max_torque` (the slowest actuator's
    /// ramp, as every actuator moves every axis).
    #[must_use]
    pub fn stopping_distances(&self) -> Vec3 {
        let ramp = self
            .max_torque
            .zip_map(&self.max_torque_rate, |torque, rate| 2.0 * torque / rate)
            .max();
        self.max_speed
            .zip_map(&self.max_acceleration, |v, a| v * v / (2.0 * a) + v * ramp)
    }

    /// Every field finite, the limits positive, each range non-empty, `soft` inside
    /// `hard`, `hard` inside the robot's workspace box `|x_i| ≤ workspace_i` [rad], and
    /// room between `soft` and `hard` for a stop from full speed
    /// ([`Profile::stopping_distances`]).
    ///
    /// # Errors
    /// The first field that fails, in the order of the struct.
    pub fn validate(&self, workspace: &Vec3) -> Result<(), ProfileError> {
        let vectors: [(&'static str, &Vec3, bool); 10] = [
            ("soft.lower", &self.soft.lower, false),
            ("soft.upper", &self.soft.upper, false),
            ("hard.lower", &self.hard.lower, false),
            ("hard.upper", &self.hard.upper, false),
            ("max_speed", &self.max_speed, true),
            ("max_acceleration", &self.max_acceleration, true),
            ("max_torque", &self.max_torque, true),
            ("max_torque_rate", &self.max_torque_rate, true),
            ("max_interaction", &self.max_interaction, true),
            ("workspace", workspace, true),
        ];
        for (field, v, positive) in vectors {
            for (axis, value) in v.iter().copied().enumerate() {
                let problem = if !value.is_finite() {
                    Some(Problem::NotFinite { value })
                } else if positive && value <= 0.0 {
                    Some(Problem::NotPositive { value })
                } else {
                    None
                };
                if let Some(problem) = problem {
                    return Err(error(field, Some(axis), problem));
                }
            }
        }
        for (field, value) in [
            ("spasm.magnitude", self.spasm.magnitude),
            ("spasm.rate", self.spasm.rate),
        ] {
            if !value.is_finite() {
                return Err(error(field, None, Problem::NotFinite { value }));
            }
            if value <= 0.0 {
                return Err(error(field, None, Problem::NotPositive { value }));
            }
        }
        let (soft, hard) = (&self.soft, &self.hard);
        let columns = axes([
            &soft.lower,
            &soft.upper,
            &hard.lower,
            &hard.upper,
            workspace,
            &self.stopping_distances(),
        ]);
        for (
            axis,
            [
                soft_lower,
                soft_upper,
                hard_lower,
                hard_upper,
                workspace,
                needed,
            ],
        ) in columns.into_iter().enumerate()
        {
            let at = |field, problem| Err(error(field, Some(axis), problem));
            for (field, lower, upper) in [
                ("soft", soft_lower, soft_upper),
                ("hard", hard_lower, hard_upper),
            ] {
                if lower >= upper {
                    return at(field, Problem::Empty { lower, upper });
                }
            }
            if soft_lower < hard_lower {
                let (soft, hard) = (soft_lower, hard_lower);
                return at("soft.lower", Problem::SoftBeyondHard { soft, hard });
            }
            if soft_upper > hard_upper {
                let (soft, hard) = (soft_upper, hard_upper);
                return at("soft.upper", Problem::SoftBeyondHard { soft, hard });
            }
            for (field, value) in [("hard.lower", hard_lower), ("hard.upper", hard_upper)] {
                if Real::abs(value) > workspace {
                    return at(field, Problem::BeyondWorkspace { value, workspace });
                }
            }
            for (field, gap) in [
                ("hard.lower", soft_lower - hard_lower),
                ("hard.upper", hard_upper - soft_upper),
            ] {
                if gap < needed {
                    return at(field, Problem::NoRoomToStop { gap, needed });
                }
            }
        }
        Ok(())
    }
}

fn error(field: &'static str, axis: Option<usize>, problem: Problem) -> ProfileError {
    ProfileError {
        field,
        axis,
        problem,
    }
}
