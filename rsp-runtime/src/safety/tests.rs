//! The supervisor on a plant whose dynamics are known in closed form: three decoupled
//! axes `H xddot + G = tau + tau_ext` with constant `H` and `G`, integrated finely between
//! 1 kHz ticks, under a PD controller that the tests drive into each fault.

use super::*;
use crate::control::Measurement;
use crate::error::ModelError;
use crate::model::Terms;
use crate::types::{Mat3, Vec3};

const T: f64 = 1e-3;
const DEG: f64 = core::f64::consts::PI / 180.0;

fn h() -> Mat3 {
    Mat3::from_diagonal(&Vec3::new(0.05, 0.04, 0.03))
}

fn g() -> Vec3 {
    Vec3::new(0.5, -0.3, 0.1)
}

fn terms() -> Terms {
    Terms {
        h: h(),
        c_xdot: Vec3::zeros(),
        g: g(),
        hdot_xdot: Vec3::zeros(),
        j_sigma: Mat3::identity(),
        j_a: Mat3::identity(),
    }
}

/// Soft ±20°, hard ±25°, 1 rad/s, 20 rad/s², 10 N·m at 2,000 N·m/s, 4 N·m of interaction,
/// a spasm beyond 2 N·m rising at 200 N·m/s.
fn profile() -> Profile {
    Profile {
        soft: Range::symmetric(Vec3::repeat(20.0 * DEG)),
        hard: Range::symmetric(Vec3::repeat(25.0 * DEG)),
        max_speed: Vec3::repeat(1.0),
        max_acceleration: Vec3::repeat(20.0),
        max_torque: Vec3::repeat(10.0),
        max_torque_rate: Vec3::repeat(2000.0),
        max_interaction: Vec3::repeat(4.0),
        spasm: SpasmThresholds {
            magnitude: 2.0,
            rate: 200.0,
        },
    }
}

/// What a test does to the loop at tick `k`.
#[derive(Default, Clone, Copy)]
struct Faults<'a> {
    /// The measurement the supervisor sees instead of the true one.
    sensor: Option<&'a dyn Fn(usize, Measurement) -> Measurement>,
    /// An external torque on the plant at time `t` [N·m].
    external: Option<&'a dyn Fn(f64) -> Vec3>,
    /// The tick's time seen by the supervisor, if not `k·T`.
    clock: Option<&'a dyn Fn(usize) -> f64>,
}

/// The record of a closed loop.
struct Record {
    x: Vec<Vec3>,
    xdot: Vec<Vec3>,
    decisions: Vec<Decision>,
}

impl Record {
    fn first_fault(&self) -> Option<(usize, Fault)> {
        self.decisions
            .iter()
            .enumerate()
            .find_map(|(k, d)| d.fault.map(|f| (k, f)))
    }

    /// The largest `|x_i|` over the run [rad].
    fn max_abs_x(&self) -> f64 {
        self.x.iter().map(|x| x.amax()).fold(0.0, f64::max)
    }

    fn max_speed(&self) -> f64 {
        self.xdot.iter().map(|v| v.amax()).fold(0.0, f64::max)
    }
}

/// `ticks` ticks of a PD loop toward `target(t)` [rad] through `supervisor`.
fn run(
    supervisor: &mut Supervisor,
    ticks: usize,
    target: fn(f64) -> Vec3,
    faults: Faults<'_>,
) -> Record {
    let (kp, kd) = (400.0, 40.0);
    let (mut x, mut xdot) = (Vec3::zeros(), Vec3::zeros());
    let mut record = Record {
        x: Vec::new(),
        xdot: Vec::new(),
        decisions: Vec::new(),
    };
    for k in 0..ticks {
        let t = k as f64 * T;
        let truth = Measurement { t, x, xdot };
        let mut seen = faults.sensor.map_or(truth, |f| f(k, truth));
        seen.t = faults.clock.map_or(t, |c| c(k));
        let a = (target(t) - seen.x) * kp - seen.xdot * kd;
        let command = Ok(h() * a + g());
        let d = supervisor.step(&seen, Ok(&terms()), command);
        record.decisions.push(d);
        record.x.push(x);
        record.xdot.push(xdot);
        // The plant, 10 semi-implicit Euler steps a tick, the torques held.
        for s in 0..10 {
            let ext = faults
                .external
                .map_or(Vec3::zeros(), |f| f(t + s as f64 * T / 10.0));
            let xddot = h().try_inverse().unwrap() * (d.tau + ext - g());
            xdot += xddot * (T / 10.0);
            x += xdot * (T / 10.0);
        }
    }
    record
}

