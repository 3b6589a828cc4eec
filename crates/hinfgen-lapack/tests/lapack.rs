//! dpotrf_, dpotrs_, dsyevr_, dgesdd_, dgesvd_ checked by reconstruction
//! and orthogonality, called through the `lapack` crate as Clarabel calls
//! them (including its workspace-query protocol).

use hinfgen_lapack as _;

mod common;
use common::*;

// ---------------------------------------------------------------- Cholesky

/// The triangular factor as a full matrix (zeros in the other triangle).
fn triangle(a: &Padded, upper: bool) -> Padded {
    Padded::from_fn(a.rows, a.cols, 0, |i, j| {
        if (upper && i <= j) || (!upper && i >= j) {
            a.get(i, j)
        } else {
            0.0
        }
    })
}

#[test]
fn dpotrf_factors_spd_matrices_on_either_triangle() {
    let mut rng = Rng::new(10);
    for n in [1, 2, 5, 16, 47] {
        for uplo in [b'L', b'U'] {
            for pad in [0, 3] {
                let a0 = spd(n, &mut rng);
                let mut a = repad(&a0, pad);
                // Garbage in the triangle that must not be read nor written.
                let other = Padded::random(n, n, 0, &mut rng);
                for j in 0..n {
                    for i in 0..n {
                        if (uplo == b'L' && i < j) || (uplo == b'U' && i > j) {
                            a.set(i, j, 1e6 * other.get(i, j));
                        }
                    }
                }
                let before = a.clone();
                let mut info = 99;
                // SAFETY: `a` holds an n x n matrix with ld = a.ld.
                unsafe { lapack::dpotrf(uplo, n as i32, &mut a.data, a.ld as i32, &mut info) };
                assert_eq!(info, 0);
                let f = triangle(&a, uplo == b'U');
                let rec = if uplo == b'L' {
                    matmul(&f, &f.transpose())
                } else {
                    matmul(&f.transpose(), &f)
                };
                let d = max_diff(&rec, &a0);
                assert!(d < 1e-12 * n as f64 * n as f64, "n={n} {uplo}: {d}");
                for j in 0..n {
                    for i in 0..n {
                        if (uplo == b'L' && i < j) || (uplo == b'U' && i > j) {
                            assert_eq!(a.get(i, j), before.get(i, j), "other triangle written");
                        }
                        if i == j {
                            assert!(a.get(i, i) > 0.0);
                        }
                    }
                }
                a.assert_padding_intact("dpotrf A");
            }
        }
    }
}

#[test]
fn dpotrf_reports_the_first_non_positive_leading_minor() {
    // Leading minors of order 1, 2 are positive, order 3 is not.
    let n = 5;
    let mut a = Padded::from_fn(n, n, 1, |i, j| if i == j { 1.0 } else { 0.0 });
    a.set(2, 2, -1.0);
    for uplo in [b'L', b'U'] {
        let mut b = a.clone();
        let mut info = 0;
        // SAFETY: n x n with ld = n + 1.
        unsafe { lapack::dpotrf(uplo, n as i32, &mut b.data, b.ld as i32, &mut info) };
        assert_eq!(info, 3, "uplo {uplo}");
    }
    // A singular positive semidefinite matrix: minor of order 2 is zero.
    let mut s = Padded::from_fn(3, 3, 0, |_, _| 1.0);
    let mut info = 0;
    // SAFETY: 3 x 3, ld 3.
    unsafe { lapack::dpotrf(b'L', 3, &mut s.data, 3, &mut info) };
    assert_eq!(info, 2);
}

#[test]
fn dpotrf_and_dpotrs_reject_bad_arguments() {
    let mut a = vec![1.0; 16];
    let mut b = vec![1.0; 16];
    let mut info = 0;
    // SAFETY: every call below is rejected before touching the arrays,
    // which are large enough in any case.
    unsafe {
        lapack::dpotrf(b'X', 2, &mut a, 2, &mut info);
        assert_eq!(info, -1);
        lapack::dpotrf(b'L', -1, &mut a, 2, &mut info);
        assert_eq!(info, -2);
        lapack::dpotrf(b'U', 3, &mut a, 2, &mut info);
        assert_eq!(info, -4);
        lapack::dpotrs(b'?', 2, 1, &a, 2, &mut b, 2, &mut info);
        assert_eq!(info, -1);
        lapack::dpotrs(b'L', -2, 1, &a, 2, &mut b, 2, &mut info);
        assert_eq!(info, -2);
        lapack::dpotrs(b'L', 2, -1, &a, 2, &mut b, 2, &mut info);
        assert_eq!(info, -3);
        lapack::dpotrs(b'L', 3, 1, &a, 2, &mut b, 3, &mut info);
        assert_eq!(info, -5);
        lapack::dpotrs(b'L', 3, 1, &a, 3, &mut b, 2, &mut info);
        assert_eq!(info, -7);
    }
    assert!(a.iter().chain(&b).all(|&x| x == 1.0));
}

