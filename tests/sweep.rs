//! `rspm sweep`: the same bytes whatever the thread count or sharding, merges that refuse
//! gaps and overlaps by name, a case file that `rspm simulate` reruns bit for bit, sweep
//! files refused naming the field, and samples that depend only on `(seed, k)`.

mod common;

use std::path::{Path, PathBuf};

use common::toml_mutation::{self, Verdict};
use common::{rspm, scratch, stderr};
use rspm::sweep::spec::{self, Base, Distribution, SweepError};
use rspm::sweep::{Quantity, rows};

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
    let m = rspm::sweep::Manifest::read(&out).unwrap();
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

fn smoke_base() -> Base {
    let at = common::root().join("scenarios/table4-upper.toml");
    let text = std::fs::read_to_string(&at).unwrap();
    Base {
        origin: "table4-upper.toml".into(),
        file: rspm::scenario::parse_file(&text, "table4-upper.toml").unwrap(),
        text,
        dir: common::root().join("scenarios"),
    }
}

fn parse(text: &str) -> Result<spec::Sweep, SweepError> {
    let file = spec::parse_file(text, "test.toml")?;
    spec::validate(file, "test.toml", text.to_owned(), vec![smoke_base()])
}

fn smoke_text() -> String {
    std::fs::read_to_string(common::root().join(SMOKE)).unwrap()
}

#[test]
fn bad_sweep_files_are_refused_naming_the_field() {
    let base = smoke_text();
    for (edit, field) in [
        (("samples = 24", "samples = 0"), "`samples`"),
        (("samples = 24", "samples = 25"), "the grid's 2 cells"),
        (("low = 0.7,", "low = -0.7,"), "`parameters.inertia_scale`"),
        (
            ("low = 0.7, high = 1.3", "low = 1.3, high = 0.7"),
            "`parameters.inertia_scale`",
        ),
        (
            ("inertia_scale = {", "inertia = {"),
            "`parameters.inertia`: unknown quantity",
        ),
        (("x = \"inertia_scale\"", "x = \"alpha1_scale\""), "`map.x`"),
        (("bins = 4", "bins = 0"), "`map.bins`"),
        (("schema = 1", "schema = 9"), "`schema`"),
        (("name = \"smoke\"", "name = \"../x\""), "`name`"),
        (("duration_s = 1.0", "duration_s = -1.0"), "`duration_s`"),
    ] {
        let text = base.replacen(edit.0, edit.1, 1);
        assert_ne!(text, base, "{edit:?} edits nothing");
        let e = parse(&text).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(field), "{edit:?}: {e}");
    }
    // A trajectory scaled out of the workspace fails up front, naming the corner.
    let text = base.replace(
        "[map]",
        "trajectory_amplitude_scale = { distribution = \"uniform\", low = 1.0, high = 10.0 }\n\n[map]",
    );
    let e = parse(&text).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("high end") && e.contains("workspace"), "{e}");
    let typo = base.replace("distribution = \"uniform\"", "distribution = \"normal\"");
    let e = parse(&typo).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("normal") && e.contains("line"), "{e}");
}

#[test]
fn samples_depend_only_on_seed_and_index_and_cover_the_grid() {
    let sweep = parse(&smoke_text()).unwrap();
    let again = parse(&smoke_text()).unwrap();
    let mut cells = std::collections::BTreeSet::new();
    for k in 0..sweep.samples {
        let s = sweep.sample(k);
        assert_eq!(s, again.sample(k));
        for (q, v) in &s.values {
            let d = sweep.parameters.iter().find(|(p, _)| p == q).unwrap().1;
            let (low, high) = d.range();
            assert!((low..=high).contains(v), "{k}: {} = {v}", q.name());
            if let Distribution::Grid { .. } = d {
                cells.insert(v.to_bits());
            }
        }
    }
    assert_eq!(cells.len(), 2, "both noise levels sampled");
    assert_ne!(sweep.sample(0).values, sweep.sample(1).values);
    let reseeded = parse(&smoke_text().replace("seed = 7", "seed = 8")).unwrap();
    assert_ne!(sweep.sample(3).values, reseeded.sample(3).values);
}

#[test]
fn mutated_sweep_files_are_accepted_or_refused_naming_a_field_and_never_panic() {
    let judge = |text: &str| match parse(text) {
        Ok(s) => {
            let file = s.scenario_file(&s.sample(s.samples - 1)).ok_or("no base")?;
            rspm::scenario::validate(file, "mutant", Path::new("scenarios"))
                .map(|_| Verdict::Accepted)
                .map_err(|e| format!("accepted, but its last sample does not validate: {e}"))
        }
        Err(SweepError::Parse { message, .. }) => {
            if message.contains(" at line ") || message.contains('`') {
                Ok(Verdict::Parse)
            } else {
                Err(format!("a parse error without a place: {message}"))
            }
        }
        Err(SweepError::Invalid { problems, .. }) => {
            match problems.iter().find(|p| p.field.is_empty()) {
                Some(p) => Err(format!("a problem naming no field: {p}")),
                None => Ok(Verdict::Invalid),
            }
        }
        Err(SweepError::Base { .. }) => Ok(Verdict::Invalid),
        Err(e) => Err(format!("an unexpected error: {e}")),
    };
    toml_mutation::check_loader("sweep files", &[("smoke", smoke_text())], 1_500, judge);
}
