//! Physical properties of the numeric reference's dynamics (docs/model.md §6): symmetry and
//! definiteness, the Jacobian identities, exact time derivatives against finite
//! differences, energy conservation and the power balance.

use rsp_test_support as common;

use common::*;
use nalgebra::{Matrix3, SMatrix, SVector};
use rsp_model::NumericModel;
use rsp_runtime::integrate::rk4;
use rsp_runtime::{Model, ModelError, Vec3};

/// A smooth trajectory through the workspace: (x, xdot, xddot) at time t.
fn trajectory(t: f64) -> (Vec3, Vec3, Vec3) {
    let amp = Vec3::new(0.35, 0.5, 0.25);
    let freq = Vec3::new(1.3, 0.9, 1.7);
    let phase = Vec3::new(0.2, 1.1, -0.4);
    let x = amp.zip_zip_map(&freq, &phase, |a, w, p| a * (w * t + p).sin());
    let xdot = amp.zip_zip_map(&freq, &phase, |a, w, p| a * w * (w * t + p).cos());
    let xddot = amp.zip_zip_map(&freq, &phase, |a, w, p| -a * w * w * (w * t + p).sin());
    (x, xdot, xddot)
}

#[test]
fn j_sigma_transpose_h_is_symmetric_positive_definite_and_is_the_kinetic_energy() {
    let model = default_model();
    let mut rng = rng(10);
    let (mut worst_asym, mut worst_energy, mut min_eig) = (0.0f64, 0.0f64, f64::INFINITY);
    for _ in 0..1000 {
        let x = random_pose(&mut rng);
        let xdot = random_rate(&mut rng, 2.0);
        let d = model.dynamics(&x, &xdot).unwrap();
        let n = model.kinematics(&x).unwrap().j_sigma.transpose() * d.h;
        worst_asym = worst_asym.max((n - n.transpose()).amax() / n.amax());
        min_eig = min_eig.min(((n + n.transpose()) * 0.5).symmetric_eigenvalues().min());
        // ½ xdot^T (J^T M J) xdot against the energy summed body by body.
        let kinetic = model.energy(&x, &xdot).unwrap().kinetic;
        worst_energy = worst_energy.max((0.5 * xdot.dot(&(n * xdot)) - kinetic).abs() / kinetic);
    }
    eprintln!(
        "J_sigma^T H: max asymmetry {worst_asym:.2e}, min eigenvalue {min_eig:.4e}, energy {worst_energy:.2e}"
    );
    assert!(worst_asym < 1e-13);
    assert!(min_eig > 0.0);
    assert!(worst_energy < 1e-12);
}

#[test]
fn h_itself_is_not_symmetric() {
    // docs/model.md §6: never symmetrise H.
    let d = default_model()
        .dynamics(&Vec3::new(0.2, -0.3, 0.1), &Vec3::zeros())
        .unwrap();
    assert!((d.h - d.h.transpose()).amax() > 1e-3 * d.h.amax());
}

#[test]
fn actuator_wrench_map_is_j_sigma_transpose() {
    // ^A T of Eq. (23): u_1, u_2, u_3 in the moment rows of bodies 1, 4, 6.
    let model = default_model();
    let mut a = SMatrix::<f64, 42, 3>::zeros();
    for (limb, body) in [0usize, 3, 5].into_iter().enumerate() {
        let u = model.params().limbs[limb].u;
        a.fixed_view_mut::<3, 1>(6 * body, limb).copy_from(&u);
    }
    let mut rng = rng(11);
    for _ in 0..100 {
        let x = random_pose(&mut rng);
        let (j, _) = model.jacobians(&x, &Vec3::zeros()).unwrap();
        let jta: Matrix3<f64> = j.transpose() * a;
        assert!((jta - model.kinematics(&x).unwrap().j_sigma.transpose()).amax() < 1e-14);
    }
}

#[test]
fn jdot_and_hdot_are_the_time_derivatives_along_a_trajectory() {
    let model = default_model();
    let h = 1e-5;
    let (mut worst_jdot, mut worst_jdot_xdot, mut worst_hdot) = (0.0f64, 0.0f64, 0.0f64);
    for step in 0..200 {
        let t = 0.05 * step as f64;
        let (x, xdot, xddot) = trajectory(t);
        let (j, jdot) = model.jacobians(&x, &xdot).unwrap();
        let (xp, xdp, _) = trajectory(t + h);
        let (xm, xdm, _) = trajectory(t - h);
        let (jp, _) = model.jacobians(&xp, &xdp).unwrap();
        let (jm, _) = model.jacobians(&xm, &xdm).unwrap();
        let jdot_fd = (jp - jm) / (2.0 * h);
        worst_jdot = worst_jdot.max(rel_err(&jdot, &jdot_fd, 1e-3));
        // d/dt (J xdot) = Jdot xdot + J xddot.
        let twist_rate = (jp * xdp - jm * xdm) / (2.0 * h) - j * xddot;
        worst_jdot_xdot = worst_jdot_xdot.max(rel_err(&(jdot * xdot), &twist_rate, 1e-3));
        let hdot = model.dynamics(&x, &xdot).unwrap().hdot;
        let hdot_fd = (model.dynamics(&xp, &xdp).unwrap().h - model.dynamics(&xm, &xdm).unwrap().h)
            / (2.0 * h);
        worst_hdot = worst_hdot.max(rel_err(&hdot, &hdot_fd, 1e-4));
    }
    eprintln!(
        "relative to central differences: Jdot {worst_jdot:.2e}, Jdot·xdot {worst_jdot_xdot:.2e}, Hdot {worst_hdot:.2e}"
    );
    assert!(worst_jdot < 1e-7);
    assert!(worst_jdot_xdot < 1e-7);
    assert!(worst_hdot < 1e-7);
}

