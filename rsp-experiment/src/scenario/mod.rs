//! Scenario files: a closed-loop experiment as data (docs/model.md §9) — trajectory, uncertainty,
//! measurement, noise, disturbance, controllers and their gains, duration and rates.
//!
//! [`read`] parses a file into its typed [`ScenarioFile`]; [`validate`] checks it and
//! resolves it into a runnable [`Scenario`]. Everything that changes a scenario (a
//! command-line override, a sensitivity variant) edits the `ScenarioFile` and goes through
//! `validate` again, so there is one validation path.

pub mod bounds;
mod compat;
mod estimate;
mod faults;
mod gains;
pub mod profile;
pub mod schema;

use std::path::{Path, PathBuf};

use rsp_runtime::Vec3;
use rsp_sim::{Disturbance, MeasurementModel, Pulse, Settings, Sine, Sinusoid, Trajectory};

pub use estimate::{CSV_BYTES_PER_ROW, Estimate, SECONDS_PER_PLANT_STEP};
pub use gains::Gains;
use rsp_model::bounded_read::TextError;
use rsp_model::model_file::{self, ModelFile, ModelFileError, Perturbation, Problem};
use rsp_model::params::ModelParams;
pub use rsp_model::problems::{NAME_RULE, valid_name};
use rsp_model::problems::{Problems, Range, num};
pub use schema::{ControllerKind, SCHEMA_VERSION, ScenarioFile};

/// The most control ticks one run may have: 10⁷ (at 4 substeps about 3 minutes of computing
/// per controller, [`SECONDS_PER_PLANT_STEP`]; 2.8 hours of simulated time at 1 kHz).
pub const MAX_TICKS: f64 = 1e7;

/// The most plant RK4 steps one run may have (ticks × substeps).
pub const MAX_PLANT_STEPS: f64 = 4e7;

/// The largest scenario file read [bytes].
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// The control rates [Hz] a scenario with `[safety]` may run at:
/// `rsp_runtime::safety::Settings::at_period`'s defaults hold there.
pub const SAFETY_RATE_HZ: std::ops::RangeInclusive<f64> = 500.0..=10_000.0;

/// The largest accepted relative noise amplitude: beyond the signal's own peak a
/// measurement no longer measures anything.
pub const MAX_RELATIVE_NOISE: f64 = 1.0;

impl ControllerKind {
    /// Table IV's controllers, in the order reports list them.
    pub const ALL: [ControllerKind; 4] = [Self::Stbc, Self::Ctc, Self::Smc, Self::SmcTde];

    /// The variants shown beside Table IV: the element-wise reading of the paper's law (a
    /// finding) and this project's integral-action STBC.
    pub const VARIANTS: [ControllerKind; 2] = [Self::StbcElementwise, Self::StbcIntegral];

    /// The ankle-compensating controllers (Table V).
    pub const RESISTANCE: [ControllerKind; 3] = [Self::StbcLpm, Self::StbcRlpm, Self::CtcRlpm];

    /// Every controller.
    pub const EVERY: [ControllerKind; 9] = [
        Self::Stbc,
        Self::Ctc,
        Self::Smc,
        Self::SmcTde,
        Self::StbcElementwise,
        Self::StbcIntegral,
        Self::StbcLpm,
        Self::StbcRlpm,
        Self::CtcRlpm,
    ];

    /// Whether it needs the scenario's `[lpm]`.
    pub fn needs_lpm(self) -> bool {
        Self::RESISTANCE.contains(&self)
    }

