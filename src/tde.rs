//! Time-delay estimation's stability condition (spec §8): with a constant `Mbar`, TDE is
//! stable when `|I − H⁻¹ Mbar|₂ < 1` (largest singular value) for the plant's inertia `H`
//! over the workspace. Used by `rspm reproduce` to show why `Mbar` is what it is, and by
//! `tests/tde_stability.rs`.

use rsp_runtime::{Mat3, Model, ModelError, Vec3};

use crate::NumericModel;
use crate::params::ModelParams;

/// The half-widths of spec §4's workspace box [rad].
pub fn workspace() -> Vec3 {
    Vec3::new(30f64, 40.0, 20.0).map(f64::to_radians)
}

/// A grid over the workspace box with `step_deg` spacing, faces and corners included
/// (TDE's worst poses are at corners): 13 × 17 × 9 = 1,989 poses at 5°.
pub fn workspace_grid(step_deg: f64) -> Vec<Vec3> {
    let half = workspace();
    let steps = half.map(|h| (h.to_degrees() / step_deg).round().max(1.0) as usize);
    let mut grid = Vec::with_capacity((2 * steps.x + 1) * (2 * steps.y + 1) * (2 * steps.z + 1));
    for i in 0..=2 * steps.x {
        for j in 0..=2 * steps.y {
            for k in 0..=2 * steps.z {
                let x = Vec3::new(i as f64, j as f64, k as f64)
                    .zip_map(&steps, |n, s| n / s as f64 - 1.0)
                    .component_mul(&half);
                grid.push(x);
            }
        }
    }
    grid
}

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
