//! Closed-loop runs: reproducible bit for bit, instability reported (never a panic), the
//! shipped Table IV scenarios stable for the paper's four controllers, the element-wise
//! reading of the STBC unstable as docs/model.md §8 measured, and memory bounded by the trace.

use crate::load;
use rsp_experiment::results;
use rsp_experiment::run::{self, Job};
use rsp_experiment::scenario::{self, ControllerKind};
use rsp_sim::{Instability, Outcome};

fn run(s: &scenario::Scenario, k: ControllerKind) -> run::RunResult {
    run::run(Job::new(s, k)).unwrap()
}

#[test]
fn a_fixed_seed_gives_bit_for_bit_identical_runs() {
    let s = load("table4-upper");
    for kind in [ControllerKind::Stbc, ControllerKind::SmcTde] {
        let (a, b) = (run(&s, kind), run(&s, kind));
        assert_eq!(a.trace.len(), 10_000);
        assert!(a.trace == b.trace, "{}", kind.name());
        assert_eq!(
            results::result_json(&a).to_string(),
            results::result_json(&b).to_string()
        );
    }
    // Another seed gives other noise.
    let other = s.variant(|f| f.noise.seed += 1).unwrap();
    let (a, c) = (
        run(&s, ControllerKind::Stbc),
        run(&other, ControllerKind::Stbc),
    );
    assert!(a.trace != c.trace);
}

#[test]
fn a_samples_measurement_is_the_true_state_with_the_scenarios_noise_and_quantum() {
    let s = load("table4-upper")
        .variant(|f| f.noise.quantum_deg = 0.01)
        .unwrap();
    let r = run(&s, ControllerKind::Ctc);
    let q = 0.01f64.to_radians();
    let (peak_x, peak_xdot) = s.trajectory.peaks(s.settings.duration, s.settings.period);
    let (ax, av) = (peak_x * s.noise.relative, peak_xdot * s.noise.relative);
    assert!(s.noise.relative > 0.0);
    for sample in &r.trace {
        let m = sample.measured;
        assert_eq!(m.t, sample.t);
        for i in 0..3 {
            let counts = m.x[i] / q;
            assert!((counts - counts.round()).abs() < 1e-9, "t = {}", sample.t);
            assert!((m.x[i] - sample.x[i]).abs() <= ax[i] + 0.5 * q + 1e-15);
            assert!((m.xdot[i] - sample.xdot[i]).abs() <= av[i] * (1.0 + 1e-12));
        }
    }
}

/// A regression check, not a truth: the paper's Table IV claim (all four stable, the
/// element-wise reading not, docs/model.md §8) with the gains this project chose (`docs/controllers.md`),
/// pinned so that a change that moves it is seen.
#[test]
fn regression_table_iv_runs_of_the_four_controllers_are_stable_and_the_elementwise_reading_is_not()
{
    for name in ["table4-upper", "table4-lower", "table4-disturbance"] {
        let s = load(name);
        for k in ControllerKind::ALL {
            let r = run(&s, k);
            let m = r.metrics.unwrap();
            eprintln!(
                "{name} / {}: max |e_x| {:.4}°, roughness {:.4} N·m",
                k.name(),
                m.max_err_deg,
                m.roughness_nm
            );
            assert!(r.stable(), "{name} / {}: {:?}", k.name(), r.outcome);
        }
        // docs/model.md §8: the element-wise reading leaves the workspace within 0.6-1.8 s.
        let e = run(&s, ControllerKind::StbcElementwise);
        let t = e
            .unstable_at()
            .expect("the element-wise reading stayed stable");
        eprintln!("{name} / stbc-elementwise: unstable at {t:.3} s");
        assert!(t < 3.0, "{name}: {t}");
    }
}

