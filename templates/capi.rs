//! The C ABI (feature `capi`), declared in `include/{{ crate_ident }}.h`: a caller-owned
//! [`Controller`] (its size is [`{{ crate_ident }}_size`], no heap) and three calls, each
//! returning one of the error codes below.
//!
//! This is the crate's only `unsafe` code, and why: a C caller passes raw pointers, and
//! reading through one is a promise the compiler cannot check (that it points to valid
//! memory of the stated size). Each function checks for null; the header states the sizes
//! (P measurements in, U torques out).
#![allow(unsafe_code)]

use crate::{Controller, StepError, P, U};

/// The call succeeded.
pub const OK: i32 = 0;
/// A pointer argument was null.
pub const ERR_NULL: i32 = 1;
/// A measurement was NaN or infinite: the controller state and `u` are untouched.
pub const ERR_NON_FINITE: i32 = 2;
/// The update would overflow: the controller state and `u` are untouched.
pub const ERR_DIVERGED: i32 = 3;

/// The size in bytes of the caller-owned controller (`sizeof({{ crate_ident }}_t)` in C).
#[no_mangle]
pub extern "C" fn {{ crate_ident }}_size() -> usize {
    core::mem::size_of::<Controller>()
}

/// Puts a controller at the operating point (x̂ = 0) in `ctrl`, which may be uninitialized.
///
/// # Safety
/// `ctrl` is null or points to writable memory of [`{{ crate_ident }}_size`] bytes, aligned
/// as a `{{ c_real }}`.
#[no_mangle]
pub unsafe extern "C" fn {{ crate_ident }}_init(ctrl: *mut Controller) -> i32 {
    if ctrl.is_null() {
        return ERR_NULL;
    }
    // SAFETY: non-null and, by the caller's promise, room for a Controller; `write` does
    // not read the old (possibly uninitialized) bytes.
    unsafe { ctrl.write(Controller::new()) };
    OK
}

/// Back to the operating point (x̂ = 0).
///
/// # Safety
/// `ctrl` is null or points to a controller set up by [`{{ crate_ident }}_init`].
#[no_mangle]
pub unsafe extern "C" fn {{ crate_ident }}_reset(ctrl: *mut Controller) -> i32 {
    // SAFETY: null or a valid, initialized controller (the caller's promise).
    match unsafe { ctrl.as_mut() } {
        Some(c) => {
            c.reset();
            OK
        }
        None => ERR_NULL,
    }
}

/// One sample: reads `y` (P measurements, physical units, in the header's sensor order),
/// writes the torque to `u` (U values, N·m or N, in the actuator order), then updates the
/// estimate. On an error `u` and the state are untouched.
///
/// # Safety
/// Each pointer is null or valid: `ctrl` an initialized controller, `y` P readable
/// `{{ c_real }}`s, `u` U writable `{{ c_real }}`s, `u` not overlapping the others.
#[no_mangle]
pub unsafe extern "C" fn {{ crate_ident }}_step(
    ctrl: *mut Controller,
    y: *const {{ real }},
    u: *mut {{ real }},
) -> i32 {
    if y.is_null() || u.is_null() {
        return ERR_NULL;
    }
    // SAFETY: null or a valid, initialized controller (the caller's promise).
    let Some(c) = (unsafe { ctrl.as_mut() }) else {
        return ERR_NULL;
    };
    // SAFETY: non-null, P readable values (the caller's promise); an array of them has the
    // alignment of one.
    let y = unsafe { &*y.cast::<[{{ real }}; P]>() };
    match c.step(y) {
        Ok(tau) => {
            // SAFETY: non-null, U writable values not overlapping `ctrl` or `y`.
            unsafe { u.cast::<[{{ real }}; U]>().write(tau) };
            OK
        }
        Err(StepError::NonFinite { .. }) => ERR_NON_FINITE,
        Err(StepError::Diverged) => ERR_DIVERGED,
    }
}
