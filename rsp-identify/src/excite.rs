//! Excitation design: a periodic motion whose stacked base regressor is as well conditioned
//! as the robot's and the patient's limits allow (docs/identification.md).
//!
//! Axis `i` follows a finite Fourier series on one base frequency `f0`,
//!
//! `x_i(t) = s(t) · (c_i + Σ_{k=1..N} a_ik sin(2π k f0 t) + b_ik cos(2π k f0 t))`,
//!
//! behind the scenario's smooth start `s(t)` (docs/model.md §9), so that a scenario's
//! trajectory terms carry it exactly (the offset `c_i` is a term at 0 Hz, phase 90°). The
//! coefficients minimise the condition number of the column-scaled base regressor stacked
//! over the motion's samples (the desired motion's, every sample): the measure
//! identification refuses a log by ([`crate::estimate::MAX_CONDITION`]), there of the
//! filtered log's samples, its edges left out. While searching, a limit's excess is a penalty; the
//! result is then checked at the control rate and, if it leaves a limit anywhere, shrunk
//! toward home until it holds everywhere.

use std::cell::Cell;
use std::f64::consts::FRAC_PI_2;

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rsp_model::base_parameters::{BaseParameters, Sampling};
use rsp_model::params::ModelParams;
use rsp_model::regressor::{BaseRegressor, GeneratedRegressor};
use rsp_model::shipped;
use rsp_runtime::safety::Range;
use rsp_runtime::{Model, ModelError, Vec3};
use rsp_sim::{Sinusoid, Trajectory};

/// What the motion must stay within. Every bound is per axis (task space) or per joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// The poses' range [rad]; home (0) inside it on every axis.
    pub range: Range,
    /// The largest `|xdot_i|` [rad/s] (a patient's speed limit; infinite for none).
    pub max_speed: Vec3,
    /// The largest `|xddot_i|` [rad/s²] (a patient's acceleration limit; infinite for
    /// none).
    pub max_acceleration: Vec3,
    /// The largest `|thetadot_i|` of each actuated joint [rad/s].
    pub max_joint_rate: Vec3,
    /// The largest `|tau_i|` of each actuator [N·m], as the nominal model's inverse
    /// dynamics (friction included) gives them along the motion.
    pub max_torque: Vec3,
}

/// The series' form and the search's effort.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// The base frequency `f0` [Hz]: the motion repeats every `1 / f0`.
    pub base_hz: f64,
    /// The number of harmonics `N` per axis.
    pub harmonics: usize,
    /// The smooth start's duration [s].
    pub ramp_s: f64,
    /// The motion's duration [s]: the ramp and at least one period.
    pub duration_s: f64,
    /// The sampling rate of the stacked regressor while searching [Hz].
    pub search_hz: f64,
    /// The rate at which the result is checked and its condition number reported [Hz]
    /// (the control rate).
    pub check_hz: f64,
    /// The search's iterations (Nelder–Mead steps).
    pub iterations: u64,
    /// The seed of the starting coefficients.
    pub seed: u64,
}

impl Default for Design {
    /// Five harmonics on 0.2 Hz (up to 1 Hz), a 1 s start and two periods: 11 s; searched
    /// at 50 Hz for 3,000 iterations, checked at 1 kHz.
    fn default() -> Self {
        Self {
            base_hz: 0.2,
            harmonics: 5,
            ramp_s: 1.0,
            duration_s: 11.0,
            search_hz: 50.0,
            check_hz: 1000.0,
            iterations: 3000,
            seed: 2024,
        }
    }
}

/// The largest value of each bounded quantity along a motion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Peaks {
    /// The lowest pose per axis [rad].
    pub x_min: Vec3,
    /// The highest pose per axis [rad].
    pub x_max: Vec3,
    /// `max |xdot_i|` [rad/s].
    pub xdot: Vec3,
    /// `max |xddot_i|` [rad/s²].
    pub xddot: Vec3,
    /// `max |thetadot_i|` [rad/s].
    pub thetadot: Vec3,
    /// `max |tau_i|` [N·m].
    pub tau: Vec3,
}

