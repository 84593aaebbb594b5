//! Runs in lockstep on the batch plant: a run's numbers are the same alone as beside other
//! runs (whatever they are, however long they last, wherever they fail), the fused widths
//! compute the same bits, and a lane never depends on its neighbours. (The batch plant
//! against the scalar graph: `rsp-experiment/tests/it/simulation.rs`.)

use rsp_test_support as common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rsp_experiment::batch_plant::BatchPlant;
use rsp_experiment::run::{self, Job, RunError, RunResult};
use rsp_experiment::scenario::schema::PulseSpec;
use rsp_experiment::scenario::{self, ControllerKind, Scenario};
use rsp_runtime::batch::Width;
use rsp_runtime::{Acceleration, ModelError, Vec3};
use rsp_sim::{Answers, Outcome, Plant, Query, Stage};

fn load(name: &str) -> Scenario {
    scenario::load(common::root().join(format!("scenarios/{name}.toml"))).unwrap()
}

/// `name` cut to `duration` [s], its controllers' model's inertia scaled by `scale`, with
/// a pulse of `kick` N·m on joint 1 from 0.1 s to the end (which pushes the platform out
/// of the workspace box if large).
fn variant(name: &str, duration: f64, scale: f64, kick: f64) -> Scenario {
    load(name)
        .variant(|f| {
            f.duration_s = duration;
            f.controller_model.inertia_scale = scale;
            if kick != 0.0 {
                f.disturbance.pulses.push(PulseSpec {
                    joint: 1,
                    start_s: 0.1,
                    end_s: duration,
                    torque_nm: kick,
                });
            }
        })
        .unwrap()
}

/// The `runs` made together, figures only.
fn figures_together(runs: &[(&Scenario, ControllerKind)]) -> Vec<Result<RunResult, RunError>> {
    let jobs = runs.iter().map(|&(s, kind)| {
        let job = Job::new(s, kind).figures_only();
        (job, run::unobserved())
    });
    run::run_together(jobs)
}

/// `kind`'s run of `s` made alone, figures only.
fn figures_alone(s: &Scenario, kind: ControllerKind) -> RunResult {
    run::run(Job::new(s, kind).figures_only()).unwrap()
}

#[test]
fn a_run_computes_the_same_numbers_alone_and_in_a_group() {
    // Eleven runs: two vectors of eight lanes and a partial one at AVX-512; different
    // scenarios (the ankle and the LPM in some), controllers, models, durations, and runs
    // that end early (pushed out of the workspace box by a large disturbance).
    let scenarios = [
        variant("table4-upper", 0.4, 1.3, 0.0),
        variant("table4-upper", 0.25, 0.7, 0.0),
        variant("table5-case3", 0.3, 1.0, 0.0),
        variant("table4-upper", 0.4, 1.0, 200.0),
    ];
    let [upper, lower, ankle, narrow] = &scenarios;
    let runs = [
        (upper, ControllerKind::Stbc),
        (upper, ControllerKind::Ctc),
        (lower, ControllerKind::Smc),
        (ankle, ControllerKind::StbcRlpm),
        (upper, ControllerKind::StbcElementwise),
        (narrow, ControllerKind::Stbc),
        (lower, ControllerKind::SmcTde),
        (ankle, ControllerKind::CtcRlpm),
        (upper, ControllerKind::StbcIntegral),
        (narrow, ControllerKind::Ctc),
        (ankle, ControllerKind::StbcLpm),
    ];
    let together = figures_together(&runs);
    assert_eq!(together.len(), runs.len());
    let mut ended_early = 0;
    for ((s, kind), group) in runs.iter().zip(together) {
        let (group, alone) = (group.unwrap(), figures_alone(s, *kind));
        let what = format!("{} {}", s.name, kind.name());
        assert_eq!(group.outcome, alone.outcome, "{what}");
        assert_eq!(group.metrics, alone.metrics, "{what}");
        assert_eq!(group.observer, alone.observer, "{what}");
        assert!(alone.metrics.is_some(), "{what}");
        if let Outcome::Unstable { tick, .. } = alone.outcome {
            assert!(tick > 0 && tick < s.ticks(), "{what}: {tick}");
            ended_early += 1;
        }
    }
    assert_eq!(ended_early, 2, "the runs that end early");
}

#[test]
fn a_run_that_cannot_start_leaves_the_others_to_run() {
    // The compensated controllers need an [lpm] table: refused, and the rest runs.
    let s = variant("table4-upper", 0.05, 1.0, 0.0);
    let results = figures_together(&[
        (&s, ControllerKind::Stbc),
        (&s, ControllerKind::StbcLpm),
        (&s, ControllerKind::Ctc),
    ]);
    assert!(matches!(results[1], Err(RunError::MissingLpm { .. })));
    for (i, kind) in [(0, ControllerKind::Stbc), (2, ControllerKind::Ctc)] {
        let (got, alone) = (results[i].as_ref().unwrap(), figures_alone(&s, kind));
        assert_eq!(got.metrics, alone.metrics);
    }
    assert!(figures_together(&[]).is_empty());
}

/// `n` stage queries at seeded states in the workspace, rates up to 2 rad/s, torques and
/// moments of the runs' size.
fn queries(seed: u64, n: usize) -> Vec<Query> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let half: [f64; 3] = rsp_model::workspace_box::half_widths().into();
    let mut v = |scale: [f64; 3]| Vec3::from(scale.map(|s| s * rng.random_range(-1.0..=1.0)));
    (0..n)
        .map(|run| Query {
            run,
            x: v(half),
            xdot: v([2.0; 3]),
            tau: v([3.0; 3]),
            moment: v([0.0, 1.0, 0.0]),
        })
        .collect()
}

