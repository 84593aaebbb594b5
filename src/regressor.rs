//! The generated dynamics regressor of any model file: the parametric graph's `regressor`
//! (`rsp_runtime::regressor`, docs/model.md §11) with the model file's geometry.

use rsp_runtime::generated::{Diagnostics, check_inputs, check_outputs, first_non_finite};
use rsp_runtime::regressor::{DynamicsRegressor, Regressor, regressor_from};
use rsp_runtime::{Limits, ModelError, Vec3};

use crate::params::{ModelParams, PARAMETER_COUNT};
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
