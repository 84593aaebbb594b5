//! The scenario file's serde schema (format version 2; version-1 files are read where they
//! mean the same, see [`super::compat`]). Units are in the field names; degrees only where
//! a name ends in `_deg`. Every table denies unknown fields, and names (controllers, axes,
//! readings) are enums, so a misspelling fails at load naming the field. Prose:
//! `docs/scenario-file.md`.

use serde::{Deserialize, Serialize};

/// The version of the scenario format this build writes and reads in full.
pub const SCHEMA_VERSION: u32 = 2;

/// A whole scenario.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Format version.
    pub schema: u32,
    /// Name used in results and in output file names (`table4-upper`, …): see
    /// [`rsp_model::problems::NAME_RULE`].
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The plant's model file, relative to the scenario file; default: the built-in
    /// default robot.
    #[serde(default)]
    pub plant_model: Option<String>,
    /// Run length [s].
    pub duration_s: f64,
    /// Controller rate [Hz].
    #[serde(default = "defaults::control_rate_hz")]
    pub control_rate_hz: f64,
    /// Plant RK4 steps per control period.
    #[serde(default = "defaults::substeps")]
    pub substeps: usize,
    /// Controllers to run.
    pub controllers: Vec<ControllerKind>,
    /// Actuator torque limit [N·m], the same on every joint; none if absent.
    #[serde(default)]
    pub torque_limit_nm: Option<f64>,
    /// What the controllers measure.
    #[serde(default)]
    pub measurement: Measurement,
    /// The desired motion.
    pub trajectory: TrajectorySpec,
    /// The controllers' model (uncertainty); exact if absent.
    #[serde(default)]
    pub controller_model: ControllerModel,
    /// Measurement noise; none if absent.
    #[serde(default)]
    pub noise: NoiseSpec,
    /// Joint-space disturbance; none if absent.
    #[serde(default)]
    pub disturbance: DisturbanceSpec,
    /// The workspace box; leaving it ends a run as unstable.
    #[serde(default)]
    pub workspace: WorkspaceSpec,
    /// Gain overrides per controller family (defaults: `docs/scenario-file.md`).
    #[serde(default)]
    pub gains: GainsSpec,
    /// The plant's actual ankle; none if absent.
    #[serde(default)]
    pub ankle: Option<AnkleSpec>,
    /// The controllers' linear predictive model of the ankle (Table V's cases); needed by
    /// the compensated controllers (`stbc+lpm`, `stbc+rlpm`, `ctc+rlpm`).
    #[serde(default)]
    pub lpm: Option<LpmSpec>,
    /// The safety supervisor between the controllers and the motors; none if absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety: Option<SafetySpec>,
    /// Faults injected into every run (docs/safety.md); none if absent.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<FaultSpec>,
}

/// What goes wrong in a [`FaultSpec`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultName {
    /// The sensor repeats its reading.
    Freeze,
    /// One tick's pose off by `size_deg` on `axis`.
    Spike,
    /// The pose on `axis` reads NaN.
    Nan,
    /// The pose on `axis` drifts at `rate_deg_s`.
    Drift,
    /// `actuator` gives no torque.
    Lost,
    /// `actuator` keeps its torque of the start.
    Stuck,
    /// `actuator` gives its torque reversed.
    Reversed,
    /// Every actuator saturates at `limit_nm`.
    Saturation,
    /// The ankle's resistance pulses up to `peak_nm`, `frequency_hz` pulses a second.
    Spasm,
    /// The control loop misses its ticks.
    Late,
    /// The reference moves `offset_deg` beyond its own on `axis` over 1 s.
    Reference,
}

/// One injected fault over `[start_s, end_s)`, with the parameters its kind takes (and no
/// others).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// What goes wrong.
    pub kind: FaultName,
    /// When it starts [s].
    pub start_s: f64,
    /// When it ends [s]; never if absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_s: Option<f64>,
    /// The axis (`spike`, `nan`, `drift`, `reference`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Axis>,
    /// The actuator, 1 to 3 (`lost`, `stuck`, `reversed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<usize>,
    /// The spike [deg].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size_deg: Option<f64>,
    /// The drift rate [deg/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_deg_s: Option<f64>,
    /// The saturation [N·m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit_nm: Option<f64>,
    /// The spasm's peak [N·m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_nm: Option<f64>,
    /// The spasm's pulses per second [Hz].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    /// The reference's offset [deg].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_deg: Option<f64>,
}