/// One motion, evaluated at its samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluated {
    /// The motion.
    pub trajectory: Trajectory,
    /// The column-scaled stacked base regressor's condition number.
    pub condition: f64,
    /// Its peaks.
    pub peaks: Peaks,
    /// The largest ratio of a peak to its limit (at most 1 inside every limit).
    pub load: f64,
}

/// A designed excitation.
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation {
    /// The seeded starting motion (shrunk into the limits), checked at `check_hz`.
    pub start: Evaluated,
    /// The designed motion, checked at `check_hz`.
    pub designed: Evaluated,
    /// The number of base parameters the condition number is of.
    pub base_parameters: usize,
    /// The objective's evaluations.
    pub evaluations: u64,
}

/// Why no excitation could be designed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExciteError {
    /// A design or limit outside what the method takes; the message names it.
    #[error("{0}")]
    Input(String),
    /// Not even the motion scaled toward home by `2^-40` stays inside the limits.
    #[error("no motion stays within the limits: {0}")]
    Infeasible(String),
    /// The base parameters of the nominal model could not be found.
    #[error(transparent)]
    Base(#[from] rsp_model::base_parameters::BaseError),
    /// The search failed.
    #[error("the search failed: {0}")]
    Search(String),
}

/// The weight of a limit's squared relative excess beside the condition number's logarithm.
const PENALTY: f64 = 1e3;

/// The number of halvings of the bisection that shrinks a motion into its limits.
const BISECTIONS: usize = 40;

/// The robot, its base parameters and the limits: what every candidate is evaluated with.
struct Problem<'a> {
    model: shipped::ankle_3rcc_parametric::Model,
    regressor: BaseRegressor,
    /// The nominal robot's base parameters' values (`tau = Y_b·pi_base`).
    pi_base: DVector<f64>,
    limits: &'a Limits,
    design: &'a Design,
}

