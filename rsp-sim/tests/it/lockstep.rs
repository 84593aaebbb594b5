//! `Lockstep` against each run alone: runs stepped together on one `Plant` compute, bit for
//! bit, the outcomes, samples and metrics each computes alone as a `Simulation` (the module's
//! documented independence of runs), in any order of the runs, with a run that ends early
//! among them; the plant is asked once per RK4 stage with exactly the runs still integrating
//! (the pattern derived from the runs' settings); a plant holding one model per run is
//! routed by `Query::run`; an empty lockstep and runs without ticks end at once.

use std::f64::consts::FRAC_PI_2;

use rsp_runtime::control::test_model::Toy;
use rsp_runtime::control::{Controller, Ctc, PdGains, Stbc, StbcGains};
use rsp_runtime::resistance::{Compensated, Lpm, MomentumObserver};
use rsp_runtime::{Model, ModelError, Terms, Vec3};
use rsp_sim::{
    Ankle, Answers, Bundles, Disturbance, Instability, Lockstep, MeasurementModel, Metrics,
    MetricsAccumulator, Noise, Outcome, Plant, Pulse, Run, Settings, Shared, Simulation, Sine,
    Sinusoid, Stage, Trajectory,
};

use crate::support::{Constant, Linear, bits, settings};

/// One run, everything but its controller's state.
struct Spec {
    controller: fn() -> Box<dyn Controller>,
    trajectory: Trajectory,
    disturbance: Disturbance,
    /// Noise amplitudes on `x` and `xdot`, and the seed.
    noise: (Vec3, Vec3, u64),
    settings: Settings,
    ankle: Option<Ankle>,
}

/// What a run produced.
#[derive(Debug, PartialEq)]
struct Record {
    outcome: Outcome,
    samples: Vec<Vec<u64>>,
    metrics: Option<Metrics>,
}

fn stbc_gains() -> StbcGains {
    StbcGains {
        pd: PdGains::uniform(220.0, 220.0),
        ga: Vec3::repeat(300.0),
        b: Vec3::repeat(20.0),
        upsilon: Vec3::repeat(40.0),
        epsilon: 0.2,
        period: 1e-3,
    }
}

fn ctc() -> Box<dyn Controller> {
    Box::new(Ctc::new(PdGains::uniform(225.0, 225.0)))
}

fn soft_ctc() -> Box<dyn Controller> {
    Box::new(Ctc::new(PdGains {
        kp: Vec3::new(100.0, 150.0, 80.0),
        kd: Vec3::new(20.0, 25.0, 18.0),
    }))
}

fn stbc() -> Box<dyn Controller> {
    Box::new(Stbc::new(stbc_gains()))
}

fn stbc_rlpm() -> Box<dyn Controller> {
    let lpm = Lpm {
        f_r0: 0.05,
        k_df: 0.5,
        k_pf: 2.0,
    };
    Box::new(Compensated::rlpm(
        Stbc::new(stbc_gains()),
        lpm,
        MomentumObserver::new(Vec3::repeat(50.0), 1e-3),
        "stbc+rlpm",
    ))
}

/// Pushes phi out of a narrow box.
fn push() -> Box<dyn Controller> {
    Box::new(Constant(Vec3::new(0.5, 0.0, 0.0)))
}

fn term(amplitude: f64, frequency: f64, phase: f64) -> Sinusoid {
    Sinusoid {
        amplitude,
        frequency,
        phase,
    }
}

fn still() -> Trajectory {
    Trajectory {
        ramp: 0.0,
        axes: Default::default(),
    }
}

