//! The plant the runs integrate: the generated parametric `forward_dynamics` of each run's
//! true robot, every run's RK4 stage evaluated in one batch on the widest kernels the CPU
//! has (`rsp_runtime::batch`; a group smaller than their vector on the narrowest that
//! holds it and computes the same bits: a run alone on the one-lane fused kernel), each
//! lane checked as the generated model checks one evaluation.
//!
//! One run is a batch of one: its lane is computed by the same vector code as in a batch of
//! many, and a lane's value never depends on the other lanes (`rsp_runtime::lanes`), so a
//! run's numbers are the same whether it is simulated alone (`rspm simulate`) or beside
//! other runs in a sweep. They agree with the scalar generated function to within rounding
//! (`tests/it/batch.rs`, 1e-14), not bit for bit: the AVX2 and AVX-512 kernels fuse
//! multiply-adds, the lanes' sines and cosines are polynomials. So a run's bits depend on
//! whether the CPU has AVX2 and FMA (the fused widths compute the same bits, and so do the
//! unfused: `rsp-experiment/tests/it/lockstep.rs`), as they also depend on the system's
//! libm.

use rsp_runtime::batch::{DispatchError, Width};
use rsp_runtime::generated::{
    Diagnostics, Evaluated, accept_forward_dynamics, first_non_finite, matrix3, vector3,
};
use rsp_runtime::{Acceleration, Limits, ModelError};
use rsp_sim::{Answers, Plant, STAGE_INPUTS, STAGE_OUTPUTS, Stage};

use crate::screen::{Layout, Screens, entries};

use rsp_model::params::ModelParams;
use rsp_model::shipped::{
    self, HOISTED_INPUTS as INPUTS, HOISTED_OUTPUTS as OUTPUTS, ankle_3rcc_parametric as parametric,
};

/// The inputs that change from stage to stage: `x`, `xdot`, `tau`, `moment`.
const STAGE: usize = STAGE_INPUTS;
/// The value outputs, `xddot` and `j_a` (what a [`Stage`]'s answers hold); the
/// diagnostics follow.
const VALUES: usize = STAGE_OUTPUTS;

/// The plants of a group of runs, one lane each, evaluated together at every stage.
#[derive(Debug, Clone)]
pub struct BatchPlant {
    /// Each run's singularity thresholds.
    limits: Vec<Limits>,
    width: Width,
    /// Lanes: the runs, padded to whole vectors of the width (so that the batch takes
    /// its fixed-size loads and stores only; a padding lane holds run 0's robot).
    lanes: usize,
    /// `INPUTS` columns of one value per lane (`rsp_runtime::batch`'s layout); the `pre`
    /// columns are written once.
    input: Vec<f64>,
    /// `OUTPUTS` columns of one value per lane.
    output: Vec<f64>,
    /// Which runs' answers clearly pass every check.
    screens: Screens,
}

impl BatchPlant {
    /// The plants with `models`' parameters, run `i` on `models[i]`, at [`fitting`]'s
    /// width for that many runs.
    pub fn new(models: &[&ModelParams]) -> Self {
        Self::build(models, fitting(Width::widest(), models.len()))
    }

    /// [`BatchPlant::new`] at the lane width `width`.
    ///
    /// # Errors
    /// A width the running CPU cannot execute.
    pub fn at(models: &[&ModelParams], width: Width) -> Result<Self, DispatchError> {
        match width.available() {
            true => Ok(Self::build(models, width)),
            false => Err(DispatchError::Unavailable(width)),
        }
    }

    fn build(models: &[&ModelParams], width: Width) -> Self {
        let lanes = models.len().div_ceil(width.lanes()) * width.lanes();
        let mut input = vec![0.0; INPUTS * lanes];
        let padding = models
            .first()
            .into_iter()
            .flat_map(|first| core::iter::repeat_n(first, lanes - models.len()));
        let robots = models.iter().chain(padding);
        for (lane, model) in robots.enumerate() {
            let pre = parametric::forward_dynamics_prelude(&model.to_vector()).pre;
            for (k, value) in (STAGE..).zip(pre) {
                if let Some(slot) = input.get_mut(k * lanes + lane) {
                    *slot = value;
                }
            }
        }
        Self {
            limits: models.iter().map(|m| m.limits).collect(),
            screens: Screens::new(&models.iter().map(|m| Some(m.limits)).collect::<Vec<_>>()),
            width,
            lanes,
            input,
            output: vec![0.0; OUTPUTS * lanes],
        }
    }

