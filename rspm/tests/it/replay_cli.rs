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
        for v in [
            &s.x_d,
            &s.x,
            &s.e,
            &s.xdot,
            &s.tau,
            &s.disturbance,
            &s.measured.x,
            &s.measured.xdot,
        ] {
            for c in v.iter() {
                text.push_str(&format!(",{c}"));
            }
        }
        text.push('\n');
    }
    text
}

/// A run CSV as `rspm simulate` wrote it before its measured columns.
fn earlier_csv(samples: &[Sample]) -> String {
    csv(samples)
        .lines()
        .map(|l| l.split(',').take(19).collect::<Vec<_>>().join(",") + "\n")
        .collect()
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

/// An error exit that names `needles` and leaves no file and no staging path
/// (`.NAME.rspm-staging-…`) beside it.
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
                .contains(".rspm-staging-")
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
            vec!["line 1, column 25 (xmdot_psi_rad_s)", "found `(missing)`"],
        ),
        (
            "columns",
            edit(5, &|l: &str| format!("{l},1")),
            vec!["line 5: 26 columns, the header has 25"],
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
        (
            "blank between rows",
            edit(3, &|l: &str| format!("\r\n{l}")),
            vec![
                "bad.csv, line 3: a blank line between lines: a run CSV has blank lines only at its end",
            ],
        ),
        (
            "blank before the header",
            format!("\n{good}"),
            vec!["bad.csv, line 1: a blank line between lines"],
        ),
        (
            "blank lines only",
            "\n \n\r\n".into(),
            vec!["line 1: empty file"],
        ),
        // Each value within its column's bounds, the refused one written compactly.
        (
            "huge pose",
            field(3, 5, "1e308"),
            vec!["bad.csv, line 3, column 5 (x_phi_rad): 1e308 rad lies outside ±2π rad"],
        ),
        (
            "huge pose in digits",
            field(2, 2, &format!("1{}", "0".repeat(300))),
            vec!["line 2, column 2 (xd_phi_rad): 1e300 rad lies outside ±2π rad\n"],
        ),
        (
            "degrees",
            field(4, 6, "-30"),
            vec![
                "line 4, column 6 (x_theta_rad): -30.0 rad lies outside ±2π rad (is it in degrees? a run CSV is in radians)",
            ],
        ),
        (
            "error",
            field(3, 8, "13"),
            vec!["line 3, column 8 (e_phi_rad): 13.0 rad lies outside ±4π rad"],
        ),
        (
            "rate",
            field(5, 13, "2e3"),
            vec!["line 5, column 13 (xdot_psi_rad_s): 2000.0 rad/s lies outside ±1e3 rad/s"],
        ),
        (
            "torque",
            field(2, 15, "-1.5e6"),
            vec!["line 2, column 15 (tau2_nm): -1500000.0 N·m lies outside ±1e6 N·m"],
        ),
        (
            "disturbance",
            field(6, 19, "1e300"),
            vec!["line 6, column 19 (d3_nm): 1e300 N·m lies outside ±1e6 N·m"],
        ),
        (
            "far time",
            field(6, 1, "1e10"),
            vec!["line 6, column 1 (t_s): 10000000000.0 s lies outside ±1e9 s"],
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
fn a_byte_order_mark_and_blank_lines_at_the_end_are_accepted() {
    let dir = scratch("accepted");
    let good = run_csv(5);
    // Values at their bounds are accepted too.
    let mut at_bounds: Vec<String> = good.lines().map(str::to_owned).collect();
    at_bounds[2] = at_bounds[2]
        .split(',')
        .enumerate()
        .map(|(c, f)| match c {
            11 => "-1000".to_owned(),
            13 => "1e6".to_owned(),
            16 => "-1e6".to_owned(),
            _ => f.to_owned(),
        })
        .collect::<Vec<_>>()
        .join(",");
    let at_bounds = at_bounds.join("\n") + "\n";
    for (name, text) in [
        ("bom", format!("\u{feff}{good}")),
        ("blank end", format!("{good}\n\r\n  \n")),
        ("no final newline", good.trim_end().to_owned()),
        ("bom and blank end", format!("\u{feff}{good}\r\n")),
        ("at bounds", at_bounds),
        (
            "before the measured columns",
            earlier_csv(&(0..5).map(|k| sample(k as f64 * 1e-3)).collect::<Vec<_>>()),
        ),
    ] {
        let path = dir.join("run-ctc.csv");
        std::fs::write(&path, &text).unwrap();
        let out = dir.join("r.html");
        let o = replay_of(&path, &out, &[]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let d = data(&std::fs::read_to_string(&out).unwrap());
        assert_eq!(d["samples"], 5, "{name}");
        assert_eq!(d["end_s"], 0.004, "{name}");
    }
}

#[test]
fn a_display_rate_lowered_for_a_long_run_is_said_on_stderr() {
    let dir = scratch("lowered");
    let path = dir.join("long-stbc.csv");
    // 1,600 s at 10 Hz: 16,001 frames at 10 frames/s, more than a replay holds.
    let samples: Vec<Sample> = (0..16_001).map(|k| sample(k as f64 * 0.1)).collect();
    std::fs::write(&path, csv(&samples)).unwrap();
    let out = dir.join("r.html");
    let o = replay_of(&path, &out, &["--fps", "10"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o).lines().next(),
        Some(
            "note: --fps 10 lowered to 5 frames/s: at 10 the run has more than 15000 frames, \
             the most a replay holds, so it keeps one frame in 2"
        )
    );
    let d = data(&std::fs::read_to_string(&out).unwrap());
    assert_eq!(d["fps"], 5.0);
    assert_eq!(frames(&d).len(), 8_001);
    // At a rate the run fits, no note.
    let o = replay_of(&path, &out, &["--fps", "9"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("note:"), "{}", stderr(&o));
    assert_eq!(data(&std::fs::read_to_string(&out).unwrap())["fps"], 9.0);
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

#[test]
fn a_supervised_runs_csv_carries_the_supervisors_state_and_replays() {
    // The supervised Table V case 1 for 0.5 s, with a 5° spike in theta's reading at 0.3 s.
    let dir = scratch("supervised");
    let root = rsp_test_support::root();
    let base =
        std::fs::read_to_string(root.join("scenarios/supervised-table5-case1.toml")).unwrap();
    let profile = root.join("scenarios/patients/example.toml");
    let text = base
        .replace("duration_s = 10.0", "duration_s = 0.5")
        .replace(
            "controllers = [\"stbc+lpm\", \"stbc+rlpm\", \"ctc+rlpm\"]",
            "controllers = [\"stbc+rlpm\"]",
        )
        .replace(
            "\"patients/example.toml\"",
            &format!("{:?}", profile.to_str().unwrap()),
        )
        + "\n[[faults]]\nkind = \"spike\"\nstart_s = 0.3\naxis = \"theta\"\nsize_deg = 5.0\n";
    assert!(text.contains("duration_s = 0.5") && text.contains(profile.to_str().unwrap()));
    let scenario = dir.join("spiked.toml");
    std::fs::write(&scenario, text).unwrap();
    let runs = dir.join("runs");
    let o = rspm(&[
        "simulate",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        runs.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv_path = runs.join("supervised-table5-case1-stbc+rlpm.csv");
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    let columns = rsp_experiment::results::CSV_HEADER.split(',').count() + 2;
    assert_eq!(
        header,
        format!(
            "{},{}",
            rsp_experiment::results::CSV_HEADER,
            rsp_experiment::results::SUPERVISOR_COLUMNS
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 500);
    assert!(rows.iter().all(|r| r.len() == columns));
    fn at<'a>(r: &[&'a str]) -> (&'a str, &'a str) {
        (r[r.len() - 2], r[r.len() - 1])
    }
    // Running (or shaping) with no fault before the spike; the spike found at its tick
    // (row 300, t = 0.3 s) and a protective stop from there.
    assert!(
        rows[..300]
            .iter()
            .all(|r| matches!(at(r), ("running" | "limiting", "")))
    );
    assert_eq!(rows[300][0], "0.3");
    assert_eq!(at(&rows[300]), ("stopping", "jump"));
    assert!(
        rows[301..]
            .iter()
            .all(|r| matches!(at(r).0, "stopping" | "holding"))
    );
    // The replay reads it; a state or fault it does not know is refused, naming the column.
    let out = dir.join("r.html");
    let o = replay_of(&csv_path, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        data(&std::fs::read_to_string(&out).unwrap())["samples"],
        500
    );
    std::fs::remove_file(&out).unwrap();
    for (from, to, needle) in [
        (
            ",running,\n",
            ",runnin,\n",
            "column 26 (supervisor_state): `runnin` is not a supervisor state (running, limiting,",
        ),
        (
            ",stopping,jump\n",
            ",stopping,jumped\n",
            "line 302, column 27 (supervisor_fault): `jumped` is not a supervisor fault (late_tick,",
        ),
    ] {
        let bad = dir.join("bad.csv");
        std::fs::write(&bad, csv.replacen(from, to, 1)).unwrap();
        refused(&replay_of(&bad, &out, &[]), &out, &[needle]);
    }
}
