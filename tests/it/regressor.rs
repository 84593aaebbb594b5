//! The dynamics regressor (docs/model.md §11) against independent truths: the generated
//! and the numeric reference's own regressor times the standard parameters against each
//! model's `H·xddot + C·xdot + G + F(thetadot)`, the two regressors against each other,
//! and the plant's forward dynamics with joint friction.

use rsp_test_support as common;

use common::*;
use nalgebra::Vector3;
use rsp_model::NumericModel;
use rsp_model::base_parameters::{BaseParameters, Sampling};
use rsp_model::params::{JointFriction, ModelParams, STANDARD_PARAMETERS};
use rsp_model::regressor::{BaseRegressor, GeneratedRegressor};
use rsp_runtime::regressor::{DynamicsRegressor, Regressor};
use rsp_runtime::{Model, ModelError, Vec3};

/// Seeded states per robot.
const STATES: usize = 10_000;

/// Joint friction unlike zero in every coefficient.
fn with_friction(mut params: ModelParams) -> ModelParams {
    params.friction = JointFriction {
        viscous: Vector3::new(0.021, 0.034, 0.027),
        coulomb: Vector3::new(0.052, 0.047, 0.061),
        coulomb_rate: 0.02,
    };
    params
}

/// The default robot, the paper's upper corner and the default robot with friction.
fn robots() -> [(&'static str, ModelParams); 3] {
    let default = default_model().params().clone();
    [
        ("default", default.clone()),
        ("upper corner", perturbed(1.3, 1.15)),
        ("with friction", with_friction(default)),
    ]
}

/// A seeded state: pose in the workspace, rates to 3 rad/s, accelerations to 30 rad/s².
fn state(rng: &mut rand_chacha::ChaCha8Rng) -> (Vec3, Vec3, Vec3) {
    (
        random_pose(rng),
        random_rate(rng, 3.0),
        random_rate(rng, 30.0),
    )
}

/// `H·xddot + C·xdot + G + F(J_sigma·xdot)` of `model` with the friction `friction`, and
/// the size of its largest term (the scale of a relative error).
fn torque(
    model: &impl Model,
    friction: &JointFriction,
    (x, xdot, xddot): (&Vec3, &Vec3, &Vec3),
) -> (Vec3, f64) {
    let t = model.terms(x, xdot).unwrap();
    let parts = [
        t.h * xddot,
        t.c_xdot,
        t.g,
        friction.torque(&(t.j_sigma * xdot)),
    ];
    let scale = parts.iter().map(|p| p.amax()).fold(0.0, f64::max);
    (parts.iter().sum(), scale)
}

#[test]
fn y_times_pi_is_each_models_torque_and_the_two_regressors_agree() {
    for (seed, (name, params)) in (40..).zip(robots()) {
        let pi = params.standard_parameters();
        let generated = GeneratedRegressor::new(&params);
        let model = rsp_model::shipped::parametric(&params);
        let numeric = NumericModel::new(params.clone());
        let mut rng = rng(seed);
        let (mut generated_err, mut numeric_err, mut between) = (0.0f64, 0.0f64, 0.0f64);
        let mut refused = 0;
        for _ in 0..STATES {
            let (x, xdot, xddot) = state(&mut rng);
            let s = (&x, &xdot, &xddot);
            // The upper corner's workspace is smaller than the box: both refuse alike.
            let (y, y_ref) = match (
                generated.regressor(&x, &xdot, &xddot),
                numeric.regressor(&x, &xdot, &xddot),
            ) {
                (Ok(y), Ok(y_ref)) => (y, y_ref),
                (Err(a), Err(b)) if std::mem::discriminant(&a) == std::mem::discriminant(&b) => {
                    refused += 1;
                    continue;
                }
                (a, b) => panic!("{name} at {x:?}: {a:?} against {b:?}"),
            };
            let (tau, scale) = torque(&model, &params.friction, s);
            let (tau_ref, scale_ref) = torque(&numeric, &params.friction, s);
            generated_err = generated_err.max((y * pi - tau).amax() / scale);
            numeric_err = numeric_err.max((y_ref * pi - tau_ref).amax() / scale_ref);
            between = between.max(column_error(&y, &y_ref));
        }
        eprintln!(
            "{name} ({} states, {refused} refused): |Y pi - tau| / |tau's largest term|: \
             generated {generated_err:.2e}, numeric {numeric_err:.2e}; generated against \
             numeric Y, per column {between:.2e}",
            STATES - refused
        );
        assert!(refused < STATES / 10, "{name}: {refused} states refused");
        assert!(
            generated_err <= 1e-12,
            "{name}: generated {generated_err:e}"
        );
        assert!(numeric_err <= 1e-12, "{name}: numeric {numeric_err:e}");
        assert!(
            between <= 1e-12,
            "{name}: the regressors differ by {between:e}"
        );
    }
}

/// The largest difference of a column of `a` from `b`'s, relative to `b`'s column, or to
/// a hundredth of `b`'s largest entry for a column below it: some columns are zero by
/// the mechanism's structure (a proximal link turns about `u` alone, so only its moment
/// about `u` acts), exactly in the compact route and to rounding in the reference's.
fn column_error(a: &Regressor, b: &Regressor) -> f64 {
    let floor = 1e-2 * b.amax();
    a.column_iter()
        .zip(b.column_iter())
        .map(|(a, b)| (a - b).amax() / b.amax().max(floor))
        .fold(0.0, f64::max)
}

#[test]
fn masses_alone_leave_no_trace_in_the_torques() {
    // Every body turns about O: its mass acts only through its first moment and its
    // inertia about O, so the mass columns are zero at every state.
    let params = default_model().params().clone();
    let generated = GeneratedRegressor::new(&params);
    let mut rng = rng(47);
    for _ in 0..100 {
        let (x, xdot, xddot) = state(&mut rng);
        let y = generated.regressor(&x, &xdot, &xddot).unwrap();
        for (k, name) in STANDARD_PARAMETERS.iter().enumerate() {
            if name.ends_with(".mass") {
                assert_eq!(y.column(k).amax(), 0.0, "{name}");
            }
        }
    }
}

#[test]
fn the_plant_with_friction_is_the_reference_and_y_pi_gives_back_its_torques() {
    // The generated forward dynamics with joint friction against the numeric reference's,
    // and the regressor at the plant's own acceleration returns the torques it was given.
    let params = with_friction(perturbed(1.3, 1.15));
    let pi = params.standard_parameters();
    let generated = rsp_model::shipped::parametric(&params);
    let numeric = NumericModel::new(params.clone());
    let regressor = GeneratedRegressor::new(&params);
    let mut rng = rng(48);
    let (mut plant_err, mut round_trip) = (0.0f64, 0.0f64);
    for _ in 0..2000 {
        let x = random_pose(&mut rng);
        let xdot = random_rate(&mut rng, 3.0);
        let tau = random_rate(&mut rng, 2.0);
        let zero = Vec3::zeros();
        let (a, b) = match (
            generated.forward_dynamics(&x, &xdot, &tau, &zero),
            numeric.forward_dynamics(&x, &xdot, &tau, &zero),
        ) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(a), Err(b)) if std::mem::discriminant(&a) == std::mem::discriminant(&b) => {
                continue;
            }
            (a, b) => panic!("at {x:?}: {a:?} against {b:?}"),
        };
        plant_err = plant_err.max(rel_err(&a.xddot, &b.xddot, 1.0));
        let y = regressor.regressor(&x, &xdot, &a.xddot).unwrap();
        round_trip = round_trip.max((y * pi - tau).amax() / tau.amax());
    }
    eprintln!("with friction: plant {plant_err:.2e}, Y pi against tau {round_trip:.2e}");
    assert!(plant_err < 1e-10, "{plant_err:e}");
    assert!(round_trip < 1e-10, "{round_trip:e}");
    // The friction is there: without it the same torques accelerate otherwise.
    let frictionless = rsp_model::shipped::parametric(&perturbed(1.3, 1.15));
    let (x, xdot, tau) = (
        Vec3::new(0.1, -0.2, 0.05),
        Vec3::new(1.0, -0.5, 0.8),
        Vec3::zeros(),
    );
    let with = generated
        .forward_dynamics(&x, &xdot, &tau, &Vec3::zeros())
        .unwrap();
    let without = frictionless
        .forward_dynamics(&x, &xdot, &tau, &Vec3::zeros())
        .unwrap();
    assert!(
        (with.xddot - without.xddot).amax() > 1.0,
        "{:?}",
        with.xddot - without.xddot
    );
}