impl Problem<'_> {
    /// The motion of the coefficient vector `c` (per axis: the offset, then `a_k, b_k` for
    /// `k = 1..N`) [rad].
    fn trajectory(&self, c: &[f64]) -> Trajectory {
        let n = self.design.harmonics;
        let axis = |i: usize| {
            let c = c.get(i * (2 * n + 1)..(i + 1) * (2 * n + 1)).unwrap_or(&[]);
            let mut terms = Vec::with_capacity(n + 1);
            if let Some(&offset) = c.first().filter(|v| **v != 0.0) {
                terms.push(Sinusoid {
                    amplitude: offset,
                    frequency: 0.0,
                    phase: FRAC_PI_2,
                });
            }
            for (k, ab) in c.get(1..).unwrap_or(&[]).chunks_exact(2).enumerate() {
                let (a, b) = (ab[0], ab[1]);
                // a·sin(wt) + b·cos(wt) = A·sin(wt + phase).
                terms.push(Sinusoid {
                    amplitude: a.hypot(b),
                    frequency: (k + 1) as f64 * self.design.base_hz,
                    phase: b.atan2(a),
                });
            }
            terms
        };
        Trajectory {
            ramp: self.design.ramp_s,
            axes: [axis(0), axis(1), axis(2)],
        }
    }

    /// `trajectory` sampled at `rate` [Hz]: the scaled Gram matrix's condition number, the
    /// peaks and the load.
    fn evaluate(&self, trajectory: Trajectory, rate: f64) -> Result<Evaluated, ModelError> {
        let r = self.pi_base.len();
        let mut gram = DMatrix::<f64>::zeros(r, r);
        let mut block = vec![0.0; 3 * r];
        let mut peaks = Peaks::default();
        let samples = (self.design.duration_s * rate).round() as usize;
        for k in 0..=samples {
            let reference = trajectory.at(k as f64 / rate);
            let (x, xdot, xddot) = (reference.x, reference.xdot, reference.xddot);
            self.regressor.evaluate(&x, &xdot, &xddot, &mut block)?;
            let thetadot = self.model.kinematics(&x)?.j_sigma * xdot;
            let tau = BaseRegressor::torque(&block, self.pi_base.as_slice());
            // G += Bᵀ·B for the 3 × r block B (column-major in `block`).
            for (i, bi) in block.chunks_exact(3).enumerate() {
                for (j, bj) in block.chunks_exact(3).enumerate().skip(i) {
                    let dot = bi[0] * bj[0] + bi[1] * bj[1] + bi[2] * bj[2];
                    gram[(i, j)] += dot;
                }
            }
            peaks.x_min = peaks.x_min.inf(&x);
            peaks.x_max = peaks.x_max.sup(&x);
            peaks.xdot = peaks.xdot.sup(&xdot.abs());
            peaks.xddot = peaks.xddot.sup(&xddot.abs());
            peaks.thetadot = peaks.thetadot.sup(&thetadot.abs());
            peaks.tau = peaks.tau.sup(&tau.abs());
        }
        gram.fill_lower_triangle_with_upper_triangle();
        Ok(Evaluated {
            trajectory,
            condition: scaled_condition(&gram),
            load: self.load(&peaks),
            peaks,
        })
    }

    /// The largest ratio of a peak to its limit.
    fn load(&self, p: &Peaks) -> f64 {
        let l = self.limits;
        let ratio = |v: &Vec3, limit: &Vec3| v.component_div(limit).max();
        ratio(&p.x_max, &l.range.upper)
            .max(ratio(&p.x_min, &l.range.lower))
            .max(ratio(&p.xdot, &l.max_speed))
            .max(ratio(&p.xddot, &l.max_acceleration))
            .max(ratio(&p.thetadot, &l.max_joint_rate))
            .max(ratio(&p.tau, &l.max_torque))
    }

    /// The search's objective: the condition number's logarithm and the penalised excess
    /// of the limits; a motion the model refuses somewhere is worse than any other.
    fn objective(&self, c: &[f64]) -> f64 {
        match self.evaluate(self.trajectory(c), self.design.search_hz) {
            Ok(e) if e.condition.is_finite() => {
                e.condition.ln() + PENALTY * (e.load - 1.0).max(0.0).powi(2)
            }
            _ => f64::MAX,
        }
    }

    /// `c` itself if its motion, checked at the check rate, is inside every limit; else `c`
    /// scaled by a factor in `(0, 1)` found by bisection whose motion is; with its
    /// evaluation.
    ///
    /// The poses, rates and inertial torques grow in proportion to the scale (gravity and
    /// Coulomb friction do not), so the bisection keeps the largest scale it found inside,
    /// not necessarily the largest there is.
    fn shrunk(&self, c: &[f64]) -> Result<(Vec<f64>, Evaluated), ExciteError> {
        let rate = self.design.check_hz;
        let at = |s: f64| {
            let scaled: Vec<f64> = c.iter().map(|v| v * s).collect();
            let e = self.evaluate(self.trajectory(&scaled), rate);
            (scaled, e)
        };
        let (full, evaluated) = at(1.0);
        if let Ok(e) = &evaluated
            && e.load <= 1.0
        {
            return Ok((full, e.clone()));
        }
        let (mut inside, mut outside) = (0.0, 1.0);
        let mut best = None;
        for _ in 0..BISECTIONS {
            let s = 0.5 * (inside + outside);
            match at(s) {
                (scaled, Ok(e)) if e.load <= 1.0 => {
                    inside = s;
                    best = Some((scaled, e));
                }
                _ => outside = s,
            }
        }
        best.ok_or_else(|| {
            ExciteError::Infeasible(match evaluated {
                Ok(e) => format!(
                    "the motion at full scale loads its tightest limit to {:.3}, and no scale \
                     down to 2^-{BISECTIONS} brings it within",
                    e.load
                ),
                Err(e) => format!("the nominal model refuses the motion: {e}"),
            })
        })
    }
}

