//! The patient's ankle from the momentum observer: Table V's four cases, each a passive
//! exercise (the theta sine) under STBC with the RLPM, whose estimate of the external
//! torque gives the ankle's resistance; its LPM fitted (`rsp_identify::ankle`) beside the
//! same fit of the plant's true resistance and the simulated ankle's own parameters.

use rsp_experiment::run::{self, Job, RunResult};
use rsp_experiment::scenario::{ControllerKind, Scenario};
use rsp_identify::ankle::{LpmFit, fit_lpm, loop_area};
use rsp_model::shipped;
use rsp_runtime::Model;
use rsp_sim::{Ankle, Sample};
use serde::Serialize;

use crate::error::Error;
use crate::plot::{self, Panel, Series};

/// Table V's cases: the same ankle, the controllers' LPM different in each.
pub const CASES: [&str; 4] = [
    "table5-case1",
    "table5-case2",
    "table5-case3",
    "table5-case4",
];

/// The controller whose observer estimates the ankle.
pub const CONTROLLER: ControllerKind = ControllerKind::StbcRlpm;

/// A fit's numbers, serialisable.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fit {
    /// `F_r0` [N·m].
    pub f_r0_nm: f64,
    /// `K_df` [N·m/deg].
    pub k_df_nm_per_deg: f64,
    /// `K_pf` [N·m/deg].
    pub k_pf_nm_per_deg: f64,
    /// The residual's RMS [N·m].
    pub rms_residual_nm: f64,
}

impl From<LpmFit> for Fit {
    fn from(f: LpmFit) -> Self {
        Self {
            f_r0_nm: f.f_r0,
            k_df_nm_per_deg: f.k_df,
            k_pf_nm_per_deg: f.k_pf,
            rms_residual_nm: f.rms_residual,
        }
    }
}

/// One Table V case's ankle.
#[derive(Debug, Clone, Serialize)]
pub struct AnkleCase {
    /// The scenario's name.
    pub case: String,
    /// The simulated ankle's spring: `F_r0` [N·m], `k_df`, `k_pf` [N·m/deg].
    pub ankle: [f64; 3],
    /// The controllers' LPM: `F_r0` [N·m], `K_df`, `K_pf` [N·m/deg].
    pub believed: [f64; 3],
    /// The LPM of the observer's estimate over the whole periods after the start.
    pub estimated: Fit,
    /// The LPM of the plant's true resistance over the same samples.
    pub true_fit: Fit,
    /// The loop's area over the last period [J]: the estimate's and the truth's.
    pub loop_area_j: [f64; 2],
    /// The estimate's RMS error against the true resistance [N·m].
    pub estimate_rms_error_nm: f64,
    /// `(measured θ [deg], estimated F_r, true θ [deg], true F_r)` over the last period,
    /// for the figure.
    #[serde(skip)]
    pub last_period: Vec<(f64, f64, f64, f64)>,
}

/// The ankle's resistance the observer estimates at a sample: the estimate's joint image
/// mapped back to the platform's moment, `m = J_a^T·(predicted + observed)`, whose sagittal
/// component is `−F_r` (docs/model.md §7); `J_a` of the controllers' model at the measured
/// pose.
fn estimated_resistance(model: &impl Model, s: &Sample) -> Result<f64, String> {
    let estimate = s
        .estimate
        .ok_or_else(|| format!("t = {} s: the controller made no estimate", s.t))?;
    let j_a = model
        .kinematics(&s.measured.x)
        .map_err(|e| {
            format!(
                "t = {} s: the controllers' model at the measured pose: {e}",
                s.t
            )
        })?
        .j_a;
    Ok(-(j_a.transpose() * estimate.total()).y)
}

