//! `rspm faults`: every fault of a fixed catalogue injected into Table V's case 1 (the
//! ankle strapped on, 5 s), for every controller, with and without the safety supervisor
//! enforcing the example patient's profile; one row of figures per run
//! (`faults.json`), `report.md` with the table and the goals' verdicts computed from the
//! rows, and a figure of the faulted runs' poses.

mod report;

pub use report::{DETECT_GOAL_MS, figure, markdown};

use rsp_experiment::output::Staged;
use rsp_experiment::parallel;
use rsp_experiment::run::{Job, RunResult};
use rsp_experiment::scenario::profile::ProfileFile;
use rsp_experiment::scenario::{ControllerKind, Scenario};
use rsp_runtime::Vec3;
use rsp_runtime::safety::{Profile, Range, State};
use rsp_sim::faults::{Fault, FaultKind};
use rsp_sim::{Instability, Outcome, Sample};
use serde::Serialize;

use crate::error::Error;

/// When every fault starts [s]: after the reference's 2 s ramp, mid-motion.
pub const FAULT_START_S: f64 = 3.0;

/// Each run's length [s].
pub const DURATION_S: f64 = 5.0;

/// The patient profile the supervised runs enforce (the shipped example).
pub const PROFILE_TEXT: &str = include_str!("../../../scenarios/patients/example.toml");

/// One entry of the catalogue: its name in the rows and the fault (none for the baseline).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    /// `none`, `freeze`, `spike`, …
    pub name: &'static str,
    /// The fault, from [`FAULT_START_S`].
    pub fault: Option<Fault>,
    /// What it is, for the report.
    pub what: &'static str,
}

fn case(name: &'static str, what: &'static str, kind: FaultKind, end: f64) -> Case {
    Case {
        name,
        fault: Some(Fault {
            kind,
            start: FAULT_START_S,
            end,
        }),
        what,
    }
}

/// The catalogue: the fault-free baseline, then each fault. Axis 1 is theta (the ankle's
/// plantar-/dorsiflexion, where the reference moves).
pub fn catalogue() -> Vec<Case> {
    let never = f64::INFINITY;
    let theta = 1;
    vec![
        Case {
            name: "none",
            fault: None,
            what: "no fault",
        },
        case(
            "freeze",
            "the sensor repeats its reading",
            FaultKind::Freeze,
            never,
        ),
        case(
            "spike",
            "one reading of theta 5° off",
            FaultKind::Spike {
                axis: theta,
                size: 5f64.to_radians(),
            },
            never,
        ),
        case(
            "nan",
            "theta reads NaN for 50 ms",
            FaultKind::Nan { axis: theta },
            FAULT_START_S + 0.05,
        ),
        case(
            "drift",
            "theta's reading drifts at 20°/s",
            FaultKind::Drift {
                axis: theta,
                rate: 20f64.to_radians(),
            },
            never,
        ),
        case(
            "lost",
            "actuator 1 gives no torque",
            FaultKind::Lost { actuator: 0 },
            never,
        ),
        case(
            "stuck",
            "actuator 2 keeps its torque",
            FaultKind::Stuck { actuator: 1 },
            never,
        ),
        case(
            "reversed",
            "actuator 3's torque reversed",
            FaultKind::Reversed { actuator: 2 },
            never,
        ),
        case(
            "saturation",
            "every actuator saturates at 1 N·m",
            FaultKind::Saturation { limit: 1.0 },
            never,
        ),
        case(
            "spasm",
            "the ankle pulses up to 20 N·m, 2 pulses a second, for 1 s",
            FaultKind::Spasm {
                peak: 20.0,
                frequency: 2.0,
            },
            FAULT_START_S + 1.0,
        ),
        case(
            "late",
            "the loop misses its ticks for 30 ms",
            FaultKind::Late,
            FAULT_START_S + 0.03,
        ),
        case(
            "reference",
            "the reference moves 40° further in theta, beyond the range of motion",
            FaultKind::Reference {
                axis: theta,
                offset: 40f64.to_radians(),
            },
            never,
        ),
    ]
}

