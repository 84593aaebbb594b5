//! The controller handle (every controller the scenario schema names), the momentum
//! observer and the ankle's linear predictive model.

use core::ffi::c_char;
use std::ffi::CString;

use rsp_experiment::run::build_controller;
use rsp_experiment::scenario::{ControllerKind, Gains};
use rsp_runtime::bounds::{POSE, RATE, TORQUE};
use rsp_runtime::control::{Controller, Measurement, Reference};
use rsp_runtime::resistance::{Lpm, MomentumObserver};
use rsp_runtime::{Terms, Vec3};

use crate::args::{self, checked, create, put_vec3, vec3};
use crate::error::{Failure, RspmStatus, at_pose, guard};
use crate::gains::RspmGains;
use crate::model::RspmModel;
use crate::types::{RspmMeasurement, RspmReference, RspmTerms};

/// A controller (opaque) with its own model, which `rspm_controller_step` evaluates at
/// each measurement. One thread at a time may use a controller.
pub struct RspmController {
    pub(crate) law: Box<dyn Controller + Send + Sync>,
    pub(crate) model: RspmModel,
    /// The model at the latest step's measurement (or the terms it was given).
    terms: Terms,
    name: CString,
}

impl RspmController {
    /// `kind` on `model` with `gains`, and the LPM with the observer's gain [1/s] for the
    /// ankle-compensating controllers.
    pub fn new(
        kind: ControllerKind,
        model: RspmModel,
        gains: &Gains,
        lpm: Option<(Lpm, f64)>,
    ) -> Result<Self, Failure> {
        let period = gains.stbc.period;
        let law = build_controller(kind, gains, lpm, period).ok_or_else(|| {
            Failure::Invalid(format!(
                "`{}` compensates the ankle: it needs an LPM (`lpm`) and a positive observer gain",
                kind.name()
            ))
        })?;
        Ok(Self::with_law(kind, law, model))
    }

    /// The controller `law` of `kind` on `model`.
    pub fn with_law(
        kind: ControllerKind,
        law: Box<dyn Controller + Send + Sync>,
        model: RspmModel,
    ) -> Self {
        Self {
            law,
            model,
            terms: Terms::default(),
            name: CString::new(kind.name()).unwrap_or_default(),
        }
    }
}

/// The controller named `name`, one of `ControllerKind::EVERY`.
pub fn kind(name: &str) -> Result<ControllerKind, Failure> {
    ControllerKind::from_name(name).ok_or_else(|| {
        Failure::Invalid(format!(
            "`name`: no controller {name:?}; the controllers are {}",
            ControllerKind::EVERY.map(ControllerKind::name).join(", ")
        ))
    })
}

/// The ankle's linear predictive model: `F_r0 + K·theta`, `K = K_df` for `theta > 0`,
/// `K_pf` otherwise (theta the platform's [rad]).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RspmLpm {
    /// `F_r0` [N·m].
    pub f_r0: f64,
    /// `K_df` [N·m/rad].
    pub k_df: f64,
    /// `K_pf` [N·m/rad].
    pub k_pf: f64,
}

impl RspmLpm {
    fn lpm(&self) -> Result<Lpm, Failure> {
        let v = [self.f_r0, self.k_df, self.k_pf];
        if v.iter().all(|c| c.is_finite()) {
            Ok(Lpm {
                f_r0: self.f_r0,
                k_df: self.k_df,
                k_pf: self.k_pf,
            })
        } else {
            Err(Failure::Invalid(format!("`lpm` must be finite, not {v:?}")))
        }
    }
}

/// Fills `out` with Table III's gains and the project's choices for the control period
/// `period` [s], SMC + TDE's `Mbar` from `model` at home.
///
/// # Safety
/// `model` is a live model, `out` points to a writable struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_gains_default(
    model: *const RspmModel,
    period: f64,
    out: *mut RspmGains,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (m, out) = unsafe { (args::input(model, "model")?, args::output(out, "out")?) };
        if !(period.is_finite() && period > 0.0) {
            return Err(Failure::Invalid(format!(
                "`period` must be a positive number of seconds, not {period}"
            )));
        }
        let gains = Gains::defaults(period)
            .with_model(&m.params)
            .map_err(at_pose("rspm_gains_default (Mbar)", &Vec3::zeros()))?;
        *out = RspmGains::from(&gains);
        Ok(())
    })
}

