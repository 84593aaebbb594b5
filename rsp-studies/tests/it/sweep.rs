//! `rspm sweep`: the same bytes whatever the thread count or sharding, merges that refuse
//! gaps and overlaps by name, a case file that `rspm simulate` reruns bit for bit, sweep
//! files refused naming the field, and samples that depend only on `(seed, k)`.

use rsp_test_support as common;

use std::path::Path;

use common::toml_mutation::{self, Verdict};
use rsp_studies::sweep::spec::{self, Base, Distribution, SweepError};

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