/// One run's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The catalogue's name of the fault.
    pub fault: &'static str,
    /// The controller's name.
    pub controller: &'static str,
    /// Whether the supervisor ran.
    pub supervisor: bool,
    /// The largest distance beyond the hard range over the run [deg] (0 inside it), the
    /// pose at which a run left the workspace box included.
    pub max_hard_excursion_deg: f64,
    /// The largest distance beyond the soft range [deg].
    pub max_soft_excursion_deg: f64,
    /// The largest `|xdot_i|` [deg/s].
    pub max_speed_deg_s: f64,
    /// From the fault's start to the supervisor's first response, a fault detected or its
    /// torques shaped [ms]; `None` where it did neither (and in every unsupervised run). In
    /// the fault-free baseline, when it first detected a fault, from the run's start.
    pub detect_ms: Option<f64>,
    /// From the fault's start to the first tick holding at rest [s]; `None` where the run
    /// never came to hold.
    pub rest_s: Option<f64>,
    /// The largest applied `|tau_i|` [N·m].
    pub peak_tau_nm: f64,
    /// `completed`, or where and why the run ended early.
    pub outcome: String,
}

/// The base scenario (Table V's case 1, 5 s, every controller) and the profile.
///
/// # Errors
/// A built-in file that does not validate (a bug).
pub fn base() -> Result<(Scenario, Profile), Error> {
    let scenario = crate::reproduce::plan::shipped("table5-case1")?.variant(|f| {
        f.duration_s = DURATION_S;
        f.controllers = ControllerKind::EVERY.to_vec();
    })?;
    let file: ProfileFile = toml::from_str(PROFILE_TEXT)
        .map_err(|e| Error::Invalid(format!("the built-in patient profile: {e}")))?;
    let profile = file
        .resolve(&scenario.settings.workspace)
        .map_err(|p| Error::Invalid(format!("the built-in patient profile: {p}")))?;
    Ok((scenario, profile))
}

/// `base` with `case`'s fault, supervised by `profile` if given.
pub fn variant(base: &Scenario, case: &Case, profile: Option<Profile>) -> Scenario {
    let mut s = base.clone();
    s.name = format!(
        "faults-{}-{}",
        case.name,
        if profile.is_some() {
            "supervised"
        } else {
            "unsupervised"
        }
    );
    s.faults = case.fault.into_iter().collect();
    s.safety = profile;
    s
}

/// The figures of `result`, a run of `case` under `profile`'s ranges.
pub fn row(case: &Case, profile: &Profile, supervised: bool, result: &RunResult) -> Row {
    let trace = &result.trace;
    // A run that left the workspace box ended inside the tick it left it: its last pose is
    // the outcome's, beyond every sample.
    let last = match result.outcome {
        Outcome::Unstable {
            reason: Instability::LeftWorkspace { axis, value, .. },
            ..
        } => Some((axis, value)),
        _ => None,
    };
    let beyond = |range: &Range| {
        let end = last.map_or(0.0, |(axis, value)| {
            let (lo, hi) = (range.lower[axis], range.upper[axis]);
            (value - hi).max(lo - value).max(0.0)
        });
        excursion(trace, range).max(end).to_degrees()
    };
    let start = case.fault.map_or(0.0, |f| f.start);
    // The supervisor's first response from the fault's start: a fault, or shaping.
    let detected = trace
        .iter()
        .filter(|s| case.fault.is_none() || s.t >= start)
        .find(|s| {
            s.supervised.is_some_and(|d| {
                d.fault.is_some() || (case.fault.is_some() && d.state == State::Limiting)
            })
        })
        .map(|s| s.t);
    let holding = trace
        .iter()
        .filter(|s| s.t >= start)
        .find(|s| s.supervised.is_some_and(|d| d.state == State::Holding))
        .map(|s| s.t);
    Row {
        fault: case.name,
        controller: result.controller.name(),
        supervisor: supervised,
        max_hard_excursion_deg: beyond(&profile.hard),
        max_soft_excursion_deg: beyond(&profile.soft),
        max_speed_deg_s: max_over(trace, |s| s.xdot.amax()).to_degrees(),
        detect_ms: detected.map(|t| (t - start) * 1e3),
        rest_s: holding.map(|t| t - start),
        peak_tau_nm: max_over(trace, |s| s.tau.amax()),
        outcome: match result.outcome {
            Outcome::Completed => "completed".into(),
            Outcome::Unstable { t, reason, .. } => format!("ended at {t:.3} s: {reason:?}"),
        },
    }
}

