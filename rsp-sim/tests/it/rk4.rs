//! The closed loop's fixed-step RK4 against closed-form motion of linear plants: a
//! mass–spring–damper under a constant torque (the textbook step response), whose error falls
//! at fourth order with the sub-step; a free mass under a clipped constant torque (a quadratic,
//! which RK4 integrates exactly); and a free mass under a rectangular pulse, whose velocity
//! gains exactly the pulse's impulse and whose position is offset by the amount RK4's stage
//! times predict (the disturbance acts at each stage's time, not only at the tick's start).

use rsp_runtime::Vec3;
use rsp_runtime::control::test_model::Toy;
use rsp_sim::{Disturbance, Noise, Outcome, Pulse, Run, Sample, Settings, Simulation, Trajectory};

use crate::support::{Constant, Linear, settings};

fn still() -> Trajectory {
    Trajectory {
        ramp: 0.0,
        axes: Default::default(),
    }
}

/// `plant` from rest under the constant command `tau` (controller on the toy model, which a
/// constant command ignores), its samples.
fn pushed(plant: &Linear, tau: Vec3, disturbance: &Disturbance, s: Settings) -> Vec<Sample> {
    let trajectory = still();
    let mut controller = Constant(tau);
    let mut samples = Vec::new();
    let outcome = Simulation::new(
        plant,
        Run::new(
            &Toy,
            &mut controller,
            (&trajectory, disturbance),
            Noise::none(),
            s,
            None,
        ),
    )
    .run(|s| samples.push(*s));
    assert_eq!(outcome, Outcome::Completed);
    assert_eq!(samples.len(), s.ticks());
    samples
}

#[test]
fn a_mass_spring_damper_follows_its_step_response_at_fourth_order() {
    // m = 0.02, c = 0.1, k = 50: omega = 50 rad/s, zeta = c / (2 m omega) = 0.05. From rest
    // under tau: x(t) = tau/k · (1 − e^{−zeta omega t} (cos wd t + zeta omega / wd · sin wd t)),
    // wd = omega sqrt(1 − zeta²). 0.5 s at 1 kHz (omega·T = 0.05), 1, 2 and 4 sub-steps.
    let plant = Linear {
        mass: 0.02,
        damping: 0.1,
        stiffness: 50.0,
    };
    let tau = Vec3::new(1.0, -0.5, 0.25);
    let omega = (plant.stiffness / plant.mass).sqrt();
    let zeta = plant.damping / (2.0 * plant.mass * omega);
    let wd = omega * (1.0 - zeta * zeta).sqrt();
    let exact = |t: f64| {
        let envelope = (-zeta * omega * t).exp();
        let shape = 1.0 - envelope * ((wd * t).cos() + zeta * omega / wd * (wd * t).sin());
        tau / plant.stiffness * shape
    };
    let error = |substeps: usize| {
        let samples = pushed(
            &plant,
            tau,
            &Disturbance::default(),
            settings(0.5, substeps),
        );
        samples
            .iter()
            .map(|s| (s.x - exact(s.t)).amax())
            .fold(0.0, f64::max)
    };
    let (e1, e2, e4) = (error(1), error(2), error(4));
    // Global error C·dt⁴: halving the sub-step divides it by 16. Measured: e1 = 7.7e-9,
    // e2 = 4.8e-10, e4 = 3.0e-11 rad, ratios 16.02 and 16.01.
    let (r12, r24) = (e1 / e2, e2 / e4);
    assert!((r12 - 16.0).abs() < 0.5, "{e1:e} / {e2:e} = {r12}");
    assert!((r24 - 16.0).abs() < 0.5, "{e2:e} / {e4:e} = {r24}");
    // And small against the motion (amplitude tau/k · (1 + e^{−zeta·pi}) ≈ 0.034 rad).
    assert!(e1 < 2e-8, "{e1:e}");
}

