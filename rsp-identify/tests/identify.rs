//! Identification against a truth the fit never sees: logs made by the numeric reference's
//! inverse dynamics of a robot whose bodies and friction differ from the nominal one's.

use rsp_test_support as common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use rsp_identify::log::RobotLog;
use rsp_identify::{Options, TorqueTiming, identify, prediction_error};
use rsp_model::NumericModel;
use rsp_model::params::{JointFriction, ModelParams};
use rsp_runtime::{Model, Vec3};

/// The "real robot": the default one with every mass and tensor ×1.25 and the platform's
/// centre of mass moved, and joint friction.
fn truth() -> ModelParams {
    let mut p = common::perturbed(1.25, 1.0);
    p.platform.com += Vec3::new(0.004, -0.003, 0.01);
    p.friction = JointFriction {
        viscous: Vec3::new(0.03, 0.025, 0.035),
        coulomb: Vec3::new(0.05, 0.06, 0.04),
        coulomb_rate: JointFriction::DEFAULT_COULOMB_RATE,
    };
    p
}

/// A motion of three sines per axis at incommensurate frequencies: (x, xdot, xddot) at t.
fn motion(t: f64, seed: u64) -> (Vec3, Vec3, Vec3) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (mut x, mut v, mut a) = (Vec3::zeros(), Vec3::zeros(), Vec3::zeros());
    for axis in 0..3 {
        for _ in 0..3 {
            let amp = rng.random_range(0.04..0.09);
            let w = 2.0 * std::f64::consts::PI * rng.random_range(0.2..1.6);
            let phase = rng.random_range(0.0..std::f64::consts::TAU);
            x[axis] += amp * (w * t + phase).sin();
            v[axis] += amp * w * (w * t + phase).cos();
            a[axis] -= amp * w * w * (w * t + phase).sin();
        }
    }
    (x, v, a)
}

/// One sample of a log: time [s], pose [rad], rates [rad/s], torques [N·m].
struct Row {
    t: f64,
    x: Vec3,
    v: Vec3,
    tau: Vec3,
}

