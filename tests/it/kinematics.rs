//! Inverse and forward kinematics and the Jacobians of the numeric reference (docs/model.md §1-4),
//! checked against docs/model.md's home values, round trips and central differences.

use rsp_test_support as common;

use common::*;
use nalgebra::Matrix3;
use rsp_model::NumericModel;
use rsp_model::numeric::{frobenius_condition, pose};
use rsp_runtime::{Check, Model, ModelError, Vec3};

fn deg(v: [f64; 3]) -> Vec3 {
    Vec3::from(v.map(f64::to_radians))
}

#[test]
fn home_pose_matches_the_spec() {
    let k = default_model().kinematics(&Vec3::zeros()).unwrap();
    for i in 0..3 {
        assert!(
            (k.theta[i].to_degrees() - -57.2026).abs() < 1e-4,
            "Theta = {}",
            k.theta[i].to_degrees()
        );
        assert!(
            (k.beta[i].to_degrees() - -81.8159).abs() < 1e-4,
            "beta = {}",
            k.beta[i].to_degrees()
        );
    }
}

#[test]
fn home_has_both_roots_of_the_spec() {
    // The other root (+138.9894°) is the minus working mode of the same robot.
    let mut params = default_model().params().clone();
    params.working_mode = rsp_model::params::WorkingMode::Minus;
    params.limits.min_abs_j_theta = 1e-6;
    let p = pose::<f64>(&params, &Vec3::zeros()).unwrap();
    for l in &p.limbs {
        assert!(
            (l.theta.to_degrees() - 138.9894).abs() < 1e-4,
            "{}",
            l.theta.to_degrees()
        );
    }
}

#[test]
fn forward_kinematics_inverts_inverse_kinematics_across_the_workspace() {
    let model = default_model();
    let mut rng = rng(1);
    let mut worst = 0.0f64;
    for _ in 0..2000 {
        let x = random_pose(&mut rng);
        let theta = model.kinematics(&x).unwrap().theta;
        // A last solution up to 5° per axis away (a 1 kHz loop's is within a fraction of a degree).
        let guess = x + random_rate(&mut rng, 5f64.to_radians());
        let back = model.forward_kinematics(&theta, &guess).unwrap();
        worst = worst.max((back - x).amax());
    }
    eprintln!("max |FK(IK(x)) - x| = {worst:.2e} rad");
    assert!(worst < 1e-12);
}

#[test]
fn forward_kinematics_follows_a_path_from_home_to_every_corner() {
    // Continuation: each solve starts from the previous solution, as in a control loop.
    let model = default_model();
    let half = workspace();
    let mut worst = 0.0f64;
    for corner in 0..8 {
        let sign = |bit: usize| if corner & (1 << bit) == 0 { -1.0 } else { 1.0 };
        let target = Vec3::new(sign(0) * half.x, sign(1) * half.y, sign(2) * half.z);
        let mut guess = Vec3::zeros();
        for step in 1..=20 {
            let x = target * (step as f64 / 20.0);
            let solved = model
                .forward_kinematics(&model.kinematics(&x).unwrap().theta, &guess)
                .unwrap();
            worst = worst.max((solved - x).amax());
            guess = solved;
        }
    }
    assert!(worst < 1e-12, "{worst:e}");
}

#[test]
fn inverse_kinematics_inverts_forward_kinematics() {
    let model = default_model();
    let home = model.kinematics(&Vec3::zeros()).unwrap().theta;
    let mut rng = rng(2);
    let mut worst = 0.0f64;
    let mut solved = 0;
    for _ in 0..2000 {
        // Joint angles within ±25° of home, from the last solution as a control loop would.
        let theta = home + random_rate(&mut rng, 25f64.to_radians());
        if let Ok(x) = model.forward_kinematics(&theta, &Vec3::zeros()) {
            worst = worst.max((model.kinematics(&x).unwrap().theta - theta).amax());
            solved += 1;
        }
    }
    eprintln!(
        "{solved} of 2000 joint-space samples solved; max |IK(FK(Theta)) - Theta| = {worst:.2e} rad"
    );
    assert_eq!(solved, 2000, "every sample within ±25° of home solves");
    assert!(worst < 1e-12);
}

#[test]
fn forward_kinematics_reports_failures() {
    let model = default_model();
    let home = model.kinematics(&Vec3::zeros()).unwrap().theta;
    // The other working mode at home: the loop closes, but not in this robot's mode.
    let other = Vec3::repeat(138.9894f64.to_radians());
    assert!(matches!(
        model.forward_kinematics(&other, &Vec3::zeros()),
        Err(ModelError::LeftWorkingMode { .. } | ModelError::NoConvergence { .. })
    ));
    // Joint angles no pose has.
    let far = home + Vec3::new(2.5, -2.5, 2.5);
    assert!(model.forward_kinematics(&far, &Vec3::zeros()).is_err());
    assert_eq!(
        model.forward_kinematics(&Vec3::new(f64::NAN, 0.0, 0.0), &Vec3::zeros()),
        Err(ModelError::NonFiniteInput {
            input: "theta",
            index: 0
        })
    );
}

/// Central-difference Jacobian of `f` at `x`, step `h` [rad].
fn central(f: impl Fn(&Vec3) -> Vec3, x: &Vec3, h: f64) -> Matrix3<f64> {
    let mut j = Matrix3::zeros();
    for k in 0..3 {
        let dx = Vec3::ith(k, h);
        j.set_column(k, &((f(&(x + dx)) - f(&(x - dx))) / (2.0 * h)));
    }
    j
}

