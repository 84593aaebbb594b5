//! The ABI's rules, through its entry points: the answers are the Rust API's bit for bit,
//! bad input is a status with a message that names it (null, misaligned, NaN, degrees for
//! radians, an unreachable pose, an unknown controller, a bad file or gain), a panic
//! stays inside, and the per-tick calls allocate nothing.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::{CStr, CString};
use std::ptr::{null, null_mut};

use rsp_model::shipped;
use rsp_runtime::Model;
use rspm::control::*;
use rspm::model::*;
use rspm::safety::*;
use rspm::scenario::*;
use rspm::types::rows;
use rspm::*;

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

fn allocations(f: impl FnOnce()) -> u64 {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

fn path_of(relative: &str) -> CString {
    CString::new(
        rsp_test_support::root()
            .join(relative)
            .to_str()
            .expect("UTF-8 path"),
    )
    .expect("no NUL")
}

fn last_error() -> String {
    unsafe { CStr::from_ptr(rspm::error::rspm_last_error()) }
        .to_str()
        .expect("UTF-8")
        .to_owned()
}

/// The built-in model, a table4-upper scenario with its STBC, an observer and a supervisor
/// of the example profile.
struct Handles {
    model: *mut RspmModel,
    scenario: *mut RspmScenario,
    controller: *mut RspmController,
    observer: *mut RspmObserver,
    supervisor: *mut RspmSupervisor,
}

impl Handles {
    fn new() -> Self {
        let mut h = Self {
            model: null_mut(),
            scenario: null_mut(),
            controller: null_mut(),
            observer: null_mut(),
            supervisor: null_mut(),
        };
        unsafe {
            assert_eq!(rspm_model_builtin(&mut h.model), RspmStatus::Ok);
            let scenario = path_of("scenarios/table4-upper.toml");
            assert_eq!(
                rspm_scenario_load(scenario.as_ptr(), &mut h.scenario),
                RspmStatus::Ok,
                "{}",
                last_error()
            );
            assert_eq!(
                rspm_scenario_controller(h.scenario, c"stbc".as_ptr(), &mut h.controller),
                RspmStatus::Ok
            );
            assert_eq!(
                rspm_observer_new([25.0; 3].as_ptr(), 1e-3, &mut h.observer),
                RspmStatus::Ok
            );
            let profile = path_of("scenarios/patients/example.toml");
            assert_eq!(
                rspm_supervisor_load(profile.as_ptr(), 1e-3, &mut h.supervisor),
                RspmStatus::Ok,
                "{}",
                last_error()
            );
        }
        h
    }
}

impl Drop for Handles {
    fn drop(&mut self) {
        unsafe {
            rspm_supervisor_free(self.supervisor);
            rspm_observer_free(self.observer);
            rspm_controller_free(self.controller);
            rspm_scenario_free(self.scenario);
            rspm_model_free(self.model);
        }
    }
}

#[test]
fn the_models_answers_are_the_rust_apis_bit_for_bit() {
    let h = Handles::new();
    let rust = shipped::ankle_3rcc::model();
    let mut rng = rsp_test_support::rng(27);
    for _ in 0..200 {
        let x = rsp_test_support::random_pose(&mut rng);
        let xdot = rsp_test_support::random_rate(&mut rng, 2.0);
        let tau = rsp_test_support::random_rate(&mut rng, 3.0);
        let (mut terms, mut kin, mut dyns, mut acc) = Default::default();
        unsafe {
            let (xp, vp) = (x.as_ptr(), xdot.as_ptr());
            assert_eq!(
                rspm_model_terms(h.model, xp, vp, &mut terms),
                RspmStatus::Ok
            );
            assert_eq!(rspm_model_kinematics(h.model, xp, &mut kin), RspmStatus::Ok);
            assert_eq!(
                rspm_model_dynamics(h.model, xp, vp, &mut dyns),
                RspmStatus::Ok
            );
            assert_eq!(
                rspm_model_forward_dynamics(h.model, xp, vp, tau.as_ptr(), null(), &mut acc),
                RspmStatus::Ok
            );
        }
        let t = rust.terms(&x, &xdot).expect("a reachable pose");
        assert_eq!(terms, RspmTerms::from(&t));
        // Row-major: row i is limb i's.
        assert_eq!(
            terms.j_sigma[1],
            [t.j_sigma[(1, 0)], t.j_sigma[(1, 1)], t.j_sigma[(1, 2)]]
        );
        assert_eq!(
            kin,
            RspmKinematics::from(&rust.kinematics(&x).expect("reachable"))
        );
        assert_eq!(
            dyns.h,
            rows(&rust.dynamics(&x, &xdot).expect("reachable").h)
        );
        let a = rust
            .forward_dynamics(&x, &xdot, &tau, &rsp_runtime::Vec3::zeros())
            .expect("reachable");
        assert_eq!(acc.xddot, <[f64; 3]>::from(a.xddot));

        // Forward kinematics returns the pose whose joint angles were given.
        let mut back = [0.0; 3];
        let status = unsafe {
            rspm_model_forward_kinematics(h.model, kin.theta.as_ptr(), null(), back.as_mut_ptr())
        };
        assert_eq!(status, RspmStatus::Ok, "{}", last_error());
        for (b, x) in back.iter().zip(x.iter()) {
            assert!((b - x).abs() < 1e-9, "fk(ik({x})) = {b}");
        }
    }
}

#[test]
fn bad_input_is_a_status_and_a_message_that_names_it() {
    let h = Handles::new();
    // Outputs pre-filled with a sentinel: a failed call leaves them as they were.
    let sentinel = RspmTerms {
        g: [7.0; 3],
        ..RspmTerms::default()
    };
    let mut terms = sentinel;
    let zero = [0.0; 3];
    unsafe {
        let status = rspm_model_terms(h.model, null(), zero.as_ptr(), &mut terms);
        assert_eq!(
            (status, last_error()),
            (RspmStatus::NullArgument, "`x` is a null pointer".into())
        );
        assert_eq!(
            rspm_model_terms(null(), zero.as_ptr(), zero.as_ptr(), &mut terms),
            RspmStatus::NullArgument
        );
        assert_eq!(
            rspm_model_terms(h.model, zero.as_ptr(), zero.as_ptr(), null_mut()),
            RspmStatus::NullArgument
        );

        let bytes = [0u8; 64];
        let misaligned = bytes
            .as_ptr()
            .add(1 + bytes.as_ptr().align_offset(8))
            .cast::<f64>();
        assert_eq!(
            rspm_model_terms(h.model, misaligned, zero.as_ptr(), &mut terms),
            RspmStatus::Misaligned
        );
        assert!(
            last_error().contains("`x` is not aligned"),
            "{}",
            last_error()
        );

        let nan = [0.0, f64::NAN, 0.0];
        assert_eq!(
            rspm_model_terms(h.model, zero.as_ptr(), nan.as_ptr(), &mut terms),
            RspmStatus::NonFinite
        );
        assert!(
            last_error().contains("`xdot`") && last_error().contains("component 1"),
            "{}",
            last_error()
        );

        let degrees = [0.0, 25.0, 0.0];
        assert_eq!(
            rspm_model_terms(h.model, degrees.as_ptr(), zero.as_ptr(), &mut terms),
            RspmStatus::OutOfRange
        );
        assert!(
            last_error().contains("`x[1]` = 25.0 rad") && last_error().contains("degrees"),
            "{}",
            last_error()
        );

        let far = [0.0, 1.5, 0.0];
        let status = rspm_model_terms(h.model, far.as_ptr(), zero.as_ptr(), &mut terms);
        assert!(
            matches!(status, RspmStatus::Unreachable | RspmStatus::Singular),
            "{status:?}"
        );
        assert!(
            last_error().starts_with("rspm_model_terms at x = [0, 1.5, 0] rad: "),
            "{}",
            last_error()
        );
        // An output is written only on success.
        assert_eq!(terms, sentinel);

        // A handle's out-pointer is null after a failed constructor.
        let mut controller = std::ptr::NonNull::<RspmController>::dangling().as_ptr();
        let status = rspm_scenario_controller(h.scenario, c"pid".as_ptr(), &mut controller);
        assert_eq!(status, RspmStatus::InvalidArgument);
        assert!(controller.is_null());
        assert!(
            last_error().contains("no controller \"pid\"") && last_error().contains("smc-tde"),
            "{}",
            last_error()
        );
        let status = rspm_scenario_controller(h.scenario, c"stbc+rlpm".as_ptr(), &mut controller);
        assert_eq!(
            status,
            RspmStatus::InvalidArgument,
            "table4-upper has no [lpm]"
        );

        let mut gains = RspmGains::default();
        assert_eq!(
            rspm_gains_default(h.model, 1e-3, &mut gains),
            RspmStatus::Ok
        );
        gains.stbc.ga[1] = -3.0;
        gains.smc.boundary_layer[2] = f64::INFINITY;
        let status = rspm_controller_new(
            h.model,
            c"stbc".as_ptr(),
            &gains,
            null(),
            0.0,
            &mut controller,
        );
        assert_eq!(status, RspmStatus::InvalidArgument);
        assert!(
            last_error().contains("stbc.ga[1]") && last_error().contains("smc.boundary_layer[2]"),
            "{}",
            last_error()
        );

        let mut model = std::ptr::NonNull::<RspmModel>::dangling().as_ptr();
        let missing = path_of("models/no-such-robot.toml");
        assert_eq!(
            rspm_model_load(missing.as_ptr(), &mut model),
            RspmStatus::File
        );
        assert!(model.is_null());
        model = std::ptr::NonNull::<RspmModel>::dangling().as_ptr();
        assert!(
            last_error().contains("no-such-robot.toml"),
            "{}",
            last_error()
        );
        let not_utf8 = [0xffu8, 0xfe, 0];
        assert_eq!(
            rspm_model_load(not_utf8.as_ptr().cast(), &mut model),
            RspmStatus::InvalidArgument
        );
        assert!(model.is_null());

        // A null output: the controller is not stepped (its terms stay the last step's).
        let (m, r) = (RspmMeasurement::default(), RspmReference::default());
        let before = {
            let mut t = RspmTerms::default();
            rspm_controller_terms(h.controller, &mut t);
            t
        };
        assert_eq!(
            rspm_controller_step(h.controller, &m, &r, null_mut()),
            RspmStatus::NullArgument
        );
        let mut after = RspmTerms::default();
        rspm_controller_terms(h.controller, &mut after);
        assert_eq!(after, before);

        let mut supervisor = null_mut();
        let profile = path_of("scenarios/patients/example.toml");
        assert_eq!(
            rspm_supervisor_load(profile.as_ptr(), 0.1, &mut supervisor),
            RspmStatus::InvalidArgument
        );
        assert!(last_error().contains("500 to 10000 Hz"), "{}", last_error());
    }
}

#[test]
fn a_model_file_gives_the_parametric_model_and_the_controllers_default_gains_are_the_scenarios() {
    let mut model = null_mut();
    let file = path_of("models/ankle-3rcc.toml");
    unsafe {
        assert_eq!(
            rspm_model_load(file.as_ptr(), &mut model),
            RspmStatus::Ok,
            "{}",
            last_error()
        );
        assert!(!rspm_model_name(model).is_null());
        let mut gains = RspmGains::default();
        assert_eq!(rspm_gains_default(model, 1e-3, &mut gains), RspmStatus::Ok);
        let params =
            rsp_model::model_file::load(rsp_test_support::root().join("models/ankle-3rcc.toml"))
                .expect("the file");
        let expected = rsp_experiment::scenario::Gains::defaults(1e-3)
            .with_model(&params)
            .expect("Mbar");
        assert_eq!(gains, RspmGains::from(&expected));
        assert_eq!(
            gains.resolve().expect("the defaults are valid").smc_tde,
            expected.smc_tde
        );
        for name in rsp_experiment::scenario::ControllerKind::EVERY.map(|k| k.name()) {
            let c_name = CString::new(name).expect("no NUL");
            let lpm = RspmLpm {
                f_r0: 0.5,
                k_df: 20.0,
                k_pf: 10.0,
            };
            let mut controller = null_mut();
            let status =
                rspm_controller_new(model, c_name.as_ptr(), &gains, &lpm, 25.0, &mut controller);
            assert_eq!(status, RspmStatus::Ok, "{name}: {}", last_error());
            assert_eq!(
                CStr::from_ptr(rspm_controller_name(controller)).to_str(),
                Ok(name)
            );
            rspm_controller_free(controller);
        }
        rspm_model_free(model);
    }
}

#[test]
fn a_panic_is_caught_at_the_boundary_and_messages_are_per_thread() {
    let status = rspm::error::guard(|| panic!("a bug"));
    assert_eq!(status, RspmStatus::Internal);
    assert!(last_error().contains("rspm panicked"), "{}", last_error());
    let other = std::thread::spawn(last_error).join().expect("the thread");
    assert_eq!(other, "", "another thread's message is its own");
}

#[test]
fn versions_sizes_and_names() {
    assert_eq!(rspm_abi_version(), RSPM_ABI_VERSION);
    assert_eq!(
        rspm_struct_size(RspmStruct::Terms as i32),
        size_of::<RspmTerms>()
    );
    assert_eq!(
        rspm_struct_size(RspmStruct::Gains as i32),
        size_of::<RspmGains>()
    );
    assert_eq!(rspm_struct_size(99), 0);
    let name = |p: *const std::ffi::c_char| {
        unsafe { CStr::from_ptr(p) }
            .to_str()
            .expect("UTF-8")
            .to_owned()
    };
    assert_eq!(
        name(rspm::error::rspm_status_name(RspmStatus::OutOfRange as i32)),
        "out_of_range"
    );
    assert_eq!(name(rspm::error::rspm_status_name(-1)), "unknown");
    for (i, state) in rsp_runtime::safety::State::EVERY.iter().enumerate() {
        assert_eq!(name(rspm_state_name(i as i32)), state.name());
    }
    assert_eq!(name(rspm_fault_name(0)), "none");
    for (i, fault) in rsp_runtime::safety::Fault::NAMES.iter().enumerate() {
        assert_eq!(name(rspm_fault_name(i as i32 + 1)), *fault);
    }
    assert_eq!(name(rspm_fault_name(14)), "unknown");
}

#[test]
fn the_supervisor_stops_on_a_fault_says_why_and_refuses_to_resume_while_moving() {
    let h = Handles::new();
    let mut reference = RspmReference::default();
    let mut decision = RspmDecision::default();
    unsafe {
        for k in 0..20 {
            let mut measured = RspmMeasurement {
                t: k as f64 * 1e-3,
                ..Default::default()
            };
            if k == 10 {
                measured.x[1] = f64::NAN;
            }
            assert_eq!(
                rspm_scenario_reference(h.scenario, measured.t, &mut reference),
                RspmStatus::Ok
            );
            let status = rspm_supervisor_tick(
                h.supervisor,
                h.controller,
                &measured,
                &reference,
                &mut decision,
            );
            assert_eq!(
                status,
                RspmStatus::Ok,
                "a NaN measurement is the supervisor's fault, not an error"
            );
            if k == 10 {
                assert_eq!(
                    (decision.state, decision.fault),
                    (
                        RspmState::Stopping as i32,
                        RspmFault::NonFiniteMeasurement as i32
                    )
                );
            }
        }
        // A null message with room for one: refused, and nothing written.
        let (mut kind, mut t) = (-7, -7.0);
        let status = rspm_supervisor_cause(h.supervisor, &mut kind, &mut t, null_mut(), 16);
        assert_eq!((status, kind, t), (RspmStatus::NullArgument, -7, -7.0));
        let mut message = [0 as std::ffi::c_char; 80];
        let status = rspm_supervisor_cause(
            h.supervisor,
            &mut kind,
            &mut t,
            message.as_mut_ptr(),
            message.len(),
        );
        assert_eq!(status, RspmStatus::Ok);
        assert_eq!((kind, t), (RspmFault::NonFiniteMeasurement as i32, 10e-3));
        assert_eq!(
            CStr::from_ptr(message.as_ptr()).to_str(),
            Ok("the measured x[1] is not finite")
        );
        let moving = RspmMeasurement {
            t: 0.05,
            x: [0.0; 3],
            xdot: [0.0, 0.5, 0.0],
        };
        assert_eq!(
            rspm_supervisor_reset(h.supervisor, &moving),
            RspmStatus::Refused
        );
        assert!(last_error().contains("moves"), "{}", last_error());
    }
}

#[test]
fn the_per_tick_calls_allocate_nothing() {
    use rsp_model::bench_inputs::{path, path_measurement};
    let h = Handles::new();
    // A second controller and supervisor for the supervised ticks, and a third supervisor
    // for a controller of the caller's own: along a path inside the profile, so that the
    // supervisors keep running (and pass the controller's torques) at every tick.
    let (mut guarded, mut behind, mut alone) = (null_mut(), null_mut(), null_mut());
    let profile = path_of("scenarios/patients/example.toml");
    unsafe {
        assert_eq!(
            rspm_scenario_controller(h.scenario, c"stbc".as_ptr(), &mut behind),
            RspmStatus::Ok
        );
        assert_eq!(
            rspm_supervisor_load(profile.as_ptr(), 1e-3, &mut guarded),
            RspmStatus::Ok
        );
        assert_eq!(
            rspm_supervisor_load(profile.as_ptr(), 1e-3, &mut alone),
            RspmStatus::Ok
        );
    }
    let mut rng = rsp_test_support::rng(31);
    let states: Vec<_> = (0..300)
        .map(|_| {
            (
                rsp_test_support::random_pose(&mut rng) * 0.3,
                rsp_test_support::random_rate(&mut rng, 1.0),
            )
        })
        .collect();
    let (mut terms, mut kin, mut dyns, mut acc) = Default::default();
    let (mut supervised, mut stepped) = (RspmDecision::default(), RspmDecision::default());
    let (mut tau, mut r, mut fk, mut e) = ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
    let mut bad_terms = RspmTerms::default();
    bad_terms.g[1] = f64::NAN;
    let mut failures = 0;
    let count = allocations(|| unsafe {
        for (k, (x, xdot)) in states.iter().enumerate() {
            let (xp, vp) = (x.as_ptr(), xdot.as_ptr());
            let m = path_measurement(k as u64);
            let measured = RspmMeasurement {
                t: m.t,
                x: m.x.into(),
                xdot: m.xdot.into(),
            };
            let reference = RspmReference::from(&path(k as u64));
            let late = RspmMeasurement {
                t: f64::NAN,
                ..measured
            };
            let calls = [
                rspm_model_terms(h.model, xp, vp, &mut terms),
                rspm_model_kinematics(h.model, xp, &mut kin),
                rspm_model_dynamics(h.model, xp, vp, &mut dyns),
                rspm_model_forward_dynamics(h.model, xp, vp, vp, vp, &mut acc),
                rspm_model_forward_kinematics(h.model, kin.theta.as_ptr(), null(), fk.as_mut_ptr()),
                rspm_scenario_reference(h.scenario, measured.t, &mut RspmReference::default()),
                rspm_scenario_disturbance(h.scenario, measured.t, e.as_mut_ptr()),
                rspm_controller_step(h.controller, &measured, &reference, tau.as_mut_ptr()),
                rspm_controller_terms(h.controller, &mut terms),
                rspm_controller_step_terms(
                    h.controller,
                    &measured,
                    &reference,
                    &terms,
                    tau.as_mut_ptr(),
                ),
                rspm_observer_estimate(h.observer, &terms, measured.xdot.as_ptr(), r.as_mut_ptr()),
                rspm_observer_advance(h.observer, &terms, tau.as_ptr()),
                rspm_supervisor_tick(guarded, behind, &measured, &reference, &mut supervised),
                rspm_supervisor_step(
                    alone,
                    rspm_controller_model(h.controller),
                    &measured,
                    tau.as_ptr(),
                    &mut stepped,
                ),
                // Refused inputs: their statuses and messages allocate nothing either.
                rspm_model_terms(h.model, [0.0, 30.0, 0.0].as_ptr(), vp, &mut terms),
                rspm_controller_step(h.controller, &late, &reference, tau.as_mut_ptr()),
                rspm_controller_step_terms(
                    h.controller,
                    &measured,
                    &reference,
                    &bad_terms,
                    tau.as_mut_ptr(),
                ),
                rspm_controller_external_estimate(h.controller, r.as_mut_ptr(), e.as_mut_ptr()),
                rspm_scenario_reference(h.scenario, f64::NAN, &mut RspmReference::default()),
            ];
            failures += calls.iter().filter(|s| **s != RspmStatus::Ok).count();
        }
    });
    assert_eq!(
        count,
        0,
        "allocations in {} ticks of every per-tick call",
        states.len()
    );
    // The five refusals fail every time; a few random poses may be refused by the model.
    let refused = 5 * states.len();
    assert!(
        failures >= refused && failures < refused + 30,
        "{failures} failures"
    );
    assert_eq!(
        (supervised.state, supervised.fault),
        (RspmState::Running as i32, 0),
        "the supervised ticks ran"
    );
    assert_eq!(
        (stepped.state, stepped.fault),
        (RspmState::Running as i32, 0),
        "the stepped ticks ran"
    );
    unsafe {
        rspm_supervisor_free(alone);
        rspm_supervisor_free(guarded);
        rspm_controller_free(behind);
    }
}
