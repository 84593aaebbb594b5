//! The ranges a scenario file's numbers must lie in, beyond the rules between them.
//!
//! Each lies far beyond every shipped scenario and the physics of the robots a model file
//! admits (`rsp_model::model_file::bounds`: bodies up to 100 kg, 2 m from O, under up to
//! 100 m/s²), and keeps every number the simulation derives from them finite: a value
//! outside one is refused naming its field, the value and the range, where it would
//! otherwise reach the plant as a non-finite torque. `docs/scenario-file.md` lists them.

use rsp_model::problems::Range;

/// Largest simulated time [s]: a day (the tick limit binds first at the usual rates).
pub const DURATION_S: Range = Range::above(0.0, 86_400.0, "s", "a run is at most a day");

/// Control rates [Hz]: 1 Hz to 100 kHz, the span of real servo loops.
pub const CONTROL_RATE_HZ: Range = Range::closed(
    1.0,
    1e5,
    "Hz",
    "real servo loops run between 1 Hz and 100 kHz",
);

/// The largest torque anywhere in a scenario [N·m]: five times the gravity torque of the
/// heaviest body a model file admits (100 kg at 2 m under 100 m/s², 2·10⁴ N·m).
pub const MAX_TORQUE_NM: f64 = 1e5;

/// A signed torque [N·m] (a pulse, a sine's amplitude, an ankle's `F_r0`).
pub const TORQUE_NM: Range = Range::closed(
    -MAX_TORQUE_NM,
    MAX_TORQUE_NM,
    "N·m",
    "five times the gravity torque of the heaviest robot a model file admits",
);

/// The actuators' torque limit [N·m].
pub const TORQUE_LIMIT_NM: Range = Range::above(
    0.0,
    MAX_TORQUE_NM,
    "N·m",
    "five times the gravity torque of the heaviest robot a model file admits",
);

/// An amplitude or a phase [deg]: one turn either way.
pub const ANGLE_DEG: Range = Range::closed(-360.0, 360.0, "deg", "one turn either way");

/// A half-width of the workspace box [deg]: at most half a turn.
pub const WORKSPACE_DEG: Range = Range::above(
    0.0,
    180.0,
    "deg",
    "a half-width beyond half a turn covers every orientation",
);

/// The measured pose's quantum [deg]: zero (none) up to a degree, a coarse encoder's count.
pub const QUANTUM_DEG: Range = Range::closed(
    0.0,
    1.0,
    "deg",
    "an encoder coarser than a degree does not measure a rehabilitation motion",
);

/// A scale of the controllers' model (dimensionless).
pub const MODEL_SCALE: Range = Range::closed(
    0.01,
    100.0,
    "",
    "a model off by more than a factor of 100 is not an uncertain model of the robot",
);

/// A gain that must be positive (units per gain, docs/scenario-file.md): six orders of
/// magnitude either side of 1, where every default lies within 10⁻⁴ to 300. The smallest
/// keeps the boundary layers, which divide, from making torques overflow.
pub const POSITIVE_GAIN: Range = Range::closed(
    1e-6,
    1e6,
    "",
    "gains lie within six orders of magnitude of 1 (the defaults: 1e-4 to 300)",
);

/// A gain that may be zero.
pub const NON_NEGATIVE_GAIN: Range = Range::closed(
    0.0,
    1e6,
    "",
    "gains lie within six orders of magnitude of 1 (the defaults: 1e-4 to 300)",
);

/// The largest stiffness of an ankle or its model [N·m/deg]: 1000 N·m at 1°, where the
/// shipped ankle has 0.04 to 0.36.
pub const MAX_STIFFNESS_NM_PER_DEG: f64 = 1e3;

/// An ankle's stiffness [N·m/deg].
pub const ANKLE_STIFFNESS: Range = Range::above(
    0.0,
    MAX_STIFFNESS_NM_PER_DEG,
    "N·m/deg",
    "1000 N·m at 1° is beyond any ankle (the shipped one: 0.04 to 0.36)",
);

/// A stiffness of the controllers' linear model of the ankle [N·m/deg].
pub const LPM_STIFFNESS: Range = Range::closed(
    -MAX_STIFFNESS_NM_PER_DEG,
    MAX_STIFFNESS_NM_PER_DEG,
    "N·m/deg",
    "1000 N·m at 1° is beyond any ankle (the shipped one: 0.04 to 0.36)",
);

/// The width of the ankle's blend between its two stiffnesses [deg]; the model divides by
/// it.
pub const BLEND_DEG: Range = Range::closed(
    1e-3,
    90.0,
    "deg",
    "from a thousandth of a degree to a quarter turn",
);

/// The ankle's damping [N·m·s/deg].
pub const DAMPING_NM_S_PER_DEG: Range = Range::closed(
    0.0,
    100.0,
    "N·m·s/deg",
    "100 N·m at 1°/s is beyond any ankle (the shipped one: 0.005)",
);

/// Bouc–Wen `A` [N·m/deg] (its bound on the hysteresis torque is `A/(beta + gamma)`,
/// checked against [`MAX_TORQUE_NM`]).
pub const HYSTERESIS_A: Range = Range::closed(
    0.0,
    MAX_STIFFNESS_NM_PER_DEG,
    "N·m/deg",
    "a stiffness, as the ankle's (the shipped one: 0.1)",
);

/// Bouc–Wen `beta` and `gamma` [1/deg].
pub const HYSTERESIS_SHAPE: Range = Range::closed(
    0.0,
    1e3,
    "1/deg",
    "beyond, the loop closes within a thousandth of a degree (the shipped one: 0.125)",
);
