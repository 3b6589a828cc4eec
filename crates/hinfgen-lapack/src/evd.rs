//! Symmetric eigendecomposition: `dsyevr_`, on faer's self-adjoint EVD.

use core::ffi::{c_char, c_int};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self_adjoint_evd, self_adjoint_evd_scratch, ComputeEigenvectors};
use faer::{ColMut, Mat, MatMut, MatRef, Par};

use crate::ffi;

/// LAPACK's minimum `lwork` for `dsyevr`: `max(1, 26n)`.
fn min_lwork(n: usize) -> usize {
    (26 * n).max(1)
}

/// LAPACK's minimum `liwork` for `dsyevr`: `max(1, 10n)`.
fn min_liwork(n: usize) -> usize {
    (10 * n).max(1)
}

/// Which eigenvalues to return.
#[derive(Clone, Copy)]
enum Range {
    All,
    /// Those in the half-open interval `(vl, vu]`.
    Values(f64, f64),
    /// The `il`-th through `iu`-th smallest (0-based, inclusive start,
    /// exclusive end here).
    Indices(usize, usize),
}

/// `dsyevr_`: eigenvalues and (with `jobz = 'V'`) orthonormal eigenvectors
/// of the symmetric `n x n` matrix `A`, of which only the `uplo` triangle is
/// read.
///
/// `range = 'A'` returns all `n` eigenvalues, `'V'` those in `(vl, vu]`,
/// `'I'` the `il`-th to `iu`-th smallest (1-based). The `m` selected
/// eigenvalues are written to `w[0..m]` in ascending order, and with
/// `jobz = 'V'` the matching eigenvectors to columns `0..m` of `Z`
/// (`ldz x m`). `z` is not referenced when `jobz = 'N'`.
///
/// Workspace: `lwork = -1` or `liwork = -1` is a query that only writes the
/// sizes (`max(1, 26n)` and `max(1, 10n)`) into `work[0]` and `iwork[0]`.
/// Otherwise `lwork`, `liwork` must be at least those sizes; the workspaces
/// are not otherwise used. `abstol` is accepted and ignored: eigenvalues are
/// always computed to full working accuracy.
///
/// Differences from reference LAPACK that callers may see: `A` is left
/// unchanged (LAPACK destroys its `uplo` triangle); `isuppz` is filled with
/// the full row range `1..n` for every vector when all `n` are computed.
///
/// `info`: 0 on success; `-i` if argument `i` is illegal (1 `jobz`,
/// 2 `range`, 3 `uplo`, 4 `n`, 6 `lda`, 8 `vu <= vl`, 9 `il`, 10 `iu`,
/// 15 `ldz`, 18 `lwork`, 20 `liwork`); `1` if the eigensolver did not
/// converge (e.g. NaN input).
///
/// # Safety
/// All arrays are valid for their LAPACK-declared extents (`A`: `lda x n`,
/// `w`: `n`, `z`: `ldz x max(1,m)` when `jobz = 'V'`, `isuppz`: `2*max(1,m)`,
/// `work`: `max(1,lwork)`, `iwork`: `max(1,liwork)`), outputs do not overlap
/// each other or `A`, and `m`, `info` are writable.
#[no_mangle]
pub unsafe extern "C" fn dsyevr_(
    jobz: *const c_char,
    range: *const c_char,
    uplo: *const c_char,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    vl: *const f64,
    vu: *const f64,
    il: *const c_int,
    iu: *const c_int,
    abstol: *const f64,
    m: *mut c_int,
    w: *mut f64,
    z: *mut f64,
    ldz: *const c_int,
    isuppz: *mut c_int,
    work: *mut f64,
    lwork: *const c_int,
    iwork: *mut c_int,
    liwork: *const c_int,
    info: *mut c_int,
) {
    let _ = abstol;
    let code = ffi::run(|| {
        // SAFETY: scalars passed by reference (Fortran ABI); null handled.
        let (jz, rg, ul, n, lda_v, ldz_v, lwork, liwork) = unsafe {
            (
                ffi::flag(jobz, 1)?,
                ffi::flag(range, 2)?,
                ffi::flag(uplo, 3)?,
                ffi::scalar(n, 4)?,
                ffi::scalar(lda, 6)?,
                ffi::scalar(ldz, 15)?,
                ffi::scalar(lwork, 18)?,
                ffi::scalar(liwork, 20)?,
            )
        };
        let wantz = match jz {
            b'V' => true,
            b'N' => false,
            _ => return Err(-1),
        };
        if !matches!(rg, b'A' | b'V' | b'I') {
            return Err(-2);
        }
        let upper = match ul {
            b'U' => true,
            b'L' => false,
            _ => return Err(-3),
        };
        let n = ffi::dim(n, 4)?;
        let lda = ffi::lead(lda_v, n, 6)?;
        let range = match rg {
            b'V' => {
                // SAFETY: read only when range = 'V', as LAPACK specifies.
                let (lo, hi) = unsafe { (ffi::scalar(vl, 7)?, ffi::scalar(vu, 8)?) };
                if n > 0 && hi <= lo {
                    return Err(-8);
                }
                Range::Values(lo, hi)
            }
            b'I' => {
                // SAFETY: read only when range = 'I', as LAPACK specifies.
                let (lo, hi) = unsafe { (ffi::scalar(il, 9)?, ffi::scalar(iu, 10)?) };
                let ni = c_int::try_from(n).map_err(|_| -4)?;
                if lo < 1 || lo > ni.max(1) {
                    return Err(-9);
                }
                if hi < ni.min(lo) || hi > ni {
                    return Err(-10);
                }
                // lo >= 1 and hi >= 0 here, so both convert.
                Range::Indices((lo - 1) as usize, hi.max(0) as usize)
            }
            _ => Range::All,
        };
        if ldz_v < 1 || (wantz && ffi::dim(ldz_v, 15)? < n) {
            return Err(-15);
        }
        let ldz = ffi::dim(ldz_v, 15)?;
        let (lw, liw) = (min_lwork(n), min_liwork(n));
        let query = lwork == -1 || liwork == -1;
        if !query && ffi::dim(lwork, 18).map_or(true, |l| l < lw) {
            return Err(-18);
        }
        if !query && ffi::dim(liwork, 20).map_or(true, |l| l < liw) {
            return Err(-20);
        }
        // SAFETY: `work` and `iwork` have at least one element (LAPACK's
        // declared minimum extent); null handled.
        unsafe {
            ffi::set_work0(work, ffi::work_size(lw));
            ffi::set_work0(iwork, ffi::to_int(liw));
        }
        if query {
            return Ok(());
        }
        if n == 0 {
            // SAFETY: `m` is writable by the routine's contract.
            unsafe { ffi::set_info(m, 0) };
            return Ok(());
        }
        // SAFETY: `A` spans `lda*(n-1)+n` elements (contract); it is only
        // read here, and no output overlaps it.
        let a = unsafe { ffi::mat(a, n, n, lda, 5)? };
        // faer reads the lower triangle; the upper triangle of A is the lower
        // triangle of Aᵀ.
        let a = if upper { a.transpose() } else { a };
        // SAFETY: `w` has `n` elements (contract) and overlaps nothing else.
        let w = unsafe { ffi::slice_mut(w, n, 13)? };
        let found = match range {
            Range::All => {
                let z = if wantz {
                    // SAFETY: with jobz = 'V', Z spans `ldz*(n-1)+n`
                    // elements (contract: m = n columns here).
                    Some(unsafe { ffi::mat_mut(z, n, n, ldz, 14)? })
                } else {
                    None
                };
                evd(a, ColMut::from_slice_mut(w), z)?;
                n
            }
            Range::Values(..) | Range::Indices(..) => {
                let mut all_w = vec![0.0; n];
                let mut all_z = if wantz {
                    Some(Mat::<f64>::zeros(n, n))
                } else {
                    None
                };
                evd(
                    a,
                    ColMut::from_slice_mut(&mut all_w),
                    all_z.as_mut().map(|z| z.as_mut()),
                )?;
                let (first, end) = match range {
                    Range::Indices(lo, hi) => (lo, hi.max(lo)),
                    Range::Values(lo, hi) => (
                        all_w.partition_point(|&x| x <= lo),
                        all_w.partition_point(|&x| x <= hi),
                    ),
                    Range::All => (0, n),
                };
                let count = end - first;
                w[..count].copy_from_slice(&all_w[first..end]);
                if let (Some(all_z), true) = (all_z.as_ref(), count > 0) {
                    // SAFETY: with jobz = 'V', Z spans `ldz*(m-1)+n`
                    // elements for the `m` columns LAPACK may write.
                    let mut z = unsafe { ffi::mat_mut(z, n, count, ldz, 14)? };
                    z.copy_from(all_z.as_ref().subcols(first, count));
                }
                count
            }
        };
        if wantz && found == n {
            // SAFETY: `isuppz` has `2*max(1,m)` elements (contract).
            let supp = unsafe { ffi::slice_mut(isuppz, 2 * n, 16)? };
            for pair in supp.chunks_exact_mut(2) {
                pair[0] = 1;
                pair[1] = ffi::to_int(n);
            }
        }
        // SAFETY: `m` is writable by the routine's contract.
        unsafe { ffi::set_info(m, ffi::to_int(found)) };
        Ok(())
    });
    // SAFETY: `info` is writable by the routine's contract (null handled).
    unsafe { ffi::set_info(info, code) };
}

