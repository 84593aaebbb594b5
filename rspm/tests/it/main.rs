//! The `rspm` command's tests, run on the built binary: the commands' output against the
//! library's numbers, their errors and exit codes, regeneration, the sweep's shards and
//! merges, the Slurm and Kubernetes manifests, and the replay page in headless Chromium.

mod cli;
mod cli_runs;
mod deploy;
mod excite_cli;
mod identify_cli;
mod output;
mod regen;
mod replay_browser;
mod replay_cli;
mod sweep_cli;

use std::path::PathBuf;
use std::process::Output;

pub use rsp_test_support::stderr;

/// Runs the built `rspm` with `args` in the repository root, no standard input.
pub fn rspm(args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_rspm"))
        .args(args)
        .current_dir(rsp_test_support::root())
        .output()
        .unwrap()
}

/// A fresh, empty folder `name` for one test, under this target's scratch space.
pub fn scratch(name: &str) -> PathBuf {
    rsp_test_support::scratch!(name)
}
