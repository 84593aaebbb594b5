//! The generated forward dynamics (`forward_dynamics`, solved in the platform's angular
//! velocity inside the graph) against the numeric reference's
//! `H⁻¹ (tau + J_a⁻ᵀ·moment − C·xdot − G)` (the `Model` trait's default: the numeric bundle
//! and two LU solves) at seeded workspace states, torques and moments; the same errors at
//! bad poses and bad inputs; and a singular mass matrix reported, not passed on as NaN.

use rsp_test_support as common;

use common::*;
use nalgebra::Matrix3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rsp_model::NumericModel;
use rsp_model::shipped::ankle_3rcc as baked;
use rsp_runtime::friction::JointFriction;
use rsp_runtime::{Acceleration, Model, ModelError, ThroughTerms, Vec3};

/// A net actuator torque and a platform moment, each component in ±3 N·m.
fn load(rng: &mut ChaCha8Rng) -> (Vec3, Vec3) {
    (random_rate(rng, 3.0), random_rate(rng, 3.0))
}

/// The worst relative errors of `xddot` and `j_a` over the cases.
#[derive(Default, Debug)]
struct Worst {
    xddot: f64,
    j_a: f64,
}

impl Worst {
    fn add(&mut self, a: &Acceleration, b: &Acceleration) {
        // Floor 1e-3 rad/s²: at a state where the torques nearly balance, an absolute
        // error of rounding size is no relative error.
        self.xddot = self.xddot.max(rel_err(&a.xddot, &b.xddot, 1e-3));
        self.j_a = self.j_a.max(rel_err(&a.j_a, &b.j_a, f64::MIN_POSITIVE));
    }

    fn check(&self, label: &str, bound: f64) {
        eprintln!(
            "{label}: max relative error xddot {:.2e}, j_a {:.2e}",
            self.xddot, self.j_a
        );
        assert!(
            self.xddot <= bound,
            "{label}: xddot differs by {:e}",
            self.xddot
        );
        assert!(self.j_a <= bound, "{label}: j_a differs by {:e}", self.j_a);
    }
}

/// Measured (seeds as below): xddot 4.2e-15 (baked, 10,000 cases), 2.6e-15 to 4.2e-15
/// (parametric, nominal and perturbed), 5.2e-15 (random mass properties), 2.6e-15 (graph
/// against bundle and LU); `j_a` at most 1.2e-15. The bound leaves a factor of about 200
/// for other libms and targets.
const BOUND: f64 = 1e-12;

/// `cases` seeded states and loads, compared where the reference reaches.
fn compare(
    worst: &mut Worst,
    generated: &impl Model,
    numeric: &NumericModel,
    seed: u64,
    cases: usize,
) -> usize {
    let mut rng = rng(seed);
    let mut compared = 0;
    for _ in 0..cases {
        let (x, xdot) = (random_pose(&mut rng), random_rate(&mut rng, 2.0));
        let (tau, moment) = load(&mut rng);
        if numeric.kinematics(&x).is_err() {
            continue;
        }
        let g = generated
            .forward_dynamics(&x, &xdot, &tau, &moment)
            .unwrap();
        let n = numeric.forward_dynamics(&x, &xdot, &tau, &moment).unwrap();
        worst.add(&g, &n);
        compared += 1;
    }
    compared
}

#[test]
fn baked_forward_dynamics_matches_the_numeric_reference_at_10000_states() {
    let mut worst = Worst::default();
    let compared = compare(&mut worst, &baked::model(), &default_model(), 40, 10_000);
    assert_eq!(compared, 10_000);
    worst.check("baked, 10,000 states", BOUND);
}

#[test]
fn parametric_forward_dynamics_matches_at_nominal_and_perturbed_parameters() {
    for (label, inertia, kinematic) in PAPER_BOUNDS {
        let params = perturbed(inertia, kinematic);
        let mut worst = Worst::default();
        let generated = rsp_model::shipped::parametric(&params);
        let compared = compare(
            &mut worst,
            &generated,
            &NumericModel::new(params),
            41,
            2_000,
        );
        assert!(compared > 1000, "{label}: {compared} of 2000 reachable");
        worst.check(&format!("parametric, {label}"), BOUND);
    }
}

/// Every mass property and the gravity direction at random (the default robot has many
/// zeros): off-axis centres of mass and products of inertia fill every entry of `M`.
#[test]
fn parametric_forward_dynamics_matches_with_arbitrary_mass_properties() {
    let mut rng = rng(42);
    let mut worst = Worst::default();
    for model in 0..5 {
        let mut params = default_model().params().clone();
        params.gravity = random_rate(&mut rng, 1.0).normalize() * 9.81;
        for body in [
            &mut params.proximal,
            &mut params.distal,
            &mut params.platform,
        ] {
            body.mass = rng.random_range(0.2..2.0);
            body.com = random_rate(&mut rng, 0.1);
            let a = Matrix3::from_fn(|_, _| rng.random_range(-0.05..0.05));
            body.inertia = a * a.transpose() + Matrix3::identity() * 1e-3;
        }
        let generated = rsp_model::shipped::parametric(&params);
        let numeric = NumericModel::new(params);
        assert_eq!(
            compare(&mut worst, &generated, &numeric, 43 + model, 400),
            400
        );
    }
    worst.check("parametric, random mass properties", BOUND);
}

