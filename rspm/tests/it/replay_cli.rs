//! `rspm replay`, the command: a run folder's runs listed and picked by controller, bad CSVs
//! refused naming the file, line and column, a pose the model rejects named by its time,
//! and the model file it is given drawn.

use std::path::{Path, PathBuf};
use std::process::Output;

use rsp_runtime::Vec3;
use rsp_sim::Sample;

use rsp_test_support::replay_page::{data, frames, sample};

use crate::{rspm, stderr};

fn scratch(name: &str) -> PathBuf {
    rsp_test_support::scratch!(&format!("replay-{name}"))
}

/// A run CSV as `rspm simulate` writes it.
fn csv(samples: &[Sample]) -> String {
    let mut text = format!("{}\n", rsp_experiment::results::CSV_HEADER);
    for s in samples {
        text.push_str(&s.t.to_string());
        for v in [&s.x_d, &s.x, &s.e, &s.xdot, &s.tau, &s.disturbance] {
            for c in v.iter() {
                text.push_str(&format!(",{c}"));
            }
        }
        text.push('\n');
    }
    text
}

fn run_csv(n: usize) -> String {
    csv(&(0..n).map(|k| sample(k as f64 * 1e-3)).collect::<Vec<_>>())
}

fn replay_of(input: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "replay",
        input.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    rspm(&args)
}

/// An error exit that names `needles` and leaves no file and no staging folder.
fn refused(o: &Output, out: &Path, needles: &[&str]) {
    let text = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{text}");
    assert!(!text.contains("panicked"), "{text}");
    for n in needles {
        assert!(text.contains(n), "`{n}` not in: {text}");
    }
    assert!(!out.exists(), "{} was written", out.display());
    let parent = out.parent().unwrap();
    let staging = std::fs::read_dir(parent)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with(".rspm-staging")
        })
        .count();
    assert_eq!(staging, 0, "a staging folder was left");
}

#[test]
fn a_run_folder_with_several_runs_is_refused_listing_them_and_picked_by_controller() {
    let dir = scratch("folder");
    let runs = dir.join("run");
    std::fs::create_dir_all(&runs).unwrap();
    for name in ["s-stbc", "s-smc-tde", "s-smc"] {
        std::fs::write(runs.join(format!("{name}.csv")), run_csv(300)).unwrap();
    }
    std::fs::write(runs.join("summary.csv"), "scenario,controller\n").unwrap();
    let out = dir.join("r.html");
    refused(
        &replay_of(&runs, &out, &[]),
        &out,
        &[
            "several runs; pick one with --controller NAME",
            "s-smc-tde.csv (--controller smc-tde)",
            "s-smc.csv (--controller smc)",
            "s-stbc.csv (--controller stbc)",
        ],
    );
    refused(
        &replay_of(&runs, &out, &["--controller", "ctc"]),
        &out,
        &["no run of `ctc`", "s-stbc.csv (--controller stbc)"],
    );
    let done = replay_of(&runs, &out, &["--controller", "smc-tde"]);
    assert!(done.status.success(), "{}", stderr(&done));
    let d = data(&std::fs::read_to_string(&out).unwrap());
    assert_eq!(d["title"], "s / smc-tde");
    assert!(d["source"].as_str().unwrap().ends_with("s-smc-tde.csv"));
    assert_eq!(d["samples"], 300);
    // A file's controller must agree with --controller.
    let other = dir.join("other.html");
    refused(
        &replay_of(&runs.join("s-smc.csv"), &other, &["--controller", "stbc"]),
        &other,
        &["is a run of `smc`, not of `stbc`"],
    );
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    refused(&replay_of(&empty, &other, &[]), &other, &["no run CSV"]);
}