#[test]
fn dpotrs_solves_with_the_factor() {
    let mut rng = Rng::new(11);
    for n in [1, 4, 13, 40] {
        for nrhs in [1, 3, 8] {
            for uplo in [b'L', b'U'] {
                let a0 = spd(n, &mut rng);
                let mut a = repad(&a0, 2);
                let mut info = 1;
                // SAFETY: n x n with ld = n + 2.
                unsafe { lapack::dpotrf(uplo, n as i32, &mut a.data, a.ld as i32, &mut info) };
                assert_eq!(info, 0);
                let factor = a.clone();
                let b0 = Padded::random(n, nrhs, 0, &mut rng);
                let mut x = repad(&b0, 3);
                // SAFETY: factor n x n (ld n+2), rhs n x nrhs (ld n+3).
                unsafe {
                    lapack::dpotrs(
                        uplo,
                        n as i32,
                        nrhs as i32,
                        &a.data,
                        a.ld as i32,
                        &mut x.data,
                        x.ld as i32,
                        &mut info,
                    )
                };
                assert_eq!(info, 0);
                let d = max_diff(&matmul(&a0, &x), &b0);
                assert!(d < 1e-10, "n={n} nrhs={nrhs} {uplo}: residual {d}");
                assert_eq!(a.data, factor.data, "dpotrs wrote to A");
                x.assert_padding_intact("dpotrs B");
            }
        }
    }
}

// ---------------------------------------------------------------- dsyevr

/// Calls dsyevr the way Clarabel does: a workspace query with lwork = -1 and
/// liwork = -1 on 1-element work arrays, resize, then the real call. For
/// jobz = 'N', `z` is a 1-element array with ldz = n, as in Clarabel.
#[allow(clippy::too_many_arguments)]
fn syevr(
    jobz: u8,
    range: u8,
    uplo: u8,
    a: &mut Padded,
    vl: f64,
    vu: f64,
    il: i32,
    iu: i32,
    zpad: usize,
) -> (i32, Vec<f64>, Padded, i32) {
    let n = a.rows;
    let ldz = n + zpad;
    let mut z = if jobz == b'V' {
        Padded::from_fn(n, n, zpad, |_, _| SENTINEL)
    } else {
        Padded {
            rows: 0,
            cols: 0,
            ld: 1,
            data: vec![SENTINEL],
        }
    };
    let mut w = vec![0.0; n];
    let mut isuppz = vec![0; 2 * n.max(1)];
    let mut work = vec![1.0];
    let mut iwork = vec![1];
    let mut m = -1;
    let mut info = -1;
    for pass in 0..2 {
        let (lwork, liwork) = if pass == 0 {
            (-1, -1)
        } else {
            (work.len() as i32, iwork.len() as i32)
        };
        // SAFETY: every array has the extent LAPACK requires for these
        // arguments (`z` only when jobz = 'V').
        unsafe {
            lapack::dsyevr(
                jobz,
                range,
                uplo,
                n as i32,
                &mut a.data,
                a.ld as i32,
                vl,
                vu,
                il,
                iu,
                -1.0,
                &mut m,
                &mut w,
                &mut z.data,
                ldz as i32,
                &mut isuppz,
                &mut work,
                lwork,
                &mut iwork,
                liwork,
                &mut info,
            )
        };
        if info != 0 {
            break;
        }
        if pass == 0 {
            assert!(work[0] >= (26 * n).max(1) as f64, "lwork query too small");
            assert!(iwork[0] >= (10 * n).max(1) as i32, "liwork query too small");
            work.resize(work[0] as usize, 0.0);
            iwork.resize(iwork[0] as usize, 0);
        }
    }
    (info, w, z, m)
}

/// Symmetric matrix with the triangle opposite `uplo` filled with garbage.
fn symmetric_with_garbage(n: usize, uplo: u8, pad: usize, rng: &mut Rng) -> (Padded, Padded) {
    let r = Padded::random(n, n, 0, rng);
    let sym = Padded::from_fn(n, n, 0, |i, j| r.get(i.min(j), i.max(j)));
    let stored = Padded::from_fn(n, n, pad, |i, j| {
        let read = if uplo == b'U' { i <= j } else { i >= j };
        if read {
            sym.get(i, j)
        } else {
            1e3 + (i * n + j) as f64
        }
    });
    (sym, stored)
}

