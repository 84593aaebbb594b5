//! `rspm sweep`: the same bytes whatever the thread count or sharding, merges that refuse
//! gaps and overlaps by name, a case file that `rspm simulate` reruns bit for bit, sweep
//! files refused naming the field, and samples that depend only on `(seed, k)`.

use rsp_test_support as common;

use std::path::Path;

use common::toml_mutation::{self, Verdict};
use rsp_studies::sweep::spec::{self, Base, Distribution, SweepError};
use rsp_studies::sweep::{self, Manifest, Quantity, Shard, manifest, rows};

const SMOKE: &str = "sweeps/smoke.toml";

fn smoke_base() -> Base {
    let at = common::root().join("scenarios/table4-upper.toml");
    let text = std::fs::read_to_string(&at).unwrap();
    Base {
        origin: "table4-upper.toml".into(),
        file: rsp_experiment::scenario::parse_file(&text, "table4-upper.toml").unwrap(),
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
            rsp_experiment::scenario::validate(file, "mutant", Path::new("scenarios"))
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

/// A tiny sweep file in `dir` (2 samples × 1 controller, 50 ms runs, one quantity): its
/// shards' rows files are small enough to corrupt byte by byte.
fn tiny_sweep(dir: &Path) -> (spec::Sweep, std::path::PathBuf) {
    let base = common::root().join("scenarios/table4-upper.toml");
    let text = format!(
        "schema = 1\nname = \"tiny\"\nbase = [{:?}]\ncontrollers = [\"stbc\"]\nsamples = 2\n\
         seed = 3\nduration_s = 0.05\n\n[parameters]\n\
         inertia_scale = {{ distribution = \"uniform\", low = 0.8, high = 1.2 }}\n",
        base.display().to_string()
    );
    let path = dir.join("tiny.toml");
    std::fs::write(&path, text).unwrap();
    (spec::read(&path).unwrap(), path)
}

/// Shards 0/2 and 1/2 of the tiny sweep, run into `dir`.
fn tiny_shards(dir: &Path) -> Vec<std::path::PathBuf> {
    let (sweep, path) = tiny_sweep(dir);
    (0..2)
        .map(|index| {
            let out = dir.join(format!("shard-{index}"));
            let shard = Shard { index, count: 2 };
            sweep::run_to(&sweep, &path, shard, Some(1), false, &out, |_| {}).unwrap();
            out
        })
        .collect()
}

fn read_rows(dir: &Path) -> Vec<rows::Row> {
    let m = Manifest::read(dir).unwrap();
    let quantities: Vec<Quantity> = m
        .quantities
        .iter()
        .map(|n| Quantity::from_name(n).unwrap())
        .collect();
    rows::read(&dir.join(sweep::ROWS), &quantities)
        .unwrap()
        .map(Result::unwrap)
        .collect()
}

/// What merging the shards made of one corrupt byte.
#[derive(Debug, Default)]
struct Outcomes {
    refused: usize,
    unchanged: usize,
    changed: usize,
    panicked: usize,
}

/// Flips every byte of `shards[1]`'s rows file in turn (XOR 0xFF) and merges, with its
/// manifest's hash left (`rehash` false) or recomputed to match the corrupt file (a
/// hand-edited shard); `refusal` judges every refusal's message. The files are restored
/// at the end.
fn flip_every_byte(
    dir: &Path,
    shards: &[std::path::PathBuf],
    rehash: bool,
    refusal: impl Fn(&str),
) -> Outcomes {
    let clean = {
        let out = dir.join("clean");
        sweep::merge(shards, &out).unwrap();
        read_rows(&out)
    };
    let rows_path = shards[1].join(sweep::ROWS);
    let manifest_path = shards[1].join(manifest::FILE);
    let (bytes, manifest_text) = (
        std::fs::read(&rows_path).unwrap(),
        std::fs::read_to_string(&manifest_path).unwrap(),
    );
    let mut outcomes = Outcomes::default();
    for at in 0..bytes.len() {
        let mut flipped = bytes.clone();
        flipped[at] ^= 0xFF;
        std::fs::write(&rows_path, &flipped).unwrap();
        if rehash {
            let mut m: Manifest = serde_json::from_str(&manifest_text).unwrap();
            m.rows_sha256 = rows::sha256(&rows_path).unwrap();
            std::fs::write(&manifest_path, serde_json::to_string(&m).unwrap()).unwrap();
        }
        let out = dir.join(format!("merged-{at}"));
        match std::panic::catch_unwind(|| sweep::merge(shards, &out)) {
            Err(_) => outcomes.panicked += 1,
            Ok(Err(e)) => {
                refusal(&e.to_string());
                // A refusal by the hash comes before the output folder is made; one while
                // reading, after (empty: the folder is written all or nothing).
                let made = if rehash {
                    out.join(sweep::ROWS)
                } else {
                    out.clone()
                };
                assert!(!made.exists(), "byte {at}: a refused merge wrote {made:?}");
                outcomes.refused += 1;
            }
            Ok(Ok(_)) if read_rows(&out) == clean => outcomes.unchanged += 1,
            Ok(Ok(_)) => outcomes.changed += 1,
        }
        let _ = std::fs::remove_dir_all(&out);
    }
    std::fs::write(&rows_path, &bytes).unwrap();
    std::fs::write(&manifest_path, &manifest_text).unwrap();
    eprintln!(
        "{} bytes flipped (hash {}): {outcomes:?}",
        bytes.len(),
        if rehash { "recomputed" } else { "kept" }
    );
    outcomes
}

#[test]
fn merge_refuses_every_corrupt_byte_of_a_shard_by_its_hash_and_never_panics() {
    let dir = common::scratch!("sweep-flip-kept");
    let shards = tiny_shards(&dir);
    let len = std::fs::metadata(shards[1].join(sweep::ROWS))
        .unwrap()
        .len() as usize;
    let shown = shards[1].display().to_string();
    let o = flip_every_byte(&dir, &shards, false, |e| {
        assert!(
            e.contains(&shown) && e.contains("SHA-256 does not match"),
            "{e}"
        );
    });
    assert_eq!(
        (o.refused, o.unchanged, o.changed, o.panicked),
        (len, 0, 0, 0)
    );
}

#[test]
fn a_corrupt_shard_with_a_matching_hash_never_panics_the_merge() {
    let dir = common::scratch!("sweep-flip-rehashed");
    let shards = tiny_shards(&dir);
    let len = std::fs::metadata(shards[1].join(sweep::ROWS))
        .unwrap()
        .len() as usize;
    let o = flip_every_byte(&dir, &shards, true, |e| assert!(!e.is_empty()));
    assert_eq!(o.panicked, 0, "{o:?}");
    assert_eq!(o.refused + o.unchanged + o.changed, len, "{o:?}");
}

#[test]
fn a_box_invalid_inside_is_refused_naming_the_sample_its_value_and_why() {
    // eta2 x1.9 and x2.1 (the corners) validate; x2.0409 (sample 0) makes the controllers'
    // model nearly singular at home (min |J_theta,ii| = 0.0913), which its singularity
    // threshold (0.1) refuses.
    let text = smoke_text().replace(
        "kinematic_scale = { distribution = \"uniform\", low = 0.85, high = 1.15 }",
        "eta2_scale = { distribution = \"uniform\", low = 1.9, high = 2.1 }",
    );
    let text = text.replace("y = \"kinematic_scale\"", "y = \"eta2_scale\"");
    let e = parse(&text).map(|_| ()).unwrap_err().to_string();
    assert!(
        e.contains(
            "test.toml: `sample 0 (base table4-upper.toml, inertia_scale = 0.8007936176632607, \
             eta2_scale = 2.040855225607291, noise_relative_amplitude = 0)`"
        ) && e.contains("singularity.min_abs_j_theta`: 0.1 refuses even the home pose")
            && e.contains("nearly singular at home"),
        "{e}"
    );
    assert_eq!(
        e.matches("refuses even the home pose").count(),
        1,
        "said once: {e}"
    );
}

#[test]
fn an_invalid_sample_is_not_run_and_counted_apart_from_the_unstable() {
    // The smoke sweep, its box widened to eta2 x[1.9, 2.1] after validation (as a sample
    // between the checked ones could be): its invalid samples give invalid rows.
    let mut sweep = parse(&smoke_text()).unwrap();
    sweep.parameters.push((
        Quantity::Eta2,
        Distribution::Uniform {
            low: 1.9,
            high: 2.1,
        },
    ));
    let jobs: Vec<_> = (0..8)
        .flat_map(|k| sweep.controllers.clone().into_iter().map(move |c| (k, c)))
        .collect();
    let rows = sweep::shard::run_jobs(&sweep, &jobs);
    let invalid: Vec<u64> = rows
        .iter()
        .filter(|r| r.invalid())
        .map(|r| r.index)
        .collect();
    assert!(
        !invalid.is_empty() && invalid.len() < rows.len(),
        "{invalid:?}"
    );
    for r in rows.iter().filter(|r| r.invalid()) {
        let f = r.failure.as_deref().unwrap();
        assert!(
            f.starts_with("invalid: ") && f.contains("min_abs_j_theta"),
            "{f}"
        );
        assert_eq!((r.unstable_at_s, r.metrics), (None, None));
    }
    let summary = sweep::summary::summarise(&sweep, rows.iter().cloned().map(Ok)).unwrap();
    let per_controller = invalid.len() as u64 / 4;
    for c in &summary.controllers {
        assert_eq!(c.runs, 8);
        assert_eq!(c.invalid, per_controller, "{}", c.controller);
        assert_eq!(c.stable + c.unstable + c.invalid, 8);
        assert!(c.worst.iter().all(|w| !invalid.contains(&w.index)));
        if c.unstable == 0 {
            assert_eq!(c.stability_rate, 1.0, "{}", c.controller);
        }
    }
}

#[test]
fn sweeps_above_the_size_bounds_are_refused_unless_allowed() {
    // One controller, one quantity: 40 bytes a row, so the runs bound (10^6) comes first.
    let text = |samples: u64| {
        smoke_text()
            .replace("samples = 24", &format!("samples = {samples}"))
            .replace("duration_s = 1.0", "duration_s = 0.001")
            .replace("[\"stbc\", \"ctc\", \"smc\", \"smc-tde\"]", "[\"stbc\"]")
            .replace(
                "\n[map]\nx = \"inertia_scale\"\ny = \"kinematic_scale\"\nbins = 4",
                "",
            )
    };
    let at = parse(&text(sweep::estimate::MAX_RUNS)).unwrap();
    let estimate = sweep::Estimate::whole(&at);
    assert_eq!(
        (estimate.runs, estimate.rows_bytes),
        (1_000_000, 56_000_000)
    );
    assert_eq!(estimate.ticks, 1e6);
    estimate.check(false).unwrap();
    let over = parse(&text(sweep::estimate::MAX_RUNS + 2)).unwrap();
    let e = sweep::Estimate::whole(&over)
        .check(false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("1000002 runs (the bound is 1000000)") && e.contains("--allow-large"),
        "{e}"
    );
    sweep::Estimate::whole(&over).check(true).unwrap();
    // Four controllers and three quantities, 10^7 samples: 4 GB of rows.
    let big = smoke_text().replace("samples = 24", "samples = 10000000");
    let e = sweep::Estimate::whole(&parse(&big).unwrap())
        .check(false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("its rows file would be about 2.2 GB (the bound is 1.0 GB)")
            && e.contains("40000000 runs (10000000 samples × 4 controllers)"),
        "{e}"
    );
}

#[test]
fn case_files_of_a_sweep_validate_and_need_only_the_manifest() {
    let dir = common::scratch!("sweep-case-lib");
    let (sweep, path) = tiny_sweep(&dir);
    let out = dir.join("whole");
    sweep::run_to(&sweep, &path, Shard::WHOLE, Some(1), false, &out, |_| {}).unwrap();
    for k in 0..sweep.samples {
        let text = sweep::case(&out, k).unwrap();
        let origin = format!("case {k}");
        let scenario = rsp_experiment::scenario::parse(&text, &origin, Path::new("."))
            .unwrap_or_else(|e| panic!("case {k}: {e}"));
        assert!(
            scenario.description.contains(&format!("sample {k} (")),
            "{k}"
        );
    }
    let first = sweep::case(&out, 0).unwrap();
    std::fs::remove_file(out.join(sweep::ROWS)).unwrap();
    assert_eq!(sweep::case(&out, 0).unwrap(), first, "without rows.parquet");
}

#[test]
fn merging_another_sweep_says_what_differs_with_both_values() {
    let dir = common::scratch!("sweep-merge-differs");
    let shards = tiny_shards(&dir);
    let other = dir.join("other");
    std::fs::create_dir_all(&other).unwrap();
    let (sweep, path) = tiny_sweep(&other);
    let text = sweep.text.replace("samples = 2", "samples = 4");
    std::fs::write(&path, text).unwrap();
    let sweep = spec::read(&path).unwrap();
    let out = other.join("shard-1");
    sweep::run_to(
        &sweep,
        &path,
        Shard { index: 1, count: 2 },
        Some(1),
        false,
        &out,
        |_| {},
    )
    .unwrap();
    let e = sweep::merge(&[shards[0].clone(), out.clone()], &dir.join("m"))
        .unwrap_err()
        .to_string();
    let first = Manifest::read(&shards[0]).unwrap();
    let second = Manifest::read(&out).unwrap();
    for part in [
        format!(
            "{} holds another sweep than {}",
            out.display(),
            shards[0].display()
        ),
        format!(
            "sweep file: tiny.toml (sha256 {}) vs tiny.toml (sha256 {})",
            first.spec.sha256, second.spec.sha256
        ),
        "samples: 2 vs 4".into(),
    ] {
        assert!(e.contains(&part), "{part}: {e}");
    }
    assert!(!e.contains("controllers:") && !e.contains("bases:"), "{e}");
}

#[test]
fn a_parse_error_in_a_sweep_file_quotes_at_most_a_short_piece_of_its_line() {
    let text = format!("name = \"{}\" = 1\n", "x".repeat(200_000));
    let e = sweep::spec::parse_file(&text, "long.toml")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("long.toml"), "{e}");
    assert!(e.contains("TOML parse error at line 1"), "{e}");
    assert!(
        e.len() < 1_000,
        "{} bytes: the 200 kB line was echoed",
        e.len()
    );
}
