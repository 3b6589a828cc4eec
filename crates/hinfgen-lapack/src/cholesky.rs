//! Cholesky factorization and solve: `dpotrf_`, `dpotrs_`, on faer's `LLᵀ`.

use core::ffi::{c_char, c_int};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    cholesky_in_place, cholesky_in_place_scratch, LltError, LltRegularization,
};
use faer::linalg::cholesky::llt::solve::solve_in_place;
use faer::{Mat, Par};

use crate::ffi;

fn uplo_flag(u: u8) -> Result<bool, i32> {
    match u {
        b'U' => Ok(true),
        b'L' => Ok(false),
        _ => Err(-1),
    }
}

/// `dpotrf_`: Cholesky factorization of the symmetric positive definite
/// `n x n` matrix `A`, reading only its `uplo` triangle: `A = L*Lᵀ` with `L`
/// written over the lower triangle (`uplo = 'L'`), or `A = Uᵀ*U` with `U`
/// written over the upper triangle (`uplo = 'U'`).
///
/// Guarantees: the other strict triangle and the padding rows are untouched.
/// `info = 0` on success; `info = i > 0` if the leading minor of order `i`
/// is not positive definite (the factorization is then incomplete);
/// `info = -1, -2, -4` for a bad `uplo`, `n < 0`, `lda < max(1, n)`.
///
/// # Safety
/// `A` is valid for `lda x n` elements; `info` is writable.
#[no_mangle]
pub unsafe extern "C" fn dpotrf_(
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    info: *mut c_int,
) {
    let code = ffi::run(|| {
        // SAFETY: scalars passed by reference (Fortran ABI); null handled.
        let (ul, n, lda_v) = unsafe {
            (
                ffi::flag(uplo, 1)?,
                ffi::scalar(n, 2)?,
                ffi::scalar(lda, 4)?,
            )
        };
        let upper = uplo_flag(ul)?;
        let n = ffi::dim(n, 2)?;
        let lda = ffi::lead(lda_v, n, 4)?;
        if n == 0 {
            return Ok(());
        }
        // SAFETY: `A` spans `lda*(n-1)+n` elements by the routine's contract.
        let a = unsafe { ffi::mat_mut(a, n, n, lda, 3)? };
        // faer factors the lower triangle; the upper triangle of A is the
        // lower triangle of Aᵀ, and its factor Lᵀ is the U LAPACK wants.
        let mut view = if upper { a.transpose_mut() } else { a };
        // faer uses the strict upper triangle of its input as scratch, which
        // LAPACK callers expect untouched: factor a contiguous copy instead.
        let mut l = Mat::<f64>::from_fn(n, n, |i, j| if i >= j { view[(i, j)] } else { 0.0 });
        let mut mem = MemBuffer::new(cholesky_in_place_scratch::<f64>(
            n,
            Par::Seq,
            Default::default(),
        ));
        let stack = MemStack::new(&mut mem);
        let result = cholesky_in_place(
            l.as_mut(),
            LltRegularization::default(),
            Par::Seq,
            stack,
            Default::default(),
        );
        for j in 0..n {
            for i in j..n {
                view[(i, j)] = l[(i, j)];
            }
        }
        match result {
            Ok(_) => Ok(()),
            Err(LltError::NonPositivePivot { index }) => Err(ffi::to_int(index + 1)),
        }
    });
    // SAFETY: `info` is writable by the routine's contract (null handled).
    unsafe { ffi::set_info(info, code) };
}

/// `dpotrs_`: solves `A*X = B` for `nrhs` right-hand sides, with `A`'s
/// Cholesky factor from [`dpotrf_`] (same `uplo`); `X` overwrites the
/// `n x nrhs` matrix `B`.
///
/// Guarantees: only the `uplo` triangle of `A` is read; `A` is not written;
/// the padding rows of `B` are untouched. `info = -1, -2, -3, -5, -7` for a
/// bad `uplo`, `n < 0`, `nrhs < 0`, `lda < max(1, n)`, `ldb < max(1, n)`.
///
/// # Safety
/// `A` is valid for `lda x n` elements, `B` for `ldb x nrhs`, they do not
/// overlap, and `info` is writable.
#[no_mangle]
pub unsafe extern "C" fn dpotrs_(
    uplo: *const c_char,
    n: *const c_int,
    nrhs: *const c_int,
    a: *const f64,
    lda: *const c_int,
    b: *mut f64,
    ldb: *const c_int,
    info: *mut c_int,
) {
    let code = ffi::run(|| {
        // SAFETY: scalars passed by reference (Fortran ABI); null handled.
        let (ul, n, nrhs, lda_v, ldb_v) = unsafe {
            (
                ffi::flag(uplo, 1)?,
                ffi::scalar(n, 2)?,
                ffi::scalar(nrhs, 3)?,
                ffi::scalar(lda, 5)?,
                ffi::scalar(ldb, 7)?,
            )
        };
        let upper = uplo_flag(ul)?;
        let n = ffi::dim(n, 2)?;
        let nrhs = ffi::dim(nrhs, 3)?;
        let lda = ffi::lead(lda_v, n, 5)?;
        let ldb = ffi::lead(ldb_v, n, 7)?;
        if n == 0 || nrhs == 0 {
            return Ok(());
        }
        // SAFETY: extents by the routine's contract; B is disjoint from A.
        let (a, b) = unsafe {
            (
                ffi::mat(a, n, n, lda, 4)?,
                ffi::mat_mut(b, n, nrhs, ldb, 6)?,
            )
        };
        let l = if upper { a.transpose() } else { a };
        solve_in_place(l, b, Par::Seq, MemStack::new(&mut []));
        Ok(())
    });
    // SAFETY: `info` is writable by the routine's contract (null handled).
    unsafe { ffi::set_info(info, code) };
}
