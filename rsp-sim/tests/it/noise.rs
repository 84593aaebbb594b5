//! `Noise` against its documented behaviour: a seeded generator (the same seed repeats the
//! same sequence bit for bit, a clone carries on identically, another seed differs), additive
//! (`measure(x) = x + n` with the `n` drawn at zero), and uniform within ±amplitude per
//! component, with docs/model.md §9's amplitude, the relative amplitude 1e-4 times the
//! component's peak over the run (an axis the trajectory does not move unperturbed): the
//! bound, and the moments and histogram of a uniform distribution within their sampling
//! error.

use rsp_runtime::Vec3;
use rsp_runtime::control::test_model::Toy;
use rsp_runtime::control::{Ctc, PdGains};
use rsp_sim::{Disturbance, Noise, Outcome, Run, Simulation, Sinusoid, Trajectory};

use crate::support::{bits, settings};

/// docs/model.md §9's dfpf: theta_d = 25°·s(t)·sin(2π·0.2 Hz·t), ramp 2 s.
fn dfpf() -> Trajectory {
    Trajectory {
        ramp: 2.0,
        axes: [
            vec![],
            vec![Sinusoid {
                amplitude: 25f64.to_radians(),
                frequency: 0.2,
                phase: 0.0,
            }],
            vec![],
        ],
    }
}

/// The bits of a measurement.
fn bitwise((x, xdot): (Vec3, Vec3)) -> [u64; 6] {
    let mut b = [0; 6];
    for (slot, v) in b.iter_mut().zip(x.iter().chain(xdot.iter())) {
        *slot = v.to_bits();
    }
    b
}

/// A state that changes with `k`, to measure.
fn state(k: usize) -> (Vec3, Vec3) {
    let c = k as f64 * 1e-3;
    (
        Vec3::new(c.sin(), -0.5 * c, 0.1),
        Vec3::new(c.cos(), 0.25, -c),
    )
}

#[test]
fn a_quantised_pose_is_the_noisy_pose_rounded_to_its_quantum_and_the_rates_are_not() {
    let (ax, av) = (Vec3::repeat(1e-4), Vec3::repeat(1e-3));
    let q = 0.01f64.to_radians();
    let (mut plain, mut quantised) = (Noise::new(ax, av, 7), Noise::new(ax, av, 7).quantised(q));
    let mut levels = std::collections::BTreeSet::new();
    for k in 0..1000 {
        let (x, xdot) = state(k);
        let ((px, pv), (qx, qv)) = (plain.measure(&x, &xdot), quantised.measure(&x, &xdot));
        assert_eq!(
            qv, pv,
            "draw {k}: the rates are the same draws, unquantised"
        );
        for i in 0..3 {
            let counts = qx[i] / q;
            assert!(
                (counts - counts.round()).abs() < 1e-9,
                "draw {k}: {counts} counts"
            );
            assert!((qx[i] - px[i]).abs() <= 0.5 * q * (1.0 + 1e-12), "draw {k}");
            levels.insert(counts.round() as i64);
        }
    }
    assert!(levels.len() > 100, "{} levels", levels.len());
    // A zero, negative or non-finite quantum quantises nothing.
    for none in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let (mut a, mut b) = (Noise::new(ax, av, 7), Noise::new(ax, av, 7).quantised(none));
        let (x, xdot) = state(3);
        assert_eq!(a.measure(&x, &xdot), b.measure(&x, &xdot));
    }
}

#[test]
fn noise_from_one_seed_repeats_is_additive_and_from_another_seed_differs() {
    let (ax, av) = (Vec3::new(1e-3, 2e-4, 0.0), Vec3::new(0.0, 5e-3, 1e-2));
    let draw = |noise: &mut Noise, k| {
        let (x, xdot) = state(k);
        noise.measure(&x, &xdot)
    };
    let (mut a, mut b, mut other) = (
        Noise::new(ax, av, 2024),
        Noise::new(ax, av, 2024),
        Noise::new(ax, av, 2025),
    );
    let mut zero = Noise::new(ax, av, 2024);
    for k in 0..1000 {
        let (x, xdot) = state(k);
        let (mx, mv) = draw(&mut a, k);
        // Same seed: the same numbers, to the bit.
        let (bx, bv) = draw(&mut b, k);
        assert_eq!(bitwise((mx, mv)), bitwise((bx, bv)), "draw {k}");
        // Additive: the twin's draw at zero, added to the state.
        let (nx, nv) = zero.measure(&Vec3::zeros(), &Vec3::zeros());
        assert_eq!((mx, mv), (x + nx, xdot + nv), "draw {k}");
        // A zero amplitude leaves its component exact.
        assert_eq!((mx.z, mv.x), (x.z, xdot.x));
        // Another seed: every noisy component differs.
        let (ox, ov) = draw(&mut other, k);
        assert!(
            ox.x != mx.x && ox.y != mx.y && ov.y != mv.y && ov.z != mv.z,
            "draw {k}"
        );
    }
    // A clone carries on as the original does.
    let mut clone = a.clone();
    for k in 1000..1500 {
        assert_eq!(
            bitwise(draw(&mut a, k)),
            bitwise(draw(&mut clone, k)),
            "draw {k}"
        );
    }
    // No noise measures the state as it is.
    let (x, xdot) = state(123);
    assert_eq!(Noise::none().measure(&x, &xdot), (x, xdot));

    // In a closed loop: a run is reproducible bit for bit from its seed, and another seed
    // gives another run.
    let trajectory = Trajectory {
        ramp: 0.05,
        ..dfpf()
    };
    let disturbance = Disturbance::default();
    let run = |seed| {
        let mut ctc = Ctc::new(PdGains::uniform(225.0, 225.0));
        let mut samples = Vec::new();
        let outcome = Simulation::new(
            &Toy,
            Run::new(
                &Toy,
                &mut ctc,
                (&trajectory, &disturbance),
                Noise::new(Vec3::repeat(1e-4), Vec3::repeat(1e-3), seed),
                settings(0.1, 4),
                None,
            ),
        )
        .run(|s| samples.push(bits(s)));
        assert_eq!(outcome, Outcome::Completed);
        samples
    };
    let (first, again, other) = (run(7), run(7), run(8));
    assert_eq!(first, again);
    // Both start at rest at home, but the first command is already computed from another
    // measurement.
    assert_ne!(first[0], other[0]);
}

