//! Singular value decomposition: `dgesdd_`, `dgesvd_`, on faer's SVD.
//!
//! Both compute `A = U*Σ*Vᵀ` for an `m x n` matrix `A`, with the
//! `min(m, n)` singular values in `s` in descending order. They differ only
//! in how the caller asks for the singular vectors (one `jobz` flag, or
//! separate `jobu`/`jobvt` flags) and in their workspace rules.

use core::ffi::{c_char, c_int};

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::svd::{svd, svd_scratch, ComputeSvdVectors};
use faer::reborrow::ReborrowMut;
use faer::{ColMut, Mat, MatMut, MatRef, Par};

use crate::ffi;

/// What to do with one set of singular vectors (LAPACK's job flags).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Job {
    /// `'A'`: all of them (`U` is `m x m`, `Vᵀ` is `n x n`).
    All,
    /// `'S'`: the leading `min(m, n)` into the output array.
    Thin,
    /// `'O'`: the leading `min(m, n)` over `A`.
    OverA,
    /// `'N'`: none.
    None,
}

impl Job {
    fn parse(c: u8, pos: i32) -> Result<Job, i32> {
        match c {
            b'A' => Ok(Job::All),
            b'S' => Ok(Job::Thin),
            b'O' => Ok(Job::OverA),
            b'N' => Ok(Job::None),
            _ => Err(-pos),
        }
    }

    /// Number of vectors computed for a side of length `full`.
    fn count(self, full: usize, mn: usize) -> usize {
        match self {
            Job::All => full,
            Job::Thin | Job::OverA => mn,
            Job::None => 0,
        }
    }

    /// Rows the separate output array must have (its leading dimension's
    /// lower bound), or 0 when that array is not referenced.
    fn array_rows(self, full: usize, mn: usize, is_u: bool) -> usize {
        match self {
            Job::All => full,
            Job::Thin if is_u => full,
            Job::Thin => mn,
            Job::OverA | Job::None => 0,
        }
    }

    fn faer(self, full: usize, mn: usize) -> ComputeSvdVectors {
        match self {
            Job::None => ComputeSvdVectors::No,
            Job::All if full != mn => ComputeSvdVectors::Full,
            _ => ComputeSvdVectors::Thin,
        }
    }
}

/// Raw pointers and leading dimensions of a call, validated as a whole.
struct SvdCall {
    m: usize,
    n: usize,
    a: *mut f64,
    lda: usize,
    s: *mut f64,
    u: *mut f64,
    ldu: usize,
    vt: *mut f64,
    ldvt: usize,
    job_u: Job,
    job_vt: Job,
}

impl SvdCall {
    /// Computes the decomposition; `Err` carries a positive `info` on
    /// non-convergence.
    ///
    /// # Safety
    /// The pointers are valid for their LAPACK extents under the already
    /// validated sizes, and the output arrays overlap neither each other
    /// nor `A`.
    unsafe fn compute(&self, pos_a: i32, pos_s: i32, pos_u: i32, pos_vt: i32) -> ffi::Info {
        let (m, n) = (self.m, self.n);
        let mn = m.min(n);
        let ucols = self.job_u.count(m, mn);
        let vrows = self.job_vt.count(n, mn);
        // SAFETY: `s` has `min(m, n)` elements (contract).
        let s = unsafe { ffi::slice_mut(self.s, mn, pos_s)? };
        let mut u_tmp = (self.job_u == Job::OverA).then(|| Mat::<f64>::zeros(m, mn));
        let mut v_tmp = (self.job_vt == Job::OverA).then(|| Mat::<f64>::zeros(n, mn));
        {
            // SAFETY: `A` spans `lda*(n-1)+m` elements; it is only read while
            // this view lives, and the outputs do not overlap it.
            let a = unsafe { ffi::mat(self.a, m, n, self.lda, pos_a)? };
            let u: Option<MatMut<'_, f64>> = match self.job_u {
                Job::None => None,
                Job::OverA => u_tmp.as_mut().map(|t| t.as_mut()),
                // SAFETY: `U` spans `ldu*(ucols-1)+m` elements for the
                // requested columns (contract).
                Job::All | Job::Thin => {
                    Some(unsafe { ffi::mat_mut(self.u, m, ucols, self.ldu, pos_u)? })
                }
            };
            let v: Option<MatMut<'_, f64>> = match self.job_vt {
                Job::None => None,
                Job::OverA => v_tmp.as_mut().map(|t| t.as_mut()),
                // SAFETY: `Vᵀ` spans `ldvt*(n-1)+vrows` elements (contract);
                // its transpose is the `n x vrows` matrix `V` faer fills.
                Job::All | Job::Thin => Some(
                    unsafe { ffi::mat_mut(self.vt, vrows, n, self.ldvt, pos_vt)? }.transpose_mut(),
                ),
            };
            // faer may read the output arrays (for the completion of a
            // full basis), so they must not hold the caller's stale data.
            let u = u.map(|mut u| {
                u.fill(0.0);
                u
            });
            let v = v.map(|mut v| {
                v.fill(0.0);
                v
            });
            decompose(
                a,
                ColMut::from_slice_mut(s),
                u,
                v,
                self.job_u.faer(m, mn),
                self.job_vt.faer(n, mn),
            )?;
        }
        if u_tmp.is_some() || v_tmp.is_some() {
            // SAFETY: the read-only view of `A` above has ended; `A` spans
            // `lda*(n-1)+m` elements and is now written alone.
            let mut a = unsafe { ffi::mat_mut(self.a, m, n, self.lda, pos_a)? };
            if let Some(u) = &u_tmp {
                a.rb_mut().subcols_mut(0, mn).copy_from(u);
            }
            if let Some(v) = &v_tmp {
                a.rb_mut().subrows_mut(0, mn).copy_from(v.transpose());
            }
        }
        Ok(())
    }
}