/// Six runs that differ in controller, trajectory, disturbance, noise, period, sub-steps,
/// duration, torque limit, measurement model and ankle; the last leaves its box early.
fn specs() -> Vec<Spec> {
    let base = settings(0.2, 4);
    vec![
        Spec {
            controller: ctc,
            trajectory: Trajectory {
                ramp: 0.05,
                axes: [vec![], vec![term(0.2, 2.0, 0.0)], vec![]],
            },
            disturbance: Disturbance::default(),
            noise: (Vec3::repeat(1e-5), Vec3::repeat(1e-4), 1),
            settings: base,
            ankle: None,
        },
        Spec {
            controller: stbc,
            trajectory: Trajectory {
                ramp: 0.04,
                axes: [
                    vec![term(0.1, 3.0, 0.0)],
                    vec![term(0.15, 3.0, FRAC_PI_2)],
                    vec![term(0.02, 7.0, 0.3), term(-0.01, 11.0, 1.0)],
                ],
            },
            disturbance: Disturbance {
                pulses: vec![Pulse {
                    joint: 1,
                    start: 0.03,
                    end: 0.06,
                    torque: 0.2,
                }],
                sines: vec![Sine {
                    amplitude: 0.05,
                    frequency: 30.0,
                    phases: Vec3::new(0.0, 2.0, 4.0),
                    start: 0.01,
                    end: 0.1,
                }],
            },
            noise: (Vec3::new(2e-5, 1e-5, 0.0), Vec3::repeat(2e-4), 2),
            settings: Settings {
                duration: 0.15,
                substeps: 2,
                torque_limit: Some(Vec3::repeat(0.3)),
                measurement: MeasurementModel::PoseOnly,
                ..base
            },
            ankle: None,
        },
        Spec {
            controller: stbc_rlpm,
            trajectory: Trajectory {
                ramp: 0.05,
                axes: [vec![], vec![term(0.1, 2.0, 0.0)], vec![]],
            },
            disturbance: Disturbance::default(),
            noise: (Vec3::repeat(1e-5), Vec3::repeat(1e-4), 3),
            settings: Settings {
                duration: 0.12,
                ..base
            },
            ankle: Some(Ankle {
                f_r0: 0.05,
                k_df: 0.01,
                k_pf: 0.04,
                blend_deg: 2.0,
                damping: 0.001,
                hysteresis_a: 0.01,
                hysteresis_beta: 0.125,
                hysteresis_gamma: 0.125,
            }),
        },
        Spec {
            controller: soft_ctc,
            trajectory: Trajectory {
                ramp: 0.02,
                axes: [
                    vec![term(-0.05, 4.0, 0.5)],
                    vec![],
                    vec![term(0.08, 1.0, 0.0)],
                ],
            },
            disturbance: Disturbance::default(),
            noise: (Vec3::zeros(), Vec3::zeros(), 0),
            settings: Settings {
                period: 2e-3,
                substeps: 3,
                duration: 0.1,
                ..base
            },
            ankle: None,
        },
        Spec {
            controller: ctc,
            trajectory: still(),
            disturbance: Disturbance::default(),
            noise: (Vec3::repeat(1e-5), Vec3::repeat(1e-4), 1),
            settings: Settings {
                duration: 0.25,
                substeps: 1,
                ..base
            },
            ankle: None,
        },
        Spec {
            controller: push,
            trajectory: still(),
            disturbance: Disturbance::default(),
            noise: (Vec3::zeros(), Vec3::zeros(), 0),
            settings: Settings {
                workspace: Vec3::repeat(0.02),
                ..base
            },
            ankle: None,
        },
    ]
}

fn run<'a>(
    spec: &'a Spec,
    controller: &'a mut (dyn Controller + 'static),
) -> Run<'a, Toy, dyn Controller> {
    let (ax, av, seed) = spec.noise;
    Run::new(
        &Toy,
        controller,
        (&spec.trajectory, &spec.disturbance),
        Noise::new(ax, av, seed),
        spec.settings,
        spec.ankle,
    )
}

/// The runs of `specs`, in order, on `controllers` (one per spec).
fn runs<'a>(
    specs: &'a [Spec],
    controllers: &'a mut [Box<dyn Controller>],
) -> Vec<Run<'a, Toy, dyn Controller>> {
    specs
        .iter()
        .zip(controllers.iter_mut())
        .map(|(s, c)| run(s, c.as_mut()))
        .collect()
}

/// `spec` alone, as a `Simulation` on `plant`.
fn alone(plant: &impl Model, spec: &Spec) -> Record {
    let mut controller = (spec.controller)();
    let mut samples = Vec::new();
    let mut metrics = MetricsAccumulator::default();
    let outcome = Simulation::new(plant, run(spec, controller.as_mut())).run(|s| {
        samples.push(bits(s));
        metrics.add(s);
    });
    Record {
        outcome,
        samples,
        metrics: metrics.metrics(),
    }
}

