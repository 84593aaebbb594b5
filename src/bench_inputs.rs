//! What every benchmark runs (`benches/model.rs`, `rspm bench`): the seeded workspace
//! states, one control tick, and the batch path's buffers.

use rand::{Rng, SeedableRng};
use rsp_runtime::batch::{DispatchError, Kernel, Width};

/// A state `(x [rad], xdot [rad/s])`.
pub type State = ([f64; 3], [f64; 3]);

/// 256 states `(x [rad], xdot [rad/s])`, uniform in docs/model.md's workspace box
/// ([`crate::workspace_box`]) and |xdot_i| ≤ 2 rad/s, seed 7.
pub fn states() -> Vec<State> {
    seeded(7, 256)
}

/// `state` rounded to `f32`, for the single-precision model.
#[must_use]
pub fn in_f32(state: &State) -> ([f32; 3], [f32; 3]) {
    (state.0.map(|v| v as f32), state.1.map(|v| v as f32))
}

/// How many states the batch benchmarks evaluate per pass. Not a power of two: the
/// structure of arrays keeps each flattened input and output in a column of this many
/// values, and at 4,096 (a 32 KiB stride) the 51 output columns of `terms` fall into the
/// same L1 cache sets, which cost the batch path about a third of its speed (measured).
pub const BATCH_STATES: usize = 4000;

/// [`BATCH_STATES`] states drawn as [`states`] draws them, seed 8: the batch benchmarks'
/// states (many more than the per-call ones, so that a pass is long beside its overhead).
pub fn batch_states() -> Vec<State> {
    seeded(8, BATCH_STATES)
}

/// `n` states uniform in the workspace box and |xdot_i| ≤ 2 rad/s, seed `seed`.
fn seeded(seed: u64, n: usize) -> Vec<State> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let half: [f64; 3] = crate::workspace_box::half_widths().into();
    (0..n)
        .map(|_| {
            (
                half.map(|a| rng.random_range(-a..a)),
                [0; 3].map(|_| rng.random_range(-2.0..2.0)),
            )
        })
        .collect()
}

/// One STBC tick at `state`: the controller's model once, then the control law, towards a
/// reference 1 % short of the state.
pub fn stbc_tick(
    model: &impl rsp_runtime::Model,
    stbc: &mut rsp_runtime::control::Stbc,
    state: &([f64; 3], [f64; 3]),
) -> Result<rsp_runtime::Vec3, rsp_runtime::ModelError> {
    use rsp_runtime::control::{Controller, Measurement, Reference};
    let (x, xdot) = (
        rsp_runtime::Vec3::from(state.0),
        rsp_runtime::Vec3::from(state.1),
    );
    let reference = Reference {
        x: x * 0.99,
        xdot,
        xddot: rsp_runtime::Vec3::zeros(),
    };
    let terms = model.terms(&x, &xdot)?;
    stbc.step(&Measurement { t: 0.0, x, xdot }, &reference, &terms)
}

/// Ticks of [`path`]'s period (2 s at 1 kHz).
pub const PATH_TICKS: u64 = 2000;

/// The supervised tick's path at tick `k` of 1 ms: `x_i = a_i sin(2π·0.5 t)` with
/// `a = (10°, 15°, 8°)` (at most 47°/s and 148°/s²), inside the example patient's soft
/// range and speed limit; periodic, so that a benchmark can run it for as long as it
/// likes. Its pose [rad], rate [rad/s] and acceleration [rad/s²].
#[must_use]
pub fn path(k: u64) -> rsp_runtime::control::Reference {
    use rsp_runtime::Vec3;
    let omega = 2.0 * std::f64::consts::PI * 0.5;
    let t = (k % PATH_TICKS) as f64 * 1e-3;
    let a = Vec3::new(10.0, 15.0, 8.0).map(f64::to_radians);
    let (s, c) = (omega * t).sin_cos();
    rsp_runtime::control::Reference {
        x: a * s,
        xdot: a * (omega * c),
        xddot: a * (-omega * omega * s),
    }
}

/// The measurement at tick `k` of [`path`]: on the path, at `t = k` ms.
#[must_use]
pub fn path_measurement(k: u64) -> rsp_runtime::control::Measurement {
    let r = path(k);
    rsp_runtime::control::Measurement {
        t: k as f64 * 1e-3,
        x: r.x,
        xdot: r.xdot,
    }
}

/// The STBC's tick at tick `k` of [`path`], tracking the path itself: the controller's
/// model once, then the control law (the supervised tick's baseline).
pub fn path_tick(
    model: &impl rsp_runtime::Model,
    stbc: &mut rsp_runtime::control::Stbc,
    k: u64,
) -> Result<rsp_runtime::Vec3, rsp_runtime::ModelError> {
    use rsp_runtime::control::Controller;
    let measured = path_measurement(k);
    let terms = model.terms(&measured.x, &measured.xdot)?;
    stbc.step(&measured, &path(k), &terms)
}

