//! The base parameters from a log by weighted least squares (docs/identification.md,
//! "Estimation").
//!
//! The log is filtered ([`crate::filter`]) into poses, rates, accelerations and torques;
//! the base regressor of the nominal robot ([`BaseRegressor`]) at every
//! sample, filtered alike ([`stacked`]) and taken at every `decimation`-th sample,
//! gives `W·pi_b = tau`. Ordinary least squares first;
//! each joint's residual standard deviation `sigma_j` then weighs its rows (Gautier's
//! weighted least squares), and the weighted problem's covariance
//! `(W̃^T W̃)⁻¹` gives each base parameter's standard error. Both solves are by SVD, with
//! the columns scaled to unit norm, whose condition number says how well the motion
//! excites the parameters.

use nalgebra::{DMatrix, DVector};
use rsp_model::regressor::BaseRegressor;
use rsp_runtime::Vec3;

use crate::filter::{Filter, derivative};
use crate::log::RobotLog;
use crate::{IdentifyError, TorqueTiming};

/// The largest condition number of the scaled base regressor that identifies every base
/// parameter: beyond it the motion leaves some combination unexcited.
pub const MAX_CONDITION: f64 = 1e6;

/// The fewest samples a fit takes (three equations each).
pub const MIN_FITTED: usize = 100;

/// A log's samples, filtered: what the regressor is evaluated on.
#[derive(Debug, Clone, PartialEq)]
pub struct Filtered {
    /// Sampling period [s].
    pub step: f64,
    /// Poses [rad].
    pub x: Vec<Vec3>,
    /// Rates [rad/s]: the log's, filtered, or the filtered pose's derivative.
    pub xdot: Vec<Vec3>,
    /// Accelerations [rad/s²]: the filtered rates' derivative.
    pub xddot: Vec<Vec3>,
    /// Actuator torques [N·m], filtered alike.
    pub tau: Vec<Vec3>,
}

/// Each component of `values` through `f`.
fn by_component(values: &[Vec3], f: impl Fn(&[f64]) -> Vec<f64>) -> Vec<Vec3> {
    let columns: Vec<Vec<f64>> = (0..3)
        .map(|i| f(&values.iter().map(|v| v[i]).collect::<Vec<_>>()))
        .collect();
    (0..values.len())
        .map(|k| Vec3::from_fn(|i, _| columns[i][k]))
        .collect()
}

