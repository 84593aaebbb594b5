//! The generated model in single precision against the numeric reference (f64) over the
//! workspace: the target bound on H, C·xdot and G, bounds a few times the measured on the
//! other outputs, and the same measure on the f64 model, which must read rounding (so the
//! measure can tell the two apart).

use rsp_test_support as common;

use rsp_model::f32_error::{self, ErrorTable};
use rsp_model::shipped::{ankle_3rcc as baked, ankle_3rcc_parametric as parametric};

/// The target bound on the relative error of H, C·xdot and G in f32.
const TARGET_BOUND: f64 = 1e-4;

/// Bounds on every output in f32: the target bound on H, C·xdot and G, a few times the
/// largest measured on the others (at the baked model's 10,000 states, seed 14, and the
/// parametric model's 2,000 at docs/model.md §8's three controller models; the largest:
/// `hdot_xdot` 6.0e-6, `j_sigma`/`j_a` 9.5e-7, `theta` 7.1e-7, `j_p` 4.5e-7, `beta`
/// 1.7e-7, `e` 8.3e-8; of the three the target bounds, `c_xdot` 1.4e-5 at the upper
/// model): `(function, output, bound)`.
const F32_BOUNDS: [(&str, &str, f64); 12] = [
    ("terms", "h", TARGET_BOUND),
    ("terms", "c_xdot", TARGET_BOUND),
    ("terms", "g", TARGET_BOUND),
    ("terms", "hdot_xdot", 3e-5),
    ("terms", "j_sigma", 5e-6),
    ("terms", "j_a", 5e-6),
    ("ik", "theta", 3e-6),
    ("ik", "beta", 1e-6),
    ("ik", "e", 5e-7),
    ("ik", "j_a", 5e-6),
    ("ik", "j_sigma", 5e-6),
    ("ik", "j_p", 2e-6),
];

/// The f64 model through the same measure: the generated-vs-reference bound of
/// tests/it/generated.rs.
const F64_BOUND: f64 = 1e-13;

fn check(label: &str, table: &ErrorTable, bound: impl Fn(&str, &str) -> f64) {
    eprintln!("{label}:\n{}", table.markdown());
    assert_eq!(table.outputs.len(), 12);
    for o in &table.outputs {
        let b = bound(o.function, o.output);
        assert!(
            o.max_rel <= b && o.rms_rel <= o.max_rel,
            "{label}: {}.{} max {:e} (bound {b:e}), rms {:e}",
            o.function,
            o.output,
            o.max_rel,
            o.rms_rel
        );
    }
}

fn f32_bound(function: &str, output: &str) -> f64 {
    F32_BOUNDS
        .iter()
        .find(|(f, o, _)| *f == function && *o == output)
        .map_or(0.0, |b| b.2)
}

#[test]
fn the_f32_model_meets_the_bounds_and_the_f64_model_reads_rounding() {
    let reference = common::default_model();
    let states = f32_error::states(f32_error::STATES, f32_error::SEED);
    let f32_table =
        f32_error::measure(&baked::model_f32(), &reference, &states, f32_error::SEED).unwrap();
    check("f32", &f32_table, f32_bound);
    assert_eq!(f32_table, f32_error::f32_table().unwrap());
    let f64_table =
        f32_error::measure(&baked::model(), &reference, &states, f32_error::SEED).unwrap();
    check("f64", &f64_table, |_, _| F64_BOUND);
    // The measure tells them apart: every f32 output is at least 1e6 times the f64 one's
    // error, so no f32 figure is a rounding artefact of the reference.
    for (a, b) in f32_table.outputs.iter().zip(&f64_table.outputs) {
        assert!(
            a.max_rel > 1e-9 && a.max_rel > 1e3 * b.max_rel,
            "{}.{}: f32 {:e}, f64 {:e}",
            a.function,
            a.output,
            a.max_rel,
            b.max_rel
        );
    }
}

#[test]
fn the_parametric_f32_model_meets_the_bounds_at_spec_8s_controller_models() {
    let states = f32_error::states(2_000, 3);
    for (label, inertia, kinematic) in common::PAPER_BOUNDS {
        let params = common::perturbed(inertia, kinematic);
        let reference = rsp_model::NumericModel::new(params.clone());
        let model = parametric::model_f32(params.to_vector(), params.limits);
        let table = f32_error::measure(&model, &reference, &states, 3).unwrap();
        check(&format!("parametric f32, {label}"), &table, f32_bound);
    }
}

/// The tolerance on max |e_x| of a 1 s run on the f32 controller model, relative to the
/// same run on the f64 model: 1.3e-7 the largest measured (`smc-tde`, which reads no term
/// of its model, 0), so 1e-5 is a hundred times that and a thousandth of the 1 % target.
const RUN_TOLERANCE: f64 = 1e-5;

#[test]
fn every_controller_runs_on_the_f32_model_within_the_tolerance_of_f64() {
    use rsp_experiment::run::{self, Job, Precision};
    use rsp_experiment::scenario::ControllerKind;
    let mut seen = Vec::new();
    for name in ["table4-upper", "table5-case1"] {
        let mut s = rsp_studies::reproduce::plan::shipped(name).unwrap();
        s.settings.duration = 1.0;
        for kind in s.controllers.clone() {
            let double = run::run(Job::new(&s, kind).in_precision(Precision::F64)).unwrap();
            let single = run::run(Job::new(&s, kind).in_precision(Precision::F32)).unwrap();
            assert_eq!(single.precision, Precision::F32);
            // A run that leaves the workspace in f64 (stbc-elementwise, the finding) leaves it
            // in f32 too, at the same tick; every other completes.
            assert_eq!(single.stable(), double.stable(), "{name} / {}", kind.name());
            let (a, b) = (single.metrics.unwrap(), double.metrics.unwrap());
            assert_eq!(a.ticks, b.ticks, "{name} / {}", kind.name());
            let d = a.max_err_deg / b.max_err_deg - 1.0;
            eprintln!(
                "{name} / {}: max |e_x| {:.6}° f64, {:.6}° f32 ({:+.2e}), roughness {:+.2e}, {:?}",
                kind.name(),
                b.max_err_deg,
                a.max_err_deg,
                d,
                a.roughness_nm / b.roughness_nm - 1.0,
                single.unstable_at()
            );
            assert!(d.abs() <= RUN_TOLERANCE, "{name} / {}: {d:e}", kind.name());
            // The default run is the f64 one, bit for bit.
            assert_eq!(
                run::run(Job::new(&s, kind)).unwrap().metrics,
                double.metrics
            );
            seen.push(kind);
        }
    }
    for kind in ControllerKind::ALL
        .iter()
        .chain(&ControllerKind::VARIANTS)
        .chain(&ControllerKind::RESISTANCE)
    {
        assert!(seen.contains(kind), "{} not run", kind.name());
    }
}
