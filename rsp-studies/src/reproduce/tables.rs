//! The report's tables, as Markdown: runs side by side, the paper's Table IV beside ours,
//! Table V with the observers' tracking, the sensitivity study, the gain curves, the f32 runs
//! and the gain set. Every cell is computed from the runs it shows.

use std::fmt::Write as _;

use rsp_experiment::run::{RunResult, find};
use rsp_experiment::scenario::{ControllerKind, Gains};

use super::paper;
use super::plan::{Curve, Row};

/// `max |e_x| / mean |e_x| [deg] / peak |tau| / roughness [N·m]` of a run, or how it
/// ended early.
pub(super) fn cell(r: Option<&RunResult>) -> String {
    match r {
        Some(r) => match (r.unstable_at(), &r.metrics) {
            (None, Some(m)) => format!(
                "{:.4} / {:.4} / {:.3} / {:.4}",
                m.max_err_deg, m.mean_err_deg, m.peak_tau_nm, m.roughness_nm
            ),
            (Some(t), _) => format!("unstable at {t:.3} s"),
            (None, None) => "no tick".into(),
        },
        None => "–".into(),
    }
}
/// A markdown table: one row per scenario, one column per controller of `kinds`, cells
/// `max |e_x| / mean |e_x| [deg] / peak |tau| [N·m] / roughness [N·m]`.
pub fn table_of(runs: &[RunResult], scenarios: &[&str], kinds: &[ControllerKind]) -> String {
    let mut t = String::from("| scenario |");
    for k in kinds {
        let _ = write!(t, " {} |", k.name());
    }
    t.push_str("\n| --- |");
    t.push_str(&" --- |".repeat(kinds.len()));
    t.push('\n');
    for s in scenarios {
        let _ = write!(t, "| {s} |");
        for k in kinds {
            let _ = write!(t, " {} |", cell(find(runs, s, *k)));
        }
        t.push('\n');
    }
    t
}
/// Table IV, ours beside the paper's, with the ratios ours/paper, every cell.
pub fn table_iv_vs_paper(runs: &[RunResult], scenarios: &[&str]) -> String {
    let mut t = String::from(
        "| scenario | controller | ours max / mean [deg] | paper max / mean [deg] | ours/paper max | ours/paper mean | ours peak \\|tau\\| / roughness [N·m] |\n| --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for s in scenarios {
        for k in ControllerKind::ALL {
            let ours = find(runs, s, k);
            let m = ours.and_then(RunResult::stable_metrics);
            let paper = paper::table_iv(s, k);
            let ratio = |o: Option<f64>, p: Option<f64>| match (o, p) {
                (Some(o), Some(p)) => format!("{:.3}", o / p),
                _ => "–".into(),
            };
            let _ = writeln!(
                t,
                "| {s} | {} | {} | {} | {} | {} | {} |",
                k.name(),
                match (m, ours) {
                    (Some(m), _) => format!("{:.4} / {:.4}", m.max_err_deg, m.mean_err_deg),
                    (None, r) => cell(r),
                },
                paper.map_or("(not run in the paper)".into(), |(a, b)| format!(
                    "{a} / {b}"
                )),
                ratio(m.map(|m| m.max_err_deg), paper.map(|p| p.0)),
                ratio(m.map(|m| m.mean_err_deg), paper.map(|p| p.1)),
                m.map_or("–".into(), |m| format!(
                    "{:.3} / {:.4}",
                    m.peak_tau_nm, m.roughness_nm
                )),
            );
        }
    }
    t
}
/// Table V: the compensated controllers per case, and how well each observer tracked.
pub fn table5(runs: &[RunResult], cases: &[&str]) -> String {
    let mut t = table_of(runs, cases, &ControllerKind::RESISTANCE);
    t.push_str("\nObserver tracking after the first second (RMS of |estimate − tau_ext| / peak of the residual |tau_ext − LPM|):\n\n| scenario | stbc+rlpm | ctc+rlpm |\n| --- | --- | --- |\n");
    for s in cases {
        let _ = write!(t, "| {s} |");
        for k in [ControllerKind::StbcRlpm, ControllerKind::CtcRlpm] {
            let cell = find(runs, s, k)
                .and_then(|r| r.observer)
                .map_or("–".into(), |o| {
                    format!(
                        "{:.4} / {:.3} N·m = {:.1} %",
                        o.rms_nm,
                        o.peak_residual_nm,
                        100.0 * o.rms_nm / o.peak_residual_nm
                    )
                });
            let _ = write!(t, " {cell} |");
        }
        t.push('\n');
    }
    t
}
pub(super) fn names(kinds: &[ControllerKind]) -> String {
    kinds
        .iter()
        .map(|k| k.name())
        .collect::<Vec<_>>()
        .join(" < ")
}
/// The sensitivity table: each row a set of runs differing from Table IV's in one setting;
/// cells `max |e_x| [deg] / roughness [N·m]`; the ranking, and whether it is the paper's.
pub fn sensitivity(runs: &[RunResult], rows: &[Row]) -> (String, Vec<String>) {
    let mut t = String::from("| row | setting | scenario |");
    for k in ControllerKind::ALL {
        let _ = write!(t, " {} |", k.name());
    }
    t.push_str(" ranking by max \\|e_x\\| | the paper's ranking? |\n| --- | --- | --- |");
    t.push_str(&" --- |".repeat(ControllerKind::ALL.len() + 2));
    t.push('\n');
    let mut paper_order_holds = Vec::new();
    let Some(baseline) = rows.first() else {
        return (t, paper_order_holds);
    };
    for (number, row) in rows.iter().enumerate() {
        for s in &row.scenarios {
            let run = |k: ControllerKind| row.run(baseline, runs, s, k);
            let _ = write!(t, "| {} | {} | {s} |", number + 1, row.label);
            for k in ControllerKind::ALL {
                let text = match run(k).map(|r| (r, r.stable_metrics())) {
                    Some((_, Some(m))) => format!("{:.4} / {:.4}", m.max_err_deg, m.roughness_nm),
                    Some((r, None)) => cell(Some(r)),
                    None => "–".into(),
                };
                let _ = write!(t, " {text} |");
            }
            let paper = paper::paper_ranking(s);
            let ours = paper::ranking(&ControllerKind::ALL.map(run));
            let ours_of_paper: Vec<ControllerKind> =
                ours.iter().copied().filter(|k| paper.contains(k)).collect();
            let same = ours_of_paper == paper;
            if same {
                paper_order_holds.push(format!("{} / {s}", row.label));
            }
            let _ = writeln!(
                t,
                " {} | {} |",
                names(&ours),
                if same { "yes" } else { "no" }
            );
        }
    }
    (t, paper_order_holds)
}
/// A gain curve as a table: one row per value, per scenario `max |e_x| / roughness`.
pub fn curve(runs: &[RunResult], c: &Curve, scenarios: &[&str]) -> String {
    let mut t = format!("| {} [{}] |", c.gain, c.unit);
    for s in scenarios {
        let _ = write!(t, " {s} |");
    }
    t.push_str("\n| --- |");
    t.push_str(&" --- |".repeat(scenarios.len()));
    t.push('\n');
    for (value, suffix) in &c.points {
        let mark = if (*value - c.chosen).abs() <= 1e-12 * c.chosen.abs().max(1.0) {
            " (chosen)"
        } else {
            ""
        };
        let _ = write!(t, "| {value}{mark} |");
        for s in scenarios {
            let r = find(runs, &format!("{s}.{suffix}"), c.controller);
            let text = match r.map(|r| (r, r.stable_metrics())) {
                Some((_, Some(m))) => format!(
                    "{:.4}° / {:.4} N·m (peak {:.2} N·m)",
                    m.max_err_deg, m.roughness_nm, m.peak_tau_nm
                ),
                Some((r, None)) => cell(Some(r)),
                None => "–".into(),
            };
            let _ = write!(t, " {text} |");
        }
        t.push('\n');
    }
    t
}
/// For each Table IV scenario and controller: the setting of the sensitivity study that
/// moves its max |e_x| the most from the shipped run's, and by how much.
pub fn movers(runs: &[RunResult], rows: &[Row]) -> String {
    let Some(baseline) = rows.first() else {
        return String::new();
    };
    let mut md = String::new();
    for s in crate::reproduce::plan::TABLE4 {
        for k in ControllerKind::ALL {
            let err = |name: &str| {
                find(runs, name, k)
                    .and_then(RunResult::stable_metrics)
                    .map(|m| m.max_err_deg)
            };
            let Some(base) = err(&baseline.name(s)) else {
                continue;
            };
            let best = rows
                .iter()
                .skip(1)
                .filter(|r| r.scenarios.contains(&s) && r.kinds.contains(&k))
                .filter_map(|r| err(&r.name(s)).map(|e| (r, e)))
                .max_by(|a, b| (a.1 / base).ln().abs().total_cmp(&(b.1 / base).ln().abs()));
            if let Some((row, e)) = best {
                let _ = writeln!(
                    md,
                    "- `{}` in `{s}`: most moved by \"{}\", {base:.4}° → {e:.4}° ({:+.0} %).",
                    k.name(),
                    row.label,
                    100.0 * (e / base - 1.0)
                );
            }
        }
    }
    md
}
/// For every Table IV cell the paper has: the setting of the sensitivity study whose run
/// comes closest to the paper's max |e_x| (by the ratio's distance from 1 on a log scale).
pub fn closest_settings(runs: &[RunResult], rows: &[Row]) -> String {
    let mut t = String::from(
        "| scenario | controller | paper max [deg] | closest setting | ours there [deg] | ratio |\n| --- | --- | --- | --- | --- | --- |\n",
    );
    for &(scenario, k, paper_max, _) in &paper::TABLE_IV {
        let best = rows
            .iter()
            .filter(|r| r.open_question && r.scenarios.contains(&scenario))
            .filter_map(|r| {
                r.run(rows.first()?, runs, scenario, k)
                    .and_then(RunResult::stable_metrics)
                    .map(|m| (r, m.max_err_deg))
            })
            .min_by(|a, b| {
                (a.1 / paper_max)
                    .ln()
                    .abs()
                    .total_cmp(&(b.1 / paper_max).ln().abs())
            });
        if let Some((row, ours)) = best {
            let _ = writeln!(
                t,
                "| {scenario} | {} | {paper_max} | {} | {ours:.4} | {:.3} |",
                k.name(),
                row.label,
                ours / paper_max
            );
        }
    }
    t
}
/// A relative difference in per cent, to three significant digits.
pub(super) fn percent(d: f64) -> String {
    format!("{:+.2e} %", 100.0 * d)
}
/// Table IV on the single-precision controller model: for every `f32` run, its `f64` run's
/// max |e_x| [deg] and roughness [N·m] beside its own, and the relative differences
/// `f32/f64 − 1`.
pub fn table_iv_f32(runs: &[RunResult], f32_runs: &[RunResult], scenarios: &[&str]) -> String {
    let mut t = String::from(
        "| scenario | controller | max \\|e_x\\| f64 [deg] | max \\|e_x\\| f32 [deg] | difference | roughness f64 [N·m] | roughness f32 [N·m] | difference |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for s in scenarios {
        for single in f32_runs.iter().filter(|r| r.scenario == *s) {
            let double = find(runs, s, single.controller);
            let (a, b) = (
                single.stable_metrics(),
                double.and_then(RunResult::stable_metrics),
            );
            let (max, rough) = match (a, b) {
                (Some(a), Some(b)) => (
                    format!(
                        "{:.6} | {:.6} | {}",
                        b.max_err_deg,
                        a.max_err_deg,
                        percent(a.max_err_deg / b.max_err_deg - 1.0)
                    ),
                    format!(
                        "{:.6} | {:.6} | {}",
                        b.roughness_nm,
                        a.roughness_nm,
                        percent(a.roughness_nm / b.roughness_nm - 1.0)
                    ),
                ),
                _ => (
                    format!("{} | {} | –", cell(double), cell(Some(single))),
                    "– | – | –".into(),
                ),
            };
            let _ = writeln!(
                t,
                "| {s} | {} | {max} | {rough} |",
                single.controller.name()
            );
        }
    }
    t
}
/// The gain set, from the gains the runs used.
pub fn gains_table(g: &Gains) -> String {
    let mut md = String::from(
        "### The gain set\n\nTable III gives Kp, Kd, Ga, A and gamma; the rest are this project's choices, \
         made by the curves above.\n\n| controller | gains |\n| --- | --- |\n",
    );
    let _ = writeln!(
        md,
        "| stbc (and stbc-elementwise, stbc+lpm, stbc+rlpm) | Kp = {}·I, Kd = {}·I, Ga = {}·I; B = {}·I, Upsilon = {}·I (P = Upsilon (2B)⁻¹ = {}·I), epsilon = {} rad/s² |",
        g.stbc.pd.kp.x,
        g.stbc.pd.kd.x,
        g.stbc.ga.x,
        g.stbc.b.x,
        g.stbc.upsilon.x,
        g.stbc.p().x,
        g.stbc.epsilon
    );
    let _ = writeln!(
        md,
        "| stbc-integral | Kp = {}·I, Kd = {}·I, Ga = {}·I, B = {}·I, Upsilon = {}·I, leakage {} |",
        g.stbc_integral.pd.kp.x,
        g.stbc_integral.pd.kd.x,
        g.stbc_integral.ga.x,
        g.stbc_integral.b.x,
        g.stbc_integral.upsilon.x,
        g.stbc_integral.leakage
    );
    let _ = writeln!(
        md,
        "| ctc (and ctc+rlpm) | Kp = Kd = {}·I (Table III) |",
        g.ctc.kp.x
    );
    let _ = writeln!(
        md,
        "| smc | Kp = {}·I, Kd = {}·I, A = {}·I, gamma = {}·I; boundary layer Phi = {} rad/s |",
        g.smc.pd.kp.x, g.smc.pd.kd.x, g.smc.a.x, g.smc.gamma.x, g.smc.boundary_layer.x
    );
    let w = &g.smc_tde.switching;
    let _ = writeln!(
        md,
        "| smc-tde | Kp = {}·I, Kd = {}·I, A = {}·I; Mbar = {}·Ĥ(home), Phi = {} rad/s, adaptive switching gain: rate {} 1/s², vicinity {} rad/s, floor {} rad/s² |\n",
        g.smc_tde.pd.kp.x,
        g.smc_tde.pd.kd.x,
        g.smc_tde.a.x,
        g.mbar_scale,
        g.smc_tde.boundary_layer.x,
        w.rate.x,
        w.vicinity.x,
        w.floor.x
    );
    md
}