/// The controller `name` (`"stbc"`, `"ctc"`, `"smc"`, `"smc-tde"`, `"stbc-elementwise"`,
/// `"stbc-integral"`, `"stbc+lpm"`, `"stbc+rlpm"`, `"ctc+rlpm"`) on a copy of `model`
/// with `gains`. The ankle-compensating ones need `lpm` and, for the RLPM,
/// `observer_gain` [1/s] > 0; the others ignore both (`lpm` may be null). Free it with
/// `rspm_controller_free`.
///
/// # Safety
/// `model` is a live model, `name` a NUL-terminated string, `gains` points to a struct,
/// `lpm` to one or is null, `out` to a writable `rspm_controller *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_controller_new(
    model: *const RspmModel,
    name: *const c_char,
    gains: *const RspmGains,
    lpm: *const RspmLpm,
    observer_gain: f64,
    out: *mut *mut RspmController,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        unsafe { args::clear(out) }?;
        // SAFETY: as this function's contract.
        let (m, name, gains) = unsafe {
            (
                args::input(model, "model")?,
                args::text(name, "name")?,
                args::input(gains, "gains")?,
            )
        };
        let kind = kind(name)?;
        let gains = gains.resolve()?;
        let lpm = if lpm.is_null() || !kind.needs_lpm() {
            None
        } else {
            // SAFETY: as this function's contract.
            let l = unsafe { args::input(lpm, "lpm") }?.lpm()?;
            let observing = matches!(kind, ControllerKind::StbcRlpm | ControllerKind::CtcRlpm);
            if observing && !(observer_gain.is_finite() && observer_gain > 0.0) {
                return Err(Failure::Invalid(format!(
                    "`observer_gain` must be positive [1/s] for `{name}`, not {observer_gain}"
                )));
            }
            Some((l, observer_gain))
        };
        let model = m.duplicate()?;
        // SAFETY: as this function's contract.
        unsafe { create(out, || RspmController::new(kind, model, &gains, lpm)) }
    })
}

/// Frees a controller; null is ignored.
///
/// # Safety
/// `controller` is null or a controller from this library not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_controller_free(controller: *mut RspmController) {
    // SAFETY: as this function's contract.
    unsafe { args::free(controller) }
}

/// The controller's name, a string valid while it lives; null for a null controller.
///
/// # Safety
/// `controller` is null or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_controller_name(controller: *const RspmController) -> *const c_char {
    // SAFETY: as this function's contract.
    match unsafe { args::input(controller, "controller") } {
        Ok(c) => c.name.as_ptr(),
        Err(_) => core::ptr::null(),
    }
}

/// The controller's own model, valid while the controller lives (for the supervisor's
/// `rspm_supervisor_tick`, or to evaluate what it believes); null for a null controller.
///
/// # Safety
/// `controller` is null or a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_controller_model(
    controller: *const RspmController,
) -> *const RspmModel {
    // SAFETY: as this function's contract.
    match unsafe { args::input(controller, "controller") } {
        Ok(c) => &c.model,
        Err(_) => core::ptr::null(),
    }
}

/// Forgets the controller's internal state (adaptation, delayed samples).
///
/// # Safety
/// `controller` is a live controller.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_controller_reset(controller: *mut RspmController) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        unsafe { args::output(controller, "controller") }?
            .law
            .reset();
        Ok(())
    })
}

/// The measurement and the reference, finite and within their bounds.
pub fn inputs(
    measured: &RspmMeasurement,
    reference: &RspmReference,
) -> Result<(Measurement, Reference), Failure> {
    if !measured.t.is_finite() {
        let input = "measured.t";
        let e = rsp_runtime::ModelError::NonFiniteInput { input, index: 0 };
        return Err(Failure::Model("an input", None, e));
    }
    Ok((
        Measurement {
            t: measured.t,
            x: checked(&measured.x, "measured.x", &POSE)?,
            xdot: checked(&measured.xdot, "measured.xdot", &RATE)?,
        },
        Reference {
            x: checked(&reference.x, "reference.x", &POSE)?,
            xdot: checked(&reference.xdot, "reference.xdot", &RATE)?,
            xddot: checked(
                &reference.xddot,
                "reference.xddot",
                &rsp_runtime::bounds::ACCELERATION,
            )?,
        },
    ))
}

