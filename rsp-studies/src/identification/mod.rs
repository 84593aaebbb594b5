//! `rspm validate-identification`: identification checked against a truth the fit never
//! sees (docs/identification.md, "Validated").
//!
//! The "real robot" is `scenarios/identification/robot.toml`, the default robot with its
//! bodies off by up to a quarter and joint friction. It tracks the designed excitation
//! (`excite.toml`) and another motion (`held-out.toml`) under CTC believing the nominal
//! model, at each measurement noise level with an encoder's quantisation; each log holds
//! only what the controller measured and the torques it sent. Each plant's log of the
//! excitation is identified from the nominal model; the held-out log gives the torque
//! prediction error of the nominal, the identified and the true model. Then Table IV's
//! upper-bound motion runs on the real robot with CTC and STBC believing each of them.
//! Last, the patient's ankle ([`ankle`]): its stiffness from the momentum observer in
//! Table V's four cases.
//!
//! The plants: rsp-sim (this project's RK4 of the numeric reference), and any other whose
//! logs a manifest names ([`PlantLogs`]): `examples/python/identification_mujoco.py`
//! writes MuJoCo's.

pub mod ankle;
mod report;

use std::path::{Path, PathBuf};

use nalgebra::DVector;
use rsp_experiment::output::Staged;
use rsp_experiment::run::{self, Job};
use rsp_experiment::scenario::{self, ControllerKind, Scenario};
use rsp_identify::log::RobotLog;
use rsp_identify::{Identification, Options, identify, model_out, prediction_error};
use rsp_model::ModelParams;
use rsp_model::model_file::{self, ModelFile};
use serde::{Deserialize, Serialize};

pub use report::markdown;

use crate::error::Error;

/// The measurement noise levels, relative to each signal's peak: none, then 0.01 % to
/// 0.1 %.
pub const NOISE_LEVELS: [f64; 4] = [0.0, 1e-4, 3e-4, 1e-3];

/// A 16-bit encoder's count over a turn [deg]: the measured pose's quantum wherever there
/// is noise.
pub const QUANTUM_DEG: f64 = 360.0 / 65_536.0;

/// The noise's seed for the excitation; the held-out motion's is the next.
pub const SEED: u64 = 2024;

/// The controllers of the tracking comparison.
pub const TRACKING: [ControllerKind; 2] = [ControllerKind::Stbc, ControllerKind::Ctc];

/// One noise level's logs of a plant: what a manifest lists.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LoggedLevel {
    /// The noise relative to each signal's peak.
    pub noise: f64,
    /// The measured pose's quantum [deg].
    pub quantum_deg: f64,
    /// The excitation's log, relative to the manifest.
    pub excite: String,
    /// The held-out motion's log, relative to the manifest.
    pub held_out: String,
}

/// A plant's logs (`manifest.json`): its name and a log pair per noise level.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantLogs {
    /// The plant's name in the tables (`MuJoCo 3.17.0`).
    pub plant: String,
    /// Its logs.
    pub levels: Vec<LoggedLevel>,
}

/// One identification: a plant at a noise level.
#[derive(Debug, Clone)]
pub struct Case {
    /// The plant's name.
    pub plant: String,
    /// The noise relative to each signal's peak.
    pub noise: f64,
    /// The measured pose's quantum [deg].
    pub quantum_deg: f64,
    /// The identification from the excitation's log.
    pub identification: Identification,
    /// The true robot's base parameters, in the identification's order.
    pub truth: DVector<f64>,
    /// The held-out log's torque NRMSE per joint of the nominal, the identified and the
    /// true model.
    pub held_out: [[f64; 3]; 3],
}

impl Case {
    /// The largest error of an estimated base parameter, relative to the largest true one.
    pub fn worst_error(&self) -> f64 {
        let largest = self.truth.amax();
        (&self.identification.estimate.values - &self.truth).amax() / largest
    }

