//! The pointer boundary: every conversion from a Fortran-ABI argument (a raw
//! pointer) to a Rust value, slice or faer view happens here, and only here.
//!
//! Each helper returns `Err(-pos)` (the LAPACK convention "argument number
//! `pos` had an illegal value") instead of building a view it cannot justify.

use core::ffi::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};

use faer::{MatMut, MatRef};

/// `info` reported when the implementation itself failed (a panic caught at
/// the FFI boundary). It is positive, like LAPACK's "computation failed"
/// codes, and larger than any code LAPACK defines for these routines.
pub const INTERNAL_ERROR_INFO: i32 = i32::MAX;

/// Result of argument decoding and computation: `Err(info)` carries the
/// nonzero LAPACK `info` code.
pub(crate) type Info = Result<(), i32>;

/// Runs `body` with panics caught, and turns its outcome into an `info` code.
pub(crate) fn run(body: impl FnOnce() -> Info) -> i32 {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => 0,
        Ok(Err(code)) => code,
        Err(_) => INTERNAL_ERROR_INFO,
    }
}

/// Writes an `info` code if the caller gave a place for it.
///
/// # Safety
/// `info` is null or valid for one write of a `c_int`.
pub(crate) unsafe fn set_info(info: *mut c_int, code: i32) {
    // SAFETY: the caller guarantees `info` is null or writable; `as_mut`
    // handles null.
    if let Some(slot) = unsafe { info.as_mut() } {
        *slot = code;
    }
}

/// Reads a scalar passed by reference.
///
/// # Safety
/// `p` is null or valid for one read of `T`.
pub(crate) unsafe fn scalar<T: Copy>(p: *const T, pos: i32) -> Result<T, i32> {
    // SAFETY: the caller guarantees `p` is null or readable; `as_ref`
    // handles null.
    unsafe { p.as_ref() }.copied().ok_or(-pos)
}

/// Reads a one-character Fortran flag, upper-cased (LAPACK's `LSAME` is
/// case-insensitive).
///
/// # Safety
/// `p` is null or valid for one read of a `c_char`.
pub(crate) unsafe fn flag(p: *const c_char, pos: i32) -> Result<u8, i32> {
    // SAFETY: forwarded from this function's contract.
    let c = unsafe { scalar(p, pos) }?;
    Ok((c as u8).to_ascii_uppercase())
}

/// A dimension argument: negative values are illegal.
pub(crate) fn dim(v: c_int, pos: i32) -> Result<usize, i32> {
    usize::try_from(v).map_err(|_| -pos)
}

/// A leading dimension: must be at least `max(1, rows)`.
pub(crate) fn lead(v: c_int, rows: usize, pos: i32) -> Result<usize, i32> {
    match usize::try_from(v) {
        Ok(ld) if ld >= rows.max(1) => Ok(ld),
        _ => Err(-pos),
    }
}

/// Number of elements spanned by a column-major `rows x cols` matrix with
/// leading dimension `ld`, or `None` on overflow.
fn span(rows: usize, cols: usize, ld: usize) -> Option<usize> {
    if rows == 0 || cols == 0 {
        Some(0)
    } else {
        ld.checked_mul(cols - 1)?.checked_add(rows)
    }
}

/// A slice over `len` elements at `p`; empty (and `p` unused) when `len == 0`.
///
/// # Safety
/// When `len > 0`, `p` is null or valid for reads of `len` elements, and no
/// live mutable reference overlaps them for `'a`.
pub(crate) unsafe fn slice<'a, T>(p: *const T, len: usize, pos: i32) -> Result<&'a [T], i32> {
    if len == 0 {
        return Ok(&[]);
    }
    if p.is_null() || !p.is_aligned() {
        return Err(-pos);
    }
    // SAFETY: non-null and aligned (checked above); validity for `len` reads
    // and absence of aliasing writes is the caller's contract, which is the
    // Fortran contract of the routine (the array has that many elements and
    // is not aliased with an output).
    Ok(unsafe { core::slice::from_raw_parts(p, len) })
}

/// A mutable slice over `len` elements at `p`; empty when `len == 0`.
///
/// # Safety
/// When `len > 0`, `p` is null or valid for reads and writes of `len`
/// elements, and nothing else accesses them for `'a`.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, len: usize, pos: i32) -> Result<&'a mut [T], i32> {
    if len == 0 {
        return Ok(&mut []);
    }
    if p.is_null() || !p.is_aligned() {
        return Err(-pos);
    }
    // SAFETY: non-null and aligned (checked above); validity and exclusivity
    // for `len` elements is the caller's contract (Fortran forbids aliasing
    // an output array with any other argument).
    Ok(unsafe { core::slice::from_raw_parts_mut(p, len) })
}

/// A read-only column-major view; `ld >= max(1, rows)` must already hold.
///
/// # Safety
/// As [`slice`], for the `ld*(cols-1)+rows` elements the matrix spans.
pub(crate) unsafe fn mat<'a>(
    p: *const f64,
    rows: usize,
    cols: usize,
    ld: usize,
    pos: i32,
) -> Result<MatRef<'a, f64>, i32> {
    let len = span(rows, cols, ld).ok_or(-pos)?;
    // SAFETY: forwarded from this function's contract.
    let data = unsafe { slice(p, len, pos) }?;
    Ok(MatRef::from_column_major_slice_with_stride(
        data,
        rows,
        cols,
        ld.max(1),
    ))
}

/// A mutable column-major view; `ld >= max(1, rows)` must already hold.
/// Elements in the padding rows `rows..ld` are never touched through it.
///
/// # Safety
/// As [`slice_mut`], for the `ld*(cols-1)+rows` elements the matrix spans.
pub(crate) unsafe fn mat_mut<'a>(
    p: *mut f64,
    rows: usize,
    cols: usize,
    ld: usize,
    pos: i32,
) -> Result<MatMut<'a, f64>, i32> {
    let len = span(rows, cols, ld).ok_or(-pos)?;
    // SAFETY: forwarded from this function's contract.
    let data = unsafe { slice_mut(p, len, pos) }?;
    Ok(MatMut::from_column_major_slice_with_stride_mut(
        data,
        rows,
        cols,
        ld.max(1),
    ))
}

/// Writes the optimal workspace size into `work[0]` (as LAPACK does).
///
/// # Safety
/// `work` is null or valid for one write.
pub(crate) unsafe fn set_work0<T>(work: *mut T, value: T) {
    // SAFETY: the caller guarantees `work` is null or writable; `as_mut`
    // handles null.
    if let Some(slot) = unsafe { work.as_mut() } {
        *slot = value;
    }
}

/// Converts a workspace size to the `f64` LAPACK stores in `work[0]`.
pub(crate) fn work_size(n: usize) -> f64 {
    n as f64
}

/// Converts a size to `c_int`, saturating (sizes here are bounded by
/// products of `c_int` dimensions that were validated).
pub(crate) fn to_int(n: usize) -> c_int {
    c_int::try_from(n).unwrap_or(c_int::MAX)
}
