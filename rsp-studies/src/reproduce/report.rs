//! `report.md` of `rspm reproduce`, written section by section, one function each. Every
//! number and every comparison in it is computed from the runs and the scenario files it
//! reports ([`super::tables`]); the paper's figures and claims come from [`super::paper`].

use std::fmt::Write as _;

use rsp_experiment::run::{RunResult, find};
use rsp_experiment::scenario::{ControllerKind, Scenario};
use rsp_sim::MeasurementModel;

use super::plan::{Curve, IDEAL, Plan, ROBUSTNESS, TABLE4, TABLE5};
use super::{paper, tables};

/// The report: its sections in order. `timing` is the runs' wall time [s] and how many ran
/// at a time.
pub fn report(
    runs: &[RunResult],
    f32_runs: &[RunResult],
    plan: &Plan,
    figures: &[(String, String)],
    timing: (f64, usize),
) -> String {
    [
        title(plan),
        table_iv(runs, plan),
        claims(runs),
        variants(runs),
        sensitivity(runs, plan),
        gains(runs, plan),
        ideal(runs, plan),
        robustness(runs, plan),
        table_v(runs, plan),
        f32_section(runs, f32_runs),
        figures_section(figures),
        timing_section(runs, f32_runs, timing),
    ]
    .concat()
}

/// The title, and where the runs come from.
fn title(plan: &Plan) -> String {
    format!(
        "# rspm reproduce: Tables IV and V beside the paper's\n\n{}",
        setup(plan)
    )
}

/// Table IV beside the paper's, the scenarios' settings, and all of our Table IV runs.
fn table_iv(runs: &[RunResult], plan: &Plan) -> String {
    let mut kinds = ControllerKind::ALL.to_vec();
    kinds.extend(ControllerKind::VARIANTS);
    format!(
        "\n## Table IV, ours beside the paper's\n\nThe paper's plant is a co-simulation of its CAD model and several of its \
         constants are not given (docs/model.md §10), so equal numbers are not expected; the ratios say how far apart they are.\n\n{}\n{}\nAll of our Table IV runs:\n\n{}\n",
        tables::table_iv_vs_paper(runs, &TABLE4),
        settings_list(plan, &TABLE4),
        tables::table_of(runs, &TABLE4, &kinds)
    )
}

/// The paper's Table IV claims, judged on the runs.
fn claims(runs: &[RunResult]) -> String {
    format!(
        "## The paper's claims, checked on these runs\n\n{}\n",
        paper::verdicts_md(&paper::table_iv_claims(runs))
    )
}

/// The two STBC variants beside Table IV.
fn variants(runs: &[RunResult]) -> String {
    let mut md = String::from(
        "## The element-wise reading and the integral-action STBC\n\n`stbc-elementwise` is the paper's law with \
         `eta_hat ⊙ sat(h)` in place of `|eta_hat| sat(h)` (docs/model.md §8: not the paper's reading; shown as a finding); \
         `stbc-integral` is this project's reconstruction with integral action on `zbar`, not the paper's.\n\n",
    );
    for s in TABLE4 {
        for k in ControllerKind::VARIANTS {
            let _ = writeln!(
                md,
                "- `{s}`, `{}`: {}.",
                k.name(),
                tables::cell(find(runs, s, k))
            );
        }
    }
    md
}

/// The sensitivity study of what the paper leaves open: its table, the settings closest to
/// the paper's cells, and what moves which number.
fn sensitivity(runs: &[RunResult], plan: &Plan) -> String {
    let (table, holds) = tables::sensitivity(runs, &plan.sensitivity);
    let total: usize = plan.sensitivity.iter().map(|r| r.scenarios.len()).sum();
    format!(
        "\n## What the paper leaves open: a sensitivity study\n\n![max |e_x| per setting](figures/sensitivity.png)\n\nEach row is a set of runs that differs from Table IV's \
         in one setting the paper does not fix (docs/model.md §8, §9); a controller the setting cannot move keeps its Table IV \
         run. Cells: **max |e_x| [deg] / roughness [N·m]**. The last column says whether our ranking of the \
         controllers the paper ran is the paper's ({}).\n\n{table}\nThe paper's ranking holds in {} of {total} \
         settings × scenarios{}.\n\n\
         For each Table IV cell of the paper's, the setting the paper leaves open (rows of readings, not of this \
         project's gains) whose run comes closest to it:\n\n{}\nWhat moves which number: for each controller, the \
         setting that changes its max |e_x| the most from the shipped run's.\n\n{}\n",
        TABLE4
            .iter()
            .map(|s| format!("{s}: {}", tables::names(&paper::paper_ranking(s))))
            .collect::<Vec<_>>()
            .join("; "),
        holds.len(),
        if holds.is_empty() {
            String::new()
        } else {
            format!(": {}", holds.join("; "))
        },
        tables::closest_settings(runs, &plan.sensitivity),
        tables::movers(runs, &plan.sensitivity)
    )
}