/// The runs `order` of `specs` in one lockstep on `plant` (run `k` of the lockstep is
/// `specs[order[k]]`); the records in the lockstep's order.
fn together<P: Plant>(plant: P, specs: &[Spec], order: &[usize]) -> Vec<Record> {
    let mut controllers: Vec<Box<dyn Controller>> =
        order.iter().map(|&i| (specs[i].controller)()).collect();
    let runs = order
        .iter()
        .zip(controllers.iter_mut())
        .map(|(&i, c)| run(&specs[i], c.as_mut()))
        .collect();
    let mut samples = vec![Vec::new(); order.len()];
    let mut metrics = vec![MetricsAccumulator::default(); order.len()];
    let outcomes = Lockstep::new(plant, runs).run(|i, s| {
        samples[i].push(bits(s));
        metrics[i].add(s);
    });
    assert_eq!(outcomes.len(), order.len());
    outcomes
        .into_iter()
        .zip(samples)
        .zip(metrics)
        .map(|((outcome, samples), metrics)| Record {
            outcome,
            samples,
            metrics: metrics.metrics(),
        })
        .collect()
}

/// How many ticks run `i` is stepped: all of them if it completed, up to and including the
/// tick it failed on otherwise.
fn stepped(outcome: &Outcome, settings: &Settings) -> usize {
    match outcome {
        Outcome::Completed => settings.ticks(),
        Outcome::Unstable { tick, .. } => tick + 1,
    }
}

#[test]
fn runs_in_lockstep_are_bit_for_bit_each_run_alone_in_any_order() {
    let specs = specs();
    let alone: Vec<Record> = specs.iter().map(|s| alone(&Toy, s)).collect();
    // The runs are what they were made to be: five complete (200, 150, 120, 50, 250 ticks),
    // the pushed one leaves its ±0.02 rad box on phi well before its 200 ticks.
    let ticks: Vec<usize> = alone.iter().map(|r| r.samples.len()).collect();
    assert_eq!(&ticks[..5], &[200, 150, 120, 50, 250]);
    for r in &alone[..5] {
        assert_eq!(r.outcome, Outcome::Completed);
    }
    let Outcome::Unstable {
        tick,
        reason: Instability::LeftWorkspace { axis: 0, .. },
        ..
    } = alone[5].outcome
    else {
        panic!(
            "the pushed run did not leave on phi: {:?}",
            alone[5].outcome
        );
    };
    assert!(tick > 10 && tick < 100 && ticks[5] == tick, "{tick}");
    // The RLPM run records its estimates, the others none.
    assert!(alone[2].samples.iter().all(|s| s.last() == Some(&1)));
    assert!(alone[0].samples.iter().all(|s| s.last() == Some(&0)));
    let orders: [&[usize]; 5] = [
        &[0, 1, 2, 3, 4, 5],
        &[5, 4, 3, 2, 1, 0],
        &[2, 5, 0, 4, 1, 3],
        &[3, 1, 4, 0, 5, 2],
        &[4, 2],
    ];
    for order in orders {
        let records = together(Shared(&Toy), &specs, order);
        for (k, (&i, record)) in order.iter().zip(&records).enumerate() {
            assert_eq!(*record, alone[i], "spec {i} as run {k} of {order:?}");
        }
    }
}

/// Records the run indices of each call, and answers on the toy model.
struct Recording {
    calls: Vec<Vec<usize>>,
}

impl Plant for Recording {
    fn forward_dynamics(&mut self, stage: &Stage, answers: &mut Answers) {
        self.calls.push(stage.asked_lanes().collect());
        Shared(&Toy).forward_dynamics(stage, answers);
    }
}

