//! The dynamics regressor's cost, ns per state: the generated `Y(x, xdot, xddot)` (3×36)
//! and the emitted base regressor `Y_b` (3×23), each through its checks, and the numeric
//! reference's own `Y`, over the bench's seeded workspace states; then `Y` as a batch
//! through `rsp_runtime::batch` at every lane width beside the unchecked scalar function,
//! over the batch states. Each state's acceleration is
//! [`rsp_model::bench_inputs::acceleration`].

use std::hint::black_box;
use std::io::Write;

use rsp_model::base_parameters::{BaseParameters, Sampling};
use rsp_model::bench_inputs::{self, State};
use rsp_model::regressor::{BaseRegressor, GeneratedRegressor};
use rsp_model::shipped::{self, REGRESSOR_INPUTS, REGRESSOR_OUTPUTS, RegressorKernel};
use rsp_runtime::Vec3;
use rsp_runtime::regressor::DynamicsRegressor;
use serde_json::json;

use super::batch::{self, Row};
use super::{Case, median, race, ratio};

/// The rounds of each variant.
pub struct RegressorTimes {
    generated: Vec<f64>,
    base: Vec<f64>,
    numeric: Vec<f64>,
    /// The columns of the base regressor.
    base_columns: usize,
    batch: Row,
}

/// A state with its acceleration, as the regressors take it.
fn with_acceleration(state: &State) -> (Vec3, Vec3, Vec3) {
    (
        Vec3::from(state.0),
        Vec3::from(state.1),
        Vec3::from(bench_inputs::acceleration(state)),
    )
}

/// Times the regressors of the default robot over `rounds` of `calls` calls, and the
/// batch over `passes` passes of the batch states per round.
///
/// # Errors
/// The default model file, its base parameters, or a batch the driver refuses.
pub fn times(rounds: usize, calls: usize, passes: usize) -> anyhow::Result<RegressorTimes> {
    let params = rsp_model::model_file::load_default()?;
    let generated = GeneratedRegressor::new(&params);
    let base = BaseParameters::of(&generated, &Sampling::default())?;
    let base_regressor = BaseRegressor::new(&params, &base);
    anyhow::ensure!(
        base_regressor.is_emitted(),
        "the default robot's base parameters are not the emitted base regressor's columns"
    );
    let numeric = rsp_model::NumericModel::new(params.clone());
    let states: Vec<_> = bench_inputs::states()
        .iter()
        .map(with_acceleration)
        .collect();
    let at = |i: usize| states.get(i % states.len()).copied().unwrap_or_default();
    let mut columns = vec![0.0; 3 * base.len()];
    let mut cases = vec![
        Case::new(calls, |i| {
            let (x, v, a) = at(i);
            let _ = black_box(generated.regressor(black_box(&x), &v, &a));
        }),
        Case::new(calls, |i| {
            let (x, v, a) = at(i);
            let _ = black_box(base_regressor.evaluate(black_box(&x), &v, &a, &mut columns));
        }),
        Case::new(calls / 10, |i| {
            let (x, v, a) = at(i);
            let _ = black_box(numeric.regressor(black_box(&x), &v, &a));
        }),
    ];
    let mut times = race(rounds, &mut cases).into_iter();
    let (generated, base_times, numeric) = (
        times.next().unwrap_or_default(),
        times.next().unwrap_or_default(),
        times.next().unwrap_or_default(),
    );
    Ok(RegressorTimes {
        generated,
        base: base_times,
        numeric,
        base_columns: base.len(),
        batch: batch_row(&params.to_vector(), rounds, passes)?,
    })
}

/// `Y` over the batch states as a batch at every width, beside the scalar function
/// (unchecked, as the kernels are) over the same states.
fn batch_row(
    p: &[f64; rsp_model::params::PARAMETER_COUNT],
    rounds: usize,
    passes: usize,
) -> anyhow::Result<Row> {
    let states = bench_inputs::batch_states();
    let points: Vec<[f64; REGRESSOR_INPUTS]> = states
        .iter()
        .map(|s| bench_inputs::regressor_input(s, p))
        .collect();
    let at = |i: usize| states.get(i % states.len()).copied().unwrap_or_default();
    let scalar = Case::new(passes * states.len(), |i| {
        let state = at(i);
        let a = bench_inputs::acceleration(&state);
        black_box(shipped::ankle_3rcc_parametric::regressor(
            black_box(&state.0),
            &state.1,
            &a,
            p,
        ));
    });
    batch::measure::<RegressorKernel, REGRESSOR_INPUTS, REGRESSOR_OUTPUTS>(
        rounds,
        passes,
        &points,
        vec![("scalar_f64", Some(scalar))],
    )
}

impl RegressorTimes {
    pub fn json(&self) -> serde_json::Value {
        json!({
            "generated": median(self.generated.clone()),
            "base": median(self.base.clone()),
            "base_columns": self.base_columns,
            "numeric": median(self.numeric.clone()),
            "numeric_over_generated": ratio(&self.numeric, &self.generated),
            "generated_over_base": ratio(&self.generated, &self.base),
            "batch": self.batch.json(),
        })
    }

    pub fn print(&self, out: &mut impl Write) -> std::io::Result<()> {
        writeln!(
            out,
            "\nDynamics regressor, ns per state through the checks: Y(x, xdot, xddot) (3×36) \
             generated {:.0}, base regressor Y_b (3×{}) emitted {:.0} ({:.2}x faster), Y of the \
             numeric reference {:.0} ({:.1}x slower)",
            median(self.generated.clone()),
            self.base_columns,
            median(self.base.clone()),
            ratio(&self.generated, &self.base),
            median(self.numeric.clone()),
            ratio(&self.numeric, &self.generated)
        )?;
        writeln!(out, "Y as a batch, unchecked, ns per state:")?;
        self.batch.print(out, "regressor")
    }
}
