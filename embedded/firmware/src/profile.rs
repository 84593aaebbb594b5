//! The patient profile the image enforces: the example adult profile of
//! `scenarios/patients/example.toml`, in radians and SI units, as a firmware holds a
//! clinician's profile (a test of the main workspace, `rsp-experiment/tests/it/safety.rs`,
//! holds it to the file's values). A board reads its patient's profile from its own
//! configuration and hands it to [`crate::ControlLoop::new`].

use rsp_runtime::Vec3;
use rsp_runtime::safety::{Profile, Range, SpasmThresholds};

/// The workspace box the profile is validated in: docs/model.md §4's half-widths
/// `(30°, 40°, 20°)` [deg], the box the generated model is checked over.
pub const WORKSPACE_DEG: [f64; 3] = [30.0, 40.0, 20.0];

/// [`WORKSPACE_DEG`] in radians.
#[must_use]
pub fn workspace() -> Vec3 {
    degrees(WORKSPACE_DEG)
}

/// The example patient's profile: soft range ±20°, ±30°, ±15° and hard range ±24°, ±35°,
/// ±18° in `(phi, theta, psi)`, 60°/s, 1200°/s², 15 N·m, 2000 N·m/s, an interaction of
/// 6 N·m, a spasm beyond 4 N·m rising faster than 300 N·m/s.
#[must_use]
pub fn example() -> Profile {
    let range = |lower, upper| Range {
        lower: degrees(lower),
        upper: degrees(upper),
    };
    Profile {
        soft: range([-20.0, -30.0, -15.0], [20.0, 30.0, 15.0]),
        hard: range([-24.0, -35.0, -18.0], [24.0, 35.0, 18.0]),
        max_speed: degrees([60.0; 3]),
        max_acceleration: degrees([1200.0; 3]),
        max_torque: Vec3::repeat(15.0),
        max_torque_rate: Vec3::repeat(2000.0),
        max_interaction: Vec3::repeat(6.0),
        spasm: SpasmThresholds {
            magnitude: 4.0,
            rate: 300.0,
        },
    }
}

/// `deg` [deg] in radians, as the profile file's reader converts it.
fn degrees(deg: [f64; 3]) -> Vec3 {
    Vec3::from(deg).map(f64::to_radians)
}