#[test]
fn a_missing_or_malformed_csv_is_an_error_naming_the_file_line_and_column() {
    let dir = scratch("malformed");
    let out = dir.join("r.html");
    let good = run_csv(5);
    let lines: Vec<&str> = good.lines().collect();
    let edit = |line: usize, f: &dyn Fn(&str) -> String| -> String {
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        l[line - 1] = f(&l[line - 1]);
        l.join("\n") + "\n"
    };
    let field = |line: usize, column: usize, value: &str| {
        edit(line, &|l: &str| {
            let mut f: Vec<&str> = l.split(',').collect();
            f[column - 1] = value;
            f.join(",")
        })
    };
    let missing = dir.join("nothing.csv");
    refused(
        &replay_of(&missing, &out, &[]),
        &out,
        &["nothing.csv: cannot read"],
    );
    for (name, text, needles) in [
        (
            "number",
            field(3, 5, "0.1x"),
            vec!["bad.csv, line 3, column 5 (x_phi_rad): `0.1x` is not a number"],
        ),
        (
            "infinite",
            field(4, 14, "inf"),
            vec!["line 4, column 14 (tau1_nm): `inf` is not finite"],
        ),
        (
            "header",
            field(1, 2, "xd_phi_deg"),
            vec![
                "line 1, column 2 (xd_phi_rad): the header must be rspm's run CSV header",
                "found `xd_phi_deg`",
            ],
        ),
        (
            "short header",
            edit(1, &|l: &str| l.rsplit_once(',').unwrap().0.to_owned()),
            vec!["line 1, column 19 (d3_nm)", "found `(missing)`"],
        ),
        (
            "columns",
            edit(5, &|l: &str| format!("{l},1")),
            vec!["line 5: 20 columns, the header has 19"],
        ),
        (
            "time",
            field(4, 1, "0"),
            vec!["line 4, column 1 (t_s): t = 0 s is not after the previous sample's 0.001 s"],
        ),
        ("empty", String::new(), vec!["line 1: empty file"]),
        ("header only", format!("{}\n", lines[0]), vec!["no samples"]),
        (
            "long",
            format!("{}\n{}\n", lines[0], "1".repeat(10_000)),
            vec!["line 2: longer than 4096 bytes"],
        ),
    ] {
        let path = dir.join("bad.csv");
        std::fs::write(&path, &text).unwrap();
        let o = replay_of(&path, &out, &[]);
        assert!(stderr(&o).contains("bad.csv"), "{name}: {}", stderr(&o));
        refused(&o, &out, &needles);
    }
    let path = dir.join("bad.csv");
    std::fs::write(&path, b"t_s,\xff\n").unwrap();
    refused(
        &replay_of(&path, &out, &[]),
        &out,
        &["line 1: not UTF-8 text"],
    );
}

#[test]
fn a_pose_the_model_rejects_names_its_time_and_writes_nothing() {
    let dir = scratch("rejected");
    let mut samples: Vec<Sample> = (0..50).map(|k| sample(k as f64 * 0.02)).collect();
    samples[30].x = Vec3::new(35f64, 50.0, 30.0).map(f64::to_radians);
    let path = dir.join("run-stbc.csv");
    std::fs::write(&path, csv(&samples)).unwrap();
    let out = dir.join("r.html");
    refused(
        &replay_of(&path, &out, &[]),
        &out,
        &[
            "the model `ankle-3rcc` rejects the pose at t = 0.6 s",
            "unreachable by limb",
        ],
    );
    refused(
        &replay_of(&path, &out, &["--fps", "0"]),
        &out,
        &["`0` is not a rate from 1 to 1000 frames/s"],
    );
}

#[test]
fn the_command_draws_the_model_it_is_given() {
    let dir = scratch("model");
    let path = dir.join("table-ctc.csv");
    std::fs::write(&path, run_csv(1_000)).unwrap();
    for (model, name) in [
        (None, "ankle-3rcc"),
        (
            Some("tests/fixtures/geometry-change/ankle-3rcc-changed.toml"),
            "ankle-3rcc-changed",
        ),
    ] {
        let out = dir.join(format!("{name}.html"));
        let extra: Vec<&str> = model.map(|m| vec!["--model", m]).unwrap_or_default();
        let o = replay_of(&path, &out, &extra);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("table / ctc on {name}")),
            "{}",
            stderr(&o)
        );
        let d = data(&std::fs::read_to_string(&out).unwrap());
        assert_eq!(d["model"]["name"], name);
        assert_eq!(frames(&d).len(), 51);
    }
}

// ---------- rspm reproduce's replays ----------
