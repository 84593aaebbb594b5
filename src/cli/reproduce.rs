//! `rspm reproduce`: Tables IV and V beside the paper's, the claims checked, the
//! sensitivity study and the gain curves, with a report.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use rspm::experiment::RunResult;
use rspm::output::Staged;
use rspm::report::{self, figures, markdown, paper};
use rspm::scenario::{ControllerKind, Scenario};
use rspm::study::{self, TABLE4, TABLE5};

use super::simulate::{run_jobs, workers, write};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory for report.md, results.json, summary.csv and figures/.
    #[arg(long, default_value = "out/reproduce")]
    out: PathBuf,
}

/// Collects the figures: each drawn into the staged output and listed with its caption.
struct Figures<'a> {
    out: &'a mut Staged,
    captions: Vec<(String, String)>,
}

impl Figures<'_> {
    fn draw(
        &mut self,
        file: String,
        caption: String,
        panels: Vec<figures::Panel>,
    ) -> anyhow::Result<()> {
        let path = self.out.file(format!("figures/{file}"))?;
        figures::draw(&path, &caption, &panels)
            .map_err(|e| anyhow::anyhow!("drawing {}: {e}", path.display()))?;
        self.captions.push((file, caption));
        Ok(())
    }

    /// A scenario's error-norm and torque figures.
    fn runs(&mut self, name: &str, torques: &str, set: &[&RunResult]) -> anyhow::Result<()> {
        self.draw(
            format!("{name}-error-norm.png"),
            format!("{name}: error norm"),
            vec![figures::error_norms(set)],
        )?;
        self.draw(
            format!("{name}-torques.png"),
            format!("{name}: {torques}"),
            figures::torques(set),
        )
    }
}

fn of<'a>(runs: &'a [RunResult], scenario: &str) -> Vec<&'a RunResult> {
    runs.iter().filter(|r| r.scenario == scenario).collect()
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let plan = study::plan()?;
    let mut out = Staged::new(&args.out)?;
    let jobs: Vec<(&Scenario, ControllerKind)> = plan
        .jobs
        .iter()
        .flat_map(|(s, kinds)| kinds.iter().map(move |k| (s, *k)))
        .collect();
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg:>40} [{bar:40}] {pos}/{len} runs, {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let started = std::time::Instant::now();
    let runs = run_jobs(&jobs, None, |name| {
        bar.set_message(name.to_owned());
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    let wall_s = started.elapsed().as_secs_f64();

    let mut figs = Figures {
        out: &mut out,
        captions: Vec::new(),
    };
    for name in TABLE4 {
        let mut set = of(&runs, name);
        set.retain(|r| ControllerKind::ALL.contains(&r.controller));
        figs.runs(name, "actuator torques", &set)?;
        figs.draw(
            format!("{name}-axis-errors.png"),
            format!("{name}: per-axis errors"),
            figures::axis_errors(&set),
        )?;
        let pose_only = of(&runs, &format!("{name}.pose-only"));
        figs.draw(
            format!("{name}-pose-only-torques.png"),
            format!("{name}, only x measured: actuator torques"),
            figures::torques(&pose_only),
        )?;
        if let Some(first) = set.first().filter(|_| name == "table4-disturbance") {
            figs.draw(
                format!("{name}-profile.png"),
                format!("{name}: the disturbance"),
                vec![figures::disturbance(first)],
            )?;
        }
    }
    figs.draw(
        "sensitivity.png".into(),
        "the sensitivity study: max |e_x| per setting".into(),
        figures::sensitivity(&runs, &plan.sensitivity),
    )?;
    for c in &plan.curves {
        let file = format!(
            "curve-{}-{}{}.png",
            c.controller.name(),
            c.gain.rsplit('.').next().unwrap_or(c.gain),
            if c.measurement == rspm::rsp_sim::MeasurementModel::PoseOnly {
                "-pose-only"
            } else {
                ""
            }
        );
        figs.draw(
            file,
            format!(
                "{} of {}: max |e_x| and roughness per Table IV scenario{}",
                c.gain,
                c.controller.name(),
                if c.measurement == rspm::rsp_sim::MeasurementModel::PoseOnly {
                    ", only x measured"
                } else {
                    ""
                }
            ),
            figures::curve(&runs, c, &TABLE4),
        )?;
    }
    let lpms: Vec<(String, rspm::rsp_runtime::resistance::Lpm)> = TABLE5
        .iter()
        .filter_map(|n| plan.scenario(n))
        .filter_map(|s| s.lpm.map(|(l, _)| (format!("LPM {}", s.name), l)))
        .collect();
    for name in TABLE5 {
        let set = of(&runs, name);
        if let Some(rlpm) = set
            .iter()
            .find(|r| r.controller == ControllerKind::StbcRlpm)
        {
            if name == TABLE5[0] {
                figs.draw(
                    "ankle-loop.png".into(),
                    "the actual ankle against the four linear models".into(),
                    vec![figures::ankle_loop(rlpm, &lpms)],
                )?;
            }
            figs.draw(
                format!("{name}-external.png"),
                format!("{name}: actual and estimated external torque"),
                figures::external_torques(rlpm),
            )?;
        }
        figs.runs(name, "control efforts", &set)?;
    }
    let captions = std::mem::take(&mut figs.captions);

    let refs: Vec<&RunResult> = runs.iter().collect();
    let json = report::results_json(&refs, |r| {
        let mut extra = serde_json::Map::new();
        if let Some((max, mean)) = paper::table_iv(&r.scenario, r.controller) {
            extra.insert("paper_max_err_deg".into(), max.into());
            extra.insert("paper_mean_err_deg".into(), mean.into());
        }
        extra
    });
    write(&mut out, "results.json", &json)?;
    write(&mut out, "summary.csv", &report::summary_csv(&refs))?;
    let mut md = markdown::report(&runs, &plan, &captions, wall_s, workers(jobs.len()));
    md.push_str(&rspm::replay::write_reproduce(&mut out, &plan, &runs)?);
    write(&mut out, "report.md", &md)?;
    let report_path = out.destination("report.md");
    out.commit().context("writing the report")?;

    // A closed standard output is an error (exit 2), not a panic.
    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "Table IV beside the paper's (max / mean |e_x| [deg]):\n\n{}",
        markdown::table_iv_vs_paper(&runs, &TABLE4)
    )?;
    let mut claims = markdown::table_iv_claims(&runs);
    claims.extend(paper::table_v(&runs, &TABLE5));
    writeln!(
        stdout,
        "The paper's claims:\n{}",
        markdown::verdicts_text(&claims)
    )?;
    let unstable = runs.iter().filter(|r| !r.stable()).count();
    writeln!(
        stdout,
        "{} runs in {wall_s:.1} s, {unstable} unstable (variants included); wrote {}",
        runs.len(),
        report_path.display()
    )?;
    Ok(ExitCode::SUCCESS)
}
