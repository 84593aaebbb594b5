//! `rspm bench`'s C ABI section: a `terms` call and a controller step through the C entry
//! points (`rspm_model_terms`, `rspm_controller_step`) against the same Rust calls, and a
//! controller FMU's tick as an FMI master makes it (`fmi2SetReal` of the measurement and
//! the reference, `fmi2DoStep`, `fmi2GetReal` of the torques), in the same rounds.

use std::ffi::CString;
use std::hint::black_box;
use std::io::Write;
use std::ptr::{null, null_mut};

use anyhow::{Context, bail};
use rsp_model::bench_inputs::{path, path_measurement, path_tick};
use rsp_model::shipped::ankle_3rcc as baked;
use rsp_runtime::Model;
use rsp_runtime::control::Stbc;
use rspm_c::fmi::Kind;
use rspm_c::fmi::entry::{
    fmi2CallbackFunctions, fmi2DoStep, fmi2EnterInitializationMode, fmi2ExitInitializationMode,
    fmi2FreeInstance, fmi2GetReal, fmi2Instantiate, fmi2SetBoolean, fmi2SetReal,
};
use rspm_c::{RspmGains, RspmMeasurement, RspmReference, RspmStatus, RspmTerms};
use serde_json::json;

use super::{Case, median, race, ratio};
use crate::cli::export_fmu::Unit;

/// The shipped scenario whose controller unit is timed.
const FMU_SCENARIO: &str = "table4-upper";

/// ns per call, each case's rounds.
pub(super) struct CAbiTimes {
    terms_rust: Vec<f64>,
    /// The Rust call through the handle's model, its answer written into the C struct:
    /// where the C call's time goes beside its checks.
    terms_rust_c_layout: Vec<f64>,
    terms_c: Vec<f64>,
    step_rust: Vec<f64>,
    step_c: Vec<f64>,
    /// The FMU's tick, or why it was not timed.
    fmu_tick: Result<Vec<f64>, String>,
}

fn check(status: RspmStatus, what: &str) -> anyhow::Result<()> {
    if status == RspmStatus::Ok {
        Ok(())
    } else {
        // SAFETY: the thread's message, NUL-terminated.
        let message = unsafe { std::ffi::CStr::from_ptr(rspm_c::error::rspm_last_error()) };
        bail!("{what}: {}", message.to_string_lossy())
    }
}

/// The measurement and the reference of the bench path's tick `k`, as C structs.
fn path_inputs(k: u64) -> (RspmMeasurement, RspmReference) {
    let m = path_measurement(k);
    let measured = RspmMeasurement {
        t: m.t,
        x: m.x.into(),
        xdot: m.xdot.into(),
    };
    (measured, RspmReference::from(&path(k)))
}

