//! dgemm_, dsyrk_, dsyr2k_ against triple-loop references, called through
//! the `blas` crate exactly as Clarabel calls them.

use hinfgen_lapack as _;
use hinfgen_lapack::last_blas_error;

mod common;
use common::*;

const TOL: f64 = 1e-12;

fn op(x: &Padded, t: u8) -> Padded {
    if t == b'N' {
        x.clone()
    } else {
        x.transpose()
    }
}

#[test]
fn dgemm_matches_triple_loop() {
    let mut rng = Rng::new(1);
    let shapes = [
        (3, 5, 4),
        (7, 2, 6),
        (1, 1, 1),
        (17, 9, 33),
        (40, 31, 25),
        (5, 6, 0),
    ];
    let scalars = [(1.3, -0.7), (1.0, 0.0), (1.0, 1.0), (-2.0, 0.5), (0.0, 2.0)];
    let mut cases = 0;
    for &(m, n, k) in &shapes {
        for ta in [b'N', b'T'] {
            for tb in [b'N', b'T'] {
                for (alpha, beta) in scalars {
                    for pad in [0, 3] {
                        let a = if ta == b'N' {
                            Padded::random(m, k, pad, &mut rng)
                        } else {
                            Padded::random(k, m, pad, &mut rng)
                        };
                        let b = if tb == b'N' {
                            Padded::random(k, n, pad + 1, &mut rng)
                        } else {
                            Padded::random(n, k, pad + 1, &mut rng)
                        };
                        let c0 = Padded::random(m, n, pad + 2, &mut rng);
                        let mut c = c0.clone();
                        // SAFETY: the slices have the extents the sizes
                        // and leading dimensions describe.
                        unsafe {
                            blas::dgemm(
                                ta,
                                tb,
                                m as i32,
                                n as i32,
                                k as i32,
                                alpha,
                                &a.data,
                                a.ld(),
                                &b.data,
                                b.ld(),
                                beta,
                                &mut c.data,
                                c.ld as i32,
                            )
                        };
                        assert_eq!(last_blas_error(), None);
                        let prod = matmul(&op(&a, ta), &op(&b, tb));
                        let want = Padded::from_fn(m, n, 0, |i, j| {
                            alpha * prod.get(i, j) + beta * c0.get(i, j)
                        });
                        let d = max_diff(&c, &want);
                        assert!(
                            d < TOL * (k as f64 + 1.0),
                            "{ta} {tb} {m}x{n}x{k} a={alpha} b={beta}: {d}"
                        );
                        c.assert_padding_intact("dgemm C");
                        a.assert_padding_intact("dgemm A");
                        cases += 1;
                    }
                }
            }
        }
    }
    assert_eq!(cases, shapes.len() * 4 * scalars.len() * 2);
}

#[test]
fn dgemm_beta_zero_ignores_nan_in_c_and_lowercase_flags_work() {
    let mut rng = Rng::new(2);
    let a = Padded::random(4, 3, 1, &mut rng);
    let b = Padded::random(3, 5, 0, &mut rng);
    let mut c = Padded::from_fn(4, 5, 2, |_, _| f64::NAN);
    // SAFETY: extents as declared.
    unsafe {
        blas::dgemm(
            b'n',
            b'n',
            4,
            5,
            3,
            1.0,
            &a.data,
            a.ld(),
            &b.data,
            b.ld(),
            0.0,
            &mut c.data,
            c.ld as i32,
        )
    };
    assert!(max_diff(&c, &matmul(&a, &b)) < TOL);
    c.assert_padding_intact("C");
}

#[test]
fn dgemm_rejects_bad_arguments_without_touching_c() {
    let a = vec![1.0; 16];
    let b = vec![1.0; 16];
    let c0 = vec![7.0; 16];
    // (transa, transb, m, n, k, lda, ldb, ldc, position of the bad argument)
    type Case = (u8, u8, i32, i32, i32, i32, i32, i32, i32);
    let cases: [Case; 6] = [
        (b'X', b'N', 2, 2, 2, 2, 2, 2, 1),
        (b'N', b'Q', 2, 2, 2, 2, 2, 2, 2),
        (b'N', b'N', -1, 2, 2, 2, 2, 2, 3),
        (b'N', b'N', 4, 2, 2, 3, 2, 4, 8),  // lda < m
        (b'T', b'N', 2, 2, 4, 4, 3, 2, 10), // ldb < k
        (b'N', b'N', 4, 2, 2, 4, 2, 3, 13), // ldc < m
    ];
    for (ta, tb, m, n, k, lda, ldb, ldc, pos) in cases {
        let mut c = c0.clone();
        // SAFETY: the arrays are large enough for every shape used here,
        // and the call is expected to be rejected before reading anyway.
        unsafe { blas::dgemm(ta, tb, m, n, k, 1.0, &a, lda, &b, ldb, 0.0, &mut c, ldc) };
        assert_eq!(last_blas_error(), Some(("DGEMM", pos)));
        assert_eq!(c, c0);
    }
}

/// The reference for one triangle of `alpha*(X*Yᵀ [+ Y*Xᵀ]) + beta*C`.
fn check_triangle(c: &Padded, c0: &Padded, full: &Padded, upper: bool, what: &str) {
    let n = c.rows;
    for j in 0..n {
        for i in 0..n {
            let in_tri = if upper { i <= j } else { i >= j };
            if in_tri {
                let d = (c.get(i, j) - full.get(i, j)).abs();
                assert!(d < 1e-11, "{what}: ({i},{j}) off by {d}");
            } else {
                assert_eq!(
                    c.get(i, j).to_bits(),
                    c0.get(i, j).to_bits(),
                    "{what}: other triangle touched at ({i},{j})"
                );
            }
        }
    }
    c.assert_padding_intact(what);
}