#[test]
fn a_run_that_cannot_hold_the_platform_ends_as_unstable() {
    // Actuators limited to 0.05 N·m cannot hold the platform against gravity
    // (about 0.56 N·m per joint at home): it falls out of the workspace.
    let s = load("ideal-dfpf")
        .variant(|f| f.torque_limit_nm = Some(0.05))
        .unwrap();
    let r = run(&s, ControllerKind::Ctc);
    match r.outcome {
        Outcome::Unstable { t, reason, .. } => {
            assert!(t > 0.0 && t < 2.0, "{t}");
            eprintln!("torque-starved: unstable at {t:.3} s, {reason:?}");
            assert!(
                matches!(reason, Instability::LeftWorkspace { .. }),
                "{reason:?}"
            );
        }
        Outcome::Completed => panic!("a torque-starved run completed"),
    }
    assert!(!r.stable() && r.unstable_at().is_some());
    let json = results::result_json(&r);
    assert_eq!(json["stable"], false);
    assert!(json["unstable_at_s"].as_f64().is_some());
    let ticks = (r.unstable_at().unwrap() / 1e-3).round() as usize;
    assert_eq!(r.trace.len(), ticks);
    assert_eq!(r.metrics.unwrap().ticks, ticks);
}

#[test]
fn a_run_that_completes_no_tick_has_no_figures() {
    // Noise of the signal's own peak on a trajectory whose pose peaks near the workspace
    // edge throws the first measurement far off; whatever happens, an empty run reports
    // no numbers rather than zeros.
    let s = load("table4-upper")
        .variant(|f| f.noise.relative_amplitude = 1.0)
        .unwrap();
    for k in ControllerKind::ALL {
        let r = run(&s, k);
        match &r.metrics {
            None => {
                assert!(!r.stable());
                assert!(results::result_json(&r)["max_err_deg"].is_null());
                assert!(results::outcome(&r).starts_with("no tick completed"));
            }
            Some(m) => assert!(m.ticks > 0 && m.max_err_deg.is_finite()),
        }
    }
}

/// A regression check, not a truth: the tracking errors of the gains this project chose,
/// in the ideal case.
#[test]
fn regression_in_the_ideal_case_the_controllers_perform_alike() {
    // Exact model, no noise: the model-based laws track to a few thousandths of a degree.
    // SMC + TDE knows no model: its first tick has no estimate (N_hat = 0), so the
    // platform sags under gravity until the delayed estimate catches up (its max error,
    // early), and its small Mbar = 0.08·Ĥ(home) makes the estimate a lag of about 12 ms,
    // which leaves a few hundredths of a degree while it tracks.
    let s = load("ideal-dfpf");
    for k in ControllerKind::ALL {
        let r = run(&s, k);
        assert!(r.stable());
        let m = r.metrics.unwrap();
        let after_start = r
            .trace
            .iter()
            .filter(|x| x.t >= 0.5)
            .map(|x| x.e.norm().to_degrees())
            .fold(0.0, f64::max);
        eprintln!(
            "{}: max |e_x| {:.4}° at {:.3} s, {after_start:.4}° after 0.5 s",
            k.name(),
            m.max_err_deg,
            m.max_err_at_s
        );
        if k == ControllerKind::SmcTde {
            assert!(m.max_err_at_s < 0.1 && m.max_err_deg < 0.2, "{m:?}");
            assert!(after_start < 0.1, "{after_start}");
        } else {
            assert!(m.max_err_deg < 0.005, "{}: {}", k.name(), m.max_err_deg);
        }
    }
}

#[test]
fn a_long_run_keeps_a_bounded_trace_and_streams_every_sample() {
    // 60 s at 1 kHz: 60,000 ticks streamed, 20,000 kept for the figures.
    let s = load("ideal-dfpf").variant(|f| f.duration_s = 60.0).unwrap();
    let mut streamed = 0usize;
    let r = run::run_observed(Job::new(&s, ControllerKind::Ctc), |_| streamed += 1).unwrap();
    assert!(r.stable());
    assert_eq!(streamed, 60_000);
    assert_eq!(r.trace_stride, 3);
    assert_eq!(r.trace.len(), 20_000);
    assert_eq!(r.metrics.unwrap().ticks, 60_000);
}

