//! `rspm bench`: the benchmark comparisons in a few seconds, as ns per call and ratios.
//!
//! Each figure is the median over rounds of the mean time per call over the same 256
//! seeded workspace states, the variants taking turns within each round; `cargo bench`
//! (criterion) gives the careful version. CasADi's C (with `casadi-c`) in two builds: the
//! baseline target and `-march=native`. Then the batch section ([`batch`]): ns per state
//! over 4,000 seeded states at every lane width the CPU runs, beside the scalar loops and
//! CasADi's C over the same states. The dynamics regressor ([`regressor`]), generated
//! against the numeric reference's, and identifying 10 s of 1 kHz data ([`identify`]). Then one 10 s run per controller of `table4-upper`, on
//! the plant's forward-dynamics graph and on the bundle with LU solves. The C ABI's
//! section ([`c_abi`]) times its entry points against the Rust calls, and a controller
//! FMU's tick.

mod batch;
mod c_abi;
mod identify;
mod lockstep;
mod regressor;

use std::hint::black_box;
use std::io::Write;
use std::process::ExitCode;
use std::time::Instant;

use rsp_model::shipped::{ankle_3rcc as baked, ankle_3rcc_parametric as parametric};
use rsp_runtime::control::Stbc;
use rsp_runtime::{Model, Vec3};
use serde_json::json;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Fewer, shorter rounds (a fraction of a second).
    #[arg(long)]
    quick: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
}

/// One thing timed: `run(n)` makes `n` calls over the seeded states.
struct Case<'a> {
    calls: usize,
    run: Box<dyn FnMut(usize) + 'a>,
}

impl<'a> Case<'a> {
    fn new(calls: usize, mut f: impl FnMut(usize) + 'a) -> Self {
        let run = Box::new(move |n: usize| {
            for i in 0..n {
                f(i);
            }
        });
        Self { calls, run }
    }
}