/// One tick: the torques `tau` [N·m] (3 doubles) to hold until the next tick, from the
/// measurement and the reference, with the controller's model evaluated at the
/// measurement. Allocates nothing and takes no lock.
///
/// # Safety
/// `controller` is a live controller used by no other thread; `measured` and `reference`
/// point to structs, `tau` to 3 writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_controller_step(
    controller: *mut RspmController,
    measured: *const RspmMeasurement,
    reference: *const RspmReference,
    tau: *mut f64,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (c, measured, reference, tau) = unsafe {
            (
                args::output(controller, "controller")?,
                args::input(measured, "measured")?,
                args::input(reference, "reference")?,
                args::output(tau.cast::<[f64; 3]>(), "tau")?,
            )
        };
        let (m, r) = inputs(measured, reference)?;
        c.terms = c.model.generated.terms(&m.x, &m.xdot).map_err(at_pose(
            "rspm_controller_step (the controller's model)",
            &m.x,
        ))?;
        let out = c
            .law
            .step(&m, &r, &c.terms)
            .map_err(at_pose(c.law.name(), &m.x))?;
        *tau = out.into();
        Ok(())
    })
}

/// One tick with the controller's model given as `terms` (evaluated by the caller at the
/// measurement, and shared with an observer): as `rspm_controller_step` otherwise.
///
/// # Safety
/// As `rspm_controller_step`; `terms` points to a struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_controller_step_terms(
    controller: *mut RspmController,
    measured: *const RspmMeasurement,
    reference: *const RspmReference,
    terms: *const RspmTerms,
    tau: *mut f64,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (c, measured, reference, terms, tau) = unsafe {
            (
                args::output(controller, "controller")?,
                args::input(measured, "measured")?,
                args::input(reference, "reference")?,
                args::input(terms, "terms")?,
                args::output(tau.cast::<[f64; 3]>(), "tau")?,
            )
        };
        let (m, r) = inputs(measured, reference)?;
        c.terms = terms.checked()?;
        let out = c
            .law
            .step(&m, &r, &c.terms)
            .map_err(at_pose(c.law.name(), &m.x))?;
        *tau = out.into();
        Ok(())
    })
}

/// The model's terms at the latest step (what an observer shares).
///
/// # Safety
/// `controller` is a live controller, `out` points to a writable struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_controller_terms(
    controller: *const RspmController,
    out: *mut RspmTerms,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (c, out) = unsafe {
            (
                args::input(controller, "controller")?,
                args::output(out, "out")?,
            )
        };
        *out = RspmTerms::from(&c.terms);
        Ok(())
    })
}

/// The compensating controllers' estimate of the external joint torques at the last step:
/// `predicted` by the LPM and `observed` by the momentum observer [N·m] (3 doubles each;
/// their sum is what the controller compensates). `RSPM_STATUS_INVALID_ARGUMENT` for a
/// controller that estimates none.
///
/// # Safety
/// `controller` is a live controller; `predicted` and `observed` point to 3 writable
/// doubles each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_controller_external_estimate(
    controller: *const RspmController,
    predicted: *mut f64,
    observed: *mut f64,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (c, predicted, observed) = unsafe {
            (
                args::input(controller, "controller")?,
                args::output(predicted.cast::<[f64; 3]>(), "predicted")?,
                args::output(observed.cast::<[f64; 3]>(), "observed")?,
            )
        };
        let e = c
            .law
            .external_torque_estimate()
            .ok_or(Failure::NoEstimate(c.law.name()))?;
        *predicted = e.predicted.into();
        *observed = e.observed.into();
        Ok(())
    })
}