/// A log of `seconds` at 1 kHz of `robot` following [`motion`]: the torques of its
/// inverse dynamics with friction, pose and torques with uniform noise of `noise` of
/// their peak.
fn log(
    dir: &Path,
    name: &str,
    robot: &ModelParams,
    seconds: f64,
    seed: u64,
    noise: f64,
) -> PathBuf {
    let model = NumericModel::new(robot.clone());
    let n = (seconds * 1000.0) as usize;
    let rows: Vec<Row> = (0..n)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let (x, v, a) = motion(t, seed);
            let terms = model.terms(&x, &v).unwrap();
            let tau =
                terms.h * a + terms.c_xdot + terms.g + robot.friction.torque(&(terms.j_sigma * v));
            Row { t, x, v, tau }
        })
        .collect();
    let peak = |f: fn(&Row) -> Vec3| rows.iter().map(|r| f(r).amax()).fold(0.0, f64::max);
    let (x_peak, v_peak, tau_peak) = (peak(|r| r.x), peak(|r| r.v), peak(|r| r.tau));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed + 1000);
    let mut jitter = |peak: f64| -> f64 {
        if noise > 0.0 {
            rng.random_range(-1.0..1.0) * noise * peak
        } else {
            0.0
        }
    };
    let mut text = String::from(
        "t_s,x_phi_rad,x_theta_rad,x_psi_rad,xdot_phi_rad_s,xdot_theta_rad_s,xdot_psi_rad_s,tau1_nm,tau2_nm,tau3_nm\n",
    );
    for Row { t, x, v, tau } in &rows {
        let _ = write!(text, "{t}");
        for c in x.iter() {
            let _ = write!(text, ",{}", c + jitter(x_peak));
        }
        for c in v.iter() {
            let _ = write!(text, ",{}", c + jitter(v_peak));
        }
        for c in tau.iter() {
            let _ = write!(text, ",{}", c + jitter(tau_peak));
        }
        text.push('\n');
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Three numbers in exponent form.
fn e3(v: &[f64; 3]) -> String {
    format!("[{:.2e}, {:.2e}, {:.2e}]", v[0], v[1], v[2])
}

#[test]
fn logs_of_a_perturbed_robot_give_back_its_base_parameters() {
    let dir = common::scratch!("identify");
    let truth = truth();
    let nominal = common::default_model().params().clone();
    let held_out = RobotLog::read(&log(&dir, "held-out.csv", &truth, 6.0, 9, 0.0)).unwrap();
    // The torques are the inverse dynamics' at each sample's instant.
    let options = Options {
        torques: TorqueTiming::Sampled,
        ..Options::default()
    };
    for noise in [0.0, 1e-4, 1e-3] {
        let run = RobotLog::read(&log(&dir, "run.csv", &truth, 10.0, 7, noise)).unwrap();
        let started = std::time::Instant::now();
        let id = identify(&run, &nominal, &options).unwrap();
        let elapsed = started.elapsed();
        let true_base = id.base.values(&truth.standard_parameters());
        let errors: Vec<f64> = (0..id.base.len())
            .map(|k| (id.estimate.values[k] - true_base[k]).abs() / id.estimate.sigma[k])
            .collect();
        let worst_sigma = errors.iter().copied().fold(0.0, f64::max);
        let relative = (&id.estimate.values - &true_base).amax() / true_base.amax();
        let held = prediction_error(&id.identified, &held_out, &options).unwrap();
        let before = prediction_error(&nominal, &held_out, &options).unwrap();
        let exact = prediction_error(&truth, &held_out, &options).unwrap();
        eprintln!(
            "noise {noise:e}: {} base parameters, condition {:.1}, |estimate - truth| \
             {relative:.2e} of the largest, worst {worst_sigma:.2} sigma; consistent set within \
             {:.2} sigma, min eig {:?}, {} iterations; held-out NRMSE nominal {}, \
             identified {}, true {}; {elapsed:.2?}",
            id.base.len(),
            id.estimate.condition,
            id.consistent.worst_sigma,
            id.consistent.min_eigenvalue,
            id.consistent.iterations,
            e3(&before),
            e3(&held),
            e3(&exact),
        );
        assert!(
            relative < 1e-4 + 0.5 * noise,
            "noise {noise:e}: {relative:e}"
        );
        assert!(
            (50.0..1000.0).contains(&id.estimate.condition),
            "{}",
            id.estimate.condition
        );
        if noise > 0.0 {
            assert!(worst_sigma < 10.0, "noise {noise:e}: {worst_sigma}");
        }
        assert!(id.consistent.min_eigenvalue.iter().all(|e| *e > 0.0));
        for j in 0..3 {
            assert!(
                held[j] < 1e-4 && before[j] > 0.1,
                "joint {j}: {held:?} against {before:?}"
            );
            assert!(exact[j] < 1e-4, "joint {j}: the true model's {exact:?}");
        }
    }
}

#[test]
fn bad_logs_are_refused_naming_the_line_and_column() {
    let dir = common::scratch!("identify-bad-logs");
    let header = "t_s,x_phi_rad,x_theta_rad,x_psi_rad,tau1_nm,tau2_nm,tau3_nm\n";
    let rows = |edit: &dyn Fn(usize, String) -> String| -> String {
        let mut text = String::from(header);
        for k in 0..200 {
            text.push_str(&edit(k, format!("{},0.1,0.2,0.3,1,2,3\n", k as f64 * 1e-3)));
        }
        text
    };
    let cases: [(&str, String, &str); 6] = [
        (
            "no torque column",
            "t_s,x_phi_rad,x_theta_rad,x_psi_rad\n0,0,0,0\n".into(),
            "no column `tau1_nm`",
        ),
        (
            "a NaN",
            rows(&|k, r| if k == 10 { r.replace("0.2", "NaN") } else { r }),
            "line 12, column 3 (`x_theta_rad`): `NaN` is not a finite number",
        ),
        (
            "degrees",
            rows(&|k, r| if k == 5 { r.replace("0.3", "30") } else { r }),
            "line 7, column 4 (`x_psi_rad`): 30.0 rad lies outside ±2π rad",
        ),
        (
            "a gap",
            rows(&|k, r| {
                if k == 50 {
                    r.replacen("0.05", "0.0505", 1)
                } else {
                    r
                }
            }),
            "line 52: the time step",
        ),
        (
            "a short row",
            rows(&|k, r| if k == 3 { "0.003,0.1\n".into() } else { r }),
            "line 5: no value in column 3 (`x_theta_rad`)",
        ),
        (
            "too few",
            format!("{header}0,0,0,0,0,0,0\n"),
            "1 samples, fewer than the 100",
        ),
    ];
    for (what, text, expect) in cases {
        let path = dir.join("bad.csv");
        std::fs::write(&path, text).unwrap();
        let message = RobotLog::read(&path).unwrap_err().to_string();
        assert!(message.contains(expect), "{what}: {message}");
        assert!(
            message.starts_with(&path.display().to_string()),
            "{what}: {message}"
        );
    }
}

#[test]
fn a_log_too_short_to_fit_or_without_torques_is_refused() {
    let dir = common::scratch!("identify-short");
    let nominal = common::default_model().params().clone();
    // 0.15 s: 150 samples, 50 of which the filter's edges take at each end.
    let short = RobotLog::read(&log(&dir, "short.csv", &truth(), 0.15, 7, 0.0)).unwrap();
    let message = identify(&short, &nominal, &Options::default())
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("fewer than the 100 a fit needs"),
        "{message}"
    );
    let mut silent = RobotLog::read(&log(&dir, "silent.csv", &truth(), 2.0, 7, 0.0)).unwrap();
    for tau in &mut silent.tau {
        tau.y = 0.0;
    }
    let message = identify(&silent, &nominal, &Options::default())
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("joint 2's torques are all zero"),
        "{message}"
    );
}

