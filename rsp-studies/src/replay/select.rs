//! Which run of a run folder (`rspm simulate --out DIR`) to replay.

use std::path::{Path, PathBuf};

use super::ReplayError;
use rsp_experiment::scenario::ControllerKind;

/// One run CSV of a run folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunCsv {
    /// The file.
    pub path: PathBuf,
    /// The scenario, from the name `<scenario>-<controller>.csv`.
    pub scenario: String,
    /// The controller, if the name ends in one.
    pub controller: Option<ControllerKind>,
}

impl RunCsv {
    /// The run a CSV file's name names: `<scenario>-<controller>.csv`, the longest
    /// controller name that ends it (so `x-smc-tde` is `smc-tde`, not `tde` of `x-smc`).
    pub fn of(path: &Path) -> Self {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let controller = ControllerKind::EVERY
            .into_iter()
            .filter(|k| {
                stem.len() > k.name().len() + 1 && stem.ends_with(&format!("-{}", k.name()))
            })
            .max_by_key(|k| k.name().len());
        let scenario = match controller {
            Some(k) => stem[..stem.len() - k.name().len() - 1].to_owned(),
            None => stem,
        };
        Self {
            path: path.to_path_buf(),
            scenario,
            controller,
        }
    }

    /// `scenario / controller` (or the scenario alone).
    pub fn title(&self) -> String {
        match self.controller {
            Some(k) => format!("{} / {}", self.scenario, k.name()),
            None => self.scenario.clone(),
        }
    }

    fn choice(&self) -> String {
        let name = self
            .path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        match self.controller {
            Some(k) => format!("{name} (--controller {})", k.name()),
            None => name,
        }
    }
}

/// The run CSVs of `dir`, by name: every `*.csv` but `summary.csv`.
pub fn run_csvs(dir: &Path) -> Result<Vec<RunCsv>, ReplayError> {
    let io = |source| ReplayError::Io {
        file: dir.display().to_string(),
        source,
    };
    let mut runs = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        let csv = path.extension().is_some_and(|e| e == "csv");
        if csv && path.is_file() && path.file_name().is_some_and(|n| n != "summary.csv") {
            runs.push(RunCsv::of(&path));
        }
    }
    runs.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(runs)
}

/// The run of `dir` to replay: the one of `controller`, or the only one. Refuses, listing
/// the runs, when there is none, several, or none of `controller`.
pub fn choose_csv(dir: &Path, controller: Option<ControllerKind>) -> Result<RunCsv, ReplayError> {
    let runs = run_csvs(dir)?;
    let choose = |reason: String, runs: &[RunCsv]| ReplayError::Choose {
        dir: dir.display().to_string(),
        reason,
        choices: runs.iter().map(RunCsv::choice).collect(),
    };
    if runs.is_empty() {
        return Err(ReplayError::NoRuns {
            dir: dir.display().to_string(),
        });
    }
    let Some(kind) = controller else {
        return match <[RunCsv; 1]>::try_from(runs) {
            Ok([one]) => Ok(one),
            Err(runs) => Err(choose(
                "several runs; pick one with --controller NAME, or give its CSV".into(),
                &runs,
            )),
        };
    };
    let matching: Vec<RunCsv> = runs
        .iter()
        .filter(|r| r.controller == Some(kind))
        .cloned()
        .collect();
    match <[RunCsv; 1]>::try_from(matching) {
        Ok([one]) => Ok(one),
        Err(m) if m.is_empty() => Err(choose(format!("no run of `{}`", kind.name()), &runs)),
        Err(m) => Err(choose(
            format!("several runs of `{}`; give its CSV", kind.name()),
            &m,
        )),
    }
}
