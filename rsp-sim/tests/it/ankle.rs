//! The plant-side `Ankle` in the closed loop against closed forms: a constant resistance F_r0
//! on a free mass (J_a = I) is the platform moment (0, −F_r0, 0) and decelerates theta at
//! exactly −F_r0/m; with spring, damping and Bouc–Wen hysteresis on the toy plant, each
//! sample's resistance is the ankle's law at the sample's state plus a hysteresis state z
//! that stays within its documented bound A/(β + γ), and its joint image is (0, −F_r, 0).

use rsp_runtime::Vec3;
use rsp_runtime::control::test_model::Toy;
use rsp_runtime::control::{Ctc, PdGains};
use rsp_sim::{Ankle, Disturbance, Noise, Outcome, Run, Sample, Simulation, Sinusoid, Trajectory};

use crate::support::{Constant, Linear, settings};

#[test]
fn the_ankle_resists_by_its_law_and_its_hysteresis_stays_bounded() {
    let still = Trajectory {
        ramp: 0.0,
        axes: Default::default(),
    };
    let disturbance = Disturbance::default();
    // A constant 0.1 N·m (no spring, damping or hysteresis) on a free mass m = 0.02 at rest,
    // no command: theta'' = −0.1/0.02 = −5 rad/s², theta = −2.5 t², phi and psi still.
    let constant = Ankle {
        f_r0: 0.1,
        k_df: 0.0,
        k_pf: 0.0,
        blend_deg: 2.0,
        damping: 0.0,
        hysteresis_a: 0.0,
        hysteresis_beta: 0.0,
        hysteresis_gamma: 0.0,
    };
    let plant = Linear::free(0.02);
    let mut none = Constant(Vec3::zeros());
    let mut samples: Vec<Sample> = Vec::new();
    let outcome = Simulation::new(
        &plant,
        Run::new(
            &Toy,
            &mut none,
            (&still, &disturbance),
            Noise::none(),
            settings(0.2, 4),
            Some(constant),
        ),
    )
    .run(|s| samples.push(*s));
    assert_eq!(outcome, Outcome::Completed, "{outcome:?}");
    for s in &samples {
        assert_eq!(s.resistance, 0.1);
        assert_eq!(s.external, Vec3::new(0.0, -0.1, 0.0));
        assert_eq!([s.x.x, s.x.z, s.xdot.x, s.xdot.z], [0.0; 4]);
        let (theta, rate) = (-2.5 * s.t * s.t, -5.0 * s.t);
        assert!(
            (s.x.y - theta).abs() <= 1e-12 * theta.abs(),
            "{} vs {theta}",
            s.x.y
        );
        assert!(
            (s.xdot.y - rate).abs() <= 1e-12 * rate.abs(),
            "{} vs {rate}",
            s.xdot.y
        );
    }
    // 0.199 s in: theta = −2.5 · 0.199² = −0.0990025 rad (measured: within 1.2e-15).
    assert!((samples[199].x.y + 0.099_002_5).abs() < 1e-13);

    // The toy plant tracking theta_d = 0.2 rad · sin(2π·2 Hz·t) under CTC, with an ankle of
    // two stiffnesses, damping and hysteresis A = 0.1 N·m/deg, β = γ = 0.125 /deg: bound
    // A/(β + γ) = 0.4 N·m. F_r is linear in z (`+ z`), so z = F_r − F_r(z = 0) at the sample.
    let ankle = Ankle {
        f_r0: 0.05,
        k_df: 0.01,
        k_pf: 0.03,
        blend_deg: 2.0,
        damping: 0.002,
        hysteresis_a: 0.1,
        hysteresis_beta: 0.125,
        hysteresis_gamma: 0.125,
    };
    let trajectory = Trajectory {
        ramp: 0.1,
        axes: [
            vec![],
            vec![Sinusoid {
                amplitude: 0.2,
                frequency: 2.0,
                phase: 0.0,
            }],
            vec![],
        ],
    };
    let mut ctc = Ctc::new(PdGains::uniform(225.0, 225.0));
    let mut samples: Vec<Sample> = Vec::new();
    let outcome = Simulation::new(
        &Toy,
        Run::new(
            &Toy,
            &mut ctc,
            (&trajectory, &disturbance),
            Noise::none(),
            settings(1.0, 4),
            Some(ankle),
        ),
    )
    .run(|s| samples.push(*s));
    assert_eq!(outcome, Outcome::Completed);
    let bound = 0.1 / (0.125 + 0.125);
    let mut z_range = (f64::MAX, f64::MIN);
    for s in &samples {
        assert_eq!(s.external, Vec3::new(0.0, -s.resistance, 0.0));
        let z = s.resistance - ankle.torque(s.x.y, s.xdot.y, 0.0);
        assert!(z.abs() <= bound + 1e-12, "z = {z} at {}", s.t);
        z_range = (z_range.0.min(z), z_range.1.max(z));
    }
    // Starts at zero and swings over most of ±0.4 N·m as theta swings over ±11°.
    assert_eq!(samples[0].resistance, ankle.torque(0.0, 0.0, 0.0));
    assert!(z_range.0 < -0.3 && z_range.1 > 0.3, "{z_range:?}");
}