    /// The largest error relative to its own σ.
    pub fn worst_in_sigma(&self) -> f64 {
        let e = &self.identification.estimate;
        (0..e.values.len())
            .map(|k| (e.values[k] - self.truth[k]).abs() / e.sigma[k])
            .fold(0.0, f64::max)
    }
}

/// One tracking run of Table IV's upper-bound motion on the real robot.
#[derive(Debug, Clone, Serialize)]
pub struct Tracking {
    /// What the controllers believe: `nominal`, `identified (<plant>, <noise>)`, `true`.
    pub believed: String,
    /// The controller's name.
    pub controller: &'static str,
    /// Max `|e_x|` [deg], `None` if the run went unstable.
    pub max_err_deg: Option<f64>,
    /// Mean `|e_x|` [deg].
    pub mean_err_deg: Option<f64>,
}

/// The study's results.
#[derive(Debug, Clone)]
pub struct Validation {
    /// Every identification, rsp-sim's first, by noise level.
    pub cases: Vec<Case>,
    /// The tracking runs.
    pub tracking: Vec<Tracking>,
    /// Table V's four cases' ankles.
    pub ankle: Vec<ankle::AnkleCase>,
}

/// Where the study reads its inputs.
#[derive(Debug, Clone)]
pub struct Inputs {
    /// `scenarios/identification/`: `robot.toml`, `excite.toml`, `held-out.toml`.
    pub dir: PathBuf,
    /// Other plants' manifests.
    pub manifests: Vec<PathBuf>,
}

/// The robot a plant's log of `scenario` stands for: the measured pose and rates and the
/// sent torques of its run under its controller, at `noise` with the quantum.
fn rsp_sim_log(scenario: &Scenario, noise: f64, seed: u64) -> Result<RobotLog, Error> {
    let noisy = scenario.variant(|f| {
        f.noise.relative_amplitude = noise;
        f.noise.seed = seed;
        f.noise.quantum_deg = quantum_at(noise);
    })?;
    let controller = noisy
        .controllers
        .first()
        .copied()
        .unwrap_or(ControllerKind::Ctc);
    let mut log = RobotLog {
        t: Vec::new(),
        x: Vec::new(),
        xdot: Some(Vec::new()),
        coordinates: rsp_identify::log::Coordinates::Task,
        tau: Vec::new(),
        file: format!("{} (rsp-sim, noise {noise})", noisy.name),
        sha256: String::new(),
    };
    let result = run::run_observed(Job::new(&noisy, controller), |s| {
        log.t.push(s.t);
        log.x.push(s.measured.x);
        if let Some(rates) = log.xdot.as_mut() {
            rates.push(s.measured.xdot);
        }
        log.tau.push(s.tau);
    })
    .map_err(rsp_experiment::Error::from)?;
    if !result.stable() {
        return Err(Error::Invalid(format!(
            "{}: the run went unstable ({:?})",
            noisy.name, result.outcome
        )));
    }
    Ok(log)
}

/// The identification of `excite` and the held-out prediction errors on `held_out`.
fn case(
    plant: &str,
    (noise, quantum_deg): (f64, f64),
    (excite, held_out): (&RobotLog, &RobotLog),
    nominal: &ModelParams,
    truth: &ModelParams,
) -> Result<Case, Error> {
    let options = Options::default();
    let context =
        |e: rsp_identify::IdentifyError| Error::Invalid(format!("{plant}, noise {noise}: {e}"));
    let identification = identify(excite, nominal, &options).map_err(context)?;
    // In the task space once, by the nominal model's kinematics (the three models share it).
    let held_out = held_out.in_task_space(nominal).map_err(context)?;
    let held = |robot: &ModelParams| prediction_error(robot, &held_out, &options).map_err(context);
    Ok(Case {
        plant: plant.to_owned(),
        noise,
        quantum_deg,
        truth: identification.base.values(&truth.standard_parameters()),
        held_out: [
            held(nominal)?,
            held(&identification.identified)?,
            held(truth)?,
        ],
        identification,
    })
}