/// The condition number of the Gram matrix `gram = Wᵀ·W`'s square root with `W`'s columns
/// scaled to unit norm: `sqrt(λ_max / λ_min)` of `D⁻¹·gram·D⁻¹`, `D = sqrt(diag gram)`.
/// Infinite for a column without any entry or a singular matrix.
fn scaled_condition(gram: &DMatrix<f64>) -> f64 {
    let d = gram.diagonal().map(f64::sqrt);
    if d.iter().any(|v| !(*v > 0.0 && v.is_finite())) {
        return f64::INFINITY;
    }
    let scaled = DMatrix::from_fn(gram.nrows(), gram.ncols(), |i, j| {
        gram[(i, j)] / (d[i] * d[j])
    });
    let eigenvalues = SymmetricEigen::new(scaled).eigenvalues;
    let (top, bottom) = (eigenvalues.max(), eigenvalues.min());
    if bottom > 0.0 {
        (top / bottom).sqrt()
    } else {
        f64::INFINITY
    }
}

impl Limits {
    /// Whether these limits can bound a motion from home.
    fn check(&self) -> Result<(), ExciteError> {
        const AXES: [&str; 3] = ["phi", "theta", "psi"];
        let ends = [("lower", -self.range.lower), ("upper", self.range.upper)];
        for (end, v) in ends {
            if let Some(axis) = v.iter().position(|v| v.is_nan() || *v <= 0.0) {
                return Err(ExciteError::Input(format!(
                    "the range of motion must hold home, where the motion starts: its {end} end \
                     in {} is {}°",
                    AXES[axis],
                    if end == "lower" { -v[axis] } else { v[axis] }.to_degrees()
                )));
            }
        }
        let bounds = [
            (
                "the speed limit",
                "deg/s",
                self.max_speed.map(f64::to_degrees),
                "axis",
                true,
            ),
            (
                "the joint-rate limit",
                "deg/s",
                self.max_joint_rate.map(f64::to_degrees),
                "joint",
                false,
            ),
            ("the torque limit", "N·m", self.max_torque, "joint", false),
        ];
        for (what, unit, v, of, infinite) in bounds {
            if let Some(i) = v
                .iter()
                .position(|v| !(*v > 0.0 && (infinite || v.is_finite())))
            {
                let name = if of == "axis" {
                    AXES[i].to_owned()
                } else {
                    format!("joint {}", i + 1)
                };
                return Err(ExciteError::Input(format!(
                    "{what} of {name} is {} {unit}: it must be a positive number",
                    v[i]
                )));
            }
        }
        Ok(())
    }
}

impl Design {
    /// Whether the series and the sampling are ones the method takes.
    fn check(&self) -> Result<(), ExciteError> {
        let bad = |what: String| Err(ExciteError::Input(what));
        if !(self.base_hz > 0.0 && self.base_hz.is_finite()) {
            return bad(format!(
                "the base frequency {} Hz must be a positive number",
                self.base_hz
            ));
        }
        if !(1..=20).contains(&self.harmonics) {
            return bad(format!(
                "{} harmonics: from 1 to 20 (each adds three axes' two coefficients to the \
                 search)",
                self.harmonics
            ));
        }
        if !(self.check_hz > 0.0 && self.ramp_s >= 1.0 / self.check_hz && self.ramp_s <= 3600.0) {
            return bad(format!(
                "a start of {} s: from one control period ({} s) to an hour; the motion starts \
                 at rest at home",
                self.ramp_s,
                1.0 / self.check_hz
            ));
        }
        let period = 1.0 / self.base_hz;
        if self.duration_s.is_nan() || self.duration_s < self.ramp_s + period {
            return bad(format!(
                "a duration of {} s must hold the {} s start and one period of {period} s",
                self.duration_s, self.ramp_s
            ));
        }
        let top = self.harmonics as f64 * self.base_hz;
        if !(self.search_hz >= 10.0 * top && self.check_hz >= self.search_hz) {
            return bad(format!(
                "{} harmonics on {} Hz reach {top} Hz: the search samples at {} Hz, at least ten \
                 samples of the highest harmonic's period, so harmonics × base frequency must \
                 be at most {} Hz",
                self.harmonics,
                self.base_hz,
                self.search_hz,
                self.search_hz / 10.0
            ));
        }
        if (self.duration_s * self.check_hz).is_nan() || self.duration_s * self.check_hz > 1e7 {
            return bad(format!(
                "{} s at {} Hz is more than 10^7 samples to check",
                self.duration_s, self.check_hz
            ));
        }
        Ok(())
    }
}

