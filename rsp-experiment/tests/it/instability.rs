//! Which side ended a run, on shipped scenarios: a plant that leaves the workspace, and a
//! controller model that refuses a measurement while the plant is well inside its own.

use rsp_test_support as common;

use rsp_experiment::results;
use rsp_experiment::run::{self, Job, RunResult};
use rsp_experiment::scenario::{self, ControllerKind, Scenario};
use rsp_runtime::{Model, ModelError, Vec3};
use rsp_sim::{Instability, Outcome};

fn load(name: &str) -> Scenario {
    scenario::load(
        common::root()
            .join("scenarios")
            .join(format!("{name}.toml")),
    )
    .unwrap()
}

/// The tick, time and reason of a run that stopped early.
fn stopped(r: &RunResult) -> (usize, f64, Instability) {
    match r.outcome {
        Outcome::Unstable { tick, t, reason } => (tick, t, reason),
        Outcome::Completed => panic!("{} / {} completed", r.scenario, r.controller.name()),
    }
}

#[test]
fn a_torque_starved_plant_leaves_the_workspace_and_says_where() {
    // Actuators limited to 0.05 N·m cannot hold the platform against gravity (about
    // 0.56 N·m per joint at home): it falls until its pose leaves the box.
    let s = load("ideal-dfpf")
        .variant(|f| f.torque_limit_nm = Some(0.05))
        .unwrap();
    let r = run::run(Job::new(&s, ControllerKind::Ctc)).unwrap();
    let (tick, t, reason) = stopped(&r);
    let Instability::LeftWorkspace { axis, value, limit } = reason else {
        panic!("{reason:?}");
    };
    assert_eq!(limit, s.settings.workspace[axis]);
    assert!(value.abs() > limit, "{value} within ±{limit}");
    // The ticks before the one it left in were recorded, from rest.
    assert_eq!(t, tick as f64 * s.settings.period);
    assert_eq!(r.metrics.map(|m| m.ticks), Some(tick));
    assert!(tick > 0 && t < 2.0, "{t}");
    // The last recorded pose was inside the box; the run fell towards it.
    let last = r.trace.last().unwrap();
    assert!(
        last.x
            .iter()
            .zip(s.settings.workspace.iter())
            .all(|(x, w)| x.abs() <= *w)
    );
    let text = results::instability(&r.outcome).unwrap();
    let axis_name = ["phi", "theta", "psi"][axis];
    assert!(
        text.starts_with(&format!("left the workspace in {axis_name} (")),
        "{text}"
    );
    assert!(text.contains(&format!("{value:.4} rad")), "{text}");
}

#[test]
fn a_controller_model_with_a_tighter_reach_refuses_a_measurement_the_plant_accepts() {
    // The controller's model with its kinematics scaled by 1.27 still closes its loops at
    // home, but a limb of it nears the end of its reach (min |J_theta,ii| below the
    // model's threshold) where the true robot has room: the run must stop as the
    // controller model's refusal, not the plant's.
    let exact = load("ideal-dfpf");
    let s = exact
        .variant(|f| f.controller_model.kinematic_scale = 1.27)
        .unwrap();
    let kind = ControllerKind::Ctc;
    assert!(run::run(Job::new(&exact, kind)).unwrap().stable());
    let r = run::run(Job::new(&s, kind)).unwrap();
    let (tick, t, reason) = stopped(&r);
    let Instability::ControllerModel { error, x } = reason else {
        panic!("{reason:?}");
    };
    assert!(
        matches!(
            error,
            ModelError::Singular { .. } | ModelError::Unreachable { .. }
        ),
        "{error:?}"
    );
    assert_eq!(t, tick as f64 * s.settings.period);
    assert_eq!(r.metrics.map(|m| m.ticks), Some(tick));
    // The refused pose is inside the workspace box, and the plant's model (the true
    // robot) evaluates there; the controller's model (the runs' `LaneModel`) refuses it
    // again, alone.
    assert!(
        x.iter()
            .zip(s.settings.workspace.iter())
            .all(|(v, w)| v.abs() <= *w)
    );
    let plant = rsp_model::shipped::parametric(&s.plant);
    let controller = rsp_experiment::batch_terms::LaneModel::new(&s.controller_model);
    let still = Vec3::zeros();
    assert!(plant.terms(&x, &still).is_ok());
    assert_eq!(controller.terms(&x, &still), Err(error));
    let text = results::instability(&r.outcome).unwrap();
    assert!(text.starts_with("controller's model: "), "{text}");
}