impl Filtered {
    /// `log` through the zero-phase filter `filter`, its torques read as `timing` says.
    pub fn of(log: &RobotLog, filter: &Filter, timing: TorqueTiming) -> Self {
        let step = log.step();
        let x = by_component(&log.x, |c| filter.smooth(c));
        let xdot = match &log.xdot {
            Some(rates) => by_component(rates, |c| filter.smooth(c)),
            None => by_component(&x, |c| derivative(c, step)),
        };
        let xddot = by_component(&xdot, |c| derivative(c, step));
        let acting: Vec<Vec3> = match timing {
            TorqueTiming::Sampled => log.tau.clone(),
            TorqueTiming::Held => log
                .tau
                .iter()
                .scan(None, |before: &mut Option<Vec3>, tau| {
                    let mean = before.map_or(*tau, |b| (b + tau) * 0.5);
                    *before = Some(*tau);
                    Some(mean)
                })
                .collect(),
        };
        let tau = by_component(&acting, |c| filter.smooth(c));
        Self {
            step,
            x,
            xdot,
            xddot,
            tau,
        }
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// The stacked base regressor and torques of the samples `0, k, 2k, …` of `data`
/// (`k = decimation`), leaving out `trim` samples at each end (the filter's edges).
///
/// Parallel filtering (Gautier): the base regressor is evaluated at every sample, and each
/// of its entries' series passes through the same zero-phase filter as the torques before
/// the samples are taken, so that `filter(tau) = filter(Y_b)·pi_b` holds whatever the
/// regressor's nonlinearity (the Coulomb term's turn near rest, above all).
pub fn stacked(
    regressor: &BaseRegressor,
    data: &Filtered,
    filter: &Filter,
    decimation: usize,
    trim: usize,
) -> Result<(DMatrix<f64>, DVector<f64>), IdentifyError> {
    let n = data.len();
    let r = regressor.base().len();
    // Entry (i, j) of the base regressor, as one series over the samples.
    let mut series = vec![vec![0.0; n]; 3 * r];
    let mut columns = vec![0.0; 3 * r];
    for k in 0..n {
        let (x, xdot, xddot) = (&data.x[k], &data.xdot[k], &data.xddot[k]);
        regressor
            .evaluate(x, xdot, xddot, &mut columns)
            .map_err(|e| {
                IdentifyError::Data(format!(
                    "sample {k} (t = {:.4} s from the start) cannot be evaluated: {e}",
                    k as f64 * data.step
                ))
            })?;
        for (s, v) in series.iter_mut().zip(&columns) {
            s[k] = *v;
        }
    }
    let chosen: Vec<usize> = (trim..n.saturating_sub(trim))
        .step_by(decimation.max(1))
        .collect();
    if chosen.len() < MIN_FITTED {
        return Err(IdentifyError::Data(format!(
            "{n} samples leave {} to fit once {trim} are left out at each end (the filter's \
             edges) and every {}th is taken, fewer than the {MIN_FITTED} a fit needs",
            chosen.len(),
            decimation.max(1)
        )));
    }
    let series: Vec<Vec<f64>> = series.iter().map(|s| filter.smooth(s)).collect();
    let w = DMatrix::from_fn(3 * chosen.len(), r, |row, j| {
        series[3 * j + row % 3][chosen[row / 3]]
    });
    let tau = DVector::from_fn(3 * chosen.len(), |row, _| {
        data.tau[chosen[row / 3]][row % 3]
    });
    Ok((w, tau))
}

/// The base parameters estimated from one log.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// `pi_b`, in the order of the base parameters.
    pub values: DVector<f64>,
    /// The standard error of each, in its unit.
    pub sigma: DVector<f64>,
    /// Each joint's residual standard deviation after the weighted fit [N·m].
    pub joint_sigma: [f64; 3],
    /// The condition number of the column-scaled stacked regressor (what
    /// [`MAX_CONDITION`] bounds).
    pub condition: f64,
    /// The samples used.
    pub samples: usize,
}

/// A least-squares solution: the parameters, `(a^T a)⁻¹` and the column-scaled condition
/// number.
struct Solution {
    p: DVector<f64>,
    covariance: DMatrix<f64>,
    condition: f64,
}

/// The least-squares solution of `a·p = b` through the SVD of `a` with its columns scaled
/// to unit norm.
///
/// # Errors
/// A column without any entry (no motion reaches its parameter), or an SVD without its
/// factors.
fn solve(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<Solution, IdentifyError> {
    let norms: Vec<f64> = a.column_iter().map(|c| c.norm()).collect();
    if let Some(k) = norms.iter().position(|n| !(*n > 0.0 && n.is_finite())) {
        return Err(IdentifyError::Data(format!(
            "the log's motion does not excite every base parameter: no torque depends on base \
             parameter {} (its regressor column's norm is {}); move every axis",
            k + 1,
            norms[k]
        )));
    }
    let scaled = DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)] / norms[j]);
    let svd = scaled.svd(true, true);
    let s = &svd.singular_values;
    let (top, bottom) = (s.max(), s.min());
    let condition = if bottom > 0.0 {
        top / bottom
    } else {
        f64::INFINITY
    };
    let (Some(u), Some(v_t)) = (&svd.u, &svd.v_t) else {
        return Err(IdentifyError::Data("the SVD gave no factors".into()));
    };
    let inverse = s.map(|s| if s > 0.0 { 1.0 / s } else { 0.0 });
    let p_scaled = v_t.transpose() * (u.transpose() * b).component_mul(&inverse);
    let v_scaled = v_t.transpose() * DMatrix::from_diagonal(&inverse.map(|i| i * i)) * v_t;
    Ok(Solution {
        p: DVector::from_fn(a.ncols(), |j, _| p_scaled[j] / norms[j]),
        covariance: DMatrix::from_fn(a.ncols(), a.ncols(), |i, j| {
            v_scaled[(i, j)] / (norms[i] * norms[j])
        }),
        condition,
    })
}