/// The plant's answers to `q` (of its eight runs), in `q`'s order.
fn answers(plant: &mut BatchPlant, q: &[Query]) -> Vec<Result<Acceleration, ModelError>> {
    let mut stage = Stage::new(8);
    for query in q {
        stage.ask(query);
    }
    let mut a = Answers::new(8);
    plant.forward_dynamics(&stage, &mut a);
    q.iter().filter_map(|query| a.get(query.run)).collect()
}

#[test]
fn the_fused_widths_compute_the_same_bits_and_so_do_the_unfused() {
    // Eight runs with their own (perturbed) plants, 500 stages each.
    let plants: Vec<_> = (0..8)
        .map(|k| common::perturbed(0.7 + 0.08 * f64::from(k), 0.9 + 0.025 * f64::from(k)))
        .collect();
    let models: Vec<_> = plants.iter().collect();
    let at = |w| BatchPlant::at(&models, w);
    let mut widest = BatchPlant::at(&models, Width::widest()).unwrap();
    let mut worst = 0.0f64;
    for seed in 0..500 {
        let q = queries(seed, 8);
        let want = answers(&mut widest, &q);
        for w in Width::ALL {
            let Ok(mut plant) = at(w) else { continue };
            let got = answers(&mut plant, &q);
            for (g, e) in got.iter().zip(&want) {
                let (g, e) = (g.as_ref().unwrap(), e.as_ref().unwrap());
                // The fused widths compute the same bits, and so do the unfused ones.
                if w.fused() == widest.width().fused() {
                    assert_eq!(g, e, "{w} against {}", widest.width());
                }
                worst = worst.max((g.xddot - e.xddot).amax() / e.xddot.amax());
            }
        }
    }
    eprintln!("the widths' xddot differ by at most {worst:.1e} relative");
    // Measured: 2.4e-15 (the unfused widths against the fused).
    assert!(worst < 2e-14, "{worst:e}");
}

#[test]
fn a_lane_does_not_depend_on_its_neighbours() {
    // Beside lanes beyond the polynomials' interval, at a NaN, or refused by the pose
    // checks, a lane's answer is what it is with every lane asked the same.
    let s = load("table4-upper");
    let models = vec![&s.plant; 8];
    let mut plant = BatchPlant::new(&models);
    let mut q = queries(3, 8);
    q[1].x = Vec3::new(0.9, -0.2, 0.1);
    q[3].xdot.x = f64::NAN;
    q[5].x = Vec3::new(0.0, 1.6, 0.0);
    q[6].x = Vec3::zeros();
    q[6].xdot = Vec3::zeros();
    let mixed = answers(&mut plant, &q);
    assert!(matches!(
        mixed[3],
        Err(ModelError::NonFiniteInput { input: "xdot", .. })
    ));
    assert!(mixed[5].is_err());
    for (lane, got) in mixed.iter().enumerate() {
        let alone: Vec<_> = (0..8).map(|run| Query { run, ..q[lane] }).collect();
        let want = &answers(&mut plant, &alone)[lane];
        assert_eq!(got, want, "lane {lane}");
    }
    // Fewer queries than runs: the runs not asked take no part.
    let some = answers(&mut plant, &q[..2]);
    assert_eq!(some[..], mixed[..2]);
}

#[test]
fn traced_runs_in_both_precisions_are_their_runs_alone() {
    // What `rspm simulate` and `rspm reproduce` step together: traced runs, the
    // controllers' models in f64 and in f32, every sample to its own observer.
    use run::Precision;
    let (upper, ankle) = (
        variant("table4-upper", 0.3, 1.3, 0.0),
        variant("table5-case3", 0.2, 1.0, 0.0),
    );
    let jobs = [
        (&upper, ControllerKind::Stbc, Precision::F64),
        (&upper, ControllerKind::Stbc, Precision::F32),
        (&ankle, ControllerKind::StbcRlpm, Precision::F64),
        (&upper, ControllerKind::SmcTde, Precision::F32),
        (&ankle, ControllerKind::CtcRlpm, Precision::F32),
    ];
    let mut seen = vec![Vec::new(); jobs.len()];
    let observers = seen
        .iter_mut()
        .map(|v| -> run::Observer { Box::new(move |s: &rsp_sim::Sample| v.push(*s)) });
    let job = |&(s, kind, precision)| Job::new(s, kind).in_precision(precision);
    let together = run::run_together(jobs.iter().map(job).zip(observers));
    for ((at @ (s, kind, precision), group), samples) in jobs.iter().zip(together).zip(&seen) {
        let mut alone_samples = Vec::new();
        let alone = run::run_observed(job(at), |x| alone_samples.push(*x)).unwrap();
        let group = group.unwrap();
        let what = format!("{} {} {}", s.name, kind.name(), precision.name());
        assert_eq!(group.precision, *precision, "{what}");
        assert_eq!(group.outcome, alone.outcome, "{what}");
        assert_eq!(group.metrics, alone.metrics, "{what}");
        assert!(group.trace == alone.trace, "{what}");
        assert!(
            *samples == alone_samples && samples.len() == s.ticks(),
            "{what}"
        );
    }
}
