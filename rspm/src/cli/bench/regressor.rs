//! The dynamics regressor's cost: ns per state of the generated `Y(x, xdot, xddot)`
//! (3×36, through its checks) and of the numeric reference's own, over the bench's seeded
//! workspace states with an acceleration per state.

use std::hint::black_box;
use std::io::Write;

use rsp_model::regressor::GeneratedRegressor;
use rsp_runtime::Vec3;
use rsp_runtime::regressor::DynamicsRegressor;
use serde_json::json;

use super::{Case, median, race, ratio};

/// The rounds of each variant.
pub struct RegressorTimes {
    generated: Vec<f64>,
    numeric: Vec<f64>,
}

/// Times both regressors of the default robot over `rounds` of `calls` calls.
pub fn times(rounds: usize, calls: usize) -> anyhow::Result<RegressorTimes> {
    let params = rsp_model::model_file::load_default()?;
    let generated = GeneratedRegressor::new(&params);
    let numeric = rsp_model::NumericModel::new(params);
    let states: Vec<(Vec3, Vec3, Vec3)> = rsp_model::bench_inputs::states()
        .iter()
        .map(|(x, xdot)| {
            let (x, xdot) = (Vec3::from(*x), Vec3::from(*xdot));
            // An acceleration of the state's own scale, 10 s⁻¹ times its rates, turned.
            (x, xdot, Vec3::new(xdot.y, xdot.z, xdot.x) * 10.0)
        })
        .collect();
    let at = |i: usize| states.get(i % states.len()).copied().unwrap_or_default();
    let mut cases = vec![
        Case::new(calls, |i| {
            let (x, v, a) = at(i);
            let _ = black_box(generated.regressor(black_box(&x), &v, &a));
        }),
        Case::new(calls / 10, |i| {
            let (x, v, a) = at(i);
            let _ = black_box(numeric.regressor(black_box(&x), &v, &a));
        }),
    ];
    let mut times = race(rounds, &mut cases).into_iter();
    Ok(RegressorTimes {
        generated: times.next().unwrap_or_default(),
        numeric: times.next().unwrap_or_default(),
    })
}

impl RegressorTimes {
    pub fn json(&self) -> serde_json::Value {
        json!({
            "generated": median(self.generated.clone()),
            "numeric": median(self.numeric.clone()),
            "numeric_over_generated": ratio(&self.numeric, &self.generated),
        })
    }

    pub fn print(&self, out: &mut impl Write) -> std::io::Result<()> {
        writeln!(
            out,
            "\nDynamics regressor Y(x, xdot, xddot), 3×36 through the checks: generated {:.0} ns, \
             numeric reference {:.0} ns ({:.1}x) per state",
            median(self.generated.clone()),
            median(self.numeric.clone()),
            ratio(&self.numeric, &self.generated)
        )
    }
}