#[test]
fn a_simulated_runs_measured_columns_are_read_in_place_of_its_true_state() {
    let dir = common::scratch!("identify-measured-columns");
    let header = "t_s,x_phi_rad,x_theta_rad,x_psi_rad,xdot_phi_rad_s,xdot_theta_rad_s,\
                  xdot_psi_rad_s,tau1_nm,tau2_nm,tau3_nm,xm_phi_rad,xm_theta_rad,xm_psi_rad,\
                  xmdot_phi_rad_s,xmdot_theta_rad_s,xmdot_psi_rad_s\n";
    let mut text = String::from(header);
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        text.push_str(&format!(
            "{t},9,9,9,99,99,99,1,2,3,{},0.2,0.3,{},0.5,0.6\n",
            t / 10.0,
            0.1 + t
        ));
    }
    let path = dir.join("run.csv");
    std::fs::write(&path, &text).unwrap();
    let log = RobotLog::read(&path).unwrap();
    assert_eq!(log.x[7].x, 0.007 / 10.0);
    assert_eq!(log.x[7].y, 0.2);
    assert_eq!(log.xdot.as_ref().unwrap()[7].x, 0.1 + 0.007);
    // Only some of the measured columns is an error naming them.
    std::fs::write(&path, text.replace("xm_psi_rad", "xm_psi")).unwrap();
    let message = RobotLog::read(&path).unwrap_err().to_string();
    assert!(
        message.contains("some of the columns xm_phi_rad, xm_theta_rad, xm_psi_rad"),
        "{message}"
    );
}

#[test]
fn a_log_in_joint_space_identifies_as_its_task_space_twin() {
    let dir = common::scratch!("identify-joint-space");
    let robot = truth();
    let task = log(&dir, "task.csv", &robot, 4.0, 7, 0.0);
    // The same samples in joint space: the angles by the inverse kinematics, the rates by
    // J_sigma.
    let model = NumericModel::new(robot.clone());
    let text = std::fs::read_to_string(&task).unwrap();
    let mut joint = String::from(
        "t_s,theta1_rad,theta2_rad,theta3_rad,thetadot1_rad_s,thetadot2_rad_s,thetadot3_rad_s,tau1_nm,tau2_nm,tau3_nm\n",
    );
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|f| f.parse().unwrap()).collect();
        let (x, xdot) = (Vec3::new(v[1], v[2], v[3]), Vec3::new(v[4], v[5], v[6]));
        let k = model.kinematics(&x).unwrap();
        let thetadot = k.j_sigma * xdot;
        let _ = writeln!(
            joint,
            "{},{},{},{},{},{},{},{},{},{}",
            v[0],
            k.theta.x,
            k.theta.y,
            k.theta.z,
            thetadot.x,
            thetadot.y,
            thetadot.z,
            v[7],
            v[8],
            v[9]
        );
    }
    let joint_path = dir.join("joint.csv");
    std::fs::write(&joint_path, joint).unwrap();
    let nominal = rsp_model::model_file::load_default().unwrap();
    let (a, b) = (
        RobotLog::read(&task).unwrap(),
        RobotLog::read(&joint_path).unwrap(),
    );
    assert_eq!(b.coordinates, rsp_identify::log::Coordinates::Joint);
    // The forward kinematics recovers each pose, and the rates.
    let mapped = b.in_task_space(&nominal).unwrap();
    for k in 0..a.len() {
        assert!((mapped.x[k] - a.x[k]).amax() < 1e-10, "sample {k}");
        let (ra, rb) = (
            &a.xdot.as_ref().unwrap()[k],
            &mapped.xdot.as_ref().unwrap()[k],
        );
        assert!((ra - rb).amax() < 1e-8 * ra.amax().max(1.0), "sample {k}");
    }
    let options = Options::default();
    let (ia, ib) = (
        identify(&a, &nominal, &options).unwrap(),
        identify(&b, &nominal, &options).unwrap(),
    );
    let largest = ia.estimate.values.amax();
    assert!((&ia.estimate.values - &ib.estimate.values).amax() < 1e-7 * largest);
    // A log with neither pose is refused naming both.
    let text = std::fs::read_to_string(&joint_path).unwrap();
    std::fs::write(
        &joint_path,
        text.replacen("theta1_rad,theta2_rad,theta3_rad", "a,b,c", 1),
    )
    .unwrap();
    let message = RobotLog::read(&joint_path).unwrap_err().to_string();
    assert!(
        message.contains("neither the pose columns x_phi_rad") && message.contains("theta1_rad"),
        "{message}"
    );
}
