//! The base parameters: the combinations of the standard parameters that the actuator
//! torques determine (docs/model.md §11).
//!
//! Joint torques do not determine every standard parameter: a mass acts only through its
//! body's first moment and inertia about O, a proximal link turns about its actuated axis
//! alone, and the three limbs share their bodies. The regressor `Y` stacked over seeded
//! states, `W`, has the same null space as `Y` at every state (for enough states), and a
//! QR decomposition with column pivoting of `W` (Businger and Golub: at each step the
//! column of the largest remaining norm) splits its columns into `r` independent ones and
//! the rest:
//!
//! ```text
//! W P = Q [R11 R12],   pi_base = pi_independent + beta pi_dependent,   beta = R11⁻¹ R12,
//!         [ 0   0 ]    tau = W_independent · pi_base
//! ```
//!
//! The decision rests on three tolerances, stated as constants: a column whose norm is
//! below [`ZERO_COLUMN`] of the largest is zero by the mechanism's structure (it is
//! rounding); after scaling every other column to unit norm, the rank is the number of
//! pivots `|R_kk|` above [`RANK_TOLERANCE`]. Which columns lead is decided by the pivoting,
//! with norms within [`PIVOT_TIE`] of each other a tie that the first standard parameter
//! wins, so that the choice does not rest on rounding. The scaling makes the decision independent
//! of units. nalgebra's `ColPivQR` pivots on the largest entry rather than the largest
//! column norm, which is not rank-revealing, so the decomposition is done here (a few
//! dozen lines of Householder reflections).

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rsp_runtime::regressor::{DynamicsRegressor, Regressor, StandardParameters};
use rsp_runtime::{ModelError, Vec3};

use crate::params::STANDARD_PARAMETERS;

/// A column of the stacked regressor with a norm below this fraction of the largest
/// column's is structurally zero (rounding, 1e-16 relative, where the mechanism makes it
/// exactly zero).
pub const ZERO_COLUMN: f64 = 1e-10;

/// After every column is scaled to unit norm, a pivot `|R_kk|` at or below this is a
/// dependent column.
pub const RANK_TOLERANCE: f64 = 1e-8;

/// Remaining column norms within this fraction of the largest tie, and the tie goes to the
/// first standard parameter: the mechanism makes many norms equal (its three limbs share
/// their bodies), and rounding (1e-16 relative) would otherwise decide between equal
/// norms, so that two regressors agreeing to rounding could name different leads (a norm
/// within rounding of the tie's edge could still fall either way).
pub const PIVOT_TIE: f64 = 1e-9;

/// Where and how densely the analysis samples the state space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Number of seeded states (three rows of `W` each).
    pub states: usize,
    /// Half-widths of the box of poses [rad].
    pub pose: Vec3,
    /// Largest rate per axis [rad/s].
    pub rate: f64,
    /// Largest acceleration per axis [rad/s²].
    pub acceleration: f64,
    /// The generator's seed.
    pub seed: u64,
}

impl Sampling {
    /// The default number of states.
    pub const DEFAULT_STATES: u32 = 200;
}

impl Default for Sampling {
    /// [`Sampling::DEFAULT_STATES`] states in the workspace box (docs/model.md §9), rates
    /// to 2 rad/s, accelerations to 20 rad/s², seed 1.
    fn default() -> Self {
        Self {
            states: Self::DEFAULT_STATES as usize,
            pose: crate::workspace_box::half_widths(),
            rate: 2.0,
            acceleration: 20.0,
            seed: 1,
        }
    }
}

/// One base parameter: a standard parameter plus a combination of dependent ones.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseParameter {
    /// The independent standard parameter it is named after (index into
    /// [`STANDARD_PARAMETERS`]).
    pub lead: usize,
    /// The dependent standard parameters it absorbs, each `(index, coefficient)`; a
    /// coefficient's unit is the lead's over the dependent's.
    pub terms: Vec<(usize, f64)>,
}

/// Why no base parameters could be found.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BaseError {
    /// Too few states were accepted by the model to determine the rank.
    #[error(
        "{accepted} of {asked} sampled states are inside the model's workspace, fewer than the \
         {needed} needed for {columns} columns: sample a smaller box"
    )]
    TooFewStates {
        /// States asked for.
        asked: usize,
        /// States the model evaluated.
        accepted: usize,
        /// The least number that determines the rank.
        needed: usize,
        /// The regressor's columns.
        columns: usize,
    },
    /// The model failed otherwise than by refusing a pose.
    #[error("the regressor failed: {0}")]
    Model(#[from] ModelError),
}