/// `e` with its causes, `: `-separated.
fn chain(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(cause) = source {
        text.push_str(&format!(": {cause}"));
        source = cause.source();
    }
    text
}

/// The plant logs of the manifest at `path`, read and checked: a name, at least one level,
/// each level's noise in [0, 1] and its quantum in [0, 1]°.
fn manifest_logs(path: &Path) -> Result<(PlantLogs, Vec<(RobotLog, RobotLog)>), Error> {
    let invalid = |what: String| Error::Invalid(format!("{}: {what}", path.display()));
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        context: format!("reading the plant manifest {}", path.display()),
        source,
    })?;
    let logs: PlantLogs =
        serde_json::from_str(&text).map_err(|e| invalid(format!("not a plant manifest ({e})")))?;
    if logs.plant.trim().is_empty() || logs.levels.is_empty() {
        return Err(invalid(
            "a manifest names its plant and lists at least one level".into(),
        ));
    }
    if let Some(l) = logs
        .levels
        .iter()
        .find(|l| !((0.0..=1.0).contains(&l.noise) && (0.0..=1.0).contains(&l.quantum_deg)))
    {
        return Err(invalid(format!(
            "a level's noise ({}) and quantum ({}°) must each lie in [0, 1]",
            l.noise, l.quantum_deg
        )));
    }
    let base = path.parent().unwrap_or(Path::new(""));
    let read = |name: &str| RobotLog::read(&base.join(name)).map_err(|e| invalid(chain(&e)));
    let pairs = logs
        .levels
        .iter()
        .map(|l| Ok((read(&l.excite)?, read(&l.held_out)?)))
        .collect::<Result<Vec<_>, Error>>()?;
    Ok((logs, pairs))
}

/// The measured pose's quantum at `noise` [deg]: [`QUANTUM_DEG`] wherever there is noise.
fn quantum_at(noise: f64) -> f64 {
    if noise > 0.0 { QUANTUM_DEG } else { 0.0 }
}

/// Runs the study, writing the models the controllers believe into `out`.
///
/// # Errors
/// An input that does not load, a run that goes unstable, a log that cannot be identified,
/// a model file that cannot be written.
pub fn run(inputs: &Inputs, out: &mut Staged) -> Result<Validation, Error> {
    let nominal = model_file::load_default().map_err(|e| Error::Invalid(e.to_string()))?;
    let truth = model_file::load(inputs.dir.join("robot.toml"))
        .map_err(|e| Error::Invalid(e.to_string()))?;
    let excite = scenario::load(inputs.dir.join("excite.toml"))?;
    let held_out = scenario::load(inputs.dir.join("held-out.toml"))?;
    let mut cases = Vec::new();
    for noise in NOISE_LEVELS {
        let logs = (
            &rsp_sim_log(&excite, noise, SEED)?,
            &rsp_sim_log(&held_out, noise, SEED + 1)?,
        );
        cases.push(case(
            "rsp-sim",
            (noise, quantum_at(noise)),
            logs,
            &nominal,
            &truth,
        )?);
    }
    let mut plants = vec!["rsp-sim".to_owned()];
    for path in &inputs.manifests {
        let (plant, pairs) = manifest_logs(path)?;
        if plants.contains(&plant.plant) {
            return Err(Error::Invalid(format!(
                "{}: the plant `{}` is already in the study: each plant's logs come once",
                path.display(),
                plant.plant
            )));
        }
        plants.push(plant.plant.clone());
        for (level, (a, b)) in plant.levels.iter().zip(&pairs) {
            let noise = (level.noise, level.quantum_deg);
            cases.push(case(&plant.plant, noise, (a, b), &nominal, &truth)?);
        }
    }
    let tracking = tracking(inputs, out, &cases)?;
    Ok(Validation {
        cases,
        tracking,
        ankle: ankle::run()?,
    })
}

