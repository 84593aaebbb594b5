//! The reproduction's figures in the manner of the paper's Figs. 12-17: each a set of
//! panels ([`crate::plot`]) made from the runs' traces, drawn into the staged output.

use plotters::style::RGBColor;
use rsp_experiment::output::Staged;
use rsp_experiment::run::RunResult;
use rsp_experiment::scenario::ControllerKind;
use rsp_sim::{MeasurementModel, Sample};

use super::plan::{Plan, TABLE4, TABLE5};
use crate::Error;

use crate::plot::{self, AXIS_COLORS, Panel, Series, TIME, controller_color, thin};

/// `y(sample)` against time over a run, thinned to `n` points.
fn trace(run: &RunResult, n: usize, y: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    thin(run.trace.iter().map(|s| (s.t, y(s))).collect(), n)
}
/// One curve of `y(sample)` per run, labelled and coloured by its controller.
fn per_controller(runs: &[&RunResult], y: impl Fn(&Sample) -> f64) -> Vec<Series> {
    runs.iter()
        .map(|r| Series {
            label: r.controller.name().into(),
            points: trace(r, 2000, &y),
            color: controller_color(r.controller),
        })
        .collect()
}
/// `|e_x|` [deg] over time, one curve per controller (Figs. 12, 14, 16).
pub fn error_norms(runs: &[&RunResult]) -> Panel {
    Panel {
        title: "tracking error norm |e_x|".into(),
        x_label: TIME.into(),
        y_label: "|e_x| [deg]".into(),
        series: per_controller(runs, |s| s.e.norm().to_degrees()),
    }
}
/// Per-axis errors [deg], one panel per axis (Figs. 13, 15).
pub fn axis_errors(runs: &[&RunResult]) -> Vec<Panel> {
    [
        "phi (inversion/eversion)",
        "theta (dorsi/plantarflexion)",
        "psi (adduction/abduction)",
    ]
    .iter()
    .enumerate()
    .map(|(axis, name)| Panel {
        title: format!("error in {name}"),
        x_label: TIME.into(),
        y_label: "e [deg]".into(),
        // The paper's Figs. 13 and 15 plot e_x = x_d − x: the negative of the sample's z1.
        series: per_controller(runs, |s| (-s.e[axis]).to_degrees()),
    })
    .collect()
}
/// Actuator torques [N·m], one panel per controller (Fig. 17b-e).
pub fn torques(runs: &[&RunResult]) -> Vec<Panel> {
    runs.iter()
        .map(|r| Panel {
            title: format!("actuator torques, {}", r.controller.name()),
            x_label: TIME.into(),
            y_label: "tau [N·m]".into(),
            series: (0..3)
                .map(|j| Series {
                    label: format!("tau{}", j + 1),
                    points: trace(r, 2000, |s| s.tau[j]),
                    color: AXIS_COLORS[j],
                })
                .collect(),
        })
        .collect()
}
/// The disturbance torques [N·m] of a run (Fig. 17a).
pub fn disturbance(run: &RunResult) -> Panel {
    Panel {
        title: "joint-space disturbance".into(),
        x_label: TIME.into(),
        y_label: "d [N·m]".into(),
        series: (0..3)
            .map(|j| Series {
                label: format!("d{}", j + 1),
                points: trace(run, 4000, |s| s.disturbance[j]),
                color: AXIS_COLORS[j],
            })
            .collect(),
    }
}
/// The actual ankle's loop in the torque–angle plane (from a run's samples, after the
/// smooth start) against linear predictive models (Figs. 9, 19).
pub fn ankle_loop(run: &RunResult, models: &[(String, rsp_runtime::resistance::Lpm)]) -> Panel {
    let loop_points: Vec<(f64, f64)> = run
        .trace
        .iter()
        .filter(|s| s.t >= 2.0)
        .map(|s| (s.x.y.to_degrees(), s.resistance))
        .collect();
    let (lo, hi) = loop_points
        .iter()
        .fold((0.0f64, 0.0f64), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let palette = [
        RGBColor(30, 90, 200),
        RGBColor(40, 150, 60),
        RGBColor(230, 140, 20),
        RGBColor(150, 80, 170),
    ];
    let mut series = vec![Series {
        label: "actual ankle".into(),
        points: thin(loop_points, 4000),
        color: RGBColor(0, 0, 0),
    }];
    for ((label, lpm), color) in models.iter().zip(palette.iter().cycle()) {
        let points = (0..=200)
            .map(|k| lo + (hi - lo) * k as f64 / 200.0)
            .map(|deg| (deg, lpm.torque(deg.to_radians())))
            .collect();
        series.push(Series {
            label: label.clone(),
            points,
            color: *color,
        });
    }
    Panel {
        title: "ankle resistance F_r against platform theta".into(),
        x_label: "theta [deg] (dorsiflexion +)".into(),
        y_label: "F_r [N·m]".into(),
        series,
    }
}
/// Actual and estimated external joint torques of a run, one panel per joint (Figs. 21-22).
pub fn external_torques(run: &RunResult) -> Vec<Panel> {
    (0..3)
        .map(|j| Panel {
            title: format!(
                "external torque on joint {}, {}",
                j + 1,
                run.controller.name()
            ),
            x_label: TIME.into(),
            y_label: "tau_ext [N·m]".into(),
            series: vec![
                Series {
                    label: "actual".into(),
                    points: trace(run, 2000, |s| s.external[j]),
                    color: RGBColor(0, 0, 0),
                },
                Series {
                    label: "estimated (LPM + observer)".into(),
                    points: thin(
                        run.trace
                            .iter()
                            .filter_map(|s| s.estimate.map(|e| (s.t, e.total()[j])))
                            .collect(),
                        2000,
                    ),
                    color: RGBColor(200, 30, 30),
                },
            ],
        })
        .collect()
}
/// A gain curve: max |e_x| and roughness against the gain's value, one curve per
/// scenario (the value on a log10 axis when it spans more than a decade).
pub fn curve(
    runs: &[RunResult],
    c: &crate::reproduce::plan::Curve,
    scenarios: &[&str],
) -> Vec<Panel> {
    let values: Vec<f64> = c.points.iter().map(|(v, _)| *v).collect();
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    let log = lo > 0.0 && hi / lo > 10.0;
    let x = |v: f64| if log { v.log10() } else { v };
    let x_label = if log {
        format!("log10({}) [{}]", c.gain, c.unit)
    } else {
        format!("{} [{}]", c.gain, c.unit)
    };
    // One curve per scenario of the point `xy(value, metrics)` of each stable run.
    type Xy<'f> = &'f dyn Fn(f64, &rsp_sim::Metrics) -> Option<(f64, f64)>;
    let series = |xy: Xy| -> Vec<Series> {
        scenarios
            .iter()
            .zip(AXIS_COLORS)
            .map(|(s, color)| Series {
                label: (*s).to_owned(),
                points: c
                    .points
                    .iter()
                    .filter_map(|(v, suffix)| {
                        rsp_experiment::run::find(runs, &format!("{s}.{suffix}"), c.controller)
                            .and_then(RunResult::stable_metrics)
                            .and_then(|m| xy(*v, m))
                    })
                    .collect(),
                color,
            })
            .collect()
    };
    let trade_off =
        series(&|_, m| (m.roughness_nm > 0.0).then(|| (m.roughness_nm.log10(), m.max_err_deg)));
    vec![
        Panel {
            title: format!(
                "max |e_x| against torque roughness as {} varies, {}",
                c.gain,
                c.controller.name()
            ),
            x_label: "log10(roughness [N·m])".into(),
            y_label: "max |e_x| [deg]".into(),
            series: trade_off,
        },
        Panel {
            title: format!("max |e_x|, {}", c.controller.name()),
            x_label: x_label.clone(),
            y_label: "max |e_x| [deg]".into(),
            series: series(&|v, m| Some((x(v), m.max_err_deg))),
        },
        Panel {
            title: format!("torque roughness, {}", c.controller.name()),
            x_label,
            y_label: "roughness [N·m]".into(),
            series: series(&|v, m| Some((x(v), m.roughness_nm))),
        },
    ]
}
/// The sensitivity study at a glance: per Table IV scenario, each controller's max |e_x|
/// (log10) in each row of the study (x = the row's number in the report's table).
pub fn sensitivity(runs: &[RunResult], rows: &[crate::reproduce::plan::Row]) -> Vec<Panel> {
    let Some(baseline) = rows.first() else {
        return Vec::new();
    };
    crate::reproduce::plan::TABLE4
        .iter()
        .map(|scenario| Panel {
            title: format!("{scenario}: max |e_x| per setting (row number of the table)"),
            x_label: "setting (row)".into(),
            y_label: "log10(max |e_x| [deg])".into(),
            series: ControllerKind::ALL
                .iter()
                .map(|k| Series {
                    label: k.name().into(),
                    points: rows
                        .iter()
                        .enumerate()
                        .filter(|(_, r)| r.scenarios.contains(scenario))
                        .filter_map(|(i, r)| {
                            r.run(baseline, runs, scenario, *k)
                                .and_then(RunResult::stable_metrics)
                                .map(|m| ((i + 1) as f64, m.max_err_deg.log10()))
                        })
                        .collect(),
                    color: controller_color(*k),
                })
                .collect(),
        })
        .collect()
}

/// Collects the figures: each drawn into the staged output and listed with its caption.
struct Figures<'a> {
    out: &'a mut Staged,
    captions: Vec<(String, String)>,
}