fn supervisor() -> Supervisor {
    let p = profile();
    p.validate(&Vec3::repeat(40.0 * DEG)).unwrap();
    Supervisor::new(p, Settings::at_period(T))
}

#[test]
fn inside_the_limits_the_controllers_torques_pass_bit_for_bit() {
    let mut s = supervisor();
    let slow = |t: f64| Vec3::new(0.1, -0.05, 0.02) * (2.0 * t).sin();
    let r = run(&mut s, 3000, slow, Faults::default());
    assert!(r.first_fault().is_none());
    // After the first ticks (the PD's first step exceeds the torque rate), running.
    let running = r
        .decisions
        .iter()
        .skip(50)
        .all(|d| d.state == State::Running);
    assert!(
        running,
        "{:?}",
        r.decisions.iter().find(|d| d.state != State::Running)
    );
    let mut again = supervisor();
    let m = Measurement {
        t: 0.0,
        x: Vec3::new(0.1, 0.0, 0.0),
        xdot: Vec3::zeros(),
    };
    let command = Vec3::new(1.25, -0.5, 0.5);
    let d = again.step(&m, Ok(&terms()), Ok(command));
    assert_eq!((d.tau, d.state), (command, State::Running));
}

#[test]
fn a_reference_beyond_the_range_of_motion_is_held_at_the_soft_limit() {
    // Toward 40° on every axis, faster than the speed limit allows.
    let mut s = supervisor();
    let beyond = |t: f64| Vec3::repeat((4.0 * t).min(1.0) * 40.0 * DEG);
    let r = run(&mut s, 3000, beyond, Faults::default());
    assert!(r.first_fault().is_none(), "{:?}", r.first_fault());
    let soft = 20.0 * DEG;
    // Within 0.05° of the soft limit, never near the hard one, never beyond the speed.
    assert!(r.max_abs_x() < soft + 0.05 * DEG, "{}", r.max_abs_x() / DEG);
    assert!(r.max_speed() <= 1.0, "{}", r.max_speed());
    let last = r.x.last().unwrap();
    assert!((last.x - soft).abs() < 0.1 * DEG, "{}", last.x / DEG);
    assert!(r.decisions.iter().any(|d| d.state == State::Limiting));
}

#[test]
fn a_nan_measurement_stops_the_platform_inside_the_hard_range_and_holds_it() {
    let mut s = supervisor();
    let moving = |t: f64| Vec3::new(0.3, -0.2, 0.1) * (3.0 * t).sin();
    let nan_at_500 = |k: usize, mut m: Measurement| {
        if k == 500 {
            m.x.y = f64::NAN;
        }
        m
    };
    let faults = Faults {
        sensor: Some(&nan_at_500),
        ..Faults::default()
    };
    let r = run(&mut s, 2000, moving, faults);
    let (k, fault) = r.first_fault().unwrap();
    assert_eq!(k, 500);
    assert_eq!(
        fault,
        Fault::NonFiniteMeasurement {
            input: "x",
            axis: 1
        }
    );
    // That tick the stop begins (braking on the prediction), then the hold, at rest.
    assert_eq!(r.decisions[500].state, State::Stopping);
    assert!(r.decisions[500].tau.iter().all(|v| v.is_finite()));
    let holding = r
        .decisions
        .iter()
        .position(|d| d.state == State::Holding)
        .unwrap();
    assert!(holding > 500 && holding < 800, "{holding}");
    assert!(r.max_abs_x() < 25.0 * DEG);
    assert!(r.xdot.last().unwrap().amax() < 1e-3);
    assert!(
        r.decisions[500..]
            .iter()
            .all(|d| !d.state.passes_controller())
    );
    assert_eq!(s.cause().map(|(t, _)| t), Some(0.5));
    // Only an explicit reset, at rest inside the soft range, resumes.
    let rest = Measurement {
        t: 2.0,
        x: *r.x.last().unwrap(),
        xdot: *r.xdot.last().unwrap(),
    };
    assert!(s.reset(&rest).is_ok());
    assert_eq!(s.state(), State::Running);
    assert_eq!(s.cause(), None);
}