#[test]
fn dsyrk_matches_reference_on_each_triangle() {
    let mut rng = Rng::new(3);
    for &(n, k) in &[(1, 1), (4, 7), (9, 3), (30, 12), (6, 0)] {
        for uplo in [b'U', b'L'] {
            for trans in [b'N', b'T'] {
                for (alpha, beta) in [(1.0, 0.0), (0.8, -1.5), (1.0, 1.0), (0.0, 3.0)] {
                    for pad in [0, 2] {
                        let a = if trans == b'N' {
                            Padded::random(n, k, pad, &mut rng)
                        } else {
                            Padded::random(k, n, pad, &mut rng)
                        };
                        let c0 = Padded::random(n, n, pad + 1, &mut rng);
                        let mut c = c0.clone();
                        // SAFETY: extents as declared.
                        unsafe {
                            blas::dsyrk(
                                uplo,
                                trans,
                                n as i32,
                                k as i32,
                                alpha,
                                &a.data,
                                a.ld(),
                                beta,
                                &mut c.data,
                                c.ld as i32,
                            )
                        };
                        assert_eq!(last_blas_error(), None);
                        let x = op(&a, trans);
                        let p = matmul(&x, &x.transpose());
                        let full = Padded::from_fn(n, n, 0, |i, j| {
                            alpha * p.get(i, j) + beta * c0.get(i, j)
                        });
                        check_triangle(
                            &c,
                            &c0,
                            &full,
                            uplo == b'U',
                            &format!("dsyrk {uplo} {trans} {n} {k}"),
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn dsyr2k_matches_reference_on_each_triangle() {
    let mut rng = Rng::new(4);
    for &(n, k) in &[(1, 1), (5, 3), (8, 11), (25, 25), (3, 0)] {
        for uplo in [b'U', b'L'] {
            for trans in [b'N', b'T'] {
                for (alpha, beta) in [(0.5, 0.0), (1.2, 0.7), (1.0, 1.0)] {
                    for pad in [0, 4] {
                        let (r, cc) = if trans == b'N' { (n, k) } else { (k, n) };
                        let a = Padded::random(r, cc, pad, &mut rng);
                        let b = Padded::random(r, cc, pad + 1, &mut rng);
                        let c0 = Padded::random(n, n, pad + 2, &mut rng);
                        let mut c = c0.clone();
                        // SAFETY: extents as declared.
                        unsafe {
                            blas::dsyr2k(
                                uplo,
                                trans,
                                n as i32,
                                k as i32,
                                alpha,
                                &a.data,
                                a.ld(),
                                &b.data,
                                b.ld(),
                                beta,
                                &mut c.data,
                                c.ld as i32,
                            )
                        };
                        assert_eq!(last_blas_error(), None);
                        let (x, y) = (op(&a, trans), op(&b, trans));
                        let p = matmul(&x, &y.transpose());
                        let full = Padded::from_fn(n, n, 0, |i, j| {
                            alpha * (p.get(i, j) + p.get(j, i)) + beta * c0.get(i, j)
                        });
                        check_triangle(
                            &c,
                            &c0,
                            &full,
                            uplo == b'U',
                            &format!("dsyr2k {uplo} {trans} {n} {k}"),
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn clarabel_syr2k_example() {
    // The fixed example from Clarabel's own syr2k unit test: C = I,
    // C := 2(ABᵀ + BAᵀ) + C on the upper triangle.
    let a = [1., -4., 2., -5., 3., 6.];
    let b = [4., 2., -3., 5., -2., -2.];
    let mut c = [1., 0., 0., 0., 1., 0., 0., 0., 1.];
    // SAFETY: 3x2 and 3x3 arrays with ld = 3.
    unsafe { blas::dsyr2k(b'U', b'N', 3, 2, 2.0, &a, 3, &b, 3, 1.0, &mut c, 3) };
    assert_eq!(c, [-83., 0., 0., 22., -55., 0., 90., -4., -71.]);
}

#[test]
fn dsyrk_and_dsyr2k_reject_bad_arguments() {
    let a = vec![1.0; 16];
    let c0 = vec![5.0; 16];
    let mut c = c0.clone();
    // SAFETY: rejected before any array access; arrays are large anyway.
    unsafe { blas::dsyrk(b'Z', b'N', 2, 2, 1.0, &a, 2, 0.0, &mut c, 2) };
    assert_eq!(last_blas_error(), Some(("DSYRK", 1)));
    // SAFETY: as above.
    unsafe { blas::dsyrk(b'U', b'T', 2, 3, 1.0, &a, 2, 0.0, &mut c, 2) };
    assert_eq!(last_blas_error(), Some(("DSYRK", 7)));
    // SAFETY: as above.
    unsafe { blas::dsyr2k(b'L', b'N', 3, 2, 1.0, &a, 3, &a, 3, 0.0, &mut c, 2) };
    assert_eq!(last_blas_error(), Some(("DSYR2K", 12)));
    // SAFETY: as above.
    unsafe { blas::dsyr2k(b'L', b'N', -3, 2, 1.0, &a, 3, &a, 3, 0.0, &mut c, 3) };
    assert_eq!(last_blas_error(), Some(("DSYR2K", 3)));
    assert_eq!(c, c0);
}
