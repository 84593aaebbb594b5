//! The `--out` policy (docs/output.md) on the built binary: a folder is the run's alone
//! and replaced whole, a file is replaced whole or written through, inputs are never
//! outputs, an interrupted run leaves no staging folder and the earlier output intact, and
//! standard output and standard error failures are clean errors.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use super::{rspm, scratch, stderr};

/// Every file under `dir` (relative path → bytes).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, into: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for entry in std::fs::read_dir(dir).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                walk(root, &path, into);
            } else {
                let bytes = std::fs::read(&path).unwrap();
                into.insert(path.strip_prefix(root).unwrap().to_path_buf(), bytes);
            }
        }
    }
    let mut files = BTreeMap::new();
    walk(dir, dir, &mut files);
    files
}

/// The names in `dir` that a staging path would have.
fn staging_in(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("rspm-staging"))
        .collect()
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn simulate(out: &Path, extra: &[&str]) -> Output {
    let out = out.to_str().unwrap();
    let mut args = vec![
        "simulate",
        "--scenario",
        "scenarios/table4-upper.toml",
        "--out",
        out,
    ];
    args.extend(extra);
    rspm(&args)
}

fn assert_refused(out: &Output, needles: &[&str]) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    for needle in needles {
        assert!(err.contains(needle), "`{needle}` not in: {err}");
    }
}

#[test]
fn a_rerun_replaces_the_output_folder_whole() {
    let dir = scratch("output-rerun");
    let out = dir.join("run");
    let first = simulate(&out, &["--controller", "stbc", "--controller", "smc"]);
    assert!(first.status.success(), "{}", stderr(&first));
    assert_eq!(
        names(&out),
        [
            ".rspm-output.json",
            "results.json",
            "summary.csv",
            "table4-upper-smc.csv",
            "table4-upper-stbc.csv"
        ]
    );
    let rerun = simulate(&out, &["--controller", "ctc"]);
    assert!(rerun.status.success(), "{}", stderr(&rerun));
    assert_eq!(
        names(&out),
        [
            ".rspm-output.json",
            "results.json",
            "summary.csv",
            "table4-upper-ctc.csv"
        ],
        "the first run's CSVs went with it"
    );
    let marker: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join(".rspm-output.json")).unwrap())
            .unwrap();
    assert_eq!(
        marker["files"],
        serde_json::json!(["results.json", "summary.csv", "table4-upper-ctc.csv"])
    );
    let replay = rspm(&[
        "replay",
        out.to_str().unwrap(),
        "--controller",
        "stbc",
        "--out",
        dir.join("page.html").to_str().unwrap(),
    ]);
    assert_refused(&replay, &["stbc"]);
    assert!(staging_in(&dir).is_empty(), "{:?}", staging_in(&dir));
}

#[test]
fn a_folder_rspm_did_not_write_is_refused_and_left_alone() {
    let dir = scratch("output-foreign");
    let out = dir.join("mine");
    std::fs::create_dir_all(out.join("data")).unwrap();
    std::fs::write(out.join("notes.txt"), "my notes").unwrap();
    let before = snapshot(&out);
    let refused = simulate(&out, &["--controller", "ctc"]);
    assert_refused(
        &refused,
        &[
            "mine",
            "is not empty and is not an output of rspm's",
            "data, notes.txt",
        ],
    );
    assert_eq!(snapshot(&out), before);
    // A file where the folder must go, and /proc, are refused the same way.
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    assert_refused(
        &simulate(&file, &[]),
        &["a file of that name is in the way"],
    );
    assert_refused(
        &simulate(Path::new("/proc"), &[]),
        &["/proc is not empty and is not an output of rspm's"],
    );
    // The current folder cannot be swapped for a new one.
    let here = dir.join("here");
    std::fs::create_dir(&here).unwrap();
    let scenario = rsp_test_support::root().join("scenarios/table4-upper.toml");
    let in_place = Command::new(env!("CARGO_BIN_EXE_rspm"))
        .args([
            "simulate",
            "--scenario",
            scenario.to_str().unwrap(),
            "--out",
            ".",
        ])
        .current_dir(&here)
        .output()
        .unwrap();
    assert_refused(
        &in_place,
        &["cannot replace the output folder .: it is or holds the current folder"],
    );
    assert_eq!(names(&here), Vec::<String>::new());
    // An empty folder is taken.
    let empty = dir.join("empty");
    std::fs::create_dir(&empty).unwrap();
    assert!(simulate(&empty, &["--controller", "ctc"]).status.success());
    assert!(empty.join("table4-upper-ctc.csv").is_file());
    assert!(staging_in(&dir).is_empty(), "{:?}", staging_in(&dir));
}