#[test]
fn bad_states_are_errors_not_numbers() {
    let params = default_model().params().clone();
    let generated = GeneratedRegressor::new(&params);
    let numeric = NumericModel::new(params);
    let ok = Vec3::new(0.1, 0.1, 0.1);
    let nan = Vec3::new(0.0, f64::NAN, 0.0);
    for (name, r) in [
        ("generated", &generated as &dyn DynamicsRegressor),
        ("numeric", &numeric),
    ] {
        assert!(
            matches!(
                r.regressor(&ok, &ok, &nan),
                Err(ModelError::NonFiniteInput {
                    input: "xddot",
                    index: 1
                })
            ),
            "{name}"
        );
        assert!(
            matches!(
                r.regressor(&nan, &ok, &ok),
                Err(ModelError::NonFiniteInput {
                    input: "x",
                    index: 1
                })
            ),
            "{name}"
        );
        let beyond = Vec3::new(0.0, 1.6, 0.0);
        assert!(r.regressor(&beyond, &ok, &ok).is_err(), "{name}");
    }
}

#[test]
fn the_base_parameters_carry_every_torque_and_no_fewer_would() {
    // Found on the analysis's own states; checked on others: the base regressor times the
    // base values is Y pi, and the rank agrees with the singular values of the scaled W.
    let changed = rsp_model::model_file::load(
        root().join("tests/fixtures/geometry-change/ankle-3rcc-changed.toml"),
    )
    .unwrap();
    for (seed, (name, params)) in (50..).zip([
        ("default", default_model().params().clone()),
        ("upper corner", perturbed(1.3, 1.15)),
        ("changed geometry", with_friction(changed)),
    ]) {
        let regressor = GeneratedRegressor::new(&params);
        let base = BaseParameters::of(&regressor, &Sampling::default()).unwrap();
        let pi = params.standard_parameters();
        let values = base.values(&pi);
        let mut rng = rng(seed);
        let mut columns = vec![0.0; 3 * base.len()];
        let mut worst = 0.0f64;
        let mut stacked = Vec::new();
        while stacked.len() < 200 {
            let (x, xdot, xddot) = state(&mut rng);
            let Ok(y) = regressor.regressor(&x, &xdot, &xddot) else {
                continue;
            };
            base.base_columns(&y, &mut columns);
            let y_b = nalgebra::DMatrix::from_column_slice(3, base.len(), &columns);
            let tau = y * pi;
            worst = worst.max((y_b * &values - tau).amax() / tau.amax());
            stacked.push(y);
        }
        let w =
            nalgebra::DMatrix::from_fn(3 * stacked.len(), 36, |i, j| stacked[i / 3][(i % 3, j)]);
        let norms: Vec<f64> = w.column_iter().map(|c| c.norm()).collect();
        let largest = norms.iter().copied().fold(0.0, f64::max);
        let live: Vec<usize> = (0..36).filter(|&k| norms[k] > 1e-10 * largest).collect();
        let scaled = nalgebra::DMatrix::from_fn(w.nrows(), live.len(), |i, j| {
            w[(i, live[j])] / norms[live[j]]
        });
        let singular = scaled.singular_values();
        let top = singular.max();
        let svd_rank = singular.iter().filter(|s| **s > 1e-8 * top).count();
        let gap = base.pivots[base.len() - 1] / base.pivots[base.len()].max(f64::MIN_POSITIVE);
        eprintln!(
            "{name}: {} base parameters ({} zero columns), SVD rank {svd_rank}, pivot gap {gap:.1e}, \
             |Y_b pi_b - Y pi| / |Y pi| {worst:.2e}",
            base.len(),
            base.unidentifiable.len()
        );
        assert_eq!(base.len(), svd_rank, "{name}");
        assert_eq!(base.len(), 23, "{name}");
        assert!(gap > 1e12, "{name}: pivot gap {gap:e}");
        assert!(
            base.pivots[base.len() - 1] > 0.1,
            "{name}: {:?}",
            base.pivots
        );
        assert!(worst < 1e-12, "{name}: {worst:e}");
        // Masses never reach the torques.
        for k in &base.unidentifiable {
            assert!(!STANDARD_PARAMETERS[*k].starts_with("friction"), "{name}");
        }
    }
}

