//! Scenario files: every shipped one loads; every rejection names the field; schema-1
//! files load with their schema-1 meaning or say exactly what to change; runs too large to
//! compute, names that would escape the output folder and disturbances outside the run
//! are refused at load.

use rsp_test_support as common;

use rsp_experiment::scenario::{self, ControllerKind};

fn text() -> String {
    std::fs::read_to_string(common::root().join("scenarios/table4-disturbance.toml")).unwrap()
}

fn parse(t: &str) -> Result<scenario::Scenario, scenario::ScenarioError> {
    scenario::parse(t, "edited.toml", &common::root().join("scenarios"))
}

fn error_of(from: &str, to: &str) -> String {
    let t = text();
    assert!(t.contains(from), "fixture lacks {from:?}");
    match parse(&t.replacen(from, to, 1)) {
        Ok(_) => panic!("accepted {from:?} -> {to:?}"),
        Err(e) => e.to_string(),
    }
}

/// The error of the scenario with `extra` appended (tables must come last in TOML).
fn error_with(extra: &str) -> String {
    match parse(&format!("{}\n{extra}\n", text())) {
        Ok(_) => panic!("accepted {extra:?}"),
        Err(e) => e.to_string(),
    }
}

fn shipped() -> Vec<(std::path::PathBuf, String)> {
    let mut files: Vec<_> = std::fs::read_dir(common::root().join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let t = std::fs::read_to_string(&p).unwrap();
            (p, t)
        })
        .collect()
}

#[test]
fn every_shipped_scenario_loads() {
    let files = shipped();
    for (path, _) in &files {
        let s = scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(path.file_stem().unwrap().to_str().unwrap(), s.name);
        assert_eq!(s.source.file.schema, scenario::SCHEMA_VERSION);
    }
    assert_eq!(files.len(), 13, "the shipped scenarios");
}

#[test]
fn schema_1_files_keep_their_meaning_or_say_what_to_change() {
    // Every shipped file read as schema 1: where it names a controller whose meaning
    // changed in schema 2 it is refused with the change to make; otherwise it loads to
    // exactly the scenario it is under schema 2.
    let changed = ["stbc", "smc-tde", "stbc+lpm", "stbc+rlpm"];
    let (mut loaded, mut refused) = (0, 0);
    for (path, t) in shipped() {
        let v1 = t.replacen("schema = 2", "schema = 1", 1);
        let s2 = scenario::load(&path).unwrap();
        match parse(&v1) {
            Ok(s1) => {
                loaded += 1;
                assert!(
                    s2.controllers.iter().all(|k| !changed.contains(&k.name())),
                    "{}",
                    path.display()
                );
                assert_eq!(s1.controllers, s2.controllers);
                assert_eq!(s1.gains, s2.gains);
                assert_eq!(s1.trajectory, s2.trajectory);
            }
            Err(e) => {
                refused += 1;
                let m = e.to_string();
                assert!(m.contains("set `schema = 2`"), "{m}");
                let names: Vec<&str> = s2.controllers.iter().map(|k| k.name()).collect();
                for (i, name) in names.iter().enumerate() {
                    if changed.contains(name) {
                        assert!(m.contains(&format!("`controllers[{i}]`")), "{m}");
                    }
                }
            }
        }
    }
    assert_eq!(loaded + refused, shipped().len());
    assert_eq!(
        refused, 13,
        "every shipped scenario names a retyped controller"
    );
    // A schema-1 file with only unchanged controllers loads.
    let t = text()
        .replacen("schema = 2", "schema = 1", 1)
        .replacen(
            "controllers = [\"stbc\", \"ctc\", \"smc\", \"smc-tde\", \"stbc-elementwise\", \"stbc-integral\"]",
            "controllers = [\"ctc\", \"smc\"]",
            1,
        );
    let s = parse(&t).unwrap();
    assert_eq!(s.controllers, [ControllerKind::Ctc, ControllerKind::Smc]);
    // With version 1's defaults, pinned here as they were (SMC's boundary layer 1 rad/s,
    // CTC's Kp = Kd = 225): the file means what it meant.
    assert_eq!(s.gains.smc.boundary_layer, rsp_runtime::Vec3::repeat(1.0));
    assert_eq!(s.gains.ctc.kp.x, 225.0);
    assert_eq!(s.gains.ctc.kd.x, 225.0);
    let v2 = parse(&t.replacen("schema = 1", "schema = 2", 1)).unwrap();
    assert_eq!(v2.gains.smc.boundary_layer.x, 0.1);
    // Schema 1's [gains.stbc] (the integral STBC's gains) is refused saying where they go.
    let m = match parse(&(t + "\n[gains.stbc]\nepsilon = 1e-4\n")) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("schema-1 [gains.stbc] accepted"),
    };
    assert!(
        m.contains("`gains.stbc`") && m.contains("[gains.stbc-integral] with `leakage`"),
        "{m}"
    );
}