#[test]
fn an_output_that_is_or_holds_an_input_is_refused_naming_both() {
    let dir = scratch("output-inputs");
    let inside = dir.join("inside");
    std::fs::create_dir(&inside).unwrap();
    let scenario = inside.join("s.toml");
    std::fs::copy(
        rsp_test_support::root().join("scenarios/table4-upper.toml"),
        &scenario,
    )
    .unwrap();
    let refused = rspm(&[
        "simulate",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        inside.to_str().unwrap(),
    ]);
    assert_refused(
        &refused,
        &["refusing to write", "inside", "holds", "s.toml"],
    );

    let run = dir.join("run");
    assert!(simulate(&run, &["--controller", "ctc"]).status.success());
    let csv = run.join("table4-upper-ctc.csv");
    let before = std::fs::read(&csv).unwrap();
    let replay = rspm(&[
        "replay",
        csv.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert_refused(
        &replay,
        &["refusing to write", "is", "which this command reads"],
    );
    assert_eq!(std::fs::read(&csv).unwrap(), before);

    let model = dir.join("model.toml");
    std::fs::copy(
        rsp_test_support::root().join("models/ankle-3rcc.toml"),
        &model,
    )
    .unwrap();
    let m = model.to_str().unwrap();
    assert_refused(
        &rspm(&["export-mjcf", m, "--out", m]),
        &[
            "refusing to write",
            "model.toml",
            "which this command reads",
        ],
    );
}

#[test]
fn a_file_output_follows_links_writes_through_devices_and_refuses_folders() {
    let dir = scratch("output-file");
    let run = dir.join("run");
    assert!(simulate(&run, &["--controller", "ctc"]).status.success());
    let csv = run.join("table4-upper-ctc.csv");
    let replay_to = |out: &str| rspm(&["replay", csv.to_str().unwrap(), "--out", out]);

    let full = replay_to("/dev/full");
    assert_refused(&full, &["/dev/full", "No space left on device"]);
    assert!(
        !Path::new("/dev/full").is_file(),
        "the device is still a device"
    );

    let page = dir.join("page.html");
    assert!(replay_to(page.to_str().unwrap()).status.success());
    let expected = std::fs::read(&page).unwrap();

    let target = dir.join("target.html");
    std::fs::write(&target, "old").unwrap();
    let link = dir.join("link.html");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    assert!(replay_to(link.to_str().unwrap()).status.success());
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read(&target).unwrap(), expected);

    let fifo = dir.join("fifo");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    assert!(replay_to(fifo.to_str().unwrap()).status.success());
    assert_eq!(reader.join().unwrap(), expected, "written through the FIFO");

    // /dev/stdout into a pipe: a link to a pipe with no path, written through.
    let piped = replay_to("/dev/stdout");
    assert!(piped.status.success(), "{}", stderr(&piped));
    assert_eq!(piped.stdout, expected, "written through standard output");

    // /dev/stdout redirected to a file is appended to, not replaced.
    let log = dir.join("log.html");
    std::fs::write(&log, "old\n").unwrap();
    let appended = Command::new("sh")
        .arg("-c")
        .arg("exec \"$0\" replay \"$1\" --out /dev/stdout >> \"$2\"")
        .args([
            env!("CARGO_BIN_EXE_rspm"),
            csv.to_str().unwrap(),
            log.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(appended.status.success(), "{}", stderr(&appended));
    let log = std::fs::read(&log).unwrap();
    assert!(
        log.starts_with(b"old\n") && log[4..] == expected[..],
        "{} bytes, not old + the page",
        log.len()
    );

    let slash = format!("{}/", dir.join("newdir").display());
    assert_refused(&replay_to(&slash), &["ends in `/`"]);
    assert!(!dir.join("newdir").exists());
    assert_refused(&replay_to(dir.to_str().unwrap()), &["it is a folder"]);
    assert!(staging_in(&dir).is_empty(), "{:?}", staging_in(&dir));
}

/// A scenario of `seconds`, in `dir`.
fn long_scenario(dir: &Path, seconds: u32) -> PathBuf {
    let text =
        std::fs::read_to_string(rsp_test_support::root().join("scenarios/table4-upper.toml"))
            .unwrap()
            .replace("duration_s = 10.0", &format!("duration_s = {seconds}.0"));
    let path = dir.join("long.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Starts `args`, sends `signal` after `after`, and returns its output.
fn interrupted(args: &[&str], signal: &str, after: Duration) -> Output {
    let child = Command::new(env!("CARGO_BIN_EXE_rspm"))
        .args(args)
        .current_dir(rsp_test_support::root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let started = Instant::now();
    let out = child.wait_with_output().unwrap();
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "it stopped promptly"
    );
    out
}

#[test]
fn an_interrupted_simulate_leaves_no_staging_folder_and_the_old_output_intact() {
    let dir = scratch("output-signal-simulate");
    let out = dir.join("out");
    assert!(simulate(&out, &["--controller", "ctc"]).status.success());
    let before = snapshot(&out);
    let scenario = long_scenario(&dir, 100);
    let args = [
        "simulate",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    for (signal, code) in [("-INT", 130), ("-TERM", 143)] {
        let stopped = interrupted(&args, signal, Duration::from_millis(500));
        assert_eq!(stopped.status.code(), Some(code), "{}", stderr(&stopped));
        assert!(stderr(&stopped).contains("unfinished output removed"));
        assert!(
            staging_in(&dir).is_empty(),
            "{signal}: {:?}",
            staging_in(&dir)
        );
        assert_eq!(
            snapshot(&out),
            before,
            "{signal}: the earlier output is intact"
        );
    }
}

#[test]
fn an_interrupted_sweep_leaves_no_staging_folder() {
    let dir = scratch("output-signal-sweep");
    let base = rsp_test_support::root().join("scenarios/table4-upper.toml");
    let spec = dir.join("long.toml");
    std::fs::write(
        &spec,
        format!(
            "schema = 1\nname = \"long\"\ndescription = \"a sweep to interrupt\"\n\
             base = [{:?}]\ncontrollers = [\"stbc\", \"ctc\"]\nsamples = 2000\nseed = 1\n\
             duration_s = 2.0\n\n[parameters]\n\
             inertia_scale = {{ distribution = \"uniform\", low = 0.9, high = 1.1 }}\n",
            base.display().to_string()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let args = [
        "sweep",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    let stopped = interrupted(&args, "-INT", Duration::from_millis(1500));
    assert_eq!(stopped.status.code(), Some(130), "{}", stderr(&stopped));
    assert!(
        !out.exists(),
        "no output folder from an interrupted first run"
    );
    assert!(staging_in(&dir).is_empty(), "{:?}", staging_in(&dir));
}

#[test]
fn a_staging_folder_of_a_dead_process_is_removed_by_the_next_run_and_a_live_one_kept() {
    let dir = scratch("output-stale");
    let dead = dir.join(".out.rspm-staging-999999-0");
    std::fs::create_dir(&dead).unwrap();
    std::fs::write(dead.join("table4-upper-ctc.csv"), "half a file").unwrap();
    std::fs::write(dir.join(".out.rspm-staging-999999-0.lock"), "").unwrap();
    let live = dir.join(".out.rspm-staging-999998-0");
    std::fs::create_dir(&live).unwrap();
    let lock = std::fs::File::create(dir.join(".out.rspm-staging-999998-0.lock")).unwrap();
    lock.lock().unwrap();

    let run = simulate(&dir.join("out"), &["--controller", "ctc"]);
    assert!(run.status.success(), "{}", stderr(&run));
    assert!(
        stderr(&run).contains(&format!(
            "removed {}, left by an interrupted run",
            dead.display()
        )),
        "{}",
        stderr(&run)
    );
    assert!(!dead.exists() && !dir.join(".out.rspm-staging-999999-0.lock").exists());
    assert!(
        live.exists(),
        "a staging folder whose process lives is kept"
    );
    drop(lock);
}

/// Runs `rspm args` through `sh` with `redirect` applied (`>&-`, `>/dev/full`, …).
fn redirected(args: &str, redirect: &str) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(format!("exec \"$0\" {args} {redirect}"))
        .arg(env!("CARGO_BIN_EXE_rspm"))
        .current_dir(rsp_test_support::root())
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

#[test]
fn a_closed_or_full_standard_output_is_an_error_exit_everywhere() {
    let dir = scratch("output-stdout");
    let sweep = dir.join("sweep");
    let made = rspm(&[
        "sweep",
        "sweeps/smoke.toml",
        "--out",
        sweep.to_str().unwrap(),
    ]);
    assert!(made.status.success(), "{}", stderr(&made));
    let case = format!("sweep case {} 0", sweep.display());
    let lines = dir.join("lines.jsonl");
    std::fs::write(
        &lines,
        "{\"x\":[0.1,0,0],\"xdot\":[0,0,0],\"xddot\":[0,0,0]}\n",
    )
    .unwrap();
    let eval = format!("eval --input {}", lines.display());
    let sim = format!(
        "simulate --scenario scenarios/table4-upper.toml --controller ctc --out {}",
        dir.join("sim").display()
    );
    let commands = [
        "ik 1 2 3",
        "fk -- -57.2026 -57.2026 -57.2026",
        eval.as_str(),
        "export-mjcf",
        case.as_str(),
        "precision",
        sim.as_str(),
        "--help",
    ];
    for command in commands {
        let closed = redirected(command, ">&-");
        let err = stderr(&closed);
        assert_eq!(closed.status.code(), Some(2), "{command} >&-: {err}");
        assert!(
            err.contains("standard output is closed"),
            "{command}: {err}"
        );
        let full = redirected(command, ">/dev/full");
        let err = stderr(&full);
        assert_eq!(full.status.code(), Some(2), "{command} >/dev/full: {err}");
        assert!(err.contains("No space left on device"), "{command}: {err}");
        let discarded = redirected(command, ">/dev/null");
        assert_eq!(
            discarded.status.code(),
            Some(0),
            "{command} >/dev/null: {}",
            stderr(&discarded)
        );
    }
}

#[test]
fn a_failing_standard_error_never_turns_an_error_into_a_panic() {
    let full = redirected("simulate --scenario missing.toml", "2>/dev/full");
    assert_eq!(full.status.code(), Some(2));
    let closed = redirected("ik --model missing.toml 0 0 0", "2>&-");
    assert_eq!(closed.status.code(), Some(2));
}

#[test]
fn a_shard_into_a_whole_sweeps_folder_replaces_it_and_sweep_outputs_never_overwrite_inputs() {
    let dir = scratch("output-sweep");
    let out = dir.join("sweep");
    let o = out.to_str().unwrap();
    let whole = rspm(&["sweep", "sweeps/smoke.toml", "--out", o]);
    assert!(whole.status.success(), "{}", stderr(&whole));
    assert!(out.join("summary.json").is_file() && out.join("figures").is_dir());

    let manifest = out.join("sweep.json");
    let before = std::fs::read(&manifest).unwrap();
    let case = rspm(&["sweep", "case", o, "0", "--out", manifest.to_str().unwrap()]);
    assert_refused(
        &case,
        &[
            "refusing to write",
            "sweep.json",
            "which this command reads",
        ],
    );
    assert_eq!(std::fs::read(&manifest).unwrap(), before);
    let merge = rspm(&["sweep", "merge", o, "--out", o]);
    assert_refused(
        &merge,
        &["refusing to write", "it is", "which this command reads"],
    );
    assert!(
        out.join("summary.json").is_file(),
        "the refused merge left it as it was"
    );

    let shard = rspm(&["sweep", "sweeps/smoke.toml", "--shard", "1/3", "--out", o]);
    assert!(shard.status.success(), "{}", stderr(&shard));
    assert_eq!(
        names(&out),
        [".rspm-output.json", "rows.parquet", "sweep.json"],
        "the whole sweep's summary, report and figures went with it"
    );

    // A merge that fails (shards 0 and 2 missing) creates no --out.
    let merged = dir.join("merged");
    let failed = rspm(&["sweep", "merge", o, "--out", merged.to_str().unwrap()]);
    assert_refused(&failed, &["are in no shard"]);
    assert!(!merged.exists());
    assert!(staging_in(&dir).is_empty(), "{:?}", staging_in(&dir));
}
