//! The workspace box's grid (`rsp_model::workspace_box`).

use rsp_model::rsp_runtime::Vec3;
use rsp_model::workspace_box::{grid, half_widths};

#[test]
fn the_grid_spans_the_box_with_its_corners() {
    let g = grid(5.0);
    assert_eq!(g.len(), 13 * 17 * 9);
    let half = half_widths();
    assert!(
        g.iter()
            .all(|x| (0..3).all(|i| x[i].abs() <= half[i] * (1.0 + 1e-15)))
    );
    assert!(g.contains(&-half) && g.contains(&half) && g.contains(&Vec3::zeros()));
}