#[test]
fn ndot_minus_twice_the_velocity_matrix_is_skew_symmetric() {
    // With N = J_sigma^T H = J^T M J and C' = J_sigma^T C, d/dt N − 2 C' is skew
    // (the passivity property); d/dt N by central differences along a trajectory.
    let model = default_model();
    let h = 1e-5;
    let n_at = |t: f64| {
        let (x, xdot, _) = trajectory(t);
        model.kinematics(&x).unwrap().j_sigma.transpose() * model.dynamics(&x, &xdot).unwrap().h
    };
    let mut worst = 0.0f64;
    for step in 0..100 {
        let t = 0.1 * step as f64;
        let (x, xdot, _) = trajectory(t);
        let c = model.kinematics(&x).unwrap().j_sigma.transpose()
            * model.dynamics(&x, &xdot).unwrap().c;
        let ndot = (n_at(t + h) - n_at(t - h)) / (2.0 * h);
        let s = ndot - c * 2.0;
        worst = worst.max((s + s.transpose()).amax() / ndot.amax().max(c.amax()));
    }
    eprintln!("max |S + S^T| / scale = {worst:.2e}");
    assert!(worst < 1e-7);
}

type State = SVector<f64, 7>;

/// `[x, xdot, W]` with `dW/dt = tau · thetadot`, the actuators' work [J].
fn derivative(model: &NumericModel, tau: &Vec3, s: &State) -> Result<State, ModelError> {
    let x = s.fixed_rows::<3>(0).into_owned();
    let xdot = s.fixed_rows::<3>(3).into_owned();
    let terms = model.terms(&x, &xdot)?;
    let xddot = model
        .forward_dynamics(&x, &xdot, tau, &Vec3::zeros())?
        .xddot;
    let power = tau.dot(&(terms.j_sigma * xdot));
    let mut d = State::zeros();
    d.fixed_rows_mut::<3>(0).copy_from(&xdot);
    d.fixed_rows_mut::<3>(3).copy_from(&xddot);
    d[6] = power;
    Ok(d)
}

/// Integrates at 1 ms for `duration` [s]; returns the energies (kinetic, potential, work)
/// at every step.
fn run(
    model: &NumericModel,
    x0: Vec3,
    xdot0: Vec3,
    tau: Vec3,
    duration: f64,
) -> Vec<(f64, f64, f64)> {
    let dt = 1e-3;
    let mut s = State::zeros();
    s.fixed_rows_mut::<3>(0).copy_from(&x0);
    s.fixed_rows_mut::<3>(3).copy_from(&xdot0);
    let mut out = Vec::new();
    for _ in 0..=(duration / dt).round() as usize {
        let e = model
            .energy(
                &s.fixed_rows::<3>(0).into_owned(),
                &s.fixed_rows::<3>(3).into_owned(),
            )
            .unwrap();
        out.push((e.kinetic, e.potential, s[6]));
        s = rk4(0.0, &s, dt, |_, s| derivative(model, &tau, s)).unwrap();
    }
    out
}

#[test]
fn kinetic_energy_is_conserved_without_gravity_and_torque() {
    let mut params = default_model().params().clone();
    params.gravity = Vec3::zeros();
    let model = NumericModel::new(params);
    let history = run(
        &model,
        Vec3::new(0.1, -0.05, 0.02),
        Vec3::new(0.06, -0.09, 0.04),
        Vec3::zeros(),
        3.0,
    );
    let k0 = history[0].0;
    let drift = history
        .iter()
        .map(|(k, _, _)| (k - k0).abs())
        .fold(0.0, f64::max)
        / k0;
    eprintln!("kinetic energy {k0:.6e} J, max relative drift over 3 s: {drift:.2e}");
    assert!(drift < 1e-9);
}

#[test]
fn total_energy_is_conserved_under_gravity_from_rest() {
    let model = default_model();
    let history = run(&model, Vec3::zeros(), Vec3::zeros(), Vec3::zeros(), 0.15);
    let (_, p0, _) = history[0];
    let released = p0 - history.last().unwrap().1;
    let drift = history
        .iter()
        .map(|(k, p, _)| (k + p - p0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "potential energy released {released:.6e} J, max |ΔE| {drift:.2e} J ({:.2e} of it)",
        drift / released
    );
    assert!(released > 1e-3);
    assert!(drift < 1e-9 * released);
}

#[test]
fn actuator_power_equals_the_rate_of_change_of_energy() {
    let model = default_model();
    let x0 = Vec3::new(0.05, 0.1, -0.05);
    let d = model.dynamics(&x0, &Vec3::zeros()).unwrap();
    // Gravity compensation plus a push that moves every joint.
    let tau = d.g + Vec3::new(0.3, -0.2, 0.25);
    let history = run(&model, x0, Vec3::new(0.1, 0.0, -0.1), tau, 0.4);
    let (k0, p0, _) = history[0];
    let worst = history
        .iter()
        .map(|(k, p, w)| ((k + p - k0 - p0) - w).abs() / w.abs().max(1e-3))
        .fold(0.0, f64::max);
    let (_, _, work) = *history.last().unwrap();
    eprintln!("work done {work:.6e} J; max |ΔE − W| / |W| = {worst:.2e}");
    assert!(work.abs() > 1e-2);
    assert!(worst < 1e-8);
}
