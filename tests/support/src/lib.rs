//! What the workspace's integration tests share: the repository's paths, the default and
//! perturbed robots, seeded poses and rates, relative errors, a scratch folder per test
//! ([`scratch!`]) and seeded TOML mutations ([`toml_mutation`]).

pub mod replay_page;
pub mod toml_mutation;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rsp_model::NumericModel;
use rsp_runtime::Vec3;

/// The repository root (this crate lives at `tests/support/`).
pub fn root() -> std::path::PathBuf {
    let here = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    here.ancestors()
        .nth(2)
        .unwrap_or_else(|| panic!("{} has no grandparent", here.display()))
        .to_path_buf()
}

/// docs/model.md's default robot, from `models/ankle-3rcc.toml`.
pub fn default_model() -> NumericModel {
    NumericModel::new(rsp_model::model_file::load(root().join("models/ankle-3rcc.toml")).unwrap())
}

/// docs/model.md §8's controller models: `(label, inertia scale, kinematic scale)` of the nominal
/// model and of the uncertainty box's upper and lower corners.
pub const PAPER_BOUNDS: [(&str, f64, f64); 3] = [
    ("nominal", 1.0, 1.0),
    ("upper", 1.3, 1.15),
    ("lower", 0.7, 0.85),
];

/// The default robot with its masses and inertias ×`inertia` and its kinematics
/// ×`kinematic` (docs/model.md §8's perturbation).
pub fn perturbed(inertia: f64, kinematic: f64) -> rsp_model::ModelParams {
    rsp_model::model_file::parse(
        rsp_model::model_file::DEFAULT_TEXT,
        rsp_model::model_file::DEFAULT_ORIGIN,
    )
    .unwrap()
    .perturbed(&rsp_model::model_file::Perturbation::scaled(
        inertia, kinematic,
    ))
    .unwrap()
    .resolve()
    .unwrap()
}

/// A model from `models/<name>`.
pub fn model(name: &str) -> NumericModel {
    NumericModel::new(rsp_model::model_file::load(root().join("models").join(name)).unwrap())
}

/// docs/model.md's workspace half-widths [rad] (`rsp_model::workspace_box`).
pub fn workspace() -> Vec3 {
    rsp_model::workspace_box::half_widths()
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

/// A command's standard error as text.
pub fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh, empty folder `name` under the calling test target's scratch space
/// (`CARGO_TARGET_TMPDIR`, which cargo sets for integration tests only, hence a macro).
#[macro_export]
macro_rules! scratch {
    ($name:expr) => {
        $crate::fresh_dir(&::std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join($name))
    };
}

/// `dir`, emptied (or created).
pub fn fresh_dir(dir: &std::path::Path) -> std::path::PathBuf {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).unwrap();
    dir.to_path_buf()
}

/// Panics unless `actual` is `expected` byte for byte, with `what` (which says how to mend
/// it) and the first lines of a unified diff, expected against actual.
pub fn assert_same_text(what: &str, expected: &str, actual: &str) {
    if expected == actual {
        return;
    }
    let diff = similar::TextDiff::from_lines(expected, actual)
        .unified_diff()
        .context_radius(2)
        .header("expected", "actual")
        .to_string();
    let shown: Vec<&str> = diff.lines().take(DIFF_LINES).collect();
    let more = diff.lines().count().saturating_sub(shown.len());
    panic!(
        "{what}\n{}{}",
        shown.join("\n"),
        if more > 0 {
            format!("\n… and {more} more diff lines")
        } else {
            String::new()
        }
    );
}

/// The most diff lines [`assert_same_text`] prints.
const DIFF_LINES: usize = 40;