fn check_eigvecs(sym: &Padded, w: &[f64], z: &Padded, cols: usize, tol: f64, what: &str) {
    let n = sym.rows;
    let zc = Padded::from_fn(n, cols, 0, |i, j| z.get(i, j));
    // Orthonormal columns.
    let ztz = matmul(&zc.transpose(), &zc);
    assert!(max_diff(&ztz, &identity(cols)) < tol, "{what}: ZᵀZ != I");
    // A Z = Z Λ.
    let az = matmul(sym, &zc);
    let zl = Padded::from_fn(n, cols, 0, |i, j| zc.get(i, j) * w[j]);
    assert!(max_diff(&az, &zl) < tol, "{what}: AZ != ZΛ");
}

#[test]
fn dsyevr_all_eigenpairs_both_triangles() {
    let mut rng = Rng::new(20);
    for n in [1, 2, 4, 10, 37, 64] {
        for uplo in [b'U', b'L'] {
            for pad in [0, 2] {
                let (sym, stored) = symmetric_with_garbage(n, uplo, pad, &mut rng);
                let mut a = stored.clone();
                let (info, w, z, m) = syevr(b'V', b'A', uplo, &mut a, 0.0, 0.0, 0, 0, 1);
                assert_eq!((info, m), (0, n as i32));
                assert!(w.windows(2).all(|p| p[0] <= p[1]), "not ascending");
                check_eigvecs(&sym, &w, &z, n, 1e-11 * n as f64, &format!("n={n} {uplo}"));
                // Q Λ Qᵀ reconstructs A.
                let ql = Padded::from_fn(n, n, 0, |i, j| z.get(i, j) * w[j]);
                let rec = matmul(&ql, &Padded::from_fn(n, n, 0, |i, j| z.get(j, i)));
                assert!(max_diff(&rec, &sym) < 1e-11 * n as f64);
                z.assert_padding_intact("dsyevr Z");
                a.assert_padding_intact("dsyevr A");
                // jobz = 'N' returns the same eigenvalues and leaves z alone.
                let mut a2 = stored.clone();
                let (info, w2, z2, m2) = syevr(b'N', b'A', uplo, &mut a2, 0.0, 0.0, 0, 0, 0);
                assert_eq!((info, m2), (0, n as i32));
                assert_eq!(z2.data, vec![SENTINEL]);
                for (x, y) in w.iter().zip(&w2) {
                    assert!((x - y).abs() < 1e-12 * n as f64);
                }
            }
        }
    }
}

#[test]
fn dsyevr_matches_known_spectrum() {
    // tridiag(-1, 2, -1) has eigenvalues 2 - 2cos(kπ/(n+1)), k = 1..n.
    let n = 30;
    let t = Padded::from_fn(n, n, 0, |i, j| match i.abs_diff(j) {
        0 => 2.0,
        1 => -1.0,
        _ => 0.0,
    });
    for jobz in [b'N', b'V'] {
        let mut a = t.clone();
        let (info, w, _, _) = syevr(jobz, b'A', b'U', &mut a, 0.0, 0.0, 0, 0, 0);
        assert_eq!(info, 0);
        for (k, x) in w.iter().enumerate() {
            let want = 2.0 - 2.0 * ((k + 1) as f64 * std::f64::consts::PI / (n + 1) as f64).cos();
            assert!((x - want).abs() < 1e-13, "λ_{k}: {x} vs {want}");
        }
    }
}

