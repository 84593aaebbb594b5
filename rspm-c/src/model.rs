//! The model handle: the built-in robot or any model file, evaluated by the generated
//! closed-form code (baked for the built-in robot, parametric for a model file).

use core::ffi::c_char;
use std::ffi::CString;

use rsp_experiment::error::chain;
use rsp_model::shipped;
use rsp_model::{ModelParams, NumericModel, model_file};
use rsp_runtime::bounds::{POSE, RATE, TORQUE};
use rsp_runtime::{Model, Vec3};

use crate::args::{self, create, put_vec3, vec3};
use crate::error::{Failure, RspmStatus, at_pose, guard};
use crate::types::{RspmAcceleration, RspmDynamics, RspmKinematics, RspmTerms};

/// A robot's model (opaque). Immutable once made: one model may be evaluated from any
/// number of threads at once.
pub struct RspmModel {
    /// Its parameters (what the controllers' gains and a supervisor's model derive from).
    pub params: ModelParams,
    /// The generated model every evaluation runs.
    pub generated: Box<dyn Model + Send + Sync>,
    /// The numeric reference, whose Newton iteration is the forward kinematics.
    reference: NumericModel,
    /// Whether `generated` is the built-in robot's baked code (else the parametric code).
    baked: bool,
    /// The robot's name, for C.
    name: CString,
}

impl RspmModel {
    /// The generated parametric model of `params`: what a scenario's controllers believe.
    pub fn parametric(params: ModelParams) -> Result<Self, Failure> {
        let generated = Box::new(shipped::parametric(&params));
        Self::with(params, generated, false)
    }

    /// The built-in robot on its baked code.
    fn builtin() -> Result<Self, Failure> {
        let params = model_file::load_default().map_err(|e| Failure::File(chain(&e)))?;
        Self::with(params, Box::new(shipped::ankle_3rcc::model()), true)
    }

    /// Another model of the same robot on the same code (what a controller owns).
    pub fn duplicate(&self) -> Result<Self, Failure> {
        if self.baked {
            Self::builtin()
        } else {
            Self::parametric(self.params.clone())
        }
    }

    fn with(
        params: ModelParams,
        generated: Box<dyn Model + Send + Sync>,
        baked: bool,
    ) -> Result<Self, Failure> {
        let name = CString::new(params.name.clone()).map_err(|_| {
            Failure::File(format!("the model's name {:?} holds a NUL", params.name))
        })?;
        Ok(Self {
            reference: NumericModel::new(params.clone()),
            params,
            generated,
            baked,
            name,
        })
    }
}

/// The built-in robot (the paper's ARAS ankle robot), its parameters baked into the
/// generated code. Free it with `rspm_model_free`.
///
/// # Safety
/// `out` points to a writable `rspm_model *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_model_builtin(out: *mut *mut RspmModel) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        unsafe { create(out, RspmModel::builtin) }
    })
}

/// The robot of the model file at `path` (TOML, docs/model.md), on the generated
/// parametric code. Free it with `rspm_model_free`.
///
/// # Safety
/// `path` is a NUL-terminated string; `out` points to a writable `rspm_model *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_model_load(
    path: *const c_char,
    out: *mut *mut RspmModel,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        unsafe { args::clear(out) }?;
        // SAFETY: as this function's contract.
        let path = unsafe { args::path(path, "path") }?;
        // SAFETY: as this function's contract.
        unsafe {
            create(out, || {
                let params = model_file::load(&path).map_err(|e| Failure::File(chain(&e)))?;
                RspmModel::parametric(params)
            })
        }
    })
}

/// Frees a model; null is ignored.
///
/// # Safety
/// `model` is null or a model from this library not yet freed, and no controller or
/// supervisor call is using it.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_model_free(model: *mut RspmModel) {
    // SAFETY: as this function's contract.
    unsafe { args::free(model) }
}

/// The robot's name (from its model file), valid while the model lives; null for a null
/// model.
///
/// # Safety
/// `model` is null or a live model.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_model_name(model: *const RspmModel) -> *const c_char {
    // SAFETY: as this function's contract.
    match unsafe { args::input(model, "model") } {
        Ok(m) => m.name.as_ptr(),
        Err(_) => core::ptr::null(),
    }
}

