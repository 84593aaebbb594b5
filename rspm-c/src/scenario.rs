//! The scenario handle: a scenario file's controllers, reference, disturbance, plant and
//! supervisor, as `rspm simulate` builds them.

use core::ffi::c_char;

use rsp_experiment::error::chain;
use rsp_experiment::run::boxed_controller;
use rsp_experiment::scenario::{self, Scenario};
use rsp_runtime::safety::{Settings, Supervisor};

use crate::args::{self, create, put_vec3};
use crate::control::{RspmController, kind};
use crate::error::{Failure, RspmStatus, guard};
use crate::model::RspmModel;
use crate::safety::RspmSupervisor;
use crate::types::RspmReference;

/// A validated scenario (opaque). Immutable once made.
pub struct RspmScenario(Scenario);

/// A scenario's timing and what it holds.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmScenarioInfo {
    /// The control period [s].
    pub period: f64,
    /// The run's duration [s].
    pub duration: f64,
    /// The number of control ticks of a run.
    pub ticks: u64,
    /// The plant's RK4 steps per control tick.
    pub substeps: u32,
    /// 1 if the plant has an ankle (its resistance acts on the platform), else 0.
    pub has_ankle: u32,
    /// 1 if the scenario has a `[safety]` profile (`rspm_scenario_supervisor`), else 0.
    pub has_supervisor: u32,
}

/// The scenario file at `path` (TOML, docs/scenario-file.md), read and validated. Free it with
/// `rspm_scenario_free`.
///
/// # Safety
/// `path` is a NUL-terminated string; `out` points to a writable `rspm_scenario *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_scenario_load(
    path: *const c_char,
    out: *mut *mut RspmScenario,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        unsafe { args::clear(out) }?;
        // SAFETY: as this function's contract.
        let path = unsafe { args::path(path, "path") }?;
        // SAFETY: as this function's contract.
        unsafe {
            create(out, || {
                scenario::load(&path)
                    .map(RspmScenario)
                    .map_err(|e| Failure::File(chain(&e)))
            })
        }
    })
}

/// Frees a scenario; null is ignored.
///
/// # Safety
/// `scenario` is null or a scenario from this library not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_scenario_free(scenario: *mut RspmScenario) {
    // SAFETY: as this function's contract.
    unsafe { args::free(scenario) }
}

/// The scenario's timing and contents.
///
/// # Safety
/// `scenario` is a live scenario, `out` points to a writable struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_scenario_describe(
    scenario: *const RspmScenario,
    out: *mut RspmScenarioInfo,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (s, out) = unsafe {
            (
                args::input(scenario, "scenario")?,
                args::output(out, "out")?,
            )
        };
        let settings = &s.0.settings;
        *out = RspmScenarioInfo {
            period: settings.period,
            duration: settings.duration,
            ticks: s.0.ticks() as u64,
            substeps: u32::try_from(settings.substeps).unwrap_or(u32::MAX),
            has_ankle: u32::from(s.0.ankle.is_some()),
            has_supervisor: u32::from(s.0.safety.is_some()),
        };
        Ok(())
    })
}

/// The desired motion at time `t` [s].
///
/// # Safety
/// `scenario` is a live scenario, `out` points to a writable struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_scenario_reference(
    scenario: *const RspmScenario,
    t: f64,
    out: *mut RspmReference,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (s, out) = unsafe {
            (
                args::input(scenario, "scenario")?,
                args::output(out, "out")?,
            )
        };
        finite_time(t)?;
        *out = RspmReference::from(&s.0.trajectory.at(t));
        Ok(())
    })
}

/// The disturbance torques [N·m] (3 doubles) the scenario adds to the actuators' at `t` [s].
///
/// # Safety
/// `scenario` is a live scenario, `tau` points to 3 writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_scenario_disturbance(
    scenario: *const RspmScenario,
    t: f64,
    tau: *mut f64,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let s = unsafe { args::input(scenario, "scenario") }?;
        finite_time(t)?;
        // SAFETY: as this function's contract.
        unsafe { put_vec3(tau, "tau", &s.0.disturbance.at(t)) }
    })
}

/// `Ok` for a finite time `t` [s] (a refusal that allocates nothing).
fn finite_time(t: f64) -> Result<(), Failure> {
    if t.is_finite() {
        Ok(())
    } else {
        let e = rsp_runtime::ModelError::NonFiniteInput {
            input: "t",
            index: 0,
        };
        Err(crate::error::model("an input")(e))
    }
}

/// The controller `name` as the scenario's runs build it: its gains, its LPM and observer,
/// on the scenario's controller model. Free it with `rspm_controller_free`.
///
/// # Safety
/// `scenario` is a live scenario, `name` a NUL-terminated string, `out` points to a
/// writable `rspm_controller *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_scenario_controller(
    scenario: *const RspmScenario,
    name: *const c_char,
    out: *mut *mut RspmController,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        unsafe { args::clear(out) }?;
        // SAFETY: as this function's contract.
        let (s, name) = unsafe {
            (
                args::input(scenario, "scenario")?,
                args::text(name, "name")?,
            )
        };
        let kind = kind(name)?;
        let law = boxed_controller(&s.0, kind).map_err(|e| Failure::Invalid(e.to_string()))?;
        let model = RspmModel::parametric(s.0.controller_model.clone())?;
        // SAFETY: as this function's contract.
        unsafe { create(out, || Ok(RspmController::with_law(kind, law, model))) }
    })
}

/// The scenario's plant (its true model, on the generated parametric code). Free it with
/// `rspm_model_free`.
///
/// # Safety
/// `scenario` is a live scenario, `out` points to a writable `rspm_model *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_scenario_plant_model(
    scenario: *const RspmScenario,
    out: *mut *mut RspmModel,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        unsafe { args::clear(out) }?;
        // SAFETY: as this function's contract.
        let s = unsafe { args::input(scenario, "scenario") }?;
        // SAFETY: as this function's contract.
        unsafe { create(out, || RspmModel::parametric(s.0.plant.clone())) }
    })
}

/// The safety supervisor of the scenario's runs: its `[safety]` profile with the default
/// settings at its control period. `RSPM_STATUS_INVALID_ARGUMENT` for a scenario without
/// one. Free it with `rspm_supervisor_free`.
///
/// # Safety
/// `scenario` is a live scenario, `out` points to a writable `rspm_supervisor *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_scenario_supervisor(
    scenario: *const RspmScenario,
    out: *mut *mut RspmSupervisor,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        unsafe { args::clear(out) }?;
        // SAFETY: as this function's contract.
        let s = unsafe { args::input(scenario, "scenario") }?;
        let profile = s.0.safety.ok_or_else(|| {
            Failure::Invalid(format!("scenario {:?} has no `[safety]` profile", s.0.name))
        })?;
        let supervisor = Supervisor::new(profile, Settings::at_period(s.0.settings.period));
        // SAFETY: as this function's contract.
        unsafe { create(out, || Ok(RspmSupervisor::new(supervisor))) }
    })
}