/// The gain curves with how each chose its gain, and the gain set every scenario runs.
fn gains(runs: &[RunResult], plan: &Plan) -> String {
    let mut md = String::from(
        "## The gains, and the curves that chose them\n\nOne gain set for every scenario (below); each curve varies \
         one gain of one controller in the three Table IV scenarios, everything else as shipped. Cells: **max \
         |e_x| / roughness (peak |tau|)**.\n\n",
    );
    for c in &plan.curves {
        let _ = writeln!(
            md,
            "### `{}` of `{}`{}\n\n{}\n{}\n",
            c.gain,
            c.controller.name(),
            if c.measurement == MeasurementModel::PoseOnly {
                ", only x measured"
            } else {
                ""
            },
            tables::curve(runs, c, &TABLE4),
            choice(runs, plan, c)
        );
    }
    if let Some(s) = plan.scenario(TABLE4[0]) {
        md.push_str(&tables::gains_table(&s.gains));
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
    md
}

/// The ideal case: every controller on the exact model without noise.
fn ideal(runs: &[RunResult], plan: &Plan) -> String {
    let mut kinds = ControllerKind::ALL.to_vec();
    kinds.extend(ControllerKind::VARIANTS);
    format!(
        "## The ideal case\n\n{}\n{}\n",
        settings_list(plan, &[IDEAL]),
        tables::table_of(runs, &[IDEAL], &kinds)
    )
}

/// The same controllers and gains on other trajectories, and which shipped runs, if any,
/// went unstable.
fn robustness(runs: &[RunResult], plan: &Plan) -> String {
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
    format!(
        "## Robustness beyond Table IV\n\nThe same controllers and gains on other trajectories:\n\n{}\n{}\n{}\n\n",
        settings_list(plan, &ROBUSTNESS),
        tables::table_of(runs, &ROBUSTNESS, &ControllerKind::ALL),
        if unstable.is_empty() {
            "Every run of the shipped scenarios is stable.".to_owned()
        } else {
            format!(
                "Unstable runs of the shipped scenarios: {}.",
                unstable.join(", ")
            )
        }
    )
}

/// Table V: the ankle's resistance, with the paper's claims about it.
fn table_v(runs: &[RunResult], plan: &Plan) -> String {
    format!(
        "## Table V: the ankle's resistance\n\nThe plant carries the project's hysteretic ankle (`docs/ankle.md`); \
         each controller predicts it with the case's linear model (LPM, Eqs. 58-59), alone (`stbc+lpm`) or with the \
         momentum observer's residual (RLPM, `stbc+rlpm`, `ctc+rlpm`). The STBC inside is the paper's law.\n\n{}\n{}\n{}\n",
        settings_list(plan, &TABLE5),
        tables::table5(runs, &TABLE5),
        paper::verdicts_md(&paper::table_v(runs, &TABLE5))
    )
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
    let worst = |w: Extreme| {
        w.map_or("–".into(), |(d, run)| {
            format!("{} ({run})", tables::percent(d))
        })
    };
    format!(
        "## Table IV on the single-precision controller model\n\nThe Table IV scenarios again, every controller \
         on its controller model evaluated in `f32` (`ankle_3rcc_parametric::model_f32`: the measurement rounded to \
         `f32`, the parameters and the model in `f32`, the terms widened back to `f64` for the control law), the \
         plant and everything else as above, in `f64`. Differences are `f32/f64 − 1`.\n\n{}\n{} of {} runs stable \
         in both precisions; {within} with max |e_x| within 1 % of the `f64` run's. The largest difference of max \
         |e_x|: {}; of roughness: {}.\n",
        tables::table_iv_f32(runs, f32_runs, &TABLE4),
        stable,
        f32_runs.len(),
        worst(max),
        worst(rough)
    )
}

/// The figures, each under its caption.
fn figures_section(figures: &[(String, String)]) -> String {
    let mut md = String::from("\n## Figures\n\n");
    for (file, caption) in figures {
        let _ = writeln!(md, "### {caption}\n\n![{caption}](figures/{file})\n");
    }
    md
}

/// How long the runs took, and on how many threads.
fn timing_section(
    runs: &[RunResult],
    f32_runs: &[RunResult],
    (wall_s, threads): (f64, usize),
) -> String {
    let count = runs.len() + f32_runs.len();
    // Each thread steps lockstep groups of runs: a run's own time is its group's.
    let thread_ms = wall_s * threads as f64 / count.max(1) as f64 * 1e3;
    format!(
        "## Timing\n\n{count} runs ({} of them on the single-precision model) in {wall_s:.1} s of wall time on \
         {threads} threads, each stepping lockstep groups of up to {} runs: {thread_ms:.0} ms of a thread per \
         run on average.\n",
        f32_runs.len(),
        rsp_experiment::run::LOCKSTEP_RUNS,
    )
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
    let noise = if s.noise.relative > 0.0 {
        format!("noise {} % of each signal's peak", 100.0 * s.noise.relative)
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