#[test]
fn a_free_mass_under_a_clipped_constant_torque_moves_exactly_quadratically() {
    // m = 0.02; the command (1, −0.2, 0.05) N·m clipped to ±0.25: tau = (0.25, −0.2, 0.05),
    // x = tau t² / (2m), xdot = tau t / m, which RK4 integrates exactly (to rounding).
    let plant = Linear::free(0.02);
    let s = Settings {
        torque_limit: Some(Vec3::repeat(0.25)),
        ..settings(0.2, 4)
    };
    let samples = pushed(
        &plant,
        Vec3::new(1.0, -0.2, 0.05),
        &Disturbance::default(),
        s,
    );
    let applied = Vec3::new(0.25, -0.2, 0.05);
    let mut worst: f64 = 0.0;
    for smp in &samples {
        assert_eq!(smp.tau, applied);
        let a = applied / plant.mass;
        let (x, xdot) = (a * (smp.t * smp.t / 2.0), a * smp.t);
        // Relative to the size of the motion; measured: at most 1.3e-14.
        let scale = a.amax() * smp.t.max(1e-3);
        worst = worst.max((smp.x - x).amax().max((smp.xdot - xdot).amax()) / scale);
    }
    assert!(worst < 1e-12, "{worst:e}");
    // The last sample is 0.199 s in: x_phi = 12.5 · 0.199² / 2 rad.
    let last = samples[samples.len() - 1];
    assert!((last.x.x - 0.247_506_25).abs() < 1e-13, "{}", last.x.x);
}

#[test]
fn a_pulse_acts_at_the_rk4_stage_times() {
    // A dyadic period (2⁻¹⁰ s, 4 sub-steps of dt = 2⁻¹² s) so that every stage time is exact;
    // a pulse A·m = 1.5 N·m on joint 1 over [a, b) = [5, 23)·dt: both edges inside a tick, on
    // a sub-step boundary. A free mass at rest, no command.
    //
    // The velocity gains exactly A·(b − a): the sub-step ending at a sees the pulse at its
    // last stage only (+A·dt/6), the one ending at b at its first three (A·dt − A·dt/6).
    // The position is the exact one, A(b − a)(t − (a + b)/2) for t ≥ b, plus the A·dt/6
    // of excess velocity carried over (b − a): A·dt·(b − a)/6.
    let dt = 2f64.powi(-12);
    let (a, b) = (5.0 * dt, 23.0 * dt);
    let plant = Linear::free(0.02);
    let disturbance = Disturbance {
        pulses: vec![Pulse {
            joint: 1,
            start: a,
            end: b,
            torque: 1.5,
        }],
        sines: Vec::new(),
    };
    let s = Settings {
        period: 4.0 * dt,
        ..settings(40.0 * 4.0 * dt, 4)
    };
    let samples = pushed(&plant, Vec3::zeros(), &disturbance, s);
    let accel = 1.5 / plant.mass;
    // Ticks start at 0, 4dt, 8dt, …: the sample records the disturbance at the tick's start
    // (0 at t = 4dt although the pulse starts during that tick).
    assert_eq!(samples[1].disturbance, Vec3::zeros());
    assert_eq!(samples[2].disturbance, Vec3::new(0.0, 1.5, 0.0));
    assert_eq!(samples[6].disturbance, Vec3::zeros());
    // Before the tick holding a nothing moves; joints 0 and 2 never do.
    for smp in &samples {
        assert_eq!([smp.x.x, smp.x.z, smp.xdot.x, smp.xdot.z], [0.0; 4]);
    }
    assert_eq!(samples[1].x, Vec3::zeros());
    assert_eq!(samples[1].xdot, Vec3::zeros());
    let after: Vec<&Sample> = samples.iter().filter(|s| s.t >= b).collect();
    assert_eq!(after.len(), 34);
    // (Measured: both exact, to the bit.)
    for smp in after {
        let v = accel * (b - a);
        let x = v * (smp.t - 0.5 * (a + b)) + accel * dt * (b - a) / 6.0;
        assert!((smp.xdot.y - v).abs() < 1e-13 * v, "{} vs {v}", smp.xdot.y);
        assert!((smp.x.y - x).abs() < 1e-13 * x, "{} vs {x}", smp.x.y);
    }
    // (A zero-order hold of the disturbance at the ticks' starts would have given 4 ticks of
    // it, t = 8dt … 20dt: a velocity of A·16·dt, outside the bound above.)
}