pub(super) fn c_abi_times(rounds: usize, calls: usize) -> anyhow::Result<CAbiTimes> {
    let states = rsp_model::bench_inputs::states();
    let at = |i: usize| states.get(i % states.len()).copied().unwrap_or_default();
    let rust_model = baked::model();
    let (mut model, mut controller) = (null_mut(), null_mut());
    let mut gains = RspmGains::default();
    // SAFETY: valid out-pointers; the handles are freed below.
    unsafe {
        check(
            rspm_c::model::rspm_model_builtin(&mut model),
            "rspm_model_builtin",
        )?;
        check(
            rspm_c::control::rspm_gains_default(model, 1e-3, &mut gains),
            "rspm_gains_default",
        )?;
        check(
            rspm_c::control::rspm_controller_new(
                model,
                c"stbc".as_ptr(),
                &gains,
                null(),
                0.0,
                &mut controller,
            ),
            "rspm_controller_new",
        )?;
    }
    let fmu = ControllerFmu::new(FMU_SCENARIO).map_err(|e| format!("{e:#}"));
    let stbc_gains = rsp_experiment::scenario::Gains::defaults(1e-3).stbc;
    let mut stbc = Stbc::new(stbc_gains);
    let (mut k_rust, mut k_c, mut k_fmu) = (0u64, 0u64, 0u64);
    let mut terms = RspmTerms::default();
    let mut tau = [0.0; 3];
    // SAFETY: the live model made above.
    let handle = unsafe { &*model };
    let mut c_layout = RspmTerms::default();
    let mut cases = vec![
        Case::new(calls, |i| {
            let (x, v) = at(i);
            let _ = black_box(rust_model.terms(&x.into(), &v.into()));
        }),
        Case::new(calls, |i| {
            let (x, v) = at(i);
            if let Ok(t) = handle.generated.terms(&x.into(), &v.into()) {
                c_layout.set(&t);
            }
            black_box(&c_layout);
        }),
        Case::new(calls, |i| {
            let (x, v) = at(i);
            // SAFETY: a live model and valid pointers.
            let s = unsafe {
                rspm_c::model::rspm_model_terms(
                    model,
                    black_box(&x).as_ptr(),
                    v.as_ptr(),
                    &mut terms,
                )
            };
            black_box((s, &terms));
        }),
        Case::new(calls, |_| {
            let _ = black_box(path_tick(&rust_model, &mut stbc, k_rust));
            k_rust += 1;
        }),
        Case::new(calls, |_| {
            let (m, r) = path_inputs(k_c);
            // SAFETY: a live controller and valid pointers.
            let s = unsafe {
                rspm_c::control::rspm_controller_step(controller, &m, &r, tau.as_mut_ptr())
            };
            black_box((s, &tau));
            k_c += 1;
        }),
    ];
    if let Ok(unit) = &fmu {
        cases.push(Case::new(calls, |_| {
            black_box(unit.tick(k_fmu));
            k_fmu += 1;
        }));
    }
    let times = race(rounds, &mut cases);
    drop(cases);
    // SAFETY: the handles made above, freed once.
    unsafe {
        rspm_c::control::rspm_controller_free(controller);
        rspm_c::model::rspm_model_free(model);
    }
    let mut times = times.into_iter();
    let mut next = || times.next().context("one timing per case");
    Ok(CAbiTimes {
        terms_rust: next()?,
        terms_rust_c_layout: next()?,
        terms_c: next()?,
        step_rust: next()?,
        step_c: next()?,
        fmu_tick: match fmu {
            Ok(_) => Ok(next()?),
            Err(why) => Err(why),
        },
    })
}

/// A controller FMU's instance, instantiated from its resources as an importer does.
struct ControllerFmu {
    component: *mut core::ffi::c_void,
    /// Kept alive while the instance lives.
    _callbacks: Box<fmi2CallbackFunctions>,
    /// The unpacked resources.
    _dir: tempfile::TempDir,
}

/// The controller unit's value references: the measurement (0-5), the external reference
/// (6-14), the torques (15-17).
const INPUTS: [u32; 15] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14];
const TORQUES: [u32; 3] = [15, 16, 17];

impl ControllerFmu {
    /// The controller unit of the shipped scenario `name`.
    fn new(name: &str) -> anyhow::Result<Self> {
        let text =
            rsp_studies::reproduce::plan::shipped_text(name).context("a shipped scenario")?;
        let dir = tempfile::tempdir()?;
        let scenario = dir.path().join(format!("{name}.toml"));
        std::fs::write(&scenario, text)?;
        let unit = Unit::of(&scenario, Kind::Controller, None)?;
        let resources = dir.path().join("resources");
        unit.write_resources(&resources)?;
        let uri = CString::new(format!("file://{}", resources.display()))?;
        let guid = CString::new(unit.guid.clone())?;
        let callbacks = Box::new(fmi2CallbackFunctions::default());
        // SAFETY: NUL-terminated strings and a callback struct that outlives the instance.
        let component = unsafe {
            fmi2Instantiate(
                c"bench".as_ptr(),
                1,
                guid.as_ptr(),
                uri.as_ptr(),
                &*callbacks,
                0,
                0,
            )
        };
        if component.is_null() {
            bail!(
                "the controller unit of {} did not instantiate",
                scenario.display()
            );
        }
        let me = Self {
            component,
            _callbacks: callbacks,
            _dir: dir,
        };
        // SAFETY: a live instance; the value reference of `external_reference` is 0.
        unsafe {
            let on = 1;
            let ok = fmi2SetBoolean(component, [0u32].as_ptr(), 1, &on) == 0
                && fmi2EnterInitializationMode(component) == 0
                && fmi2ExitInitializationMode(component) == 0;
            if !ok {
                bail!("the controller unit did not initialize");
            }
        }
        Ok(me)
    }