#[test]
fn a_reset_is_refused_while_moving_outside_the_hard_range_or_on_a_bad_measurement() {
    let mut s = supervisor();
    let m = |x: f64, v: f64| Measurement {
        t: 0.0,
        x: Vec3::new(x, 0.0, 0.0),
        xdot: Vec3::new(v, 0.0, 0.0),
    };
    assert_eq!(
        s.reset(&m(0.0, 0.5)),
        Err(ResetRefused::Moving { speed: 0.5 })
    );
    assert!(matches!(
        s.reset(&m(26.0 * DEG, 0.0)),
        Err(ResetRefused::OutsideHard { axis: 0, .. })
    ));
    assert!(matches!(
        s.reset(&m(f64::NAN, 0.0)),
        Err(ResetRefused::Measurement(
            Fault::NonFiniteMeasurement { .. }
        ))
    ));
    assert!(s.reset(&m(0.0, 0.0)).is_ok());
}

#[test]
fn a_late_tick_is_detected_at_the_tick_that_comes_late() {
    let mut s = supervisor();
    // From tick 300 the clock is 20 ms ahead: the loop missed 20 ticks.
    let late = |k: usize| k as f64 * T + if k >= 300 { 0.02 } else { 0.0 };
    let faults = Faults {
        clock: Some(&late),
        ..Faults::default()
    };
    let r = run(&mut s, 600, |_| Vec3::repeat(0.1), faults);
    let (k, fault) = r.first_fault().unwrap();
    assert_eq!(k, 300);
    assert!(matches!(fault, Fault::LateTick { gap } if (gap - 0.021).abs() < 1e-12));
}

#[test]
fn a_frozen_sensor_is_detected_while_the_platform_should_move() {
    let moving = |t: f64| Vec3::new(0.3, 0.0, 0.0) * (3.0 * t).sin();
    // From tick 400 the sensor repeats its tick-400 reading: its pose stands still while
    // its rate says it moves, which the pose-rate consistency sees a tick later.
    let held = core::cell::Cell::new(None);
    let frozen = |k: usize, m: Measurement| {
        if k < 400 {
            return m;
        }
        let m = held.get().unwrap_or(m);
        held.set(Some(m));
        m
    };
    let mut s = supervisor();
    let faults = Faults {
        sensor: Some(&frozen),
        ..Faults::default()
    };
    let r = run(&mut s, 800, moving, faults);
    let (k, fault) = r.first_fault().unwrap();
    assert!(
        matches!((k, fault), (401, Fault::Inconsistent { axis: 0, .. })),
        "{k}: {fault:?}"
    );
    assert!(r.max_abs_x() < 25.0 * DEG);
    // A rate differenced from the pose drops to zero with it: consistent with the pose, but
    // the momentum the observer sees drops at once, an interaction no patient exerts; and
    // four repeated ticks are frozen in any case.
    let seen = core::cell::Cell::new(None::<Measurement>);
    let differenced = |k: usize, m: Measurement| {
        let before = seen.get();
        let mut now = if k < 400 { m } else { before.unwrap_or(m) };
        now.xdot = before.map_or(Vec3::zeros(), |b| (now.x - b.x) / T);
        seen.set(Some(now));
        now
    };
    let mut s = supervisor();
    let faults = Faults {
        sensor: Some(&differenced),
        ..Faults::default()
    };
    let r = run(&mut s, 800, moving, faults);
    let (k, fault) = r.first_fault().unwrap();
    assert!((400..=404).contains(&k), "{k}: {fault:?}");
    // Here the stop cannot be trusted to stop: the readings of the ticks before detection
    // already said "at rest" (a rate differenced from a frozen pose is zero), so the stop
    // brakes a prediction that starts at rest while the platform coasts on (docs/safety.md:
    // an independent rate sensor is what detects it at once and stops it).
    assert!(
        r.decisions[k..]
            .iter()
            .all(|d| !d.state.passes_controller())
    );
}

