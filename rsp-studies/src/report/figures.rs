//! PNG figures in the manner of the paper's Figs. 12-17, drawn with plotters and the
//! shipped DejaVu Sans (so no system font library is needed).

use std::error::Error;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use rsp_sim::Sample;

use rsp_experiment::run::RunResult;
use rsp_experiment::scenario::ControllerKind;

/// One curve: a label, points `(t, y)` and a colour.
pub struct Series {
    /// Legend text.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Its colour.
    pub color: RGBColor,
}

/// One panel of a figure.
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// X-axis label (with units).
    pub x_label: String,
    /// Y-axis label (with units).
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
}

const TIME: &str = "t [s]";

/// A fixed colour per controller, the same in every figure.
pub fn controller_color(kind: ControllerKind) -> RGBColor {
    match kind {
        ControllerKind::Stbc => RGBColor(200, 30, 30),
        ControllerKind::Ctc => RGBColor(30, 90, 200),
        ControllerKind::Smc => RGBColor(40, 150, 60),
        ControllerKind::SmcTde => RGBColor(150, 80, 170),
        ControllerKind::StbcElementwise => RGBColor(120, 120, 120),
        ControllerKind::StbcIntegral => RGBColor(150, 90, 40),
        ControllerKind::StbcLpm => RGBColor(230, 140, 20),
        ControllerKind::StbcRlpm => RGBColor(200, 30, 30),
        ControllerKind::CtcRlpm => RGBColor(30, 90, 200),
    }
}

/// Colours of joints / axes 1, 2, 3.
pub const AXIS_COLORS: [RGBColor; 3] = [
    RGBColor(200, 30, 30),
    RGBColor(30, 90, 200),
    RGBColor(40, 150, 60),
];

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font shipped with the crate; a failure would
        // only leave text unrendered.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../../assets/fonts/DejaVuSans.ttf"),
        );
    });
}

/// At most `n` evenly spaced points of a series (plots need no more than a few thousand).
pub fn thin(points: Vec<(f64, f64)>, n: usize) -> Vec<(f64, f64)> {
    let step = points.len().div_ceil(n.max(1)).max(1);
    points.into_iter().step_by(step).collect()
}

/// Draws with `draw` on a canvas of `size` pixels (black until drawn on) and writes it as a PNG at
/// `path`: 8-bit RGB, fast compression, adaptive filtering.
pub fn png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), Box<dyn Error>>,
) -> Result<(), Box<dyn Error>> {
    let (width, height) = size;
    let mut pixels = vec![0; width as usize * height as usize * 3];
    draw(BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area())?;
    let mut encoder = png::Encoder::new(BufWriter::new(File::create(path)?), width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::FilterType::Sub);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    encoder.write_header()?.write_image_data(&pixels)?;
    Ok(())
}

/// Draws `panels` stacked vertically into a PNG at `path`.
pub fn draw(path: &Path, title: &str, panels: &[Panel]) -> Result<(), Box<dyn Error>> {
    register_font();
    let height = 60 + 300 * panels.len() as u32;
    png(path, (1100, height), |root| {
        root.fill(&WHITE)?;
        let root = root.titled(title, ("sans-serif", 26))?;
        for (area, panel) in root.split_evenly((panels.len(), 1)).iter().zip(panels) {
            let (t0, t1) = panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
                    (a.min(t), b.max(t))
                });
            let (y0, y1) = panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.1))
                .filter(|y| y.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
                    (a.min(y), b.max(y))
                });
            let (t0, t1) = if t0 < t1 { (t0, t1) } else { (0.0, 1.0) };
            let (t0, t1) = (t0 - 1e-9 * t1.abs().max(1.0), t1);
            let pad = if y1 > y0 {
                0.05 * (y1 - y0)
            } else {
                1e-6_f64.max(y0.abs() * 0.1)
            };
            let (y0, y1) = if y0.is_finite() {
                (y0 - pad, y1 + pad)
            } else {
                (-1.0, 1.0)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(80)
                .build_cartesian_2d(t0..t1, y0..y1)?;
            chart
                .configure_mesh()
                .x_desc(&panel.x_label)
                .y_desc(&panel.y_label)
                .label_style(("sans-serif", 14))
                .draw()?;
            for s in &panel.series {
                let color = s.color;
                chart
                    .draw_series(LineSeries::new(
                        s.points.iter().copied(),
                        color.stroke_width(2),
                    ))?
                    .label(&s.label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()?;
        }
        root.present()?;
        Ok(())
    })
}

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
