//! External check: joint torques of the ARAS 3-RRR robot recorded by MSC ADAMS
//! (`tests/data/aras-3rrr/`, vendored with its licence and a README), against the numeric
//! reference loaded with `models/aras-3rrr.toml`.

use rsp_test_support as common;

use rsp_runtime::{Model, Vec3};

struct Sample {
    x: Vec3,
    xdot: Vec3,
    xddot: Vec3,
    theta: Vec3,
    tau: Vec3,
}

fn samples() -> Vec<Sample> {
    let path = common::root().join("tests/data/aras-3rrr/adams.csv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let v3 = |row: &[f64], names: [&str; 3]| {
        Vec3::new(row[col(names[0])], row[col(names[1])], row[col(names[2])])
    };
    lines
        .map(|l| {
            let row: Vec<f64> = l.split(',').map(|f| f.parse().unwrap()).collect();
            Sample {
                x: v3(&row, ["phi_rad", "theta_rad", "psi_rad"]),
                xdot: v3(&row, ["phi_dot", "theta_dot", "psi_dot"]),
                xddot: v3(&row, ["phi_ddot", "theta_ddot", "psi_ddot"]),
                theta: v3(&row, ["Theta1_rad", "Theta2_rad", "Theta3_rad"]),
                tau: v3(&row, ["tau1_adams_Nm", "tau2_adams_Nm", "tau3_adams_Nm"]),
            }
        })
        .collect()
}

#[test]
fn joint_torques_match_adams() {
    let model = common::model("aras-3rrr.toml");
    let samples = samples();
    assert_eq!(samples.len(), 201);
    let (mut max_err, mut sum_sq, mut peak, mut max_theta_err) = (0.0f64, 0.0, 0.0f64, 0.0f64);
    for s in &samples {
        let d = model.dynamics(&s.x, &s.xdot).unwrap();
        let tau = d.h * s.xddot + d.c * s.xdot + d.g;
        let err = tau - s.tau;
        max_err = max_err.max(err.amax());
        sum_sq += err.norm_squared();
        peak = peak.max(s.tau.amax());
        let k = model.kinematics(&s.x).unwrap();
        max_theta_err = max_theta_err.max((k.theta - s.theta).amax());
    }
    let rms = (sum_sq / (3 * samples.len()) as f64).sqrt();
    eprintln!(
        "ARAS vs ADAMS: peak {peak:.4} N·m, max error {max_err:.3e} N·m ({:.4} %), RMS {rms:.3e} N·m ({:.4} %), max Theta error {max_theta_err:.2e} rad",
        100.0 * max_err / peak,
        100.0 * rms / peak
    );
    assert!(max_theta_err < 1e-9);
    assert!(max_err <= 0.002 * peak);
    assert!(rms <= 0.0005 * peak);
}
