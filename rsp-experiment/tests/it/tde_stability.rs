//! Time-delay estimation's stability condition (docs/model.md §8): with `Mbar = c·Ĥ(home)`, `Ĥ`
//! the controller's model, `|I − H⁻¹ Mbar|₂ < 1` for the plant's `H` over the workspace,
//! for the nominal controller model and for both uncertainty bounds.

use rsp_test_support as common;

use common::*;
use rsp_model::NumericModel;
use rsp_model::tde_stability;
use rsp_runtime::control::mbar_at_home;
use rsp_runtime::{Mat3, Vec3};

/// The candidates measured.
const SCALES: [f64; 15] = [
    0.05, 0.06, 0.07, 0.08, 0.09, 0.1, 0.12, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0,
];

/// The controller's models: nominal, upper bound (inertia ×1.3, kinematics ×1.15) and
/// lower bound (×0.7, ×0.85), docs/model.md §8.
fn controller_models() -> [(&'static str, NumericModel); 3] {
    PAPER_BOUNDS.map(|(label, inertia, kinematic)| {
        (label, NumericModel::new(perturbed(inertia, kinematic)))
    })
}

/// The plant's `H` at the poses of a 5° grid over the workspace (1,989 poses, corners and
/// faces included: the worst values are at corners) and at 300 seeded uniform poses,
/// returned apart.
fn plant_inertias() -> (Vec<Mat3>, Vec<Mat3>) {
    let plant = default_model().params().clone();
    let mut rng = rng(1);
    let random: Vec<Vec3> = (0..300).map(|_| random_pose(&mut rng)).collect();
    (
        tde_stability::inertias(&plant, &rsp_model::workspace_box::grid(5.0)).unwrap(),
        tde_stability::inertias(&plant, &random).unwrap(),
    )
}

/// `max over poses of |I − H⁻¹ Mbar|₂` (largest singular value).
fn worst<'a>(inertias: impl IntoIterator<Item = &'a Mat3>, mbar: &Mat3) -> f64 {
    let all: Vec<Mat3> = inertias.into_iter().copied().collect();
    tde_stability::worst(&all, mbar)
}

/// A regression check of this project's choice of `Mbar` (the condition itself is computed,
/// but only for the scale chosen here).
#[test]
fn regression_tde_is_stable_over_the_workspace_with_the_chosen_mbar_for_every_controller_model() {
    let (grid, random) = plant_inertias();
    let all: Vec<Mat3> = grid.iter().chain(&random).copied().collect();
    let models = controller_models();
    eprintln!(
        "worst |I - H^-1 Mbar|_2, Mbar = c·Ĥ(home), over {} grid and {} random plant poses",
        grid.len(),
        random.len()
    );
    eprintln!(
        "c     | nominal upper   lower   | nominal, 300 random only | c·diag(Ĥ(home)), nominal"
    );
    let mut worst_of_three = Vec::new();
    for c in SCALES {
        let row: Vec<f64> = models
            .iter()
            .map(|(_, m)| worst(&all, &mbar_at_home(m, c).unwrap()))
            .collect();
        let nominal = mbar_at_home(&models[0].1, c).unwrap();
        let diagonal = Mat3::from_diagonal(&nominal.diagonal());
        eprintln!(
            "{c:<5} | {:.4}  {:.4}  {:.4}  | {:.4}                   | {:.4}",
            row[0],
            row[1],
            row[2],
            worst(&random, &nominal),
            worst(&all, &diagonal)
        );
        worst_of_three.push((c, row.iter().copied().fold(0.0, f64::max)));
    }
    // The shipped c has the widest margin over the three models (ties within 1e-4 count
    // alike: 0.07 and 0.08 tie at the upper bound's 0.9936).
    let best = worst_of_three
        .iter()
        .map(|(_, w)| *w)
        .fold(f64::INFINITY, f64::min);
    let shipped = rsp_experiment::scenario::load(root().join("scenarios/table4-upper.toml"))
        .unwrap()
        .gains
        .mbar_scale;
    let (_, at_shipped) = worst_of_three
        .iter()
        .find(|(c, _)| *c == shipped)
        .copied()
        .unwrap();
    assert!(
        at_shipped <= best + 1e-4,
        "c = {shipped}: {at_shipped} against the best {best}"
    );
    // The Mbar the shipped scenarios give SMC + TDE: the nominal model (ideal case), the
    // upper and the lower bound.
    for name in ["ideal-dfpf", "table4-upper", "table4-lower"] {
        let s =
            rsp_experiment::scenario::load(root().join(format!("scenarios/{name}.toml"))).unwrap();
        let w = worst(&all, &s.gains.smc_tde.mbar);
        eprintln!("{name}: c = {}, worst {w:.4}", s.gains.mbar_scale);
        assert!(w < 1.0, "{name}: |I - H^-1 Mbar|_2 reaches {w}");
    }
}

#[test]
fn a_diagonal_mbar_violates_the_condition() {
    // docs/model.md §8: Mbar = c·diag(Ĥ(home)) is never stable on this robot.
    let (grid, _) = plant_inertias();
    let home = mbar_at_home(&controller_models()[0].1, 1.0).unwrap();
    for c in SCALES {
        let w = worst(&grid, &Mat3::from_diagonal(&(home.diagonal() * c)));
        assert!(w > 1.0, "c = {c}: {w}");
    }
}
