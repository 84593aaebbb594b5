//! Reading the caller's pointers: null and misaligned pointers are errors naming the
//! argument, vectors are checked against `rsp_runtime::bounds` before any arithmetic.

use core::ffi::{CStr, c_char};
use std::path::PathBuf;

use rsp_runtime::Vec3;
use rsp_runtime::bounds::Bound;
use rsp_runtime::model::ensure_finite;

use crate::error::{Failure, model};

/// `*p`, if `p` is non-null and aligned.
///
/// # Safety
/// A non-null, aligned `p` points to a valid `T` for the call's duration.
pub unsafe fn input<'a, T>(p: *const T, name: &'static str) -> Result<&'a T, Failure> {
    if p.is_null() {
        Err(Failure::Null(name))
    } else if !p.is_aligned() {
        Err(Failure::Misaligned(name))
    } else {
        // SAFETY: non-null and aligned; valid by the caller's contract.
        Ok(unsafe { &*p })
    }
}

/// `&mut *p`, if `p` is non-null and aligned.
///
/// # Safety
/// A non-null, aligned `p` points to a valid `T` for the call's duration, aliased by no
/// other argument.
pub unsafe fn output<'a, T>(p: *mut T, name: &'static str) -> Result<&'a mut T, Failure> {
    if p.is_null() {
        Err(Failure::Null(name))
    } else if !p.is_aligned() {
        Err(Failure::Misaligned(name))
    } else {
        // SAFETY: non-null and aligned; valid and unaliased by the caller's contract.
        Ok(unsafe { &mut *p })
    }
}

/// The three doubles at `p`, finite and within `bound`.
///
/// # Safety
/// A non-null, aligned `p` points to three readable doubles.
pub unsafe fn vec3(
    p: *const f64,
    name: &'static str,
    bound: &'static Bound,
) -> Result<Vec3, Failure> {
    // SAFETY: as this function's contract.
    let v = unsafe { input(p.cast::<[f64; 3]>(), name) }?;
    checked(v, name, bound)
}

/// `v`, finite and within `bound`.
pub fn checked(v: &[f64; 3], name: &'static str, bound: &'static Bound) -> Result<Vec3, Failure> {
    let v = Vec3::from(*v);
    // One comparison a component when all is well (a NaN fails it too); the error, when
    // not, says which check and which component.
    if v.iter().all(|c| c.abs() <= bound.max_abs) {
        return Ok(v);
    }
    ensure_finite(name, &v)
        .and_then(|()| bound.check(name, v.as_slice()))
        .map_err(model("an input"))?;
    Ok(v)
}

/// Writes `v` to the three doubles at `p`.
///
/// # Safety
/// A non-null, aligned `p` points to three writable doubles.
pub unsafe fn put_vec3(p: *mut f64, name: &'static str, v: &Vec3) -> Result<(), Failure> {
    // SAFETY: as this function's contract.
    let out = unsafe { output(p.cast::<[f64; 3]>(), name) }?;
    *out = (*v).into();
    Ok(())
}

/// The UTF-8 text of the NUL-terminated string at `p`.
///
/// # Safety
/// A non-null `p` points to a NUL-terminated string.
pub unsafe fn text<'a>(p: *const c_char, name: &'static str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(Failure::Null(name));
    }
    // SAFETY: non-null and NUL-terminated by the caller's contract.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| Failure::Invalid(format!("`{name}` is not UTF-8")))
}

/// The file path at `p`.
///
/// # Safety
/// As [`text`].
pub unsafe fn path(p: *const c_char, name: &'static str) -> Result<PathBuf, Failure> {
    // SAFETY: as this function's contract.
    Ok(PathBuf::from(unsafe { text(p, name) }?))
}

/// Sets `*out` to null: the first thing a constructor does, so that `*out` is null
/// whatever check fails after.
///
/// # Safety
/// A non-null, aligned `out` points to a writable pointer.
pub unsafe fn clear<T>(out: *mut *mut T) -> Result<(), Failure> {
    // SAFETY: as this function's contract.
    *unsafe { output(out, "out") }? = core::ptr::null_mut();
    Ok(())
}

/// Hands a new object to the caller through `out`: `*out` is the object, or null if
/// `make` fails.
///
/// # Safety
/// A non-null, aligned `out` points to a writable pointer.
pub unsafe fn create<T>(
    out: *mut *mut T,
    make: impl FnOnce() -> Result<T, Failure>,
) -> Result<(), Failure> {
    // SAFETY: as this function's contract.
    let slot = unsafe { output(out, "out") }?;
    *slot = core::ptr::null_mut();
    *slot = Box::into_raw(Box::new(make()?));
    Ok(())
}

/// Frees an object [`create`] handed out; null is ignored.
///
/// # Safety
/// `p` is null or came from [`create`] for the same `T` and was not freed.
pub unsafe fn free<T>(p: *mut T) {
    if !p.is_null() {
        // SAFETY: from Box::into_raw, freed once by the caller's contract.
        drop(unsafe { Box::from_raw(p) });
    }
}