/// The safety supervisor (docs/safety.md).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SafetySpec {
    /// The patient-profile file, relative to the scenario file.
    pub profile: String,
}

/// A controller, by its name in scenario files, on the command line and in results.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, Serialize)]
pub enum ControllerKind {
    /// The paper's self-tuning backstepping controller ("PC", docs/model.md §8).
    #[serde(rename = "stbc")]
    Stbc,
    /// Computed torque.
    #[serde(rename = "ctc")]
    Ctc,
    /// Sliding mode with a boundary layer.
    #[serde(rename = "smc")]
    Smc,
    /// Sliding mode with time-delay estimation and an adaptive switching gain.
    #[serde(rename = "smc-tde")]
    SmcTde,
    /// The STBC read element-wise (`eta_hat ⊙ sat(h)`): a finding, not the paper's law.
    #[serde(rename = "stbc-elementwise")]
    StbcElementwise,
    /// This project's integral-action reconstruction of the STBC.
    #[serde(rename = "stbc-integral")]
    StbcIntegral,
    /// STBC with the ankle's linear predictive model subtracted.
    #[serde(rename = "stbc+lpm")]
    StbcLpm,
    /// STBC with the RLPM: LPM plus the momentum observer's residual.
    #[serde(rename = "stbc+rlpm")]
    StbcRlpm,
    /// CTC with the RLPM.
    #[serde(rename = "ctc+rlpm")]
    CtcRlpm,
}

/// What the controllers measure every period (docs/model.md §9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
pub enum Measurement {
    /// `x` and `xdot`, each with its own noise (the default).
    #[default]
    #[serde(rename = "pose-and-rate")]
    PoseAndRate,
    /// `x` only (with noise); `xdot` is its backward difference over the period, as an
    /// encoder-based controller has it.
    #[serde(rename = "pose-only")]
    PoseOnly,
}

impl Measurement {
    /// The name in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            Self::PoseAndRate => "pose-and-rate",
            Self::PoseOnly => "pose-only",
        }
    }
}

/// The platform axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Rotation about x (inversion/eversion).
    Phi,
    /// About y (dorsiflexion/plantarflexion).
    Theta,
    /// About z (adduction/abduction).
    Psi,
}

impl Axis {
    /// 0, 1, 2.
    pub fn index(self) -> usize {
        match self {
            Self::Phi => 0,
            Self::Theta => 1,
            Self::Psi => 2,
        }
    }
}

/// The plant's ankle (`rsp_sim::Ankle`).
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AnkleSpec {
    /// Resistance at theta = 0 [N·m].
    pub f_r0_nm: f64,
    /// Dorsiflexion stiffness [N·m/deg].
    pub k_df_nm_per_deg: f64,
    /// Plantarflexion stiffness [N·m/deg].
    pub k_pf_nm_per_deg: f64,
    /// Width of the blend between them [deg].
    pub blend_deg: f64,
    /// Damping [N·m·s/deg].
    pub damping_nm_s_per_deg: f64,
    /// Bouc–Wen `A` [N·m/deg].
    pub hysteresis_a_nm_per_deg: f64,
    /// Bouc–Wen `beta` [1/deg].
    pub hysteresis_beta_per_deg: f64,
    /// Bouc–Wen `gamma` [1/deg].
    pub hysteresis_gamma_per_deg: f64,
}

/// The linear predictive model and the observer's gain.
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LpmSpec {
    /// `F_r0` [N·m].
    pub f_r0_nm: f64,
    /// `K_df` [N·m/deg].
    pub k_df_nm_per_deg: f64,
    /// `K_pf` [N·m/deg].
    pub k_pf_nm_per_deg: f64,
    /// The momentum observer's gain `K` [1/s] (the paper: 50).
    #[serde(default = "defaults::observer_gain")]
    pub observer_gain: f64,
}