#[test]
fn a_drifting_pose_is_inconsistent_with_the_measured_rate() {
    // From tick 300 the pose reads off by 20°/s·(t − 0.3): the rate sensor does not see it.
    let drift = |k: usize, mut m: Measurement| {
        if k >= 300 {
            m.x.y += 20.0 * DEG * (k - 300) as f64 * T;
        }
        m
    };
    let mut s = supervisor();
    let faults = Faults {
        sensor: Some(&drift),
        ..Faults::default()
    };
    let r = run(&mut s, 800, |_| Vec3::zeros(), faults);
    let (k, fault) = r.first_fault().unwrap();
    assert!(
        matches!(fault, Fault::Inconsistent { axis: 1, .. }),
        "{fault:?}"
    );
    // 0.35 rad/s off, averaged over the 10-tick window, passes 0.05 rad/s at its 2nd tick.
    assert!((301..=303).contains(&k), "{k}");
    assert!(r.max_abs_x() < 25.0 * DEG);
}

#[test]
fn a_spike_is_a_jump_and_a_steady_push_an_interaction_fault() {
    let mut s = supervisor();
    let spike = |k: usize, mut m: Measurement| {
        if k == 250 {
            m.x.z += 0.01;
        }
        m
    };
    let r = run(
        &mut s,
        400,
        |_| Vec3::zeros(),
        Faults {
            sensor: Some(&spike),
            ..Faults::default()
        },
    );
    assert!(matches!(
        r.first_fault(),
        Some((250, Fault::Jump { axis: 2, step })) if (step - 0.01).abs() < 1e-6
    ));
    // A push of 6 N·m on actuator 1 ramped in over 1 s: beyond 4 N·m, slowly.
    let mut s = supervisor();
    let push = |t: f64| Vec3::new(0.0, 6.0 * (t - 0.2).clamp(0.0, 1.0), 0.0);
    let r = run(
        &mut s,
        2000,
        |_| Vec3::zeros(),
        Faults {
            external: Some(&push),
            ..Faults::default()
        },
    );
    let (k, fault) = r.first_fault().unwrap();
    assert!(
        matches!(fault, Fault::Interaction { actuator: 1, .. }),
        "{fault:?}"
    );
    // 4 N·m is reached at 0.867 s; the observer lags by 1/200 s.
    assert!((867..=875).contains(&k), "{k}");
    assert!(r.max_abs_x() < 25.0 * DEG);
}