/// ns per call of every case in each of `rounds` rounds, after one unmeasured round that
/// warms the caches. The cases take turns within a round, so that a burst of load on a
/// shared host slows all of them alike and the ratios of one round stay comparable.
fn race(rounds: usize, cases: &mut [Case]) -> Vec<Vec<f64>> {
    for case in cases.iter_mut() {
        (case.run)(case.calls);
    }
    let mut times = vec![Vec::with_capacity(rounds); cases.len()];
    for _ in 0..rounds {
        for (case, t) in cases.iter_mut().zip(&mut times) {
            let start = Instant::now();
            (case.run)(case.calls);
            t.push(start.elapsed().as_nanos() as f64 / case.calls as f64);
        }
    }
    times
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The median over rounds of `a / b`, each round's pair measured back to back.
fn ratio(a: &[f64], b: &[f64]) -> f64 {
    median(a.iter().zip(b).map(|(a, b)| a / b).collect())
}

/// Medians and ratios of one function measured five ways (the emitted Rust in f64 and
/// f32, CasADi's C in two builds).
struct Row {
    generated: f64,
    parametric: f64,
    numeric: f64,
    f32: f64,
    casadi_c: Option<f64>,
    casadi_c_native: Option<f64>,
    numeric_over_generated: f64,
    generated_over_f32: f64,
    generated_over_c: Option<f64>,
    generated_over_c_native: Option<f64>,
}

impl Row {
    /// From the rounds of the cases generated, parametric, numeric, generated in f32, then
    /// those of CasADi's C at the indices `c` (baseline, native) where they were built.
    fn of(times: &[Vec<f64>], c: [Option<usize>; 2]) -> Self {
        let column = |i: usize| times.get(i).cloned().unwrap_or_default();
        let g = column(0);
        let [c, native] = c.map(|i| i.and_then(|i| times.get(i)));
        Self {
            generated: median(g.clone()),
            parametric: median(column(1)),
            numeric: median(column(2)),
            f32: median(column(3)),
            casadi_c: c.map(|c| median(c.clone())),
            casadi_c_native: native.map(|c| median(c.clone())),
            numeric_over_generated: ratio(&column(2), &g),
            generated_over_f32: ratio(&g, &column(3)),
            generated_over_c: c.map(|c| ratio(&g, c)),
            generated_over_c_native: native.map(|c| ratio(&g, c)),
        }
    }

    fn json(&self) -> serde_json::Value {
        json!({
            "generated": self.generated,
            "generated_parametric": self.parametric,
            "numeric": self.numeric,
            "generated_f32": self.f32,
            "casadi_c": self.casadi_c,
            "casadi_c_native": self.casadi_c_native,
        })
    }

    fn print(&self, out: &mut impl Write, name: &str) -> std::io::Result<()> {
        let ns = |v: Option<f64>| v.map_or("–".to_owned(), |c| format!("{c:.0}"));
        let times = |v: Option<f64>| v.map_or("–".to_owned(), |r| format!("{r:.2}"));
        writeln!(
            out,
            "{name:<14} {:>9.0} {:>11.0} {:>9.0} {:>9.0} {:>9} {:>9}   {:>5.1}x {:>7.2} {:>9} {:>9}",
            self.generated,
            self.parametric,
            self.numeric,
            self.f32,
            ns(self.casadi_c),
            ns(self.casadi_c_native),
            self.numeric_over_generated,
            self.generated_over_f32,
            times(self.generated_over_c),
            times(self.generated_over_c_native),
        )
    }
}

/// Appends the cases of CasADi's C (baseline, native; those built and runnable here) to
/// `cases`; returns their indices.
fn push_casadi<'a>(cases: &mut Vec<Case<'a>>, c: [Option<Case<'a>>; 2]) -> [Option<usize>; 2] {
    c.map(|case| {
        case.map(|case| {
            cases.push(case);
            cases.len() - 1
        })
    })
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let (rounds, calls) = if args.quick { (7, 5_000) } else { (21, 20_000) };
    let s = rsp_model::bench_inputs::states();
    let at = |i: usize| s[i % s.len()];
    let s32: Vec<_> = s.iter().map(rsp_model::bench_inputs::in_f32).collect();
    let at32 = |i: usize| s32.get(i % s32.len()).copied().unwrap_or_default();
    let numeric = rsp_model::NumericModel::new(rsp_model::model_file::load_default()?);
    let p = numeric.params().to_vector();
    let model = baked::model();
    let mut stbc = Stbc::new(rsp_experiment::scenario::Gains::defaults(1e-3).stbc);
    // The STBC tick first, then the bundle four ways, all in the same rounds.
    let mut bundle = vec![
        Case::new(calls, |i| {
            let tick = rsp_model::bench_inputs::stbc_tick(&model, &mut stbc, &at(i));
            let _ = black_box(tick);
        }),
        Case::new(calls, |i| {
            let (x, v) = at(i);
            black_box(baked::terms(black_box(&x), &v));
        }),
        Case::new(calls, |i| {
            let (x, v) = at(i);
            black_box(parametric::terms(black_box(&x), &v, &p));
        }),
        Case::new(calls / 10, |i| {
            let (x, v) = at(i);
            let _ = black_box(numeric.terms(&Vec3::from(black_box(x)), &Vec3::from(v)));
        }),
        Case::new(calls, |i| {
            let (x, v) = at32(i);
            black_box(baked::terms(black_box(&x), &v));
        }),
    ];
    // Indices in `bundle`, whose first case is the tick.
    let c = push_casadi(&mut bundle, casadi_c(CasadiC::Terms, calls, &at))
        .map(|i| i.and_then(|i| i.checked_sub(1)));
    let times = race(rounds, &mut bundle);
    let [tick, bundle_times @ ..] = times.as_slice() else {
        anyhow::bail!("one timing per case");
    };
    let stbc_tick = median(tick.clone());
    let tick_over_bundle = ratio(tick, bundle_times.first().map_or(&[], Vec::as_slice));
    let bundle = Row::of(bundle_times, c);
    let mut ik = vec![
        Case::new(calls, |i| {
            black_box(baked::ik(black_box(&at(i).0)));
        }),
        Case::new(calls, |i| {
            black_box(parametric::ik(black_box(&at(i).0), &p));
        }),
        Case::new(calls / 10, |i| {
            let _ = black_box(numeric.kinematics(&Vec3::from(black_box(at(i).0))));
        }),
        Case::new(calls, |i| {
            black_box(baked::ik(black_box(&at32(i).0)));
        }),
    ];
    let c = push_casadi(&mut ik, casadi_c(CasadiC::Ik, calls, &at));
    let ik = Row::of(&race(rounds, &mut ik), c);
    let batch_rows = batch_rows(rounds, if args.quick { 1 } else { 3 })?;
    let ops = |name: &str| {
        baked::OPERATIONS
            .iter()
            .find(|(n, _)| *n == name)
            .map_or(0, |(_, c)| *c)
    };
    let regressor = regressor::times(rounds, calls, if args.quick { 1 } else { 3 })?;
    let identification = identify::times(if args.quick { 1 } else { 3 })?;
    let supervisor = supervisor_times(rounds, calls)?;
    let c_abi = c_abi::c_abi_times(rounds, calls)?;
    let runs = run_times(if args.quick { 1 } else { 7 })?;
    let lockstep = lockstep::times(args.quick)?;
    let mut out = super::stdio::stdout()?;
    if args.json {
        writeln!(
            out,
            "{}",
            json!({
                "bundle_ns": bundle.json(),
                "ik_ns": ik.json(),
                "stbc_tick_ns": stbc_tick,
                "regressor_ns": regressor.json(),
                "identify_ms": identification.json(),
                "supervisor_ns": supervisor.json(),
                "c_abi_ns": c_abi.json(),
                "batch_ns_per_state": {
                    "states": rsp_model::bench_inputs::BATCH_STATES,
                    "terms": batch_rows.terms.json(),
                    "ik": batch_rows.ik.json(),
                    "forward_dynamics": batch_rows.forward_dynamics.json(),
                },
                "ratios": {
                    "stbc_tick_over_bundle": tick_over_bundle,
                    "bundle_numeric_over_generated": bundle.numeric_over_generated,
                    "bundle_generated_over_generated_f32": bundle.generated_over_f32,
                    "bundle_generated_over_casadi_c": bundle.generated_over_c,
                    "bundle_generated_over_casadi_c_native": bundle.generated_over_c_native,
                    "ik_numeric_over_generated": ik.numeric_over_generated,
                    "ik_generated_over_generated_f32": ik.generated_over_f32,
                    "ik_generated_over_casadi_c": ik.generated_over_c,
                    "ik_generated_over_casadi_c_native": ik.generated_over_c_native,
                },
                "operations": {
                    "terms": ops("terms"),
                    "ik": ops("ik"),
                    "forward_dynamics": ops("forward_dynamics"),
                },
                "run_ms": runs.iter().map(RunTimes::json).collect::<serde_json::Map<_, _>>(),
                "lockstep_ms_per_run": lockstep.json(),
            })
        )?;
        return Ok(ExitCode::SUCCESS);
    }
    writeln!(
        out,
        "ns per call (medians of {rounds} rounds over 256 seeded workspace states; \
         ratios are medians of each round's ratio)\n"
    )?;
    writeln!(
        out,
        "{:<14} {:>9} {:>11} {:>9} {:>9} {:>9} {:>9}   {:>6} {:>7} {:>9} {:>9}",
        "",
        "generated",
        "parametric",
        "numeric",
        "gen f32",
        "casadi C",
        "C native",
        "num/gen",
        "gen/f32",
        "gen/C",
        "gen/Cnat"
    )?;
    bundle.print(&mut out, &format!("terms ({})", ops("terms")))?;
    ik.print(&mut out, &format!("ik ({})", ops("ik")))?;
    writeln!(
        out,
        "\nSTBC tick (bundle through the model's checks, and the control law): {stbc_tick:.0} ns, \
         {tick_over_bundle:.2}x the bare bundle"
    )?;
    regressor.print(&mut out)?;
    identification.print(&mut out)?;
    supervisor.print(&mut out)?;
    c_abi.print(&mut out)?;
    writeln!(
        out,
        "\nBatch: ns per state over {} seeded workspace states, through rsp_runtime::batch at \
         each lane width this CPU runs, and per-state loops over the same states (medians of \
         {rounds} rounds):\n",
        rsp_model::bench_inputs::BATCH_STATES
    )?;
    batch_rows.terms.print(&mut out, "terms")?;
    batch_rows.ik.print(&mut out, "ik")?;
    batch_rows
        .forward_dynamics
        .print(&mut out, "forward_dynamics")?;
    writeln!(
        out,
        "\nOne 10 s run of {RUN_SCENARIO} (10,000 ticks, 40,000 RK4 steps) per controller, ms, \
         min and median of {} runs; the plant on the parametric forward_dynamics graph \
         ({} operations a stage, its parameter-only part hoisted) and on the bundle with LU \
         solves (before):\n",
        runs.first().map_or(0, |r| r.graph.len()),
        parametric::OPERATIONS
            .iter()
            .find(|(n, _)| *n == "forward_dynamics_hoisted")
            .map_or(0, |(_, c)| *c)
    )?;
    writeln!(
        out,
        "{:<18} {:>9} {:>9}   {:>9} {:>9}   {:>6}",
        "", "graph min", "median", "LU min", "median", "ratio"
    )?;
    for r in &runs {
        r.print(&mut out)?;
    }
    lockstep.print(&mut out)?;
    Ok(ExitCode::SUCCESS)
}

/// ns per tick of the STBC along [`rsp_model::bench_inputs::path`] (the controller's model and the
/// law), of the same tick behind the safety supervisor enforcing the example patient's
/// profile, and of the supervisor's step alone on the same ticks' model and torques; and
/// for each of the two, the ticks at which the supervisor was not running over every call
/// (none, for a healthy path).
struct SupervisorTimes {
    tick: Vec<f64>,
    supervised: Vec<f64>,
    step: Vec<f64>,
    not_running: [usize; 2],
}

fn supervisor_times(rounds: usize, calls: usize) -> anyhow::Result<SupervisorTimes> {
    use rsp_model::bench_inputs::{PATH_TICKS, path_measurement, path_tick, supervised_path_tick};
    use rsp_runtime::safety::{Settings, State, Supervisor};
    let (_, profile) = rsp_studies::faults::base()?;
    let supervisor = || Supervisor::new(profile, Settings::at_period(1e-3));
    let model = baked::model();
    let gains = rsp_experiment::scenario::Gains::defaults(1e-3).stbc;
    // The step alone: each tick's measurement, the model there and the STBC's torques.
    let mut stbc = Stbc::new(gains);
    let ticks = (0..PATH_TICKS)
        .map(|k| {
            let m = path_measurement(k);
            Ok((
                model.terms(&m.x, &m.xdot)?,
                path_tick(&model, &mut stbc, k)?,
            ))
        })
        .collect::<Result<Vec<_>, rsp_runtime::ModelError>>()?;
    let (mut plain, mut behind) = (Stbc::new(gains), Stbc::new(gains));
    let (mut guarded, mut alone) = (supervisor(), supervisor());
    // Each case's own tick count, so that its clock only moves forward.
    let (mut k_plain, mut k_guarded, mut k_alone) = (0u64, 0u64, 0u64);
    let (not_running, step_not_running) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    let mut cases = vec![
        Case::new(calls, |_| {
            black_box(path_tick(&model, &mut plain, k_plain)).ok();
            k_plain += 1;
        }),
        Case::new(calls, |_| {
            let d = supervised_path_tick(&model, &mut behind, &mut guarded, k_guarded);
            if d.state != State::Running {
                not_running.set(not_running.get() + 1);
            }
            black_box(d);
            k_guarded += 1;
        }),
        Case::new(calls, |_| {
            let (terms, command) = ticks
                .get((k_alone % PATH_TICKS) as usize)
                .copied()
                .unwrap_or_default();
            let m = path_measurement(k_alone);
            let d = alone.step(&m, Ok(black_box(&terms)), Ok(command));
            if d.state != State::Running {
                step_not_running.set(step_not_running.get() + 1);
            }
            black_box(d);
            k_alone += 1;
        }),
    ];
    let times = race(rounds, &mut cases);
    drop(cases);
    let [tick, supervised, step] =
        <[Vec<f64>; 3]>::try_from(times).map_err(|_| anyhow::anyhow!("one timing per case"))?;
    Ok(SupervisorTimes {
        tick,
        supervised,
        step,
        not_running: [not_running.get(), step_not_running.get()],
    })
}

impl SupervisorTimes {
    fn json(&self) -> serde_json::Value {
        json!({
            "stbc_path_tick": median(self.tick.clone()),
            "supervised_path_tick": median(self.supervised.clone()),
            "supervisor_step": median(self.step.clone()),
            "supervised_over_unsupervised": ratio(&self.supervised, &self.tick),
            "supervised_ticks_not_running": self.not_running[0],
            "step_ticks_not_running": self.not_running[1],
        })
    }

    fn print(&self, out: &mut impl Write) -> std::io::Result<()> {
        writeln!(
            out,
            "
Safety supervisor (the example patient's profile), ns per 1 kHz tick along a \
             0.5 Hz path inside it, medians: the STBC's tick (model and law) {:.0}; behind \
             the supervisor {:.0} ({:.2}x); the supervisor's step alone {:.0}; ticks not \
             running: {} and {}",
            median(self.tick.clone()),
            median(self.supervised.clone()),
            ratio(&self.supervised, &self.tick),
            median(self.step.clone()),
            self.not_running[0],
            self.not_running[1],
        )
    }
}

/// The per-state loops beside the batch widths, by their `rspm bench --json` names.
fn loops<'a>(
    scalar: Case<'a>,
    scalar_f32: Case<'a>,
    [casadi, native]: [Option<Case<'a>>; 2],
) -> Vec<(&'static str, Option<Case<'a>>)> {
    vec![
        ("scalar_f64", Some(scalar)),
        ("scalar_f32", Some(scalar_f32)),
        ("casadi_c", casadi),
        ("casadi_c_native", native),
    ]
}

/// The batch section's rows of `terms`, `ik` and `forward_dynamics`: `passes` passes over
/// the batch states per round and case.
fn batch_rows(rounds: usize, passes: usize) -> anyhow::Result<BatchRows> {
    let states = rsp_model::bench_inputs::batch_states();
    let calls = passes * states.len();
    let at = |i: usize| states.get(i % states.len()).copied().unwrap_or_default();
    let points: Vec<_> = states
        .iter()
        .map(rsp_model::bench_inputs::terms_input)
        .collect();
    let casadi = casadi_c(CasadiC::Terms, calls, &at);
    let s32: Vec<_> = states.iter().map(rsp_model::bench_inputs::in_f32).collect();
    let at32 = |i: usize| s32.get(i % s32.len()).copied().unwrap_or_default();
    let scalar = Case::new(calls, |i| {
        let (x, v) = at(i);
        black_box(baked::terms(black_box(&x), &v));
    });
    let scalar_f32 = Case::new(calls, |i| {
        let (x, v) = at32(i);
        black_box(baked::terms(black_box(&x), &v));
    });
    let terms = batch::measure::<baked::TermsKernel, _, _>(
        rounds,
        passes,
        &points,
        loops(scalar, scalar_f32, casadi),
    )?;
    let points: Vec<_> = states
        .iter()
        .map(rsp_model::bench_inputs::ik_input)
        .collect();
    let casadi = casadi_c(CasadiC::Ik, calls, &at);
    let scalar = Case::new(calls, |i| {
        black_box(baked::ik(black_box(&at(i).0)));
    });
    let scalar_f32 = Case::new(calls, |i| {
        black_box(baked::ik(black_box(&at32(i).0)));
    });
    let ik = batch::measure::<baked::IkKernel, _, _>(
        rounds,
        passes,
        &points,
        loops(scalar, scalar_f32, casadi),
    )?;
    let points: Vec<_> = states
        .iter()
        .map(rsp_model::bench_inputs::forward_dynamics_input)
        .collect();
    // The loops take the same states and load as the batch's flattened inputs.
    let (tau, moment) = rsp_model::bench_inputs::BENCH_LOAD;
    let scalar = Case::new(calls, |i| {
        let (x, v) = at(i);
        black_box(baked::forward_dynamics(black_box(&x), &v, &tau, &moment));
    });
    let (tau32, moment32) = (tau.map(|v| v as f32), moment.map(|v| v as f32));
    let scalar_f32 = Case::new(calls, |i| {
        let (x, v) = at32(i);
        black_box(baked::forward_dynamics(
            black_box(&x),
            &v,
            &tau32,
            &moment32,
        ));
    });
    let forward_dynamics = batch::measure::<baked::ForwardDynamicsKernel, _, _>(
        rounds,
        passes,
        &points,
        loops(scalar, scalar_f32, [None, None]),
    )?;
    Ok(BatchRows {
        terms,
        ik,
        forward_dynamics,
    })
}

/// The batch section's rows.
struct BatchRows {
    terms: batch::Row,
    ik: batch::Row,
    /// The plant's function, which a simulation evaluates at every RK4 stage (CasADi's C
    /// of it is not built).
    forward_dynamics: batch::Row,
}

/// The scenario whose runs `rspm bench` times.
const RUN_SCENARIO: &str = "table4-upper";

/// Wall-clock times [ms] of one controller's 10 s run, on each plant path.
struct RunTimes {
    controller: &'static str,
    graph: Vec<f64>,
    through_terms: Vec<f64>,
}

fn minimum(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::INFINITY, f64::min)
}

impl RunTimes {
    fn json(&self) -> (String, serde_json::Value) {
        let stats = |v: &[f64]| json!({"min": minimum(v), "median": median(v.to_vec())});
        (
            self.controller.to_owned(),
            json!({"graph": stats(&self.graph), "through_terms": stats(&self.through_terms)}),
        )
    }

    fn print(&self, out: &mut impl Write) -> std::io::Result<()> {
        writeln!(
            out,
            "{:<18} {:>9.1} {:>9.1}   {:>9.1} {:>9.1}   {:>5.2}x",
            self.controller,
            minimum(&self.graph),
            median(self.graph.clone()),
            minimum(&self.through_terms),
            median(self.through_terms.clone()),
            ratio(&self.graph, &self.through_terms),
        )
    }
}

/// `repeats` runs of every controller of [`RUN_SCENARIO`] on each plant path, the two
/// paths taking turns.
fn run_times(repeats: usize) -> anyhow::Result<Vec<RunTimes>> {
    use rsp_experiment::run::{self, Job, PlantPath};
    let scenario = rsp_studies::reproduce::plan::shipped(RUN_SCENARIO)?;
    let time = |kind, path| -> anyhow::Result<f64> {
        let r = run::run_on(path, Job::new(&scenario, kind), run::unobserved())?;
        Ok(r.elapsed.as_secs_f64() * 1e3)
    };
    scenario
        .controllers
        .iter()
        .map(|&kind| {
            let mut r = RunTimes {
                controller: kind.name(),
                graph: Vec::with_capacity(repeats),
                through_terms: Vec::with_capacity(repeats),
            };
            for _ in 0..repeats {
                r.graph.push(time(kind, PlantPath::Graph)?);
                r.through_terms.push(time(kind, PlantPath::ThroughTerms)?);
            }
            Ok(r)
        })
        .collect()
}

/// The graph functions whose CasADi C `rspm bench` times.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum CasadiC {
    /// `terms(x, xdot)`.
    Terms,
    /// `ik(x)`.
    Ik,
}

