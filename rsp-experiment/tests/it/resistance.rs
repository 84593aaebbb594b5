//! Table V: the ankle's resistance, the LPM alone and the RLPM (LPM and momentum observer).

use rsp_test_support as common;

use rsp_experiment::run::{self, Job};
use rsp_experiment::scenario::{self, ControllerKind};

fn case(n: usize) -> scenario::Scenario {
    scenario::load(common::root().join(format!("scenarios/table5-case{n}.toml"))).unwrap()
}

/// A regression check, not a truth: Table V's claim with the observer gain and the ankle
/// this project chose.
#[test]
fn regression_the_observer_tracks_the_residual_and_the_rlpm_keeps_the_error_under_0_6_degrees() {
    for n in 1..=4 {
        let s = case(n);
        let rlpm = run::run(Job::new(&s, ControllerKind::StbcRlpm)).unwrap();
        let lpm = run::run(Job::new(&s, ControllerKind::StbcLpm)).unwrap();
        assert!(rlpm.stable(), "case {n}");
        let tracking = rlpm.observer.unwrap();
        let (rms, peak) = (tracking.rms_nm, tracking.peak_residual_nm);
        let (rlpm_err, lpm_err) = (
            rlpm.metrics.unwrap().max_err_deg,
            lpm.metrics.unwrap().max_err_deg,
        );
        eprintln!(
            "case {n}: observer RMS error {rms:.4} N·m = {:.2} % of the residual's peak {peak:.3} N·m; \
             max |e_x| stbc+rlpm {:.3}°, stbc+lpm {:.3}° ({})",
            100.0 * rms / peak,
            rlpm_err,
            lpm_err,
            if lpm.stable() { "stable" } else { "unstable" }
        );
        assert!(rms < 0.1 * peak, "case {n}: {rms} vs {peak}");
        assert!(rlpm_err < 0.6, "case {n}: {rlpm_err}");
        // The observer is what the LPM lacks.
        assert!(rlpm_err < lpm_err);
    }
}

/// A regression check, not a truth: the ankle model's parameters are this project's fit.
#[test]
fn regression_the_actual_ankle_is_close_to_case_1_and_shows_hysteresis() {
    let s = case(1);
    let r = run::run(Job::new(&s, ControllerKind::StbcRlpm)).unwrap();
    assert_eq!(r.trace_stride, 1);
    let (lpm, _) = s.lpm.unwrap();
    let after: Vec<_> = r.trace.iter().filter(|x| x.t >= 2.0).collect();
    // Case 1's linear model stays within 0.8 N·m of the actual ankle (7.5 % of the swing of
    // about 10.8 N·m over ±25°): the offset of the smooth blend plus the hysteresis.
    let worst = after
        .iter()
        .map(|x| (x.resistance - lpm.torque(x.x.y)).abs())
        .fold(0.0, f64::max);
    let range = after
        .iter()
        .map(|x| x.resistance)
        .fold(f64::NEG_INFINITY, f64::max)
        - after
            .iter()
            .map(|x| x.resistance)
            .fold(f64::INFINITY, f64::min);
    assert!(worst < 0.8 && range > 8.0, "{worst} of {range}");
    // Hysteresis: at the same angle, the torque differs between going up and coming down.
    let near_zero = |up: bool| {
        after
            .iter()
            .filter(|x| x.x.y.abs() < 0.2f64.to_radians() && (x.xdot.y > 0.0) == up)
            .map(|x| x.resistance)
            .sum::<f64>()
    };
    let (up, down) = (near_zero(true), near_zero(false));
    assert!(up != 0.0 && down != 0.0);
    let counts = |up: bool| {
        after
            .iter()
            .filter(|x| x.x.y.abs() < 0.2f64.to_radians() && (x.xdot.y > 0.0) == up)
            .count() as f64
    };
    assert!(
        up / counts(true) - down / counts(false) > 0.3,
        "loop width at 0°"
    );
}

#[test]
fn results_name_the_table_v_runs() {
    let s = case(2);
    let r = run::run(Job::new(&s, ControllerKind::CtcRlpm)).unwrap();
    let json = rsp_experiment::results::result_json(&r);
    assert_eq!(json["scenario"], "table5-case2");
    assert_eq!(json["controller"], "ctc+rlpm");
}

#[test]
fn compensated_controllers_need_an_lpm() {
    let text = std::fs::read_to_string(common::root().join("scenarios/table5-case1.toml")).unwrap();
    let cut = &text[..text.find("# Table V, case 1.").unwrap()];
    let e = scenario::parse(cut, "x.toml", &common::root())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`lpm`: controller `stbc+lpm` needs an [lpm] table"),
        "{e}"
    );
}
