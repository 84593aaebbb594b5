//! `Trajectory` against the smooth start's polynomial s(t) = 10τ³ − 15τ⁴ + 6τ⁵,
//! τ = min(t / 2 s, 1) (docs/model.md §9), evaluated by hand at dyadic τ where every value is
//! exact, against the circumduction's sinusoids at instants where they take known values, and
//! against central finite differences with the tolerance derived from the step and a bound on
//! the trajectory's higher derivatives.

use std::f64::consts::{FRAC_PI_2, TAU};

use rsp_runtime::Vec3;
use rsp_sim::{Sinusoid, Trajectory};

fn term(amplitude: f64, frequency: f64, phase: f64) -> Sinusoid {
    Sinusoid {
        amplitude,
        frequency,
        phase,
    }
}

/// docs/model.md §9's circumduction: phi_d = 15°·s·sin(2π·0.2 t),
/// theta_d = 20°·s·sin(2π·0.2 t + π/2), psi_d = 0, ramp 2 s.
fn circumduction() -> Trajectory {
    Trajectory {
        ramp: 2.0,
        axes: [
            vec![term(15f64.to_radians(), 0.2, 0.0)],
            vec![term(20f64.to_radians(), 0.2, FRAC_PI_2)],
            vec![],
        ],
    }
}

#[test]
fn the_smooth_start_and_the_sinusoids_take_their_exact_values() {
    // One constant term, sin(0·t + π/2) = 1 exactly: x_d = s(t), xdot_d = s', xddot_d = s''.
    // By hand, with s' = 30τ²(1 − τ)²/R and s'' = 60τ(1 − 3τ + 2τ²)/R², R = 2 s:
    // τ = 1/4: s = 10/64 − 15/256 + 6/1024 = 0.103515625, s' = 270/512, s'' = 1.40625;
    // τ = 1/2: s = 1/2, s' = 0.9375, s'' = 0; τ = 3/4: s = 1 − s(1/4), s' = s'(1/4),
    // s'' = −s''(1/4); from τ = 1 on s = 1 and at rest; before t = 0 (τ clamped) at home.
    let start = Trajectory {
        ramp: 2.0,
        axes: [vec![term(1.0, 0.0, FRAC_PI_2)], vec![], vec![]],
    };
    let cases = [
        (-1.0, 0.0, 0.0, 0.0),
        (0.0, 0.0, 0.0, 0.0),
        (0.5, 0.103_515_625, 0.527_343_75, 1.406_25),
        (1.0, 0.5, 0.9375, 0.0),
        (1.5, 0.896_484_375, 0.527_343_75, -1.406_25),
        (2.0, 1.0, 0.0, 0.0),
        (3.7, 1.0, 0.0, 0.0),
    ];
    for (t, s, sd, sdd) in cases {
        let r = start.at(t);
        assert_eq!((r.x.x, r.xdot.x, r.xddot.x), (s, sd, sdd), "t = {t}");
        assert_eq!((r.x.yz(), r.xdot.yz(), r.xddot.yz()), Default::default());
    }
    // Without a ramp there is no smooth start: the sinusoid from t = 0.
    let abrupt = Trajectory {
        ramp: 0.0,
        ..start.clone()
    };
    assert_eq!(abrupt.at(0.0).x.x, 1.0);

    // The circumduction at t = 3.75 s (after the ramp), 2π·0.2·3.75 = 3π/2: phi_d = −15°,
    // theta_d = 20°·sin 2π = 0; xdot_d = (15°·w·cos 3π/2, 20°·w·cos 2π) = (0, 20°·w),
    // xddot_d = (15°·w², 0), w = 2π·0.2. Rounding of the phase (≈ 5 rad): within 1e-14.
    let c = circumduction();
    let w = TAU * 0.2;
    let (a, b) = (15f64.to_radians(), 20f64.to_radians());
    let r = c.at(3.75);
    let close = |got: Vec3, want: Vec3| (got - want).amax() < 1e-14;
    assert!(close(r.x, Vec3::new(-a, 0.0, 0.0)), "{:?}", r.x);
    assert!(close(r.xdot, Vec3::new(0.0, b * w, 0.0)), "{:?}", r.xdot);
    assert!(
        close(r.xddot, Vec3::new(a * w * w, 0.0, 0.0)),
        "{:?}",
        r.xddot
    );
    assert_eq!(r.x.z, 0.0);
    // Its peaks over the 10 s run, sampled at 1 ms (which holds the instants 6.25 s, 5 s and
    // 10 s where |sin| or |cos| = 1 after the ramp): 15° and 20°, and rates 15°·w and 20°·w
    // (the ramp's s'·f term stays below these).
    let (px, pv) = c.peaks(10.0, 1e-3);
    assert!(close(px, Vec3::new(a, b, 0.0)), "{px:?}");
    assert!(close(pv, Vec3::new(a * w, b * w, 0.0)), "{pv:?}");
}

