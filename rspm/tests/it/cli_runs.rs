//! The `rspm simulate` command against hostile and careless input: names that would leave
//! the output folder, runs too large to compute, overrides that skip validation, output
//! folders that cannot be written, and failures midway (which must leave the folder as it
//! was). Every case is a regression test, with its exact input.

use rsp_test_support as common;

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::{rspm, scratch, stderr};

/// The shipped Table IV disturbance scenario, shortened to `duration` s, with `edit`
/// applied to its text, written into `dir`.
fn scenario(dir: &Path, duration: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(common::root().join("scenarios/table4-disturbance.toml"))
        .unwrap()
        .replacen("duration_s = 10.0", &format!("duration_s = {duration}"), 1)
        .replacen(
            "controllers = [\"stbc\", \"ctc\", \"smc\", \"smc-tde\", \"stbc-elementwise\", \"stbc-integral\"]",
            "controllers = [\"stbc\", \"ctc\"]",
            1,
        );
    // Pulses after the shortened end would be refused: keep those that start within it.
    let text = text
        .replace("start_s = 4.0", "start_s = 0.2")
        .replace("end_s = 4.3", "end_s = 0.3");
    let text = text
        .replace("start_s = 6.0", "start_s = 0.4")
        .replace("end_s = 6.3", "end_s = 0.5");
    let text = text
        .replace("start_s = 8.0", "start_s = 0.6")
        .replace("end_s = 8.3", "end_s = 0.7");
    let text = text
        .replace("start_s = 1.0", "start_s = 0.1")
        .replace("end_s = 9.0", "end_s = 0.9");
    let path = dir.join("s.toml");
    std::fs::write(&path, edit(text)).unwrap();
    path
}

fn simulate(scenario: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "simulate",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    rspm(&args)
}

/// Every file under `dir`, relative, sorted.
fn files(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                found.push(p.strip_prefix(dir).unwrap().display().to_string());
            }
        }
    }
    found.sort();
    found
}

