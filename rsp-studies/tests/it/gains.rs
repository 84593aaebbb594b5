//! The gain set is what its rules pick from the measurements (`docs/controllers.md`): the
//! STBC's and SMC's boundary layers are the thinnest of their grids that do not chatter in
//! the Table IV scenarios, and SMC + TDE's has no measurable effect there. The runs are
//! `rspm reproduce`'s own gain curves.

use rsp_experiment::run::{self, Job};
use rsp_studies::reproduce::plan::{self, Rule};

/// A regression check, not a truth: the rules are this project's, and so are the curves
/// they read; it pins the shipped gains to them.
#[test]
fn regression_the_boundary_layers_are_what_their_rules_pick() {
    let plan = plan::plan().unwrap();
    let curves: Vec<_> = plan
        .curves
        .iter()
        .filter(|c| matches!(c.rule, Rule::ThinnestWithoutChatter | Rule::NoEffect))
        .collect();
    let runs: Vec<_> = curves
        .iter()
        .flat_map(|c| {
            c.points.iter().flat_map(move |(_, suffix)| {
                plan::TABLE4
                    .iter()
                    .map(move |s| (format!("{s}.{suffix}"), c.controller))
            })
        })
        .map(|(name, controller)| {
            run::run(Job::new(plan.scenario(&name).unwrap(), controller)).unwrap()
        })
        .collect();
    for curve in curves {
        if curve.rule == Rule::NoEffect {
            let spread = curve.spread(&runs).unwrap();
            eprintln!(
                "{} of {}: spread {spread:.4}°",
                curve.gain,
                curve.controller.name()
            );
            assert!(spread <= plan::NO_EFFECT_DEG, "{}: {spread}", curve.gain);
            continue;
        }
        let pick = curve.pick(&runs);
        eprintln!(
            "{} of {}: the rule picks {pick:?}, the gain set uses {}",
            curve.gain,
            curve.controller.name(),
            curve.chosen
        );
        assert_eq!(pick, Some(curve.chosen), "{}", curve.gain);
    }
}
