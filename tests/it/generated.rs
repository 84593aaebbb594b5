//! The generated model against the numeric reference: every output of every generated
//! function at 10,000 seeded workspace states, the parametric form at nominal and
//! perturbed parameters, and identical errors at bad poses; and the committed
//! `generated/ankle-3rcc.rs` is the module the crate compiles.

use rsp_test_support as common;

use common::*;
use nalgebra::{Matrix3, SMatrix};
use rand::Rng;
use rsp_model::NumericModel;
use rsp_model::shipped::ankle_3rcc as baked;
use rsp_runtime::{Model, ModelError, Vec3};

/// The bound on every output's normwise relative error against the reference, a few times
/// the largest measured: 1.5e-14 at the default robot's 10,000 states (`terms.hdot_xdot`
/// and `terms_direct.hdot_xdot`), 1.8e-14 and 1.3e-14 parametric at the lower and nominal
/// parameters, 9.2e-15 with random mass properties.
const BOUND: f64 = 1e-13;

/// The bound at the upper perturbation, where `terms.c_xdot` measures 8.4e-14.
const PERTURBED_BOUND: f64 = 5e-13;

/// The bound on the relative difference (to at least 1) of the measured value in the
/// errors at rejected poses (reach excess, |J_theta,ii|, the condition number of J_x,
/// which near a singularity amplifies rounding): 1.2e-12 measured.
const VALUE_BOUND: f64 = 1e-11;

/// Normwise relative error `|a − b|_max / |b|_max`.
fn rel<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
}

fn m3(a: &[f64; 9]) -> Matrix3<f64> {
    Matrix3::from_column_slice(a)
}