    /// The lane width it evaluates at.
    pub fn width(&self) -> Width {
        self.width
    }

    /// Lane `lane`'s evaluation, as the generated adapter makes it of the function's
    /// outputs (the kernel's `OUTPUTS`, in order: `xddot`, `j_a`, `reach_excess`,
    /// `j_theta`, `j_x`).
    fn evaluated(&self, lane: usize) -> Evaluated<Acceleration> {
        let mut o = [f64::NAN; OUTPUTS];
        let columns = self.output.chunks_exact(self.lanes.max(1));
        for (value, column) in o.iter_mut().zip(columns) {
            if let Some(v) = column.get(lane) {
                *value = *v;
            }
        }
        let xddot: [f64; 3] = entries(&o, 0);
        let j_a: [f64; 9] = entries(&o, 3);
        Evaluated {
            non_finite: first_non_finite(&[("xddot", &xddot[..]), ("j_a", &j_a[..])]),
            diagnostics: Diagnostics {
                reach_excess: entries(&o, 12),
                j_theta: entries(&o, 15),
                j_x: entries(&o, 18),
            },
            value: Acceleration {
                xddot: vector3(xddot),
                j_a: matrix3(j_a),
            },
        }
    }
}

/// The narrowest width that holds `runs` lanes in one vector among those that compute
/// `widest`'s bits ([`Width::fused`] alike), or `widest` itself: a run alone
/// (`rspm simulate`) takes the one-lane fused kernel rather than an eight-lane vector, with
/// the same results.
pub(crate) fn fitting(widest: Width, runs: usize) -> Width {
    Width::ALL
        .into_iter()
        .filter(|w| w.fused() == widest.fused() && w.lanes() <= widest.lanes() && w.available())
        .find(|w| w.lanes() >= runs)
        .unwrap_or(widest)
}

/// Copies `from` into `to`, as far as both go.
fn copy(to: &mut [f64], from: &[f64]) {
    for (t, f) in to.iter_mut().zip(from) {
        *t = *f;
    }
}

