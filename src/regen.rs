//! Regeneration: a model file in, JSON expression graphs out, through the pinned CasADi.
//!
//! The Rust side loads and validates the model file (one validator for every consumer)
//! and hands the generation step (`codegen/python/generate.py`) the resolved parameter
//! vector, its names, and the file's path and SHA-256 for the graphs' provenance.
//!
//! The generation step's files are part of this binary ([`GENERATION_STEP`]), written to a
//! temporary folder for each run, so an installed `rspm` regenerates a model from any
//! folder: it needs only a Python interpreter with the pinned CasADi ([`python`]).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use sha2::{Digest, Sha256};

use crate::base_parameters::{BaseError, BaseParameters, Sampling};
use crate::model_file;
use crate::numeric::NumericModel;
use crate::params::{ModelParams, STANDARD_PARAMETERS};

/// The generation step's files, by their paths in the repository: the scripts, the
/// contract they read (`codegen/contract.json`) and the requirements that pin the CasADi
/// they check for.
pub const GENERATION_STEP: &[(&str, &str)] = &[
    (
        "codegen/contract.json",
        include_str!("../codegen/contract.json"),
    ),
    (
        "codegen/python/contract.py",
        include_str!("../codegen/python/contract.py"),
    ),
    (
        "codegen/python/generate.py",
        include_str!("../codegen/python/generate.py"),
    ),
    (
        "codegen/python/derive.py",
        include_str!("../codegen/python/derive.py"),
    ),
    (
        "codegen/python/requirements.txt",
        include_str!("../codegen/python/requirements.txt"),
    ),
];

/// The generation step's script, one of [`GENERATION_STEP`].
const SCRIPT: &str = "codegen/python/generate.py";

/// Why regeneration failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RegenError {
    /// The model file is unreadable or invalid.
    #[error(transparent)]
    Model(#[from] model_file::ModelFileError),
    /// The model file's base parameters could not be found (the base regressor's columns),
    /// for example too few of the seeded states in the workspace box are reachable.
    #[error("{file}: cannot find the base parameters, the base regressor's columns")]
    Base {
        /// The model file.
        file: String,
        /// Why not.
        source: BaseError,
    },
    /// No interpreter was found.
    #[error(
        "no Python interpreter found (looked for {}): run `scripts/setup-python.sh` in the \
         repository (it makes .venv from codegen/python/requirements.txt), or set RSPM_PYTHON \
         to an interpreter that has the pinned casadi",
        .0.join(", ")
    )]
    NoPython(Vec<String>),
    /// The generation step could not be started or failed.
    #[error("the generation step failed: {0}")]
    Generator(String),
    /// The baked graph could not be emitted as Rust, or the Rust not written.
    #[error("emitting the Rust of {file}: {message}")]
    Rust {
        /// The graph or the Rust file.
        file: String,
        /// What went wrong.
        message: String,
    },
}

/// The interpreter, found at run time: `$RSPM_PYTHON`; else a `.venv/bin/python` in the
/// current folder or one of its parents, or in a parent of the running executable's folder
/// (so `target/release/rspm` finds its checkout's environment); else `python3` on `PATH`.
/// The generation step itself refuses an interpreter without the pinned CasADi.
pub fn python() -> Result<PathBuf, RegenError> {
    if let Some(p) = std::env::var_os("RSPM_PYTHON") {
        return Ok(PathBuf::from(p));
    }
    let venv = Path::new(".venv/bin/python");
    let cwd = std::env::current_dir().ok();
    let exe = std::env::current_exe().ok();
    let mut looked = Vec::new();
    for start in [cwd.as_deref(), exe.as_deref().and_then(Path::parent)]
        .into_iter()
        .flatten()
    {
        if let Some(found) = start.ancestors().map(|d| d.join(venv)).find(|p| p.exists()) {
            return Ok(found);
        }
        looked.push(format!(
            "{} in {} and its parents",
            venv.display(),
            start.display()
        ));
    }
    let on_path = std::env::var_os("PATH")
        .iter()
        .flat_map(std::env::split_paths)
        .map(|d| d.join("python3"))
        .find(|p| p.is_file());
    looked.push("python3 on PATH".to_owned());
    on_path.ok_or(RegenError::NoPython(looked))
}

