//! The safety supervisor: between a controller and the motors, every tick.

use core::ffi::c_char;
use std::ffi::CStr;

use rsp_experiment::scenario::{SAFETY_RATE_HZ, profile};
use rsp_runtime::control::{Measurement, Reference};
use rsp_runtime::safety::{Decision, Fault, Settings, State, Supervisor};
use rsp_runtime::{ModelError, Vec3};

use crate::args::{self, create};
use crate::control::RspmController;
use crate::error::{Failure, RspmStatus, guard};
use crate::model::RspmModel;
use crate::types::{RspmMeasurement, RspmReference};

/// The supervisor (opaque). One thread at a time may use a supervisor.
pub struct RspmSupervisor(Supervisor);

impl RspmSupervisor {
    /// The handle of `supervisor`.
    pub fn new(supervisor: Supervisor) -> Self {
        Self(supervisor)
    }
}

/// Where the supervisor stands (`rsp_runtime::safety::State`).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RspmState {
    /// The controller's torques pass unchanged.
    Running = 0,
    /// The controller's torques are shaped to keep the motion inside the profile.
    Limiting = 1,
    /// A protective stop: the platform is brought to rest.
    Stopping = 2,
    /// At rest after a stop, holding the pose.
    Holding = 3,
    /// After a spasm: gravity compensated and damped, without stiffness.
    Compliant = 4,
}

impl RspmState {
    /// In the order of `State::EVERY`.
    const EVERY: [Self; 5] = [
        Self::Running,
        Self::Limiting,
        Self::Stopping,
        Self::Holding,
        Self::Compliant,
    ];

    /// The C code of `state`.
    pub fn of(state: State) -> Self {
        State::EVERY
            .iter()
            .zip(Self::EVERY)
            .find_map(|(s, c)| (*s == state).then_some(c))
            .unwrap_or(Self::Holding)
    }
}

/// What the supervisor detected (`rsp_runtime::safety::Fault`'s kinds; its details are in
/// `rspm_supervisor_cause`'s message).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RspmFault {
    /// No fault.
    None = 0,
    /// The tick came late, or not after the one before.
    LateTick = 1,
    /// A measured value is NaN or infinite.
    NonFiniteMeasurement = 2,
    /// A measured value lies beyond its bound.
    MeasurementOutOfRange = 3,
    /// The measured pose's change and its rate disagree.
    Inconsistent = 4,
    /// The measured pose jumped farther than the speed limit allows.
    Jump = 5,
    /// The measurement repeated bit for bit while the platform should have moved.
    FrozenMeasurement = 6,
    /// The model refused the measured pose.
    ModelRefused = 7,
    /// The controller failed, or returned a non-finite torque.
    ControllerFailed = 8,
    /// A torque stayed beyond the profile's for too long.
    Saturated = 9,
    /// The pose lies beyond the hard range.
    HardLimit = 10,
    /// The speed is beyond the profile's.
    Speed = 11,
    /// The interaction estimate is beyond the profile's.
    Interaction = 12,
    /// The interaction rose fast beyond the spasm magnitude.
    Spasm = 13,
}

impl RspmFault {
    /// In the order of `Fault::NAMES`.
    const KINDS: [Self; 13] = [
        Self::LateTick,
        Self::NonFiniteMeasurement,
        Self::MeasurementOutOfRange,
        Self::Inconsistent,
        Self::Jump,
        Self::FrozenMeasurement,
        Self::ModelRefused,
        Self::ControllerFailed,
        Self::Saturated,
        Self::HardLimit,
        Self::Speed,
        Self::Interaction,
        Self::Spasm,
    ];

    /// The C code of `fault`.
    pub fn of(fault: Option<&Fault>) -> Self {
        fault.map_or(Self::None, |f| {
            Fault::NAMES
                .iter()
                .zip(Self::KINDS)
                .find_map(|(n, k)| (*n == f.name()).then_some(k))
                .unwrap_or(Self::None)
        })
    }
}

/// The supervisor's answer at one tick. The codes are `int32_t`, whatever size the C
/// compiler gives an enum.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmDecision {
    /// The torques to send to the motors [N·m].
    pub tau: [f64; 3],
    /// The state after this tick, an `rspm_state` code.
    pub state: i32,
    /// The first fault detected at this tick, an `rspm_fault` code (`RSPM_FAULT_NONE` if
    /// none).
    pub fault: i32,
}

impl From<&Decision> for RspmDecision {
    fn from(d: &Decision) -> Self {
        Self {
            tau: d.tau.into(),
            state: RspmState::of(d.state) as i32,
            fault: RspmFault::of(d.fault.as_ref()) as i32,
        }
    }
}