/// Inverse kinematics and the Jacobians at the pose `x` [rad] (3 doubles).
///
/// # Safety
/// `model` is a live model, `x` points to 3 doubles, `out` to a writable struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_model_kinematics(
    model: *const RspmModel,
    x: *const f64,
    out: *mut RspmKinematics,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (m, x, out) = unsafe {
            (
                args::input(model, "model")?,
                vec3(x, "x", &POSE)?,
                args::output(out, "out")?,
            )
        };
        let k = m
            .generated
            .kinematics(&x)
            .map_err(at_pose("rspm_model_kinematics", &x))?;
        *out = RspmKinematics::from(&k);
        Ok(())
    })
}

/// Forward kinematics: the pose `x_out` [rad] at which the actuated joints stand at
/// `theta` [rad], by Newton's method from `guess` [rad] (null: home), on the model's
/// working mode.
///
/// # Safety
/// `model` is a live model; `theta` and `x_out` point to 3 doubles, `guess` too unless
/// null.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_model_forward_kinematics(
    model: *const RspmModel,
    theta: *const f64,
    guess: *const f64,
    x_out: *mut f64,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (m, theta) = unsafe { (args::input(model, "model")?, vec3(theta, "theta", &POSE)?) };
        let guess = if guess.is_null() {
            Vec3::zeros()
        } else {
            // SAFETY: as this function's contract.
            unsafe { vec3(guess, "guess", &POSE) }?
        };
        let x = m
            .reference
            .forward_kinematics(&theta, &guess)
            .map_err(at_pose(
                "rspm_model_forward_kinematics from the guess",
                &guess,
            ))?;
        // SAFETY: as this function's contract.
        unsafe { put_vec3(x_out, "x_out", &x) }
    })
}

/// The dynamics matrices at `x` [rad], `xdot` [rad/s].
///
/// # Safety
/// `model` is a live model, `x` and `xdot` point to 3 doubles, `out` to a writable struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_model_dynamics(
    model: *const RspmModel,
    x: *const f64,
    xdot: *const f64,
    out: *mut RspmDynamics,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (m, x, xdot, out) = unsafe {
            (
                args::input(model, "model")?,
                vec3(x, "x", &POSE)?,
                vec3(xdot, "xdot", &RATE)?,
                args::output(out, "out")?,
            )
        };
        let d = m
            .generated
            .dynamics(&x, &xdot)
            .map_err(at_pose("rspm_model_dynamics", &x))?;
        *out = RspmDynamics::from(&d);
        Ok(())
    })
}

/// What a controller and the observer need at one tick, at `x` [rad], `xdot` [rad/s].
///
/// # Safety
/// `model` is a live model, `x` and `xdot` point to 3 doubles, `out` to a writable struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_model_terms(
    model: *const RspmModel,
    x: *const f64,
    xdot: *const f64,
    out: *mut RspmTerms,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (m, x, xdot, out) = unsafe {
            (
                args::input(model, "model")?,
                vec3(x, "x", &POSE)?,
                vec3(xdot, "xdot", &RATE)?,
                args::output(out, "out")?,
            )
        };
        let t = m
            .generated
            .terms(&x, &xdot)
            .map_err(at_pose("rspm_model_terms", &x))?;
        out.set(&t);
        Ok(())
    })
}

/// Forward dynamics: the acceleration at `x` [rad], `xdot` [rad/s] under the actuator
/// torques `tau` [N·m] and the external moment on the platform `moment` [N·m] (about the
/// centre, world frame; null: none).
///
/// # Safety
/// `model` is a live model; `x`, `xdot` and `tau` point to 3 doubles, `moment` too unless
/// null; `out` to a writable struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn rspm_model_forward_dynamics(
    model: *const RspmModel,
    x: *const f64,
    xdot: *const f64,
    tau: *const f64,
    moment: *const f64,
    out: *mut RspmAcceleration,
) -> RspmStatus {
    guard(|| {
        // SAFETY: as this function's contract.
        let (m, x, xdot, tau, out) = unsafe {
            (
                args::input(model, "model")?,
                vec3(x, "x", &POSE)?,
                vec3(xdot, "xdot", &RATE)?,
                vec3(tau, "tau", &TORQUE)?,
                args::output(out, "out")?,
            )
        };
        let moment = if moment.is_null() {
            Vec3::zeros()
        } else {
            // SAFETY: as this function's contract.
            unsafe { vec3(moment, "moment", &TORQUE) }?
        };
        let a = m
            .generated
            .forward_dynamics(&x, &xdot, &tau, &moment)
            .map_err(at_pose("rspm_model_forward_dynamics", &x))?;
        *out = RspmAcceleration::from(&a);
        Ok(())
    })
}