    /// One tick at `k`: the bench path's measurement and reference in, a step, the
    /// torques out.
    fn tick(&self, k: u64) -> [f64; 3] {
        let (m, r) = path_inputs(k);
        let mut inputs = [0.0; 15];
        for (slot, v) in inputs.iter_mut().zip(
            m.x.iter()
                .chain(&m.xdot)
                .chain(&r.x)
                .chain(&r.xdot)
                .chain(&r.xddot),
        ) {
            *slot = *v;
        }
        let mut tau = [0.0; 3];
        // SAFETY: a live instance and arrays of the counts given.
        unsafe {
            fmi2SetReal(
                self.component,
                INPUTS.as_ptr(),
                INPUTS.len(),
                inputs.as_ptr(),
            );
            fmi2DoStep(self.component, k as f64 * 1e-3, 1e-3, 1);
            fmi2GetReal(
                self.component,
                TORQUES.as_ptr(),
                TORQUES.len(),
                tau.as_mut_ptr(),
            );
        }
        tau
    }
}

impl Drop for ControllerFmu {
    fn drop(&mut self) {
        // SAFETY: the instance made in `new`, freed once.
        unsafe { fmi2FreeInstance(self.component) };
    }
}

impl CAbiTimes {
    pub(super) fn json(&self) -> serde_json::Value {
        json!({
            "terms_rust": median(self.terms_rust.clone()),
            "terms_c": median(self.terms_c.clone()),
            "terms_c_overhead": median(self.terms_c.iter().zip(&self.terms_rust).map(|(c, r)| c - r).collect()),
            "terms_c_over_rust": ratio(&self.terms_c, &self.terms_rust),
            "terms_rust_into_c_layout": median(self.terms_rust_c_layout.clone()),
            "controller_step_rust": median(self.step_rust.clone()),
            "controller_step_c": median(self.step_c.clone()),
            "controller_step_c_overhead": median(self.step_c.iter().zip(&self.step_rust).map(|(c, r)| c - r).collect()),
            "controller_step_c_over_rust": ratio(&self.step_c, &self.step_rust),
            "controller_fmu_tick": self.fmu_tick.clone().ok().map(median),
            "controller_fmu_tick_over_rust": self.fmu_tick.as_ref().ok().map(|f| ratio(f, &self.step_rust)),
        })
    }

    pub(super) fn print(&self, out: &mut impl Write) -> std::io::Result<()> {
        let overhead = |c: &[f64], r: &[f64]| median(c.iter().zip(r).map(|(c, r)| c - r).collect());
        writeln!(
            out,
            "\nThrough the C ABI, ns per call, medians: terms {:.0} (Rust {:.0}, {:+.1} ns, {:.3}x; \
             the Rust call writing the C struct {:.0}); the STBC's step with its model {:.0} \
             (Rust {:.0}, {:+.1} ns, {:.3}x)",
            median(self.terms_c.clone()),
            median(self.terms_rust.clone()),
            overhead(&self.terms_c, &self.terms_rust),
            ratio(&self.terms_c, &self.terms_rust),
            median(self.terms_rust_c_layout.clone()),
            median(self.step_c.clone()),
            median(self.step_rust.clone()),
            overhead(&self.step_c, &self.step_rust),
            ratio(&self.step_c, &self.step_rust),
        )?;
        match &self.fmu_tick {
            Ok(f) => writeln!(
                out,
                "The controller FMU's tick ({FMU_SCENARIO}'s STBC: fmi2SetReal, fmi2DoStep, \
                 fmi2GetReal) {:.0} ns, {:.2}x the Rust step",
                median(f.clone()),
                ratio(f, &self.step_rust)
            ),
            Err(why) => writeln!(out, "The controller FMU's tick: not timed ({why})"),
        }
    }
}