/// The supervisor enforcing the patient profile at `profile_path` (TOML,
/// docs/safety.md) at the control period `period` [s] (a rate of 500 to 10,000 Hz), in
/// the built-in workspace box. Free it with `rspm_supervisor_free`.
///
/// # Safety
/// `profile_path` is a NUL-terminated string; `out` points to a writable
/// `rspm_supervisor *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_supervisor_load(
    profile_path: *const c_char,
    period: f64,
    out: *mut *mut RspmSupervisor,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        unsafe { args::clear(out) }?;
        // SAFETY: as this function's contract.
        let path = unsafe { args::path(profile_path, "profile_path") }?;
        if !(period.is_finite() && SAFETY_RATE_HZ.contains(&(1.0 / period))) {
            return Err(Failure::Invalid(format!(
                "`period` must give a control rate of {} to {} Hz, the rates the supervisor's \
                 settings hold for, not {period} s",
                SAFETY_RATE_HZ.start(),
                SAFETY_RATE_HZ.end()
            )));
        }
        let name = path.display().to_string();
        let workspace = rsp_model::workspace_box::half_widths();
        let profile =
            profile::load(&path, &name, &workspace).map_err(|p| Failure::File(p.reason))?;
        let supervisor = Supervisor::new(profile, Settings::at_period(period));
        // SAFETY: as this function's contract.
        unsafe { create(out, || Ok(RspmSupervisor(supervisor))) }
    })
}

/// Frees a supervisor; null is ignored.
///
/// # Safety
/// `supervisor` is null or a supervisor from this library not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_supervisor_free(supervisor: *mut RspmSupervisor) {
    // SAFETY: as this function's contract.
    unsafe { args::free(supervisor) }
}

/// One tick of `controller` behind the supervisor: the controller's model evaluated at the
/// measurement (non-finite or out-of-range values are the supervisor's to find, not an
/// error), the controller stepped toward the reference while the state passes its torques
/// on, and the supervisor's decision in `out`. Allocates nothing and takes no lock.
///
/// # Safety
/// `supervisor` and `controller` are live and used by no other thread; `measured`,
/// `reference` point to structs, `out` to a writable struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_supervisor_tick(
    supervisor: *mut RspmSupervisor,
    controller: *mut RspmController,
    measured: *const RspmMeasurement,
    reference: *const RspmReference,
    out: *mut RspmDecision,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (s, c, measured, reference, out) = unsafe {
            (
                args::output(supervisor, "supervisor")?,
                args::output(controller, "controller")?,
                args::input(measured, "measured")?,
                args::input(reference, "reference")?,
                args::output(out, "out")?,
            )
        };
        let decision = s.0.tick(
            &*c.model.generated,
            &mut *c.law,
            &Measurement::from(measured),
            &Reference::from(reference),
        );
        *out = RspmDecision::from(&decision);
        Ok(())
    })
}

/// One tick for a controller of your own: `tau` [N·m] (3 doubles) its torques (any
/// non-finite one: it failed), `model` the model it controls with, evaluated here at the
/// measurement; the decision in `out`. Allocates nothing and takes no lock.
///
/// # Safety
/// `supervisor` is live and used by no other thread, `model` is live; `measured` points to
/// a struct, `tau` to 3 doubles, `out` to a writable struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_supervisor_step(
    supervisor: *mut RspmSupervisor,
    model: *const RspmModel,
    measured: *const RspmMeasurement,
    tau: *const f64,
    out: *mut RspmDecision,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (s, m, measured, tau, out) = unsafe {
            (
                args::output(supervisor, "supervisor")?,
                args::input(model, "model")?,
                args::input(measured, "measured")?,
                args::input(tau.cast::<[f64; 3]>(), "tau")?,
                args::output(out, "out")?,
            )
        };
        let measured = Measurement::from(measured);
        let tau = Vec3::from(*tau);
        let command = if tau.iter().all(|t| t.is_finite()) {
            Ok(tau)
        } else {
            Err(ModelError::NonFiniteOutput { output: "tau" })
        };
        let terms = m.generated.terms(&measured.x, &measured.xdot);
        let decision = s.0.step(&measured, terms.as_ref().map_err(|e| *e), command);
        *out = RspmDecision::from(&decision);
        Ok(())
    })
}