fn decompose(
    a: MatRef<'_, f64>,
    s: ColMut<'_, f64>,
    u: Option<MatMut<'_, f64>>,
    v: Option<MatMut<'_, f64>>,
    cu: ComputeSvdVectors,
    cv: ComputeSvdVectors,
) -> ffi::Info {
    let (m, n) = a.shape();
    let req = svd_scratch::<f64>(m, n, cu, cv, Par::Seq, Default::default());
    let mut mem = MemBuffer::new(req);
    let stack = MemStack::new(&mut mem);
    svd(
        a,
        s.as_diagonal_mut(),
        u,
        v,
        Par::Seq,
        stack,
        Default::default(),
    )
    .map_err(|_| 1)
}

/// Whether `A` has a NaN or an Inf.
///
/// # Safety
/// As for [`ffi::mat`].
unsafe fn has_non_finite(
    a: *const f64,
    m: usize,
    n: usize,
    lda: usize,
    pos: i32,
) -> Result<bool, i32> {
    // SAFETY: forwarded from this function's contract.
    let a = unsafe { ffi::mat(a, m, n, lda, pos)? };
    Ok((0..n).any(|j| a.col(j).iter().any(|x| !x.is_finite())))
}

/// LAPACK's minimum `lwork` for `dgesdd`.
fn gesdd_min_lwork(job: Job, m: usize, n: usize) -> usize {
    let (mn, mx) = (m.min(n), m.max(n));
    if mn == 0 {
        return 1;
    }
    let w = match job {
        Job::None => 3 * mn + mx.max(7 * mn),
        Job::OverA => 3 * mn + mx.max(5 * mn * mn + 4 * mn),
        Job::Thin => 4 * mn * mn + 7 * mn,
        Job::All => 4 * mn * mn + 6 * mn + mx,
    };
    w.max(1)
}

/// LAPACK's minimum `lwork` for `dgesvd`: `max(1, 3*min(m,n) + max(m,n),
/// 5*min(m,n))`.
fn gesvd_min_lwork(m: usize, n: usize) -> usize {
    let (mn, mx) = (m.min(n), m.max(n));
    if mn == 0 {
        return 1;
    }
    (3 * mn + mx).max(5 * mn).max(1)
}