#[test]
fn a_spasm_makes_the_supervisor_compliant_then_holding_inside_the_hard_range() {
    let mut s = supervisor();
    // A pulse of 8 N·m rising in 10 ms on actuator 1 from 0.3 s, for 0.2 s.
    let spasm = |t: f64| {
        let rise = ((t - 0.3) / 0.01).clamp(0.0, 1.0);
        let fall = if t > 0.5 { 0.0 } else { 1.0 };
        Vec3::new(0.0, 8.0 * rise * fall, 0.0)
    };
    let r = run(
        &mut s,
        2500,
        |_| Vec3::zeros(),
        Faults {
            external: Some(&spasm),
            ..Faults::default()
        },
    );
    let (k, fault) = r.first_fault().unwrap();
    assert!(
        matches!(fault, Fault::Spasm { actuator: 1, .. }),
        "{fault:?}"
    );
    assert!((300..=308).contains(&k), "{k}");
    assert_eq!(r.decisions[k].state, State::Compliant);
    assert!(r.max_abs_x() < 25.0 * DEG, "{}", r.max_abs_x() / DEG);
    assert_eq!(r.decisions.last().unwrap().state, State::Holding);
}

#[test]
fn a_controller_saturated_for_five_ms_or_failing_stops() {
    let mut s = supervisor();
    // Moving as the torques would move it (not frozen).
    let m = |k: usize| Measurement {
        t: k as f64 * T,
        x: Vec3::new(0.0, 0.0, 1e-6 * (k * k) as f64),
        xdot: Vec3::new(0.0, 0.0, 2e-3 * k as f64),
    };
    for k in 0..5 {
        let d = s.step(&m(k), Ok(&terms()), Ok(Vec3::new(0.0, 0.0, 12.0)));
        assert_eq!(d.fault, None, "{k}");
        assert!(d.tau.z <= 10.0);
    }
    let d = s.step(&m(5), Ok(&terms()), Ok(Vec3::new(0.0, 0.0, 12.0)));
    assert!(
        matches!(d.fault, Some(Fault::Saturated { actuator: 2, duration }) if (duration - 5e-3).abs() < 1e-12)
    );
    assert_eq!(d.state, State::Stopping);
    let mut s = supervisor();
    let refused = ModelError::NonFiniteOutput { output: "tau" };
    let d = s.step(&m(0), Ok(&terms()), Err(refused));
    assert_eq!(d.fault, Some(Fault::ControllerFailed(refused)));
    let d = supervisor().step(&m(0), Ok(&terms()), Ok(Vec3::new(f64::NAN, 0.0, 0.0)));
    assert!(matches!(d.fault, Some(Fault::ControllerFailed(_))));
    assert!(d.tau.iter().all(|v| v.is_finite()));
}

#[test]
fn the_torques_stay_within_the_torque_and_rate_limits_in_every_state() {
    let mut s = supervisor();
    let beyond = |t: f64| Vec3::repeat(if t < 0.2 { 0.0 } else { 1.0 });
    let nan_at_700 = |k: usize, mut m: Measurement| {
        if k == 700 {
            m.xdot.x = f64::INFINITY;
        }
        m
    };
    let faults = Faults {
        sensor: Some(&nan_at_700),
        ..Faults::default()
    };
    let r = run(&mut s, 1500, beyond, faults);
    let p = profile();
    let mut before = Vec3::zeros();
    for (k, d) in r.decisions.iter().enumerate() {
        for i in 0..3 {
            assert!(d.tau[i].abs() <= p.max_torque[i], "{k}: {:?}", d.tau);
            if k > 0 {
                let step = (d.tau[i] - before[i]).abs();
                assert!(
                    step <= p.max_torque_rate[i] * T * (1.0 + 1e-12),
                    "{k}: {step}"
                );
            }
        }
        before = d.tau;
    }
}