/// The leads of `params`' base parameters by the analysis of the generated and of the
/// numeric reference's regressor, which must agree (the tie rule makes the choice
/// independent of rounding), by name, in pivot order.
fn leads(name: &str, params: &ModelParams) -> Vec<&'static str> {
    let [generated, numeric] = [
        BaseParameters::of(&GeneratedRegressor::new(params), &Sampling::default()),
        BaseParameters::of(&NumericModel::new(params.clone()), &Sampling::default()),
    ]
    .map(|base| {
        base.unwrap()
            .parameters
            .iter()
            .map(|b| STANDARD_PARAMETERS[b.lead])
            .collect::<Vec<_>>()
    });
    assert_eq!(generated, numeric, "{name}");
    generated
}

/// Whether `leads` are the emitted base regressor's columns, in any order (the base
/// regressor takes them in its base parameters' order).
fn emitted_columns(mut leads: Vec<&str>) -> bool {
    let mut emitted = rsp_model::regressor::EMITTED_COLUMNS.to_vec();
    leads.sort_unstable();
    emitted.sort_unstable();
    leads == emitted
}

#[test]
fn the_emitted_base_regressor_is_the_lead_columns_of_y() {
    // `rspm regen` chose the emitted columns from the numeric reference's regressor of the
    // default robot; the generated regressor's analysis finds the same leads, for every
    // robot of its geometry (other masses, friction), and the emitted
    // function equals Y's lead columns on states the analysis never saw.
    let default = default_model().params().clone();
    for (seed, (name, params)) in (60..).zip([
        ("default", default.clone()),
        ("with friction", with_friction(default)),
    ]) {
        assert!(emitted_columns(leads(name, &params)), "{name}");
        let regressor = GeneratedRegressor::new(&params);
        let base = BaseParameters::of(&regressor, &Sampling::default()).unwrap();
        let base_regressor = BaseRegressor::new(&params, &base);
        assert!(base_regressor.is_emitted(), "{name}");
        let mut rng = rng(seed);
        let (mut emitted_columns, mut lead_columns) =
            (vec![0.0; 3 * base.len()], vec![0.0; 3 * base.len()]);
        let (mut worst, mut checked) = (0.0f64, 0);
        for _ in 0..STATES {
            let (x, xdot, xddot) = state(&mut rng);
            let (y, emitted) = (
                regressor.regressor(&x, &xdot, &xddot),
                base_regressor.evaluate(&x, &xdot, &xddot, &mut emitted_columns),
            );
            // Both refuse the same states.
            assert_eq!(y.is_ok(), emitted.is_ok(), "{name}: {x}");
            let Ok(y) = y else {
                continue;
            };
            base.base_columns(&y, &mut lead_columns);
            let scale = y.amax();
            for (e, l) in emitted_columns.iter().zip(&lead_columns) {
                worst = worst.max((e - l).abs() / scale);
            }
            checked += 1;
        }
        eprintln!(
            "{name}: emitted base regressor against Y's lead columns {worst:.1e} ({checked} \
             states)"
        );
        assert!(
            checked > STATES * 9 / 10,
            "{name}: {checked} states evaluated"
        );
        assert!(worst < 1e-12, "{name}: {worst:e}");
        // Its refusals are the full regressor's: a non-finite input, a pose beyond reach.
        let (ok, nan) = (Vec3::new(0.1, 0.1, 0.1), Vec3::new(0.0, f64::NAN, 0.0));
        assert!(matches!(
            base_regressor.evaluate(&ok, &ok, &nan, &mut emitted_columns),
            Err(ModelError::NonFiniteInput {
                input: "xddot",
                index: 1
            })
        ));
        let beyond = Vec3::new(0.0, 1.6, 0.0);
        assert!(
            base_regressor
                .evaluate(&beyond, &ok, &ok, &mut emitted_columns)
                .is_err()
        );
    }
}

