//! Version-1 scenario files. Version 2 has a retyped schema and gives three names another
//! meaning (`stbc` is the paper's law, `smc-tde` the constant-`Mbar` TDE, and the
//! compensated STBCs wrap the paper's law). A version-1 file that uses none of them means
//! the same under version 2 and loads; one that does is refused with exactly what to
//! change, since loading it would silently run another controller.

use rsp_model::model_file::Problem;

/// What a version-1 file must change to load, read from its raw TOML (before the typed
/// schema, whose errors would not say it).
pub(super) fn v1_problems(doc: &toml::Table) -> Vec<Problem> {
    let mut problems = Vec::new();
    let names = doc
        .get("controllers")
        .and_then(toml::Value::as_array)
        .into_iter()
        .flatten()
        .enumerate();
    for (i, name) in names {
        let reason = match name.as_str() {
            Some("stbc") => {
                "in schema 1 `stbc` named this project's integral-action reconstruction; since \
                 schema 2 that is `stbc-integral` and `stbc` is the paper's law (docs/model.md §8): set \
                 `schema = 2` and write `stbc-integral` to keep the old controller, or `stbc` \
                 for the paper's"
            }
            Some("smc-tde") => {
                "in schema 1 `smc-tde` estimated with the controller's model Ĥ(x) and a fixed \
                 switching gain; schema 2's uses a constant Mbar and an adaptive gain (docs/model.md §8), \
                 and the old form is gone: set `schema = 2`"
            }
            Some(compensated @ ("stbc+lpm" | "stbc+rlpm")) => {
                problems.push(Problem {
                    field: format!("controllers[{i}]"),
                    reason: format!(
                        "in schema 1 `{compensated}` wrapped the integral-action STBC; schema 2's \
                         wraps the paper's law: set `schema = 2`"
                    ),
                });
                continue;
            }
            _ => continue,
        };
        problems.push(Problem {
            field: format!("controllers[{i}]"),
            reason: reason.into(),
        });
    }
    let gains = doc.get("gains").and_then(toml::Value::as_table);
    if gains.is_some_and(|g| g.contains_key("stbc")) {
        problems.push(Problem {
            field: "gains.stbc".into(),
            reason: "schema 1's [gains.stbc] tuned the integral-action STBC (its `epsilon` was a \
                     leakage): write it as [gains.stbc-integral] with `leakage` in place of \
                     `epsilon`, or keep [gains.stbc] for the paper's law (whose `epsilon` is the \
                     switch's boundary layer), and set `schema = 2`"
                .into(),
        });
    }
    if gains.is_some_and(|g| g.contains_key("smc-tde")) {
        problems.push(Problem {
            field: "gains.smc-tde".into(),
            reason: "schema 1's [gains.smc-tde] had a fixed switching gain `gamma`; schema 2's \
                     TDE takes `mbar_scale` and the adaptive `switching_rate`, \
                     `switching_vicinity`, `switching_floor` (docs/scenario-file.md): rewrite \
                     the table and set `schema = 2`"
                .into(),
        });
    }
    problems
}