/// The reference formulation through the generated bundle ([`ThroughTerms`], a plant
/// path of its own) and the graph agree to rounding: the graph is that formulation, rearranged.
#[test]
fn the_graph_agrees_with_the_bundle_and_lu_on_the_same_generated_model() {
    let generated = baked::model();
    let mut rng = rng(44);
    let mut worst = Worst::default();
    for _ in 0..2_000 {
        let (x, xdot) = (random_pose(&mut rng), random_rate(&mut rng, 2.0));
        let (tau, moment) = load(&mut rng);
        let a = generated
            .forward_dynamics(&x, &xdot, &tau, &moment)
            .unwrap();
        let b = ThroughTerms::new(&generated, JointFriction::NONE)
            .forward_dynamics(&x, &xdot, &tau, &moment)
            .unwrap();
        worst.add(&a, &b);
    }
    worst.check("graph vs bundle and LU", BOUND);
}

fn kind(r: &Result<Acceleration, ModelError>) -> String {
    match r {
        Ok(_) => "ok".into(),
        Err(ModelError::Unreachable { limb, .. }) => format!("unreachable {limb}"),
        Err(ModelError::Singular { check, .. }) => format!("singular {check}"),
        Err(e) => format!("{e}"),
    }
}

#[test]
fn generated_and_numeric_forward_dynamics_reject_the_same_poses_and_inputs() {
    let (generated, numeric) = (baked::model(), default_model());
    let mut rng = rng(45);
    let mut kinds = std::collections::BTreeSet::new();
    for _ in 0..3_000 {
        // A box twice the workspace: reachable, unreachable and singular poses.
        let x = random_pose(&mut rng) * 2.0;
        let xdot = random_rate(&mut rng, 1.0);
        let (tau, moment) = load(&mut rng);
        let g = generated.forward_dynamics(&x, &xdot, &tau, &moment);
        let n = numeric.forward_dynamics(&x, &xdot, &tau, &moment);
        assert_eq!(kind(&g), kind(&n), "at x = {x:?}");
        kinds.insert(kind(&n));
    }
    eprintln!("outcomes: {kinds:?}");
    let every = [
        "ok",
        "singular Frobenius condition number of J_x",
        "singular min |J_theta,ii|",
        "unreachable 1",
        "unreachable 2",
        "unreachable 3",
    ];
    let every = std::collections::BTreeSet::from(every.map(String::from));
    assert_eq!(kinds, every, "every kind of outcome");
    let zero = Vec3::zeros();
    let bad = Vec3::new(0.0, f64::NAN, 0.0);
    for model in [&generated as &dyn Model, &numeric] {
        for (input, r) in [
            ("x", model.forward_dynamics(&bad, &zero, &zero, &zero)),
            ("xdot", model.forward_dynamics(&zero, &bad, &zero, &zero)),
            ("tau", model.forward_dynamics(&zero, &zero, &bad, &zero)),
            ("moment", model.forward_dynamics(&zero, &zero, &zero, &bad)),
        ] {
            assert_eq!(r, Err(ModelError::NonFiniteInput { input, index: 1 }));
        }
    }
}

/// A robot without mass has `M = 0`: the graph's pivots divide by zero, and the model
/// reports it instead of handing on the NaN or infinity.
#[test]
fn a_singular_mass_matrix_is_an_error_not_a_nan() {
    let mut params = default_model().params().clone();
    for body in [
        &mut params.proximal,
        &mut params.distal,
        &mut params.platform,
    ] {
        *body = body.scaled(0.0);
    }
    let generated = rsp_model::shipped::parametric(&params);
    let x = Vec3::new(0.1, -0.2, 0.05);
    let r = generated.forward_dynamics(
        &x,
        &Vec3::zeros(),
        &Vec3::new(0.1, 0.0, 0.0),
        &Vec3::zeros(),
    );
    assert_eq!(r, Err(ModelError::NonFiniteOutput { output: "xddot" }));
    // The reference fails the same way (its H is zero).
    let numeric = NumericModel::new(params);
    assert!(
        numeric
            .forward_dynamics(
                &x,
                &Vec3::zeros(),
                &Vec3::new(0.1, 0.0, 0.0),
                &Vec3::zeros()
            )
            .is_err()
    );
}

/// The parametric model keeps `forward_dynamics`'s parameter-only part, computed once
/// (`forward_dynamics_prelude`), and evaluates the rest (`forward_dynamics_hoisted`): the
/// same operations on the same operands, so bit for bit the one-piece function.
#[test]
fn the_hoisted_parametric_forward_dynamics_is_bit_for_bit_the_one_piece_function() {
    use rsp_model::shipped::ankle_3rcc_parametric as parametric;
    let params = perturbed(1.3, 1.15);
    let p = params.to_vector();
    let pre = parametric::forward_dynamics_prelude(&p).pre;
    let mut rng = rng(46);
    for _ in 0..2_000 {
        let (x, xdot) = (random_pose(&mut rng), random_rate(&mut rng, 2.0));
        let (tau, moment) = load(&mut rng);
        let (x, xdot, tau, moment) = (x.into(), xdot.into(), tau.into(), moment.into());
        let whole = parametric::forward_dynamics(&x, &xdot, &tau, &moment, &p);
        let split = parametric::forward_dynamics_hoisted(&x, &xdot, &tau, &moment, &pre);
        macro_rules! bits {
            ($o:expr) => {
                [
                    &$o.xddot[..],
                    &$o.j_a,
                    &$o.reach_excess,
                    &$o.j_theta,
                    &$o.j_x,
                ]
                .concat()
                .iter()
                .map(|v| v.to_bits())
                .collect::<Vec<_>>()
            };
        }
        assert_eq!(bits!(whole), bits!(split), "at x = {x:?}");
    }
}
