//! The patient-profile file (TOML, `docs/safety.md`): one patient's limits in degrees and
//! SI units, read into `rsp_runtime::safety::Profile` (radians) and validated there, its
//! problems named by the file's fields. A scenario refers to one from `[safety]`.

use std::path::Path;

use rsp_model::bounded_read::{self, TextError};
use rsp_model::problems::{Problem, num};
use rsp_runtime::Vec3;
use rsp_runtime::safety::{self, Profile, ProfileError, Range, SpasmThresholds};
use rsp_sim::Trajectory;
use serde::{Deserialize, Serialize};

/// The version of the profile format this build reads.
pub const PROFILE_SCHEMA: u32 = 1;

/// A patient-profile file. Vectors are `[phi, theta, psi]` in task space, or one value
/// per actuator for the torques.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ProfileFile {
    /// Format version.
    pub schema: u32,
    /// Free text (the patient's reference, the clinician's note).
    #[serde(default)]
    pub description: String,
    /// The range of motion the motion stays in [deg].
    pub soft: RangeSpec,
    /// The range of motion never left [deg].
    pub hard: RangeSpec,
    /// Largest angular speed per axis [deg/s].
    pub max_speed_deg_s: [f64; 3],
    /// Largest angular acceleration per axis [deg/s²], also the stop's deceleration.
    pub max_acceleration_deg_s2: [f64; 3],
    /// Largest actuator torque [N·m].
    pub max_torque_nm: [f64; 3],
    /// Largest actuator torque rate [N·m/s].
    pub max_torque_rate_nm_s: [f64; 3],
    /// Largest interaction torque per actuator [N·m], as the supervisor's observer
    /// estimates it.
    pub max_interaction_nm: [f64; 3],
    /// When a rise of the interaction estimate is a spasm.
    pub spasm: SpasmSpec,
}

/// A range of motion per axis [deg].
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// Lower ends `[phi, theta, psi]` [deg].
    pub lower_deg: [f64; 3],
    /// Upper ends [deg].
    pub upper_deg: [f64; 3],
}

/// The spasm detector's thresholds.
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SpasmSpec {
    /// |estimate| [N·m] above which a fast rise is a spasm.
    pub magnitude_nm: f64,
    /// |d estimate / dt| [N·m/s] above which a rise is fast.
    pub rate_nm_s: f64,
}

fn radians(v: [f64; 3]) -> Vec3 {
    Vec3::from(v).map(f64::to_radians)
}

impl ProfileFile {
    /// The runtime's profile (radians inside).
    pub fn profile(&self) -> Profile {
        let range = |r: &RangeSpec| Range {
            lower: radians(r.lower_deg),
            upper: radians(r.upper_deg),
        };
        Profile {
            soft: range(&self.soft),
            hard: range(&self.hard),
            max_speed: radians(self.max_speed_deg_s),
            max_acceleration: radians(self.max_acceleration_deg_s2),
            max_torque: Vec3::from(self.max_torque_nm),
            max_torque_rate: Vec3::from(self.max_torque_rate_nm_s),
            max_interaction: Vec3::from(self.max_interaction_nm),
            spasm: SpasmThresholds {
                magnitude: self.spasm.magnitude_nm,
                rate: self.spasm.rate_nm_s,
            },
        }
    }

    /// The profile, validated for a robot whose workspace box has half-widths `workspace`
    /// [rad]; its problem, if any, naming the file's field.
    pub fn resolve(&self, workspace: &Vec3) -> Result<Profile, Problem> {
        let at = |field: String, reason: String| Problem { field, reason };
        if self.schema != PROFILE_SCHEMA {
            return Err(at(
                "schema".into(),
                format!(
                    "unsupported profile version {} (this build reads {PROFILE_SCHEMA})",
                    self.schema
                ),
            ));
        }
        let profile = self.profile();
        profile
            .validate(workspace)
            .map(|()| profile)
            .map_err(|e| at(field_name(&e), reason(&e)))
    }
}

/// The largest profile file read [bytes]: a profile is a few hundred.
pub const MAX_PROFILE_BYTES: u64 = 1 << 16;

/// The profile at `path` (named `rel` in messages), read, parsed and resolved for the
/// workspace box `workspace` [rad]; its problem under the scenario's field
/// `safety.profile`, the file and its own field in the reason.
pub fn load(path: &Path, rel: &str, workspace: &Vec3) -> Result<Profile, Problem> {
    let problem = |reason: String| Problem {
        field: "safety.profile".into(),
        reason: format!("{rel}: {reason}"),
    };
    let text = bounded_read::read_bounded(path, MAX_PROFILE_BYTES).map_err(|e| {
        problem(match e {
            TextError::Io(source) => format!("cannot read {}: {source}", path.display()),
            other => format!("{other}, so not a patient profile"),
        })
    })?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let file: ProfileFile =
        toml::from_str(text).map_err(|e| problem(bounded_read::toml_error(text, &e)))?;
    file.resolve(workspace).map_err(|p| problem(p.to_string()))
}

/// `rad` in degrees for messages, rounded to 1e-9° (so that a limit written in degrees reads
/// back as written after its trip through radians).
fn degrees(rad: f64) -> String {
    num((rad.to_degrees() * 1e9).round() / 1e9)
}

