//! The `rspm` binary: `eval`, `ik`, `fk`, `regen`'s validation, `bench` and their errors.

use rsp_test_support as common;

use std::io::Write;
use std::process::{Command, Output, Stdio};

use rsp_runtime::{Model, Vec3};

fn rspm(args: &[&str], stdin: &str) -> Output {
    rspm_bytes(args, stdin.as_bytes())
}

fn rspm_bytes(args: &[&str], stdin: &[u8]) -> Output {
    let stdin = stdin.to_vec();
    rspm_fed(args, move |mut s| {
        let _ = s.write_all(&stdin);
    })
}

fn json_lines(out: &Output) -> Vec<serde_json::Value> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn vec3(v: &serde_json::Value) -> Vec3 {
    Vec3::from_iterator(v.as_array().unwrap().iter().map(|c| c.as_f64().unwrap()))
}

#[test]
fn eval_matches_the_library_and_reports_bad_lines() {
    let input = concat!(
        r#"{"x":[0.1,-0.2,0.05],"xdot":[0.3,0.1,-0.2],"xddot":[1.0,-2.0,0.5]}"#,
        "\n",
        r#"{"x":[0.1,-0.2],"xdot":[0,0,0],"xddot":[0,0,0]}"#,
        "\n\n",
        r#"{"x":[0.61,0.87,0.52],"xdot":[0,0,0],"xddot":[0,0,0]}"#,
        "\n",
        r#"{"x":[0,0,0],"xdot":[0,0,0],"xddot":[0,0,0],"extra":1}"#,
        "\n",
    );
    let out = rspm(&["eval"], input);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines = json_lines(&out);
    assert_eq!(lines.len(), 4);

    let (x, xdot, xddot) = (
        Vec3::new(0.1, -0.2, 0.05),
        Vec3::new(0.3, 0.1, -0.2),
        Vec3::new(1.0, -2.0, 0.5),
    );
    let d = common::default_model().dynamics(&x, &xdot).unwrap();
    let tau = d.h * xddot + d.c * xdot + d.g;
    assert!((vec3(&lines[0]["tau"]) - tau).amax() < 1e-15);
    assert!((vec3(&lines[0]["hdot_xdot"]) - d.hdot * xdot).amax() < 1e-15);
    for key in ["theta", "beta", "j_sigma", "h", "c", "c_xdot", "g"] {
        assert!(lines[0].get(key).is_some(), "missing {key}");
    }
    assert_eq!(lines[1]["line"], 2);
    assert!(
        lines[1]["error"]
            .as_str()
            .unwrap()
            .contains("expected an array of length 3")
    );
    assert_eq!(lines[2]["line"], 4);
    assert!(
        lines[2]["error"]
            .as_str()
            .unwrap()
            .starts_with("pose unreachable by limb 2")
    );
    assert_eq!(lines[3]["line"], 5);
    assert!(
        lines[3]["error"]
            .as_str()
            .unwrap()
            .contains("unknown field `extra`")
    );
}