/// The generation step's input for `params`, read from `model_file` whose bytes are `bytes`,
/// with the base parameters `base` whose leads are the base regressor's columns.
pub fn resolved_json(
    params: &ModelParams,
    model_file: &str,
    bytes: &[u8],
    base: &BaseParameters,
) -> serde_json::Value {
    let sha: String = Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    serde_json::json!({
        "model": params.name,
        "model_file": model_file,
        "model_sha256": sha,
        "names": crate::params::PARAMETERS.as_slice(),
        "values": params.to_vector().to_vec(),
        "limits": {
            "min_abs_j_theta": params.limits.min_abs_j_theta,
            "max_cond_j_x": params.limits.max_cond_j_x,
            "min_abs_cos_theta": params.limits.min_abs_cos_theta,
        },
        "base_columns": base
            .parameters
            .iter()
            .map(|b| STANDARD_PARAMETERS[b.lead])
            .collect::<Vec<_>>(),
    })
}

/// Regenerates the graphs of the model file `model` into `out_dir`, with CasADi's own C
/// beside them if `casadi_c` (the benchmarks' baseline) and the baked graph's emitted Rust
/// if `rust` ([`write_rust`]); returns what the generation step reported (one line per
/// function with its instruction count).
pub fn regenerate(
    model: &Path,
    out_dir: &Path,
    casadi_c: bool,
    rust: bool,
) -> Result<String, RegenError> {
    let origin = model.display().to_string();
    let text = model_file::read(model)?;
    let params = model_file::load_str(&text, &origin)?;
    // The numeric reference's regressor, not a generated one: what the step emits does
    // not depend on the graphs it replaces.
    let base = BaseParameters::of(&NumericModel::new(params.clone()), &Sampling::default())
        .map_err(|e| RegenError::Base {
            file: origin.clone(),
            source: e,
        })?;
    let input = resolved_json(&params, &origin, text.as_bytes(), &base).to_string();
    let step = tempfile::Builder::new()
        .prefix("rspm-generation-step-")
        .tempdir()
        .map_err(|e| RegenError::Generator(format!("cannot make a temporary folder: {e}")))?;
    for (path, text) in GENERATION_STEP {
        let file = step.path().join(path);
        file.parent()
            .map_or(Ok(()), std::fs::create_dir_all)
            .and_then(|()| std::fs::write(&file, text))
            .map_err(|e| RegenError::Generator(format!("{}: {e}", file.display())))?;
    }
    let script = step.path().join(SCRIPT);
    let python = python()?;
    let mut child = Command::new(&python)
        .arg(&script)
        .arg(out_dir)
        .args((!casadi_c).then_some("--no-c"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| RegenError::Generator(format!("cannot run {}: {e}", python.display())))?;
    child
        .stdin
        .take()
        .ok_or_else(|| RegenError::Generator("no stdin".into()))?
        .write_all(input.as_bytes())
        .map_err(|e| RegenError::Generator(e.to_string()))?;
    let out = child
        .wait_with_output()
        .map_err(|e| RegenError::Generator(e.to_string()))?;
    let mut report = String::from_utf8_lossy(&out.stderr).into_owned();
    if out.status.success() {
        if rust {
            let written = write_rust(out_dir, &params.name)?;
            report.push_str(&format!("wrote {}\n", written.display()));
        }
        Ok(report)
    } else {
        Err(RegenError::Generator(format!(
            "{} {SCRIPT} exited with {}:\n{report}",
            python.display(),
            out.status
        )))
    }
}

/// Emits the baked graph `<name>.json` in `out_dir` as Rust into `<name>.rs` beside it and
/// returns that path. The graph is named `generated/<name>.json` in the file's provenance,
/// as `build.rs` names the graphs it compiles, so that for the shipped model the file is
/// byte for byte the module the crate compiles (`tests/it/generated.rs` checks it): the
/// committed copy is what a reviewer reads of what the control loop runs.
pub fn write_rust(out_dir: &Path, name: &str) -> Result<PathBuf, RegenError> {
    let graph = out_dir.join(format!("{name}.json"));
    let failed = |file: &Path, message: String| RegenError::Rust {
        file: file.display().to_string(),
        message,
    };
    let text = std::fs::read_to_string(&graph).map_err(|e| failed(&graph, e.to_string()))?;
    let emitted = rsp_codegen::Emitter::for_model()
        .emit_file(&text, &format!("generated/{name}.json"))
        .map_err(|e| failed(&graph, e.to_string()))?;
    let target = out_dir.join(format!("{name}.rs"));
    std::fs::write(&target, emitted.source).map_err(|e| failed(&target, e.to_string()))?;
    Ok(target)
}
