//! The generated dynamics regressor of any model file: the parametric graph's `regressor`
//! (`rsp_runtime::regressor`, docs/model.md §11) with the model file's geometry, and its
//! base regressor, the parametric graph's `base_regressor` where it applies.

use rsp_runtime::generated::{Diagnostics, check_inputs, check_outputs, first_non_finite};
use rsp_runtime::regressor::{DynamicsRegressor, Regressor, regressor_from};
use rsp_runtime::{Limits, ModelError, Vec3};

use crate::base_parameters::BaseParameters;
use crate::params::{ModelParams, PARAMETER_COUNT, STANDARD_PARAMETERS};
use crate::shipped::ankle_3rcc_parametric as parametric;

/// The generated regressor with one robot's parameters (only its geometry, gravity and
/// Coulomb smoothing rate enter `Y`) and singularity thresholds.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedRegressor {
    p: [f64; PARAMETER_COUNT],
    limits: Limits,
}

impl GeneratedRegressor {
    /// The regressor of the robot `params`.
    pub fn new(params: &ModelParams) -> Self {
        Self {
            p: params.to_vector(),
            limits: params.limits,
        }
    }
}

impl DynamicsRegressor for GeneratedRegressor {
    fn regressor(&self, x: &Vec3, xdot: &Vec3, xddot: &Vec3) -> Result<Regressor, ModelError> {
        check_inputs(&self.limits, x, [("xdot", *xdot), ("xddot", *xddot)])?;
        let o = parametric::regressor(&(*x).into(), &(*xdot).into(), &(*xddot).into(), &self.p);
        let diagnostics = Diagnostics {
            reach_excess: o.reach_excess,
            j_theta: o.j_theta,
            j_x: o.j_x,
        };
        check_outputs(
            &self.limits,
            &diagnostics,
            first_non_finite(&[("y", &o.y[..])]),
        )?;
        Ok(regressor_from(&o.y))
    }
}

/// The base regressor of one robot, `Y_b(x, xdot, xddot)` with `tau = Y_b·pi_base`: column
/// `j` is base parameter `j`'s of the [`BaseParameters`] it serves.
///
/// Where those base parameters' leads are the emitted `base_regressor`'s columns (the
/// shipped model file's leads, which `rspm regen` found by the same analysis of the
/// numeric reference's regressor; every robot of that geometry has them), it evaluates
/// that function, which holds only their expressions; otherwise it takes the lead columns
/// of the full `Y` ([`BaseParameters::base_columns`]).
#[derive(Debug, Clone, PartialEq)]
pub struct BaseRegressor {
    regressor: GeneratedRegressor,
    base: BaseParameters,
    /// Per base parameter, its column of the emitted `y_base`; empty when the emitted
    /// columns are not these base parameters' leads.
    emitted: Vec<usize>,
}

/// The emitted base regressor's columns: the standard parameters they are the leads of, by
/// name, in the order of its output `y_base`.
pub const EMITTED_COLUMNS: &[&str] = &parametric::BaseRegressorOutputs::<f64>::Y_BASE_COLUMNS;

impl BaseRegressor {
    /// The base regressor of the robot `params` for its base parameters `base` (found
    /// from its own regressor).
    pub fn new(params: &ModelParams, base: &BaseParameters) -> Self {
        let emitted_leads: Vec<Option<usize>> = EMITTED_COLUMNS
            .iter()
            .map(|name| STANDARD_PARAMETERS.iter().position(|s| s == name))
            .collect();
        let emitted = if base.len() == EMITTED_COLUMNS.len() {
            base.parameters
                .iter()
                .map(|b| emitted_leads.iter().position(|e| *e == Some(b.lead)))
                .collect::<Option<Vec<usize>>>()
                .unwrap_or_default()
        } else {
            Vec::new()
        };
        Self {
            regressor: GeneratedRegressor::new(params),
            base: base.clone(),
            emitted,
        }
    }

    /// The base parameters it serves.
    pub fn base(&self) -> &BaseParameters {
        &self.base
    }

    /// Whether it evaluates the emitted `base_regressor` (else the full `Y`).
    pub fn is_emitted(&self) -> bool {
        !self.emitted.is_empty()
    }

    /// `Y_b` at the pose `x` [rad], the rates `xdot` [rad/s] and the accelerations
    /// `xddot` [rad/s²], written into `out` as [`BaseParameters::base_columns`] writes it
    /// (3 rows, column-major: `out[3 j + i]` is row `i` of base parameter `j`). `out` must
    /// hold `3 · self.base().len()` entries; the rest is left as is.
    ///
    /// # Errors
    /// As [`GeneratedRegressor`]'s.
    pub fn evaluate(
        &self,
        x: &Vec3,
        xdot: &Vec3,
        xddot: &Vec3,
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        if self.emitted.is_empty() {
            let y = self.regressor.regressor(x, xdot, xddot)?;
            self.base.base_columns(&y, out);
            return Ok(());
        }
        let limits = &self.regressor.limits;
        check_inputs(limits, x, [("xdot", *xdot), ("xddot", *xddot)])?;
        let o = parametric::base_regressor(
            &(*x).into(),
            &(*xdot).into(),
            &(*xddot).into(),
            &self.regressor.p,
        );
        check_outputs(
            limits,
            &Diagnostics {
                reach_excess: o.reach_excess,
                j_theta: o.j_theta,
                j_x: o.j_x,
            },
            first_non_finite(&[("y_base", &o.y_base[..])]),
        )?;
        for (chunk, j) in out.chunks_exact_mut(3).zip(&self.emitted) {
            if let Some(column) = o.y_base.get(3 * j..3 * j + 3) {
                chunk.copy_from_slice(column);
            }
        }
        Ok(())
    }

    /// The torques `Y_b·pi_base` [N·m] of the base regressor `columns` (as
    /// [`BaseRegressor::evaluate`] writes it) and the base parameters' values `pi_base`.
    pub fn torque(columns: &[f64], pi_base: &[f64]) -> Vec3 {
        columns
            .chunks_exact(3)
            .zip(pi_base)
            .fold(Vec3::zeros(), |tau, (c, v)| {
                tau + Vec3::from_column_slice(c) * *v
            })
    }
}