#[test]
fn rejections_name_the_field() {
    for (from, to, expect) in [
        (
            "schema = 2",
            "schema = 3",
            "`schema`: unsupported scenario version 3",
        ),
        (
            "duration_s = 10.0",
            "duration_s = -1.0",
            "`duration_s`: -1 s is outside the allowed range (0, 86400] s: a run is at most a day",
        ),
        (
            "substeps = 4",
            "substeps = 0",
            "`substeps`: must be 1 to 100",
        ),
        (
            "\"smc-tde\",",
            "\"smc-tde\", \"smc\",",
            "`controllers[4]`: `smc` is listed twice",
        ),
        (
            "joint = 2",
            "joint = 4",
            "`disturbance.pulses[1].joint`: must be 1, 2 or 3",
        ),
        (
            "amplitude_deg = 25.0",
            "amplitude_deg = 45.0",
            "`trajectory`: the desired motion leaves the workspace box on axis theta",
        ),
        (
            "end_s = 4.3",
            "end_s = 3.0",
            "`disturbance.pulses[0]`: needs start_s < end_s",
        ),
        (
            "relative_amplitude = 1e-4",
            "relative_amplitude = -1.0",
            "`noise.relative_amplitude`",
        ),
        (
            // Its rate's peak would overflow the noise generator's range (a panic):
            // refused at load.
            "frequency_hz = 0.2",
            "frequency_hz = 2.8e307",
            "`trajectory.terms[0].frequency_hz`: 2.8e307 Hz is outside the allowed range [0, 500] Hz",
        ),
        (
            "relative_amplitude = 1e-4",
            "relative_amplitude = 1e300",
            "`noise.relative_amplitude`: 1e300 is more than the signal's own peak",
        ),
        (
            "duration_s = 10.0",
            "duration_s = 10.0\ntorque_limit_nm = 0.0",
            "`torque_limit_nm`",
        ),
    ] {
        let m = error_of(from, to);
        assert!(
            m.starts_with("edited.toml: invalid scenario") && m.contains(expect),
            "{m}\nlacks {expect}"
        );
    }
}

#[test]
fn misspelt_names_and_gains_fail_at_load_naming_them() {
    let m = error_of("duration_s = 10.0", "duration_s = 10.0\nduration_ms = 5");
    assert!(m.contains("unknown field `duration_ms`"), "{m}");
    let m = error_of("\"smc-tde\",", "\"pid\",");
    assert!(
        m.contains("unknown variant `pid`") && m.contains("stbc-integral"),
        "{m}"
    );
    let m = error_of("axis = \"theta\"", "axis = \"yaw\"");
    assert!(
        m.contains("unknown variant `yaw`") && m.contains("phi"),
        "{m}"
    );
    let m = error_with("[gains.stbc]\nga = -1.0");
    assert!(
        m.contains("`gains.stbc.ga`: -1 is outside the allowed range [1e-6, 1000000]"),
        "{m}"
    );
    let m = error_with("[gains.stbc]\ngamma = 3.0");
    assert!(m.contains("unknown field `gamma`"), "{m}");
    let m = error_with("[gains.lqr]\nkp = 1.0");
    assert!(m.contains("unknown field `lqr`"), "{m}");
    let m = error_with("[controller_model]\ninertia_reading = \"masses\"");
    assert!(
        m.contains("unknown variant `masses`") && m.contains("tensors-only"),
        "{m}"
    );
    let t = text()
        .replacen(
            "duration_s = 10.0",
            "duration_s = 10.0\nplant_model = \"../models/aras-3rrr.toml\"",
            1,
        )
        .replacen("amplitude_deg = 25.0", "amplitude_deg = 5.0", 1)
        + "\n[controller_model]\nkinematic_scale = 1.1\n";
    let m = parse(&t).unwrap_err().to_string();
    assert!(
        m.contains("kinematic parameters can only be perturbed in the `cones` form"),
        "{m}"
    );
}

#[test]
fn names_that_would_leave_the_output_folder_are_refused() {
    for bad in [
        "../../escaped",
        "/tmp/abs",
        "",
        "sub/dir",
        ".hidden",
        "a b",
        "x\\y",
    ] {
        let m = error_of("name = \"table4-disturbance\"", &format!("name = {bad:?}"));
        assert!(
            m.contains("`name`") && m.contains("not a valid scenario name"),
            "{bad}: {m}"
        );
    }
    let ok = text().replacen("name = \"table4-disturbance\"", "name = \"A.b_c-9\"", 1);
    assert_eq!(parse(&ok).unwrap().name, "A.b_c-9");
}

