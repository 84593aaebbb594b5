//! `rspm replay`: a run as one self-contained 3D replay page.

use std::path::PathBuf;
use std::process::ExitCode;

use rsp_experiment::output::{self, Inputs};
use rsp_experiment::scenario::ControllerKind;
use rsp_studies::replay::{self, Meta, Recorder, RunCsv};

use super::ModelArgs;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// A run CSV (`rspm simulate`'s), or a run folder (`rspm simulate --out DIR`).
    #[arg(value_name = "RUN_DIR_OR_CSV")]
    run: PathBuf,
    #[command(flatten)]
    model: ModelArgs,
    /// In a run folder with several runs: the controller whose run to replay.
    #[arg(long, value_name = "NAME", value_parser = super::controller_kind())]
    controller: Option<ControllerKind>,
    /// Display rate [frames/s]: the run's samples nearest to each 1/fps instant. A run of
    /// more frames than a replay holds gets half the rate, as often as needed (a note on
    /// standard error says so).
    #[arg(long, default_value_t = replay::DEFAULT_FPS, value_parser = fps)]
    fps: f64,
    /// The HTML file to write.
    #[arg(long, value_name = "FILE.html")]
    out: PathBuf,
}

/// Why the frames are at `used` frames/s when `requested` was asked for.
fn lowered_fps_note(requested: f64, used: f64) -> String {
    format!(
        "note: --fps {requested} lowered to {used} frames/s: at {requested} the run has more \
         than {} frames, the most a replay holds, so it keeps one frame in {}",
        replay::MAX_FRAMES,
        requested / used
    )
}

fn fps(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (1.0..=1000.0).contains(&v) => Ok(v),
        _ => Err(format!("`{s}` is not a rate from 1 to 1000 frames/s")),
    }
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let params = args.model.load()?;
    let csv = if args.run.is_dir() {
        replay::choose_csv(&args.run, args.controller)?
    } else {
        let csv = RunCsv::of(&args.run);
        if let (Some(wanted), Some(named)) = (args.controller, csv.controller)
            && wanted != named
        {
            anyhow::bail!(
                "{} is a run of `{}`, not of `{}` (--controller picks a run in a run folder)",
                args.run.display(),
                named.name(),
                wanted.name()
            );
        }
        csv
    };
    let mut recorder = Recorder::new(args.fps);
    replay::read_csv(&csv.path, &mut recorder)?;
    let used_fps = recorder.fps();
    let meta = Meta {
        title: csv.title(),
        source: csv.path.display().to_string(),
    };
    let page = replay::html_of(&params, recorder, &meta)?;
    if used_fps < args.fps {
        super::stdio::note!("{}", lowered_fps_note(args.fps, used_fps));
    }
    let inputs = Inputs::of(std::iter::once(csv.path.clone()).chain(args.model.path()));
    output::write_file(&args.out, page.as_bytes(), &inputs)?;
    super::stdio::note!(
        "wrote {} ({} kB): {} on {}",
        args.out.display(),
        page.len().div_ceil(1000),
        meta.title,
        params.name
    );
    Ok(ExitCode::SUCCESS)
}