/// Resumes running after a stop (an operator's explicit reset) at the measurement, which
/// must be valid, inside the hard range and at rest: else `RSPM_STATUS_REFUSED`, with
/// the reason in `rspm_last_error()`.
///
/// # Safety
/// `supervisor` is live and used by no other thread; `measured` points to a struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_supervisor_reset(
    supervisor: *mut RspmSupervisor,
    measured: *const RspmMeasurement,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (s, measured) = unsafe {
            (
                args::output(supervisor, "supervisor")?,
                args::input(measured, "measured")?,
            )
        };
        s.0.reset(&Measurement::from(measured))
            .map_err(|e| Failure::Refused(e.to_string()))
    })
}

/// The supervisor's state now, an `rspm_state` code.
///
/// # Safety
/// `supervisor` is live; `out` points to a writable `int32_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_supervisor_state(
    supervisor: *const RspmSupervisor,
    out: *mut i32,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (s, out) = unsafe {
            (
                args::input(supervisor, "supervisor")?,
                args::output(out, "out")?,
            )
        };
        *out = RspmState::of(s.0.state()) as i32;
        Ok(())
    })
}

/// The fault that stopped the supervisor, if it stands stopped: its `rspm_fault` code in
/// `kind` (`RSPM_FAULT_NONE` if none), the time it was detected in `t` [s] (NaN if none),
/// and what happened in words in `message` (UTF-8, NUL-terminated, cut at a character to
/// fit `capacity` bytes; `message` may be null when `capacity` is 0).
///
/// # Safety
/// `supervisor` is live; `kind` and `t` point to writable values, `message` to `capacity`
/// writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_supervisor_cause(
    supervisor: *const RspmSupervisor,
    kind: *mut i32,
    t: *mut f64,
    message: *mut c_char,
    capacity: usize,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (s, kind, t) = unsafe {
            (
                args::input(supervisor, "supervisor")?,
                args::output(kind, "kind")?,
                args::output(t, "t")?,
            )
        };
        if capacity > 0 && message.is_null() {
            return Err(Failure::Null("message"));
        }
        let cause = s.0.cause();
        if capacity > 0 {
            let text = cause.map(|(_, f)| f.to_string()).unwrap_or_default();
            let mut take = text.len().min(capacity - 1);
            while !text.is_char_boundary(take) {
                take -= 1;
            }
            // SAFETY: `message` holds `capacity` bytes by the caller's contract; `take` <
            // `capacity`, so the text and its NUL fit.
            unsafe {
                core::ptr::copy_nonoverlapping(text.as_ptr(), message.cast::<u8>(), take);
                *message.add(take) = 0;
            }
        }
        *kind = RspmFault::of(cause.as_ref().map(|(_, f)| f)) as i32;
        *t = cause.map_or(f64::NAN, |(at, _)| at);
        Ok(())
    })
}

/// The name of a state code (`"running"`, …) or a fault code (`"late_tick"`, …; `"none"`),
/// static strings; `"unknown"` for a code that is none.
#[unsafe(no_mangle)]
pub extern "C" fn rspm_state_name(state: i32) -> *const c_char {
    name_of(
        RspmState::EVERY
            .iter()
            .zip(State::EVERY)
            .find(|(c, _)| **c as i32 == state)
            .map(|(_, s)| s.name()),
    )
}

/// The name of a fault code (`"late_tick"`, `"spasm"`, …; `"none"` for `RSPM_FAULT_NONE`),
/// a static string; `"unknown"` for a code that is none.
#[unsafe(no_mangle)]
pub extern "C" fn rspm_fault_name(fault: i32) -> *const c_char {
    if fault == RspmFault::None as i32 {
        return c"none".as_ptr();
    }
    name_of(
        RspmFault::KINDS
            .iter()
            .zip(Fault::NAMES)
            .find(|(c, _)| **c as i32 == fault)
            .map(|(_, n)| n),
    )
}

/// The NUL-terminated copy of a state's or fault's name.
fn name_of(name: Option<&'static str>) -> *const c_char {
    // The names are a fixed, small set: each has its C string here.
    const NAMES: [&CStr; 18] = [
        c"running",
        c"limiting",
        c"stopping",
        c"holding",
        c"compliant",
        c"late_tick",
        c"non_finite_measurement",
        c"measurement_out_of_range",
        c"inconsistent",
        c"jump",
        c"frozen_measurement",
        c"model_refused",
        c"controller_failed",
        c"saturated",
        c"hard_limit",
        c"speed",
        c"interaction",
        c"spasm",
    ];
    name.and_then(|n| NAMES.iter().find(|c| c.to_bytes() == n.as_bytes()))
        .map_or(c"unknown".as_ptr(), |c| c.as_ptr())
}
