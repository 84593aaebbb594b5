//! The controllers' models of a group's runs, evaluated together: the generated parametric
//! `terms` (the per-tick bundle) of each run's model, every run's bundle in one batch per
//! tick on the widest kernels the CPU has, each lane checked as the generated model checks
//! one evaluation ([`BatchTerms`]); and [`LaneModel`], one run's model, whose `terms` is one
//! lane of that batch at the one-lane width with the same bits.
//!
//! So a run's controller computes the same numbers alone as in any group, as the batch
//! plant's runs do (`crate::batch_plant`), and an FMU's or a co-simulation's controller on
//! a [`LaneModel`] computes what `rspm simulate`'s does. The lanes agree with the scalar
//! generated `terms` to within rounding (`tests/it/batch.rs`), not bit for bit.

use rsp_runtime::batch::Width;
use rsp_runtime::generated::{
    Diagnostics, Evaluated, accept_terms, first_non_finite, matrix3, vector3,
};
use rsp_runtime::{Acceleration, Dynamics, Kinematics, Limits, Model, ModelError, Terms, Vec3};
use rsp_sim::Bundles;

use rsp_model::params::{ModelParams, PARAMETER_COUNT};
use rsp_model::shipped::{
    self, TERMS_INPUTS as INPUTS, TERMS_OUTPUTS as OUTPUTS, ankle_3rcc_parametric as parametric,
};

use crate::batch_plant::fitting;
use crate::screen::{Layout, Screens, entries};

/// The inputs that change from tick to tick: `x`, `xdot`.
const STATE: usize = 6;
/// The value outputs (`h`, `c_xdot`, `g`, `hdot_xdot`, `j_sigma`, `j_a`), then the
/// diagnostics: `reach_excess`, `j_theta`, `j_x`.
const VALUES: usize = 36;
const REACH: usize = VALUES;
const J_THETA: usize = REACH + 3;
const J_X: usize = J_THETA + 3;

/// The bundle in the kernel's outputs `o` (in order).
fn value(o: &[f64; OUTPUTS]) -> Terms {
    Terms {
        h: matrix3(entries(o, 0)),
        c_xdot: vector3(entries(o, 9)),
        g: vector3(entries(o, 12)),
        hdot_xdot: vector3(entries(o, 15)),
        j_sigma: matrix3(entries(o, 18)),
        j_a: matrix3(entries(o, 27)),
    }
}

/// The evaluation the kernel's outputs `o` (in order) make, as the generated adapter makes
/// it of the function's.
fn evaluated(o: &[f64; OUTPUTS]) -> Evaluated<Terms> {
    let (h, j_sigma, j_a): ([f64; 9], [f64; 9], [f64; 9]) =
        (entries(o, 0), entries(o, 18), entries(o, 27));
    let [c_xdot, g, hdot_xdot]: [[f64; 3]; 3] = [9, 12, 15].map(|at| entries(o, at));
    Evaluated {
        non_finite: first_non_finite(&[
            ("h", &h[..]),
            ("c_xdot", &c_xdot[..]),
            ("g", &g[..]),
            ("hdot_xdot", &hdot_xdot[..]),
            ("j_sigma", &j_sigma[..]),
            ("j_a", &j_a[..]),
        ]),
        diagnostics: Diagnostics {
            reach_excess: entries(o, REACH),
            j_theta: entries(o, J_THETA),
            j_x: entries(o, J_X),
        },
        value: value(o),
    }
}

/// One run's controller's model: the generated parametric model of `params`, with its
/// `terms` evaluated as one lane of [`BatchTerms`] (its other methods are the model's).
#[derive(Debug, Clone)]
pub struct LaneModel {
    model: parametric::Model,
    p: [f64; PARAMETER_COUNT],
    limits: Limits,
    width: Width,
}

impl LaneModel {
    /// The model of `params`.
    pub fn new(params: &ModelParams) -> Self {
        Self {
            model: shipped::parametric(params),
            p: params.to_vector(),
            limits: params.limits,
            width: fitting(Width::widest(), 1),
        }
    }
}

impl Model for LaneModel {
    fn kinematics(&self, x: &Vec3) -> Result<Kinematics, ModelError> {
        self.model.kinematics(x)
    }

    fn dynamics(&self, x: &Vec3, xdot: &Vec3) -> Result<Dynamics, ModelError> {
        self.model.dynamics(x, xdot)
    }

