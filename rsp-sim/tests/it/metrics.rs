//! `MetricsAccumulator` / `Metrics` against figures computed by hand: on hand-made samples with
//! three-component errors and torques of both signs (the norm of the error vector in degrees,
//! the largest |tau_i|, the first instant of a tied maximum, the roughness), and on a closed
//! loop whose motion has a closed form (a free mass under a constant torque, tracking home:
//! |e(t)| = |tau|/m · t²/2, so the maximum and the mean over the ticks are sums by hand).

use rsp_runtime::Vec3;
use rsp_runtime::control::test_model::Toy;
use rsp_sim::{
    Disturbance, Metrics, MetricsAccumulator, Noise, Outcome, Run, Sample, Simulation, Trajectory,
};

use crate::support::{Constant, Linear, settings};

fn sample(t: f64, e_deg: [f64; 3], tau: [f64; 3]) -> Sample {
    Sample {
        t,
        e: Vec3::from(e_deg).map(f64::to_radians),
        tau: Vec3::from(tau),
        ..Sample::default()
    }
}

#[test]
fn metrics_of_hand_made_vector_samples() {
    // |e| = 0°, |(3, 4, 12)°| = 13°, |(−3, 4, −12)°| = 13° (the same squares: an exact tie,
    // the first instant kept), |(2, −2, 1)°| = 3°: max 13° at 1 ms, mean 29/4 = 7.25°.
    // |tau_i| peaks at |−5| = 5 N·m (4.9 is not more). Torque changes (−5.1, 1.2, 2), 0 and
    // (9.5, −1, −6.9): |Δτ|² = 31.45 + 0 + 138.86, roughness √(170.31 / 3) = √56.77.
    let samples = [
        sample(0.0, [0.0, 0.0, 0.0], [0.1, -0.2, 0.0]),
        sample(1e-3, [3.0, 4.0, 12.0], [-5.0, 1.0, 2.0]),
        sample(2e-3, [-3.0, 4.0, -12.0], [-5.0, 1.0, 2.0]),
        sample(3e-3, [2.0, -2.0, 1.0], [4.5, 0.0, -4.9]),
    ];
    let mut acc = MetricsAccumulator::default();
    assert_eq!(acc.metrics(), None);
    acc.add(&samples[0]);
    // One sample: its figures, no roughness; a zero error is still the maximum, at its time.
    assert_eq!(
        acc.metrics(),
        Some(Metrics {
            ticks: 1,
            max_err_deg: 0.0,
            max_err_at_s: 0.0,
            mean_err_deg: 0.0,
            peak_tau_nm: 0.2,
            roughness_nm: 0.0,
        })
    );
    samples[1..].iter().for_each(|s| acc.add(s));
    let m = acc.metrics().unwrap_or_else(|| panic!("no metrics"));
    assert_eq!(m.ticks, 4);
    assert!((m.max_err_deg - 13.0).abs() < 1e-12, "{}", m.max_err_deg);
    assert_eq!(m.max_err_at_s, 1e-3);
    assert!((m.mean_err_deg - 7.25).abs() < 1e-12, "{}", m.mean_err_deg);
    assert_eq!(m.peak_tau_nm, 5.0);
    assert!(
        (m.roughness_nm - 56.77f64.sqrt()).abs() < 1e-12,
        "{}",
        m.roughness_nm
    );
    assert_eq!(Metrics::of(&samples), Some(m));
    // A record at zero error starting at 0.5 s: the maximum is 0°, at 0.5 s (its first tick).
    let still: Vec<Sample> = (0..5)
        .map(|k| sample(0.5 + k as f64 * 1e-3, [0.0; 3], [1.0, -1.0, 0.5]))
        .collect();
    let m = Metrics::of(&still).unwrap_or_else(|| panic!("no metrics"));
    assert_eq!(
        (m.max_err_deg, m.max_err_at_s, m.peak_tau_nm),
        (0.0, 0.5, 1.0)
    );
}

#[test]
fn metrics_of_a_closed_loop_with_a_closed_form_motion() {
    // A free mass m = 0.02 under tau = (0.3, −0.4, 0) N·m from rest, the reference at home:
    // e = x = tau/m · t²/2, |tau|/m = 25 rad/s². 100 ticks of 1 ms, t_k = k ms:
    // max |e| = 12.5 · 0.099² rad at 99 ms; mean = 12.5e-6 · Σk² / 100 = 12.5e-6 · 3283.5 rad;
    // peak |tau| = 0.4 N·m; a constant torque has no roughness.
    let plant = Linear::free(0.02);
    let trajectory = Trajectory {
        ramp: 0.0,
        axes: Default::default(),
    };
    let disturbance = Disturbance::default();
    let mut controller = Constant(Vec3::new(0.3, -0.4, 0.0));
    let mut acc = MetricsAccumulator::default();
    let outcome = Simulation::new(
        &plant,
        Run::new(
            &Toy,
            &mut controller,
            (&trajectory, &disturbance),
            Noise::none(),
            settings(0.1, 4),
            None,
        ),
    )
    .run(|s| acc.add(s));
    assert_eq!(outcome, Outcome::Completed);
    let m = acc.metrics().unwrap_or_else(|| panic!("no metrics"));
    let max = (12.5 * 0.099f64.powi(2)).to_degrees();
    let mean = (12.5e-6 * 3283.5f64).to_degrees();
    assert_eq!(m.ticks, 100);
    assert!(
        (m.max_err_deg - max).abs() < 1e-12 * max,
        "{} vs {max}",
        m.max_err_deg
    );
    assert_eq!(m.max_err_at_s, 99.0 * 1e-3);
    assert!(
        (m.mean_err_deg - mean).abs() < 1e-12 * mean,
        "{} vs {mean}",
        m.mean_err_deg
    );
    assert_eq!((m.peak_tau_nm, m.roughness_nm), (0.4, 0.0));
}