fn max_over(trace: &[Sample], f: impl Fn(&Sample) -> f64) -> f64 {
    trace.iter().map(f).fold(0.0, f64::max)
}

/// The largest distance [rad] by which a sample's pose lies beyond `range`.
pub fn excursion(trace: &[Sample], range: &Range) -> f64 {
    max_over(trace, |s| {
        let beyond = |i: usize| (s.x[i] - range.upper[i]).max(range.lower[i] - s.x[i]);
        Vec3::from_fn(|i, _| beyond(i)).max()
    })
}

/// What a fault study runs: each case for each controller, without and with the
/// supervisor.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    /// The faults (and the baseline).
    pub cases: Vec<Case>,
    /// The controllers.
    pub controllers: Vec<ControllerKind>,
}

impl Study {
    /// The whole catalogue for every controller.
    pub fn full() -> Self {
        Self {
            cases: catalogue(),
            controllers: ControllerKind::EVERY.to_vec(),
        }
    }
}

/// Every run of `study`, on every core; the results in the order of its cases, then
/// without and with the supervisor, then its controllers, beside their rows.
///
/// # Errors
/// A run that cannot start.
pub fn run(study: &Study) -> Result<Vec<(Row, RunResult)>, Error> {
    let (base, profile) = base()?;
    let scenarios: Vec<(Case, bool, Scenario)> = study
        .cases
        .iter()
        .flat_map(|c| [false, true].map(|on| (*c, on, variant(&base, c, on.then_some(profile)))))
        .collect();
    let jobs: Vec<Job> = scenarios
        .iter()
        .flat_map(|(_, _, s)| study.controllers.iter().map(move |&k| Job::new(s, k)))
        .collect();
    let results = parallel::run(&jobs, None, |_| ())?;
    let labels = scenarios
        .iter()
        .flat_map(|(c, on, _)| study.controllers.iter().map(move |_| (c, *on)));
    Ok(labels
        .zip(results)
        .map(|((c, on), r)| (row(c, &profile, on, &r), r))
        .collect())
}

/// The figure's path in a study's folder.
pub const FIGURE: &str = "figures/faults-theta.png";

/// Runs `study` and writes `faults.json` (its rows), `report.md` and [`FIGURE`] under
/// `dir` (`""` for the folder itself) in `out`; returns the rows and the report's text.
///
/// # Errors
/// A run that cannot start, a file or the figure that cannot be written.
pub fn write(out: &mut Staged, dir: &str, study: &Study) -> Result<(Vec<Row>, String), Error> {
    let at = |name: &str| {
        if dir.is_empty() {
            name.to_owned()
        } else {
            format!("{dir}/{name}")
        }
    };
    let runs = run(study)?;
    let (_, profile) = base()?;
    let rows: Vec<Row> = runs.iter().map(|(r, _)| r.clone()).collect();
    out.write(&at("faults.json"), &serde_json::to_string_pretty(&rows)?)?;
    figure(&out.file(at(FIGURE))?, &runs, &study.cases, &profile)?;
    let report = markdown(&rows, &study.cases, &profile, FIGURE);
    out.write(&at("report.md"), &report)?;
    Ok((rows, report))
}

/// The goals' lines of a fault report (its `- **…` lines).
pub fn goals(report: &str) -> impl Iterator<Item = &str> {
    report.lines().filter(|l| l.starts_with("- **"))
}