/// [`path_tick`] behind `supervisor` (`Supervisor::tick`): the torques it sends follow the
/// path's own dynamics, so that it runs the checks of a healthy tick and stays running.
pub fn supervised_path_tick(
    model: &impl rsp_runtime::Model,
    stbc: &mut rsp_runtime::control::Stbc,
    supervisor: &mut rsp_runtime::safety::Supervisor,
    k: u64,
) -> rsp_runtime::safety::Decision {
    supervisor.tick(model, stbc, &path_measurement(k), &path(k))
}

/// `terms`' flattened input at `state`: `x`, then `xdot`.
#[must_use]
pub fn terms_input(state: &State) -> [f64; 6] {
    let (x, v) = state;
    [x[0], x[1], x[2], v[0], v[1], v[2]]
}

/// The regressor benchmarks' acceleration at `state` [rad/s²]: of the state's own scale,
/// 10 s⁻¹ times its rates, turned (`[v_y, v_z, v_x]`).
#[must_use]
pub fn acceleration(state: &State) -> [f64; 3] {
    let v = state.1;
    [10.0 * v[1], 10.0 * v[2], 10.0 * v[0]]
}

/// The parametric `regressor`'s flattened input at `state` with its [`acceleration`], for
/// the robot of parameter vector `p`: `x`, `xdot`, `xddot`, then `p`.
#[must_use]
pub fn regressor_input(
    state: &State,
    p: &[f64; crate::params::PARAMETER_COUNT],
) -> [f64; crate::shipped::REGRESSOR_INPUTS] {
    let ((x, v), a) = (state, acceleration(state));
    let mut input = [0.0; crate::shipped::REGRESSOR_INPUTS];
    for (slot, value) in input.iter_mut().zip(x.iter().chain(v).chain(&a).chain(p)) {
        *slot = *value;
    }
    input
}

/// The actuator torques [N·m] and the platform moment [N·m] of the batch benchmarks'
/// `forward_dynamics` inputs: torques below the Table IV runs' peaks (0.9 to 3.3 N·m in
/// `rspm reproduce`'s summary), and a platform moment of 0.8 N·m in its y component.
pub const BENCH_LOAD: ([f64; 3], [f64; 3]) = ([1.5, -1.0, 0.5], [0.0, 0.8, 0.0]);

/// `forward_dynamics`' flattened input at `state` under [`BENCH_LOAD`]: `x`, `xdot`, `tau`,
/// `moment`.
#[must_use]
pub fn forward_dynamics_input(state: &State) -> [f64; 12] {
    let ((x, v), (tau, moment)) = (state, BENCH_LOAD);
    let mut input = [0.0; 12];
    for (slot, value) in input
        .iter_mut()
        .zip(x.iter().chain(v).chain(&tau).chain(&moment))
    {
        *slot = *value;
    }
    input
}

/// `ik`'s flattened input at `state`: `x`.
#[must_use]
pub fn ik_input(state: &State) -> [f64; 3] {
    state.0
}

/// A batch's buffers in `rsp_runtime::batch`'s layout: `I` input columns and `O` output
/// columns of `len` values each, column `k` holding the `k`-th flattened value of every
/// state. Filled once; a benchmark then times [`Soa::run`] alone.
#[derive(Debug, Clone, PartialEq)]
pub struct Soa<const I: usize, const O: usize> {
    len: usize,
    input: Vec<f64>,
    output: Vec<f64>,
}

impl<const I: usize, const O: usize> Soa<I, O> {
    /// The structure of arrays of `points` (one flattened input per state), outputs zero.
    #[must_use]
    pub fn new(points: &[[f64; I]]) -> Self {
        let len = points.len();
        let mut input = vec![0.0; I * len];
        for (s, point) in points.iter().enumerate() {
            for (k, v) in point.iter().enumerate() {
                if let Some(slot) = input.get_mut(k * len + s) {
                    *slot = *v;
                }
            }
        }
        Self {
            len,
            input,
            output: vec![0.0; O * len],
        }
    }

    /// States in the batch.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the batch holds no state.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Evaluates `K` at every state, `width`'s lanes at a time, into the output columns.
    ///
    /// # Errors
    /// A width the running CPU cannot execute.
    pub fn run<K: Kernel<I, O>>(&mut self, width: Width) -> Result<(), DispatchError> {
        rsp_runtime::batch::run_at::<K, I, O>(width, self.len, &self.input, &mut self.output)
    }

    /// The flattened outputs of state `s` from the last [`Soa::run`], `None` past the end.
    #[must_use]
    pub fn output(&self, s: usize) -> Option<[f64; O]> {
        if s >= self.len {
            return None;
        }
        let mut out = [0.0; O];
        for (j, v) in out.iter_mut().enumerate() {
            *v = *self.output.get(j * self.len + s)?;
        }
        Some(out)
    }
}