/// `dgesdd_`: SVD `A = U*Σ*Vᵀ` of the `m x n` matrix `A`, the vectors chosen
/// by one flag `jobz`:
///
/// - `'A'`: all `m` columns of `U` (`m x m`, `ldu >= m`) and all `n` rows of
///   `Vᵀ` (`n x n`, `ldvt >= n`);
/// - `'S'`: the leading `min(m,n)` columns of `U` (`ldu >= m`) and rows of
///   `Vᵀ` (`ldvt >= min(m,n)`);
/// - `'O'`: if `m >= n`, the `n` columns of `U` overwrite `A` and `Vᵀ`
///   (`n x n`) goes to `vt`; otherwise `U` (`m x m`) goes to `u` and the `m`
///   rows of `Vᵀ` overwrite `A`;
/// - `'N'`: singular values only.
///
/// `s` receives the `min(m,n)` singular values in descending order. Unused
/// output arrays are not referenced; padding rows of every array are
/// untouched. Reference LAPACK destroys `A` (unless `'O'`); here it is left
/// unchanged except for `'O'`. `iwork` is accepted and not used.
///
/// Workspace: `lwork = -1` writes LAPACK's minimum workspace size into
/// `work[0]` and returns; otherwise `lwork` must be at least that size
/// (`3mn+max(mx,7mn)` for `'N'`, `3mn+max(mx,5mn²+4mn)` for `'O'`,
/// `4mn²+7mn` for `'S'`, `4mn²+6mn+mx` for `'A'`; `mn = min(m,n)`,
/// `mx = max(m,n)`).
///
/// `info`: 0 on success; `-i` for illegal argument `i` (1 `jobz`, 2 `m`,
/// 3 `n`, 5 `lda`, 8 `ldu`, 10 `ldvt`, 12 `lwork`), `-4` if `A` has a NaN or
/// Inf (as LAPACK 3.7+ does); `1` if the SVD did not converge.
///
/// # Safety
/// Arrays are valid for their LAPACK-declared extents (`A`: `lda x n`,
/// `s`: `min(m,n)`, `u`/`vt` as above when referenced, `work`:
/// `max(1,lwork)`), outputs overlap neither each other nor `A`, and `info`
/// is writable.
#[no_mangle]
pub unsafe extern "C" fn dgesdd_(
    jobz: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    iwork: *mut c_int,
    info: *mut c_int,
) {
    let _ = iwork;
    let code = ffi::run(|| {
        // SAFETY: scalars passed by reference (Fortran ABI); null handled.
        let (jz, m, n, lda_v, ldu_v, ldvt_v, lwork) = unsafe {
            (
                ffi::flag(jobz, 1)?,
                ffi::scalar(m, 2)?,
                ffi::scalar(n, 3)?,
                ffi::scalar(lda, 5)?,
                ffi::scalar(ldu, 8)?,
                ffi::scalar(ldvt, 10)?,
                ffi::scalar(lwork, 12)?,
            )
        };
        let job = Job::parse(jz, 1)?;
        let m = ffi::dim(m, 2)?;
        let n = ffi::dim(n, 3)?;
        let mn = m.min(n);
        let lda = ffi::lead(lda_v, m, 5)?;
        // 'O' sends U over A when m >= n, and Vᵀ over A otherwise.
        let (job_u, job_vt) = match job {
            Job::OverA if m >= n => (Job::OverA, Job::All),
            Job::OverA => (Job::All, Job::OverA),
            j => (j, j),
        };
        let ldu = ffi::lead(ldu_v, job_u.array_rows(m, mn, true), 8)?;
        let ldvt = ffi::lead(ldvt_v, job_vt.array_rows(n, mn, false), 10)?;
        let lw = gesdd_min_lwork(job, m, n);
        let query = lwork == -1;
        if !query && ffi::dim(lwork, 12).map_or(true, |l| l < lw) {
            return Err(-12);
        }
        // SAFETY: `work` has at least one element (contract); null handled.
        unsafe { ffi::set_work0(work, ffi::work_size(lw)) };
        if query || mn == 0 {
            return Ok(());
        }
        // SAFETY: `A` spans `lda*(n-1)+m` elements (contract).
        if unsafe { has_non_finite(a, m, n, lda, 4)? } {
            return Err(-4);
        }
        let call = SvdCall {
            m,
            n,
            a,
            lda,
            s,
            u,
            ldu,
            vt,
            ldvt,
            job_u,
            job_vt,
        };
        // SAFETY: sizes and leading dimensions validated above; extents and
        // non-overlap are the routine's contract.
        unsafe { call.compute(4, 6, 7, 9) }
    });
    // SAFETY: `info` is writable by the routine's contract (null handled).
    unsafe { ffi::set_info(info, code) };
}