/// The problem as argmin minimises it, counting the objective's evaluations.
struct Search<'p, 'a> {
    problem: &'p Problem<'a>,
    evaluations: Cell<u64>,
}

impl CostFunction for Search<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, c: &Self::Param) -> Result<f64, argmin::core::Error> {
        self.evaluations.set(self.evaluations.get() + 1);
        Ok(self.problem.objective(c))
    }
}

/// Designs an excitation for the robot `nominal` within `limits`.
///
/// The start is seeded: every coefficient uniform in `[-1, 1]` over its harmonic's number,
/// no offset, shrunk into the limits. The search is Nelder–Mead (argmin) from a simplex of
/// steps of a quarter of the start's largest coefficient; its result is shrunk into the
/// limits as checked at `design.check_hz`.
///
/// # Errors
/// A design or limit the method does not take, limits no motion from home keeps, or the
/// nominal model's base parameters not found.
pub fn excite(
    nominal: &ModelParams,
    limits: &Limits,
    design: &Design,
) -> Result<Excitation, ExciteError> {
    limits.check()?;
    design.check()?;
    let base = BaseParameters::of(&GeneratedRegressor::new(nominal), &Sampling::default())?;
    let problem = Problem {
        model: shipped::parametric(nominal),
        regressor: BaseRegressor::new(nominal, &base),
        pi_base: base.values(&nominal.standard_parameters()),
        limits,
        design,
    };
    let n = design.harmonics;
    let mut rng = ChaCha8Rng::seed_from_u64(design.seed);
    let seeded: Vec<f64> = (0..3 * (2 * n + 1))
        .map(|i| match i % (2 * n + 1) {
            0 => 0.0,
            j => rng.random_range(-1.0..=1.0) / j.div_ceil(2) as f64,
        })
        .collect();
    let (start, start_evaluated) = problem.shrunk(&seeded)?;
    let step = 0.25 * start.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let simplex: Vec<Vec<f64>> = std::iter::once(start.clone())
        .chain((0..start.len()).map(|i| {
            let mut v = start.clone();
            v[i] += step;
            v
        }))
        .collect();
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-10)
        .map_err(|e| ExciteError::Search(e.to_string()))?;
    let search = Search {
        problem: &problem,
        evaluations: Cell::new(0),
    };
    let result = Executor::new(search, solver)
        .configure(|state| state.max_iters(design.iterations))
        .run()
        .map_err(|e| ExciteError::Search(e.to_string()))?;
    let best = result.state().get_best_param().cloned().unwrap_or(start);
    let (_, designed) = problem.shrunk(&best)?;
    Ok(Excitation {
        start: start_evaluated,
        designed,
        base_parameters: problem.pi_base.len(),
        evaluations: result.problem.problem.map_or(0, |s| s.evaluations.get()),
    })
}

#[cfg(test)]
mod tests {
    use std::f64::consts::TAU;

    use super::*;