#[test]
fn the_pose_only_measurement_differences_the_pose() {
    // Without noise the differenced rate lags the true one by half a tick: the runs track
    // as well as with measured rates, to within a small fraction of the error.
    let ideal = load("ideal-dfpf");
    let pose_only = ideal
        .variant(|f| f.measurement = scenario::schema::Measurement::PoseOnly)
        .unwrap();
    for k in [ControllerKind::Ctc, ControllerKind::Stbc] {
        let (a, b) = (run(&ideal, k), run(&pose_only, k));
        let (ea, eb) = (
            a.metrics.unwrap().max_err_deg,
            b.metrics.unwrap().max_err_deg,
        );
        assert!(
            b.stable() && (ea - eb).abs() < 0.05,
            "{}: {ea} vs {eb}",
            k.name()
        );
        assert!(a.trace != b.trace);
    }
}

/// The plant on three paths, the same runs to rounding, with and without the ankle: the
/// generated `forward_dynamics` graph against the reference formulation (the full bundle
/// and LU solves at every RK4 stage), and the batch plant every
/// run uses (its fused multiply-adds and polynomials) against the graph.
#[test]
fn the_plant_paths_run_the_same_trajectories_to_rounding() {
    use run::PlantPath;
    for (path, against) in [
        (PlantPath::Graph, PlantPath::ThroughTerms),
        (PlantPath::Batch, PlantPath::Graph),
    ] {
        for (name, kind) in [
            ("table4-upper", ControllerKind::Stbc),
            ("table5-case4", ControllerKind::CtcRlpm),
        ] {
            let s = load(name);
            let one = run::run_on(path, Job::new(&s, kind), run::unobserved()).unwrap();
            let other = run::run_on(against, Job::new(&s, kind), run::unobserved()).unwrap();
            assert!(one.stable() && other.stable(), "{name}");
            assert_eq!(one.trace.len(), other.trace.len());
            let (mut dx, mut dxdot, mut dtau, mut dext) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for (a, b) in one.trace.iter().zip(&other.trace) {
                dx = dx.max((a.x - b.x).amax());
                dxdot = dxdot.max((a.xdot - b.xdot).amax());
                dtau = dtau.max((a.tau - b.tau).amax());
                dext = dext.max((a.external - b.external).amax());
            }
            let what = format!("{name}, {}, {path:?} vs {against:?}", kind.name());
            eprintln!(
                "{what}: max |Δx| {dx:.1e} rad, |Δxdot| {dxdot:.1e} rad/s, |Δtau| {dtau:.1e} N·m, |Δtau_ext| {dext:.1e} N·m"
            );
            let (a, b) = (one.metrics.unwrap(), other.metrics.unwrap());
            let dmean = (a.mean_err_deg - b.mean_err_deg).abs() / b.mean_err_deg;
            let dmax = (a.max_err_deg - b.max_err_deg).abs() / b.max_err_deg;
            eprintln!(
                "{what}: relative differences of the mean error {dmean:.1e}, of the max {dmax:.1e}"
            );
            // Bounds a few times the largest measured over the 10 s: |Δx| ≤ 1.1e-16 rad,
            // |Δxdot| ≤ 7.2e-16 rad/s, |Δtau| ≤ 2.4e-14 N·m, |Δtau_ext| ≤ 4.4e-15 N·m, and
            // the errors' mean and max differ by ≤ 3.6e-15 relative (table5-case4's mean,
            // graph vs LU, with the LPM in SI units).
            assert!(dx < 1e-15 && dxdot < 5e-15, "{what}: {dx:e} {dxdot:e}");
            assert!(dtau < 2e-13 && dext < 5e-14, "{what}: {dtau:e} {dext:e}");
            assert!(dmean < 2e-14 && dmax < 2e-14, "{what}: {dmean:e} {dmax:e}");
        }
    }
}
