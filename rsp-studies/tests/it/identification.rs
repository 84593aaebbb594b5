//! The identification study: on rsp-sim at every noise level the real robot's base
//! parameters are found and its held-out torques predicted, CTC tracks better believing
//! the identified model than the nominal and as well as believing the true one, the
//! momentum observer gives the ankle's LPM of its true resistance in Table V's four
//! cases, and the report's numbers are the study's.

use rsp_experiment::output::{Inputs as Protected, Staged};
use rsp_studies::identification::{self, Inputs, NOISE_LEVELS};
use rsp_test_support as common;

#[test]
fn the_real_robot_is_identified_at_every_noise_level_and_the_ankle_from_its_observer() {
    let dir = common::scratch!("identification-study");
    let out = dir.join("out");
    let inputs = Inputs {
        dir: common::root().join("scenarios/identification"),
        manifests: Vec::new(),
    };
    let mut staged = Staged::new(&out, &Protected::none()).unwrap();
    let (v, report) = identification::write(&mut staged, &inputs).unwrap();
    staged.commit().unwrap();
    assert_eq!(v.cases.len(), NOISE_LEVELS.len());
    for c in &v.cases {
        let [nominal, identified, truth] = c.held_out;
        eprintln!(
            "noise {}: worst base error {:.2e} ({:.1} σ); held-out NRMSE {nominal:?} -> \
             {identified:?}, true {truth:?}",
            c.noise,
            c.worst_error(),
            c.worst_in_sigma()
        );
        assert!(c.worst_error() < 3e-3, "{}: {:e}", c.noise, c.worst_error());
        for j in 0..3 {
            // A fiftieth of the nominal model's error, and within 5 % of the truth's own
            // (the filter's floor).
            assert!(
                identified[j] < 0.02 * nominal[j],
                "{}: {identified:?}",
                c.noise
            );
            assert!(
                identified[j] < 1.05 * truth[j],
                "{}: {identified:?}",
                c.noise
            );
        }
        // Every row of the table is this case's.
        let row = format!(
            "| rsp-sim | {} % | {} | {:.1} | {:.2e} |",
            100.0 * c.noise,
            c.identification.estimate.samples,
            c.identification.estimate.condition,
            c.worst_error()
        );
        assert!(report.contains(&row), "{row} not in the report");
    }
    let err = |believed: &str, controller: &str| {
        v.tracking
            .iter()
            .find(|t| t.believed.starts_with(believed) && t.controller == controller)
            .and_then(|t| t.max_err_deg)
            .unwrap()
    };
    let (nominal, identified, truth) = (
        err("nominal", "ctc"),
        err("identified", "ctc"),
        err("true", "ctc"),
    );
    eprintln!(
        "CTC max |e_x|: nominal {nominal:.3}°, identified {identified:.3}°, true {truth:.3}°"
    );
    assert!(identified < 0.8 * nominal);
    assert!((identified - truth).abs() < 0.02 * truth);
    // The ankle: the observer's estimate gives the LPM of the true resistance whatever the
    // controllers' LPM was, and the loop's area.
    assert_eq!(v.ankle.len(), 4);
    for a in &v.ankle {
        let (e, t) = (&a.estimated, &a.true_fit);
        eprintln!(
            "{}: estimate {:.3}, {:.4}, {:.4}; truth's fit {:.3}, {:.4}, {:.4}; loop {:.3} / {:.3} J",
            a.case,
            e.f_r0_nm,
            e.k_df_nm_per_deg,
            e.k_pf_nm_per_deg,
            t.f_r0_nm,
            t.k_df_nm_per_deg,
            t.k_pf_nm_per_deg,
            a.loop_area_j[0],
            a.loop_area_j[1]
        );
        assert!((e.f_r0_nm - t.f_r0_nm).abs() < 0.05, "{}", a.case);
        assert!(
            (e.k_df_nm_per_deg - t.k_df_nm_per_deg).abs() < 0.005,
            "{}",
            a.case
        );
        assert!(
            (e.k_pf_nm_per_deg - t.k_pf_nm_per_deg).abs() < 0.01,
            "{}",
            a.case
        );
        assert!(
            (a.loop_area_j[0] / a.loop_area_j[1] - 1.0).abs() < 0.15,
            "{}",
            a.case
        );
        // The truth's fit is the simulated ankle's spring within the loop's half-width.
        assert!((t.f_r0_nm - a.ankle[0]).abs() < 0.4);
        assert!((t.k_pf_nm_per_deg - a.ankle[2]).abs() < 0.05 * a.ankle[2]);
        let row = format!(
            "| {} | {:.3} N·m/deg | {:.3} N·m/deg | {:.2} N·m | {:.3} J |",
            a.case, e.k_df_nm_per_deg, e.k_pf_nm_per_deg, e.f_r0_nm, a.loop_area_j[0]
        );
        assert!(report.contains(&row), "{row} not in the report");
    }
    assert!(out.join(identification::ANKLE_FIGURE).is_file());
    // The written report and numbers, and the models the controllers believed.
    assert_eq!(
        std::fs::read_to_string(out.join("report.md")).unwrap(),
        report
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("validation.json")).unwrap())
            .unwrap();
    assert_eq!(json["cases"].as_array().unwrap().len(), v.cases.len());
    let identified_file = out.join("models/identified-rsp-sim.toml");
    let model = rsp_model::model_file::load(&identified_file).unwrap();
    let (read, found) = (
        model.standard_parameters(),
        v.cases
            .last()
            .unwrap()
            .identification
            .identified
            .standard_parameters(),
    );
    assert!(
        (read - found).amax() <= 1e-12 * found.amax(),
        "{read} against {found}"
    );
}
