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
    ok(&["sweep", SMOKE, "--out", path(&one), "--jobs", "1"]);
    ok(&["sweep", SMOKE, "--out", path(&two), "--jobs", "2"]);
    let shards: Vec<PathBuf> = (0..3).map(|i| dir.join(format!("shard-{i}"))).collect();
    for (i, s) in shards.iter().enumerate() {
        ok(&[
            "sweep",
            SMOKE,
            "--out",
            path(s),
            "--shard",
            &format!("{i}/3"),
        ]);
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
