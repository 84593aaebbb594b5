//! The hot path allocates nothing: a counting global allocator watches model evaluation
//! (generated in f64 and f32, numeric), batches at every lane width, one RK4 plant
//! step, the controllers, the safety supervisor and the simulation's tick.

use rsp_test_support as common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use rsp_model::base_parameters::{BaseParameters, Sampling};
use rsp_model::regressor::{BaseRegressor, GeneratedRegressor};
use rsp_runtime::friction::JointFriction;
use rsp_runtime::integrate::rk4;
use rsp_runtime::regressor::DynamicsRegressor;
use rsp_runtime::{Model, ThroughTerms, Vec3};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made on this thread by `f`.
fn allocations(f: impl FnOnce()) -> u64 {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

/// Seeded states, made before counting.
fn states(n: usize) -> Vec<(Vec3, Vec3)> {
    let mut rng = common::rng(30);
    (0..n)
        .map(|_| {
            (
                common::random_pose(&mut rng),
                common::random_rate(&mut rng, 2.0),
            )
        })
        .collect()
}

fn bundle_calls(model: &impl Model, states: &[(Vec3, Vec3)], calls: usize) -> (u64, f64) {
    let mut checksum = 0.0;
    let count = allocations(|| {
        for (x, xdot) in states.iter().cycle().take(calls) {
            if let Ok(terms) = model.terms(x, xdot) {
                checksum += terms.h.m11;
            }
        }
    });
    (count, checksum)
}

#[test]
fn the_counter_sees_allocations() {
    assert_eq!(allocations(|| drop(std::hint::black_box(vec![1u8; 16]))), 1);
}

/// A state every model refuses.
fn far_states() -> Vec<(Vec3, Vec3)> {
    vec![(Vec3::new(1.0, 1.0, 1.0), Vec3::zeros())]
}

#[test]
fn the_hot_path_allocates_nothing() {
    let states = states(1000);
    let generated = rsp_model::shipped::ankle_3rcc::model();
    let (count, checksum) = bundle_calls(&generated, &states, 100_000);
    assert_eq!(count, 0, "generated bundle");
    assert!(checksum.is_finite() && checksum != 0.0);

    let parametric = rsp_model::shipped::parametric(common::default_model().params());
    assert_eq!(
        bundle_calls(&parametric, &states, 100_000).0,
        0,
        "parametric bundle"
    );

    let lane = rsp_experiment::batch_terms::LaneModel::new(common::default_model().params());
    assert_eq!(
        bundle_calls(&lane, &states, 100_000).0,
        0,
        "a run's controller model, one lane of the batch"
    );
    assert_eq!(bundle_calls(&lane, &far_states(), 1_000).0, 0, "its errors");

    let single = rsp_model::shipped::ankle_3rcc::model_f32();
    assert_eq!(
        bundle_calls(&single, &states, 100_000).0,
        0,
        "generated bundle in f32"
    );

    let numeric = common::default_model();
    assert_eq!(
        bundle_calls(&numeric, &states, 10_000).0,
        0,
        "numeric bundle"
    );

    // Errors allocate nothing either.
    let far = far_states();
    assert_eq!(
        bundle_calls(&generated, &far, 1_000).0,
        0,
        "generated errors"
    );
    assert_eq!(bundle_calls(&numeric, &far, 1_000).0, 0, "numeric errors");

    // One plant step: RK4 over forward dynamics, generated (baked and parametric) and the
    // reference formulation through the bundle.
    assert_eq!(plant_steps(&generated), 0, "RK4 plant step, generated");
    assert_eq!(plant_steps(&parametric), 0, "RK4 plant step, parametric");
    let friction = JointFriction {
        viscous: Vec3::new(0.02, 0.03, 0.025),
        coulomb: Vec3::new(0.05, 0.04, 0.06),
        coulomb_rate: 0.02,
    };
    assert_eq!(
        plant_steps(&ThroughTerms::new(&generated, friction)),
        0,
        "RK4 plant step, through the bundle, with friction"
    );
    let mut with_friction = common::default_model().params().clone();
    with_friction.friction = friction;
    assert_eq!(
        plant_steps(&rsp_model::shipped::parametric(&with_friction)),
        0,
        "RK4 plant step, parametric with friction"
    );

    // The dynamics regressor, its errors included.
    let regressor = GeneratedRegressor::new(&with_friction);
    let mut checksum = 0.0;
    let count = allocations(|| {
        for (x, xdot) in states.iter().chain(&far).cycle().take(10_000) {
            if let Ok(y) = regressor.regressor(x, xdot, xdot) {
                checksum += y.sum();
            }
        }
    });
    assert_eq!(count, 0, "generated regressor");
    assert!(checksum.is_finite() && checksum != 0.0);

    // The emitted base regressor, into the caller's buffer, its errors included.
    let base = BaseParameters::of(&regressor, &Sampling::default()).unwrap();
    let base_regressor = BaseRegressor::new(&with_friction, &base);
    assert!(base_regressor.is_emitted());
    let mut columns = vec![0.0; 3 * base.len()];
    let mut checksum = 0.0;
    let count = allocations(|| {
        for (x, xdot) in states.iter().chain(&far).cycle().take(10_000) {
            if base_regressor.evaluate(x, xdot, xdot, &mut columns).is_ok() {
                checksum += columns.iter().sum::<f64>();
            }
        }
    });
    assert_eq!(count, 0, "emitted base regressor");
    assert!(checksum.is_finite() && checksum != 0.0);
}

#[test]
fn batches_allocate_nothing_at_any_width() {
    use rsp_model::shipped::ankle_3rcc::TermsKernel;
    use rsp_runtime::batch::{self, Width};
    // 1,003 states: whole lane groups and a partial one at every width.
    let len = 1_003;
    let states = states(len);
    // The structure of arrays: column k holds the k-th of [x, xdot] of every state.
    let input: Vec<f64> = (0..6)
        .flat_map(|k| {
            states
                .iter()
                .map(move |(x, xdot)| if k < 3 { x[k] } else { xdot[k - 3] })
        })
        .collect();
    let mut output = vec![0.0; 51 * len];
    for width in Width::ALL.into_iter().filter(|w| w.available()) {
        let count = allocations(|| {
            batch::run_at::<TermsKernel, 6, 51>(width, len, &input, &mut output).unwrap();
        });
        assert_eq!(count, 0, "batch terms at {width}");
        assert!(output.iter().all(|v| v.is_finite()), "{width}");
    }
    let count = allocations(|| {
        batch::run_widest::<TermsKernel, 6, 51>(len, &input, &mut output).unwrap();
    });
    assert_eq!(count, 0, "batch terms at the widest width");
}

/// Allocations of 10,000 RK4 steps of `plant` under a torque and a platform moment.
fn plant_steps(plant: &impl Model) -> u64 {
    let tau = Vec3::new(0.1, -0.2, 0.3);
    let moment = Vec3::new(0.0, -1.5, 0.0);
    let mut y = nalgebra::SVector::<f64, 6>::zeros();
    allocations(|| {
        for _ in 0..10_000 {
            y = rk4(0.0, &y, 2.5e-4, |_, s| {
                let (x, xdot) = (
                    s.fixed_rows::<3>(0).into_owned(),
                    s.fixed_rows::<3>(3).into_owned(),
                );
                let xddot = plant.forward_dynamics(&x, &xdot, &tau, &moment)?.xddot;
                Ok::<_, rsp_runtime::ModelError>(nalgebra::SVector::<f64, 6>::from_iterator(
                    xdot.iter().chain(xddot.iter()).copied(),
                ))
            })
            .unwrap_or(y);
        }
    })
}

#[test]
fn controller_steps_and_a_simulation_tick_allocate_nothing() {
    use rsp_runtime::control::{
        Controller, Ctc, Measurement, Reference, Smc, SmcTde, Stbc, StbcIntegral,
    };
    use rsp_sim::{Lockstep, MeasurementModel, Noise, Run, Simulation};

    // The shipped gains, with TDE's Mbar from the scenario's controller model.
    let g = rsp_experiment::scenario::load(common::root().join("scenarios/table4-upper.toml"))
        .unwrap()
        .gains;
    let model = rsp_model::shipped::ankle_3rcc::model();
    let mut controllers: Vec<Box<dyn Controller>> = vec![
        Box::new(Stbc::new(g.stbc)),
        Box::new(Stbc::elementwise(g.stbc)),
        Box::new(StbcIntegral::new(g.stbc_integral)),
        Box::new(Ctc::new(g.ctc)),
        Box::new(Smc::new(g.smc)),
        Box::new(SmcTde::new(g.smc_tde)),
    ];
    let states = states(100);
    for c in &mut controllers {
        let count = allocations(|| {
            for (k, (x, xdot)) in states.iter().cycle().take(10_000).enumerate() {
                let m = Measurement {
                    t: k as f64 * 1e-3,
                    x: *x,
                    xdot: *xdot,
                };
                let r = Reference {
                    x: x * 0.99,
                    xdot: *xdot,
                    xddot: Vec3::zeros(),
                };
                // One tick: the model once, then the control law.
                if let Ok(terms) = model.terms(x, xdot) {
                    let _ = std::hint::black_box(c.step(&m, &r, &terms));
                }
            }
        });
        assert_eq!(count, 0, "{}", c.name());
    }
    let s =
        rsp_experiment::scenario::load(common::root().join("scenarios/table4-disturbance.toml"))
            .unwrap();
    let plant = rsp_model::shipped::parametric(&s.plant);
    let controller_model = rsp_model::shipped::parametric(&s.controller_model);
    let mut stbc = Stbc::new(g.stbc);
    let noise = Noise::new(Vec3::repeat(1e-5), Vec3::repeat(1e-5), 1);
    let mut sim = Simulation::new(
        &plant,
        Run::new(
            &controller_model,
            &mut stbc,
            (&s.trajectory, &s.disturbance),
            noise,
            s.settings,
            None,
        ),
    );
    let count = allocations(|| {
        for _ in 0..2_000 {
            sim.step().unwrap().unwrap();
        }
    });
    assert_eq!(count, 0, "simulation step");

    // Measuring the pose only (the rate by differencing), with SMC + TDE.
    let mut tde = SmcTde::new(g.smc_tde);
    let settings = rsp_sim::Settings {
        measurement: MeasurementModel::PoseOnly,
        ..s.settings
    };
    let noise = Noise::new(Vec3::repeat(1e-5), Vec3::repeat(1e-5), 1);
    let mut sim = Simulation::new(
        &plant,
        Run::new(
            &controller_model,
            &mut tde,
            (&s.trajectory, &s.disturbance),
            noise,
            settings,
            None,
        ),
    );
    let count = allocations(|| {
        for _ in 0..2_000 {
            sim.step().unwrap().unwrap();
        }
    });
    assert_eq!(count, 0, "simulation step, pose only, SMC + TDE");

    // With the ankle on the plant and the RLPM (LPM and momentum observer) in the loop.
    let s =
        rsp_experiment::scenario::load(common::root().join("scenarios/table5-case3.toml")).unwrap();
    let (lpm, gain) = s.lpm.unwrap();
    let observer = rsp_runtime::resistance::MomentumObserver::new(Vec3::repeat(gain), 1e-3);
    let mut rlpm =
        rsp_runtime::resistance::Compensated::rlpm(Stbc::new(g.stbc), lpm, observer, "stbc+rlpm");
    let plant = rsp_model::shipped::parametric(&s.plant);
    let noise = Noise::new(Vec3::repeat(1e-5), Vec3::repeat(1e-5), 1);
    let mut sim = Simulation::new(
        &plant,
        Run::new(
            &controller_model,
            &mut rlpm,
            (&s.trajectory, &s.disturbance),
            noise,
            s.settings,
            s.ankle,
        ),
    );
    let count = allocations(|| {
        for _ in 0..2_000 {
            sim.step().unwrap().unwrap();
        }
    });
    assert_eq!(count, 0, "simulation step with the ankle, LPM and observer");

    // Supervised, with the ankle: the supervisor's tick, its observer, a reference beyond
    // the range of motion (shaped), then a frozen sensor's protective stop and hold.
    let watched = s
        .variant(|f| {
            f.safety = Some(rsp_experiment::scenario::schema::SafetySpec {
                profile: "patients/example.toml".into(),
            })
        })
        .unwrap();
    let profile = watched.safety.unwrap();
    let mut supervisor = rsp_runtime::safety::Supervisor::new(
        profile,
        rsp_runtime::safety::Settings::at_period(watched.settings.period),
    );
    let mut stbc = Stbc::new(g.stbc);
    let noise = Noise::new(Vec3::repeat(1e-5), Vec3::repeat(1e-5), 1);
    let mut sim = Simulation::new(
        &plant,
        Run::new(
            &controller_model,
            &mut stbc,
            (&watched.trajectory, &watched.disturbance),
            noise,
            watched.settings,
            watched.ankle,
        )
        .supervised(supervisor.clone()),
    );
    let frozen = Measurement {
        t: 0.0,
        x: Vec3::new(0.0, 0.2, 0.0),
        xdot: Vec3::new(0.0, 0.5, 0.0),
    };
    let terms = model.terms(&frozen.x, &frozen.xdot).unwrap();
    let mut behind = Stbc::new(g.stbc);
    let mut ticked = supervisor.clone();
    let reference = rsp_runtime::control::Reference {
        x: frozen.x,
        xdot: Vec3::zeros(),
        xddot: Vec3::zeros(),
    };
    let count = allocations(|| {
        for _ in 0..2_000 {
            sim.step().unwrap().unwrap();
        }
        for k in 0..200 {
            let m = Measurement {
                t: k as f64 * 1e-3,
                ..frozen
            };
            let d = supervisor.step(&m, Ok(&terms), Ok(Vec3::new(0.0, 3.0, 0.0)));
            std::hint::black_box(d);
            // The same frozen reading through the controller and the model, which the
            // supervisor evaluates again at its prediction once it distrusts the reading.
            std::hint::black_box(ticked.tick(&model, &mut behind, &m, &reference));
        }
    });
    assert_eq!(count, 0, "supervised simulation step and supervisor ticks");
    assert!(!ticked.state().passes_controller());
    // Stopped on the frozen reading (then holding on the prediction).
    assert!(!supervisor.state().passes_controller());

    // Runs in lockstep on the batch plant (what a sweep steps), one ending early.
    let base =
        rsp_experiment::scenario::load(common::root().join("scenarios/table4-upper.toml")).unwrap();
    let short = base.variant(|f| f.duration_s = 0.5).unwrap();
    let scenarios = [&base, &s, &short, &base];
    // The runs as `rsp_experiment::run` makes them: each controller on its `LaneModel`,
    // the bundles of the group in one batch.
    let models: Vec<_> = scenarios
        .iter()
        .map(|s| rsp_experiment::batch_terms::LaneModel::new(&s.controller_model))
        .collect();
    let mut controllers = [
        Stbc::new(g.stbc),
        Stbc::new(g.stbc),
        Stbc::new(g.stbc),
        Stbc::new(g.stbc),
    ];
    let runs: Vec<_> = scenarios
        .iter()
        .zip(&models)
        .zip(&mut controllers)
        .map(|((s, m), c)| {
            let noise = Noise::new(Vec3::repeat(1e-5), Vec3::repeat(1e-5), 1);
            Run::new(
                m,
                c,
                (&s.trajectory, &s.disturbance),
                noise,
                s.settings,
                s.ankle,
            )
        })
        .collect();
    let plants: Vec<_> = scenarios.iter().map(|s| &s.plant).collect();
    let held: Vec<_> = scenarios
        .iter()
        .map(|s| Some(&s.controller_model))
        .collect();
    let mut group = Lockstep::new(rsp_experiment::batch_plant::BatchPlant::new(&plants), runs)
        .with_bundles(rsp_experiment::batch_terms::BatchTerms::new(&held));
    let mut samples = 0;
    let count = allocations(|| {
        for _ in 0..1_000 {
            group.step(|_, tick| samples += usize::from(tick.is_ok()));
        }
    });
    assert_eq!(
        count, 0,
        "lockstep step on the batch plant, with the bundles batched"
    );
    assert_eq!(samples, 3 * 1_000 + 500);
}
