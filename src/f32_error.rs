//! How far a model in reduced precision (the generated model in `f32`,
//! `generated::ankle_3rcc::model_f32`) is from the numeric reference over the docs/model.md §4
//! workspace: per output of `terms` and of the inverse kinematics, the maximum and the RMS
//! over seeded states of the relative error.
//!
//! The relative error of one output at one state is normwise,
//! `‖model − reference‖∞ / max(‖reference‖∞, floor)`, where `floor` is [`FLOOR_FRACTION`]
//! of the largest `‖reference‖∞` of that output over the states: an output that vanishes
//! somewhere (`C·xdot` and `Hdot·xdot` where `xdot → 0`) is measured against its own scale
//! there, not divided by zero. The states are rounded to `f32` before either model sees
//! them, so the figures are the arithmetic's, not the rounding of the input (which a
//! single-precision controller's measurement already is).

use rand::{Rng, SeedableRng};
use rsp_runtime::{Model, ModelError, Vec3};

/// The states [`measure`] draws by default.
pub const STATES: usize = 10_000;

/// The seed of [`measure`]'s states.
pub const SEED: u64 = 14;

/// Every component of the rates is uniform in `±RATE_LIMIT` [rad/s].
pub const RATE_LIMIT: f64 = 2.0;

/// The floor of the relative error's denominator, as a fraction of the output's largest
/// `‖reference‖∞` over the states.
pub const FLOOR_FRACTION: f64 = 1e-3;

/// One output's error over the states.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct OutputError {
    /// `terms` or `ik`.
    pub function: &'static str,
    /// The output's name (`h`, `c_xdot`, … as the generated structs name them).
    pub output: &'static str,
    /// The largest relative error.
    pub max_rel: f64,
    /// The RMS of the relative error over the states.
    pub rms_rel: f64,
    /// The floor of the denominator (the output's unit).
    pub floor: f64,
}

/// The error table of one model against a reference.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ErrorTable {
    /// How many states.
    pub states: usize,
    /// Their seed.
    pub seed: u64,
    /// The rates' bound [rad/s].
    pub rate_limit_rad_s: f64,
    /// One row per output, `terms` first.
    pub outputs: Vec<OutputError>,
}

impl ErrorTable {
    /// The row of `function`'s `output`.
    pub fn get(&self, function: &str, output: &str) -> Option<&OutputError> {
        self.outputs
            .iter()
            .find(|o| o.function == function && o.output == output)
    }

    /// The table as markdown.
    pub fn markdown(&self) -> String {
        let mut t = String::from(
            "| function | output | max relative | RMS relative | floor |\n| --- | --- | --- | --- | --- |\n",
        );
        for o in &self.outputs {
            t.push_str(&format!(
                "| {} | {} | {:.2e} | {:.2e} | {:.2e} |\n",
                o.function, o.output, o.max_rel, o.rms_rel, o.floor
            ));
        }
        t
    }
}

/// `count` seeded states `(x [rad], xdot [rad/s])`: poses uniform in the workspace box,
/// rates uniform in `±RATE_LIMIT`, every component rounded to `f32`.
pub fn states(count: usize, seed: u64) -> Vec<(Vec3, Vec3)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let half = crate::workspace_box::half_widths();
    let f32_exact = |v: f64| f64::from(v as f32);
    (0..count)
        .map(|_| {
            let x = half.map(|h| f32_exact(rng.random_range(-h..=h)));
            let xdot = Vec3::from_fn(|_, _| f32_exact(rng.random_range(-RATE_LIMIT..=RATE_LIMIT)));
            (x, xdot)
        })
        .collect()
}

/// Per state, `(‖model − reference‖∞, ‖reference‖∞)` of one output.
#[derive(Default)]
struct Samples(Vec<(f64, f64)>);

impl Samples {
    fn add<const R: usize, const C: usize>(
        &mut self,
        model: &nalgebra::SMatrix<f64, R, C>,
        reference: &nalgebra::SMatrix<f64, R, C>,
    ) {
        self.0.push(((model - reference).amax(), reference.amax()));
    }

    fn row(&self, function: &'static str, output: &'static str) -> OutputError {
        let scale = self.0.iter().map(|s| s.1).fold(0.0, f64::max);
        let floor = (FLOOR_FRACTION * scale).max(f64::MIN_POSITIVE);
        let rel = self.0.iter().map(|(e, r)| e / r.max(floor));
        let (max, sum_sq) = rel.fold((0.0_f64, 0.0), |(m, s), r| (m.max(r), s + r * r));
        OutputError {
            function,
            output,
            max_rel: max,
            rms_rel: (sum_sq / self.0.len().max(1) as f64).sqrt(),
            floor,
        }
    }
}

const TERMS: [&str; 6] = ["h", "c_xdot", "g", "hdot_xdot", "j_sigma", "j_a"];
const IK: [&str; 6] = ["theta", "beta", "e", "j_a", "j_sigma", "j_p"];

/// The error table of `model` against `reference` at `states`: `terms` through
/// [`Model::terms`], `ik` through [`Model::kinematics`]. A state either refuses is an
/// error naming it.
pub fn measure(
    model: &impl Model,
    reference: &impl Model,
    states: &[(Vec3, Vec3)],
    seed: u64,
) -> Result<ErrorTable, ModelError> {
    let mut terms: [Samples; 6] = Default::default();
    let mut ik: [Samples; 6] = Default::default();
    for (x, xdot) in states {
        let (a, b) = (model.terms(x, xdot)?, reference.terms(x, xdot)?);
        let [h, c, g, hd, js, ja] = &mut terms;
        h.add(&a.h, &b.h);
        c.add(&a.c_xdot, &b.c_xdot);
        g.add(&a.g, &b.g);
        hd.add(&a.hdot_xdot, &b.hdot_xdot);
        js.add(&a.j_sigma, &b.j_sigma);
        ja.add(&a.j_a, &b.j_a);
        let (a, b) = (model.kinematics(x)?, reference.kinematics(x)?);
        let [theta, beta, e, ja, js, jp] = &mut ik;
        theta.add(&a.theta, &b.theta);
        beta.add(&a.beta, &b.beta);
        e.add(&a.e, &b.e);
        ja.add(&a.j_a, &b.j_a);
        js.add(&a.j_sigma, &b.j_sigma);
        jp.add(&a.j_p, &b.j_p);
    }
    let rows = |function, names: [&'static str; 6], samples: &[Samples; 6]| {
        names
            .into_iter()
            .zip(samples)
            .map(|(n, s)| s.row(function, n))
            .collect::<Vec<_>>()
    };
    let mut outputs = rows("terms", TERMS, &terms);
    outputs.extend(rows("ik", IK, &ik));
    Ok(ErrorTable {
        states: states.len(),
        seed,
        rate_limit_rad_s: RATE_LIMIT,
        outputs,
    })
}

/// Why the shipped table could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TableError {
    /// The built-in model file does not load.
    #[error(transparent)]
    ModelFile(#[from] crate::model_file::ModelFileError),
    /// A model refused a state of the workspace.
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// The shipped table: the generated default model in `f32`
/// (`shipped::ankle_3rcc::model_f32`) against the numeric reference of the default model
/// file, at [`STATES`] states of seed [`SEED`].
pub fn f32_table() -> Result<ErrorTable, TableError> {
    let reference = crate::NumericModel::new(crate::model_file::load_default()?);
    let model = crate::shipped::ankle_3rcc::model_f32();
    Ok(measure(&model, &reference, &states(STATES, SEED), SEED)?)
}