impl Figures<'_> {
    fn draw(&mut self, file: String, caption: String, panels: Vec<Panel>) -> Result<(), Error> {
        let path = self.out.file(format!("figures/{file}"))?;
        plot::draw(&path, &caption, &panels).map_err(|e| Error::Figure {
            path: path.clone(),
            message: e.to_string(),
        })?;
        self.captions.push((file, caption));
        Ok(())
    }

    /// A scenario's error-norm and torque figures.
    fn runs(&mut self, name: &str, what: &str, set: &[&RunResult]) -> Result<(), Error> {
        self.draw(
            format!("{name}-error-norm.png"),
            format!("{name}: error norm"),
            vec![error_norms(set)],
        )?;
        self.draw(
            format!("{name}-torques.png"),
            format!("{name}: {what}"),
            torques(set),
        )
    }
}

/// The runs of `scenario`.
fn of<'a>(runs: &'a [RunResult], scenario: &str) -> Vec<&'a RunResult> {
    runs.iter().filter(|r| r.scenario == scenario).collect()
}

/// Draws every figure of the report into `out/figures/` and returns their captions.
pub(super) fn draw_all(
    out: &mut Staged,
    plan: &Plan,
    runs: &[RunResult],
) -> Result<Vec<(String, String)>, Error> {
    let mut figs = Figures {
        out,
        captions: Vec::new(),
    };
    for name in TABLE4 {
        let mut set = of(runs, name);
        set.retain(|r| ControllerKind::ALL.contains(&r.controller));
        figs.runs(name, "actuator torques", &set)?;
        figs.draw(
            format!("{name}-axis-errors.png"),
            format!("{name}: per-axis errors"),
            axis_errors(&set),
        )?;
        let pose_only = of(runs, &format!("{name}.pose-only"));
        figs.draw(
            format!("{name}-pose-only-torques.png"),
            format!("{name}, only x measured: actuator torques"),
            torques(&pose_only),
        )?;
        if let Some(first) = set.first().filter(|_| name == "table4-disturbance") {
            figs.draw(
                format!("{name}-profile.png"),
                format!("{name}: the disturbance"),
                vec![disturbance(first)],
            )?;
        }
    }
    figs.draw(
        "sensitivity.png".into(),
        "the sensitivity study: max |e_x| per setting".into(),
        sensitivity(runs, &plan.sensitivity),
    )?;
    for c in &plan.curves {
        let pose_only = c.measurement == MeasurementModel::PoseOnly;
        let file = format!(
            "curve-{}-{}{}.png",
            c.controller.name(),
            c.gain.rsplit('.').next().unwrap_or(c.gain),
            if pose_only { "-pose-only" } else { "" }
        );
        figs.draw(
            file,
            format!(
                "{} of {}: max |e_x| and roughness per Table IV scenario{}",
                c.gain,
                c.controller.name(),
                if pose_only { ", only x measured" } else { "" }
            ),
            curve(runs, c, &TABLE4),
        )?;
    }
    let lpms: Vec<(String, rsp_runtime::resistance::Lpm)> = TABLE5
        .iter()
        .filter_map(|n| plan.scenario(n))
        .filter_map(|s| s.lpm.map(|(l, _)| (format!("LPM {}", s.name), l)))
        .collect();
    for name in TABLE5 {
        let set = of(runs, name);
        if let Some(rlpm) = set
            .iter()
            .find(|r| r.controller == ControllerKind::StbcRlpm)
        {
            if name == TABLE5[0] {
                figs.draw(
                    "ankle-loop.png".into(),
                    "the actual ankle against the four linear models".into(),
                    vec![ankle_loop(rlpm, &lpms)],
                )?;
            }
            figs.draw(
                format!("{name}-external.png"),
                format!("{name}: actual and estimated external torque"),
                external_torques(rlpm),
            )?;
        }
        figs.runs(name, "control efforts", &set)?;
    }
    Ok(figs.captions)
}