/// One case's fit from its run.
fn case(scenario: &Scenario, result: &RunResult) -> Result<AnkleCase, Error> {
    let invalid = |what: String| Error::Invalid(format!("{}: {what}", scenario.name));
    let ankle: Ankle = scenario
        .ankle
        .ok_or_else(|| invalid("the scenario has no [ankle]".into()))?;
    let (lpm, _) = scenario
        .lpm
        .ok_or_else(|| invalid("the scenario has no [lpm]".into()))?;
    let model = shipped::parametric(&scenario.controller_model);
    let period = scenario
        .trajectory
        .axes
        .get(1)
        .and_then(|terms| terms.first())
        .map(|t| 1.0 / t.frequency)
        .filter(|p| p.is_finite())
        .ok_or_else(|| invalid("the exercise moves theta by no sine".into()))?;
    // The whole periods after the start, ending with the run, so that every part of the
    // loop counts once.
    let duration = scenario.settings.duration;
    let periods = ((duration - scenario.trajectory.ramp) / period).floor();
    if periods < 1.0 {
        return Err(invalid(
            "the exercise holds no whole period after its start".into(),
        ));
    }
    let start = duration - periods * period;
    // (t, θ measured, θ true, estimated F_r, true F_r) over them: every sample of a
    // Table V run (10 s, within the trace's length).
    let mut points = Vec::new();
    for s in result.trace.iter().filter(|s| s.t >= start - 1e-9) {
        let estimate = estimated_resistance(&model, s).map_err(&invalid)?;
        points.push((s.t, s.measured.x.y, s.x.y, estimate, s.resistance));
    }
    let fit = |data: Vec<(f64, f64)>| {
        fit_lpm(&data).map_err(|e| invalid(format!("the ankle's fit: {e}")))
    };
    let estimated = fit(points.iter().map(|p| (p.1, p.3)).collect())?;
    let true_fit = fit(points.iter().map(|p| (p.2, p.4)).collect())?;
    let end = duration - period;
    let last: Vec<_> = points.iter().filter(|p| p.0 >= end - 1e-9).collect();
    let estimated_loop: Vec<(f64, f64)> = last.iter().map(|p| (p.1, p.3)).collect();
    let true_loop: Vec<(f64, f64)> = last.iter().map(|p| (p.2, p.4)).collect();
    let error = points.iter().map(|p| (p.3 - p.4).powi(2)).sum::<f64>() / points.len() as f64;
    // N·m/rad to N·m/deg.
    let per_deg = |k: f64| k.to_radians();
    Ok(AnkleCase {
        case: scenario.name.clone(),
        ankle: [ankle.f_r0, ankle.k_df, ankle.k_pf],
        believed: [lpm.f_r0, per_deg(lpm.k_df), per_deg(lpm.k_pf)],
        estimated: estimated.into(),
        true_fit: true_fit.into(),
        loop_area_j: [loop_area(&estimated_loop), loop_area(&true_loop)],
        estimate_rms_error_nm: error.sqrt(),
        last_period: last
            .iter()
            .map(|p| (p.1.to_degrees(), p.3, p.2.to_degrees(), p.4))
            .collect(),
    })
}

/// Table V's four cases' ankles.
///
/// # Errors
/// A shipped scenario that does not load, a run that cannot start or has no estimate.
pub fn run() -> Result<Vec<AnkleCase>, Error> {
    CASES
        .iter()
        .map(|name| {
            let scenario = crate::reproduce::plan::shipped(name)?;
            let result =
                run::run(Job::new(&scenario, CONTROLLER)).map_err(rsp_experiment::Error::from)?;
            case(&scenario, &result)
        })
        .collect()
}

/// The figure: each case's torque–angle loop over the last period, the observer's estimate
/// beside the true resistance, and the estimate's fitted LPM.
///
/// # Errors
/// A figure that cannot be drawn.
pub fn figure(path: &std::path::Path, cases: &[AnkleCase]) -> Result<(), Error> {
    let panels: Vec<Panel> = cases
        .iter()
        .map(|c| {
            let (lo, hi) = c
                .last_period
                .iter()
                .fold((0.0f64, 0.0f64), |(a, b), p| (a.min(p.0), b.max(p.0)));
            let e = &c.estimated;
            Panel {
                title: format!(
                    "{}: the controllers' LPM F_r0 {:.2} N·m, K_df {:.3}, K_pf {:.3} N·m/deg",
                    c.case, c.believed[0], c.believed[1], c.believed[2]
                ),
                x_label: "theta [deg] (dorsiflexion positive)".into(),
                y_label: "F_r [N·m]".into(),
                series: vec![
                    Series {
                        label: "true resistance".into(),
                        points: c.last_period.iter().map(|p| (p.2, p.3)).collect(),
                        color: plot::AXIS_COLORS[1],
                    },
                    Series {
                        label: "observer's estimate".into(),
                        points: c.last_period.iter().map(|p| (p.0, p.1)).collect(),
                        color: plot::AXIS_COLORS[0],
                    },
                    Series {
                        label: "its LPM".into(),
                        points: vec![
                            (lo, e.f_r0_nm + e.k_pf_nm_per_deg * lo),
                            (0.0, e.f_r0_nm),
                            (hi, e.f_r0_nm + e.k_df_nm_per_deg * hi),
                        ],
                        color: plot::AXIS_COLORS[2],
                    },
                ],
            }
        })
        .collect();
    plot::draw(
        path,
        "The ankle's torque-angle loop over the last period (STBC with the RLPM)",
        &panels,
    )
    .map_err(|e| Error::Figure {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}