#[test]
fn runs_too_large_to_compute_are_refused_with_the_figure_and_the_limit() {
    for (from, to, expect) in [
        (
            "duration_s = 10.0",
            "duration_s = 1e9",
            "`duration_s`: 1000000000 s is outside the allowed range (0, 86400] s",
        ),
        (
            "duration_s = 10.0",
            "duration_s = 5e4",
            "5.000e7 control ticks; the limit is 1e7",
        ),
        (
            "control_rate_hz = 1000.0",
            "control_rate_hz = 1e9",
            "`control_rate_hz`: 1000000000 Hz is outside the allowed range [1, 100000] Hz",
        ),
        (
            "substeps = 4",
            "substeps = 100",
            "10000 ticks × 100 substeps is 1.000e6",
        ),
        (
            "control_rate_hz = 1000.0",
            "control_rate_hz = 1e-9",
            "`control_rate_hz`: 1e-9 Hz is outside the allowed range [1, 100000] Hz",
        ),
    ] {
        let started = std::time::Instant::now();
        let t = text().replacen(from, to, 1);
        match parse(&t) {
            Err(e) => {
                let m = e.to_string();
                assert!(m.contains(expect), "{to}: {m}");
            }
            // 10,000 ticks × 100 substeps is within the limit: it must load.
            Ok(s) => assert_eq!((to, s.ticks()), ("substeps = 100", 10_000)),
        }
        assert!(started.elapsed().as_secs() < 5, "{to} took long to refuse");
    }
}

#[test]
fn disturbances_outside_the_run_are_refused() {
    let m = error_of("start_s = 4.0", "start_s = -1.0");
    assert!(
        m.contains(
            "`disturbance.pulses[0].start_s`: -1 s is outside the allowed range [0, 86400] s"
        ),
        "{m}"
    );
    let m = error_of("start_s = 4.0\nend_s = 4.3", "start_s = 40.0\nend_s = 41.0");
    assert!(
        m.contains("starts at 40 s, outside the run [0, 10) s"),
        "{m}"
    );
}

#[test]
fn a_missing_plant_model_names_the_scenario_and_the_field() {
    let t = text().replacen(
        "duration_s = 10.0",
        "duration_s = 10.0\nplant_model = \"../models/nope.toml\"",
        1,
    );
    let m = parse(&t).unwrap_err().to_string();
    assert!(
        m.starts_with("edited.toml: invalid scenario")
            && m.contains("`plant_model`: cannot read `../models/nope.toml`"),
        "{m}"
    );
}

#[test]
fn the_controllers_may_believe_another_model_file_which_the_scales_multiply() {
    // The ARAS robot's model file as the controllers' model of the default plant.
    let t = text()
        + "\n[controller_model]\nmodel = \"../models/aras-3rrr.toml\"\ninertia_scale = 1.5\n";
    let s = parse(&t).unwrap();
    let aras = rsp_model::model_file::load(common::root().join("models/aras-3rrr.toml")).unwrap();
    assert_eq!(s.plant, *common::default_model().params());
    assert_eq!(s.controller_model.limbs, aras.limbs);
    assert!((s.controller_model.platform.mass - 1.5 * aras.platform.mass).abs() < 1e-12);
    let m = parse(&(text() + "\n[controller_model]\nmodel = \"../models/nope.toml\"\n"))
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("`controller_model.model`: cannot read `../models/nope.toml`"),
        "{m}"
    );
}

#[test]
fn gain_overrides_apply_and_mbar_comes_from_the_controller_model() {
    let t = text()
        + "\n[gains.smc]\nboundary_layer = 0.2\n[gains.ctc]\nkp = 100.0\n[gains.smc-tde]\nmbar_scale = 0.25\n";
    let s = parse(&t).unwrap();
    assert_eq!(s.gains.smc.boundary_layer.x, 0.2);
    assert_eq!(s.gains.ctc.kp.x, 100.0);
    assert_eq!(s.gains.ctc.kd.x, 225.0);
    let default = parse(&text()).unwrap();
    let ratio = s
        .gains
        .smc_tde
        .mbar
        .component_div(&default.gains.smc_tde.mbar);
    assert!(
        ratio
            .iter()
            .all(|r| (r - 0.25 / default.gains.mbar_scale).abs() < 1e-12)
    );
    // Mbar is full, not diagonal (docs/model.md §8).
    let m = default.gains.smc_tde.mbar;
    assert!(m[(0, 1)].abs() > 0.1 * m[(0, 0)].abs());
}

#[test]
fn a_command_line_override_goes_through_the_same_validation() {
    // Table IV's scenario has no [lpm]: naming a compensated controller is refused as it
    // would be in the file.
    let s = parse(&text()).unwrap();
    let e = s
        .variant(|f| f.controllers = vec![ControllerKind::StbcRlpm])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`lpm`: controller `stbc+rlpm` needs an [lpm] table"),
        "{e}"
    );
    let e = s
        .variant(|f| f.controllers = vec![ControllerKind::Ctc, ControllerKind::Ctc])
        .unwrap_err()
        .to_string();
    assert!(e.contains("`controllers[1]`: `ctc` is listed twice"), "{e}");
}