    /// The name in scenario files and results.
    pub fn name(self) -> &'static str {
        match self {
            Self::Stbc => "stbc",
            Self::Ctc => "ctc",
            Self::Smc => "smc",
            Self::SmcTde => "smc-tde",
            Self::StbcElementwise => "stbc-elementwise",
            Self::StbcIntegral => "stbc-integral",
            Self::StbcLpm => "stbc+lpm",
            Self::StbcRlpm => "stbc+rlpm",
            Self::CtcRlpm => "ctc+rlpm",
        }
    }

    /// The controller of that [`name`](Self::name), if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::EVERY.into_iter().find(|k| k.name() == name)
    }
}

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// The plant's (true) model.
    pub plant: ModelParams,
    /// The controllers' model.
    pub controller_model: ModelParams,
    /// Desired motion.
    pub trajectory: Trajectory,
    /// Joint-space disturbance.
    pub disturbance: Disturbance,
    /// The measurement's noise and quantisation.
    pub noise: NoiseSettings,
    /// Timing, measurement and limits.
    pub settings: Settings,
    /// Controllers to run.
    pub controllers: Vec<ControllerKind>,
    /// Their gains.
    pub gains: Gains,
    /// The plant's ankle, if any.
    pub ankle: Option<rsp_sim::Ankle>,
    /// The controllers' predictive model of it and the observer gain [1/s], if any.
    pub lpm: Option<(rsp_runtime::resistance::Lpm, f64)>,
    /// The patient's profile the safety supervisor enforces, if the scenario has one.
    pub safety: Option<rsp_runtime::safety::Profile>,
    /// The faults injected into every run.
    pub faults: Vec<rsp_sim::faults::Fault>,
    /// The file it was validated from, with its origin and base folder: what a variant
    /// edits before validating again.
    pub source: Source,
}

/// What the controllers' sensor adds to the true state (`[noise]`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoiseSettings {
    /// Uniform noise's amplitude relative to each signal's peak over the run.
    pub relative: f64,
    /// The generator's seed.
    pub seed: u64,
    /// The measured pose's quantum [rad]; zero for none.
    pub quantum: f64,
}

/// Where a scenario came from.
#[derive(Debug, Clone)]
pub struct Source {
    /// The typed file.
    pub file: ScenarioFile,
    /// What names it in messages.
    pub origin: String,
    /// The folder `plant_model` is relative to.
    pub base: PathBuf,
}

impl Scenario {
    /// The safety supervisor of the scenario's runs, enforcing its `[safety]` profile with
    /// the default settings at its control period; `None` without one.
    pub fn supervisor(&self) -> Option<rsp_runtime::safety::Supervisor> {
        use rsp_runtime::safety::{Settings, Supervisor};
        let settings = Settings::at_period(self.settings.period);
        self.safety
            .map(|profile| Supervisor::new(profile, settings))
    }

    /// The scenario with its file edited by `edit` and validated again (a variant for a
    /// sensitivity study or a command-line override).
    pub fn variant(&self, edit: impl FnOnce(&mut ScenarioFile)) -> Result<Scenario, ScenarioError> {
        let mut file = self.source.file.clone();
        edit(&mut file);
        validate(file, &self.source.origin, &self.source.base)
    }

    /// Number of control ticks of a run.
    pub fn ticks(&self) -> usize {
        self.settings.ticks()
    }
}

/// Why a scenario could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// Unreadable file.
    #[error("{origin}: cannot read the scenario file")]
    Io {
        /// The file.
        origin: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// Not TOML of the schema.
    #[error("{origin}: {message}")]
    Parse {
        /// The file.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// Parsed, but invalid.
    #[error("{origin}: invalid scenario:{}", problems.iter().map(|p| format!("\n  - {p}")).collect::<String>())]
    Invalid {
        /// The file.
        origin: String,
        /// Every problem.
        problems: Vec<Problem>,
    },
    /// A model file the scenario names: the plant's, or the controllers'.
    #[error("{origin}: `{field}`")]
    Model {
        /// The scenario file.
        origin: String,
        /// The field naming the model file (`plant_model`, `controller_model.model`).
        field: &'static str,
        /// The model file's error (naming that file).
        #[source]
        source: ModelFileError,
    },
}

/// Loads and validates the scenario at `path`.
pub fn load(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
    let (file, origin, base) = read(path)?;
    validate(file, &origin, &base)
}

/// Reads the scenario file at `path`: the typed file, its origin and its base folder.
pub fn read(path: impl AsRef<Path>) -> Result<(ScenarioFile, String, PathBuf), ScenarioError> {
    let path = path.as_ref();
    let origin = path.display().to_string();
    let text = read_text(path)?;
    let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
    Ok((parse_file(&text, &origin)?, origin, base))
}

/// The text of the scenario file at `path`: at most [`MAX_FILE_BYTES`], UTF-8.
pub fn read_text(path: &Path) -> Result<String, ScenarioError> {
    let origin = || path.display().to_string();
    rsp_model::bounded_read::read_bounded(path, MAX_FILE_BYTES).map_err(|e| match e {
        TextError::Io(source) => ScenarioError::Io {
            origin: origin(),
            source,
        },
        TextError::TooLarge { .. } => ScenarioError::Parse {
            origin: origin(),
            message: format!(
                "larger than {MAX_FILE_BYTES} bytes: not a scenario file (the shipped ones have about 1,200)"
            ),
        },
        other => ScenarioError::Parse {
            origin: origin(),
            message: other.to_string(),
        },
    })
}

/// Parses and validates scenario text; `origin` names it, `base` resolves `plant_model`.
pub fn parse(text: &str, origin: &str, base: &Path) -> Result<Scenario, ScenarioError> {
    validate(parse_file(text, origin)?, origin, base)
}

/// Parses scenario text into the typed file (version 1 or 2).
pub fn parse_file(text: &str, origin: &str) -> Result<ScenarioFile, ScenarioError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let parse_error = |e: toml::de::Error| ScenarioError::Parse {
        origin: origin.to_owned(),
        message: rsp_model::bounded_read::toml_error(text, &e),
    };
    let doc: toml::Table = toml::from_str(text).map_err(parse_error)?;
    let version = doc.get("schema").and_then(toml::Value::as_integer);
    if version == Some(1) {
        let problems = compat::v1_problems(&doc);
        if !problems.is_empty() {
            return Err(ScenarioError::Invalid {
                origin: origin.to_owned(),
                problems,
            });
        }
    }
    toml::from_str(text).map_err(parse_error)
}

