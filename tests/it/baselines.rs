//! CasADi's own C (the benchmark baseline) computes what the emitted Rust computes: every
//! output of `ik`, `terms` and `terms_direct`, baked and parametric, matched by the name
//! CasADi's C reports for it (`<function>_name_out`), at 500 seeded workspace states; and
//! the same C compiled with `-march=native` agrees with both to rounding.

use rsp_test_support as common;

use rsp_baselines::casadi::{Build, Function, Which};
use rsp_model::shipped::{ankle_3rcc as baked, ankle_3rcc_parametric as parametric};

/// The bound on every output's normwise relative error `|a − b|_max / |b|_max`. Measured:
/// 0 for all 54 outputs, the same bits, since both evaluate the same graph in the same
/// order in IEEE arithmetic, and on x86-64 the baseline target has no fused multiply-add
/// for gcc to contract into. Elsewhere gcc may contract `a · b + c` (its default
/// `-ffp-contract=fast`), so there the bound is a rounding-level one.
const BOUND: f64 = if cfg!(target_arch = "x86_64") {
    0.0
} else {
    1e-13
};

/// The outputs of an emitted function, each with its name.
macro_rules! named {
    ($o:expr, $($field:ident),*) => {
        [$((stringify!($field), &$o.$field[..])),*]
    };
}

/// Worst relative error of each output, by name.
#[derive(Default)]
struct Worst(Vec<(String, f64)>);

impl Worst {
    /// Compares every output of `casadi` with the Rust output of the same name, and
    /// requires that both have the same names.
    fn compare(&mut self, label: &str, casadi: &[(&str, &[f64])], rust: &[(&str, &[f64])]) {
        let mut names: Vec<&str> = casadi.iter().map(|(n, _)| *n).collect();
        let mut rust_names: Vec<&str> = rust.iter().map(|(n, _)| *n).collect();
        names.sort_unstable();
        rust_names.sort_unstable();
        assert_eq!(names, rust_names, "{label}: the outputs differ");
        for (name, c) in casadi {
            let Some((_, r)) = rust.iter().find(|(n, _)| n == name) else {
                unreachable!("the names are equal")
            };
            assert_eq!(c.len(), r.len(), "{label}.{name}");
            let scale = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let diff = c
                .iter()
                .zip(*r)
                .fold(0.0f64, |m, (u, v)| m.max((u - v).abs()));
            let e = diff / scale.max(f64::MIN_POSITIVE);
            let key = format!("{label}.{name}");
            match self.0.iter_mut().find(|(n, _)| *n == key) {
                Some((_, w)) => *w = w.max(e),
                None => self.0.push((key, e)),
            }
        }
    }
}

/// Every function CasADi's C has, in one order.
const ALL: [Which; 6] = [
    Which::Ik,
    Which::Terms,
    Which::TermsDirect,
    Which::ParametricIk,
    Which::ParametricTerms,
    Which::ParametricTermsDirect,
];

/// The bound on the normwise relative difference between the `-march=native` build and the
/// baseline one (and so from the emitted Rust, which has the baseline's bits on x86-64, see
/// [`BOUND`]). Measured on an AVX-512 machine with gcc 12, which contracts `a · b + c` into
/// fused multiply-adds by default (2,565 of them in the native object): 1.3e-14 at worst over
/// the 54 outputs at 500 states (`terms`' `hdot_xdot`), 3.6e-15 for `c_xdot`, ≤ 1.3e-15 for
/// the rest; the bound is about four times the worst. Not zero, because each contraction
/// skips one rounding and the graphs' long chains carry the differences along.
const NATIVE_BOUND: f64 = 5e-14;

