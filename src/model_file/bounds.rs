//! The bounds a model file's numbers must keep, beyond the rules of geometry.
//!
//! The plausibility bounds lie far beyond both shipped robots and the geometry-change
//! fixture (masses 0.37–0.61 kg, centres of mass 0.08–0.22 m from O, principal moments
//! up to 7e-3 kg·m², radii of gyration up to 0.12 m, |g| ≈ 9.81 m/s²; `tests/it/model_file.rs`
//! checks the margins) and below the same numbers written in the usual wrong unit (g, mm,
//! g·mm² or kg·mm², mm/s²). A value beyond one is refused with the slip it most likely is.
//! `docs/model-file.md` lists them.

use crate::problems::Range;

/// Largest mass [kg]: any body over 100 g written in grams is refused.
pub const MAX_MASS_KG: f64 = 100.0;
/// Smallest mass [kg]: a milligram.
pub const MIN_MASS_KG: f64 = 1e-6;
/// Largest distance of a centre of mass from O [m]: one more than 2 mm from O written in
/// millimetres is refused.
pub const MAX_COM_M: f64 = 2.0;
/// Largest principal moment of inertia [kg·m²]: every shipped tensor written in kg·mm²
/// or g·mm² is refused.
pub const MAX_INERTIA_KG_M2: f64 = 100.0;
/// Largest radius of gyration `sqrt(I_max / m)` [m], as for the centre of mass: catches
/// tensors written in kg·cm² or g·m².
pub const MAX_GYRATION_M: f64 = 2.0;
/// Largest `|g|` [m/s²]: ten times the Earth's.
pub const MAX_GRAVITY_M_S2: f64 = 100.0;

/// A joint's viscous friction coefficient [N·m·s/rad]: non-negative (friction takes
/// energy out) and at most 100, beyond any motor this robot carries.
pub const VISCOUS_FRICTION: Range = Range::closed(
    0.0,
    100.0,
    "N·m·s/rad",
    "friction takes energy out, and no joint of an ankle robot has more",
);
/// A joint's Coulomb friction torque [N·m], as [`VISCOUS_FRICTION`].
pub const COULOMB_FRICTION: Range = Range::closed(
    0.0,
    100.0,
    "N·m",
    "friction takes energy out, and no joint of an ankle robot has more",
);
/// The Coulomb smoothing rate [rad/s]: positive, and at most 1 rad/s (57°/s), beyond
/// which the "Coulomb" torque is a viscous one.
pub const COULOMB_RATE: Range = Range::above(
    0.0,
    1.0,
    "rad/s",
    "tanh(thetadot / rate) must turn within a small joint rate",
);

/// Largest `|eta_i|` [deg]: one turn either way.
pub const MAX_ABS_AZIMUTH_DEG: f64 = 360.0;

/// Smallest accepted `min_abs_j_theta` and `min_abs_cos_theta`: below it the checks would
/// pass poses whose Jacobians are singular to rounding, and their numbers would be noise.
pub const MIN_THRESHOLD: f64 = 1e-6;
/// Largest accepted `max_cond_j_x`, for the same reason.
pub const MAX_COND_THRESHOLD: f64 = 1e6;

/// Largest length of `name`, which names the generated files and modules.
pub const MAX_NAME_LEN: usize = 64;