/// Eigenvalues alone of small matrices take a separate path (nalgebra, n ≤ 32): on the
/// hard cases of an interior-point method near convergence (eigenvalues spanning 1e-12 to
/// 1e4, clusters, exact repeats, a scaled identity) they agree with the eigenvalues that
/// come with the vectors (faer) to 1e-13 of the spectral radius.
#[test]
fn dsyevr_eigenvalues_alone_on_graded_and_clustered_spectra() {
    let mut rng = Rng::new(21);
    for n in [2, 3, 6, 12, 32] {
        // A random orthogonal Q from the vectors of a random symmetric matrix.
        let (sym, _) = symmetric_with_garbage(n, b'L', 0, &mut rng);
        let mut s0 = sym.clone();
        let (_, _, q, _) = syevr(b'V', b'A', b'L', &mut s0, 0.0, 0.0, 0, 0, 0);
        let spectra: [Vec<f64>; 4] = [
            (0..n)
                .map(|k| 10f64.powf(-12.0 + 16.0 * k as f64 / (n - 1) as f64))
                .collect(),
            (0..n).map(|k| 1.0 + 1e-10 * k as f64).collect(),
            (0..n)
                .map(|k| if k % 2 == 0 { 3.0 } else { -1e-8 })
                .collect(),
            vec![7.5; n],
        ];
        for lambda in spectra {
            let ql = Padded::from_fn(n, n, 0, |i, j| q.get(i, j) * lambda[j]);
            let a0 = matmul(&ql, &q.transpose());
            let radius = lambda.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for uplo in [b'U', b'L'] {
                let (mut a1, mut a2) = (a0.clone(), a0.clone());
                let (i1, alone, _, _) = syevr(b'N', b'A', uplo, &mut a1, 0.0, 0.0, 0, 0, 0);
                let (i2, with, _, _) = syevr(b'V', b'A', uplo, &mut a2, 0.0, 0.0, 0, 0, 0);
                assert_eq!((i1, i2), (0, 0));
                let mut want = lambda.clone();
                want.sort_by(f64::total_cmp);
                for k in 0..n {
                    assert!(
                        (alone[k] - with[k]).abs() <= 1e-13 * radius,
                        "n={n} {uplo}: λ_{k} {} vs {}",
                        alone[k],
                        with[k]
                    );
                    assert!((alone[k] - want[k]).abs() <= 1e-12 * radius, "n={n}: λ_{k}");
                }
            }
        }
    }
}

#[test]
fn dsyevr_value_and_index_ranges() {
    let mut rng = Rng::new(21);
    let n = 12;
    let (sym, stored) = symmetric_with_garbage(n, b'L', 1, &mut rng);
    let mut a = stored.clone();
    let (_, all, _, _) = syevr(b'N', b'A', b'L', &mut a, 0.0, 0.0, 0, 0, 0);
    // Indices 3..=7 (1-based).
    for jobz in [b'N', b'V'] {
        let mut a = stored.clone();
        let (info, w, z, m) = syevr(jobz, b'I', b'L', &mut a, 0.0, 0.0, 3, 7, 2);
        assert_eq!((info, m), (0, 5));
        for k in 0..5 {
            assert!((w[k] - all[k + 2]).abs() < 1e-12);
        }
        if jobz == b'V' {
            check_eigvecs(&sym, &w, &z, 5, 1e-10, "range I");
            // Columns beyond m are not written.
            for j in 5..n {
                for i in 0..n {
                    assert_eq!(z.get(i, j), SENTINEL);
                }
            }
            z.assert_padding_intact("range I Z");
        }
    }
    // Values in (vl, vu], with bounds between eigenvalues.
    let vl = 0.5 * (all[1] + all[2]);
    let vu = 0.5 * (all[8] + all[9]);
    for jobz in [b'N', b'V'] {
        let mut a = stored.clone();
        let (info, w, z, m) = syevr(jobz, b'V', b'L', &mut a, vl, vu, 0, 0, 0);
        assert_eq!((info, m), (0, 7));
        for k in 0..7 {
            assert!((w[k] - all[k + 2]).abs() < 1e-12);
        }
        if jobz == b'V' {
            check_eigvecs(&sym, &w, &z, 7, 1e-10, "range V");
        }
    }
    // An interval holding no eigenvalue.
    let mut a = stored.clone();
    let hi = all[n - 1] + 10.0;
    let (info, _, _, m) = syevr(b'V', b'V', b'L', &mut a, hi, hi + 1.0, 0, 0, 0);
    assert_eq!((info, m), (0, 0));
}