/// Validates a typed scenario file and resolves it into a runnable scenario, or lists
/// every problem.
pub fn validate(file: ScenarioFile, origin: &str, base: &Path) -> Result<Scenario, ScenarioError> {
    let invalid = |problems| ScenarioError::Invalid {
        origin: origin.to_owned(),
        problems,
    };
    let mut p = Problems::default();
    p.check(
        file.schema == 1 || file.schema == SCHEMA_VERSION,
        "schema",
        format!(
            "unsupported scenario version {} (this build reads 1 and {SCHEMA_VERSION})",
            file.schema
        ),
    );
    p.file_name(&file.name);
    let timed = p.in_range("duration_s", file.duration_s, &bounds::DURATION_S)
        & p.in_range(
            "control_rate_hz",
            file.control_rate_hz,
            &bounds::CONTROL_RATE_HZ,
        );
    p.check(
        (1..=100).contains(&file.substeps),
        "substeps",
        format!("must be 1 to 100, got {}", file.substeps),
    );
    let period = 1.0 / file.control_rate_hz;
    let bounded = timed && p.run_size(file.duration_s, file.control_rate_hz, file.substeps);
    p.controllers(&file.controllers, file.lpm.is_some());
    if let Some(limit) = file.torque_limit_nm {
        p.in_range("torque_limit_nm", limit, &bounds::TORQUE_LIMIT_NM);
    }
    let trajectory = p.trajectory(&file.trajectory, period);
    let plant_rate = file.control_rate_hz * file.substeps as f64;
    let disturbance = p.disturbance(&file.disturbance, file.duration_s, plant_rate);
    let cm = file.controller_model.clone();
    let scale = &bounds::MODEL_SCALE;
    p.in_range("controller_model.inertia_scale", cm.inertia_scale, scale);
    p.in_range(
        "controller_model.kinematic_scale",
        cm.kinematic_scale,
        scale,
    );
    for (name, v) in cm.scales.named() {
        p.in_range(&format!("controller_model.scales.{name}"), v, scale);
    }
    p.non_negative("noise.relative_amplitude", file.noise.relative_amplitude);
    p.check(
        file.noise.relative_amplitude <= MAX_RELATIVE_NOISE,
        "noise.relative_amplitude",
        format!(
            "{} is more than the signal's own peak (the limit is {MAX_RELATIVE_NOISE}; 1e-4 is 0.01 %)",
            num(file.noise.relative_amplitude)
        ),
    );
    p.in_range(
        "noise.quantum_deg",
        file.noise.quantum_deg,
        &bounds::QUANTUM_DEG,
    );
    let w = file.workspace;
    for (name, v) in [
        ("phi_deg", w.phi_deg),
        ("theta_deg", w.theta_deg),
        ("psi_deg", w.psi_deg),
    ] {
        p.in_range(&format!("workspace.{name}"), v, &bounds::WORKSPACE_DEG);
    }
    let workspace = Vec3::new(w.phi_deg, w.theta_deg, w.psi_deg).map(f64::to_radians);
    let gains = gains::resolve(&mut p, &file.gains, period, file.schema);
    let ankle = file.ankle.map(|a| p.ankle(&a));
    let lpm = file.lpm.map(|l| p.lpm(&l));
    let faults = faults::resolve(&mut p, &file.faults, file.duration_s);
    if file.safety.is_some() {
        p.check(
            SAFETY_RATE_HZ.contains(&file.control_rate_hz),
            "safety",
            format!(
                "the supervisor's settings hold for control rates of {} to {} Hz (its \
                 observer's gain times the period well below 1, its pose-rate window a few \
                 milliseconds), not {} Hz",
                num(*SAFETY_RATE_HZ.start()),
                num(*SAFETY_RATE_HZ.end()),
                num(file.control_rate_hz)
            ),
        );
    }
    let safety = file.safety.as_ref().and_then(|spec| {
        profile::load(&base.join(&spec.profile), &spec.profile, &workspace)
            .map_err(|problem| p.push(problem.field, problem.reason))
            .ok()
    });
    if p.is_empty() && bounded {
        if let Some(problem) = safety.as_ref().and_then(|profile| {
            profile::first_violation(profile, &trajectory, file.duration_s, period)
        }) {
            p.push(problem.field, problem.reason);
        }
        let (peak, _) = trajectory.peaks(file.duration_s, period);
        if let Some(axis) = (0..3).find(|&i| peak[i] >= workspace[i]) {
            p.push(
                "trajectory",
                format!(
                    "the desired motion leaves the workspace box on axis {}",
                    ["phi", "theta", "psi"][axis]
                ),
            );
        }
    }
    p.into_result().map_err(invalid)?;
    let model_error = |field: &'static str| {
        move |source| ScenarioError::Model {
            origin: origin.to_owned(),
            field,
            source,
        }
    };
    // A model file the scenario names (`field`, relative to `base`), parsed, with its origin.
    let named_model =
        |field: &'static str, rel: &str| -> Result<(ModelFile, String), ScenarioError> {
            let path: PathBuf = base.join(rel);
            let text = model_file::read(&path).map_err(|e| match e {
                ModelFileError::Io { source, .. } => invalid(vec![Problem {
                    field: field.into(),
                    reason: format!("cannot read `{rel}` ({}): {source}", path.display()),
                }]),
                other => model_error(field)(other),
            })?;
            let origin = path.display().to_string();
            let parsed = model_file::parse(&text, &origin).map_err(model_error(field))?;
            Ok((parsed, origin))
        };
    let (plant_file, plant_origin) = match &file.plant_model {
        Some(rel) => named_model("plant_model", rel)?,
        None => (
            model_file::parse(model_file::DEFAULT_TEXT, model_file::DEFAULT_ORIGIN)
                .map_err(model_error("plant_model"))?,
            model_file::DEFAULT_ORIGIN.to_owned(),
        ),
    };
    // The controllers believe the plant's model file unless the scenario names another.
    let (believed_file, believed_origin) = match &cm.model {
        Some(rel) => {
            let (file, origin) = named_model("controller_model.model", rel)?;
            // Checked as a model of its own before it is perturbed.
            file.resolve().map_err(|problems| {
                model_error("controller_model.model")(ModelFileError::Invalid {
                    origin: origin.clone(),
                    problems,
                })
            })?;
            (file, origin)
        }
        None => (plant_file.clone(), plant_origin.clone()),
    };
    let plant = plant_file.resolve().map_err(|problems| {
        model_error("plant_model")(ModelFileError::Invalid {
            origin: plant_origin.clone(),
            problems,
        })
    })?;
    let perturbation = Perturbation {
        inertia_scale: cm.inertia_scale,
        kinematic_scale: cm.kinematic_scale,
        inertia_reading: cm.inertia_reading,
        kinematic_reading: cm.kinematic_reading,
        parts: cm.scales,
    };
    let perturbed = believed_file.perturbed(&perturbation).map_err(|problem| {
        invalid(vec![Problem {
            field: format!("controller_model (model {believed_origin})"),
            reason: problem.reason,
        }])
    })?;
    let controller_model = perturbed.resolve().map_err(|problems| {
        invalid(
            problems
                .into_iter()
                .map(|q| Problem {
                    field: format!("controller_model: {}", q.field),
                    reason: q.reason,
                })
                .collect(),
        )
    })?;
    let gains = gains.with_model(&controller_model).map_err(|e| {
        invalid(vec![Problem {
            field: "gains.smc-tde.mbar_scale".into(),
            reason: format!("the controller's model at home: {e}"),
        }])
    })?;
    Ok(Scenario {
        name: file.name.clone(),
        description: file.description.clone(),
        plant,
        controller_model,
        trajectory,
        disturbance,
        noise: NoiseSettings {
            relative: file.noise.relative_amplitude,
            seed: file.noise.seed,
            quantum: file.noise.quantum_deg.to_radians(),
        },
        settings: Settings {
            period,
            substeps: file.substeps,
            duration: file.duration_s,
            torque_limit: file.torque_limit_nm.map(Vec3::repeat),
            workspace,
            measurement: match file.measurement {
                schema::Measurement::PoseAndRate => MeasurementModel::PoseAndRate,
                schema::Measurement::PoseOnly => MeasurementModel::PoseOnly,
            },
        },
        controllers: file.controllers.clone(),
        gains,
        ankle,
        lpm,
        safety,
        faults,
        source: Source {
            file,
            origin: origin.to_owned(),
            base: base.to_path_buf(),
        },
    })
}