#[test]
fn another_geometry_has_its_own_leads_and_its_base_regressor_carries_the_torques() {
    // The paper's kinematic perturbation moves the leads; the geometry-change fixture keeps
    // the default's. Either way the base regressor times the base values is Y pi, through
    // the emitted function where the leads are its columns and Y's columns elsewhere.
    let changed = rsp_model::model_file::load(
        root().join("tests/fixtures/geometry-change/ankle-3rcc-changed.toml"),
    )
    .unwrap();
    for (seed, (name, params), emitted) in [
        (70, ("upper corner", perturbed(1.3, 1.15)), false),
        (71, ("changed geometry", with_friction(changed)), true),
    ] {
        assert_eq!(emitted_columns(leads(name, &params)), emitted, "{name}");
        let regressor = GeneratedRegressor::new(&params);
        let base = BaseParameters::of(&regressor, &Sampling::default()).unwrap();
        let base_regressor = BaseRegressor::new(&params, &base);
        assert_eq!(base_regressor.is_emitted(), emitted, "{name}");
        let values = base.values(&params.standard_parameters());
        let mut rng = rng(seed);
        let mut columns = vec![0.0; 3 * base.len()];
        let mut checked = 0;
        for _ in 0..1000 {
            let (x, xdot, xddot) = state(&mut rng);
            let Ok(y) = regressor.regressor(&x, &xdot, &xddot) else {
                continue;
            };
            base_regressor
                .evaluate(&x, &xdot, &xddot, &mut columns)
                .unwrap();
            let tau = y * params.standard_parameters();
            let predicted = BaseRegressor::torque(&columns, values.as_slice());
            assert!(
                (predicted - tau).amax() < 1e-12 * tau.amax(),
                "{name}: {predicted} against {tau}"
            );
            checked += 1;
        }
        assert!(checked > 900, "{name}: {checked} states evaluated");
        let (beyond, ok) = (Vec3::new(0.0, 1.6, 0.0), Vec3::new(0.1, 0.1, 0.1));
        assert!(
            base_regressor
                .evaluate(&beyond, &ok, &ok, &mut columns)
                .is_err(),
            "{name}"
        );
    }
}
