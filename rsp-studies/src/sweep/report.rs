//! `report.md` of a sweep: every number and every comparison from its summary.

use std::fmt::Write as _;

use super::manifest::Manifest;
use super::spec::Sweep;
use super::summary::{ControllerSummary, Quantiles, Summary};

fn num(v: Option<f64>) -> String {
    v.map_or_else(|| "–".into(), |v| format!("{v:.3}"))
}

fn percent(rate: f64) -> String {
    format!("{:.1} %", 100.0 * rate)
}

fn quantiles(q: &Quantiles) -> String {
    format!(
        "{} / {} / {} / {}",
        num(q.p50),
        num(q.p90),
        num(q.p99),
        num(q.max)
    )
}

/// The report of a whole sweep; `figures` are the file names under `figures/`.
pub fn markdown(sweep: &Sweep, manifest: &Manifest, s: &Summary, figures: &[String]) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Sweep `{}`\n", sweep.name);
    if !sweep.description.is_empty() {
        let _ = writeln!(md, "{}\n", sweep.description.trim());
    }
    let _ = writeln!(
        md,
        "{} samples × {} controllers = {} runs, seed {}; sweep file `{}` (sha256 `{}`). \
         Bases: {}. Rows: `rows.parquet` (one per run); figures from these rows only.\n",
        s.samples,
        sweep.controllers.len(),
        s.runs,
        sweep.seed,
        manifest.spec.origin,
        sweep.sha256,
        sweep
            .bases
            .iter()
            .map(|b| format!("`{}` ({})", b.file.name, b.origin))
            .collect::<Vec<_>>()
            .join(", ")
    );
    md.push_str("## Sampled quantities\n\n| quantity | distribution |\n| --- | --- |\n");
    for (q, d) in &sweep.parameters {
        let _ = writeln!(md, "| `{}` | {} |", q.name(), d.describe());
    }
    md.push_str(
        "\n## Per controller\n\n\
         Error and torque figures over the stable runs; quantiles are p50 / p90 / p99 / max. \
         Invalid: samples whose scenario did not validate, not run (neither stable nor \
         unstable); the stability rate is of the runs made.\n\n\
         | controller | runs | stable | unstable | invalid | stability rate | max \\|e_x\\| [deg] | mean \\|e_x\\| p50 [deg] | roughness [N·m] | peak \\|tau\\| [N·m] |\n\
         | --- | ---: | ---: | ---: | ---: | ---: | --- | ---: | --- | --- |\n",
    );
    for c in &s.controllers {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.controller,
            c.runs,
            c.stable,
            c.unstable,
            c.invalid,
            percent(c.stability_rate),
            quantiles(&c.max_err_deg),
            num(c.mean_err_deg.p50),
            quantiles(&c.roughness_nm),
            quantiles(&c.peak_tau_nm),
        );
    }
    md.push('\n');
    md.push_str(&ranking(s));
    md.push_str("\n## Worst runs\n\n");
    let _ = writeln!(
        md,
        "Failures first (earliest first), then the largest max |e_x|. `rspm sweep case DIR K` \
         writes sample K as a scenario file that `rspm simulate` reruns.\n"
    );
    md.push_str("| controller | sample | scenario | outcome | sampled values |\n| --- | ---: | --- | --- | --- |\n");
    for c in &s.controllers {
        for w in &c.worst {
            let outcome = match (&w.failure, w.unstable_at_s) {
                (Some(f), Some(t)) => format!("{f} at {t:.3} s"),
                (Some(f), None) => f.clone(),
                _ => format!("max \\|e_x\\| {} deg", num(w.max_err_deg)),
            };
            let values = w
                .values
                .iter()
                .map(|(n, v)| format!("{n} = {}", value(*v)))
                .collect::<Vec<_>>()
                .join(", ");
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} |",
                c.controller, w.index, w.scenario, outcome, values
            );
        }
    }
    md.push_str("\n## Figures\n\n");
    for f in figures {
        let _ = writeln!(md, "![{f}](figures/{f})\n");
    }
    md
}

/// Which controller the sweep finds most robust, and what that says about the paper's
/// claim that the STBC is.
fn ranking(s: &Summary) -> String {
    let mut by_rate: Vec<&ControllerSummary> = s.controllers.iter().collect();
    by_rate.sort_by(|a, b| b.stability_rate.total_cmp(&a.stability_rate));
    let order = by_rate
        .iter()
        .map(|c| format!("{} ({})", c.controller, percent(c.stability_rate)))
        .collect::<Vec<_>>()
        .join(", ");
    let mut text = format!("By stability rate: {order}.");
    let p90 = |c: &&ControllerSummary| c.max_err_deg.p90.unwrap_or(f64::INFINITY);
    if let Some(best) = s
        .controllers
        .iter()
        .min_by(|a, b| p90(a).total_cmp(&p90(b)))
        && best.max_err_deg.p90.is_some()
    {
        let _ = write!(
            text,
            " Lowest p90 max |e_x| over its stable runs: {} ({} deg).",
            best.controller,
            num(best.max_err_deg.p90)
        );
    }
    if let Some(stbc) = s.controllers.iter().find(|c| c.controller == "stbc") {
        let _ = write!(
            text,
            " The paper's claim that the STBC is the most robust {}.",
            stbc_verdict(s, stbc)
        );
    }
    text.push('\n');
    text
}

/// Whether the STBC is the most robust here: the highest stability rate alone, or shared
/// (then ranked by p90 max |e_x|), or not.
fn stbc_verdict(s: &Summary, stbc: &ControllerSummary) -> String {
    let top = s
        .controllers
        .iter()
        .map(|c| c.stability_rate)
        .fold(f64::NEG_INFINITY, f64::max);
    let leaders: Vec<&ControllerSummary> = s
        .controllers
        .iter()
        .filter(|c| c.stability_rate == top)
        .collect();
    let others: Vec<&str> = leaders
        .iter()
        .map(|c| c.controller)
        .filter(|n| *n != "stbc")
        .collect();
    if stbc.stability_rate < top {
        return format!(
            "does not hold in this sweep: {} stayed stable more often ({} against the STBC's {})",
            others.join(", "),
            percent(top),
            percent(stbc.stability_rate)
        );
    }
    if others.is_empty() {
        return format!(
            "holds in this sweep: it stayed stable most often ({})",
            percent(top)
        );
    }
    let p90 = |c: &ControllerSummary| c.max_err_deg.p90.unwrap_or(f64::INFINITY);
    let better: Vec<&str> = leaders
        .iter()
        .filter(|c| p90(c) < p90(stbc))
        .map(|c| c.controller)
        .collect();
    let tie = format!(
        "is not decided by stability here: the STBC shares the highest stability rate ({}) with {}",
        percent(top),
        others.join(", ")
    );
    if better.is_empty() {
        format!("{tie}, and has the lowest p90 max |e_x| of them")
    } else {
        let verb = if better.len() == 1 { "tracks" } else { "track" };
        format!(
            "{tie}, and {} {verb} the reference more closely (lower p90 max |e_x|)",
            better.join(", ")
        )
    }
}

/// A sampled value for a table: four decimals, or three significant digits when small.
fn value(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-2 {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}