    #[test]
    fn the_scaled_condition_is_that_of_the_scaled_columns() {
        // W = [[1, 0], [0, 1e-3], [1, 1e-3]]: columns scaled to unit norm are
        // [1, 0, 1]/√2 and [0, 1, 1]/√2, whose Gram is [[1, 1/2], [1/2, 1]]: λ = 3/2, 1/2.
        let w = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1e-3, 1.0, 1e-3]);
        let c = scaled_condition(&(w.transpose() * &w));
        assert!((c - 3f64.sqrt()).abs() < 1e-12, "{c}");
        let zero = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]);
        assert_eq!(scaled_condition(&zero), f64::INFINITY);
    }

    #[test]
    fn limits_and_designs_it_cannot_take_are_refused_by_name() {
        let nominal = rsp_model::model_file::load_default().unwrap();
        let limits = Limits {
            range: Range::symmetric(Vec3::repeat(0.5)),
            max_speed: Vec3::repeat(f64::INFINITY),
            max_acceleration: Vec3::repeat(f64::INFINITY),
            max_joint_rate: Vec3::repeat(10.0),
            max_torque: Vec3::new(1.0, f64::NAN, 1.0),
        };
        let e = excite(&nominal, &limits, &Design::default()).unwrap_err();
        assert!(
            e.to_string().contains("the torque limit of joint 2 is NaN"),
            "{e}"
        );
        let off_home = Limits {
            range: Range {
                lower: Vec3::new(-0.5, 0.1, -0.5),
                upper: Vec3::repeat(0.5),
            },
            ..limits
        };
        let e = excite(&nominal, &off_home, &Design::default()).unwrap_err();
        assert!(
            e.to_string().contains("its lower end in theta is 5.7"),
            "{e}"
        );
        let limits = Limits {
            max_torque: Vec3::repeat(1.0),
            ..limits
        };
        for (design, says) in [
            (
                Design {
                    harmonics: 0,
                    ..Design::default()
                },
                "0 harmonics",
            ),
            (
                Design {
                    duration_s: 5.0,
                    ..Design::default()
                },
                "one period of 5 s",
            ),
            (
                Design {
                    search_hz: 5.0,
                    ..Design::default()
                },
                "ten samples",
            ),
        ] {
            let e = excite(&nominal, &limits, &design).unwrap_err();
            assert!(e.to_string().contains(says), "{e}");
        }
        // A torque limit of a nanonewton-metre leaves no motion.
        let tight = Limits {
            max_torque: Vec3::repeat(1e-9),
            ..limits
        };
        let design = Design {
            harmonics: 1,
            iterations: 1,
            ..Design::default()
        };
        let e = excite(&nominal, &tight, &design).unwrap_err();
        assert!(matches!(e, ExciteError::Infeasible(_)), "{e}");
    }

    #[test]
    fn a_series_is_the_scenario_terms_it_is_written_as() {
        let design = Design {
            harmonics: 2,
            ..Design::default()
        };
        let limits = Limits {
            range: Range::symmetric(Vec3::repeat(0.5)),
            max_speed: Vec3::repeat(f64::INFINITY),
            max_acceleration: Vec3::repeat(f64::INFINITY),
            max_joint_rate: Vec3::repeat(10.0),
            max_torque: Vec3::repeat(10.0),
        };
        let nominal = rsp_model::model_file::load_default().unwrap();
        let base =
            BaseParameters::of(&GeneratedRegressor::new(&nominal), &Sampling::default()).unwrap();
        let problem = Problem {
            model: shipped::parametric(&nominal),
            regressor: BaseRegressor::new(&nominal, &base),
            pi_base: base.values(&nominal.standard_parameters()),
            limits: &limits,
            design: &design,
        };
        // phi: 0.1 + 0.2 sin(w t) − 0.3 cos(2 w t); theta, psi: 0.05 cos(w t).
        let c = [
            0.1, 0.2, 0.0, 0.0, -0.3, //
            0.0, 0.0, 0.05, 0.0, 0.0, //
            0.0, 0.0, 0.05, 0.0, 0.0,
        ];
        let trajectory = problem.trajectory(&c);
        let w = TAU * design.base_hz;
        for t in [1.3, 2.0, 7.77] {
            let x = trajectory.at(t).x;
            let phi = 0.1 + 0.2 * (w * t).sin() - 0.3 * (2.0 * w * t).cos();
            assert!((x[0] - phi).abs() < 1e-15, "{t}: {} against {phi}", x[0]);
            assert!((x[1] - 0.05 * (w * t).cos()).abs() < 1e-15);
        }
    }
}