#[test]
fn dsyevr_rejects_bad_arguments() {
    let n = 4;
    let mut rng = Rng::new(22);
    let (_, stored) = symmetric_with_garbage(n, b'U', 0, &mut rng);
    let call = |jobz: u8,
                range: u8,
                uplo: u8,
                lda: i32,
                vl: f64,
                vu: f64,
                il: i32,
                iu: i32,
                ldz: i32,
                lwork: i32,
                liwork: i32| {
        let mut a = stored.clone();
        let (mut w, mut z) = (vec![0.0; n], vec![0.0; 64]);
        let (mut isuppz, mut work, mut iwork) = (vec![0; 2 * n], vec![0.0; 200], vec![0; 100]);
        let (mut m, mut info) = (0, 0);
        // SAFETY: arrays are larger than any extent these arguments imply.
        unsafe {
            lapack::dsyevr(
                jobz,
                range,
                uplo,
                n as i32,
                &mut a.data,
                lda,
                vl,
                vu,
                il,
                iu,
                -1.0,
                &mut m,
                &mut w,
                &mut z,
                ldz,
                &mut isuppz,
                &mut work,
                lwork,
                &mut iwork,
                liwork,
                &mut info,
            )
        };
        info
    };
    assert_eq!(call(b'V', b'A', b'U', 4, 0., 0., 0, 0, 4, 200, 100), 0);
    assert_eq!(call(b'X', b'A', b'U', 4, 0., 0., 0, 0, 4, 200, 100), -1);
    assert_eq!(call(b'V', b'B', b'U', 4, 0., 0., 0, 0, 4, 200, 100), -2);
    assert_eq!(call(b'V', b'A', b'Q', 4, 0., 0., 0, 0, 4, 200, 100), -3);
    assert_eq!(call(b'V', b'A', b'U', 3, 0., 0., 0, 0, 4, 200, 100), -6);
    assert_eq!(call(b'V', b'V', b'U', 4, 1., 1., 0, 0, 4, 200, 100), -8);
    assert_eq!(call(b'V', b'I', b'U', 4, 0., 0., 0, 2, 4, 200, 100), -9);
    assert_eq!(call(b'V', b'I', b'U', 4, 0., 0., 2, 5, 4, 200, 100), -10);
    assert_eq!(call(b'V', b'I', b'U', 4, 0., 0., 3, 2, 4, 200, 100), -10);
    assert_eq!(call(b'V', b'A', b'U', 4, 0., 0., 0, 0, 3, 200, 100), -15);
    assert_eq!(call(b'N', b'A', b'U', 4, 0., 0., 0, 0, 1, 200, 100), 0);
    assert_eq!(call(b'V', b'A', b'U', 4, 0., 0., 0, 0, 4, 103, 100), -18);
    assert_eq!(call(b'V', b'A', b'U', 4, 0., 0., 0, 0, 4, 104, 39), -20);
    assert_eq!(call(b'V', b'A', b'U', 4, 0., 0., 0, 0, 4, 104, 40), 0);
}

#[test]
fn dsyevr_reports_failure_on_nan_input() {
    let mut a = Padded::from_fn(5, 5, 0, |i, j| if i == j { 1.0 } else { 0.0 });
    a.set(1, 3, f64::NAN);
    let (info, _, _, _) = syevr(b'V', b'A', b'U', &mut a, 0.0, 0.0, 0, 0, 0);
    assert!(info > 0);
}

// ---------------------------------------------------------------- SVD

struct SvdOut {
    info: i32,
    s: Vec<f64>,
    u: Padded,
    vt: Padded,
    a: Padded,
}

/// gesdd (`jobvt == 0`) or gesvd, with Clarabel's query-then-call protocol.
fn run_svd(gesdd: bool, jobu: u8, jobvt: u8, a0: &Padded, pad: usize) -> SvdOut {
    let (m, n) = (a0.rows, a0.cols);
    let mn = m.min(n);
    let mut a = repad(a0, pad);
    // Output arrays sized for the 'A' case so any flag fits; sentinels
    // everywhere so that writes outside the documented block show.
    let mut u = Padded::from_fn(m, m, pad + 1, |_, _| SENTINEL);
    let mut vt = Padded::from_fn(n, n, pad + 2, |_, _| SENTINEL);
    let mut s = vec![0.0; mn];
    let mut work = vec![1.0];
    let mut iwork = vec![0; 8 * mn];
    let mut info = -1;
    for pass in 0..2 {
        let lwork = if pass == 0 { -1 } else { work.len() as i32 };
        // SAFETY: all arrays are at least as large as LAPACK requires.
        unsafe {
            if gesdd {
                lapack::dgesdd(
                    jobu,
                    m as i32,
                    n as i32,
                    &mut a.data,
                    a.ld as i32,
                    &mut s,
                    &mut u.data,
                    u.ld as i32,
                    &mut vt.data,
                    vt.ld as i32,
                    &mut work,
                    lwork,
                    &mut iwork,
                    &mut info,
                )
            } else {
                lapack::dgesvd(
                    jobu,
                    jobvt,
                    m as i32,
                    n as i32,
                    &mut a.data,
                    a.ld as i32,
                    &mut s,
                    &mut u.data,
                    u.ld as i32,
                    &mut vt.data,
                    vt.ld as i32,
                    &mut work,
                    lwork,
                    &mut info,
                )
            }
        };
        if info != 0 {
            break;
        }
        if pass == 0 {
            assert!(work[0] >= 1.0);
            work.resize(work[0] as usize, 0.0);
        }
    }
    // Padding rows beyond each array's ld-block, and the unused part of u
    // and vt, are checked by the callers through these views.
    SvdOut { info, s, u, vt, a }
}