/// CasADi's own C for `which` over the seeded states, baseline and `-march=native` builds,
/// each if built with `casadi-c` (and, native, if this CPU has the build machine's features).
#[cfg(feature = "casadi-c")]
fn casadi_c<'a>(
    which: CasadiC,
    calls: usize,
    at: &'a impl Fn(usize) -> ([f64; 3], [f64; 3]),
) -> [Option<Case<'a>>; 2] {
    use rsp_baselines::casadi::{Build, Function, Which};
    let (which, inputs) = match which {
        CasadiC::Terms => (Which::Terms, 2),
        CasadiC::Ik => (Which::Ik, 1),
    };
    Build::ALL.map(|build| {
        let mut f = Function::compiled(which, build)
            .inspect_err(|e| super::stdio::note!("rspm bench: {e}; its column is left empty"))
            .ok()?;
        Some(Case::new(calls, move |i| {
            let (x, v) = at(i);
            let args: [&[f64]; 2] = [black_box(&x), &v];
            black_box(f.call(&args[..inputs])[0][0]);
        }))
    })
}

#[cfg(not(feature = "casadi-c"))]
fn casadi_c<'a>(
    _: CasadiC,
    _: usize,
    _: &'a impl Fn(usize) -> ([f64; 3], [f64; 3]),
) -> [Option<Case<'a>>; 2] {
    [None, None]
}
