//! A replay opened in a real browser: `rspm simulate` makes a run,
//! `rspm replay` its page, and `replay/test/browser.test.mjs` opens it in Debian's
//! headless Chromium through playwright-core (node's test runner), at two times.
//!
//! Needs what `scripts/setup-replay.sh` installs (Debian's chromium, replay/node_modules);
//! the README's test command runs it first. Set REPLAY_SHOTS=DIR to keep the screenshots.

use rsp_test_support as common;

use std::path::Path;
use std::process::Command;

#[test]
fn a_replay_shows_the_runs_poses_in_headless_chromium() {
    let root = common::root();
    assert!(
        root.join("replay/node_modules/playwright-core").is_dir()
            && Path::new("/usr/bin/chromium").exists(),
        "the browser test needs Debian's chromium and replay/node_modules: run scripts/setup-replay.sh"
    );
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("replay-browser");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let rspm = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_rspm"))
            .args(args)
            .current_dir(&root)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "rspm {args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    let run = dir.join("run");
    let html = dir.join("replay.html");
    rspm(&[
        "simulate",
        "--scenario",
        "scenarios/table4-upper.toml",
        "--controller",
        "stbc",
        "--out",
        run.to_str().unwrap(),
    ]);
    rspm(&[
        "replay",
        run.to_str().unwrap(),
        "--out",
        html.to_str().unwrap(),
    ]);
    let size = std::fs::metadata(&html).unwrap().len();
    eprintln!("replay of a 10 s run: {size} bytes");
    let started = std::time::Instant::now();
    let o = Command::new("node")
        .args([
            "--test",
            "--test-reporter=spec",
            "replay/test/browser.test.mjs",
        ])
        .env("REPLAY_HTML", &html)
        .env("REPLAY_CSV", run.join("table4-upper-stbc.csv"))
        .current_dir(&root)
        .output()
        .expect("node (the machine's Node.js) runs");
    let report = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    eprintln!(
        "{report}\nbrowser test: {:.1} s",
        started.elapsed().as_secs_f64()
    );
    assert!(o.status.success(), "the browser test failed:\n{report}");
    // It ran its checks: node's runner reports them.
    assert!(
        report.contains("ℹ pass 9") && report.contains("ℹ fail 0"),
        "{report}"
    );
}