/// Takes `rows x cols` from a padded output.
fn block(x: &Padded, rows: usize, cols: usize) -> Padded {
    Padded::from_fn(rows, cols, 0, |i, j| x.get(i, j))
}

/// Checks A = U Σ Vᵀ and orthonormality for a given U (m x ku), Vᵀ (kv x n).
fn check_svd(a0: &Padded, s: &[f64], u: &Padded, vt: &Padded, what: &str) {
    let (m, n) = (a0.rows, a0.cols);
    let mn = m.min(n);
    let tol = 1e-12 * (m.max(n) as f64) * 10.0;
    assert!(s.windows(2).all(|p| p[0] >= p[1]), "{what}: not descending");
    assert!(s.iter().all(|&x| x >= 0.0), "{what}: negative");
    assert!(
        max_diff(&matmul(&u.transpose(), u), &identity(u.cols)) < tol,
        "{what}: UᵀU"
    );
    assert!(
        max_diff(&matmul(vt, &vt.transpose()), &identity(vt.rows)) < tol,
        "{what}: VᵀV"
    );
    let us = Padded::from_fn(m, mn, 0, |i, j| u.get(i, j) * s[j]);
    let rec = matmul(&us, &block(vt, mn, n));
    assert!(max_diff(&rec, a0) < tol, "{what}: A != UΣVᵀ");
}

/// Every stored element outside the `rows x cols` block is still a
/// sentinel (covers both padding rows and unreferenced columns).
fn assert_only_block_written(x: &Padded, rows: usize, cols: usize, what: &str) {
    for j in 0..x.data.len() / x.ld {
        for i in 0..x.ld {
            if i >= rows || j >= cols {
                assert_eq!(
                    x.data[i + j * x.ld].to_bits(),
                    SENTINEL.to_bits(),
                    "{what}: ({i},{j}) written"
                );
            }
        }
    }
}

/// Small SVDs of the matrices where small-matrix SVDs go wrong (rank-deficient, zero,
/// repeated and graded singular values): the factors reproduce A and are orthonormal, and
/// the values alone agree with those that come with the vectors. (nalgebra's SVD, tried
/// for its lower cost per call, missed A V = U Σ by up to 4e5·n·ε·σ₁ on a quarter of the
/// SVDs of a quadruped solve; the provider stays on faer for every SVD.)
#[test]
fn small_svds_of_rank_deficient_and_graded_matrices() {
    let mut rng = Rng::new(31);
    for n in [2, 3, 5, 12, 32] {
        let g = Padded::random(n, n, 0, &mut rng);
        let h = Padded::random(n, n, 0, &mut rng);
        let rank1 = Padded::from_fn(n, n, 0, |i, j| g.get(i, 0) * h.get(0, j));
        let half = matmul(
            &Padded::from_fn(n, n / 2 + 1, 0, |i, j| g.get(i, j)),
            &Padded::from_fn(n / 2 + 1, n, 0, |i, j| h.get(i, j)),
        );
        let zero = Padded::from_fn(n, n, 0, |_, _| 0.0);
        let repeated = Padded::from_fn(n, n, 0, |i, j| if i == j { 2.5 } else { 0.0 });
        let graded = Padded::from_fn(n, n, 0, |i, j| g.get(i, j) * 10f64.powi(-(j as i32)));
        let cases = [rank1, half, zero, repeated, graded];
        for (c, a0) in cases.iter().enumerate() {
            let what = format!("case {c} n={n}");
            let r = run_svd(true, b'A', 0, a0, 1);
            assert_eq!(r.info, 0, "{what}");
            check_svd(a0, &r.s, &block(&r.u, n, n), &block(&r.vt, n, n), &what);
            // Values alone agree with the values that come with the vectors.
            let vals = run_svd(true, b'N', 0, a0, 0);
            let s1 = r.s[0].max(1.0);
            for (x, y) in r.s.iter().zip(&vals.s) {
                assert!((x - y).abs() < 1e-13 * n as f64 * s1, "{what}: {x} vs {y}");
            }
        }
    }
}

const SHAPES: [(usize, usize); 6] = [(6, 4), (4, 6), (5, 5), (1, 3), (3, 1), (30, 17)];