/// Worst relative error of each named output over the states.
#[derive(Default)]
struct Worst(Vec<(&'static str, f64)>);

impl Worst {
    fn add<const R: usize, const C: usize>(
        &mut self,
        name: &'static str,
        a: &SMatrix<f64, R, C>,
        b: &SMatrix<f64, R, C>,
    ) {
        let e = rel(a, b);
        match self.0.iter_mut().find(|(n, _)| *n == name) {
            Some((_, w)) => *w = w.max(e),
            None => self.0.push((name, e)),
        }
    }

    fn check(&self, label: &str, bound: f64) {
        let max = self.0.iter().map(|(_, e)| *e).fold(0.0, f64::max);
        eprintln!("{label}: max relative error {max:.2e}");
        for (name, e) in &self.0 {
            eprintln!("  {name:>22}: {e:.2e}");
            assert!(*e <= bound, "{label}: {name} differs by {e:e}");
        }
    }
}

/// Compares the three `Model` evaluations of `generated` and `numeric` at `x`, `xdot`.
fn compare_model(
    worst: &mut Worst,
    generated: &impl Model,
    numeric: &NumericModel,
    x: &Vec3,
    xdot: &Vec3,
) {
    let (kg, kn) = (
        generated.kinematics(x).unwrap(),
        numeric.kinematics(x).unwrap(),
    );
    worst.add("theta", &kg.theta, &kn.theta);
    worst.add("beta", &kg.beta, &kn.beta);
    worst.add("e", &kg.e, &kn.e);
    worst.add("j_a", &kg.j_a, &kn.j_a);
    worst.add("j_sigma", &kg.j_sigma, &kn.j_sigma);
    worst.add("j_p", &kg.j_p, &kn.j_p);
    let (dg, dn) = (
        generated.dynamics(x, xdot).unwrap(),
        numeric.dynamics(x, xdot).unwrap(),
    );
    worst.add("h", &dg.h, &dn.h);
    worst.add("c", &dg.c, &dn.c);
    worst.add("g", &dg.g, &dn.g);
    worst.add("hdot", &dg.hdot, &dn.hdot);
    let (tg, tn) = (
        generated.terms(x, xdot).unwrap(),
        numeric.terms(x, xdot).unwrap(),
    );
    worst.add("terms.h", &tg.h, &tn.h);
    worst.add("terms.c_xdot", &tg.c_xdot, &tn.c_xdot);
    worst.add("terms.g", &tg.g, &tn.g);
    worst.add("terms.hdot_xdot", &tg.hdot_xdot, &tn.hdot_xdot);
    worst.add("terms.j_sigma", &tg.j_sigma, &tn.j_sigma);
    worst.add("terms.j_a", &tg.j_a, &tn.j_a);
}

#[test]
fn every_generated_output_matches_the_numeric_reference_at_10000_states() {
    let numeric = default_model();
    let generated = baked::model();
    let mut rng = rng(20);
    let mut worst = Worst::default();
    for _ in 0..10_000 {
        let x = random_pose(&mut rng);
        let xdot = random_rate(&mut rng, 2.0);
        compare_model(&mut worst, &generated, &numeric, &x, &xdot);
        // The functions outside the Model interface.
        let (j, jdot) = numeric.jacobians(&x, &xdot).unwrap();
        let jac = baked::jacobians(&x.into(), &xdot.into());
        worst.add(
            "jacobians.j",
            &SMatrix::<f64, 42, 3>::from_column_slice(&jac.j),
            &j,
        );
        worst.add(
            "jacobians.jdot",
            &SMatrix::<f64, 42, 3>::from_column_slice(&jac.jdot),
            &jdot,
        );
        let tn = numeric.terms(&x, &xdot).unwrap();
        let direct = baked::terms_direct(&x.into(), &xdot.into());
        worst.add("terms_direct.h", &m3(&direct.h), &tn.h);
        worst.add(
            "terms_direct.c_xdot",
            &Vec3::from(direct.c_xdot),
            &tn.c_xdot,
        );
        worst.add(
            "terms_direct.hdot_xdot",
            &Vec3::from(direct.hdot_xdot),
            &tn.hdot_xdot,
        );
    }
    worst.check("baked, 10,000 states", BOUND);
}

#[test]
fn parametric_form_matches_at_nominal_and_perturbed_parameters() {
    for (label, inertia, kinematic) in PAPER_BOUNDS {
        let params = perturbed(inertia, kinematic);
        let numeric = NumericModel::new(params.clone());
        let generated = rsp_model::shipped::parametric(&params);
        let mut rng = rng(21);
        let mut worst = Worst::default();
        let mut compared = 0;
        for _ in 0..2_000 {
            let x = random_pose(&mut rng);
            let xdot = random_rate(&mut rng, 2.0);
            // Where the reference refuses a pose, the generated model must refuse it the
            // same way (tested below); at these three models every pose is reachable.
            if numeric.kinematics(&x).is_ok() {
                compare_model(&mut worst, &generated, &numeric, &x, &xdot);
                compared += 1;
            }
        }
        eprintln!("{label}: {compared} of 2000 states reachable");
        assert_eq!(compared, 2000, "{label}: the reachable states");
        let bound = if label == "upper" {
            PERTURBED_BOUND
        } else {
            BOUND
        };
        worst.check(&format!("parametric, {label}"), bound);
    }
}

/// Every mass property and the gravity direction drawn at random, so that each term of
/// the compact derivation (off-axis centres of mass, products of inertia, gravity along
/// any axis) is exercised, where the default robot has many zeros.
#[test]
fn parametric_form_matches_with_arbitrary_mass_properties_and_gravity() {
    let file = rsp_model::model_file::parse(
        &std::fs::read_to_string(root().join("models/ankle-3rcc.toml")).unwrap(),
        "models/ankle-3rcc.toml",
    )
    .unwrap();
    let mut rng = rng(23);
    let mut worst = Worst::default();
    for _ in 0..5 {
        let mut params = file.resolve().unwrap();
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
        let numeric = NumericModel::new(params.clone());
        let generated = rsp_model::shipped::parametric(&params);
        for _ in 0..400 {
            let x = random_pose(&mut rng);
            let xdot = random_rate(&mut rng, 2.0);
            compare_model(&mut worst, &generated, &numeric, &x, &xdot);
        }
    }
    worst.check("parametric, random mass properties", BOUND);
}

#[test]
fn perturbed_models_differ_from_the_nominal_one() {
    let nominal = rsp_model::shipped::parametric(&perturbed(1.0, 1.0));
    let upper = rsp_model::shipped::parametric(&perturbed(1.3, 1.15));
    let x = Vec3::new(0.1, -0.2, 0.05);
    let a = nominal.terms(&x, &Vec3::zeros()).unwrap();
    let b = upper.terms(&x, &Vec3::zeros()).unwrap();
    assert!(rel(&a.h, &b.h) > 0.1);
}

fn discriminant<T>(r: &Result<T, ModelError>) -> String {
    match r {
        Ok(_) => "ok".into(),
        Err(ModelError::Unreachable { limb, .. }) => format!("unreachable {limb}"),
        Err(ModelError::Singular { check, .. }) => format!("singular {check}"),
        Err(e) => format!("{e}"),
    }
}

#[test]
fn generated_and_numeric_reject_the_same_poses_with_the_same_errors() {
    let numeric = default_model();
    let generated = baked::model();
    let mut rng = rng(22);
    let mut kinds = std::collections::BTreeMap::new();
    let mut worst = 0.0f64;
    for _ in 0..5_000 {
        // A box twice the workspace: reachable, unreachable and singular poses.
        let x = random_pose(&mut rng) * 2.0;
        let xdot = random_rate(&mut rng, 1.0);
        let g = generated.terms(&x, &xdot);
        let n = numeric.terms(&x, &xdot);
        assert_eq!(discriminant(&g), discriminant(&n), "at x = {x:?}");
        if let (Err(eg), Err(en)) = (&g, &n) {
            // Same measured values, to rounding.
            match (eg, en) {
                (
                    ModelError::Unreachable { excess: a, .. },
                    ModelError::Unreachable { excess: b, .. },
                )
                | (ModelError::Singular { value: a, .. }, ModelError::Singular { value: b, .. }) => {
                    let e = (a - b).abs() / b.abs().max(1.0);
                    assert!(e <= VALUE_BOUND, "{eg} vs {en}");
                    worst = worst.max(e);
                }
                _ => {}
            }
        }
        *kinds.entry(discriminant(&n)).or_insert(0) += 1;
    }
    eprintln!("outcomes over 5,000 poses: {kinds:?}; measured values differ by {worst:.2e}");
    assert!(
        kinds.len() >= 3,
        "the sample must include errors of several kinds"
    );
    let nan = Vec3::new(f64::NAN, 0.0, 0.0);
    assert_eq!(
        generated.terms(&nan, &Vec3::zeros()),
        Err(ModelError::NonFiniteInput {
            input: "x",
            index: 0
        })
    );
    assert_eq!(
        generated.dynamics(&Vec3::zeros(), &Vec3::new(0.0, 0.0, f64::INFINITY)),
        Err(ModelError::NonFiniteInput {
            input: "xdot",
            index: 2
        })
    );
}

/// The committed `generated/ankle-3rcc.rs` is byte for byte the module `build.rs` emits and
/// the crate compiles as `rsp_model::shipped::ankle_3rcc`, so a reviewer reads exactly what
/// the control loop runs. `rspm regen` writes it; after an emitter change alone (the
/// graphs as they are), `RSPM_BLESS=1 cargo test -p rsp-model --test it committed_rust` does.
#[test]
fn the_committed_rust_is_what_the_crate_compiles() {
    let compiled = include_str!(concat!(env!("OUT_DIR"), "/ankle_3rcc.rs"));
    if std::env::var_os("RSPM_BLESS").is_some() {
        std::fs::write(root().join("generated/ankle-3rcc.rs"), compiled).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(root().join("generated/ankle-3rcc.rs")).unwrap();
    assert_same_text(
        "generated/ankle-3rcc.rs differs from what build.rs emits: run scripts/regen.sh (or \
         RSPM_BLESS=1 cargo test -p rsp-model --test it committed_rust) and commit it",
        &committed,
        compiled,
    );
}
