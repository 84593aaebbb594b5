//! `Disturbance` against docs/model.md §9's joint-space disturbance, built from its
//! definition: d_i(t) = 1.5 N·m during [2 + 2i, 2.3 + 2i] s on joint i = 1, 2, 3 (the code's
//! pulses hold from their start up to, not at, their end), plus
//! 0.5 N·m·sin(2π·3 Hz·t + 2π(i − 1)/3) on every joint for t in [1, 9] s (ends included):
//! exact values inside, at and beside the edges, outside, and at quarter periods of the sine.

use std::f64::consts::TAU;

use rsp_runtime::Vec3;
use rsp_sim::{Disturbance, Pulse, Sine};

fn pulses() -> Vec<Pulse> {
    (1..=3)
        .map(|i| Pulse {
            joint: i - 1,
            start: 2.0 + 2.0 * i as f64,
            end: 2.3 + 2.0 * i as f64,
            torque: 1.5,
        })
        .collect()
}

fn sine() -> Sine {
    Sine {
        amplitude: 0.5,
        frequency: 3.0,
        phases: Vec3::new(0.0, TAU / 3.0, 2.0 * TAU / 3.0),
        start: 1.0,
        end: 9.0,
    }
}

fn unit(joint: usize, value: f64) -> Vec3 {
    let mut v = Vec3::zeros();
    v[joint] = value;
    v
}

#[test]
fn the_standard_pulses_hold_1_5_nm_on_their_joint_from_start_to_end() {
    let d = Disturbance {
        pulses: pulses(),
        sines: Vec::new(),
    };
    for (joint, p) in pulses().iter().enumerate() {
        // Inside, at the start and just before the end: 1.5 N·m on the joint alone.
        for t in [p.start, p.start + 0.15, p.end.next_down()] {
            assert_eq!(d.at(t), unit(joint, 1.5), "joint {joint}, t = {t}");
        }
        // Just before the start, at the end and after: nothing (the pulses do not overlap).
        for t in [p.start.next_down(), p.end, p.end + 0.5] {
            assert_eq!(d.at(t), Vec3::zeros(), "joint {joint}, t = {t}");
        }
    }
    for t in [0.0, 3.999, 4.31, 5.5, 7.0, 8.31, 9.0, 12.0] {
        assert_eq!(d.at(t), Vec3::zeros(), "t = {t}");
    }
    // Pulses add: a second one on joint 0 over [4.1, 4.2) makes 1.5 + 0.25 there.
    let mut twice = d.clone();
    twice.pulses.push(Pulse {
        joint: 0,
        start: 4.1,
        end: 4.2,
        torque: 0.25,
    });
    assert_eq!(twice.at(4.15), unit(0, 1.75));
    assert_eq!(twice.at(4.25), unit(0, 1.5));
}

#[test]
fn the_standard_sine_is_three_phase_on_1_to_9_s_and_adds_to_the_pulses() {
    let d = Disturbance {
        pulses: Vec::new(),
        sines: vec![sine()],
    };
    // A quarter period past a whole number of periods (3 Hz: t = 1 + 1/12 + k/3 s), the
    // sine is cos of the phase: 0.5·(1, cos 2π/3, cos 4π/3) = (0.5, −0.25, −0.25); three
    // quarters past, the negative. The argument (up to ≈ 170 rad) is rounded: within 1e-13.
    let near = |got: Vec3, want: Vec3| (got - want).amax() < 1e-13;
    let quarter = Vec3::new(0.5, -0.25, -0.25);
    for k in 0..24 {
        let t = 1.0 + 1.0 / 12.0 + k as f64 / 3.0;
        assert!(near(d.at(t), quarter), "t = {t}: {:?}", d.at(t));
        assert!(near(d.at(t + 1.0 / 6.0), -quarter), "t = {t} + 1/6");
    }
    // Both ends are inside: at t = 1 and 9 (whole periods) the value is 0.5·sin(phase_i) =
    // (0, √3/4, −√3/4); beside them, nothing.
    let edge = Vec3::new(0.0, 3f64.sqrt() / 4.0, -(3f64.sqrt()) / 4.0);
    assert!(near(d.at(1.0), edge), "{:?}", d.at(1.0));
    assert!(near(d.at(9.0), edge), "{:?}", d.at(9.0));
    for t in [1f64.next_down(), 9f64.next_up(), 0.0, 0.5, 9.5] {
        assert_eq!(d.at(t), Vec3::zeros(), "t = {t}");
    }
    // Three phases 2π/3 apart sum to zero at every instant (to the rounding of adding each
    // phase to an argument of up to ≈ 170 rad, ulp ≈ 3e-14).
    for k in 0..800 {
        let t = 1.0 + 0.01 * k as f64 + 0.003;
        assert!(d.at(t).sum().abs() < 1e-13, "t = {t}: {:e}", d.at(t).sum());
    }
    // The standard disturbance is their sum, exactly: during joint 1's pulse at a quarter
    // period (t = 4 + 1/12 s) it is (1.5 + 0.5, −0.25, −0.25) = (2, −0.25, −0.25).
    let standard = Disturbance {
        pulses: pulses(),
        sines: vec![sine()],
    };
    let only_pulses = Disturbance {
        pulses: pulses(),
        sines: Vec::new(),
    };
    for k in 0..1100 {
        let t = 0.01 * k as f64;
        assert_eq!(standard.at(t), only_pulses.at(t) + d.at(t), "t = {t}");
    }
    let t = 4.0 + 1.0 / 12.0;
    assert!(
        near(standard.at(t), Vec3::new(2.0, -0.25, -0.25)),
        "{:?}",
        standard.at(t)
    );
}