#[test]
fn dgesdd_every_jobz() {
    let mut rng = Rng::new(30);
    for (m, n) in SHAPES {
        let mn = m.min(n);
        let a0 = Padded::random(m, n, 0, &mut rng);
        let base = run_svd(true, b'N', 0, &a0, 0);
        assert_eq!(base.info, 0);
        for jobz in [b'A', b'S', b'O', b'N'] {
            for pad in [0, 2] {
                let what = format!("gesdd {} {m}x{n} pad {pad}", jobz as char);
                let r = run_svd(true, jobz, 0, &a0, pad);
                assert_eq!(r.info, 0, "{what}");
                for (x, y) in r.s.iter().zip(&base.s) {
                    assert!((x - y).abs() < 1e-12, "{what}: s differs from jobz=N");
                }
                let (u, vt) = match jobz {
                    b'A' => {
                        assert_only_block_written(&r.u, m, m, &what);
                        assert_only_block_written(&r.vt, n, n, &what);
                        (block(&r.u, m, m), block(&r.vt, n, n))
                    }
                    b'S' => {
                        assert_only_block_written(&r.u, m, mn, &what);
                        assert_only_block_written(&r.vt, mn, n, &what);
                        (block(&r.u, m, mn), block(&r.vt, mn, n))
                    }
                    b'O' if m >= n => {
                        assert_only_block_written(&r.u, 0, 0, &what);
                        assert_only_block_written(&r.vt, n, n, &what);
                        (block(&r.a, m, n), block(&r.vt, n, n))
                    }
                    b'O' => {
                        assert_only_block_written(&r.u, m, m, &what);
                        assert_only_block_written(&r.vt, 0, 0, &what);
                        (block(&r.u, m, m), block(&r.a, m, n))
                    }
                    _ => {
                        assert_only_block_written(&r.u, 0, 0, &what);
                        assert_only_block_written(&r.vt, 0, 0, &what);
                        continue;
                    }
                };
                check_svd(&a0, &r.s, &u, &vt, &what);
                r.a.assert_padding_intact(&what);
                if jobz != b'O' {
                    assert!(max_diff(&r.a, &a0) == 0.0, "{what}: A changed");
                }
            }
        }
    }
}

#[test]
fn dgesvd_every_flag_pair() {
    let mut rng = Rng::new(31);
    let flags = [b'A', b'S', b'O', b'N'];
    for (m, n) in SHAPES {
        let mn = m.min(n);
        let a0 = Padded::random(m, n, 0, &mut rng);
        for ju in flags {
            for jv in flags {
                let what = format!("gesvd {}{} {m}x{n}", ju as char, jv as char);
                let r = run_svd(false, ju, jv, &a0, 1);
                if ju == b'O' && jv == b'O' {
                    assert_eq!(r.info, -2, "{what}");
                    continue;
                }
                assert_eq!(r.info, 0, "{what}");
                let u = match ju {
                    b'A' => Some(block(&r.u, m, m)),
                    b'S' => Some(block(&r.u, m, mn)),
                    b'O' => Some(block(&r.a, m, mn)),
                    _ => None,
                };
                let vt = match jv {
                    b'A' => Some(block(&r.vt, n, n)),
                    b'S' => Some(block(&r.vt, mn, n)),
                    b'O' => Some(block(&r.a, mn, n)),
                    _ => None,
                };
                let urows = if matches!(ju, b'A' | b'S') { m } else { 0 };
                let ucols = match ju {
                    b'A' => m,
                    b'S' => mn,
                    _ => 0,
                };
                let vrows = match jv {
                    b'A' => n,
                    b'S' => mn,
                    _ => 0,
                };
                assert_only_block_written(&r.u, urows, ucols, &what);
                assert_only_block_written(&r.vt, vrows, if vrows > 0 { n } else { 0 }, &what);
                r.a.assert_padding_intact(&what);
                match (u, vt) {
                    (Some(u), Some(vt)) => check_svd(&a0, &r.s, &u, &vt, &what),
                    (Some(u), None) => {
                        // U Σ's columns are A V: check UᵀA A ᵀU = Σ².
                        let uta = matmul(&block(&u, m, mn).transpose(), &a0);
                        let g = matmul(&uta, &uta.transpose());
                        let want =
                            Padded::from_fn(
                                mn,
                                mn,
                                0,
                                |i, j| if i == j { r.s[i] * r.s[i] } else { 0.0 },
                            );
                        assert!(max_diff(&g, &want) < 1e-10, "{what}");
                    }
                    (None, Some(vt)) => {
                        let av = matmul(&a0, &block(&vt, mn, n).transpose());
                        let g = matmul(&av.transpose(), &av);
                        let want =
                            Padded::from_fn(
                                mn,
                                mn,
                                0,
                                |i, j| if i == j { r.s[i] * r.s[i] } else { 0.0 },
                            );
                        assert!(max_diff(&g, &want) < 1e-10, "{what}");
                    }
                    (None, None) => {
                        assert!(max_diff(&r.a, &a0) == 0.0, "{what}: A changed");
                    }
                }
            }
        }
    }
}