/// `x_d,i(t) = s(t) Σ terms on axis i`, with a smooth start over `ramp_s`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// Smooth-start duration [s] (docs/model.md §9: 2 s).
    pub ramp_s: f64,
    /// Sinusoidal terms.
    pub terms: Vec<TermSpec>,
}

/// One sinusoidal term of one axis.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TermSpec {
    /// The axis.
    pub axis: Axis,
    /// Amplitude [deg].
    pub amplitude_deg: f64,
    /// Frequency [Hz].
    pub frequency_hz: f64,
    /// Phase [deg].
    #[serde(default)]
    pub phase_deg: f64,
}

/// The controllers' model: a model file (the plant's by default) and its uncertainty
/// (docs/model.md §8).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerModel {
    /// The model file the controllers believe, relative to the scenario file (an
    /// identified one, say); default: the plant's. The scales below multiply it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    /// Scale of the inertia parameters (see `inertia_reading`).
    #[serde(default = "defaults::one")]
    pub inertia_scale: f64,
    /// Scale of alpha1, alpha2, gamma and eta_i (see `kinematic_reading`).
    #[serde(default = "defaults::one")]
    pub kinematic_scale: f64,
    /// Which inertia parameters the scale applies to.
    #[serde(default)]
    pub inertia_reading: InertiaReading,
    /// How the kinematic scale applies to the azimuths eta_i.
    #[serde(default)]
    pub kinematic_reading: KinematicReading,
    /// Each quantity's own scale, multiplied with the two above (all 1 if absent).
    #[serde(default, skip_serializing_if = "PartScales::is_exact")]
    pub scales: PartScales,
}

impl Default for ControllerModel {
    fn default() -> Self {
        Self {
            model: None,
            inertia_scale: 1.0,
            kinematic_scale: 1.0,
            inertia_reading: InertiaReading::default(),
            kinematic_reading: KinematicReading::default(),
            scales: PartScales::EXACT,
        }
    }
}

pub use rsp_model::model_file::{InertiaReading, KinematicReading, PartScales};

/// Uniform measurement noise on x and xdot.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Amplitude relative to each signal's peak over the run (docs/model.md §8: 1e-4 = 0.01 %).
    #[serde(default)]
    pub relative_amplitude: f64,
    /// Seed of the generator.
    #[serde(default)]
    pub seed: u64,
    /// The measured pose's quantum per axis [deg] (an encoder's resolution in task space);
    /// 0 for none.
    #[serde(default)]
    pub quantum_deg: f64,
}

/// Joint-space disturbance torques.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Rectangular pulses.
    #[serde(default)]
    pub pulses: Vec<PulseSpec>,
    /// Sines on every joint.
    #[serde(default)]
    pub sines: Vec<SineSpec>,
}

/// A rectangular pulse.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PulseSpec {
    /// Joint, 1-based.
    pub joint: usize,
    /// Start [s].
    pub start_s: f64,
    /// End [s].
    pub end_s: f64,
    /// Torque [N·m].
    pub torque_nm: f64,
}

/// A sine on every joint.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SineSpec {
    /// Amplitude [N·m].
    pub amplitude_nm: f64,
    /// Frequency [Hz].
    pub frequency_hz: f64,
    /// Phase of each joint [deg].
    #[serde(deserialize_with = "rsp_model::exact_length::array")]
    pub phase_deg: [f64; 3],
    /// Start [s].
    pub start_s: f64,
    /// End [s].
    pub end_s: f64,
}

/// The workspace box (docs/model.md §4's by default).
#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WorkspaceSpec {
    /// Half-width in phi [deg].
    pub phi_deg: f64,
    /// Half-width in theta [deg].
    pub theta_deg: f64,
    /// Half-width in psi [deg].
    pub psi_deg: f64,
}

impl Default for WorkspaceSpec {
    fn default() -> Self {
        Self {
            phi_deg: 30.0,
            theta_deg: 40.0,
            psi_deg: 20.0,
        }
    }
}

