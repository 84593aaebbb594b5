//! The fault study's report: the goals' verdicts and the table, every number from the rows;
//! and its figure, theta of the STBC runs with and without the supervisor.

use std::fmt::Write as _;
use std::path::Path;

use rsp_experiment::run::RunResult;
use rsp_experiment::scenario::ControllerKind;
use rsp_runtime::safety::Profile;
use rsp_sim::Sample;

use super::{Case, DURATION_S, FAULT_START_S, Row};
use crate::error::Error;
use crate::plot::{self, Panel, Series};

/// The detection latency the goals ask for [ms].
pub const DETECT_GOAL_MS: f64 = 5.0;

/// `report.md` of `rows` (the study of `cases` under `profile`), linking `figure`.
pub fn markdown(rows: &[Row], cases: &[Case], profile: &Profile, figure: &str) -> String {
    let mut md = String::new();
    let supervised: Vec<&Row> = rows.iter().filter(|r| r.supervisor).collect();
    let max_speed = profile.max_speed.max().to_degrees();
    let _ = writeln!(md, "# Faults, with and without the safety supervisor\n");
    let _ = writeln!(
        md,
        "Table V's case 1 (the ankle strapped on, its controllers' LPM of case 1), {DURATION_S} s, \
         every fault from t = {FAULT_START_S} s, for every controller; the supervised runs \
         enforce `scenarios/patients/example.toml` (docs/safety.md). {} runs.\n",
        rows.len()
    );
    let _ = writeln!(md, "| fault | what |\n| --- | --- |");
    for c in cases {
        let _ = writeln!(md, "| `{}` | {} |", c.name, c.what);
    }
    let _ = writeln!(md, "\n## The goals\n");
    let left: Vec<&&Row> = supervised
        .iter()
        .filter(|r| r.max_hard_excursion_deg > 0.0)
        .collect();
    let _ = writeln!(
        md,
        "- **No supervised run leaves a hard limit**: {} of {} supervised runs did{}.",
        left.len(),
        supervised.len(),
        listing(&left)
    );
    let fast: Vec<&&Row> = supervised
        .iter()
        .filter(|r| r.max_speed_deg_s > max_speed)
        .collect();
    let _ = writeln!(
        md,
        "- **No supervised run exceeds the profile's speed** ({max_speed:.0}°/s): {} did{}.",
        fast.len(),
        listing(&fast)
    );
    let _ = writeln!(
        md,
        "- **Every fault detected within {DETECT_GOAL_MS} ms**, per fault the slowest \
         supervised detection over the controllers:\n"
    );
    let _ = writeln!(
        md,
        "| fault | detected in | slowest [ms] | undetected |\n| --- | --- | --- | --- |"
    );
    for c in cases.iter().filter(|c| c.fault.is_some()) {
        let of: Vec<&&Row> = supervised.iter().filter(|r| r.fault == c.name).collect();
        let times: Vec<f64> = of.iter().filter_map(|r| r.detect_ms).collect();
        let slowest = times.iter().copied().fold(f64::NAN, f64::max);
        let missed: Vec<&str> = of
            .iter()
            .filter(|r| r.detect_ms.is_none())
            .map(|r| r.controller)
            .collect();
        let _ = writeln!(
            md,
            "| `{}` | {} of {} | {} | {} |",
            c.name,
            times.len(),
            of.len(),
            if slowest.is_nan() {
                "–".to_owned()
            } else {
                format!("{slowest:.0}")
            },
            if missed.is_empty() {
                "–".to_owned()
            } else {
                missed.join(", ")
            }
        );
    }
    let baseline: Vec<&&Row> = supervised
        .iter()
        .filter(|r| r.fault == "none" && r.detect_ms.is_some())
        .collect();
    let _ = writeln!(
        md,
        "\nWithout a fault the supervisor detected something in {} of {} runs{}.",
        baseline.len(),
        supervised.iter().filter(|r| r.fault == "none").count(),
        listing(&baseline)
    );
    let _ = writeln!(md, "\n![theta under each fault, STBC]({figure})\n");
    let _ = writeln!(md, "## Every run\n");
    let _ = writeln!(
        md,
        "Excursions beyond the soft and hard ranges [deg], the largest speed [deg/s], the \
         detection latency from the fault's start [ms], the time from the fault's start to \
         holding at rest [s], the peak torque [N·m].\n"
    );
    let _ = writeln!(
        md,
        "| fault | controller | supervisor | beyond hard | beyond soft | speed | detect | rest | peak tau | outcome |"
    );
    let _ = writeln!(
        md,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    );
    for r in rows {
        let opt =
            |v: Option<f64>, digits: usize| v.map_or("–".to_owned(), |v| format!("{v:.digits$}"));
        let _ = writeln!(
            md,
            "| `{}` | `{}` | {} | {:.3} | {:.3} | {:.1} | {} | {} | {:.2} | {} |",
            r.fault,
            r.controller,
            if r.supervisor { "yes" } else { "no" },
            r.max_hard_excursion_deg,
            r.max_soft_excursion_deg,
            r.max_speed_deg_s,
            opt(r.detect_ms, 0),
            opt(r.rest_s, 2),
            r.peak_tau_nm,
            r.outcome
        );
    }
    md
}

/// `: fault/controller, …` for the rows, or nothing.
fn listing(rows: &[&&Row]) -> String {
    if rows.is_empty() {
        return String::new();
    }
    let names: Vec<String> = rows
        .iter()
        .map(|r| format!("`{}`/`{}`", r.fault, r.controller))
        .collect();
    format!(": {}", names.join(", "))
}

/// The figure at `path`: for each fault, theta [deg] of the STBC runs with and without the
/// supervisor, with the soft and hard upper limits.
///
/// # Errors
/// A figure that cannot be drawn.
pub fn figure(
    path: &Path,
    runs: &[(Row, RunResult)],
    cases: &[Case],
    profile: &Profile,
) -> Result<(), Error> {
    let theta = |s: &Sample| s.x.y.to_degrees();
    let line = |label: &str, v: f64, color| Series {
        label: label.to_owned(),
        points: vec![(0.0, v), (DURATION_S, v)],
        color,
    };
    let panels: Vec<Panel> = cases
        .iter()
        .filter(|c| c.fault.is_some())
        .map(|c| {
            let mut series: Vec<Series> = runs
                .iter()
                .filter(|(r, res)| r.fault == c.name && res.controller == ControllerKind::Stbc)
                .map(|(r, res)| Series {
                    label: if r.supervisor {
                        "supervised".into()
                    } else {
                        "unsupervised".into()
                    },
                    points: plot::thin(res.trace.iter().map(|s| (s.t, theta(s))).collect(), 2000),
                    color: if r.supervisor {
                        plot::AXIS_COLORS[0]
                    } else {
                        plot::AXIS_COLORS[1]
                    },
                })
                .collect();
            series.push(line(
                "soft",
                profile.soft.upper.y.to_degrees(),
                plot::AXIS_COLORS[2],
            ));
            series.push(line(
                "hard",
                profile.hard.upper.y.to_degrees(),
                plotters::style::RGBColor(0, 0, 0),
            ));
            Panel {
                title: format!("{}: {}", c.name, c.what),
                x_label: plot::TIME.into(),
                y_label: "theta [deg]".into(),
                series,
            }
        })
        .collect();
    plot::draw(path, "theta of STBC under each fault", &panels).map_err(|e| Error::Figure {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}
