//! Regeneration: a model file in, JSON expression graphs out, through the pinned CasADi.
//!
//! The Rust side loads and validates the model file (one validator for every consumer)
//! and hands the generation step (`codegen/python/generate.py`) the resolved parameter
//! vector, its names, and the file's path and SHA-256 for the graphs' provenance.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use sha2::{Digest, Sha256};

use crate::model_file;
use crate::params::ModelParams;

/// The repository this binary was built from (where `codegen/` and `.venv/` live).
pub fn repository() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Why regeneration failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RegenError {
    /// The model file is unreadable or invalid.
    #[error(transparent)]
    Model(#[from] model_file::ModelFileError),
    /// No interpreter with the pinned CasADi was found.
    #[error(
        "no Python environment with CasADi at {}: run `scripts/setup-python.sh` \
         (it creates it from codegen/python/requirements.txt), or set RSPM_PYTHON to an interpreter that has casadi",
        .0.display()
    )]
    NoPython(PathBuf),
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

/// The interpreter: `$RSPM_PYTHON`, else the project's `.venv`.
pub fn python() -> Result<PathBuf, RegenError> {
    if let Some(p) = std::env::var_os("RSPM_PYTHON") {
        return Ok(PathBuf::from(p));
    }
    let venv = repository().join(".venv/bin/python");
    if venv.exists() {
        Ok(venv)
    } else {
        Err(RegenError::NoPython(venv))
    }
}

/// The generation step's input for `params`, read from `model_file` whose bytes are `bytes`.
pub fn resolved_json(params: &ModelParams, model_file: &str, bytes: &[u8]) -> serde_json::Value {
    let sha: String = Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    serde_json::json!({
        "model": params.name,
        "model_file": model_file,
        "model_sha256": sha,
        "names": ModelParams::parameter_names(),
        "values": params.to_vector().to_vec(),
        "limits": {
            "min_abs_j_theta": params.limits.min_abs_j_theta,
            "max_cond_j_x": params.limits.max_cond_j_x,
            "min_abs_cos_theta": params.limits.min_abs_cos_theta,
        },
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
    let input = resolved_json(&params, &origin, text.as_bytes()).to_string();
    let script = repository().join("codegen/python/generate.py");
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
            "{} {} exited with {}:\n{report}",
            python.display(),
            script.display(),
            out.status
        )))
    }
}

/// Emits the baked graph `<name>.json` in `out_dir` as Rust into `<name>.rs` beside it and
/// returns that path. The graph is named `generated/<name>.json` in the file's provenance,
/// as `build.rs` names the graphs it compiles, so that for the shipped model the file is
/// byte for byte the module the crate compiles (`tests/generated.rs` checks it): the
/// committed copy is what a reviewer reads of what the control loop runs.
pub fn write_rust(out_dir: &Path, name: &str) -> Result<PathBuf, RegenError> {
    let graph = out_dir.join(format!("{name}.json"));
    let failed = |file: &Path, message: String| RegenError::Rust {
        file: file.display().to_string(),
        message,
    };
    let text = std::fs::read_to_string(&graph).map_err(|e| failed(&graph, e.to_string()))?;
    let emitted = rsp_codegen::Emitter::new()
        .emit_file(&text, &format!("generated/{name}.json"))
        .map_err(|e| failed(&graph, e.to_string()))?;
    let target = out_dir.join(format!("{name}.rs"));
    std::fs::write(&target, emitted.source).map_err(|e| failed(&target, e.to_string()))?;
    Ok(target)
}