    /// The batch kernel's lane at `(x, xdot)`, with the generated model's checks.
    fn terms(&self, x: &Vec3, xdot: &Vec3) -> Result<Terms, ModelError> {
        let mut input = [0.0; INPUTS];
        let state = x.iter().chain(xdot.iter()).chain(&self.p);
        for (slot, v) in input.iter_mut().zip(state) {
            *slot = *v;
        }
        let mut output = [f64::NAN; OUTPUTS];
        shipped::terms_batch(self.width, 1, &input, &mut output)
            // Does not happen: the buffers hold one state and the width was checked.
            .map_err(|_| ModelError::NonFiniteOutput { output: "h" })?;
        accept_terms(&self.limits, (x, xdot), evaluated(&output))
    }

    fn forward_dynamics(
        &self,
        x: &Vec3,
        xdot: &Vec3,
        tau: &Vec3,
        moment: &Vec3,
    ) -> Result<Acceleration, ModelError> {
        self.model.forward_dynamics(x, xdot, tau, moment)
    }
}

/// The controllers' models of a group of runs, one lane each, their bundles evaluated
/// together at every tick; a run whose model is not held here (`None`: one in single
/// precision) evaluates its own.
#[derive(Debug, Clone)]
pub struct BatchTerms {
    /// Each run's thresholds, if its model is held.
    limits: Vec<Option<Limits>>,
    width: Width,
    /// Lanes: the runs, padded to whole vectors of the width (a lane without a model of
    /// its own holds the first held one's).
    lanes: usize,
    /// `INPUTS` columns of one value per lane; the `p` columns are written once.
    input: Vec<f64>,
    /// `OUTPUTS` columns of one value per lane.
    output: Vec<f64>,
    /// Whether each run was asked since the last evaluation.
    asked: Vec<bool>,
    /// Which runs' bundles clearly pass every check.
    screens: Screens,
}

impl BatchTerms {
    /// The bundles of `models` (run `i` on `models[i]`), at the width the batch plant takes
    /// for that many runs.
    pub fn new(models: &[Option<&ModelParams>]) -> Self {
        let width = fitting(Width::widest(), models.len());
        let lanes = models.len().div_ceil(width.lanes()) * width.lanes();
        let first = models.iter().flatten().next().copied();
        let mut input = vec![0.0; INPUTS * lanes];
        for lane in 0..lanes {
            let model = models.get(lane).copied().flatten().or(first);
            let p = model
                .map(ModelParams::to_vector)
                .unwrap_or([0.0; PARAMETER_COUNT]);
            for (k, value) in (STATE..).zip(p) {
                if let Some(slot) = input.get_mut(k * lanes + lane) {
                    *slot = value;
                }
            }
        }
        let limits: Vec<Option<Limits>> = models.iter().map(|m| m.map(|m| m.limits)).collect();
        Self {
            screens: Screens::new(&limits),
            limits,
            width,
            lanes,
            input,
            output: vec![0.0; OUTPUTS * lanes],
            asked: vec![false; models.len()],
        }
    }

    /// Lane `lane`'s outputs, in order.
    fn outputs(&self, lane: usize) -> [f64; OUTPUTS] {
        let mut o = [f64::NAN; OUTPUTS];
        for (value, column) in o
            .iter_mut()
            .zip(self.output.chunks_exact(self.lanes.max(1)))
        {
            if let Some(v) = column.get(lane) {
                *value = *v;
            }
        }
        o
    }
}

impl Bundles for BatchTerms {
    fn holds(&self, lane: usize) -> bool {
        matches!(self.limits.get(lane), Some(Some(_)))
    }

    fn ask(&mut self, lane: usize, x: &Vec3, xdot: &Vec3) {
        if !self.holds(lane) {
            return;
        }
        let Some(asked) = self.asked.get_mut(lane) else {
            return;
        };
        *asked = true;
        for (k, v) in x.iter().chain(xdot.iter()).enumerate() {
            if let Some(slot) = self.input.get_mut(k * self.lanes + lane) {
                *slot = *v;
            }
        }
    }

    fn evaluate(&mut self, answers: &mut [Result<Terms, ModelError>]) {
        let (n, len) = (self.asked.len(), self.lanes);
        let Some(first) = self.asked.iter().position(|a| *a) else {
            return;
        };
        // A lane not asked (a padding lane, a run not held or not asked this tick) repeats
        // the first asked state, so that it holds one the vector code takes its fast path on.
        for column in self.input.chunks_exact_mut(len.max(1)).take(STATE) {
            let repeated = column.get(first).copied().unwrap_or(0.0);
            for (lane, slot) in column.iter_mut().enumerate() {
                if self.asked.get(lane) != Some(&true) {
                    *slot = repeated;
                }
            }
        }
        let done = shipped::terms_batch(self.width, len, &self.input, &mut self.output);
        let layout = Layout {
            inputs: STATE,
            values: VALUES,
        };
        self.screens.clear(layout, len, &self.input, &self.output);
        for lane in 0..n {
            let (Some(true), Some(answer)) = (self.asked.get(lane), answers.get_mut(lane)) else {
                continue;
            };
            let at = |k: usize| self.input.get(k * len + lane).copied().unwrap_or(f64::NAN);
            let (x, xdot) = (
                Vec3::new(at(0), at(1), at(2)),
                Vec3::new(at(3), at(4), at(5)),
            );
            let o = self.outputs(lane);
            *answer = match (done, self.limits.get(lane)) {
                (Ok(()), _) if self.screens.clear_lane(lane) => Ok(value(&o)),
                (Ok(()), Some(Some(limits))) => accept_terms(limits, (&x, &xdot), evaluated(&o)),
                // Neither happens: the buffers are sized for the runs, the width checked
                // and only held runs asked.
                _ => Err(ModelError::NonFiniteOutput { output: "h" }),
            };
        }
        self.asked.fill(false);
    }
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rsp_model::shipped::TermsKernel as K;
    use rsp_runtime::batch::Kernel;

