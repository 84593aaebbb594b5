//! `report.md` of `rspm reproduce`. Every number and every comparison in it is computed
//! from the runs and the scenario files it reports; the paper's figures come from
//! [`super::paper`].

use std::fmt::Write as _;

use crate::report::paper::{self, Verdict, find};
use crate::reproduce::plan::{Curve, Plan, Row};
use rsp_experiment::run::RunResult;
use rsp_experiment::scenario::{ControllerKind, Gains, Scenario};

/// `max |e_x| / mean |e_x| [deg] / peak |tau| / roughness [N·m]` of a run, or how it
/// ended early.
fn cell(r: Option<&RunResult>) -> String {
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

/// Runs ordered by max |e_x|, unstable ones last.
fn ranking(runs: &[Option<&RunResult>]) -> Vec<ControllerKind> {
    let mut ranked: Vec<(ControllerKind, f64)> = runs
        .iter()
        .flatten()
        .map(|r| {
            let e = r.stable_metrics().map_or(f64::INFINITY, |m| m.max_err_deg);
            (r.controller, e)
        })
        .collect();
    ranked.sort_by(|a, b| a.1.total_cmp(&b.1));
    ranked.into_iter().map(|(k, _)| k).collect()
}

/// The paper's ranking by max |e_x| of the controllers it ran in `scenario`.
fn paper_ranking(scenario: &str) -> Vec<ControllerKind> {
    let mut cells: Vec<(ControllerKind, f64)> = paper::TABLE_IV
        .iter()
        .filter(|(s, ..)| *s == scenario)
        .map(|&(_, k, max, _)| (k, max))
        .collect();
    cells.sort_by(|a, b| a.1.total_cmp(&b.1));
    cells.into_iter().map(|(k, _)| k).collect()
}

fn names(kinds: &[ControllerKind]) -> String {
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
            let paper = paper_ranking(s);
            let ours = ranking(&ControllerKind::ALL.map(run));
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

/// How the curve's gain was chosen, and whether these runs agree.
fn choice(runs: &[RunResult], plan: &Plan, c: &Curve) -> String {
    use crate::reproduce::plan::{CHATTER_MARGIN, Rule};
    match c.rule {
        Rule::ThinnestWithoutChatter => match c.pick(runs) {
            Some(pick) => format!(
                "Rule: the thinnest layer of the grid that does not chatter (peak |tau| within {:.0} % of the widest \
                 layer's in every Table IV scenario, as for every wider one), with x and xdot measured as shipped. \
                 On these runs it picks **{pick}**; the gain set uses {} ({}).",
                100.0 * CHATTER_MARGIN,
                c.chosen,
                if pick == c.chosen { "the same" } else { "a different value: the curve has moved" }
            ),
            None => "Rule: the thinnest layer that does not chatter; a run it needs is missing or unstable.".into(),
        },
        Rule::NoEffect => match c.spread(runs) {
            Some(spread) => format!(
                "With x and xdot measured the gain has no measurable effect: max |e_x| over the grid within {spread:.4}° \
                 in every Table IV scenario (the bound for \"no effect\" is {}°: {}). The gain set uses {}, chosen by \
                 what it does with only x measured (`docs/controllers.md`).",
                crate::reproduce::plan::NO_EFFECT_DEG,
                if spread <= crate::reproduce::plan::NO_EFFECT_DEG { "within it" } else { "**beyond it: the curve has moved**" },
                c.chosen
            ),
            None => "A run of this curve is missing or unstable.".into(),
        },
        Rule::OtherMeasurement => format!(
            "The same grid with only x measured (not the rule's: it takes the shipped measurement model); the gain \
             set uses {}.",
            c.chosen
        ),
        Rule::StabilityCondition => stability_condition(plan, c),
        Rule::TradeOff => format!(
            "No rule picks this gain; what the grid does, per scenario: {}. The gain set uses {}.",
            crate::reproduce::plan::TABLE4
                .iter()
                .map(|s| format!("{s}: {}", trend(runs, c, s)))
                .collect::<Vec<_>>()
                .join("; "),
            c.chosen
        ),
    }
}

/// TDE's stability condition for each value of an `Mbar` curve, computed over a 5° grid of
/// the workspace with the plant's `H` and each Table IV scenario's `Mbar`, and the value
/// with the widest margin.
fn stability_condition(plan: &Plan, c: &Curve) -> String {
    use crate::reproduce::plan::TABLE4;
    let grid = rsp_model::workspace_box::grid(5.0);
    let Some(Ok(inertias)) = plan
        .scenario(TABLE4[0])
        .map(|s| rsp_model::tde_stability::inertias(&s.plant, &grid))
    else {
        return "TDE's stability condition could not be evaluated: the plant refused a workspace pose.".into();
    };
    let mut rows = Vec::new();
    for (value, suffix) in &c.points {
        let worst: Option<Vec<f64>> = TABLE4
            .iter()
            .map(|s| {
                plan.scenario(&format!("{s}.{suffix}"))
                    .map(|v| rsp_model::tde_stability::worst(&inertias, &v.gains.smc_tde.mbar))
            })
            .collect();
        if let Some(w) = worst {
            rows.push((*value, w));
        }
    }
    let of = |w: &[f64]| w.iter().copied().fold(0.0, f64::max);
    let best = rows
        .iter()
        .map(|(_, w)| of(w))
        .fold(f64::INFINITY, f64::min);
    let pick = rows
        .iter()
        .filter(|(_, w)| of(w) <= best + 1e-4)
        .map(|(v, _)| *v)
        .fold(f64::NEG_INFINITY, f64::max);
    format!(
        "Rule: TDE's stability condition |I − H⁻¹ Mbar|₂ < 1 over the workspace, the plant's H against each \
         scenario's Mbar (c times its controller model's H at home). Worst over a 5° grid ({} poses), per scenario \
         ({}): {}. The widest margin is at c = **{pick}** (ties within 1e-4 go to the larger c); the gain set uses \
         {} ({}). The table shows what that costs in closed loop.",
        grid.len(),
        TABLE4.join(" / "),
        rows.iter()
            .map(|(v, w)| format!(
                "c = {v}: {}",
                w.iter()
                    .map(|x| format!("{x:.4}"))
                    .collect::<Vec<_>>()
                    .join(" / ")
            ))
            .collect::<Vec<_>>()
            .join("; "),
        c.chosen,
        if pick == c.chosen {
            "the same"
        } else {
            "a different value"
        }
    )
}

/// How max |e_x| and roughness move as the curve's gain grows, in `scenario`, in words.
fn trend(runs: &[RunResult], c: &Curve, scenario: &str) -> String {
    let mut points: Vec<(f64, f64, f64)> = c
        .points
        .iter()
        .filter_map(|(v, suffix)| {
            find(runs, &format!("{scenario}.{suffix}"), c.controller)
                .and_then(RunResult::stable_metrics)
                .map(|m| (*v, m.max_err_deg, m.roughness_nm))
        })
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let monotone = |f: fn(&(f64, f64, f64)) -> f64| {
        let values: Vec<f64> = points.iter().map(f).collect();
        if values.windows(2).all(|w| w[1] < w[0]) {
            "falls"
        } else if values.windows(2).all(|w| w[1] > w[0]) {
            "rises"
        } else {
            "is not monotone"
        }
    };
    format!(
        "max |e_x| {} and roughness {} with it",
        monotone(|p| p.1),
        monotone(|p| p.2)
    )
}

/// Where the shipped scenarios come from and what every run shares, from the scenarios.
fn setup(plan: &Plan) -> String {
    // The timing every shipped scenario shares, or each one's where they differ.
    let timing = |s: &Scenario| {
        let st = &s.settings;
        format!(
            "{} s at {} Hz, the plant integrated by RK4 with {} sub-steps per tick",
            st.duration,
            1.0 / st.period,
            st.substeps
        )
    };
    let mut timings: Vec<String> = plan.jobs.iter().map(|(s, _)| timing(s)).collect();
    timings.sort();
    timings.dedup();
    let timing = match timings.as_slice() {
        [one] => format!("Every run: {one}"),
        _ => format!("The runs: {}", timings.join("; ")),
    };
    format!(
        "Generated by `rspm reproduce` from the shipped `scenarios/*.toml`. {timing} and zero-order hold, on the \
         generated model of the true robot; each controller on the generated parametric model of its scenario's \
         controller model. Cells: **max |e_x| / mean |e_x| [deg] / peak |tau| [N·m] / torque roughness [N·m]**, where \
         the roughness is the RMS over the run of the tick-to-tick change of the torque vector, \
         `sqrt(mean_k |tau(k) − tau(k−1)|²)`: the measure behind the paper's \"oscillatory torques\".\n"
    )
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

/// Settings of a scenario that the paper leaves open, in words.
fn describe_settings(s: &Scenario) -> String {
    let f = &s.source.file;
    let cm = &f.controller_model;
    let model = if cm.inertia_scale == 1.0 && cm.kinematic_scale == 1.0 {
        "the controllers' model exact".to_owned()
    } else {
        format!(
            "the controllers' model with inertia ×{} ({}) and kinematics ×{} ({})",
            cm.inertia_scale,
            cm.inertia_reading.name(),
            cm.kinematic_scale,
            cm.kinematic_reading.name()
        )
    };
    let noise = if s.noise.0 > 0.0 {
        format!("noise {} % of each signal's peak", 100.0 * s.noise.0)
    } else {
        "no noise".to_owned()
    };
    let d = &s.disturbance;
    let disturbance = if d.pulses.is_empty() && d.sines.is_empty() {
        "no disturbance".to_owned()
    } else {
        let count = |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
        format!(
            "{} and {}",
            count(d.pulses.len(), "disturbance pulse"),
            count(d.sines.len(), "sine")
        )
    };
    // The LPM as the file states it (Table V's N·m/deg), not as the runtime holds it.
    let ankle = match (&s.ankle, &f.lpm) {
        (Some(_), Some(lpm)) => format!(
            ", the ankle on the plant, LPM F_r0 = {} N·m, K_df = {}, K_pf = {} N·m/deg, observer gain {}/s",
            lpm.f_r0_nm, lpm.k_df_nm_per_deg, lpm.k_pf_nm_per_deg, lpm.observer_gain
        ),
        (Some(_), None) => ", the ankle on the plant".to_owned(),
        _ => String::new(),
    };
    format!(
        "{model}; measurement {}; {noise}; {disturbance}{ankle}",
        f.measurement.name()
    )
}

/// One line per scenario: its name and settings.
fn settings_list(plan: &Plan, names: &[&str]) -> String {
    names
        .iter()
        .filter_map(|n| {
            plan.scenario(n)
                .map(|s| format!("- `{n}`: {}.\n", describe_settings(s)))
        })
        .collect()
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
fn percent(d: f64) -> String {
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

/// A relative difference and the run it is of (`scenario / controller`).
type Extreme = Option<(f64, String)>;

/// The largest |relative difference| of max |e_x| and of roughness between the `f32` runs
/// and their `f64` runs, each with its run, and how many runs are stable in both.
fn f32_extremes(runs: &[RunResult], f32_runs: &[RunResult]) -> (Extreme, Extreme, usize) {
    let pairs: Vec<(&RunResult, f64, f64)> = f32_runs
        .iter()
        .filter_map(|r| {
            let a = r.stable_metrics()?;
            let b = find(runs, &r.scenario, r.controller)?.stable_metrics()?;
            Some((
                r,
                a.max_err_deg / b.max_err_deg - 1.0,
                a.roughness_nm / b.roughness_nm - 1.0,
            ))
        })
        .collect();
    let worst = |f: fn(&(&RunResult, f64, f64)) -> f64| {
        pairs
            .iter()
            .max_by(|a, b| f(a).abs().total_cmp(&f(b).abs()))
            .map(|p| {
                (
                    f(p),
                    format!("{} / {}", p.0.scenario, p.0.controller.name()),
                )
            })
    };
    (worst(|p| p.1), worst(|p| p.2), pairs.len())
}

/// The report's section on the single-precision controller model.
fn f32_section(runs: &[RunResult], f32_runs: &[RunResult]) -> String {
    use crate::reproduce::plan::TABLE4;
    let (max, rough, stable) = f32_extremes(runs, f32_runs);
    let within = f32_runs
        .iter()
        .filter_map(|r| {
            let a = r.stable_metrics()?;
            let b = find(runs, &r.scenario, r.controller)?.stable_metrics()?;
            Some((a.max_err_deg / b.max_err_deg - 1.0).abs() <= 0.01)
        })
        .filter(|w| *w)
        .count();
    let worst = |w: Extreme| w.map_or("–".into(), |(d, run)| format!("{} ({run})", percent(d)));
    format!(
        "## Table IV on the single-precision controller model\n\nThe Table IV scenarios again, every controller \
         on its controller model evaluated in `f32` (`ankle_3rcc_parametric::model_f32`: the measurement rounded to \
         `f32`, the parameters and the model in `f32`, the terms widened back to `f64` for the control law), the \
         plant and everything else as above, in `f64`. Differences are `f32/f64 − 1`.\n\n{}\n{} of {} runs stable \
         in both precisions; {within} with max |e_x| within 1 % of the `f64` run's. The largest difference of max \
         |e_x|: {}; of roughness: {}.\n",
        table_iv_f32(runs, f32_runs, &TABLE4),
        stable,
        f32_runs.len(),
        worst(max),
        worst(rough)
    )
}

/// The report. `timing` is the runs' wall time [s] and how many ran at a time.
pub fn report(
    runs: &[RunResult],
    f32_runs: &[RunResult],
    plan: &Plan,
    figures: &[(String, String)],
    (wall_s, threads): (f64, usize),
) -> String {
    use crate::reproduce::plan::{IDEAL, ROBUSTNESS, TABLE4, TABLE5};
    let mut md = String::new();
    let _ = writeln!(md, "# rspm reproduce: Tables IV and V beside the paper's\n");
    md.push_str(&setup(plan));
    let _ = writeln!(
        md,
        "\n## Table IV, ours beside the paper's\n\nThe paper's plant is a co-simulation of its CAD model and several of its \
         constants are not given (docs/model.md §10), so equal numbers are not expected; the ratios say how far apart they are.\n\n{}",
        table_iv_vs_paper(runs, &TABLE4)
    );
    md.push_str(&settings_list(plan, &TABLE4));
    let _ = writeln!(md, "\nAll of our Table IV runs:\n\n{}", {
        let mut kinds = ControllerKind::ALL.to_vec();
        kinds.extend(ControllerKind::VARIANTS);
        table_of(runs, &TABLE4, &kinds)
    });
    let claims = table_iv_claims(runs);
    let _ = writeln!(
        md,
        "## The paper's claims, checked on these runs\n\n{}",
        paper::verdicts_md(&claims)
    );
    let _ = writeln!(
        md,
        "## The element-wise reading and the integral-action STBC\n\n`stbc-elementwise` is the paper's law with \
         `eta_hat ⊙ sat(h)` in place of `|eta_hat| sat(h)` (docs/model.md §8: not the paper's reading; shown as a finding); \
         `stbc-integral` is this project's earlier reconstruction (integral action on `zbar`), not the paper's.\n"
    );
    for s in TABLE4 {
        for k in ControllerKind::VARIANTS {
            let _ = writeln!(md, "- `{s}`, `{}`: {}.", k.name(), cell(find(runs, s, k)));
        }
    }
    let (table, holds) = sensitivity(runs, &plan.sensitivity);
    let total: usize = plan.sensitivity.iter().map(|r| r.scenarios.len()).sum();
    let _ = writeln!(
        md,
        "\n## What the paper leaves open: a sensitivity study\n\n![max |e_x| per setting](figures/sensitivity.png)\n\nEach row is a set of runs that differs from Table IV's \
         in one setting the paper does not fix (docs/model.md §8, §9); a controller the setting cannot move keeps its Table IV \
         run. Cells: **max |e_x| [deg] / roughness [N·m]**. The last column says whether our ranking of the \
         controllers the paper ran is the paper's ({}).\n\n{table}\nThe paper's ranking holds in {} of {total} \
         settings × scenarios{}.\n",
        TABLE4
            .iter()
            .map(|s| format!("{s}: {}", names(&paper_ranking(s))))
            .collect::<Vec<_>>()
            .join("; "),
        holds.len(),
        if holds.is_empty() {
            String::new()
        } else {
            format!(": {}", holds.join("; "))
        }
    );
    let _ = writeln!(
        md,
        "For each Table IV cell of the paper's, the setting the paper leaves open (rows of readings, not of this \
         project's gains) whose run comes closest to it:\n\n{}\nWhat moves which number: for each controller, the \
         setting that changes its max |e_x| the most from the shipped run's.\n\n{}",
        closest_settings(runs, &plan.sensitivity),
        movers(runs, &plan.sensitivity)
    );
    let _ = writeln!(
        md,
        "## The gains, and the curves that chose them\n\nOne gain set for every scenario (below); each curve varies \
         one gain of one controller in the three Table IV scenarios, everything else as shipped. Cells: **max \
         |e_x| / roughness (peak |tau|)**.\n"
    );
    for c in &plan.curves {
        let _ = writeln!(
            md,
            "### `{}` of `{}`{}\n\n{}\n{}\n",
            c.gain,
            c.controller.name(),
            if c.measurement == rsp_sim::MeasurementModel::PoseOnly {
                ", only x measured"
            } else {
                ""
            },
            curve(runs, c, &TABLE4),
            choice(runs, plan, c)
        );
    }
    if let Some(s) = plan.scenario(TABLE4[0]) {
        md.push_str(&gains_table(&s.gains));
        let differ: Vec<&str> = plan
            .jobs
            .iter()
            .map(|(j, _)| j)
            .filter(|j| !j.name.contains('.'))
            .filter(|j| {
                // Mbar follows each scenario's controller model; every other gain must agree.
                let mut a = j.gains;
                a.smc_tde.mbar = s.gains.smc_tde.mbar;
                a != s.gains
            })
            .map(|j| j.name.as_str())
            .collect();
        let _ = writeln!(
            md,
            "{}\n",
            if differ.is_empty() {
                "Every shipped scenario runs this gain set (Mbar follows each scenario's controller model).".to_owned()
            } else {
                format!(
                    "These shipped scenarios override it: {}.",
                    differ.join(", ")
                )
            }
        );
    }
    let _ = writeln!(
        md,
        "## The ideal case\n\n{}\n{}",
        settings_list(plan, &[IDEAL]),
        table_of(runs, &[IDEAL], &{
            let mut k = ControllerKind::ALL.to_vec();
            k.extend(ControllerKind::VARIANTS);
            k
        })
    );
    let _ = writeln!(
        md,
        "## Robustness beyond Table IV\n\nThe same controllers and gains on other trajectories:\n\n{}\n{}",
        settings_list(plan, &ROBUSTNESS),
        table_of(runs, &ROBUSTNESS, &ControllerKind::ALL)
    );
    let shipped: Vec<&str> = TABLE4
        .iter()
        .chain([&IDEAL])
        .chain(ROBUSTNESS.iter())
        .chain(TABLE5.iter())
        .copied()
        .collect();
    let unstable: Vec<String> = runs
        .iter()
        .filter(|r| !r.stable() && shipped.contains(&r.scenario.as_str()))
        .map(|r| format!("{} / {}", r.scenario, r.controller.name()))
        .collect();
    let _ = writeln!(
        md,
        "{}\n",
        if unstable.is_empty() {
            "Every run of the shipped scenarios is stable.".to_owned()
        } else {
            format!(
                "Unstable runs of the shipped scenarios: {}.",
                unstable.join(", ")
            )
        }
    );
    let _ = writeln!(
        md,
        "## Table V: the ankle's resistance\n\nThe plant carries the project's hysteretic ankle (`docs/ankle.md`); \
         each controller predicts it with the case's linear model (LPM, Eqs. 58-59), alone (`stbc+lpm`) or with the \
         momentum observer's residual (RLPM, `stbc+rlpm`, `ctc+rlpm`). The STBC inside is the paper's law.\n\n{}\n{}\n{}",
        settings_list(plan, &TABLE5),
        table5(runs, &TABLE5),
        paper::verdicts_md(&paper::table_v(runs, &TABLE5))
    );
    md.push_str(&f32_section(runs, f32_runs));
    let _ = writeln!(md, "\n## Figures\n");
    for (file, caption) in figures {
        let _ = writeln!(md, "### {caption}\n\n![{caption}](figures/{file})\n");
    }
    let count = runs.len() + f32_runs.len();
    // Each thread steps lockstep groups of runs: a run's own time is its group's.
    let thread_ms = wall_s * threads as f64 / count.max(1) as f64 * 1e3;
    let _ = writeln!(
        md,
        "## Timing\n\n{count} runs ({} of them on the single-precision model) in {wall_s:.1} s of wall time on \
         {threads} threads, each stepping lockstep groups of up to {} runs: {thread_ms:.0} ms of a thread per \
         run on average.",
        f32_runs.len(),
        rsp_experiment::run::LOCKSTEP_RUNS,
    );
    md
}

/// The paper's Table IV claims (Section 8) checked on the runs: the reductions, the ideal
/// case, and TDE's oscillatory torques as measured and with only x measured.
pub fn table_iv_claims(runs: &[RunResult]) -> Vec<Verdict> {
    use crate::reproduce::plan::{IDEAL, TABLE4};
    let mut claims = paper::reductions(runs);
    claims.push(paper::ideal_alike(runs, IDEAL));
    for s in TABLE4 {
        claims.push(paper::tde_roughest(runs, s, ""));
    }
    for s in TABLE4 {
        claims.push(paper::tde_roughest(
            runs,
            &format!("{s}.pose-only"),
            " (only x measured)",
        ));
    }
    claims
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

/// Verdicts as plain text for the terminal.
pub fn verdicts_text(verdicts: &[Verdict]) -> String {
    verdicts
        .iter()
        .map(|v| format!("  {}: {} ({})\n", v.word(), v.claim, v.evidence))
        .collect()
}