#[test]
fn noise_is_uniform_within_the_relative_amplitude_of_the_peak() {
    // 1e-4 of dfpf's peaks over its 10 s: theta 25° and its rate 25°·2π·0.2 Hz (at 6.25 s
    // and 5 s, after the ramp); phi and psi do not move, so they are measured exactly.
    let (px, pv) = dfpf().peaks(10.0, 1e-3);
    let (ax, av) = (px * 1e-4, pv * 1e-4);
    let theta = 25f64.to_radians();
    let rate = theta * 0.4 * std::f64::consts::PI;
    assert!((ax.y - 1e-4 * theta).abs() < 1e-16, "{:e}", ax.y);
    assert!((av.y - 1e-4 * rate).abs() < 1e-16, "{:e}", av.y);
    assert_eq!([ax.x, ax.z, av.x, av.z], [0.0; 4]);
    let mut noise = Noise::new(ax, av, 2024);
    let n = 20_000;
    let draws: Vec<(Vec3, Vec3)> = (0..n)
        .map(|_| noise.measure(&Vec3::zeros(), &Vec3::zeros()))
        .collect();
    let nf = n as f64;
    for (pick, a) in [
        (
            Box::new(|d: &(Vec3, Vec3)| d.0.y) as Box<dyn Fn(&(Vec3, Vec3)) -> f64>,
            ax.y,
        ),
        (Box::new(|d: &(Vec3, Vec3)| d.1.y), av.y),
    ] {
        let v: Vec<f64> = draws.iter().map(&pick).collect();
        // Within ±a, reaching close to both ends: P(max < 0.998 a) = 0.999^20000 ≈ e^−20.
        assert!(v.iter().all(|e| e.abs() <= a));
        let (lo, hi) = v
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), e| (l.min(*e), h.max(*e)));
        assert!(lo < -0.998 * a && hi > 0.998 * a, "{lo:e} {hi:e} of ±{a:e}");
        // Mean 0 and variance a²/3, within 4 standard errors: a/√(3N) and a²·√(4/45/N).
        let mean = v.iter().sum::<f64>() / nf;
        let var = v.iter().map(|e| e * e).sum::<f64>() / nf;
        assert!(mean.abs() < 4.0 * a / (3.0 * nf).sqrt(), "mean {mean:e}");
        let var_err = (var - a * a / 3.0).abs() / (a * a * (4.0 / 45.0 / nf).sqrt());
        assert!(var_err < 4.0, "variance {var:e}: {var_err} standard errors");
        // Ten equal bins each hold N/10 within 5 standard deviations √(N·0.1·0.9).
        let mut bins = [0usize; 10];
        for e in &v {
            let bin = (((e + a) / (2.0 * a)) * 10.0).floor() as usize;
            bins[bin.min(9)] += 1;
        }
        let sd = (nf * 0.1 * 0.9).sqrt();
        for (i, count) in bins.iter().enumerate() {
            assert!(
                (*count as f64 - nf / 10.0).abs() < 5.0 * sd,
                "bin {i}: {count}"
            );
        }
    }
    // Every draw of the unmoved axes is exactly zero; the two noisy components are
    // uncorrelated (|ρ| < 4/√N).
    assert!(draws.iter().all(|(x, v)| [x.x, x.z, v.x, v.z] == [0.0; 4]));
    let rho = draws.iter().map(|(x, v)| x.y * v.y).sum::<f64>() / nf / (ax.y * av.y / 3.0);
    assert!(rho.abs() < 4.0 / nf.sqrt(), "rho {rho}");
}
