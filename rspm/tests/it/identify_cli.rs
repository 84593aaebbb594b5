//! `rspm identify` on logs of `rspm simulate`: the "real robot" of
//! `scenarios/identification/robot.toml` (its bodies off the nominal by up to a
//! quarter, joint friction), which the fit never sees except through its torques.

use rsp_model::base_parameters::{BaseParameters, Sampling};
use rsp_model::model_file;
use rsp_model::regressor::GeneratedRegressor;

use super::{rspm, scratch, stderr};

/// `rspm simulate` of the fixture scenario `name` into `dir`; its run CSV.
fn simulate(name: &str, dir: &std::path::Path) -> String {
    let scenario = format!("scenarios/identification/{name}.toml");
    let out = dir.join(name);
    let run = rspm(&[
        "simulate",
        "--scenario",
        &scenario,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    out.join(format!("identification-{name}-ctc.csv"))
        .display()
        .to_string()
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn identify_finds_the_real_robot_in_simulate_logs() {
    let dir = scratch("identify-cli");
    let run = simulate("excite", &dir);
    let held_out = simulate("held-out", &dir);
    let identified = dir.join("identified.toml");
    let out = rspm(&[
        "identify",
        &run,
        "--out",
        identified.to_str().unwrap(),
        "--validate",
        &held_out,
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The truth's base parameters, in the report's order (by lead).
    let nominal = model_file::load_default().unwrap();
    let truth =
        model_file::load(rsp_test_support::root().join("scenarios/identification/robot.toml"))
            .unwrap();
    let base =
        BaseParameters::of(&GeneratedRegressor::new(&nominal), &Sampling::default()).unwrap();
    let true_values = base.values(&truth.standard_parameters());
    let rows = report["base_parameters"].as_array().unwrap();
    assert_eq!(rows.len(), base.len());
    let largest = true_values.amax();
    let mut worst = 0.0f64;
    for (row, k) in rows.iter().zip(base.by_lead()) {
        let estimate = row["estimate"].as_f64().unwrap();
        worst = worst.max((estimate - true_values[k]).abs() / largest);
        if row["formula"].as_str().unwrap().starts_with("friction") {
            // Each joint's friction, within 2 % of the truth's.
            let t = true_values[k];
            assert!(
                (estimate - t).abs() <= 0.02 * t,
                "{}: {estimate} against {t}",
                row["formula"]
            );
        }
    }
    let held = &report["held_out_nrmse"];
    let (before, after) = (numbers(&held["nominal"]), numbers(&held["identified"]));
    eprintln!(
        "worst base error {worst:.2e} of the largest; held-out NRMSE {before:?} -> {after:?}"
    );
    assert!(worst < 5e-3, "{worst:e}");
    for j in 0..3 {
        assert!(
            after[j] < 0.05 * before[j],
            "joint {j}: {after:?} against {before:?}"
        );
    }
    let eigenvalues = numbers(&report["consistent"]["min_pseudo_inertia_eigenvalue"]);
    assert!(eigenvalues.iter().all(|e| *e > 0.0), "{eigenvalues:?}");
    // The identified model file is a model file: it loads, and simulate takes it.
    let model = model_file::load(&identified).unwrap();
    assert_eq!(model.name, "ankle-3rcc-identified");
    assert!(model.friction.viscous.iter().all(|v| *v > 0.0));
    let ik = rspm(&[
        "ik",
        "--model",
        identified.to_str().unwrap(),
        "5",
        "-3",
        "2",
    ]);
    assert!(ik.status.success(), "{}", stderr(&ik));
    // CTC on the real robot believing the nominal, the identified and the true model.
    let root = rsp_test_support::root();
    let real = root.join("scenarios/identification/robot.toml");
    let believed = [
        ("nominal", root.join("models/ankle-3rcc.toml")),
        ("identified", identified.clone()),
        ("true", real.clone()),
    ];
    let errors: Vec<f64> = believed
        .iter()
        .map(|(name, model)| {
            let scenario = dir.join(format!("ctc-{name}.toml"));
            std::fs::write(
                &scenario,
                format!(
                    "schema = 2\nname = \"ctc-{name}\"\nduration_s = 4.0\ncontrollers = [\"ctc\"]\n\
                     plant_model = {real:?}\n[trajectory]\nramp_s = 1.0\n[[trajectory.terms]]\n\
                     axis = \"theta\"\namplitude_deg = 25.0\nfrequency_hz = 0.4\n\
                     [controller_model]\nmodel = {model:?}\n"
                ),
            )
            .unwrap();
            let out = dir.join(format!("ctc-{name}"));
            let run = rspm(&[
                "simulate",
                "--scenario",
                scenario.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ]);
            assert!(run.status.success(), "{}", stderr(&run));
            let results: serde_json::Value =
                serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
            results[0]["max_err_deg"].as_f64().unwrap()
        })
        .collect();
    eprintln!("CTC max |e| believing nominal, identified, true: {errors:?} deg");
    // The controllers' bundle has no friction, so even the true model leaves its share.
    assert!(errors[1] < 0.8 * errors[0], "{errors:?}");
    assert!(
        (errors[1] - errors[2]).abs() < 0.01 * errors[2],
        "{errors:?}"
    );
}

#[test]
fn identify_refuses_a_log_without_its_columns_or_motion() {
    let dir = scratch("identify-refusals");
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "t_s,x_phi_rad,x_theta_rad\n0,0,0\n").unwrap();
    let out_file = dir.join("out.toml");
    let out = rspm(&[
        "identify",
        bad.to_str().unwrap(),
        "--out",
        out_file.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("no column `x_psi_rad`"),
        "{}",
        stderr(&out)
    );
    // A robot at rest excites nothing.
    let mut text = String::from("t_s,x_phi_rad,x_theta_rad,x_psi_rad,tau1_nm,tau2_nm,tau3_nm\n");
    for k in 0..2000 {
        text.push_str(&format!("{},0,0,0,0.1,0.1,0.1\n", k as f64 * 1e-3));
    }
    let still = dir.join("still.csv");
    std::fs::write(&still, text).unwrap();
    let out = rspm(&[
        "identify",
        still.to_str().unwrap(),
        "--out",
        out_file.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("does not excite every base parameter"),
        "{}",
        stderr(&out)
    );
    assert!(!out_file.exists());
}