/// Largest order for which eigenvalues alone come from nalgebra: faer's EVD
/// has a fixed cost per call (scratch sizing, allocation, dispatch) that
/// dominates at the sizes Clarabel's step-length search asks for (2 to 12,
/// hundreds of calls per solve); nalgebra's was 1.5-2.8x faster from n = 2
/// to 28 on this machine (`cargo bench -p hinfgen-lapack`).
const SMALL_EIGVALS: usize = 32;

/// All eigenvalues (ascending) into `w`, and eigenvectors into `z` if given.
fn evd(a: MatRef<'_, f64>, w: ColMut<'_, f64>, z: Option<MatMut<'_, f64>>) -> ffi::Info {
    let n = a.nrows();
    if has_non_finite(a) {
        // LAPACK's result is meaningless for such input; report failure
        // rather than hand back NaN eigenvalues as a success.
        return Err(1);
    }
    if z.is_none() && n <= SMALL_EIGVALS {
        // nalgebra reads the lower triangle, as faer does.
        let m = nalgebra::DMatrix::from_fn(n, n, |i, j| if i >= j { a[(i, j)] } else { 0.0 });
        let mut vals: Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
        vals.sort_by(f64::total_cmp);
        for (dst, v) in w.iter_mut().zip(vals) {
            *dst = v;
        }
        return Ok(());
    }
    let compute = if z.is_some() {
        ComputeEigenvectors::Yes
    } else {
        ComputeEigenvectors::No
    };
    // Do not let faer see the caller's stale data in the output array.
    let z = z.map(|mut z| {
        z.fill(0.0);
        z
    });
    let req = self_adjoint_evd_scratch::<f64>(n, compute, Par::Seq, Default::default());
    let mut mem = MemBuffer::new(req);
    let stack = MemStack::new(&mut mem);
    self_adjoint_evd(
        a,
        w.as_diagonal_mut(),
        z,
        Par::Seq,
        stack,
        Default::default(),
    )
    .map_err(|_| 1)
}

/// Whether the lower triangle (the part that is read) has a NaN or an Inf.
fn has_non_finite(a: MatRef<'_, f64>) -> bool {
    let n = a.nrows();
    (0..n).any(|j| (j..n).any(|i| !a[(i, j)].is_finite()))
}
