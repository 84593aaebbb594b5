//! A seeded property test of the scenario loader, like the graph and model-file loaders':
//! thousands of mutated scenario files, each accepted (and then runnable: a few ticks of a
//! controller it names, within the run-size limits) or refused with an error that names a
//! field (or, for a syntax error, a line and column). Never a panic.

use rsp_test_support as common;

use common::toml_mutation::{self, Verdict};
use rsp_experiment::run::{self, Job};
use rsp_experiment::scenario::{self, ScenarioError};

/// The scenario file's top-level fields (`src/scenario/schema.rs`).
const TOP_LEVEL: [&str; 19] = [
    "schema",
    "name",
    "description",
    "plant_model",
    "duration_s",
    "control_rate_hz",
    "substeps",
    "controllers",
    "torque_limit_nm",
    "measurement",
    "trajectory",
    "controller_model",
    "noise",
    "disturbance",
    "workspace",
    "gains",
    "ankle",
    "lpm",
    "safety",
];

const GAIN_TABLES: [&str; 5] = ["stbc", "stbc-integral", "ctc", "smc", "smc-tde"];

/// Whether a problem's field is one of the schema's: its top-level name is, and under
/// `gains` so is its table.
fn names_a_field(field: &str) -> bool {
    let head = field.split([':', ' ', '[']).next().unwrap_or_default();
    let mut parts = head.split('.');
    let top = parts.next().unwrap_or_default();
    TOP_LEVEL.contains(&top)
        && (top != "gains" || parts.next().is_none_or(|t| GAIN_TABLES.contains(&t)))
}

fn judge(text: &str) -> Result<Verdict, String> {
    let base = common::root().join("scenarios");
    match scenario::parse(text, "mutated.toml", &base) {
        Ok(s) => {
            if s.ticks() as f64 > scenario::MAX_TICKS || !scenario::valid_name(&s.name) {
                return Err(format!(
                    "accepted beyond the limits: {} ticks, name {:?}",
                    s.ticks(),
                    s.name
                ));
            }
            // Runnable: five ticks of its first controller (fewer if it has fewer: its
            // reference was checked over its own duration), which either complete or end
            // as unstable (never a panic).
            let short = s
                .variant(|f| {
                    f.duration_s = f.duration_s.min(5.0 / f.control_rate_hz);
                    f.disturbance = Default::default();
                })
                .map_err(|e| format!("accepted, but not a five-tick variant: {e}"))?;
            let k = *short
                .controllers
                .first()
                .ok_or("accepted with no controller")?;
            let r = run::run(Job::new(&short, k))
                .map_err(|e| format!("accepted, not runnable: {e}"))?;
            if let Some(m) = r.metrics.filter(|m| !m.max_err_deg.is_finite()) {
                return Err(format!("a non-finite figure: {m:?}"));
            }
            Ok(Verdict::Accepted)
        }
        Err(ScenarioError::Parse { message, .. }) => {
            if message.contains(" at line ") && message.contains(", column ")
                || message.contains('`')
            {
                Ok(Verdict::Parse)
            } else {
                Err(format!("a parse error without a place: {message}"))
            }
        }
        Err(ScenarioError::Invalid { problems, .. }) => {
            match problems
                .iter()
                .find(|p| !names_a_field(&p.field) || p.reason.is_empty())
            {
                Some(p) => Err(format!("a problem that names no field of the schema: {p}")),
                None => Ok(Verdict::Invalid),
            }
        }
        Err(ScenarioError::Model { .. }) => Ok(Verdict::Invalid),
        Err(e) => Err(format!("an unexpected error: {e}")),
    }
}

#[test]
fn mutated_scenario_files_are_accepted_or_refused_naming_a_field_and_never_panic() {
    let mut paths: Vec<_> = std::fs::read_dir(common::root().join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
    let bases: Vec<(&str, String)> = names
        .iter()
        .zip(&paths)
        .map(|(n, p)| (n.as_str(), std::fs::read_to_string(p).unwrap()))
        .collect();
    toml_mutation::check_loader("scenario files", &bases, 10_000, judge);
}