/// Bounds `|x^(n)|`, n = 0..=4, of an axis `s(t)·Σ_k A_k sin(w_k t + p_k)` over all t, by
/// Leibniz's rule: `Σ_j C(n, j) S_j F_{n−j}`, with `F_m = Σ_k |A_k| w_k^m` and `S_j` the
/// maxima of `|s^(j)|` on [0, R]: 1, 15/(8R), 10/(√3 R²), 60/R³, 360/R⁴.
fn derivative_bounds(terms: &[Sinusoid], ramp: f64) -> [f64; 5] {
    let s = [
        1.0,
        15.0 / (8.0 * ramp),
        10.0 / (3f64.sqrt() * ramp.powi(2)),
        60.0 / ramp.powi(3),
        360.0 / ramp.powi(4),
    ];
    let f = |m: i32| -> f64 {
        terms
            .iter()
            .map(|k| k.amplitude.abs() * (TAU * k.frequency).powi(m))
            .sum()
    };
    let binomial = [
        [1.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, 1.0, 0.0, 0.0, 0.0],
        [1.0, 2.0, 1.0, 0.0, 0.0],
        [1.0, 3.0, 3.0, 1.0, 0.0],
        [1.0, 4.0, 6.0, 4.0, 1.0],
    ];
    let mut bounds = [0.0; 5];
    for (n, bound) in bounds.iter_mut().enumerate() {
        *bound = (0..=n)
            .map(|j| binomial[n][j] * s[j] * f((n - j) as i32))
            .sum();
    }
    bounds
}

#[test]
fn sums_of_sinusoids_match_central_differences_within_the_bound_from_the_step() {
    // The circumduction plus a psi of two terms, over 10 s. Central differences of step h:
    // |(g(t+h) − g(t−h))/2h − g'(t)| ≤ h²/6 · max|g'''| + rounding, for g
    // C³ on [t − h, t + h]: x_d and xdot_d are, except across t = 0 and t = R = 2 s, where
    // s''' jumps (s is C² there), so points within 2h of those are left out. The
    // rounding: 4ε·max|g|/h, times the sines' arguments, whose rounding shifts their phase.
    let mut traj = circumduction();
    traj.axes[2] = vec![
        term(5f64.to_radians(), 0.5, 0.3),
        term(-3f64.to_radians(), 1.1, -1.0),
    ];
    let h = 1e-4;
    let bounds: Vec<[f64; 5]> = traj
        .axes
        .iter()
        .map(|terms| derivative_bounds(terms, traj.ramp))
        .collect();
    let eps = f64::EPSILON;
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for k in 0..2000 {
        let t = 0.005 * k as f64 + 0.0013;
        if t < 2.0 * h || (t - traj.ramp).abs() < 2.0 * h {
            continue;
        }
        let (before, here, after) = (traj.at(t - h), traj.at(t), traj.at(t + h));
        let rate = (after.x - before.x) / (2.0 * h);
        let accel = (after.xdot - before.xdot) / (2.0 * h);
        // The sines' arguments reach 2π·1.1 Hz·t + 1 rad, each rounded to ε of that.
        let argument = TAU * 1.1 * (t + h) + 1.0;
        for (i, b) in bounds.iter().enumerate() {
            let rate_tol = h * h / 6.0 * b[3] + 4.0 * eps * (1.0 + argument) * b[0] / h;
            let accel_tol = h * h / 6.0 * b[4] + 4.0 * eps * (1.0 + argument) * b[1] / h;
            let (er, ea) = (
                (rate[i] - here.xdot[i]).abs(),
                (accel[i] - here.xddot[i]).abs(),
            );
            assert!(
                er <= rate_tol,
                "xdot axis {i} at t = {t}: {er:e} > {rate_tol:e}"
            );
            assert!(
                ea <= accel_tol,
                "xddot axis {i} at t = {t}: {ea:e} > {accel_tol:e}"
            );
            worst = worst.max(er / rate_tol).max(ea / accel_tol);
        }
        checked += 1;
    }
    assert!(checked > 1990, "{checked}");
    // The bound is not slack beyond reason: measured, the worst point uses 60 % of it.
    assert!(worst > 0.1, "{worst:e}");
    // And the derivatives are exact, not merely consistent, where they are zero: at rest at
    // t = 0 (with xddot_d), psi's terms included.
    let r = traj.at(0.0);
    assert_eq!(
        (r.x, r.xdot, r.xddot),
        (Vec3::zeros(), Vec3::zeros(), Vec3::zeros())
    );
}
