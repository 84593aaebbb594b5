//! The replays `rspm reproduce` writes beside its report, from the runs' traces.

use std::fmt::Write as _;

use crate::{Context, Error};

use super::plan::Plan;
use crate::replay::{DEFAULT_FPS, Meta, html};
use rsp_experiment::output::Staged;
use rsp_experiment::run::RunResult;
use rsp_experiment::scenario::ControllerKind;

/// The runs replayed: each Table IV scenario with the paper's four controllers, and
/// Table V's case 3 with the STBC and the RLPM.
pub const RUNS: [(&str, ControllerKind); 13] = {
    use ControllerKind::{Ctc, Smc, SmcTde, Stbc, StbcRlpm};
    [
        ("table4-upper", Stbc),
        ("table4-upper", Ctc),
        ("table4-upper", Smc),
        ("table4-upper", SmcTde),
        ("table4-lower", Stbc),
        ("table4-lower", Ctc),
        ("table4-lower", Smc),
        ("table4-lower", SmcTde),
        ("table4-disturbance", Stbc),
        ("table4-disturbance", Ctc),
        ("table4-disturbance", Smc),
        ("table4-disturbance", SmcTde),
        ("table5-case3", StbcRlpm),
    ]
};

/// Writes `replays/<scenario>-<controller>.html` into `out` for each of
/// [`RUNS`], each on its scenario's plant (the true robot), and returns the
/// report's section that links them.
pub fn write(out: &mut Staged, plan: &Plan, runs: &[RunResult]) -> Result<String, Error> {
    let mut md = String::from(
        "## Replays\n\nEach run below as a 3D replay: one HTML file (three.js inlined) that opens from disk in a \
         browser, with the robot, the desired pose as a ghost, the pose, error and torques per frame, and the \
         error-norm history (`docs/replay.md`).\n\n",
    );
    for (scenario, kind) in RUNS {
        let s = plan.scenario(scenario).ok_or_else(|| {
            Error::Invalid(format!("the study has no scenario `{scenario}` to replay"))
        })?;
        let run = runs
            .iter()
            .find(|r| r.scenario == scenario && r.controller == kind)
            .ok_or_else(|| {
                Error::Invalid(format!("the study has no run {scenario} / {}", kind.name()))
            })?;
        let file = format!("replays/{scenario}-{}.html", kind.name());
        let meta = Meta {
            title: format!("{scenario} / {}", kind.name()),
            source: format!(
                "rspm reproduce: the trace of {scenario} / {} ({})",
                kind.name(),
                match run.trace_stride {
                    1 => "every tick".to_owned(),
                    n => format!("every {n}th tick"),
                }
            ),
        };
        let page = html(&s.plant, &run.trace, &meta, DEFAULT_FPS)?;
        let path = out.file(&file)?;
        std::fs::write(&path, &page).with_context(|| format!("writing {}", path.display()))?;
        let _ = writeln!(
            md,
            "- [{scenario}, {}]({file}) ({} kB)",
            kind.name(),
            page.len().div_ceil(1000)
        );
    }
    Ok(md)
}