/// Each joint's residual standard deviation of `a·p ≈ b` (rows `3k + j` are joint `j`'s),
/// with `dof` degrees of freedom per joint.
fn joint_sigma(a: &DMatrix<f64>, b: &DVector<f64>, p: &DVector<f64>, dof: f64) -> [f64; 3] {
    let residual = b - a * p;
    [0, 1, 2].map(|j| {
        let sum: f64 = residual.iter().skip(j).step_by(3).map(|r| r * r).sum();
        (sum / dof.max(1.0)).sqrt()
    })
}

/// The base parameters of `base` from the stacked `w·pi_b = tau` by weighted least
/// squares.
///
/// # Errors
/// A joint whose torques are all zero, or a motion that does not excite every base
/// parameter (condition number beyond [`MAX_CONDITION`]).
pub fn weighted_least_squares(
    w: &DMatrix<f64>,
    tau: &DVector<f64>,
) -> Result<Estimate, IdentifyError> {
    let samples = w.nrows() / 3;
    let r = w.ncols();
    let dof = samples as f64 - r as f64 / 3.0;
    let size = [0, 1, 2].map(|j| {
        tau.iter()
            .skip(j)
            .step_by(3)
            .map(|t| t.abs())
            .fold(0.0, f64::max)
    });
    if let Some(j) = size.iter().position(|s| *s == 0.0) {
        return Err(IdentifyError::Data(format!(
            "joint {}'s torques are all zero: a log holds the actuators' torques",
            j + 1
        )));
    }
    let first = solve(w, tau)?;
    let condition = first.condition;
    if condition > MAX_CONDITION {
        return Err(IdentifyError::Data(format!(
            "the log's motion does not excite every base parameter: the scaled base regressor's \
             condition number is {condition:.3e}, beyond {MAX_CONDITION:e}; move every axis, \
             faster and farther, for longer"
        )));
    }
    // Rows weighted by 1/sigma_j; a joint fitted exactly keeps a floor of its torques' size.
    let sigma = joint_sigma(w, tau, &first.p, dof);
    let scale = [0, 1, 2].map(|j| sigma[j].max(1e-12 * size[j]));
    let weighted_w = DMatrix::from_fn(w.nrows(), r, |i, j| w[(i, j)] / scale[i % 3]);
    let weighted_tau = DVector::from_fn(w.nrows(), |i, _| tau[i] / scale[i % 3]);
    let weighted = solve(&weighted_w, &weighted_tau)?;
    // Residual variance of the weighted problem (1 if the weights are right).
    let weighted_sigma = joint_sigma(&weighted_w, &weighted_tau, &weighted.p, dof);
    let variance = weighted_sigma.iter().map(|s| s * s).sum::<f64>() / 3.0;
    let sigma = DVector::from_fn(r, |k, _| (weighted.covariance[(k, k)] * variance).sqrt());
    Ok(Estimate {
        joint_sigma: joint_sigma(w, tau, &weighted.p, dof),
        values: weighted.p,
        sigma,
        condition,
        samples,
    })
}

/// The normalised RMS error of the torques `predicted` against `measured`, per joint:
/// `RMS(predicted − measured) / RMS(measured)` (rows `3k + j` are joint `j`'s).
pub fn nrmse(predicted: &DVector<f64>, measured: &DVector<f64>) -> [f64; 3] {
    [0, 1, 2].map(|j| {
        let (mut err, mut size) = (0.0, 0.0);
        for (p, m) in predicted.iter().zip(measured.iter()).skip(j).step_by(3) {
            err += (p - m) * (p - m);
            size += m * m;
        }
        if size > 0.0 {
            (err / size).sqrt()
        } else {
            f64::INFINITY
        }
    })
}