#[test]
fn a_profile_names_the_field_it_refuses() {
    let workspace = Vec3::repeat(40.0 * DEG);
    let check = |edit: fn(&mut Profile)| {
        let mut p = profile();
        edit(&mut p);
        p.validate(&workspace).unwrap_err()
    };
    let e = check(|p| p.max_speed.y = -1.0);
    assert_eq!((e.field, e.axis), ("max_speed", Some(1)));
    assert_eq!(
        e.to_string(),
        "patient profile: `max_speed`[1]: -1 must be positive"
    );
    let e = check(|p| p.soft.upper.z = f64::NAN);
    assert_eq!((e.field, e.axis), ("soft.upper", Some(2)));
    let e = check(|p| p.soft.upper.x = 26.0 * DEG);
    assert_eq!((e.field, e.axis), ("soft.upper", Some(0)));
    assert!(matches!(e.problem, Problem::SoftBeyondHard { .. }));
    let e = check(|p| p.hard.lower.x = -41.0 * DEG);
    assert!(matches!(e.problem, Problem::BeyondWorkspace { .. }));
    let e = check(|p| p.soft.lower = p.soft.upper);
    assert!(matches!(e.problem, Problem::Empty { .. }));
    // 1 rad/s at 20 rad/s² stops in 25 mrad, plus 10 ms of ramp at 1 rad/s: 35 mrad;
    // a gap of 1° (17 mrad) is too short.
    let e = check(|p| p.hard.upper.y = p.soft.upper.y + DEG);
    assert_eq!((e.field, e.axis), ("hard.upper", Some(1)));
    assert!(
        matches!(e.problem, Problem::NoRoomToStop { needed, .. } if (needed - 0.035).abs() < 1e-12)
    );
    let e = check(|p| p.spasm.rate = 0.0);
    assert_eq!((e.field, e.axis), ("spasm.rate", None));
}

#[test]
fn a_clock_that_does_not_advance_is_a_timing_fault() {
    let mut s = supervisor();
    let m = |t: f64| Measurement {
        t,
        x: Vec3::new(0.0, 0.0, t * 1e-3),
        xdot: Vec3::new(0.0, 0.0, 1e-3),
    };
    assert_eq!(s.step(&m(0.010), Ok(&terms()), Ok(g())).fault, None);
    assert_eq!(s.step(&m(0.011), Ok(&terms()), Ok(g())).fault, None);
    let repeated = s.step(&m(0.011), Ok(&terms()), Ok(g()));
    assert_eq!(repeated.fault, Some(Fault::LateTick { gap: 0.0 }));
    let backward = supervisor().step(&m(0.010), Ok(&terms()), Ok(g()));
    assert_eq!(backward.fault, None);
}

#[test]
fn a_spasm_while_holding_is_yielded_to_and_compliance_ends_only_once_calm() {
    // A spike stops the platform (holding at rest by 0.4 s); then a 6 N·m spasm from 0.6 s
    // for 0.3 s: compliant, not held against, until it has passed and the platform rests.
    let spike = |k: usize, mut m: Measurement| {
        if k == 100 {
            m.x.x += 0.05;
        }
        m
    };
    let spasm = |t: f64| {
        let on = (0.6..0.9).contains(&t);
        let rise = ((t - 0.6) / 0.01).clamp(0.0, 1.0);
        Vec3::new(0.0, if on { 6.0 * rise } else { 0.0 }, 0.0)
    };
    let mut s = supervisor();
    let faults = Faults {
        sensor: Some(&spike),
        external: Some(&spasm),
        ..Faults::default()
    };
    let r = run(&mut s, 2500, |_| Vec3::zeros(), faults);
    assert_eq!(r.decisions[500].state, State::Holding);
    let compliant = r
        .decisions
        .iter()
        .position(|d| d.state == State::Compliant)
        .unwrap();
    assert!((600..=610).contains(&compliant), "{compliant}");
    // Not before the spasm is over.
    let holding = r.decisions[compliant..]
        .iter()
        .position(|d| d.state == State::Holding)
        .unwrap();
    assert!(compliant + holding > 900, "{}", compliant + holding);
    assert!(r.max_abs_x() < 25.0 * DEG);
}

