//! The workspace box of docs/model.md §4, `|phi| ≤ 30°, |theta| ≤ 40°, |psi| ≤ 20°`: the poses
//! the default robot is checked, benchmarked and tuned over (a scenario file names its own
//! box for its motion, `docs/scenario-file.md`).

use rsp_runtime::Vec3;

/// The box's half-widths [deg], the edge where the spec states them.
pub const HALF_WIDTHS_DEG: [f64; 3] = [30.0, 40.0, 20.0];

/// The box's half-widths [rad].
pub fn half_widths() -> Vec3 {
    Vec3::from(HALF_WIDTHS_DEG).map(f64::to_radians)
}

/// A grid over the box with `step_deg` [deg] spacing, faces and corners included (TDE's
/// worst poses are at corners): 13 × 17 × 9 = 1,989 poses at 5°.
pub fn grid(step_deg: f64) -> Vec<Vec3> {
    let half = half_widths();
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