/// The base parameters of one robot.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseParameters {
    /// The base parameters, in pivot order (best determined first).
    pub parameters: Vec<BaseParameter>,
    /// The standard parameters that the torques do not determine at all (zero columns).
    pub unidentifiable: Vec<usize>,
    /// Every pivot `|R_kk|` of the scaled decomposition, in pivot order: the first
    /// `parameters.len()` above [`RANK_TOLERANCE`], the rest at or below it.
    pub pivots: Vec<f64>,
    /// The states evaluated.
    pub states: usize,
}

impl BaseParameters {
    /// The base parameters of the robot whose regressor is `regressor`, from the states
    /// of `sampling` (those the model refuses are skipped).
    ///
    /// # Errors
    /// Fewer accepted states than columns, or a regressor failure that is not a refused
    /// pose.
    pub fn of(regressor: &impl DynamicsRegressor, sampling: &Sampling) -> Result<Self, BaseError> {
        let (w, states) = stacked(regressor, sampling)?;
        Ok(Self::of_stacked(&w, states))
    }

    /// The base parameters of the stacked regressor `w` (3 rows per state, one column per
    /// standard parameter, as [`BaseParameters::of`] stacks them) of `states` states; the
    /// columns are any parameters', named as [`STANDARD_PARAMETERS`] only by
    /// [`BaseParameters::formulas`].
    pub fn of_stacked(w: &DMatrix<f64>, states: usize) -> Self {
        let norms: Vec<f64> = w.column_iter().map(|c| c.norm()).collect();
        let largest = norms.iter().copied().fold(0.0, f64::max);
        let (live, unidentifiable): (Vec<usize>, Vec<usize>) =
            (0..w.ncols()).partition(|&k| norms[k] > ZERO_COLUMN * largest);
        let scaled = DMatrix::from_fn(w.nrows(), live.len(), |i, j| {
            w[(i, live[j])] / norms[live[j]]
        });
        let (order, r) = pivoted_qr(scaled);
        let pivots: Vec<f64> = (0..order.len()).map(|k| r[(k, k)].abs()).collect();
        let rank = pivots.iter().take_while(|p| **p > RANK_TOLERANCE).count();
        // beta = R11⁻¹ R12 in scaled columns, then back: D_i⁻¹ beta D_d.
        let r11 = r.view((0, 0), (rank, rank)).into_owned();
        let r12 = r.view((0, rank), (rank, order.len() - rank)).into_owned();
        let beta = r11
            .solve_upper_triangular(&r12)
            .unwrap_or_else(|| DMatrix::zeros(rank, order.len() - rank));
        let column = |k: usize| live[order[k]];
        let parameters = (0..rank)
            .map(|i| {
                let lead = column(i);
                // A coefficient at rounding's size in scaled columns is no term.
                let terms = (rank..order.len())
                    .filter(|j| beta[(i, j - rank)].abs() > RANK_TOLERANCE)
                    .map(|j| {
                        let dependent = column(j);
                        (
                            dependent,
                            beta[(i, j - rank)] * norms[dependent] / norms[lead],
                        )
                    })
                    .collect();
                BaseParameter { lead, terms }
            })
            .collect();
        Self {
            parameters,
            unidentifiable,
            pivots,
            states,
        }
    }

    /// The number of base parameters.
    pub fn len(&self) -> usize {
        self.parameters.len()
    }

    /// Whether there are none (never for a robot with a body).
    pub fn is_empty(&self) -> bool {
        self.parameters.is_empty()
    }

    /// The base parameters' indices in the order of their leads among the standard
    /// parameters (each body's together), for tables.
    pub fn by_lead(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.sort_by_key(|&i| self.parameters[i].lead);
        order
    }

    /// The base parameters' values for the standard parameters `pi`.
    pub fn values(&self, pi: &StandardParameters) -> DVector<f64> {
        DVector::from_iterator(
            self.len(),
            self.parameters
                .iter()
                .map(|b| pi[b.lead] + b.terms.iter().map(|(k, c)| c * pi[*k]).sum::<f64>()),
        )
    }

    /// The base regressor at one state: `y`'s independent columns, in the parameters'
    /// order, written into `out` (3 rows, column-major: `out[3 j + i]` is row `i` of base
    /// parameter `j`). `out` must hold `3 · self.len()` entries; the rest is left as is.
    pub fn base_columns(&self, y: &Regressor, out: &mut [f64]) {
        for (chunk, b) in out.chunks_exact_mut(3).zip(&self.parameters) {
            chunk.copy_from_slice(y.column(b.lead).as_slice());
        }
    }

