//! Side by side, on one seeded set of workspace states: the bundle `terms(x, xdot)` and
//! `ik(x)` as emitted Rust (baked and parametric, and baked in `f32`), the numeric reference
//! and CasADi's own C (compiled for the baseline target and with `-march=native`); the
//! direct transcription; one STBC tick, the same along a path alone and behind the safety
//! supervisor, one observer tick and one 10 s simulation; and
//! `batch`, throughput per state of `terms` and `ik` over 4,000 seeded states through
//! `rsp_runtime::batch` at each lane width this CPU runs, beside the scalar loop and CasADi's
//! C over the same states.
//! `rspm bench` prints the same comparisons as ratios.

use criterion::measurement::WallTime;
use criterion::{
    BenchmarkGroup, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main,
};
use rsp_baselines::casadi::{Build, Function, Which};
use rsp_experiment::run::Job;
use rsp_experiment::scenario::ControllerKind;
use rsp_model::bench_inputs::Soa;
use rsp_model::shipped::{ankle_3rcc as baked, ankle_3rcc_parametric as parametric};
use rsp_runtime::batch::{Kernel, Width};
use rsp_runtime::control::Stbc;
use rsp_runtime::resistance::MomentumObserver;
use rsp_runtime::safety::{Settings, Supervisor};
use rsp_runtime::{Model, Vec3};
use std::hint::black_box;

fn states() -> Vec<([f64; 3], [f64; 3])> {
    rsp_model::bench_inputs::states()
}

fn numeric() -> rsp_model::NumericModel {
    rsp_model::NumericModel::new(rsp_model::model_file::load_default().unwrap())
}

fn bundle(c: &mut Criterion) {
    let s = states();
    let p = numeric().params().to_vector();
    let n = numeric();
    let mut g = c.benchmark_group("bundle");
    let mut i = 0usize;
    let mut next = || {
        i = (i + 1) % s.len();
        s[i]
    };
    g.bench_function("generated", |b| {
        b.iter(|| {
            let (x, v) = next();
            black_box(baked::terms(black_box(&x), black_box(&v)))
        })
    });
    g.bench_function("generated_parametric", |b| {
        b.iter(|| {
            let (x, v) = next();
            black_box(parametric::terms(black_box(&x), black_box(&v), &p))
        })
    });
    let s32: Vec<_> = s.iter().map(rsp_model::bench_inputs::in_f32).collect();
    let mut j = 0usize;
    g.bench_function("generated_f32", |b| {
        b.iter(|| {
            j = (j + 1) % s32.len();
            let (x, v) = s32[j];
            black_box(baked::terms(black_box(&x), black_box(&v)))
        })
    });
    g.bench_function("numeric", |b| {
        b.iter(|| {
            let (x, v) = next();
            let _ = black_box(n.terms(&Vec3::from(black_box(x)), &Vec3::from(v)));
        })
    });
    let mut f = Function::new(Which::Terms);
    g.bench_function("casadi_c", |b| {
        b.iter(|| {
            let (x, v) = next();
            black_box(f.call(&[black_box(&x), &v])[0][0])
        })
    });
    let mut f = Function::compiled(Which::Terms, Build::Native).unwrap();
    g.bench_function("casadi_c_native", |b| {
        b.iter(|| {
            let (x, v) = next();
            black_box(f.call(&[black_box(&x), &v])[0][0])
        })
    });
    let mut fp = Function::new(Which::ParametricTerms);
    g.bench_function("casadi_c_parametric", |b| {
        b.iter(|| {
            let (x, v) = next();
            black_box(fp.call(&[black_box(&x), &v, &p])[0][0])
        })
    });
    g.bench_function("generated_direct", |b| {
        b.iter(|| {
            let (x, v) = next();
            black_box(baked::terms_direct(black_box(&x), black_box(&v)))
        })
    });
    let mut fd = Function::new(Which::TermsDirect);
    g.bench_function("casadi_c_direct", |b| {
        b.iter(|| {
            let (x, v) = next();
            black_box(fd.call(&[black_box(&x), &v])[0][0])
        })
    });
    g.finish();
}

