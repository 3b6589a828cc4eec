//! Level-3 BLAS: `dgemm_`, `dsyrk_`, `dsyr2k_`, on faer's matrix multiply.

use core::cell::Cell;
use core::ffi::{c_char, c_int};

use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::reborrow::ReborrowMut;
use faer::{Accum, MatMut, MatRef, Par};

use crate::ffi;

thread_local! {
    static LAST_ERROR: Cell<Option<(&'static str, i32)>> = const { Cell::new(None) };
}

/// The argument error of the last BLAS call made on this thread, if it had
/// one: the routine's name and the 1-based position of the first illegal
/// argument (what reference BLAS passes to `XERBLA`).
///
/// BLAS routines have no `info` argument; on an illegal argument they return
/// without touching any output, and record the error here instead of
/// printing or stopping the program as `XERBLA` would.
pub fn last_blas_error() -> Option<(&'static str, i32)> {
    LAST_ERROR.with(Cell::get)
}

fn record(name: &'static str, code: i32) {
    let err = (code != 0).then_some((name, code.unsigned_abs() as i32));
    LAST_ERROR.with(|c| c.set(err));
}

/// `op(X)` for a `trans` flag: `N` is `X`, `T` and `C` are `Xᵀ`.
fn trans_flag(t: u8, pos: i32) -> Result<bool, i32> {
    match t {
        b'N' => Ok(false),
        b'T' | b'C' => Ok(true),
        _ => Err(-pos),
    }
}

fn uplo_flag(u: u8, pos: i32) -> Result<bool, i32> {
    match u {
        b'U' => Ok(true),
        b'L' => Ok(false),
        _ => Err(-pos),
    }
}

/// `C := beta*C` over the whole matrix, with `beta == 0` writing exact zeros
/// (so NaN or Inf already in `C` are not propagated, as BLAS specifies).
fn scale(mut c: MatMut<'_, f64>, beta: f64) {
    for j in 0..c.ncols() {
        for x in c.rb_mut().col_mut(j).iter_mut() {
            *x = if beta == 0.0 { 0.0 } else { *x * beta };
        }
    }
}

/// `C := beta*C` over one triangle (with the diagonal) of a square `C`.
fn scale_triangle(mut c: MatMut<'_, f64>, upper: bool, beta: f64) {
    let n = c.nrows();
    for j in 0..n {
        let rows = if upper { 0..j + 1 } else { j..n };
        for i in rows {
            let x = &mut c[(i, j)];
            *x = if beta == 0.0 { 0.0 } else { *x * beta };
        }
    }
}

/// How faer should combine the product with `C`, after `C` was pre-scaled
/// when `beta` is neither 0 nor 1.
fn accum_for(beta: f64) -> Accum {
    if beta == 0.0 {
        Accum::Replace
    } else {
        Accum::Add
    }
}

/// `dgemm_`: `C := alpha*op(A)*op(B) + beta*C`, where `op(A)` is `m x k`,
/// `op(B)` is `k x n` and `C` is `m x n`, all column-major with leading
/// dimensions `lda`, `ldb`, `ldc`.
///
/// Guarantees: only the `m x n` block of `C` is written (rows `m..ldc` of its
/// storage are untouched); `A`, `B` are only read; with `beta == 0`, `C` is
/// not read. Illegal arguments (bad `trans` flags, negative sizes, a leading
/// dimension below the number of stored rows) leave `C` untouched and are
/// reported by [`last_blas_error`].
///
/// # Safety
/// Every pointer is valid for its Fortran-declared extent (`A` is
/// `lda x ka`, `B` is `ldb x kb`, `C` is `ldc x n`), and `C` does not overlap
/// `A` or `B`.
#[no_mangle]
pub unsafe extern "C" fn dgemm_(
    transa: *const c_char,
    transb: *const c_char,
    m: *const c_int,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    b: *const f64,
    ldb: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    let code = ffi::run(|| {
        // SAFETY: scalars are passed by reference and valid to read (Fortran
        // ABI); null is handled by the helpers.
        let (ta, tb, m, n, k, lda_v, ldb_v, ldc_v) = unsafe {
            (
                ffi::flag(transa, 1)?,
                ffi::flag(transb, 2)?,
                ffi::scalar(m, 3)?,
                ffi::scalar(n, 4)?,
                ffi::scalar(k, 5)?,
                ffi::scalar(lda, 8)?,
                ffi::scalar(ldb, 10)?,
                ffi::scalar(ldc, 13)?,
            )
        };
        let ta = trans_flag(ta, 1)?;
        let tb = trans_flag(tb, 2)?;
        let (m, n, k) = (ffi::dim(m, 3)?, ffi::dim(n, 4)?, ffi::dim(k, 5)?);
        let (ra, ca) = if ta { (k, m) } else { (m, k) };
        let (rb, cb) = if tb { (n, k) } else { (k, n) };
        let lda = ffi::lead(lda_v, ra, 8)?;
        let ldb = ffi::lead(ldb_v, rb, 10)?;
        let ldc = ffi::lead(ldc_v, m, 13)?;
        if m == 0 || n == 0 {
            return Ok(());
        }
        // SAFETY: as above.
        let (alpha, beta) = unsafe { (ffi::scalar(alpha, 6)?, ffi::scalar(beta, 11)?) };
        if beta == 1.0 && (alpha == 0.0 || k == 0) {
            return Ok(());
        }
        // SAFETY: the arrays have the extents given by the validated sizes
        // and leading dimensions (the routine's contract), and C is disjoint
        // from A and B.
        let (a, b, c) = unsafe {
            (
                ffi::mat(a, ra, ca, lda, 7)?,
                ffi::mat(b, rb, cb, ldb, 9)?,
                ffi::mat_mut(c, m, n, ldc, 12)?,
            )
        };
        let a = if ta { a.transpose() } else { a };
        let b = if tb { b.transpose() } else { b };
        gemm(c, a, b, alpha, beta);
        Ok(())
    });
    record("DGEMM", code);
}

fn gemm(mut c: MatMut<'_, f64>, a: MatRef<'_, f64>, b: MatRef<'_, f64>, alpha: f64, beta: f64) {
    if alpha == 0.0 || a.ncols() == 0 {
        scale(c, beta);
        return;
    }
    if beta != 0.0 && beta != 1.0 {
        scale(c.rb_mut(), beta);
    }
    matmul(c, accum_for(beta), a, b, alpha, Par::Seq);
}

/// `C := alpha*X*Yᵀ + beta*C` on one triangle of `C` (plus, when `second`,
/// `alpha*Y*Xᵀ`): the shared core of `dsyrk_` and `dsyr2k_`.
fn rank_k_update(
    mut c: MatMut<'_, f64>,
    upper: bool,
    x: MatRef<'_, f64>,
    y: MatRef<'_, f64>,
    second: bool,
    alpha: f64,
    beta: f64,
) {
    if alpha == 0.0 || x.ncols() == 0 {
        scale_triangle(c, upper, beta);
        return;
    }
    if beta != 0.0 && beta != 1.0 {
        scale_triangle(c.rb_mut(), upper, beta);
    }
    let structure = if upper {
        BlockStructure::TriangularUpper
    } else {
        BlockStructure::TriangularLower
    };
    let rect = BlockStructure::Rectangular;
    triangular::matmul(
        c.rb_mut(),
        structure,
        accum_for(beta),
        x,
        rect,
        y.transpose(),
        rect,
        alpha,
        Par::Seq,
    );
    if second {
        triangular::matmul(
            c,
            structure,
            Accum::Add,
            y,
            rect,
            x.transpose(),
            rect,
            alpha,
            Par::Seq,
        );
    }
}

/// `dsyrk_`: `C := alpha*A*Aᵀ + beta*C` (`trans = 'N'`, `A` is `n x k`) or
/// `C := alpha*Aᵀ*A + beta*C` (`trans = 'T'` or `'C'`, `A` is `k x n`), on
/// the `uplo` triangle (with diagonal) of the `n x n` matrix `C` only.
///
/// Guarantees: the other strict triangle of `C` and the padding rows are
/// untouched; with `beta == 0` the triangle is not read. Illegal arguments
/// leave `C` untouched and are reported by [`last_blas_error`].
///
/// # Safety
/// `A` is valid for `lda x ka` elements, `C` for `ldc x n`, and they do not
/// overlap.
#[no_mangle]
pub unsafe extern "C" fn dsyrk_(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    let code = ffi::run(|| {
        // SAFETY: scalars passed by reference (Fortran ABI); null handled.
        let (ul, tr, n, k, lda_v, ldc_v) = unsafe {
            (
                ffi::flag(uplo, 1)?,
                ffi::flag(trans, 2)?,
                ffi::scalar(n, 3)?,
                ffi::scalar(k, 4)?,
                ffi::scalar(lda, 7)?,
                ffi::scalar(ldc, 10)?,
            )
        };
        let upper = uplo_flag(ul, 1)?;
        let t = trans_flag(tr, 2)?;
        let (n, k) = (ffi::dim(n, 3)?, ffi::dim(k, 4)?);
        let (ra, ca) = if t { (k, n) } else { (n, k) };
        let lda = ffi::lead(lda_v, ra, 7)?;
        let ldc = ffi::lead(ldc_v, n, 10)?;
        if n == 0 {
            return Ok(());
        }
        // SAFETY: as above.
        let (alpha, beta) = unsafe { (ffi::scalar(alpha, 5)?, ffi::scalar(beta, 8)?) };
        if beta == 1.0 && (alpha == 0.0 || k == 0) {
            return Ok(());
        }
        // SAFETY: extents from the validated sizes (the routine's contract);
        // C is disjoint from A.
        let (a, c) = unsafe { (ffi::mat(a, ra, ca, lda, 6)?, ffi::mat_mut(c, n, n, ldc, 9)?) };
        let x = if t { a.transpose() } else { a };
        rank_k_update(c, upper, x, x, false, alpha, beta);
        Ok(())
    });
    record("DSYRK", code);
}

/// `dsyr2k_`: `C := alpha*(A*Bᵀ + B*Aᵀ) + beta*C` (`trans = 'N'`, `A`, `B`
/// are `n x k`) or `C := alpha*(Aᵀ*B + Bᵀ*A) + beta*C` (`trans = 'T'`/`'C'`,
/// `A`, `B` are `k x n`), on the `uplo` triangle of `C` only.
///
/// Guarantees as for [`dsyrk_`].
///
/// # Safety
/// `A`, `B` are valid for `lda x ka`, `ldb x kb` elements, `C` for `ldc x n`,
/// and `C` overlaps neither.
#[no_mangle]
pub unsafe extern "C" fn dsyr2k_(
    uplo: *const c_char,
    trans: *const c_char,
    n: *const c_int,
    k: *const c_int,
    alpha: *const f64,
    a: *const f64,
    lda: *const c_int,
    b: *const f64,
    ldb: *const c_int,
    beta: *const f64,
    c: *mut f64,
    ldc: *const c_int,
) {
    let code = ffi::run(|| {
        // SAFETY: scalars passed by reference (Fortran ABI); null handled.
        let (ul, tr, n, k, lda_v, ldb_v, ldc_v) = unsafe {
            (
                ffi::flag(uplo, 1)?,
                ffi::flag(trans, 2)?,
                ffi::scalar(n, 3)?,
                ffi::scalar(k, 4)?,
                ffi::scalar(lda, 7)?,
                ffi::scalar(ldb, 9)?,
                ffi::scalar(ldc, 12)?,
            )
        };
        let upper = uplo_flag(ul, 1)?;
        let t = trans_flag(tr, 2)?;
        let (n, k) = (ffi::dim(n, 3)?, ffi::dim(k, 4)?);
        let (rows, cols) = if t { (k, n) } else { (n, k) };
        let lda = ffi::lead(lda_v, rows, 7)?;
        let ldb = ffi::lead(ldb_v, rows, 9)?;
        let ldc = ffi::lead(ldc_v, n, 12)?;
        if n == 0 {
            return Ok(());
        }
        // SAFETY: as above.
        let (alpha, beta) = unsafe { (ffi::scalar(alpha, 5)?, ffi::scalar(beta, 10)?) };
        if beta == 1.0 && (alpha == 0.0 || k == 0) {
            return Ok(());
        }
        // SAFETY: extents from the validated sizes (the routine's contract);
        // C is disjoint from A and B.
        let (a, b, c) = unsafe {
            (
                ffi::mat(a, rows, cols, lda, 6)?,
                ffi::mat(b, rows, cols, ldb, 8)?,
                ffi::mat_mut(c, n, n, ldc, 11)?,
            )
        };
        let (x, y) = if t {
            (a.transpose(), b.transpose())
        } else {
            (a, b)
        };
        rank_k_update(c, upper, x, y, true, alpha, beta);
        Ok(())
    });
    record("DSYR2K", code);
}
