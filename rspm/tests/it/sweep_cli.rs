//! `rspm sweep`, the command: the same bytes whatever the thread count or sharding, merges
//! that refuse gaps and overlaps by name, and a case file that `rspm simulate` reruns bit
//! for bit.

use std::path::{Path, PathBuf};

use rsp_studies::sweep::{Quantity, rows};

use crate::{rspm, scratch, stderr};

const SMOKE: &str = "sweeps/smoke.toml";
const COMPARED: [&str; 4] = ["rows.parquet", "sweep.json", "summary.json", "report.md"];

fn ok(args: &[&str]) -> std::process::Output {
    let o = rspm(args);
    assert!(o.status.success(), "rspm {args:?} failed: {}", stderr(&o));
    o
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn read(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join(file)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(file).display()))
}

#[test]
fn threads_and_shards_write_the_same_bytes_and_merge_refuses_gaps_and_overlaps() {
    let dir = scratch("sweep-shards");
    let (one, two, merged) = (dir.join("one"), dir.join("two"), dir.join("merged"));
    let single = ok(&["sweep", SMOKE, "--out", path(&one), "--jobs", "1"]);
    assert!(
        stderr(&single).contains(
            "sweep `smoke` shard 0/1: 96 runs (24 samples × 4 controllers), 96 s simulated \
             (96000 control ticks), rows about 5.4 kB, on 1 thread"
        ),
        "{}",
        stderr(&single)
    );
    ok(&["sweep", SMOKE, "--out", path(&two), "--jobs", "2"]);
    // More threads than cores: run on the cores, saying so once.
    let many = dir.join("many");
    let started = std::time::Instant::now();
    let capped = ok(&["sweep", SMOKE, "--out", path(&many), "--jobs", "65535"]);
    assert!(started.elapsed().as_secs() < 30, "{:?}", started.elapsed());
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let note = format!("--jobs 65535: this machine has {cores} cores; running {cores} threads");
    assert_eq!(
        stderr(&capped).matches(&note).count(),
        1,
        "{}",
        stderr(&capped)
    );
    assert!(read(&one, "rows.parquet") == read(&many, "rows.parquet"));
    let shards = smoke_shards(&dir, 3);
    for s in &shards {
        assert!(
            !s.join("summary.json").exists(),
            "a shard writes no summary"
        );
    }
    // Out of order on the command line: the merge orders shards by their indices.
    ok(&[
        "sweep",
        "merge",
        path(&shards[2]),
        path(&shards[0]),
        path(&shards[1]),
        "--out",
        path(&merged),
    ]);
    for file in COMPARED {
        assert!(
            read(&one, file) == read(&two, file),
            "{file}: 1 vs 2 threads"
        );
        assert!(
            read(&one, file) == read(&merged, file),
            "{file}: whole vs merged"
        );
    }
    for f in ["stability.png", "max-error-cdf.png", "robustness-map.png"] {
        assert!(merged.join("figures").join(f).is_file(), "{f}");
    }

    let missing = rspm(&[
        "sweep",
        "merge",
        path(&shards[0]),
        path(&shards[2]),
        "--out",
        path(&dir.join("m1")),
    ]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(
        stderr(&missing).contains("samples 8..16 are in no shard"),
        "{}",
        stderr(&missing)
    );
    let twice = rspm(&[
        "sweep",
        "merge",
        path(&shards[0]),
        path(&shards[1]),
        path(&shards[1]),
        path(&shards[2]),
        "--out",
        path(&dir.join("m2")),
    ]);
    assert_eq!(twice.status.code(), Some(2));
    assert!(
        stderr(&twice).contains("samples 8..16 are in more than one shard"),
        "{}",
        stderr(&twice)
    );
    assert!(
        !dir.join("m2").join("rows.parquet").exists(),
        "a refused merge writes nothing"
    );
}

#[test]
fn a_case_file_reruns_its_row() {
    let dir = scratch("sweep-case");
    let out = dir.join("sweep");
    ok(&["sweep", SMOKE, "--out", path(&out), "--shard", "1/2"]);
    let m = rsp_studies::sweep::Manifest::read(&out).unwrap();
    let quantities: Vec<Quantity> = m
        .quantities
        .iter()
        .map(|n| Quantity::from_name(n).unwrap())
        .collect();
    let rows: Vec<rows::Row> = rows::read(&out.join("rows.parquet"), &quantities)
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let k = 17;
    let case = dir.join("case.toml");
    ok(&[
        "sweep",
        "case",
        path(&out),
        &k.to_string(),
        "--out",
        path(&case),
    ]);
    let sim = dir.join("sim");
    ok(&["simulate", "--scenario", path(&case), "--out", path(&sim)]);
    let results: serde_json::Value = serde_json::from_slice(&read(&sim, "results.json")).unwrap();
    let runs = results.as_array().unwrap();
    for row in rows.iter().filter(|r| r.index == k) {
        let run = runs
            .iter()
            .find(|r| r["controller"] == row.controller.name())
            .unwrap();
        let m = row.metrics.unwrap();
        for (name, v) in [
            ("max_err_deg", m.max_err_deg),
            ("mean_err_deg", m.mean_err_deg),
            ("peak_tau_nm", m.peak_tau_nm),
            ("roughness_nm", m.roughness_nm),
        ] {
            // Equal in release builds; the test profile's build has been seen to differ
            // in the last bit of a roughness (1 ulp), so this allows 4 ulps and no more.
            let simulated = run[name].as_f64().unwrap();
            assert!(
                (simulated - v).abs() <= 4.0 * f64::EPSILON * v.abs(),
                "{} {name}: simulate {simulated:e}, sweep row {v:e}",
                row.controller.name()
            );
        }
    }
    assert_eq!(rows.iter().filter(|r| r.index == k).count(), 4);

    let absent = rspm(&["sweep", "case", path(&out), "24"]);
    assert!(
        stderr(&absent).contains("sample 24 does not exist"),
        "{}",
        stderr(&absent)
    );
}

/// The `count` shards of the smoke sweep, run into `dir/shard-I`.
fn smoke_shards(dir: &Path, count: u32) -> Vec<PathBuf> {
    (0..count)
        .map(|i| {
            let s = dir.join(format!("shard-{i}"));
            ok(&[
                "sweep",
                SMOKE,
                "--out",
                path(&s),
                "--shard",
                &format!("{i}/{count}"),
            ]);
            s
        })
        .collect()
}

#[test]
fn merge_refuses_a_shard_whose_rows_changed_naming_it() {
    let dir = scratch("sweep-corrupt");
    let shards = smoke_shards(&dir, 2);
    let rows = shards[1].join("rows.parquet");
    let mut bytes = read(&shards[1], "rows.parquet");
    bytes[1000] ^= 0xFF;
    std::fs::write(&rows, bytes).unwrap();
    let out = dir.join("merged");
    let o = rspm(&[
        "sweep",
        "merge",
        path(&shards[0]),
        path(&shards[1]),
        "--out",
        path(&out),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let m = rsp_studies::sweep::Manifest::read(&shards[1]).unwrap();
    for part in [
        format!(
            "{}: the rows file's SHA-256 does not match",
            shards[1].display()
        ),
        format!("the manifest records {}", m.rows_sha256),
    ] {
        assert!(stderr(&o).contains(&part), "{part}: {}", stderr(&o));
    }
    assert!(!out.exists(), "a refused merge made {}", out.display());
}

/// The smoke sweep with each `(from, to)` of `edits` made, its base named by an absolute
/// path, written as `dir/variant.toml`.
fn smoke_variant(dir: &Path, edits: &[(&str, &str)]) -> PathBuf {
    let scenarios = rsp_test_support::root().join("scenarios");
    let text = edits.iter().fold(
        std::fs::read_to_string(rsp_test_support::root().join(SMOKE))
            .unwrap()
            .replace("../scenarios", &scenarios.display().to_string()),
        |text, (from, to)| text.replace(from, to),
    );
    let spec = dir.join("variant.toml");
    std::fs::write(&spec, text).unwrap();
    spec
}

#[test]
fn a_large_sweep_is_refused_before_any_work() {
    let dir = scratch("sweep-large");
    let spec = smoke_variant(
        &dir,
        &[
            ("samples = 24", "samples = 10000000"),
            ("duration_s = 1.0", "duration_s = 0.001"),
        ],
    );
    let out = dir.join("out");
    let o = rspm(&["sweep", path(&spec), "--out", path(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "a large sweep: its rows file would be about 2.2 GB (the bound is 1.0 GB), 40000000 \
             runs (the bound is 1000000); 40000000 runs (10000000 samples × 4 controllers), \
             40000 s simulated (40000000 control ticks)"
        ) && stderr(&o).contains("pass --allow-large"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
}

#[test]
fn a_long_sweep_logs_progress_within_seconds() {
    // One sample of four 400 s runs on one thread: one lockstep group, several seconds,
    // no run finished before the first timed line.
    let dir = scratch("sweep-progress");
    let spec = smoke_variant(
        &dir,
        &[
            ("samples = 24", "samples = 1"),
            ("duration_s = 1.0", "duration_s = 400.0"),
            ("points = 2", "points = 1"),
            ("high = 1e-4", "high = 0.0"),
        ],
    );
    let o = ok(&[
        "sweep",
        path(&spec),
        "--out",
        path(&dir.join("out")),
        "--jobs",
        "1",
    ]);
    let log = stderr(&o);
    let lines: Vec<&str> = log.lines().collect();
    assert!(
        lines.first().is_some_and(|l| l.contains(
            "4 runs (1 samples × 4 controllers), 1600 s simulated (1600000 control ticks)"
        )),
        "{log}"
    );
    assert_eq!(
        lines.get(1).copied(),
        Some("sweep shard 0/1: 0/4 runs after 2 s (no run finished yet)"),
        "{log}"
    );
    assert!(log.contains("sweep shard 0/1: 4/4 runs, "), "{log}");
}