/// `dgesvd_`: SVD `A = U*Σ*Vᵀ` of the `m x n` matrix `A`, with separate
/// flags for `U` (`jobu`) and `Vᵀ` (`jobvt`), each one of:
///
/// - `'A'`: all vectors (`U` is `m x m`, `Vᵀ` is `n x n`);
/// - `'S'`: the leading `min(m,n)` into `u` (`m x mn`) or `vt` (`mn x n`);
/// - `'O'`: the leading `min(m,n)` over `A` (columns for `U`, rows for
///   `Vᵀ`); `jobu` and `jobvt` cannot both be `'O'`;
/// - `'N'`: none.
///
/// `s` receives the `min(m,n)` singular values in descending order. Arrays
/// that are not referenced are not touched; padding rows are untouched. `A`
/// is unchanged unless a flag is `'O'` (reference LAPACK destroys it).
///
/// Workspace: `lwork = -1` writes `max(1, 3*mn+mx, 5*mn)` into `work[0]`
/// and returns; otherwise `lwork` must be at least that.
///
/// `info`: 0 on success; `-i` for illegal argument `i` (1 `jobu`,
/// 2 `jobvt`, 3 `m`, 4 `n`, 6 `lda`, 9 `ldu`, 11 `ldvt`, 13 `lwork`);
/// `1` if the SVD did not converge or `A` has a NaN or Inf.
///
/// # Safety
/// As for [`dgesdd_`].
#[no_mangle]
pub unsafe extern "C" fn dgesvd_(
    jobu: *const c_char,
    jobvt: *const c_char,
    m: *const c_int,
    n: *const c_int,
    a: *mut f64,
    lda: *const c_int,
    s: *mut f64,
    u: *mut f64,
    ldu: *const c_int,
    vt: *mut f64,
    ldvt: *const c_int,
    work: *mut f64,
    lwork: *const c_int,
    info: *mut c_int,
) {
    let code = ffi::run(|| {
        // SAFETY: scalars passed by reference (Fortran ABI); null handled.
        let (ju, jv, m, n, lda_v, ldu_v, ldvt_v, lwork) = unsafe {
            (
                ffi::flag(jobu, 1)?,
                ffi::flag(jobvt, 2)?,
                ffi::scalar(m, 3)?,
                ffi::scalar(n, 4)?,
                ffi::scalar(lda, 6)?,
                ffi::scalar(ldu, 9)?,
                ffi::scalar(ldvt, 11)?,
                ffi::scalar(lwork, 13)?,
            )
        };
        let job_u = Job::parse(ju, 1)?;
        let job_vt = Job::parse(jv, 2)?;
        if job_u == Job::OverA && job_vt == Job::OverA {
            return Err(-2);
        }
        let m = ffi::dim(m, 3)?;
        let n = ffi::dim(n, 4)?;
        let mn = m.min(n);
        let lda = ffi::lead(lda_v, m, 6)?;
        let ldu = ffi::lead(ldu_v, job_u.array_rows(m, mn, true), 9)?;
        let ldvt = ffi::lead(ldvt_v, job_vt.array_rows(n, mn, false), 11)?;
        let lw = gesvd_min_lwork(m, n);
        let query = lwork == -1;
        if !query && ffi::dim(lwork, 13).map_or(true, |l| l < lw) {
            return Err(-13);
        }
        // SAFETY: `work` has at least one element (contract); null handled.
        unsafe { ffi::set_work0(work, ffi::work_size(lw)) };
        if query || mn == 0 {
            return Ok(());
        }
        // SAFETY: `A` spans `lda*(n-1)+m` elements (contract).
        if unsafe { has_non_finite(a, m, n, lda, 5)? } {
            return Err(1);
        }
        let call = SvdCall {
            m,
            n,
            a,
            lda,
            s,
            u,
            ldu,
            vt,
            ldvt,
            job_u,
            job_vt,
        };
        // SAFETY: sizes and leading dimensions validated above; extents and
        // non-overlap are the routine's contract.
        unsafe { call.compute(5, 7, 8, 10) }
    });
    // SAFETY: `info` is writable by the routine's contract (null handled).
    unsafe { ffi::set_info(info, code) };
}