fn ik(c: &mut Criterion) {
    let s = states();
    let p = numeric().params().to_vector();
    let n = numeric();
    let mut g = c.benchmark_group("ik_jacobians");
    let mut i = 0usize;
    let mut next = || {
        i = (i + 1) % s.len();
        s[i].0
    };
    g.bench_function("generated", |b| {
        b.iter(|| black_box(baked::ik(black_box(&next()))))
    });
    g.bench_function("generated_parametric", |b| {
        b.iter(|| black_box(parametric::ik(black_box(&next()), &p)))
    });
    let s32: Vec<_> = s
        .iter()
        .map(|s| rsp_model::bench_inputs::in_f32(s).0)
        .collect();
    let mut j = 0usize;
    g.bench_function("generated_f32", |b| {
        b.iter(|| {
            j = (j + 1) % s32.len();
            black_box(baked::ik(black_box(&s32[j])))
        })
    });
    g.bench_function("numeric", |b| {
        b.iter(|| {
            let _ = black_box(n.kinematics(&Vec3::from(black_box(next()))));
        })
    });
    let mut f = Function::new(Which::Ik);
    g.bench_function("casadi_c", |b| {
        b.iter(|| {
            let x = next();
            black_box(f.call(&[black_box(&x)])[0][0])
        })
    });
    let mut f = Function::compiled(Which::Ik, Build::Native).unwrap();
    g.bench_function("casadi_c_native", |b| {
        b.iter(|| {
            let x = next();
            black_box(f.call(&[black_box(&x)])[0][0])
        })
    });
    g.finish();
}

fn control(c: &mut Criterion) {
    let s = states();
    let model = baked::model();
    let gains = rsp_experiment::scenario::Gains::defaults(1e-3);
    let mut g = c.benchmark_group("control");
    let mut stbc = Stbc::new(gains.stbc);
    let mut i = 0usize;
    g.bench_function("stbc_tick", |b| {
        b.iter(|| {
            i = (i + 1) % s.len();
            black_box(rsp_model::bench_inputs::stbc_tick(&model, &mut stbc, &s[i]))
        })
    });
    // The STBC's tick along a healthy path, alone and behind the safety supervisor
    // enforcing the example patient's profile (each with its own clock).
    let profile = rsp_experiment::scenario::profile::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/patients/example.toml"),
        "patients/example.toml",
        &rsp_model::workspace_box::half_widths(),
    )
    .unwrap();
    let mut plain = Stbc::new(gains.stbc);
    let mut k = 0u64;
    g.bench_function("stbc_path_tick", |b| {
        b.iter(|| {
            k += 1;
            black_box(rsp_model::bench_inputs::path_tick(&model, &mut plain, k))
        })
    });
    let mut behind = Stbc::new(gains.stbc);
    let mut supervisor = Supervisor::new(profile, Settings::at_period(1e-3));
    let mut k = 0u64;
    g.bench_function("supervised_path_tick", |b| {
        b.iter(|| {
            k += 1;
            black_box(rsp_model::bench_inputs::supervised_path_tick(
                &model,
                &mut behind,
                &mut supervisor,
                k,
            ))
        })
    });
    let mut observer = MomentumObserver::new(Vec3::repeat(50.0), 1e-3);
    let terms = model
        .terms(&Vec3::from(s[0].0), &Vec3::from(s[0].1))
        .unwrap_or_default();
    g.bench_function("observer_tick", |b| {
        b.iter(|| {
            let r = observer.estimate(black_box(&terms), &Vec3::from(s[1].1));
            observer.advance(&terms, &r);
            black_box(r)
        })
    });
    g.finish();
}

fn simulation(c: &mut Criterion) {
    let scenario = rsp_experiment::scenario::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/table4-upper.toml"
    ))
    .unwrap();
    let mut g = c.benchmark_group("simulation");
    g.sample_size(10);
    g.bench_with_input(BenchmarkId::new("10s", "stbc"), &scenario, |b, s| {
        b.iter(|| {
            black_box(
                rsp_experiment::run::run(Job::new(s, ControllerKind::Stbc)).map(|r| r.metrics),
            )
        })
    });
    g.finish();
}