    use super::*;

    #[test]
    fn the_layout_read_is_the_kernels() {
        assert_eq!(
            <K as Kernel<INPUTS, OUTPUTS>>::INPUTS,
            &[("x", 3), ("xdot", 3), ("p", PARAMETER_COUNT)]
        );
        assert_eq!(
            <K as Kernel<INPUTS, OUTPUTS>>::OUTPUTS,
            &[
                ("h", 9),
                ("c_xdot", 3),
                ("g", 3),
                ("hdot_xdot", 3),
                ("j_sigma", 9),
                ("j_a", 9),
                ("reach_excess", 3),
                ("j_theta", 3),
                ("j_x", 9)
            ]
        );
    }

    #[test]
    fn each_lane_is_its_runs_lane_model_and_the_scalar_terms_to_rounding() {
        // Eleven runs (two not held, two with other thresholds), 300 ticks of seeded states
        // in and beyond the workspace, some non-finite, some runs not asked: each asked
        // run's bundle is its `LaneModel`'s bit for bit, errors included, and agrees with the
        // scalar generated `terms` to within rounding.
        let mut robots: Vec<ModelParams> = (0..11)
            .map(|k| {
                rsp_test_support::perturbed(0.75 + 0.05 * f64::from(k), 0.9 + 0.02 * f64::from(k))
            })
            .collect();
        for r in robots.iter_mut().skip(8) {
            r.limits.max_cond_j_x = 6.0;
            r.limits.min_abs_cos_theta = 0.8;
        }
        let held: Vec<Option<&ModelParams>> = robots
            .iter()
            .enumerate()
            .map(|(i, r)| (i % 5 != 2).then_some(r))
            .collect();
        let mut batch = BatchTerms::new(&held);
        let lanes: Vec<LaneModel> = robots.iter().map(LaneModel::new).collect();
        let scalar: Vec<_> = robots.iter().map(shipped::parametric).collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(26);
        let mut answers = vec![Ok(Terms::default()); robots.len()];
        let (mut seen, mut worst) = ([0usize; 3], 0.0f64);
        for _ in 0..300 {
            let mut asked = Vec::new();
            for run in 0..robots.len() {
                let mut v = |s: f64| Vec3::from([(); 3].map(|()| s * rng.random_range(-1.0..=1.0)));
                let (mut x, mut xdot) = (v(0.9), v(3.0));
                match rng.random_range(0..30) {
                    0 => xdot.y = f64::NAN,
                    1 => x.z = f64::INFINITY,
                    _ => {}
                }
                if batch.holds(run) && rng.random_range(0..6) != 0 {
                    batch.ask(run, &x, &xdot);
                    asked.push((run, x, xdot));
                }
            }
            batch.evaluate(&mut answers);
            for (run, x, xdot) in asked {
                let want = lanes[run].terms(&x, &xdot);
                assert_eq!(answers[run], want, "run {run} at {x:?}, {xdot:?}");
                let reference = scalar[run].terms(&x, &xdot);
                match (&want, &reference) {
                    (Ok(w), Ok(r)) => {
                        seen[0] += 1;
                        let size = r.h.amax().max(r.c_xdot.amax()).max(r.g.amax());
                        let d = (w.h - r.h).amax().max((w.c_xdot - r.c_xdot).amax());
                        worst = worst.max(d.max((w.g - r.g).amax()) / size);
                    }
                    (Err(ModelError::NonFiniteInput { .. }), _) => seen[1] += 1,
                    _ => seen[2] += 1,
                }
            }
        }
        assert!(seen.iter().all(|&n| n > 30), "{seen:?}");
        eprintln!(
            "the lanes' H, C xdot and G differ from the scalar terms by {worst:.1e} relative"
        );
        assert!(worst < 1e-12, "{worst:e}");
    }
}