#[test]
fn eval_reads_a_file_and_another_model() {
    let dir = std::env::temp_dir().join(format!("rspm-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("states.jsonl");
    std::fs::write(
        &input,
        "{\"x\":[0,0,0],\"xdot\":[0,0,0],\"xddot\":[0,0,0]}\n",
    )
    .unwrap();
    let out = rspm(
        &[
            "eval",
            "--model",
            "models/aras-3rrr.toml",
            "--input",
            input.to_str().unwrap(),
        ],
        "",
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // ARAS at home and at rest: the static torques of the ADAMS record's first row are
    // gravity plus the initial acceleration's share, so only check Theta = 0 here.
    assert!(vec3(&json_lines(&out)[0]["theta"]).amax() < 1e-12);
}

#[test]
fn bad_model_file_is_a_clear_error() {
    let dir = std::env::temp_dir().join(format!("rspm-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    let text = std::fs::read_to_string(common::root().join("models/ankle-3rcc.toml")).unwrap();
    std::fs::write(
        &path,
        text.replacen("mass_kg = 0.51131", "mass_kg = -2.0", 1),
    )
    .unwrap();
    let out = rspm(
        &["ik", "--model", path.to_str().unwrap(), "0", "0", "0"],
        "",
    );
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml: invalid model")
            && err.contains("`bodies.proximal.mass_kg`: must be positive"),
        "{err}"
    );
    // The operating system's cause, once.
    let out = rspm(
        &["ik", "--model", "models/no-such-robot.toml", "0", "0", "0"],
        "",
    );
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(
        err.starts_with("error: models/no-such-robot.toml: cannot read the model file: "),
        "{err}"
    );
    assert_eq!(err.matches("(os error 2)").count(), 1, "{err}");
}

#[test]
fn regen_refuses_a_model_name_that_would_write_outside_its_output_directory() {
    let dir = std::env::temp_dir().join(format!("rspm-cli-escape-{}", std::process::id()));
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let model = dir.join("escape.toml");
    let text = std::fs::read_to_string(common::root().join("models/ankle-3rcc.toml")).unwrap();
    std::fs::write(
        &model,
        text.replacen("name = \"ankle-3rcc\"", "name = \"../escaped\"", 1),
    )
    .unwrap();
    let result = rspm(
        &[
            "regen",
            model.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(result.status.code(), Some(2));
    let err = stderr(&result);
    assert!(
        err.contains("`name`: must be a lowercase ASCII letter") && err.contains("\"../escaped\""),
        "{err}"
    );
    assert!(!dir.join("escaped.json").exists());
}

#[test]
fn ik_and_fk_speak_degrees() {
    let words = |out: &Output| {
        String::from_utf8_lossy(&out.stdout)
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    };
    let text = words(&rspm(&["ik", "0", "0", "0"], ""));
    assert!(
        text.contains("Theta [deg] -57.2026 -57.2026 -57.2026"),
        "{text}"
    );
    assert!(
        text.contains("beta [deg] -81.8159 -81.8159 -81.8159"),
        "{text}"
    );
    let text = words(&rspm(&["fk", "--", "-36.4082", "-69.0623", "-64.8593"], ""));
    // Theta rounded to 1e-4° gives x to about 1e-4°.
    assert!(text.contains("x [deg] 10.0000 -20.0000 5.000"), "{text}");
    let out = rspm(&["ik", "35", "50", "30"], "");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("pose unreachable by limb 2"));
}

/// The three numbers after `label` in `rspm ik`'s or `fk`'s output.
fn printed(out: &Output, label: &str) -> [String; 3] {
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().find(|l| l.starts_with(label)).unwrap();
    let words: Vec<String> = line[label.len()..]
        .split_whitespace()
        .map(str::to_owned)
        .collect();
    words.try_into().unwrap()
}

#[test]
fn fk_without_a_guess_solves_the_joint_angles_of_ik_where_newton_from_home_fails() {
    for (pose, from_home) in [
        // Beyond the workspace box (which ik accepts): from home, Newton ends at a singular pose.
        (["-40", "10", "-40"], "singular pose: min |J_theta,ii|"),
        // At the box's phi and theta extremes.
        (["-30", "40", "-10"], "did not converge in 50 iterations"),
        // From the guess that solves it Newton ends at (-220°, 130°, 150°): the same rotation,
        // printed as the pose.
        (["-40", "50", "-30"], "left the working mode at limb 1"),
    ] {
        let ik = rspm(&[&["ik", "--"][..], &pose].concat(), "");
        assert!(ik.status.success(), "{pose:?}: {}", stderr(&ik));
        let theta = printed(&ik, "Theta [deg]");
        let theta: Vec<&str> = theta.iter().map(String::as_str).collect();
        let home = rspm(
            &[&["fk", "--guess-deg", "0", "0", "0", "--"][..], &theta].concat(),
            "",
        );
        assert_eq!(home.status.code(), Some(2), "{pose:?}");
        assert!(
            stderr(&home).contains(from_home),
            "{pose:?}: {}",
            stderr(&home)
        );
        let fk = rspm(&[&["fk", "--"][..], &theta].concat(), "");
        assert!(fk.status.success(), "{pose:?} {theta:?}: {}", stderr(&fk));
        let x = printed(&fk, "x [deg]");
        for (solved, wanted) in x.iter().zip(pose) {
            let (solved, wanted): (f64, f64) = (solved.parse().unwrap(), wanted.parse().unwrap());
            // Theta rounded to 1e-4° gives x to about 1e-4°.
            assert!((solved - wanted).abs() < 5e-4, "{pose:?}: {x:?}");
        }
        assert_eq!(printed(&fk, "Theta [deg]"), printed(&ik, "Theta [deg]"));
    }
    // Joint angles no pose has: every guess tried, and said so.
    let none = rspm(&["fk", "--", "0", "200", "0"], "");
    assert_eq!(none.status.code(), Some(2));
    assert_eq!(
        stderr(&none),
        "error: no pose found from 27 starting guesses (home, and every combination of -30°, 0 \
         and 30° per angle; --guess-deg gives another); from home: forward kinematics left the \
         working mode at limb 2\n"
    );
    assert!(none.stdout.is_empty());
}

#[test]
fn ik_and_fk_without_their_three_angles_are_usage_errors() {
    for (args, says) in [
        (
            &["ik"][..],
            "the following required arguments were not provided",
        ),
        (
            &["fk"],
            "the following required arguments were not provided",
        ),
        (
            &["fk", "--guess-deg", "0", "0", "0"],
            "the following required arguments were not provided",
        ),
        (
            &["ik", "--model", "models/ankle-3rcc.toml"],
            "the following required arguments were not provided",
        ),
        (&["fk", "0", "0"], "<THETA3_DEG>"),
        (&["ik", "0", "0", "0", "0"], "unexpected argument '0'"),
        (
            &["fk", "0", "0", "0", "--guess-deg", "1", "2"],
            "3 values required for '--guess-deg <PHI> <THETA> <PSI>' but 2 were provided",
        ),
        (
            &[
                "fk",
                "0",
                "0",
                "0",
                "--guess-deg",
                "1",
                "2",
                "3",
                "--guess-deg",
                "1",
                "2",
                "3",
            ],
            "cannot be used multiple times",
        ),
    ] {
        let out = rspm(args, "");
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(says) && err.contains("Usage: rspm"),
            "{args:?}: {err}"
        );
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn ik_and_fk_refuse_angles_beyond_one_turn() {
    for (args, says) in [
        (
            &["ik", "1e308", "0", "0"][..],
            "invalid value '1e308' for '<PHI_DEG>': 1e308° lies outside ±360° (one turn either way)",
        ),
        (
            &["ik", "0", "nan", "0"],
            "invalid value 'nan' for '<THETA_DEG>': nan is not a finite angle",
        ),
        (
            &["ik", "0", "0", "x"],
            "invalid value 'x' for '<PSI_DEG>': not a number",
        ),
        (
            &["fk", "0", "0", "400"],
            "invalid value '400' for '<THETA3_DEG>': 400° lies outside ±360°",
        ),
        (
            &["fk", "--guess-deg", "0", "0", "-1e6", "--", "0", "0", "0"],
            "invalid value '-1e6' for '--guess-deg <PHI> <THETA> <PSI>': -1e6° lies outside ±360°",
        ),
    ] {
        let out = rspm(args, "");
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
    // The bound itself is accepted: a turn either way is home again.
    let out = rspm(&["ik", "--", "-360", "360", "0"], "");
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("-57.2026"));
}

#[test]
fn eval_refuses_states_beyond_their_bounds_in_both_implementations_alike() {
    let lines = [
        r#"{"x":[0,0,0],"xdot":[1e200,1e200,0],"xddot":[0,0,0]}"#,
        r#"{"x":[0,0,0],"xdot":[1e308,0,0],"xddot":[0,0,0]}"#,
        r#"{"x":[1e308,0,0],"xdot":[0,0,0],"xddot":[0,0,0]}"#,
        r#"{"x":[0,30,0],"xdot":[0,0,0],"xddot":[0,0,0]}"#,
        r#"{"x":[0,0,0],"xdot":[0,0,0],"xddot":[0,0,-1e7]}"#,
        r#"{"x":[0,0,0],"xdot":[0,0,0],"xddot":[0,0,1e400]}"#,
        // At the bounds every output is finite.
        r#"{"x":[0,0,0],"xdot":[1e3,-1e3,1e3],"xddot":[1e6,1e6,-1e6]}"#,
    ];
    let expected = [
        "`xdot[0]` = 1e200 rad/s lies outside ±1e3 rad/s",
        "`xdot[0]` = 1e308 rad/s lies outside ±1e3 rad/s",
        "`x[0]` = 1e308 rad lies outside ±2π rad",
        "`x[1]` = 30.0 rad lies outside ±2π rad (is it in degrees? the model takes radians)",
        "`xddot[2]` = -10000000.0 rad/s² lies outside ±1e6 rad/s²",
        "not a valid input line: number out of range at line 1 column 46",
    ];
    let input = lines.join("\n") + "\n";
    for model in [None, Some("models/aras-3rrr.toml")] {
        let mut outputs = Vec::new();
        for implementation in ["numeric", "generated"] {
            let mut args = vec!["eval", "--impl", implementation];
            if let Some(m) = model {
                args.extend(["--model", m]);
            }
            let out = rspm(&args, &input);
            assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
            let written = json_lines(&out);
            assert_eq!(written.len(), lines.len(), "{args:?}");
            for (number, (line, error)) in (1..).zip(written.iter().zip(expected)) {
                assert_eq!(line["line"], number, "{args:?}");
                assert_eq!(line["error"], error, "{args:?}");
            }
            let last = &written[lines.len() - 1];
            let tau = vec3(&last["tau"]);
            assert!(tau.iter().all(|t| t.is_finite()), "{args:?}: {last}");
            outputs.push(tau);
        }
        let (numeric, generated) = (outputs[0], outputs[1]);
        let e = (numeric - generated).amax() / numeric.amax();
        eprintln!("{model:?}: numeric and generated tau differ by {e:.1e} relative");
        // Measured 6.9e-16 (default robot) and 2.3e-16 (ARAS).
        assert!(e < 5e-15, "{model:?}: {numeric:?} vs {generated:?}");
    }
}

#[test]
fn eval_takes_lines_as_bytes_a_leading_byte_order_mark_crlf_and_no_endless_line() {
    let state = br#"{"x":[0.1,-0.2,0.05],"xdot":[0.3,0.1,-0.2],"xddot":[1.0,-2.0,0.5]}"#;
    let mut input = b"\xEF\xBB\xBF".to_vec();
    input.extend_from_slice(state);
    input.extend_from_slice(b"\r\n{\"x\":[0,\xff,0]}\n");
    input.extend_from_slice(br#"{"x":[0,0,0,0],"xdot":[0,0,0],"xddot":[0,0,0]}"#);
    input.extend_from_slice(b"\n");
    // A line of a megabyte: read no further than its first 64 KiB, and the end of the run.
    input.extend(std::iter::repeat_n(b' ', 1 << 20));
    input.extend_from_slice(b"\n");
    input.extend_from_slice(state);
    let out = rspm_fed(&["eval"], move |mut stdin| {
        let _ = stdin.write_all(&input);
    });
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(
        stderr(&out),
        "error: input line 4 is longer than 65536 bytes, so the input is not JSON lines; \
         stopped reading there\n"
    );
    let lines = json_lines(&out);
    assert_eq!(lines.len(), 3, "the lines before it are written");
    assert!(lines[0].get("tau").is_some(), "{}", lines[0]);
    assert_eq!(lines[1]["line"], 2);
    assert_eq!(lines[1]["error"], "not UTF-8 text: byte 0xff at column 9");
    assert_eq!(lines[2]["line"], 3);
    assert_eq!(
        lines[2]["error"],
        "not a valid input line: invalid length 4, expected an array of length 3 at line 1 column 14"
    );
}

/// Runs `rspm args` with `feed` writing its standard input from a thread (a write the
/// command no longer reads is not an error), killed if it has not ended within a minute.
fn rspm_fed(args: &[&str], feed: impl FnOnce(std::process::ChildStdin) + Send + 'static) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rspm"))
        .args(args)
        .current_dir(common::root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let stdin = child.stdin.take().unwrap();
    std::thread::spawn(move || feed(stdin));
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > std::time::Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("rspm {args:?} still running after 60 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

#[test]
fn eval_ends_an_endless_line_with_an_error_in_bounded_time() {
    let says = "error: input line 1 is longer than 65536 bytes, so the input is not JSON lines; \
                stopped reading there\n";
    // /dev/zero: NUL bytes without end, and no newline.
    let zero = rspm_fed(&["eval", "--input", "/dev/zero"], drop);
    assert_eq!(zero.status.code(), Some(2), "{}", stderr(&zero));
    assert_eq!(stderr(&zero), says);
    assert!(zero.stdout.is_empty());
    // 64 MiB of NUL bytes on standard input, of which eval reads no more than a line's worth.
    let piped = rspm_fed(&["eval"], |mut stdin| {
        let block = vec![0u8; 1 << 20];
        for _ in 0..64 {
            if stdin.write_all(&block).is_err() {
                return;
            }
        }
    });
    assert_eq!(piped.status.code(), Some(2), "{}", stderr(&piped));
    assert_eq!(stderr(&piped), says);
    assert!(piped.stdout.is_empty());
    // A run of over-long lines ends at the first, after the good line before it.
    let lines = rspm_fed(&["eval"], |mut stdin| {
        let mut text = br#"{"x":[0,0,0],"xdot":[0,0,0],"xddot":[0,0,0]}"#.to_vec();
        for _ in 0..64 {
            text.push(b'\n');
            text.extend(std::iter::repeat_n(b'{', 1 << 20));
        }
        let _ = stdin.write_all(&text);
    });
    assert_eq!(lines.status.code(), Some(2), "{}", stderr(&lines));
    assert!(stderr(&lines).starts_with("error: input line 2 is longer than 65536 bytes"));
    assert_eq!(json_lines(&lines).len(), 1);
}

#[test]
fn eval_generated_agrees_with_numeric_for_the_default_and_another_model() {
    let input = "{\"x\":[0.2,-0.1,0.05],\"xdot\":[0.4,-0.3,0.2],\"xddot\":[1.0,0.5,-2.0]}\n{\"x\":[0.0,1.5,0.0],\"xdot\":[0,0,0],\"xddot\":[0,0,0]}\n";
    for model in [None, Some("models/aras-3rrr.toml")] {
        let mut args = vec!["eval"];
        if let Some(m) = model {
            args.extend(["--model", m]);
        }
        let numeric = rspm(&args, input);
        args.extend(["--impl", "generated"]);
        let generated = rspm(&args, input);
        assert_eq!(numeric.status.code(), Some(1));
        assert_eq!(generated.status.code(), Some(1));
        let (n, g) = (json_lines(&numeric), json_lines(&generated));
        let (tn, tg) = (vec3(&n[0]["tau"]), vec3(&g[0]["tau"]));
        assert!(
            (tn - tg).amax() < 1e-12 * tn.amax(),
            "{model:?}: {tn:?} vs {tg:?}"
        );
        assert_eq!(n[1], g[1], "same error line");
    }
}

#[test]
fn simulate_writes_csv_and_results_json() {
    let out = std::env::temp_dir().join(format!("rspm-sim-{}", std::process::id()));
    let result = rspm(
        &[
            "simulate",
            "--scenario",
            "scenarios/table4-upper.toml",
            "--controller",
            "stbc",
            "--controller",
            "ctc",
            "--out",
            out.to_str().unwrap(),
        ],
        "",
    );
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let results: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let runs = results.as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for (run, name) in runs.iter().zip(["stbc", "ctc"]) {
        assert_eq!(run["scenario"], "table4-upper");
        assert_eq!(run["controller"], name);
        assert_eq!(run["stable"], true);
        assert!(run["unstable_at_s"].is_null());
        for key in ["max_err_deg", "mean_err_deg", "peak_tau_nm", "roughness_nm"] {
            assert!(run[key].as_f64().unwrap() > 0.0, "{key}");
        }
    }
    let csv = std::fs::read_to_string(out.join("table4-upper-stbc.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next().unwrap(), rsp_experiment::results::CSV_HEADER);
    assert_eq!(lines.count(), 10_000);
    let table = String::from_utf8_lossy(&result.stdout);
    assert!(
        table.contains("table4-upper") && table.contains("stable"),
        "{table}"
    );
    let bad = rspm(
        &[
            "simulate",
            "--scenario",
            "scenarios/table4-upper.toml",
            "--controller",
            "pid",
        ],
        "",
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&bad.stderr)
            .contains("invalid value 'pid' for '--controller <NAME>'")
    );
}

#[test]
fn a_closed_standard_output_is_an_error_not_a_panic() {
    // bench writes only after timing, by when the reader is long gone.
    let mut child = Command::new(env!("CARGO_BIN_EXE_rspm"))
        .args(["bench", "--quick", "--json"])
        .current_dir(common::root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with("error: cannot write to standard output: Broken pipe"),
        "{err}"
    );
}

#[test]
fn bench_json_reports_every_figure_it_promises() {
    let out = rspm(&["bench", "--quick", "--json"], "");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines = json_lines(&out);
    let [report] = lines.as_slice() else {
        panic!("one JSON object, got {lines:?}");
    };
    let positive = |path: &str| {
        let v = report.pointer(path).and_then(|v| v.as_f64());
        assert!(v.is_some_and(|v| v.is_finite() && v > 0.0), "{path}: {v:?}");
    };
    for key in [
        "generated",
        "generated_parametric",
        "numeric",
        "generated_f32",
    ] {
        positive(&format!("/bundle_ns/{key}"));
        positive(&format!("/ik_ns/{key}"));
    }
    positive("/stbc_tick_ns");
    for key in [
        "generated",
        "base",
        "base_columns",
        "numeric",
        "numeric_over_generated",
        "generated_over_base",
        "batch/widths/scalar",
        "batch/scalar_f64",
        "batch/ratios/scalar_f64_over_scalar",
    ] {
        positive(&format!("/regressor_ns/{key}"));
    }
    positive("/identify_ms/min_ms");
    positive("/ratios/stbc_tick_over_bundle");
    positive("/ratios/bundle_numeric_over_generated");
    positive("/ratios/bundle_generated_over_generated_f32");
    positive("/ratios/ik_generated_over_generated_f32");
    // CasADi's C columns, baseline and -march=native builds: measured with the casadi-c
    // feature (the test command's; built and run here, so the native build runs), null
    // without it (a plain `cargo test`).
    let casadi = [
        "/bundle_ns/casadi_c",
        "/ik_ns/casadi_c",
        "/ratios/bundle_generated_over_casadi_c",
        "/ratios/ik_generated_over_casadi_c",
        "/bundle_ns/casadi_c_native",
        "/ik_ns/casadi_c_native",
        "/ratios/bundle_generated_over_casadi_c_native",
        "/ratios/ik_generated_over_casadi_c_native",
    ];
    for path in casadi {
        if cfg!(feature = "casadi-c") {
            positive(path);
        } else {
            assert_eq!(
                report.pointer(path),
                Some(&serde_json::Value::Null),
                "{path}"
            );
        }
    }
    // The batch section: ns per state of terms, ik and forward_dynamics over the batch
    // states at every width this CPU runs (and no other), beside the per-state loops over
    // the same states (CasADi's C of forward_dynamics is not built: null).
    assert_eq!(
        report
            .pointer("/batch_ns_per_state/states")
            .and_then(|v| v.as_u64()),
        Some(rsp_model::bench_inputs::BATCH_STATES as u64)
    );
    use rsp_runtime::batch::Width;
    for function in ["terms", "ik", "forward_dynamics"] {
        let row = format!("/batch_ns_per_state/{function}");
        let widths = report
            .pointer(&format!("{row}/widths"))
            .and_then(|v| v.as_object())
            .unwrap_or_else(|| panic!("{row}/widths"));
        let available: Vec<&str> = Width::ALL
            .into_iter()
            .filter(|w| w.available())
            .map(Width::name)
            .collect();
        let mut names: Vec<&str> = widths.keys().map(String::as_str).collect();
        names.sort_unstable();
        let mut expected = available.clone();
        expected.sort_unstable();
        assert_eq!(names, expected, "{row}/widths");
        for loop_name in ["scalar_f64", "scalar_f32", "casadi_c", "casadi_c_native"] {
            let casadi = loop_name.starts_with("casadi");
            let built = !casadi || (cfg!(feature = "casadi-c") && function != "forward_dynamics");
            for width in &available {
                let paths = [
                    format!("{row}/widths/{width}"),
                    format!("{row}/ratios/{loop_name}_over_{width}"),
                ];
                for path in paths {
                    if built || path.contains("/widths/") {
                        positive(&path);
                    } else {
                        assert_eq!(report.pointer(&path), Some(&serde_json::Value::Null));
                    }
                }
            }
            let path = format!("{row}/{loop_name}");
            if built {
                positive(&path);
            } else {
                assert_eq!(
                    report.pointer(&path),
                    Some(&serde_json::Value::Null),
                    "{path}"
                );
            }
        }
    }
    // The operation counts are the emitted ones, as in the generated module.
    let ops = |name: &str| {
        report
            .pointer(&format!("/operations/{name}"))
            .and_then(|v| v.as_u64())
    };
    // One 10 s run per controller of table4-upper, on each plant path.
    let scenario = rsp_studies::reproduce::plan::shipped("table4-upper").unwrap();
    for kind in &scenario.controllers {
        for path in ["graph", "through_terms"] {
            for stat in ["min", "median"] {
                positive(&format!("/run_ms/{}/{path}/{stat}", kind.name()));
            }
        }
    }
    // 64 runs made as a sweep makes them (1 s each with --quick): alone on the scalar graph
    // plant, and in lockstep groups of 1, 8 and 64 on the batch plant.
    let lockstep = |key: &str| report.pointer(&format!("/lockstep_ms_per_run/{key}"));
    assert_eq!(lockstep("runs").and_then(|v| v.as_u64()), Some(64));
    assert_eq!(lockstep("run_seconds").and_then(|v| v.as_f64()), Some(1.0));
    for stat in ["min", "median"] {
        positive(&format!("/lockstep_ms_per_run/alone_graph/{stat}"));
        for group in [1, 8, 64] {
            positive(&format!("/lockstep_ms_per_run/groups/{group}/{stat}"));
        }
    }
    for group in [1, 8, 64] {
        positive(&format!(
            "/lockstep_ms_per_run/alone_graph_over_group/{group}"
        ));
    }
    // The C ABI against the Rust calls, and the controller FMU's tick.
    for key in [
        "terms_rust",
        "terms_c",
        "terms_rust_into_c_layout",
        "terms_c_over_rust",
        "controller_step_rust",
        "controller_step_c",
        "controller_step_c_over_rust",
        "controller_fmu_tick",
        "controller_fmu_tick_over_rust",
    ] {
        positive(&format!("/c_abi_ns/{key}"));
    }
    for (name, count) in rsp_model::shipped::ankle_3rcc::OPERATIONS {
        if ["terms", "ik", "forward_dynamics"].contains(name) {
            assert_eq!(ops(name), Some(*count as u64), "{name}");
        }
    }
}

#[test]
fn precision_prints_the_f32_error_table() {
    let table = rsp_model::f32_error::f32_table().unwrap();
    let text = rspm(&["precision"], "");
    assert!(
        text.status.success(),
        "{}",
        String::from_utf8_lossy(&text.stderr)
    );
    assert!(String::from_utf8_lossy(&text.stdout).contains(&table.markdown()));
    let out = rspm(&["precision", "--json"], "");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["states"], rsp_model::f32_error::STATES);
    let outputs = json["outputs"].as_array().unwrap();
    assert_eq!(outputs.len(), table.outputs.len());
    for (o, want) in outputs.iter().zip(&table.outputs) {
        assert_eq!(o["function"], want.function);
        assert_eq!(o["output"], want.output);
        for (field, value) in [("max_rel", want.max_rel), ("rms_rel", want.rms_rel)] {
            let read = o[field].as_f64().unwrap();
            assert!(
                (read - value).abs() <= 4.0 * f64::EPSILON * value,
                "{field}: {read}"
            );
        }
    }
}

#[test]
fn export_fmu_packs_the_unit_and_names_what_stops_it() {
    use std::io::Read as _;
    let dir =
        common::fresh_dir(&std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("export-fmu"));
    let library = dir.join("librspm.so");
    std::fs::write(&library, b"a stand-in binary").unwrap();
    let fmu = dir.join("stbc.fmu");
    let (lib, out) = (library.to_str().unwrap(), fmu.to_str().unwrap());
    let made = rspm(
        &[
            "export-fmu",
            "scenarios/table4-upper.toml",
            "--kind",
            "controller",
            "--out",
            out,
            "--library",
            lib,
        ],
        "",
    );
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut read = |name: &str| {
        let mut bytes = Vec::new();
        zip.by_name(name).unwrap().read_to_end(&mut bytes).unwrap();
        bytes
    };
    assert_eq!(
        read("binaries/linux64/rspm_controller.so"),
        b"a stand-in binary"
    );
    let unit: toml::Value =
        toml::from_str(&String::from_utf8(read("resources/fmu.toml")).unwrap()).unwrap();
    let guid = unit["guid"].as_str().unwrap().to_owned();
    assert_eq!(
        (unit["kind"].as_str(), unit["controller"].as_str()),
        (Some("controller"), Some("stbc"))
    );
    let description = String::from_utf8(read("modelDescription.xml")).unwrap();
    assert!(
        description.contains(&format!(r#"guid="{guid}""#)),
        "{description}"
    );
    assert!(
        description.contains(r#"name="stbc.kp_theta""#)
            && description.contains(r#"causality="parameter" variability="tunable""#)
    );
    // The packed scenario is the file's, beside the robot's model file.
    let packed = String::from_utf8(read("resources/scenario.toml")).unwrap();
    assert!(
        packed.contains("table4-upper") && packed.contains(r#"plant_model = "plant-model.toml""#),
        "{packed}"
    );
    assert_eq!(
        read("resources/plant-model.toml"),
        rsp_model::model_file::DEFAULT_TEXT.as_bytes()
    );

    // The same unit again: the same GUID (a digest of the description and the resources).
    let again = dir.join("again.fmu");
    let args = [
        "export-fmu",
        "scenarios/table4-upper.toml",
        "--kind",
        "controller",
        "--out",
        again.to_str().unwrap(),
        "--library",
        lib,
    ];
    assert!(rspm(&args, "").status.success());
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&again).unwrap()).unwrap();
    let mut text = String::new();
    zip.by_name("resources/fmu.toml")
        .unwrap()
        .read_to_string(&mut text)
        .unwrap();
    assert!(text.contains(&guid));

    let missing = rspm(
        &[
            "export-fmu",
            "scenarios/table4-upper.toml",
            "--kind",
            "plant",
            "--out",
            out,
            "--library",
            "no/such/librspm.so",
        ],
        "",
    );
    assert!(!missing.status.success());
    let stderr = String::from_utf8_lossy(&missing.stderr);
    assert!(
        stderr.contains("no/such/librspm.so") && stderr.contains("cargo build --release -p rspm-c"),
        "{stderr}"
    );

    let faulty = dir.join("faulty.toml");
    let text = std::fs::read_to_string(common::root().join("scenarios/table4-upper.toml")).unwrap();
    std::fs::write(
        &faulty,
        format!("{text}\n[[faults]]\nkind = \"lost\"\nstart_s = 1.0\nactuator = 1\n"),
    )
    .unwrap();
    let refused = rspm(
        &[
            "export-fmu",
            faulty.to_str().unwrap(),
            "--kind",
            "plant",
            "--out",
            out,
            "--library",
            lib,
        ],
        "",
    );
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("remove its [[faults]]"));
}

#[test]
fn base_params_lists_the_identifiable_combinations_with_their_values() {
    let out = rspm(&["base-params", "--json"], "");
    assert!(out.status.success(), "{}", stderr(&out));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["standard_parameters"], 36);
    for (key, tolerance) in [
        ("rank_tolerance", 1e-8),
        ("zero_column_tolerance", 1e-10),
        ("pivot_tie_tolerance", 1e-9),
    ] {
        assert_eq!(report[key].as_f64(), Some(tolerance), "{key}");
    }
    let count = report["base_parameters"].as_u64().unwrap();
    assert_eq!(report["parameters"].as_array().unwrap().len() as u64, count);
    // The masses never reach the torques; friction always does.
    let zero: Vec<&str> = report["unidentifiable"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    for body in ["proximal", "distal", "platform"] {
        assert!(zero.contains(&format!("{body}.mass").as_str()), "{zero:?}");
    }
    let leads: Vec<&str> = report["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["lead"].as_str().unwrap())
        .collect();
    for j in 1..=3 {
        assert!(
            leads.contains(&format!("friction.viscous.{j}").as_str()),
            "{leads:?}"
        );
    }
    // The pivots separate the base parameters from the rest by orders of magnitude.
    let pivots: Vec<f64> = report["pivots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let k = count as usize;
    assert!(pivots[k - 1] > 1e6 * pivots[k], "{pivots:?}");
    // The table names every base parameter; another model file and a bad one.
    let table = rspm(&["base-params"], "");
    let text = String::from_utf8(table.stdout).unwrap();
    assert!(text.contains(&format!("{count} of the 36")), "{text}");
    let fixture = common::root().join("tests/fixtures/geometry-change/ankle-3rcc-changed.toml");
    let other = rspm(&["base-params", "--model", fixture.to_str().unwrap()], "");
    assert!(other.status.success(), "{}", stderr(&other));
    let missing = rspm(&["base-params", "--model", "no-such-model.toml"], "");
    assert!(!missing.status.success());
    assert!(
        stderr(&missing).contains("no-such-model.toml"),
        "{}",
        stderr(&missing)
    );
}