fn emitter_passes(c: &mut Criterion) {
    use rsp_baselines::variants;
    let s = states();
    let mut g = c.benchmark_group("emitter_passes");
    let mut i = 0usize;
    let mut next = || {
        i = (i + 1) % s.len();
        s[i]
    };
    macro_rules! variant {
        ($name:ident) => {
            g.bench_function(
                format!(
                    "{} ({} ops)",
                    stringify!($name),
                    variants::$name::OPERATIONS[0].1
                ),
                |b| {
                    b.iter(|| {
                        let (x, v) = next();
                        black_box(variants::$name::terms(black_box(&x), black_box(&v)))
                    })
                },
            );
        };
    }
    variant!(all);
    variant!(no_folding);
    variant!(no_cse);
    variant!(no_dce);
    variant!(none);
    g.finish();
}

/// `K` over `points` at every lane width this CPU runs, one pass over all points an
/// iteration, as `{name}/{width}`.
fn batch_widths<K: Kernel<I, O>, const I: usize, const O: usize>(
    g: &mut BenchmarkGroup<WallTime>,
    name: &str,
    points: &[[f64; I]],
) {
    let mut soa = Soa::<I, O>::new(points);
    for width in Width::ALL.into_iter().filter(|w| w.available()) {
        g.bench_function(format!("{name}/{}", width.name()), |b| {
            b.iter(|| soa.run::<K>(black_box(width)).unwrap())
        });
    }
}

fn batch(c: &mut Criterion) {
    use rsp_model::bench_inputs::{ik_input, terms_input};
    let states = rsp_model::bench_inputs::batch_states();
    let mut g = c.benchmark_group("batch");
    g.throughput(Throughput::Elements(states.len() as u64));
    let points: Vec<_> = states.iter().map(terms_input).collect();
    batch_widths::<baked::TermsKernel, _, _>(&mut g, "terms", &points);
    g.bench_function("terms/scalar_f64", |b| {
        b.iter(|| {
            for (x, v) in &states {
                black_box(baked::terms(black_box(x), v));
            }
        })
    });
    let s32: Vec<_> = states.iter().map(rsp_model::bench_inputs::in_f32).collect();
    g.bench_function("terms/scalar_f32", |b| {
        b.iter(|| {
            for (x, v) in &s32 {
                black_box(baked::terms(black_box(x), v));
            }
        })
    });
    for build in Build::ALL {
        let mut f = Function::compiled(Which::Terms, build).unwrap();
        let name = format!(
            "terms/casadi_c{}",
            if build == Build::Native {
                "_native"
            } else {
                ""
            }
        );
        g.bench_function(name, |b| {
            b.iter(|| {
                for (x, v) in &states {
                    black_box(f.call(&[black_box(x), v])[0][0]);
                }
            })
        });
    }
    let points: Vec<_> = states.iter().map(ik_input).collect();
    batch_widths::<baked::IkKernel, _, _>(&mut g, "ik", &points);
    g.bench_function("ik/scalar_f64", |b| {
        b.iter(|| {
            for (x, _) in &states {
                black_box(baked::ik(black_box(x)));
            }
        })
    });
    g.bench_function("ik/scalar_f32", |b| {
        b.iter(|| {
            for (x, _) in &s32 {
                black_box(baked::ik(black_box(x)));
            }
        })
    });
    for build in Build::ALL {
        let mut f = Function::compiled(Which::Ik, build).unwrap();
        let name = format!(
            "ik/casadi_c{}",
            if build == Build::Native {
                "_native"
            } else {
                ""
            }
        );
        g.bench_function(name, |b| {
            b.iter(|| {
                for (x, _) in &states {
                    black_box(f.call(&[black_box(x)])[0][0]);
                }
            })
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    bundle,
    ik,
    batch,
    control,
    emitter_passes,
    simulation
);
criterion_main!(benches);