/// The LPM's predicted platform moment [N·m] (3 doubles; about the centre, world frame)
/// at the pose `x` [rad].
///
/// # Safety
/// `lpm` points to a struct; `x` and `moment` to 3 doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_lpm_moment(
    lpm: *const RspmLpm,
    x: *const f64,
    moment: *mut f64,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (l, x) = unsafe { (args::input(lpm, "lpm")?.lpm()?, vec3(x, "x", &POSE)?) };
        let m = finite_output("moment", l.moment(&x))?;
        // SAFETY: as this function's contract.
        unsafe { put_vec3(moment, "moment", &m) }
    })
}

/// The momentum observer (opaque): the torques the model does not explain, from the
/// model's terms and the measured rate. One thread at a time may use an observer.
pub struct RspmObserver(MomentumObserver);

/// A momentum observer with gain `K = diag(gain)` [1/s] (3 doubles, positive) at the
/// control period `period` [s]. Free it with `rspm_observer_free`.
///
/// # Safety
/// `gain` points to 3 doubles, `out` to a writable `rspm_observer *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_observer_new(
    gain: *const f64,
    period: f64,
    out: *mut *mut RspmObserver,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        unsafe { args::clear(out) }?;
        // SAFETY: as this function's contract.
        let gain = unsafe { vec3(gain, "gain", &RATE) }?;
        if gain.iter().any(|k| *k <= 0.0) || !(period.is_finite() && period > 0.0) {
            return Err(Failure::Invalid(format!(
                "`gain` must be positive [1/s] and `period` a positive number of seconds, not {:?} and {period}",
                [gain.x, gain.y, gain.z]
            )));
        }
        // SAFETY: as this function's contract.
        unsafe {
            create(out, || {
                Ok(RspmObserver(MomentumObserver::new(gain, period)))
            })
        }
    })
}

/// Frees an observer; null is ignored.
///
/// # Safety
/// `observer` is null or an observer from this library not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_observer_free(observer: *mut RspmObserver) {
    // SAFETY: as this function's contract.
    unsafe { args::free(observer) }
}

/// The estimate `r(k)` [N·m] (3 doubles) of the torques the model does not explain, from
/// the model's `terms` at the measurement and the measured rate `xdot` [rad/s].
///
/// # Safety
/// `observer` is a live observer; `terms` points to a struct, `xdot` and `r` to 3 doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_observer_estimate(
    observer: *mut RspmObserver,
    terms: *const RspmTerms,
    xdot: *const f64,
    r: *mut f64,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (o, terms, xdot, r) = unsafe {
            (
                args::output(observer, "observer")?,
                args::input(terms, "terms")?,
                vec3(xdot, "xdot", &RATE)?,
                args::output(r.cast::<[f64; 3]>(), "r")?,
            )
        };
        let terms = terms.checked()?;
        // The estimate is checked before the observer keeps anything of this tick.
        let mut trial = o.0;
        let estimate = finite_output("r", trial.estimate(&terms, &xdot))?;
        o.0 = trial;
        *r = estimate.into();
        Ok(())
    })
}

/// Closes the observer's tick: `tau_known` [N·m] (3 doubles) is what acts on the plant
/// besides the unknown torque (the actuators' torques, and any modelled external torque).
///
/// # Safety
/// `observer` is a live observer; `terms` points to a struct, `tau_known` to 3 doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_observer_advance(
    observer: *mut RspmObserver,
    terms: *const RspmTerms,
    tau_known: *const f64,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (o, terms, tau) = unsafe {
            (
                args::output(observer, "observer")?,
                args::input(terms, "terms")?,
                vec3(tau_known, "tau_known", &TORQUE)?,
            )
        };
        o.0.advance(&terms.checked()?, &tau);
        Ok(())
    })
}

/// `v`, if finite: else the output `name` is refused (extreme inputs).
fn finite_output(name: &'static str, v: Vec3) -> Result<Vec3, Failure> {
    rsp_runtime::model::ensure_finite_output(name, &v).map_err(crate::error::model("the call"))?;
    Ok(v)
}

/// Forgets everything the observer integrated.
///
/// # Safety
/// `observer` is a live observer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_observer_reset(observer: *mut RspmObserver) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        unsafe { args::output(observer, "observer") }?.0.reset();
        Ok(())
    })
}