#[test]
fn the_native_build_of_casadi_c_agrees_with_the_baseline_build_to_rounding() {
    let p = common::default_model().params().to_vector();
    let mut baseline = ALL.map(Function::new);
    // Built and run on the same machine, so the CPU has the build machine's features.
    let mut native = ALL.map(|w| Function::compiled(w, Build::Native).unwrap());
    assert!(native.iter().all(|f| f.build() == Build::Native));
    let mut rng = common::rng(51);
    let mut worst = Worst::default();
    for _ in 0..500 {
        let (x, xdot): ([f64; 3], [f64; 3]) = (
            common::random_pose(&mut rng).into(),
            common::random_rate(&mut rng, 2.0).into(),
        );
        for ((which, b), n) in ALL.iter().zip(&mut baseline).zip(&mut native) {
            let inputs: Vec<&[f64]> = match which {
                Which::Ik => vec![&x],
                Which::Terms | Which::TermsDirect => vec![&x, &xdot],
                Which::ParametricIk => vec![&x, &p],
                Which::ParametricTerms | Which::ParametricTermsDirect => vec![&x, &xdot, &p],
            };
            let label = format!("{which:?}");
            worst.compare(&label, &n.call_named(&inputs), &b.call_named(&inputs));
        }
    }
    assert_eq!(worst.0.len(), 54, "six functions of nine outputs each");
    for (name, e) in &worst.0 {
        eprintln!("{name:>36}: {e:.2e}");
    }
    for (name, e) in &worst.0 {
        assert!(
            *e <= NATIVE_BOUND,
            "{name}: CasADi's C -march=native and baseline differ by {e:e}"
        );
    }
}

#[test]
fn every_casadi_c_output_matches_the_emitted_rust_of_the_same_name() {
    let p = common::default_model().params().to_vector();
    let mut c = ALL.map(Function::new);
    let mut rng = common::rng(50);
    let mut worst = Worst::default();
    for _ in 0..500 {
        let (x, xdot): ([f64; 3], [f64; 3]) = (
            common::random_pose(&mut rng).into(),
            common::random_rate(&mut rng, 2.0).into(),
        );
        macro_rules! ik {
            ($o:expr) => {
                named!(
                    $o,
                    theta,
                    beta,
                    e,
                    j_a,
                    j_sigma,
                    j_p,
                    reach_excess,
                    j_theta,
                    j_x
                )
            };
        }
        macro_rules! terms {
            ($o:expr) => {
                named!(
                    $o,
                    h,
                    c_xdot,
                    g,
                    hdot_xdot,
                    j_sigma,
                    j_a,
                    reach_excess,
                    j_theta,
                    j_x
                )
            };
        }
        let [ik_c, terms_c, direct_c, p_ik_c, p_terms_c, p_direct_c] = &mut c;
        let (ik, terms, direct) = (
            baked::ik(&x),
            baked::terms(&x, &xdot),
            baked::terms_direct(&x, &xdot),
        );
        worst.compare("ik", &ik_c.call_named(&[&x]), &ik!(ik));
        let rust = terms!(terms);
        worst.compare("terms", &terms_c.call_named(&[&x, &xdot]), &rust);
        let rust = terms!(direct);
        worst.compare("terms_direct", &direct_c.call_named(&[&x, &xdot]), &rust);
        let (ik, terms, direct) = (
            parametric::ik(&x, &p),
            parametric::terms(&x, &xdot, &p),
            parametric::terms_direct(&x, &xdot, &p),
        );
        worst.compare("parametric ik", &p_ik_c.call_named(&[&x, &p]), &ik!(ik));
        let rust = terms!(terms);
        let named = p_terms_c.call_named(&[&x, &xdot, &p]);
        worst.compare("parametric terms", &named, &rust);
        let rust = terms!(direct);
        let named = p_direct_c.call_named(&[&x, &xdot, &p]);
        worst.compare("parametric terms_direct", &named, &rust);
    }
    assert_eq!(worst.0.len(), 54, "six functions of nine outputs each");
    for (name, e) in &worst.0 {
        eprintln!("{name:>36}: {e:.2e}");
    }
    for (name, e) in &worst.0 {
        assert!(
            *e <= BOUND,
            "{name}: CasADi's C and the emitted Rust differ by {e:e}"
        );
    }
}