/// The first tick (period `period` [s], over `duration` [s]) where `trajectory` leaves the
/// profile's soft range or its speed limit, as the scenario's `trajectory` problem.
pub fn first_violation(
    profile: &Profile,
    trajectory: &Trajectory,
    duration: f64,
    period: f64,
) -> Option<Problem> {
    const AXES: [&str; 3] = ["phi", "theta", "psi"];
    let ticks = (duration / period).round() as usize;
    (0..=ticks).find_map(|k| {
        let t = k as f64 * period;
        let r = trajectory.at(t);
        let at = |what: String| Problem {
            field: "trajectory".into(),
            reason: format!(
                "the desired motion leaves the patient's profile at t = {} s: {what}",
                num((t * 1e9).round() / 1e9)
            ),
        };
        if let Some(beyond) = profile.soft.beyond(&r.x) {
            return Some(at(format!(
                "{} = {:.4}° is beyond the soft limit {}°",
                AXES[beyond.axis],
                beyond.value.to_degrees(),
                degrees(beyond.limit)
            )));
        }
        (0..3).find_map(|axis| {
            let (v, max) = (r.xdot[axis], profile.max_speed[axis]);
            (v.abs() > max).then(|| {
                at(format!(
                    "its {} rate {:.4}°/s is beyond max_speed {}°/s",
                    AXES[axis],
                    v.to_degrees(),
                    degrees(max)
                ))
            })
        })
    })
}

/// The file's name of the field `e` names: its unit suffix and the axis.
fn field_name(e: &ProfileError) -> String {
    let suffix = match e.field {
        "soft.lower" | "soft.upper" | "hard.lower" | "hard.upper" => "_deg",
        "max_speed" => "_deg_s",
        "max_acceleration" => "_deg_s2",
        "max_torque" | "max_interaction" | "spasm.magnitude" => "_nm",
        "max_torque_rate" | "spasm.rate" => "_nm_s",
        _ => "",
    };
    let axis = e.axis.map_or(String::new(), |a| format!("[{a}]"));
    format!("{}{suffix}{axis}", e.field)
}

/// `e`'s reason in the file's units (degrees for angles).
fn reason(e: &ProfileError) -> String {
    let deg = degrees;
    let angular = e.field.contains("lower")
        || e.field.contains("upper")
        || matches!(e.field, "max_speed" | "max_acceleration");
    match e.problem {
        safety::Problem::NotFinite { value } => format!("{} is not a finite number", num(value)),
        safety::Problem::NotPositive { value } if angular => {
            format!("{} must be positive", deg(value))
        }
        safety::Problem::NotPositive { value } => format!("{} must be positive", num(value)),
        safety::Problem::Empty { lower, upper } => format!(
            "the lower end {}° is not below the upper end {}°",
            deg(lower),
            deg(upper)
        ),
        safety::Problem::SoftBeyondHard { soft, hard } => format!(
            "the soft limit {}° lies beyond the hard limit {}°",
            deg(soft),
            deg(hard)
        ),
        safety::Problem::BeyondWorkspace { value, workspace } => format!(
            "{}° lies beyond the robot's workspace box (±{}°, the scenario's `workspace`)",
            deg(value),
            deg(workspace)
        ),
        safety::Problem::NoRoomToStop { gap, needed } => format!(
            "{}° between the soft and hard limits is shorter than a stop from full speed, {}° \
             (max_speed²/(2·max_acceleration) plus max_speed times the torque's ramp \
             2·max_torque/max_torque_rate)",
            deg(gap),
            deg(needed)
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = include_str!("../../../scenarios/patients/example.toml");

    fn parse(text: &str) -> ProfileFile {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn the_example_profile_resolves_in_radians() {
        let workspace = Vec3::new(30.0, 40.0, 20.0).map(f64::to_radians);
        let p = parse(EXAMPLE).resolve(&workspace).unwrap();
        assert!((p.soft.upper.y - 30f64.to_radians()).abs() < 1e-15);
        assert!((p.max_speed.x - 60f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn a_refused_field_is_named_as_the_file_names_it_in_its_units() {
        let workspace = Vec3::new(30.0, 40.0, 20.0).map(f64::to_radians);
        let text = EXAMPLE.replace("upper_deg = [24, 35, 18]", "upper_deg = [24, 35, 25]");
        let e = parse(&text).resolve(&workspace).unwrap_err();
        assert_eq!(e.field, "hard.upper_deg[2]");
        assert_eq!(
            e.reason,
            "25° lies beyond the robot's workspace box (±20°, the scenario's `workspace`)"
        );
        let text = EXAMPLE.replace(
            "max_speed_deg_s = [60, 60, 60]",
            "max_speed_deg_s = [60, 0, 60]",
        );
        let e = parse(&text).resolve(&workspace).unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.reason.as_str()),
            ("max_speed_deg_s[1]", "0 must be positive")
        );
        assert!(toml::from_str::<ProfileFile>(&EXAMPLE.replace("[spasm]", "[spasms]")).is_err());
    }
}