impl Plant for BatchPlant {
    fn forward_dynamics(&mut self, stage: &Stage, answers: &mut Answers) {
        let (n, len) = (stage.lanes(), self.lanes);
        let Some(first) = stage.asked_lanes().next() else {
            return;
        };
        // The stage's columns into the kernel's; a lane not asked (its run ended or is
        // done with its period, or a padding lane) repeats the first asked one, so that it
        // holds a state the vector code takes its fast path on.
        let asked = stage.asked();
        let all = asked.iter().all(|a| *a);
        for (k, from) in stage.columns().chunks_exact(n.max(1)).enumerate() {
            let Some(to) = self.input.get_mut(k * len..(k + 1) * len) else {
                continue;
            };
            let (runs, padding) = to.split_at_mut(n.min(len));
            copy(runs, from);
            let repeated = from.get(first).copied().unwrap_or(0.0);
            padding.fill(repeated);
            if !all {
                for (slot, _) in runs.iter_mut().zip(asked).filter(|(_, a)| !**a) {
                    *slot = repeated;
                }
            }
        }
        let done =
            shipped::forward_dynamics_hoisted_batch(self.width, len, &self.input, &mut self.output);
        let (columns, status) = answers.parts_mut();
        for (to, from) in columns
            .chunks_exact_mut(n.max(1))
            .zip(self.output.chunks_exact(len.max(1)))
        {
            copy(to, from);
        }
        let layout = Layout {
            inputs: STAGE,
            values: VALUES,
        };
        self.screens.clear(layout, len, &self.input, &self.output);
        for (lane, s) in status.iter_mut().enumerate() {
            if asked.get(lane) != Some(&true) {
                continue;
            }
            *s = match (done, self.limits.get(lane)) {
                (Ok(()), _) if self.screens.clear_lane(lane) => Ok(()),
                (Ok(()), Some(limits)) => {
                    let q = stage.query(lane);
                    accept_forward_dynamics(
                        limits,
                        (&q.x, &q.xdot, &q.tau, &q.moment),
                        self.evaluated(lane),
                    )
                    .map(|_| ())
                }
                // Neither happens: the buffers are sized for the runs and the width checked
                // at construction, and every lane asked is one of the runs.
                _ => Err(ModelError::NonFiniteOutput { output: "xddot" }),
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use rsp_model::shipped::HoistedKernel as K;
    use rsp_runtime::batch::Kernel;

    use super::*;

    #[test]
    fn a_group_takes_the_narrowest_width_with_the_widests_bits_that_holds_it() {
        use Width::{Avx2, Avx512, Fma, Scalar, Sse2};
        if Avx512.available() && Avx2.available() {
            assert_eq!(fitting(Avx512, 1), Fma);
            assert_eq!(fitting(Avx512, 2), Avx2);
            assert_eq!(fitting(Avx512, 4), Avx2);
            assert_eq!(fitting(Avx512, 5), Avx512);
            assert_eq!(fitting(Avx512, 11), Avx512);
        }
        if Avx2.available() {
            assert_eq!(fitting(Avx2, 1), Fma);
            assert_eq!(fitting(Avx2, 8), Avx2);
        }
        assert_eq!(fitting(Sse2, 1), Scalar);
        assert_eq!(fitting(Sse2, 2), Sse2);
        assert_eq!(fitting(Sse2, 3), Sse2);
        assert_eq!(fitting(Scalar, 2), Scalar);
    }

    #[test]
    fn the_screened_answers_are_the_checked_ones() {
        // Stages across and beyond the workspace (unreachable, singular and non-finite
        // ones among them), eight runs with two sets of thresholds: each lane's answer is
        // what `accept_forward_dynamics` makes of its evaluation, whether the screen
        // cleared it or not.
        use rand::{Rng, SeedableRng};
        use rsp_runtime::Vec3;
        let mut robots: Vec<ModelParams> = (0..8)
            .map(|k| rsp_test_support::perturbed(0.8 + 0.05 * f64::from(k), 1.0))
            .collect();
        for r in robots.iter_mut().skip(5) {
            r.limits.max_cond_j_x = 6.0;
            r.limits.min_abs_cos_theta = 0.8;
        }
        let models: Vec<&ModelParams> = robots.iter().collect();
        let mut plant = BatchPlant::new(&models);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(29);
        let (mut stage, mut answers) = (Stage::new(8), Answers::new(8));
        let mut seen = [0usize; 4];
        for _ in 0..400 {
            stage.clear();
            for run in 0..8 {
                let mut v = |s: f64| Vec3::from([(); 3].map(|()| s * rng.random_range(-1.0..=1.0)));
                let mut q = rsp_sim::Query {
                    run,
                    x: v(0.9),
                    xdot: v(3.0),
                    tau: v(3.0),
                    moment: v(1.0),
                };
                match rng.random_range(0..40) {
                    0 => q.xdot.z = f64::NAN,
                    1 => q.tau.x = f64::INFINITY,
                    2 => q.x.y = f64::NAN,
                    _ => {}
                }
                if rng.random_range(0..8) != 0 {
                    stage.ask(&q);
                }
            }
            plant.forward_dynamics(&stage, &mut answers);
            for lane in stage.asked_lanes() {
                let q = stage.query(lane);
                let want = accept_forward_dynamics(
                    &robots[lane].limits,
                    (&q.x, &q.xdot, &q.tau, &q.moment),
                    plant.evaluated(lane),
                );
                assert_eq!(answers.get(lane), Some(want), "lane {lane} at {q:?}");
                seen[match want {
                    Ok(_) => 0,
                    Err(ModelError::NonFiniteInput { .. }) => 1,
                    Err(ModelError::Unreachable { .. }) => 2,
                    Err(_) => 3,
                }] += 1;
            }
        }
        // Every kind of answer was met, many times.
        assert!(seen.iter().all(|&n| n > 20), "{seen:?}");
    }

    #[test]
    fn the_layout_read_is_the_kernels() {
        assert_eq!(
            <K as Kernel<INPUTS, OUTPUTS>>::INPUTS,
            &[
                ("x", 3),
                ("xdot", 3),
                ("tau", 3),
                ("moment", 3),
                ("pre", INPUTS - STAGE)
            ]
        );
        assert_eq!(
            <K as Kernel<INPUTS, OUTPUTS>>::OUTPUTS,
            &[
                ("xddot", 3),
                ("j_a", 9),
                ("reach_excess", 3),
                ("j_theta", 3),
                ("j_x", 9)
            ]
        );
    }
}