/// The checks of a scenario file's own fields, on the collector every input file shares.
trait ScenarioChecks {
    /// Refuses runs too long to compute, of a `duration` and `rate` within their ranges;
    /// true if the run's size is within the limits.
    fn run_size(&mut self, duration: f64, rate: f64, substeps: usize) -> bool;

    fn controllers(&mut self, kinds: &[ControllerKind], has_lpm: bool);

    fn ankle(&mut self, a: &schema::AnkleSpec) -> rsp_sim::Ankle;

    fn lpm(&mut self, l: &schema::LpmSpec) -> (rsp_runtime::resistance::Lpm, f64);

    /// The desired motion, for control period `period` [s].
    fn trajectory(&mut self, spec: &schema::TrajectorySpec, period: f64) -> Trajectory;

    /// The Bouc–Wen hysteresis torque's bound `A/(beta + gamma)` is a torque (for `A > 0`).
    fn hysteresis_bound(&mut self, a: &schema::AnkleSpec);

    /// A disturbance's interval must be finite, ordered, and overlap the run `[0, duration)`.
    fn interval(&mut self, field: &str, start: f64, end: f64, duration: f64);

    /// The disturbance of a run of `duration` [s] whose plant steps at `plant_rate` [Hz].
    fn disturbance(
        &mut self,
        spec: &schema::DisturbanceSpec,
        duration: f64,
        plant_rate: f64,
    ) -> Disturbance;
}