#[test]
fn a_run_streams_its_csvs_and_writes_the_summary() {
    let dir = scratch("cli-runs-ok");
    let s = scenario(&dir, "1.0", |t| t);
    let out = dir.join("out");
    let o = simulate(&s, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        files(&out),
        [
            ".rspm-output.json",
            "results.json",
            "summary.csv",
            "table4-disturbance-ctc.csv",
            "table4-disturbance-stbc.csv"
        ]
    );
    let csv = std::fs::read_to_string(out.join("table4-disturbance-stbc.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 1000);
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert!(results[0]["roughness_nm"].as_f64().unwrap() > 0.0);
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert!(summary.starts_with(rsp_experiment::results::SUMMARY_HEADER));
    assert_eq!(summary.lines().count(), 3);
}

#[test]
fn scenario_names_cannot_write_outside_the_output_folder() {
    for name in ["../../escaped", "/tmp/rspm-absolute", "", "sub/dir"] {
        let dir = scratch("cli-runs-name");
        let s = scenario(&dir, "1.0", |t| {
            t.replacen(
                "name = \"table4-disturbance\"",
                &format!("name = {name:?}"),
                1,
            )
        });
        let out = dir.join("a").join("b").join("out");
        let o = simulate(&s, &out, &[]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("not a valid scenario name"),
            "{}",
            stderr(&o)
        );
        // Refused at load: nothing written anywhere.
        assert!(!out.exists());
        assert_eq!(files(&dir), ["s.toml"], "{name}");
    }
    assert!(!Path::new("/tmp/rspm-absolute-stbc.csv").exists());
}

#[test]
fn runs_too_long_are_refused_at_once() {
    for (field, value, expect) in [
        (
            "duration_s = 1.0",
            "duration_s = 1e9",
            "`duration_s`: 1000000000 s is outside the allowed range (0, 86400] s",
        ),
        ("duration_s = 1.0", "duration_s = 5e4", "the limit is 1e7"),
        (
            "control_rate_hz = 1000.0",
            "control_rate_hz = 1e9",
            "`control_rate_hz`: 1000000000 Hz is outside the allowed range [1, 100000] Hz",
        ),
    ] {
        let dir = scratch("cli-runs-long");
        let s = scenario(&dir, "1.0", |t| t.replacen(field, value, 1));
        let started = std::time::Instant::now();
        let o = simulate(&s, &dir.join("out"), &[]);
        assert_eq!(o.status.code(), Some(2), "{value}");
        assert!(stderr(&o).contains(expect), "{value}: {}", stderr(&o));
        assert!(started.elapsed().as_secs() < 10, "{value}");
    }
}

#[test]
fn a_command_line_controller_is_validated_and_its_problems_are_the_options() {
    let dir = scratch("cli-runs-override");
    let s = scenario(&dir, "1.0", |t| t);
    let out = dir.join("out");
    let o = simulate(&s, &out, &["--controller", "stbc+rlpm"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        stderr(&o),
        format!(
            "error: --controller stbc+rlpm needs the scenario's [lpm] table, which {} has not\n",
            s.display()
        )
    );
    let o = simulate(&s, &out, &["--controller", "ctc", "--controller", "ctc"]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(stderr(&o), "error: --controller ctc is given twice\n");
    // An unknown name lists every accepted one.
    let o = simulate(&s, &out, &["--controller", "pid"]);
    assert_eq!(o.status.code(), Some(2));
    for k in rsp_experiment::scenario::ControllerKind::EVERY {
        assert!(
            stderr(&o).contains(k.name()),
            "{}: {}",
            k.name(),
            stderr(&o)
        );
    }
    assert!(!out.exists());
}

#[test]
fn an_unwritable_output_folder_fails_before_any_run() {
    let dir = scratch("cli-runs-unwritable");
    // A 10 s scenario: if it ran first, the test would notice the time.
    let s = scenario(&dir, "10.0", |t| t);
    let blocker = dir.join("file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let started = std::time::Instant::now();
    let o = simulate(&s, &blocker.join("out"), &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(&blocker.join("out").display().to_string()),
        "{}",
        stderr(&o)
    );
    assert!(started.elapsed().as_secs_f64() < 2.0);
}

#[test]
fn a_folder_rspm_did_not_write_fails_before_any_run_and_is_left_as_it_was() {
    let dir = scratch("cli-runs-midway");
    let s = scenario(&dir, "1.0", |t| t);
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("table4-disturbance-ctc.csv")).unwrap();
    std::fs::write(out.join("results.json"), "old").unwrap();
    std::fs::write(out.join("table4-disturbance-stbc.csv"), "old").unwrap();
    let o = simulate(&s, &out, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(
            "is not an output of rspm's (it holds results.json, table4-disturbance-ctc.csv, \
             table4-disturbance-stbc.csv)"
        ),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        std::fs::read_to_string(out.join("results.json")).unwrap(),
        "old"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("table4-disturbance-stbc.csv")).unwrap(),
        "old"
    );
    assert_eq!(files(&out), ["results.json", "table4-disturbance-stbc.csv"]);
}

/// The shipped scenario `name` with `from` replaced by `to` (once, present), written into
/// `dir`.
fn shipped_with(dir: &Path, name: &str, from: &str, to: &str) -> PathBuf {
    let text = std::fs::read_to_string(common::root().join("scenarios").join(name)).unwrap();
    assert!(text.contains(from), "{name} lacks {from:?}");
    let path = dir.join(name);
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path
}

/// A refused run: exit 2, nothing written, and the message (returned).
fn refused(s: &Path, dir: &Path, extra: &[&str]) -> String {
    let out = dir.join("out");
    let o = simulate(s, &out, extra);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!out.exists());
    stderr(&o)
}

#[test]
fn finite_but_absurd_values_are_refused_naming_the_key_the_value_and_the_range() {
    for (file, from, to, expect) in [
        (
            "table4-disturbance.toml",
            "frequency_hz = 3.0",
            "frequency_hz = 1e308",
            "`disturbance.sines[0].frequency_hz`: 1e308 Hz is outside the allowed range [0, 2000] Hz",
        ),
        (
            "table4-disturbance.toml",
            "torque_nm = 1.5",
            "torque_nm = 1e308",
            "`disturbance.pulses[0].torque_nm`: 1e308 N·m is outside the allowed range [-100000, 100000] N·m",
        ),
        (
            "table4-disturbance.toml",
            "ramp_s = 2.0",
            "ramp_s = 1e-300",
            "`trajectory.ramp_s`: 1e-300 s is outside the allowed range [0.001, 86400] s: 0 for none",
        ),
        (
            "table5-case1.toml",
            "k_df_nm_per_deg = 0.04",
            "k_df_nm_per_deg = 1e308",
            "`ankle.k_df_nm_per_deg`: 1e308 N·m/deg is outside the allowed range (0, 1000] N·m/deg",
        ),
        (
            "table5-case1.toml",
            "k_pf_nm_per_deg = 0.36\nobserver_gain",
            "k_pf_nm_per_deg = 1e308\nobserver_gain",
            "`lpm.k_pf_nm_per_deg`: 1e308 N·m/deg is outside the allowed range [-1000, 1000] N·m/deg",
        ),
        (
            "table5-case1.toml",
            "blend_deg = 2.0",
            "blend_deg = 1e-300",
            "`ankle.blend_deg`: 1e-300 deg is outside the allowed range [0.001, 90] deg",
        ),
        (
            "table4-disturbance.toml",
            "amplitude_nm = 0.5",
            "amplitude_nm = -1e308",
            "`disturbance.sines[0].amplitude_nm`: -1e308 N·m is outside the allowed range",
        ),
        (
            "table4-disturbance.toml",
            "seed = 2024",
            "seed = 2024\n[gains.smc]\nboundary_layer = 1e-300",
            "`gains.smc.boundary_layer`: 1e-300 is outside the allowed range [1e-6, 1000000]",
        ),
        (
            "table4-upper.toml",
            "kinematic_scale = 1.15",
            "kinematic_scale = 1e308",
            "`controller_model.kinematic_scale`: 1e308 is outside the allowed range [0.01, 100]",
        ),
    ] {
        let dir = scratch("cli-runs-absurd");
        let m = refused(&shipped_with(&dir, file, from, to), &dir, &[]);
        assert!(m.contains(expect), "{to}: {m}");
    }
}

#[test]
fn numbers_in_messages_print_compactly() {
    let dir = scratch("cli-runs-compact");
    let s = shipped_with(
        &dir,
        "table4-disturbance.toml",
        "end_s = 4.3",
        "end_s = -1e300",
    );
    let m = refused(&s, &dir, &[]);
    assert!(
        m.contains(
            "`disturbance.pulses[0].end_s`: -1e300 s is outside the allowed range [0, 86400] s"
        ),
        "{m}"
    );
    let s = shipped_with(
        &dir,
        "table4-disturbance.toml",
        "duration_s = 10.0",
        "duration_s = 1e-300",
    );
    let m = refused(&s, &dir, &[]);
    assert!(m.contains("outside the run [0, 1e-300) s"), "{m}");
    assert!(!m.contains("00000000"), "{m}");
}

/// The shipped `table4-upper` scenario on a copy of the default model with `from` replaced
/// by `to`, both written into `dir`.
fn with_model_edit(dir: &Path, from: &str, to: &str) -> PathBuf {
    let model = std::fs::read_to_string(common::root().join("models/ankle-3rcc.toml")).unwrap();
    assert!(model.contains(from), "the model lacks {from:?}");
    std::fs::write(dir.join("model.toml"), model.replacen(from, to, 1)).unwrap();
    shipped_with(
        dir,
        "table4-upper.toml",
        "schema = 2",
        "schema = 2\nplant_model = \"model.toml\"",
    )
}

#[test]
fn a_cause_is_printed_once() {
    let dir = scratch("cli-runs-cause-once");
    let s = with_model_edit(&dir, "mass_kg = 0.51131", "mass_kg = -1.0");
    let m = refused(&s, &dir, &[]);
    assert_eq!(m.matches("must be positive, got -1 kg").count(), 1, "{m}");
    assert_eq!(m.matches("invalid model").count(), 1, "{m}");
}

#[test]
fn a_value_too_large_for_a_norm_is_reported_before_the_norm() {
    let dir = scratch("cli-runs-norm");
    let s = with_model_edit(
        &dir,
        "com_m = [0.20, 0.0, 0.0]",
        "com_m = [1e308, 1e308, 0.0]",
    );
    let m = refused(&s, &dir, &[]);
    assert!(
        m.contains("`bodies.proximal.com_m`: has a component of 1e308 m, beyond 2 m: is it in mm?"),
        "{m}"
    );
    assert!(!m.contains("inf"), "{m}");
}

#[test]
fn a_wrong_length_array_is_reported_at_its_key() {
    let dir = scratch("cli-runs-length");
    let s = with_model_edit(
        &dir,
        "eta_deg = [0.0, 120.0, 240.0]",
        "eta_deg = [0.0, 120.0, 240.0, 1.0]",
    );
    let m = refused(&s, &dir, &[]);
    assert!(
        m.contains("line 21, column 11")
            && m.contains("21 | eta_deg = [0.0, 120.0, 240.0, 1.0]")
            && m.contains("invalid length 4, expected an array of length 3"),
        "{m}"
    );
    assert!(!m.contains("[kinematics.axes]"), "{m}");
}

#[test]
fn a_parse_error_quotes_at_most_120_characters_of_its_line() {
    let dir = scratch("cli-runs-long-line");
    let s = dir.join("long.toml");
    std::fs::write(&s, format!("name = \"{}\" = 1\n", "x".repeat(200_000))).unwrap();
    let m = refused(&s, &dir, &[]);
    let quoted = m.lines().find(|l| l.starts_with("1 | ")).unwrap();
    assert_eq!(quoted.chars().count(), "1 | ".len() + 1 + 120, "{quoted}");
    assert!(
        quoted.starts_with("1 | …x") && quoted.ends_with("\" = 1"),
        "{quoted}"
    );
    assert!(m.contains("line 1, column 200011"), "{m}");
    assert!(m.len() < 1000, "{} bytes", m.len());
}

#[test]
fn a_run_over_1_gb_of_csv_is_refused_at_once_unless_allowed() {
    let dir = scratch("cli-runs-large");
    let s = scenario(&dir, "10000.0", |t| t);
    let started = std::time::Instant::now();
    let m = refused(&s, &dir, &[]);
    assert!(started.elapsed().as_secs() < 2);
    assert_eq!(
        m,
        "error: this run would write about 9.4 GB of CSV (2 controller(s) × 10000000 rows of \
         about 472 bytes), more than 1.0 GB: shorten `duration_s`, lower `control_rate_hz`, \
         run fewer controllers, or pass --allow-large\n"
    );
    // Allowed, it says so first; a pulse at the start ends the run at once.
    let s = scenario(&dir, "3000.0", |t| {
        t.replacen(
            "controllers = [\"stbc\", \"ctc\"]",
            "controllers = [\"ctc\"]",
            1,
        )
        .replacen("torque_nm = 1.5", "torque_nm = 1e5", 1)
        .replacen("start_s = 0.2", "start_s = 0.0", 1)
    });
    let out = dir.join("out");
    let o = simulate(&s, &out, &["--allow-large"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let lines: Vec<String> = stderr(&o).lines().map(str::to_owned).collect();
    assert_eq!(
        lines[0],
        "note: this run will write about 1.4 GB of CSV (1 controller(s) × 3000000 rows of about 472 bytes)"
    );
    assert!(
        lines[1].starts_with("note: this run is about 54 s of computing on 1 thread(s) (3000000 ticks × 4 substeps per controller)"),
        "{}",
        lines[1]
    );
    assert!(out.join("table4-disturbance-ctc.csv").exists());
}

#[test]
fn the_csv_estimate_matches_a_real_run() {
    let dir = scratch("cli-runs-estimate");
    let out = dir.join("out");
    let s = common::root().join("scenarios/table4-disturbance.toml");
    let o = simulate(&s, &out, &["--controller", "smc"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let bytes = std::fs::metadata(out.join("table4-disturbance-smc.csv"))
        .unwrap()
        .len();
    let per_row = bytes as f64 / 10_000.0;
    let estimate = rsp_experiment::scenario::CSV_BYTES_PER_ROW as f64;
    assert!(
        (per_row / estimate - 1.0).abs() < 0.03,
        "{per_row} bytes per row"
    );
}

#[test]
fn faults_writes_its_rows_report_and_figure_for_the_controllers_asked() {
    let dir = crate::scratch("faults-cli");
    let out = dir.join("out");
    let o = crate::rspm(&[
        "faults",
        "--controller",
        "stbc",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", crate::stderr(&o));
    let rows: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(out.join("faults.json")).unwrap()).unwrap();
    // Every case of the catalogue, without and with the supervisor, for the one controller.
    let cases = rsp_studies::faults::catalogue();
    assert_eq!(rows.len(), 2 * cases.len());
    let fields = [
        "fault",
        "controller",
        "supervisor",
        "max_hard_excursion_deg",
        "max_soft_excursion_deg",
        "max_speed_deg_s",
        "detect_ms",
        "rest_s",
        "peak_tau_nm",
        "outcome",
    ];
    for row in &rows {
        assert_eq!(row["controller"], "stbc");
        for f in fields {
            assert!(row.get(f).is_some(), "{f} missing in {row}");
        }
    }
    // The unsupervised runs detect nothing; the report's goals are on standard output.
    assert!(
        rows.iter()
            .all(|r| r["supervisor"] == true || r["detect_ms"].is_null())
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("No supervised run leaves a hard limit"),
        "{stdout}"
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("| `spike` | `stbc` | yes |"), "{report}");
    assert!(out.join(rsp_studies::faults::FIGURE).is_file());
}