#[test]
fn the_plant_is_asked_once_per_stage_for_exactly_the_runs_still_integrating() {
    // Runs with 4, 2, 4, 3, 1 and 4 sub-steps, lasting 200, 150, 120, 50 (at 2 ms), 250
    // ticks and, for the pushed one, until it leaves its box. Tick k of the lockstep makes
    // 4 · (the largest sub-step count among the runs stepped at k) calls; call j of it asks
    // every run stepped at k whose 4 · substeps exceed j, in index order.
    let specs = specs();
    let outcomes: Vec<Outcome> = specs.iter().map(|s| alone(&Toy, s).outcome).collect();
    let lengths: Vec<usize> = outcomes
        .iter()
        .zip(&specs)
        .map(|(o, s)| stepped(o, &s.settings))
        .collect();
    let mut expected = Vec::new();
    for k in 0..lengths.iter().copied().max().unwrap_or(0) {
        let live: Vec<usize> = (0..specs.len()).filter(|&i| k < lengths[i]).collect();
        let stages = live
            .iter()
            .map(|&i| 4 * specs[i].settings.substeps)
            .max()
            .unwrap_or(0);
        for j in 0..stages {
            let call: Vec<usize> = live
                .iter()
                .copied()
                .filter(|&i| j < 4 * specs[i].settings.substeps)
                .collect();
            expected.push(call);
        }
    }
    let mut plant = Recording { calls: Vec::new() };
    let records = together(&mut plant, &specs, &[0, 1, 2, 3, 4, 5]);
    assert_eq!(plant.calls.len(), expected.len());
    assert_eq!(plant.calls, expected);
    // 250 ticks (the longest run) of 16 calls while a 4-sub-step run lasts (200 ticks),
    // then 50 of 4 for the 1-sub-step run alone: 3400 calls.
    assert_eq!(expected.len(), 200 * 16 + 50 * 4);
    for (r, o) in records.iter().zip(&outcomes) {
        assert_eq!(r.outcome, *o);
    }

    // A tick at a time: `step` reports every run stepped at tick k, in index order, with its
    // sample, or its instability on the tick it fails (the pushed run's last); it returns how
    // many runs have a tick k + 1; past the longest run, it steps nothing.
    let mut controllers: Vec<Box<dyn Controller>> =
        specs.iter().map(|s| (s.controller)()).collect();
    let runs = runs(&specs, &mut controllers);
    let mut lockstep = Lockstep::new(Shared(&Toy), runs);
    let longest = lengths.iter().copied().max().unwrap_or(0);
    for k in 0..longest + 2 {
        let mut heard = Vec::new();
        let going = lockstep.step(|i, result| heard.push((i, result.is_ok())));
        let want: Vec<(usize, bool)> = (0..specs.len())
            .filter(|&i| k < lengths[i])
            .map(|i| (i, i != 5 || k + 1 < lengths[5]))
            .collect();
        assert_eq!(heard, want, "tick {k}");
        assert_eq!(
            going,
            lengths.iter().filter(|&&n| k + 1 < n).count(),
            "tick {k}"
        );
    }
}

/// One model per run: run `i`'s plant is `models[i]`.
struct PerRun<'a>(Vec<&'a dyn Model>);

impl Plant for PerRun<'_> {
    fn forward_dynamics(&mut self, stage: &Stage, answers: &mut Answers) {
        for lane in stage.asked_lanes() {
            let q = stage.query(lane);
            answers.set(
                lane,
                match self.0.get(lane) {
                    Some(m) => m.forward_dynamics(&q.x, &q.xdot, &q.tau, &q.moment),
                    None => Err(ModelError::NonFiniteOutput { output: "run" }),
                },
            );
        }
    }
}

#[test]
fn a_plant_with_one_model_per_run_answers_each_run_on_its_own_model() {
    // The controllers all run on the toy model; the plants are the toy model, a stiff
    // mass-spring-damper and a free mass: each run in the lockstep is that run alone on its
    // own plant, bit for bit, and not what it is on the toy plant.
    let specs: Vec<Spec> = specs().into_iter().take(3).collect();
    let spring = Linear {
        mass: 0.03,
        damping: 0.02,
        stiffness: 2.0,
    };
    let free = Linear::free(0.02);
    let records = together(PerRun(vec![&Toy, &spring, &free]), &specs, &[0, 1, 2]);
    assert_eq!(records[0], alone(&Toy, &specs[0]));
    assert_eq!(records[1], alone(&spring, &specs[1]));
    assert_eq!(records[2], alone(&free, &specs[2]));
    assert_ne!(records[1], alone(&Toy, &specs[1]));
    assert_ne!(records[2], alone(&Toy, &specs[2]));
}