impl ScenarioChecks for Problems {
    fn run_size(&mut self, duration: f64, rate: f64, substeps: usize) -> bool {
        let ticks = (duration * rate).round();
        let steps = ticks * substeps as f64;
        if ticks < 1.0 {
            self.push(
                "duration_s",
                format!(
                    "{} s is shorter than one control period (1/{} s)",
                    num(duration),
                    num(rate)
                ),
            );
            false
        } else if ticks > MAX_TICKS {
            self.push(
                "duration_s",
                format!(
                    "{} s at {} Hz is {ticks:.3e} control ticks; the limit is {MAX_TICKS:.0e} per run",
                    num(duration),
                    num(rate)
                ),
            );
            false
        } else if steps > MAX_PLANT_STEPS {
            self.push(
                "substeps",
                format!(
                    "{ticks:.0} ticks × {substeps} substeps is {steps:.3e} plant steps; the limit is {MAX_PLANT_STEPS:.0e} per run"
                ),
            );
            false
        } else {
            true
        }
    }

    fn controllers(&mut self, kinds: &[ControllerKind], has_lpm: bool) {
        if kinds.is_empty() {
            let known: Vec<&str> = ControllerKind::EVERY.iter().map(|k| k.name()).collect();
            self.push(
                "controllers",
                format!("name at least one of {}", known.join(", ")),
            );
        }
        for (i, k) in kinds.iter().enumerate() {
            if kinds[..i].contains(k) {
                self.push(
                    format!("controllers[{i}]"),
                    format!("`{}` is listed twice", k.name()),
                );
            }
            if k.needs_lpm() && !has_lpm {
                self.push(
                    "lpm",
                    format!("controller `{}` needs an [lpm] table", k.name()),
                );
            }
        }
    }