#[test]
fn j_sigma_and_j_p_are_the_derivatives_of_theta_and_beta() {
    let model = default_model();
    let mut rng = rng(3);
    let (mut worst_sigma, mut worst_p) = (0.0f64, 0.0f64);
    for _ in 0..500 {
        let x = random_pose(&mut rng);
        let k = model.kinematics(&x).unwrap();
        let d_theta = central(|x| model.kinematics(x).unwrap().theta, &x, 1e-5);
        let d_beta = central(|x| model.kinematics(x).unwrap().beta, &x, 1e-5);
        worst_sigma = worst_sigma.max(rel_err(&k.j_sigma, &d_theta, 1e-3));
        worst_p = worst_p.max(rel_err(&k.j_p, &d_beta, 1e-3));
        // J_a maps the platform's angular velocity: J_sigma = J_a E.
        assert!(rel_err(&(k.j_a * k.e), &k.j_sigma, 1e-3) < 1e-13);
    }
    eprintln!("J_sigma vs differences: {worst_sigma:.2e}; J_p: {worst_p:.2e} (relative)");
    assert!(worst_sigma < 1e-7);
    assert!(worst_p < 1e-7);
}

#[test]
fn euler_rate_map_gives_the_platform_angular_velocity() {
    // omega = vee(Qdot Q^T), differentiated numerically.
    let mut rng = rng(4);
    for _ in 0..100 {
        let x = random_pose(&mut rng);
        let xdot = random_rate(&mut rng, 1.0);
        let h = 1e-6;
        let (q_plus, _) = rsp_model::numeric::frames(&(x + xdot * h));
        let (q_minus, _) = rsp_model::numeric::frames(&(x - xdot * h));
        let (q, e0) = rsp_model::numeric::frames(&x);
        let w = (q_plus - q_minus) / (2.0 * h) * q.transpose();
        let omega = Vec3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
        assert!((omega - e0 * xdot).amax() < 1e-8);
    }
}

#[test]
fn workspace_is_well_conditioned_and_the_thresholds_leave_a_margin() {
    let model = default_model();
    let limits = model.params().limits;
    let (mut min_j_theta, mut max_cond, mut max_spec) = (f64::INFINITY, 0.0f64, 0.0f64);
    let (mut theta_min, mut theta_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let half = workspace();
    let n = 24;
    for i in 0..=n {
        for j in 0..=n {
            for k in 0..=n {
                let s = |m: usize, h: f64| h * (2.0 * m as f64 / n as f64 - 1.0);
                let x = Vec3::new(s(i, half.x), s(j, half.y), s(k, half.z));
                let p = pose::<f64>(model.params(), &x).unwrap();
                let jt = p.limbs.map(|l| l.j_theta.abs());
                let (lo, hi) = (
                    jt.iter().copied().fold(f64::INFINITY, f64::min),
                    jt.iter().copied().fold(0.0, f64::max),
                );
                let [r1, r2, r3] = p.limbs.map(|l| l.j_x);
                let jx = Matrix3::from_rows(&[r1.transpose(), r2.transpose(), r3.transpose()]);
                let sv = jx.singular_values();
                min_j_theta = min_j_theta.min(lo);
                max_cond = max_cond.max(frobenius_condition(&r1, &r2, &r3));
                max_spec = max_spec.max(sv.max() / sv.min() * hi / lo);
                for l in &p.limbs {
                    theta_min = theta_min.min(l.theta);
                    theta_max = theta_max.max(l.theta);
                }
            }
        }
    }
    eprintln!(
        "workspace: min |J_theta,ii| = {min_j_theta:.4}, max cond_F(J_x) = {max_cond:.3}, \
         max cond2(J_x)·max|J_theta|/min|J_theta| = {max_spec:.3}, Theta in [{:.2}°, {:.2}°]",
        theta_min.to_degrees(),
        theta_max.to_degrees()
    );
    assert!(max_spec < 10.0, "docs/model.md §4's bound");
    assert!(theta_min > -112f64.to_radians() && theta_max < 1f64.to_radians());
    assert!(min_j_theta > 3.0 * limits.min_abs_j_theta);
    assert!(max_cond < limits.max_cond_j_x / 2.5);
}

#[test]
fn unreachable_singular_and_non_finite_poses_are_errors() {
    let model = default_model();
    match model.kinematics(&deg([35.0, 50.0, 30.0])).unwrap_err() {
        ModelError::Unreachable { limb, excess } => {
            assert_eq!(limb, 2);
            assert!(excess > 0.0);
        }
        e => panic!("{e}"),
    }
    match model.kinematics(&deg([35.0, -50.0, -30.0])).unwrap_err() {
        ModelError::Singular {
            check: Check::JxCondition,
            value,
            threshold,
        } => {
            assert!((value - 23.39).abs() < 0.01, "{value}");
            assert_eq!(threshold, 20.0);
        }
        e => panic!("{e}"),
    }
    assert!(matches!(
        model.kinematics(&deg([0.0, 89.0, 0.0])).unwrap_err(),
        ModelError::Singular {
            check: Check::EulerRate,
            ..
        } | ModelError::Unreachable { .. }
    ));
    assert_eq!(
        model
            .kinematics(&Vec3::new(0.0, f64::INFINITY, 0.0))
            .unwrap_err(),
        ModelError::NonFiniteInput {
            input: "x",
            index: 1
        }
    );
    let message = model
        .kinematics(&deg([35.0, 50.0, 30.0]))
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("pose unreachable by limb 2"),
        "{message}"
    );
}

#[test]
fn j_theta_threshold_is_reported_as_singular() {
    let mut params = default_model().params().clone();
    params.limits.min_abs_j_theta = 0.5;
    let model = NumericModel::new(params);
    match model.kinematics(&deg([35.0, -50.0, -30.0])).unwrap_err() {
        ModelError::Singular {
            check: Check::JTheta,
            value,
            ..
        } => assert!((value - 0.4473).abs() < 1e-4),
        e => panic!("{e}"),
    }
}