    /// Each base parameter as a formula in the standard parameters' names, e.g.
    /// `distal.inertia_o.xx + 1 distal.inertia_o.yy`, coefficients to 6 significant
    /// digits.
    pub fn formulas(&self) -> Vec<String> {
        self.parameters
            .iter()
            .map(|b| {
                let mut s = STANDARD_PARAMETERS[b.lead].to_owned();
                for (k, c) in &b.terms {
                    let sign = if *c < 0.0 { '-' } else { '+' };
                    s.push_str(&format!(
                        " {sign} {} {}",
                        sig6(c.abs()),
                        STANDARD_PARAMETERS[*k]
                    ));
                }
                s
            })
            .collect()
    }
}

/// `v` to 6 significant digits without trailing zeros (`1`, `0.5`, `0.0123457`).
fn sig6(v: f64) -> String {
    let digits = 5 - v.abs().log10().floor().clamp(-20.0, 5.0) as i32;
    let s = format!("{v:.*}", digits.max(0) as usize);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// `W`, the regressor stacked over the seeded states of `sampling` the model accepts,
/// and their number.
fn stacked(
    regressor: &impl DynamicsRegressor,
    sampling: &Sampling,
) -> Result<(DMatrix<f64>, usize), BaseError> {
    let mut rng = ChaCha8Rng::seed_from_u64(sampling.seed);
    let mut blocks = Vec::with_capacity(sampling.states);
    for _ in 0..sampling.states {
        let x = sampling.pose.map(|h| rng.random_range(-h..=h));
        let xdot = Vec3::from_fn(|_, _| rng.random_range(-sampling.rate..=sampling.rate));
        let a = sampling.acceleration;
        let xddot = Vec3::from_fn(|_, _| rng.random_range(-a..=a));
        match regressor.regressor(&x, &xdot, &xddot) {
            Ok(y) => blocks.push(y),
            Err(ModelError::Unreachable { .. } | ModelError::Singular { .. }) => {}
            Err(e) => return Err(e.into()),
        }
    }
    let columns = rsp_runtime::regressor::STANDARD_PARAMETER_COUNT;
    // Three rows a state: enough states to make W at least square, twice over.
    let needed = (2 * columns).div_ceil(3);
    if blocks.len() < needed {
        return Err(BaseError::TooFewStates {
            asked: sampling.states,
            accepted: blocks.len(),
            needed,
            columns,
        });
    }
    let w = DMatrix::from_fn(3 * blocks.len(), columns, |i, j| blocks[i / 3][(i % 3, j)]);
    Ok((w, blocks.len()))
}

/// QR with column pivoting by the largest remaining column norm (Householder): the
/// column order and `R` (the top `min(rows, cols)` rows).
fn pivoted_qr(mut a: DMatrix<f64>) -> (Vec<usize>, DMatrix<f64>) {
    let (m, n) = a.shape();
    let steps = m.min(n);
    let mut order: Vec<usize> = (0..n).collect();
    for k in 0..steps {
        // The remaining column of the largest norm, recomputed (no downdating); of those
        // tied with it, the first standard parameter's.
        let norms: Vec<(usize, f64)> = (k..n)
            .map(|i| (i, a.view((k, i), (m - k, 1)).norm()))
            .collect();
        let largest = norms.iter().map(|(_, v)| *v).fold(0.0, f64::max);
        let best = norms
            .iter()
            .filter(|(_, v)| *v >= (1.0 - PIVOT_TIE) * largest)
            .min_by_key(|(i, _)| order[*i])
            .map_or(k, |(i, _)| *i);
        a.swap_columns(k, best);
        order.swap(k, best);
        let x = a.view((k, k), (m - k, 1)).into_owned();
        let norm = x.norm();
        if norm == 0.0 {
            continue;
        }
        let alpha = if x[0] > 0.0 { -norm } else { norm };
        let mut v = x;
        v[0] -= alpha;
        let v_norm = v.norm();
        if v_norm == 0.0 {
            continue;
        }
        v /= v_norm;
        let mut rest = a.view_mut((k, k), (m - k, n - k));
        let projection = v.transpose() * &rest;
        rest -= &v * projection * 2.0;
    }
    let r = a.rows(0, steps).upper_triangle();
    (order, r)
}