    fn ankle(&mut self, a: &schema::AnkleSpec) -> rsp_sim::Ankle {
        let before = self.len();
        for (field, v, range) in [
            ("ankle.f_r0_nm", a.f_r0_nm, &bounds::TORQUE_NM),
            (
                "ankle.k_df_nm_per_deg",
                a.k_df_nm_per_deg,
                &bounds::ANKLE_STIFFNESS,
            ),
            (
                "ankle.k_pf_nm_per_deg",
                a.k_pf_nm_per_deg,
                &bounds::ANKLE_STIFFNESS,
            ),
            ("ankle.blend_deg", a.blend_deg, &bounds::BLEND_DEG),
            (
                "ankle.damping_nm_s_per_deg",
                a.damping_nm_s_per_deg,
                &bounds::DAMPING_NM_S_PER_DEG,
            ),
            (
                "ankle.hysteresis_a_nm_per_deg",
                a.hysteresis_a_nm_per_deg,
                &bounds::HYSTERESIS_A,
            ),
            (
                "ankle.hysteresis_beta_per_deg",
                a.hysteresis_beta_per_deg,
                &bounds::HYSTERESIS_SHAPE,
            ),
            (
                "ankle.hysteresis_gamma_per_deg",
                a.hysteresis_gamma_per_deg,
                &bounds::HYSTERESIS_SHAPE,
            ),
        ] {
            self.in_range(field, v, range);
        }
        if self.len() == before && a.hysteresis_a_nm_per_deg > 0.0 {
            self.hysteresis_bound(a);
        }
        rsp_sim::Ankle {
            f_r0: a.f_r0_nm,
            k_df: a.k_df_nm_per_deg,
            k_pf: a.k_pf_nm_per_deg,
            blend_deg: a.blend_deg,
            damping: a.damping_nm_s_per_deg,
            hysteresis_a: a.hysteresis_a_nm_per_deg,
            hysteresis_beta: a.hysteresis_beta_per_deg,
            hysteresis_gamma: a.hysteresis_gamma_per_deg,
        }
    }

    fn hysteresis_bound(&mut self, a: &schema::AnkleSpec) {
        let shape = a.hysteresis_beta_per_deg + a.hysteresis_gamma_per_deg;
        let bound = a.hysteresis_a_nm_per_deg / shape;
        self.check(
            shape > 0.0 && bound <= bounds::MAX_TORQUE_NM,
            "ankle.hysteresis_beta_per_deg",
            format!(
                "the hysteresis torque's bound A/(beta + gamma) is {} N·m, above {} N·m: \
                 beta + gamma must be larger",
                num(bound),
                num(bounds::MAX_TORQUE_NM)
            ),
        );
    }

    fn lpm(&mut self, l: &schema::LpmSpec) -> (rsp_runtime::resistance::Lpm, f64) {
        self.in_range("lpm.f_r0_nm", l.f_r0_nm, &bounds::TORQUE_NM);
        self.in_range(
            "lpm.k_df_nm_per_deg",
            l.k_df_nm_per_deg,
            &bounds::LPM_STIFFNESS,
        );
        self.in_range(
            "lpm.k_pf_nm_per_deg",
            l.k_pf_nm_per_deg,
            &bounds::LPM_STIFFNESS,
        );
        self.in_range("lpm.observer_gain", l.observer_gain, &bounds::POSITIVE_GAIN);
        // N·m/deg (Table V's unit, the file's) to N·m/rad: × 180/π.
        let lpm = rsp_runtime::resistance::Lpm {
            f_r0: l.f_r0_nm,
            k_df: l.k_df_nm_per_deg.to_degrees(),
            k_pf: l.k_pf_nm_per_deg.to_degrees(),
        };
        (lpm, l.observer_gain)
    }