#[test]
fn every_fault_and_state_has_its_own_name_and_a_message_with_its_numbers() {
    let error = ModelError::NonFiniteOutput { output: "h" };
    let faults = [
        Fault::LateTick { gap: 0.03 },
        Fault::NonFiniteMeasurement {
            input: "x",
            axis: 1,
        },
        Fault::MeasurementOutOfRange {
            input: "xdot",
            axis: 2,
            value: 2e3,
        },
        Fault::Inconsistent {
            axis: 1,
            discrepancy: 0.25,
        },
        Fault::Jump { axis: 1, step: 0.5 },
        Fault::FrozenMeasurement { ticks: 4 },
        Fault::ModelRefused(error),
        Fault::ControllerFailed(error),
        Fault::Saturated {
            actuator: 0,
            duration: 0.005,
        },
        Fault::HardLimit {
            axis: 2,
            value: 0.4,
            limit: 0.3,
        },
        Fault::Speed {
            axis: 0,
            value: 2.5,
            limit: 1.0,
        },
        Fault::Interaction {
            actuator: 1,
            value: 7.0,
            limit: 6.0,
        },
        Fault::Spasm {
            actuator: 2,
            value: 5.0,
            rate: 400.0,
        },
    ];
    let names: std::vec::Vec<&str> = faults.iter().map(Fault::name).collect();
    assert_eq!(names, Fault::NAMES);
    let states: std::vec::Vec<&str> = State::EVERY.iter().map(|s| s.name()).collect();
    assert_eq!(
        states,
        ["running", "limiting", "stopping", "holding", "compliant"]
    );
    let text = |f: &Fault| std::format!("{f}");
    assert_eq!(
        text(&faults[0]),
        "the tick came 0.03 s after the one before"
    );
    assert_eq!(text(&faults[4]), "the measured theta jumped 0.5 rad");
    assert_eq!(
        text(&faults[9]),
        "psi = 0.4 rad is beyond the hard limit 0.3 rad"
    );
    assert!(text(&faults[6]).starts_with("the model refused the measurement: "));
    assert!(text(&faults[12]).contains("5 N·m, changing at 400 N·m/s"));
}

#[test]
fn hostile_inputs_never_panic_and_the_torques_stay_finite_and_within_the_limits() {
    // 20,000 seeded ticks whose times, measurements, model outputs and commands are each
    // now and then NaN, infinite, huge, tiny or an error, with a reset tried every 1,000:
    // every answer finite, within the torque limit and its rate, whatever came in.
    let (mut s, p) = (supervisor(), profile());
    let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let mut value = |scale: f64| {
        let r = next();
        match r % 16 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 1e308,
            4 => -1e-300,
            _ => ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0 * scale,
        }
    };
    let mut before: Option<Vec3> = None;
    for k in 0..20_000usize {
        let t = if k % 97 == 0 {
            value(1.0)
        } else {
            k as f64 * T
        };
        let x = Vec3::new(value(0.5), value(0.5), value(0.5));
        let xdot = Vec3::new(value(2.0), value(2.0), value(2.0));
        let m = Measurement { t, x, xdot };
        let mut model = terms();
        if k % 13 == 0 {
            model.h = Mat3::from_element(value(1.0));
            model.g = Vec3::new(value(5.0), value(5.0), value(5.0));
        }
        let refused = ModelError::NonFiniteOutput { output: "h" };
        let model = if k % 11 == 0 {
            Err(refused)
        } else {
            Ok(&model)
        };
        let command = if k % 7 == 0 {
            Err(refused)
        } else {
            Ok(Vec3::new(value(20.0), value(20.0), value(20.0)))
        };
        let d = s.step(&m, model, command);
        for (i, (tau, max)) in d.tau.iter().zip(p.max_torque.iter()).enumerate() {
            assert!(tau.is_finite() && tau.abs() <= *max, "{k}: {:?}", d.tau);
            if let Some(b) = before {
                let step = (tau - b[i]).abs();
                assert!(
                    step <= p.max_torque_rate[i] * T * (1.0 + 1e-12),
                    "{k}: {step}"
                );
            }
        }
        before = Some(d.tau);
        if k % 1000 == 999 {
            let _ = s.reset(&m);
        }
    }
}
