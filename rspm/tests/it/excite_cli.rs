//! `rspm excite`: the designed motion is checked against the numeric reference (its limits,
//! its condition number), and the log of the "real robot" of
//! `scenarios/identification/robot.toml` tracking it identifies that robot.

use rsp_model::NumericModel;
use rsp_model::base_parameters::{BaseParameters, Sampling};
use rsp_model::model_file;
use rsp_model::regressor::GeneratedRegressor;
use rsp_model::rsp_runtime::Model;
use rsp_model::rsp_runtime::nalgebra::DMatrix;
use rsp_model::rsp_runtime::regressor::DynamicsRegressor;
use rsp_model::workspace_box;

use super::{rspm, scratch, stderr};

/// A short search: three harmonics, a few hundred steps.
const SEARCH: [&str; 4] = ["--harmonics", "3", "--iterations", "300"];

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn the_designed_motion_keeps_its_limits_and_its_condition_number_in_the_reference() {
    let dir = scratch("excite-cli");
    let scenario = dir.join("excite.toml");
    let out = rspm(
        &[
            &["excite", "--out", scenario.to_str().unwrap(), "--json"][..],
            &["--max-joint-rate-deg-s", "90", "--torque-limit-nm", "1.0"],
            &SEARCH,
        ]
        .concat(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (start, designed) = (
        report["start"]["condition"].as_f64().unwrap(),
        report["designed"]["condition"].as_f64().unwrap(),
    );
    eprintln!("condition number: start {start:.2}, designed {designed:.2}");
    assert!(designed < 0.5 * start, "{designed} against {start}");
    // The scenario as simulate reads it, evaluated by the numeric reference at 1 kHz.
    let loaded = rsp_experiment::scenario::load(&scenario).unwrap();
    let nominal = model_file::load_default().unwrap();
    let reference = NumericModel::new(nominal.clone());
    // The base set excite stacks (the generated regressor's), in the reference's columns.
    let base =
        BaseParameters::of(&GeneratedRegressor::new(&nominal), &Sampling::default()).unwrap();
    let range = 0.9 * workspace_box::half_widths();
    let samples = 11_000;
    let mut w = DMatrix::zeros(3 * (samples + 1), base.len());
    let (mut top_rate, mut top_tau) = (0.0f64, 0.0f64);
    let mut block = vec![0.0; 3 * base.len()];
    for k in 0..=samples {
        let r = loaded.trajectory.at(k as f64 * 1e-3);
        assert!(
            (0..3).all(|i| r.x[i].abs() <= range[i] * (1.0 + 1e-12)),
            "t = {} s: {:?}",
            k as f64 * 1e-3,
            r.x
        );
        let kinematics = reference.kinematics(&r.x).unwrap();
        let thetadot = kinematics.j_sigma * r.xdot;
        let d = reference.dynamics(&r.x, &r.xdot).unwrap();
        let tau = d.h * r.xddot + d.c * r.xdot + d.g + nominal.friction.torque(&thetadot);
        top_rate = top_rate.max(thetadot.amax());
        top_tau = top_tau.max(tau.amax());
        let y = reference.regressor(&r.x, &r.xdot, &r.xddot).unwrap();
        base.base_columns(&y, &mut block);
        for j in 0..base.len() {
            for i in 0..3 {
                w[(3 * k + i, j)] = block[3 * j + i];
            }
        }
    }
    assert!(top_rate <= 90f64.to_radians() * (1.0 + 1e-9), "{top_rate}");
    assert!(top_tau <= 1.0 + 1e-9, "{top_tau}");
    // The tightest limit is reached: the motion is as large as the limits allow.
    assert!(report["designed"]["load"].as_f64().unwrap() > 0.99);
    for c in 0..w.ncols() {
        let norm = w.column(c).norm();
        w.column_mut(c).scale_mut(1.0 / norm);
    }
    let s = w.singular_values();
    let condition = s.max() / s.min();
    assert!(
        (condition - designed).abs() < 1e-6 * designed,
        "the reference's {condition} against the report's {designed}"
    );
}

#[test]
fn with_a_patient_the_motion_keeps_to_the_profile_and_runs_supervised_as_designed() {
    let dir = scratch("excite-profile");
    let scenario = dir.join("excite.toml");
    let profile = rsp_test_support::root().join("scenarios/patients/example.toml");
    let out = rspm(&[
        "excite",
        "--profile",
        profile.to_str().unwrap(),
        "--harmonics",
        "2",
        "--iterations",
        "100",
        "--out",
        scenario.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    // The loader refuses a motion beyond the profile's soft range or max_speed.
    let loaded = rsp_experiment::scenario::load(&scenario).unwrap();
    let patient = loaded
        .safety
        .expect("the scenario runs under the supervisor");
    let (_, speed) = loaded.trajectory.peaks(11.0, 1e-3);
    for k in 0..=11_000 {
        let r = loaded.trajectory.at(k as f64 * 1e-3);
        for i in 0..3 {
            assert!(
                r.x[i] >= patient.soft.lower[i] - 1e-12 && r.x[i] <= patient.soft.upper[i] + 1e-12
            );
        }
    }
    for i in 0..3 {
        assert!(speed[i] <= 0.8 * patient.max_speed[i] * (1.0 + 1e-9));
    }
    // Supervised, it runs as designed: the supervisor never has to shape it.
    let run = rspm(&[
        "simulate",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        dir.join("run").to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let csv = std::fs::read_to_string(dir.join("run/excite-ctc.csv")).unwrap();
    let states: std::collections::BTreeSet<&str> = csv
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').rev().nth(1))
        .collect();
    assert_eq!(states, ["running"].into(), "the supervisor's states");
}

#[test]
fn a_designed_motion_identifies_the_real_robot() {
    let dir = scratch("excite-identify");
    let root = rsp_test_support::root();
    let real = root.join("scenarios/identification/robot.toml");
    // Into a folder that does not exist yet.
    let scenario = dir.join("designed/excite.toml");
    let out = rspm(
        &[
            &["excite", "--out", scenario.to_str().unwrap()][..],
            &["--plant", real.to_str().unwrap()],
            &[
                "--model",
                root.join("models/ankle-3rcc.toml").to_str().unwrap(),
            ],
            &SEARCH,
        ]
        .concat(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    // Its model files are named relative to it, and the controllers believe the nominal.
    let text = std::fs::read_to_string(&scenario).unwrap();
    assert!(
        text.contains("plant_model = \"../../../")
            && text.contains("\n[controller_model]\nmodel = \"../"),
        "{text}"
    );
    let run = rspm(&[
        "simulate",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        dir.join("run").to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let log = dir.join("run/excite-ctc.csv");
    let identified = dir.join("identified.toml");
    let out = rspm(&[
        "identify",
        log.to_str().unwrap(),
        "--out",
        identified.to_str().unwrap(),
        "--json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let nominal = model_file::load_default().unwrap();
    let truth = model_file::load(&real).unwrap();
    let base =
        BaseParameters::of(&GeneratedRegressor::new(&nominal), &Sampling::default()).unwrap();
    let true_values = base.values(&truth.standard_parameters());
    let largest = true_values.amax();
    let worst = report["base_parameters"]
        .as_array()
        .unwrap()
        .iter()
        .zip(base.by_lead())
        .map(|(row, k)| (row["estimate"].as_f64().unwrap() - true_values[k]).abs() / largest)
        .fold(0.0, f64::max);
    eprintln!(
        "worst base error {worst:.2e} of the largest; condition {}; fit NRMSE {:?}",
        report["condition"],
        numbers(&report["fit_nrmse"])
    );
    assert!(worst < 5e-3, "{worst:e}");
}

#[test]
fn a_plant_without_its_model_or_a_limit_that_is_no_number_is_refused_before_a_search() {
    let dir = scratch("excite-refusals");
    let real = rsp_test_support::root().join("scenarios/identification/robot.toml");
    let scenario = dir.join("never/excite.toml");
    let out_arg = scenario.to_str().unwrap();
    for (args, reason) in [
        (
            vec!["--plant", real.to_str().unwrap()],
            "error: --plant needs --model: the scenario's controllers believe the model file",
        ),
        (
            vec!["--torque-limit-nm", "0"],
            "error: --torque-limit-nm 0: a limit is a positive number",
        ),
        (
            vec!["--max-joint-rate-deg-s", "NaN"],
            "error: --max-joint-rate-deg-s NaN: a limit is a positive number",
        ),
    ] {
        let out = rspm(&[&["excite", "--out", out_arg][..], &args].concat());
        // An error, exit 2 (rspm's for every failure).
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).starts_with(reason),
            "{args:?}: {}",
            stderr(&out)
        );
    }
    // Refused before anything was written, the folder included.
    assert!(!scenario.parent().unwrap().exists());
}