    fn trajectory(&mut self, spec: &schema::TrajectorySpec, period: f64) -> Trajectory {
        let rate = 1.0 / period;
        if spec.ramp_s != 0.0 {
            self.in_range(
                "trajectory.ramp_s",
                spec.ramp_s,
                &Range::closed(
                    period,
                    bounds::DURATION_S.max,
                    "s",
                    "0 for none, else at least one control period: a shorter ramp is a step",
                ),
            );
        }
        let mut axes: [Vec<Sinusoid>; 3] = Default::default();
        for (i, t) in spec.terms.iter().enumerate() {
            let field = format!("trajectory.terms[{i}]");
            let angle = &bounds::ANGLE_DEG;
            self.in_range(&format!("{field}.amplitude_deg"), t.amplitude_deg, angle);
            self.in_range(
                &format!("{field}.frequency_hz"),
                t.frequency_hz,
                &Range::closed(
                    0.0,
                    0.5 * rate,
                    "Hz",
                    "at most half the control rate, or the controller could not follow it",
                ),
            );
            self.in_range(&format!("{field}.phase_deg"), t.phase_deg, angle);
            let term = Sinusoid {
                amplitude: t.amplitude_deg.to_radians(),
                frequency: t.frequency_hz,
                phase: t.phase_deg.to_radians(),
            };
            if let Some(axis) = axes.get_mut(t.axis.index()) {
                axis.push(term);
            }
        }
        Trajectory {
            ramp: spec.ramp_s,
            axes,
        }
    }

    /// A disturbance's interval must be finite, ordered, and overlap the run `[0, duration)`.
    fn interval(&mut self, field: &str, start: f64, end: f64, duration: f64) {
        let time = Range::closed(0.0, bounds::DURATION_S.max, "s", "a run is at most a day");
        let start_ok = self.in_range(&format!("{field}.start_s"), start, &time);
        if !(self.in_range(&format!("{field}.end_s"), end, &time) && start_ok) {
            return;
        }
        if start >= end {
            self.push(
                field,
                format!("needs start_s < end_s, got {} and {}", num(start), num(end)),
            );
        } else if start >= duration {
            self.push(
                field,
                format!(
                    "starts at {} s, outside the run [0, {}) s: it would never act",
                    num(start),
                    num(duration)
                ),
            );
        }
    }

    fn disturbance(
        &mut self,
        spec: &schema::DisturbanceSpec,
        duration: f64,
        plant_rate: f64,
    ) -> Disturbance {
        let torque = &bounds::TORQUE_NM;
        let mut d = Disturbance::default();
        for (i, p) in spec.pulses.iter().enumerate() {
            let field = format!("disturbance.pulses[{i}]");
            self.check(
                (1..=3).contains(&p.joint),
                &format!("{field}.joint"),
                format!("must be 1, 2 or 3, got {}", p.joint),
            );
            self.in_range(&format!("{field}.torque_nm"), p.torque_nm, torque);
            self.interval(&field, p.start_s, p.end_s, duration);
            d.pulses.push(Pulse {
                joint: p.joint.saturating_sub(1),
                start: p.start_s,
                end: p.end_s,
                torque: p.torque_nm,
            });
        }
        for (i, s) in spec.sines.iter().enumerate() {
            let field = format!("disturbance.sines[{i}]");
            self.in_range(&format!("{field}.amplitude_nm"), s.amplitude_nm, torque);
            self.in_range(
                &format!("{field}.frequency_hz"),
                s.frequency_hz,
                &Range::closed(
                    0.0,
                    0.5 * plant_rate,
                    "Hz",
                    "at most half the plant's step rate (control_rate_hz × substeps), which would alias it",
                ),
            );
            for (j, phase) in s.phase_deg.iter().enumerate() {
                self.in_range(
                    &format!("{field}.phase_deg[{j}]"),
                    *phase,
                    &bounds::ANGLE_DEG,
                );
            }
            self.interval(&field, s.start_s, s.end_s, duration);
            d.sines.push(Sine {
                amplitude: s.amplitude_nm,
                frequency: s.frequency_hz,
                phases: Vec3::from(s.phase_deg.map(f64::to_radians)),
                start: s.start_s,
                end: s.end_s,
            });
        }
        d
    }
}
