//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod toml_mutation;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rspm::NumericModel;
use rspm::rsp_runtime::Vec3;

/// The repository root.
pub fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The spec's default robot, from `models/ankle-3rcc.toml`.
pub fn default_model() -> NumericModel {
    NumericModel::new(rspm::model_file::load(root().join("models/ankle-3rcc.toml")).unwrap())
}

/// Spec §8's controller models: `(label, inertia scale, kinematic scale)` of the nominal
/// model and of the uncertainty box's upper and lower corners.
pub const PAPER_BOUNDS: [(&str, f64, f64); 3] = [
    ("nominal", 1.0, 1.0),
    ("upper", 1.3, 1.15),
    ("lower", 0.7, 0.85),
];

/// The default robot with its masses and inertias ×`inertia` and its kinematics
/// ×`kinematic` (spec §8's perturbation).
pub fn perturbed(inertia: f64, kinematic: f64) -> rspm::ModelParams {
    rspm::model_file::parse(
        rspm::model_file::DEFAULT_TEXT,
        rspm::model_file::DEFAULT_ORIGIN,
    )
    .unwrap()
    .perturbed(&rspm::model_file::Perturbation::scaled(inertia, kinematic))
    .unwrap()
    .resolve()
    .unwrap()
}

/// A model from `models/<name>`.
pub fn model(name: &str) -> NumericModel {
    NumericModel::new(rspm::model_file::load(root().join("models").join(name)).unwrap())
}

/// The spec's workspace half-widths [rad] (`rspm::workspace`).
pub fn workspace() -> Vec3 {
    rspm::workspace::half_widths()
}

/// A seeded random generator.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A uniform pose in the workspace.
pub fn random_pose(rng: &mut ChaCha8Rng) -> Vec3 {
    workspace().map(|h| rng.random_range(-h..=h))
}

/// A uniform rate with every component in [-limit, limit].
pub fn random_rate(rng: &mut ChaCha8Rng, limit: f64) -> Vec3 {
    Vec3::from_fn(|_, _| rng.random_range(-limit..=limit))
}

/// `|a - b|_max / max(|b|_max, floor)`.
pub fn rel_err<const R: usize, const C: usize>(
    a: &nalgebra::SMatrix<f64, R, C>,
    b: &nalgebra::SMatrix<f64, R, C>,
    floor: f64,
) -> f64 {
    (a - b).amax() / b.amax().max(floor)
}

/// Runs the built `rspm` with `args` in the repository root, no standard input.
pub fn rspm(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_rspm"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}

/// A command's standard error as text.
pub fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh, empty folder `name` under the target's scratch space, for one test.
pub fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