#[test]
fn an_empty_lockstep_and_runs_without_ticks_end_at_once() {
    let mut plant = Recording { calls: Vec::new() };
    let empty: Lockstep<'_, _, Toy, dyn Controller> = Lockstep::new(&mut plant, Vec::new());
    assert_eq!(empty.run(|_, _| panic!("a sample from no run")), Vec::new());
    let mut empty: Lockstep<'_, _, Toy, dyn Controller> = Lockstep::new(&mut plant, Vec::new());
    assert_eq!(empty.step(|i, _| panic!("run {i} of none stepped")), 0);
    drop(empty);
    assert!(plant.calls.is_empty());
    // A run of zero duration (and one shorter than half a period, 0 ticks) beside a real
    // one: they complete with no samples, the other is itself alone.
    let mut list = specs();
    list.truncate(2);
    for (spec, duration) in list.iter_mut().zip([0.0, 0.4e-3]) {
        spec.settings.duration = duration;
        assert_eq!(spec.settings.ticks(), 0);
    }
    list.push(specs().swap_remove(3));
    let records = together(&mut plant, &list, &[0, 1, 2]);
    for r in &records[..2] {
        assert_eq!(r.outcome, Outcome::Completed);
        assert!(r.samples.is_empty() && r.metrics.is_none());
    }
    assert_eq!(records[2], alone(&Toy, &list[2]));
    // Only the real run (3 sub-steps, 50 ticks) was ever asked about: 50 · 12 calls of one.
    assert_eq!(plant.calls.len(), 50 * 12);
    assert!(plant.calls.iter().all(|c| c == &[2]));
}

/// The toy model's bundles for every run but run 1 (which evaluates its own model),
/// recording the runs asked at each evaluation.
#[derive(Default)]
struct ToyBundles {
    pending: Vec<(usize, Vec3, Vec3)>,
    calls: Vec<Vec<usize>>,
}

impl Bundles for &mut ToyBundles {
    fn holds(&self, lane: usize) -> bool {
        lane != 1
    }

    fn ask(&mut self, lane: usize, x: &Vec3, xdot: &Vec3) {
        self.pending.push((lane, *x, *xdot));
    }

    fn evaluate(&mut self, answers: &mut [Result<Terms, ModelError>]) {
        self.calls
            .push(self.pending.iter().map(|(lane, ..)| *lane).collect());
        for (lane, x, xdot) in self.pending.drain(..) {
            answers[lane] = Toy.terms(&x, &xdot);
        }
    }
}

#[test]
fn bundles_evaluated_together_are_each_runs_own_model() {
    // The six runs with the bundles of all but run 1 evaluated together: each is itself
    // alone, and every tick asked the bundles of exactly the runs still going but run 1.
    let specs = specs();
    let alone: Vec<Record> = specs.iter().map(|s| alone(&Toy, s)).collect();
    let mut controllers: Vec<Box<dyn Controller>> =
        specs.iter().map(|s| (s.controller)()).collect();
    let runs = runs(&specs, &mut controllers);
    let mut bundles = ToyBundles::default();
    let mut samples = vec![Vec::new(); specs.len()];
    let outcomes = Lockstep::new(Shared(&Toy), runs)
        .with_bundles(&mut bundles)
        .run(|i, s| samples[i].push(bits(s)));
    for (i, (outcome, samples)) in outcomes.iter().zip(&samples).enumerate() {
        assert_eq!(*outcome, alone[i].outcome, "run {i}");
        assert_eq!(*samples, alone[i].samples, "run {i}");
    }
    let lengths: Vec<usize> = alone
        .iter()
        .zip(&specs)
        .map(|(r, s)| stepped(&r.outcome, &s.settings))
        .collect();
    let longest = lengths.iter().copied().max().unwrap_or(0);
    let expected: Vec<Vec<usize>> = (0..longest)
        .map(|k| {
            (0..specs.len())
                .filter(|&i| i != 1 && k < lengths[i])
                .collect()
        })
        .filter(|call: &Vec<usize>| !call.is_empty())
        .collect();
    assert_eq!(bundles.calls, expected);
}
