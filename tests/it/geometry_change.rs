//! A geometry change end to end: `tests/fixtures/geometry-change/` holds a copy of the
//! default model with alpha1 and gamma changed and the graphs `rspm regen` made of it
//! (`rspm/tests/it/regen.rs` and CI's drift check regenerate them and require them unchanged).
//! Here they are compiled through the `model!` macro and checked against the numeric
//! reference loaded from the same model file.

use rsp_test_support as common;

use common::*;
use rsp_model::NumericModel;
use rsp_runtime::Model;
use sha2::{Digest, Sha256};

mod changed {
    rsp_gen_macros::model!(
        "tests/fixtures/geometry-change/ankle-3rcc-changed.json",
        model_interface = true
    );
}

mod changed_parametric {
    rsp_gen_macros::model!(
        "tests/fixtures/geometry-change/ankle-3rcc-changed.parametric.json",
        model_interface = true
    );
}

const MODEL: &str = "tests/fixtures/geometry-change/ankle-3rcc-changed.toml";

fn rel(a: &nalgebra::Matrix3<f64>, b: &nalgebra::Matrix3<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

#[test]
fn the_graphs_come_from_the_changed_model_file() {
    let bytes = std::fs::read(root().join(MODEL)).unwrap();
    let sha: String = Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert!(
        changed::PROVENANCE.contains(&sha),
        "{}",
        changed::PROVENANCE
    );
    assert!(changed_parametric::PROVENANCE.contains(&sha));
    assert_eq!(changed::MODEL_NAME, "ankle-3rcc-changed");
}

#[test]
fn the_macro_compiled_model_matches_the_reference_and_differs_from_the_default() {
    let params = rsp_model::model_file::load(root().join(MODEL)).unwrap();
    let numeric = NumericModel::new(params.clone());
    let baked = changed::model();
    let parametric = changed_parametric::model(params.to_vector(), params.limits);
    let default = rsp_model::shipped::ankle_3rcc::model();
    let mut rng = rng(40);
    let (mut worst, mut compared, mut min_difference) = (0.0f64, 0, f64::INFINITY);
    for _ in 0..2_000 {
        let x = random_pose(&mut rng);
        let xdot = random_rate(&mut rng, 2.0);
        let Ok(tn) = numeric.terms(&x, &xdot) else {
            continue;
        };
        compared += 1;
        for generated in [&baked as &dyn Model, &parametric] {
            let tg = generated.terms(&x, &xdot).unwrap();
            worst = worst
                .max(rel(&tg.h, &tn.h))
                .max((tg.c_xdot - tn.c_xdot).amax() / tn.c_xdot.amax())
                .max((tg.g - tn.g).amax() / tn.g.amax())
                .max((tg.hdot_xdot - tn.hdot_xdot).amax() / tn.hdot_xdot.amax())
                .max(rel(&tg.j_sigma, &tn.j_sigma));
        }
        let kg = baked.kinematics(&x).unwrap();
        let kn = numeric.kinematics(&x).unwrap();
        worst = worst.max((kg.theta - kn.theta).amax());
        let td = default.terms(&x, &xdot).unwrap();
        min_difference = min_difference.min(rel(&td.h, &tn.h));
    }
    eprintln!(
        "{compared} states: max relative error {worst:.2e}; H differs from the default robot's by at least {min_difference:.2e}"
    );
    assert_eq!(
        compared, 2000,
        "every state is reachable on the changed robot"
    );
    // A few times the measured 8.5e-15.
    assert!(worst < 5e-14, "{worst:e}");
    assert!(min_difference > 1e-3);
}