#[test]
fn singular_values_of_a_known_matrix() {
    // A signed, permuted diagonal: singular values are the sorted |d_i|.
    let d = [3.0, -7.0, 0.5, 2.0];
    let perm = [2, 0, 3, 1];
    let a0 = Padded::from_fn(
        5,
        4,
        0,
        |i, j| if i < 4 && perm[i] == j { d[j] } else { 0.0 },
    );
    for gesdd in [true, false] {
        let r = run_svd(gesdd, b'S', b'S', &a0, 0);
        assert_eq!(r.info, 0);
        let want = [7.0, 3.0, 2.0, 0.5];
        for (x, y) in r.s.iter().zip(want) {
            assert!((x - y).abs() < 1e-14, "{x} vs {y}");
        }
    }
}

#[test]
fn svd_rejects_bad_arguments_and_nan() {
    let call =
        |gesdd: bool, ju: u8, jv: u8, m: i32, n: i32, lda: i32, ldu: i32, ldvt: i32, lwork: i32| {
            let mut a = vec![1.0; 64];
            let (mut s, mut u, mut vt) = (vec![0.0; 8], vec![0.0; 64], vec![0.0; 64]);
            let (mut work, mut iwork) = (vec![0.0; 1000], vec![0; 64]);
            let mut info = 0;
            // SAFETY: arrays are larger than any extent these arguments imply.
            unsafe {
                if gesdd {
                    lapack::dgesdd(
                        ju, m, n, &mut a, lda, &mut s, &mut u, ldu, &mut vt, ldvt, &mut work,
                        lwork, &mut iwork, &mut info,
                    )
                } else {
                    lapack::dgesvd(
                        ju, jv, m, n, &mut a, lda, &mut s, &mut u, ldu, &mut vt, ldvt, &mut work,
                        lwork, &mut info,
                    )
                }
            };
            info
        };
    // gesdd, 4 x 3, 'S': min lwork = 4*9 + 21 = 57.
    assert_eq!(call(true, b'S', 0, 4, 3, 4, 4, 3, 57), 0);
    assert_eq!(call(true, b'S', 0, 4, 3, 4, 4, 3, 56), -12);
    assert_eq!(call(true, b'X', 0, 4, 3, 4, 4, 3, 57), -1);
    assert_eq!(call(true, b'S', 0, -4, 3, 4, 4, 3, 57), -2);
    assert_eq!(call(true, b'S', 0, 4, -3, 4, 4, 3, 57), -3);
    assert_eq!(call(true, b'S', 0, 4, 3, 3, 4, 3, 57), -5);
    assert_eq!(call(true, b'S', 0, 4, 3, 4, 3, 3, 57), -8);
    assert_eq!(call(true, b'S', 0, 4, 3, 4, 4, 2, 57), -10);
    assert_eq!(call(true, b'A', 0, 3, 4, 3, 3, 3, 1000), -10);
    assert_eq!(call(true, b'N', 0, 4, 3, 4, 1, 1, 1000), 0);
    // gesvd, 4 x 3: min lwork = max(3*3 + 4, 5*3) = 15.
    assert_eq!(call(false, b'S', b'S', 4, 3, 4, 4, 3, 15), 0);
    assert_eq!(call(false, b'S', b'S', 4, 3, 4, 4, 3, 14), -13);
    assert_eq!(call(false, b'B', b'S', 4, 3, 4, 4, 3, 15), -1);
    assert_eq!(call(false, b'S', b'B', 4, 3, 4, 4, 3, 15), -2);
    assert_eq!(call(false, b'S', b'S', 4, 3, 4, 3, 3, 15), -9);
    assert_eq!(call(false, b'S', b'A', 4, 3, 4, 4, 2, 15), -11);
    assert_eq!(call(false, b'N', b'N', 4, 3, 4, 1, 1, 15), 0);

    let mut a0 = Padded::random(4, 4, 0, &mut Rng::new(32));
    a0.set(2, 1, f64::INFINITY);
    assert_eq!(run_svd(true, b'S', 0, &a0, 0).info, -4);
    assert!(run_svd(false, b'S', b'S', &a0, 0).info > 0);
}