/// The case whose identified model the tracking comparison uses for each plant: its
/// noisiest.
fn noisiest(cases: &[Case]) -> Vec<&Case> {
    let mut picked: Vec<&Case> = Vec::new();
    for c in cases {
        match picked.iter_mut().find(|p| p.plant == c.plant) {
            Some(p) if c.noise > p.noise => *p = c,
            Some(_) => {}
            None => picked.push(c),
        }
    }
    picked
}

/// Table IV's upper-bound motion (its trajectory, noise and gains; the model error the
/// real robot's own) on the real robot, with each controller of [`TRACKING`] believing the
/// nominal, each plant's identified (from its noisiest log, written into `out` as
/// `models/identified-<plant>.toml`) and the true model.
fn tracking(inputs: &Inputs, out: &mut Staged, cases: &[Case]) -> Result<Vec<Tracking>, Error> {
    let upper = crate::reproduce::plan::shipped("table4-upper")?;
    let real = inputs.dir.join("robot.toml");
    let nominal_file = model_file::parse(model_file::DEFAULT_TEXT, model_file::DEFAULT_ORIGIN)
        .map_err(|e| Error::Invalid(e.to_string()))?;
    let mut write = |name: String, text: &str| -> Result<PathBuf, Error> {
        out.write(&name, text)?;
        Ok(out.dir().join(name))
    };
    let mut believed: Vec<(String, PathBuf)> = vec![(
        "nominal".into(),
        write("models/nominal.toml".into(), model_file::DEFAULT_TEXT)?,
    )];
    for c in noisiest(cases) {
        let text = identified_text(&nominal_file, c)?;
        let file = format!("models/identified-{}.toml", file_name(&c.plant));
        believed.push((
            format!("identified ({}, noise {} %)", c.plant, 100.0 * c.noise),
            write(file, &text)?,
        ));
    }
    believed.push(("true".into(), real.clone()));
    let mut rows = Vec::new();
    for (name, model) in &believed {
        let scenario = upper.variant(|f| {
            f.plant_model = Some(real.display().to_string());
            f.controller_model = scenario::schema::ControllerModel {
                model: Some(model.display().to_string()),
                ..Default::default()
            };
            f.controllers = TRACKING.to_vec();
        })?;
        for k in TRACKING {
            let r = run::run(Job::new(&scenario, k)).map_err(rsp_experiment::Error::from)?;
            rows.push(Tracking {
                believed: name.clone(),
                controller: k.name(),
                max_err_deg: r.metrics.map(|m| m.max_err_deg),
                mean_err_deg: r.metrics.map(|m| m.mean_err_deg),
            });
        }
    }
    Ok(rows)
}

/// A plant's name as a file name: lowercase letters and digits, `-` for the rest.
fn file_name(plant: &str) -> String {
    plant
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect()
}

/// The model file of `case`'s identified robot.
fn identified_text(nominal: &ModelFile, case: &Case) -> Result<String, Error> {
    model_out::model_file_text(
        nominal,
        &case.identification.identified,
        "ankle-3rcc-identified",
        format!(
            "Identified by `rspm validate-identification` from {}'s log of the real robot at \
             noise {}.",
            case.plant, case.noise
        ),
    )
    .map_err(|e| Error::Invalid(e.to_string()))
}

/// The ankle's figure's path in the study's folder.
pub const ANKLE_FIGURE: &str = "figures/ankle-loop.png";

/// Runs the study and writes `report.md`, `validation.json` and [`ANKLE_FIGURE`] into
/// `out`; returns the report.
///
/// # Errors
/// As [`run`], and a file that cannot be written.
pub fn write(out: &mut Staged, inputs: &Inputs) -> Result<(Validation, String), Error> {
    let validation = run(inputs, out)?;
    ankle::figure(&out.file(ANKLE_FIGURE)?, &validation.ankle)?;
    let report = markdown(&validation, inputs);
    out.write("report.md", &report)?;
    out.write(
        "validation.json",
        &serde_json::to_string_pretty(&report::json(&validation))?,
    )?;
    Ok((validation, report))
}