/// Gain overrides, one table per controller family; each absent gain keeps its default.
/// `[gains.stbc]` sets the paper's law wherever it runs (`stbc`, `stbc-elementwise`,
/// `stbc+lpm`, `stbc+rlpm`), `[gains.ctc]` also `ctc+rlpm`.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GainsSpec {
    /// The paper's STBC.
    #[serde(default)]
    pub stbc: Option<StbcGainsSpec>,
    /// The integral-action STBC.
    #[serde(default, rename = "stbc-integral")]
    pub stbc_integral: Option<StbcIntegralGainsSpec>,
    /// CTC.
    #[serde(default)]
    pub ctc: Option<PdGainsSpec>,
    /// SMC.
    #[serde(default)]
    pub smc: Option<SmcGainsSpec>,
    /// SMC + TDE.
    #[serde(default, rename = "smc-tde")]
    pub smc_tde: Option<SmcTdeGainsSpec>,
}

/// `Kp`, `Kd`.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PdGainsSpec {
    /// `Kp` [1/s²].
    pub kp: Option<f64>,
    /// `Kd` [1/s].
    pub kd: Option<f64>,
}

/// The paper's STBC (docs/model.md §8).
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StbcGainsSpec {
    /// `Kp` [1/s²].
    pub kp: Option<f64>,
    /// `Kd` [1/s].
    pub kd: Option<f64>,
    /// Adaptation gain `Ga` [1/s].
    pub ga: Option<f64>,
    /// `B` [1/s].
    pub b: Option<f64>,
    /// `Upsilon` [1/s²].
    pub upsilon: Option<f64>,
    /// Boundary of the norm switch `epsilon`, in the unit of `h = P^T zbar` [rad/s²].
    pub epsilon: Option<f64>,
}

/// The integral-action STBC (this project's).
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StbcIntegralGainsSpec {
    /// `Kp` [1/s²].
    pub kp: Option<f64>,
    /// `Kd` [1/s].
    pub kd: Option<f64>,
    /// Adaptation gain `Ga` [1/s].
    pub ga: Option<f64>,
    /// `B` [1/s].
    pub b: Option<f64>,
    /// `Upsilon` [1/s²].
    pub upsilon: Option<f64>,
    /// Leakage (sigma-modification) [dimensionless].
    pub leakage: Option<f64>,
}

/// SMC.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SmcGainsSpec {
    /// `Kp` [1/s²].
    pub kp: Option<f64>,
    /// `Kd` [1/s].
    pub kd: Option<f64>,
    /// Sliding surface `A` [1/s].
    pub a: Option<f64>,
    /// Switching gain `gamma` [rad/s²].
    pub gamma: Option<f64>,
    /// Boundary layer `Phi` [rad/s].
    pub boundary_layer: Option<f64>,
}

/// SMC + TDE.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SmcTdeGainsSpec {
    /// `Kp` [1/s²].
    pub kp: Option<f64>,
    /// `Kd` [1/s].
    pub kd: Option<f64>,
    /// Sliding surface `A` [1/s].
    pub a: Option<f64>,
    /// `Mbar = mbar_scale · Ĥ(home)`, `Ĥ` the controller's model [dimensionless].
    pub mbar_scale: Option<f64>,
    /// Boundary layer `Phi` [rad/s].
    pub boundary_layer: Option<f64>,
    /// Adaptive switching gain: growth rate `Kbar` [1/s²].
    pub switching_rate: Option<f64>,
    /// Adaptive switching gain: the vicinity of the sliding manifold [rad/s].
    pub switching_vicinity: Option<f64>,
    /// Adaptive switching gain: floor `mu` and initial value [rad/s²].
    pub switching_floor: Option<f64>,
}

mod defaults {
    pub fn control_rate_hz() -> f64 {
        1000.0
    }

    pub fn substeps() -> usize {
        4
    }

    pub fn one() -> f64 {
        1.0
    }

    pub fn observer_gain() -> f64 {
        50.0
    }
}
