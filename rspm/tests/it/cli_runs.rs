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
        ("duration_s = 1.0", "duration_s = 1e9", "the limit is 1e7"),
        ("duration_s = 1.0", "duration_s = 1e5", "the limit is 1e7"),
        (
            "control_rate_hz = 1000.0",
            "control_rate_hz = 1e9",
            "the limit is 1e7",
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
fn a_command_line_controller_is_validated_like_the_file() {
    let dir = scratch("cli-runs-override");
    let s = scenario(&dir, "1.0", |t| t);
    let out = dir.join("out");
    let o = simulate(&s, &out, &["--controller", "stbc+rlpm"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("controller `stbc+rlpm` needs an [lpm] table"),
        "{}",
        stderr(&o)
    );
    let o = simulate(&s, &out, &["--controller", "ctc", "--controller", "ctc"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("`ctc` is listed twice"),
        "{}",
        stderr(&o)
    );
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
