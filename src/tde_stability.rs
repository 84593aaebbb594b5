//! Time-delay estimation's stability condition (docs/model.md §8): with a constant `Mbar`, TDE is
//! stable when `|I − H⁻¹ Mbar|₂ < 1` (largest singular value) for the plant's inertia `H`
//! over the workspace. Used by `rspm reproduce` to show why `Mbar` is what it is, and by
//! `rsp-experiment/tests/it/tde_stability.rs`.

use rsp_runtime::{Mat3, Model, ModelError, Vec3};

use crate::NumericModel;
use crate::params::ModelParams;

/// The plant's `H` [kg·m²] at `poses` (the numeric reference).
pub fn inertias(plant: &ModelParams, poses: &[Vec3]) -> Result<Vec<Mat3>, ModelError> {
    let model = NumericModel::new(plant.clone());
    poses
        .iter()
        .map(|x| model.dynamics(x, &Vec3::zeros()).map(|d| d.h))
        .collect()
}

/// `max over the inertias of |I − H⁻¹ Mbar|₂`; infinite if an `H` is singular.
pub fn worst(inertias: &[Mat3], mbar: &Mat3) -> f64 {
    inertias
        .iter()
        .map(|h| {
            h.try_inverse().map_or(f64::INFINITY, |inverse| {
                (Mat3::identity() - inverse * mbar).singular_values().max()
            })
        })
        .fold(0.0, f64::max)
}
