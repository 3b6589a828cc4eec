//! Dense linear algebra shared by every numeric stage: a small, accurate SVD (one-sided
//! Jacobi) for the rank-revealing solves, the pseudoinverse and the spectral norm built on
//! it. It imports nothing of the crate: dynamics, analysis and linearize all stand on it.
//!
//! Why not `nalgebra::SVD`: on rank-deficient input (exactly the redundant-constraint
//! case) nalgebra 0.35's SVD occasionally returns factors that do not reproduce the
//! matrix (seen here: ‖UΣVᵀ − B‖ = 5e-3 for a 5 × 4 B with a duplicated column;
//! reported upstream as dimforge/nalgebra#1172). One-sided Jacobi orthogonalizes the
//! columns by plane rotations; it is slower for large matrices but converges reliably
//! and computes small singular values to high relative accuracy.

use nalgebra::{DMatrix, DVector};

/// Maximum number of Jacobi sweeps (convergence is quadratic; a few sweeps suffice).
const MAX_SWEEPS: usize = 80;

/// A thin SVD `A = U Σ Vᵀ` of an r × c matrix: `u` is r × c (columns for zero singular
/// values are zero), `sigma` has c entries (not sorted), `v` is c × c orthogonal.
#[derive(Debug, Clone, PartialEq)]
pub struct JacobiSvd {
    /// Left singular vectors as columns (r × c); zero columns where σ = 0.
    pub u: DMatrix<f64>,
    /// Singular values, one per column of the input, in no particular order.
    pub sigma: DVector<f64>,
    /// Right singular vectors as columns (c × c, orthogonal).
    pub v: DMatrix<f64>,
}

/// One-sided Jacobi SVD of `a`. Returns `None` when the input is not finite or the
/// sweeps do not converge (not observed for finite input).
pub fn jacobi_svd(a: &DMatrix<f64>) -> Option<JacobiSvd> {
    let (w, v) = jacobi_sweeps(a, true)?;
    let v = v.unwrap_or_else(|| DMatrix::identity(a.ncols(), a.ncols()));
    let (r, c) = a.shape();
    let mut sigma = DVector::zeros(c);
    let mut u = DMatrix::zeros(r, c);
    for k in 0..c {
        let s = w.column(k).norm();
        sigma[k] = s;
        if s > 0.0 {
            u.set_column(k, &(w.column(k) / s));
        }
    }
    Some(JacobiSvd { u, sigma, v })
}

/// The singular values of `a` exactly as [`jacobi_svd`] computes them (the same
/// rotations, bit for bit), without the c × c matrix V: memory O(r·c), and a rank of a
/// wide matrix with few non-zero columns costs no c² work.
pub(crate) fn jacobi_singular_values(a: &DMatrix<f64>) -> Option<DVector<f64>> {
    let (w, _) = jacobi_sweeps(a, false)?;
    Some(DVector::from_fn(a.ncols(), |k, _| w.column(k).norm()))
}

/// The Jacobi rotations of `a`'s columns until they are orthogonal: the rotated columns
/// W = A V and, if `with_v`, V.
///
/// A column that is negligible at the start is never rotated (every rotation needs both
/// columns above the threshold, and a column that is never rotated does not change), so
/// the sweeps visit only the pairs of initially non-negligible columns: the same
/// rotations in the same order as over all pairs.
fn jacobi_sweeps(a: &DMatrix<f64>, with_v: bool) -> Option<(DMatrix<f64>, Option<DMatrix<f64>>)> {
    if a.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let (r, c) = a.shape();
    let mut w = a.clone();
    let mut v = with_v.then(|| DMatrix::<f64>::identity(c, c));
    let tol = f64::EPSILON * (r.max(1) as f64);
    // Columns shorter than this are numerically zero: rotating them only stirs round-off.
    let negligible = (f64::EPSILON * a.norm()).powi(2);
    let live: Vec<usize> = (0..c)
        .filter(|&k| w.column(k).norm_squared() > negligible)
        .collect();
    let mut converged = false;
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for (i, &p) in live.iter().enumerate() {
            for &q in &live[i + 1..] {
                let Some((cs, sn)) = jacobi_rotation(&w, p, q, negligible, tol) else {
                    continue;
                };
                rotated = true;
                rotate(&mut w, p, q, cs, sn);
                if let Some(v) = v.as_mut() {
                    rotate(v, p, q, cs, sn);
                }
            }
        }
        if !rotated {
            converged = true;
            break;
        }
    }
    if !converged {
        return None;
    }
    Some((w, v))
}

/// The rotation (cos, sin) that makes columns p and q of `w` orthogonal, or `None` when
/// either is negligible (squared norm ≤ `negligible`) or they are orthogonal to `tol`.
fn jacobi_rotation(
    w: &DMatrix<f64>,
    p: usize,
    q: usize,
    negligible: f64,
    tol: f64,
) -> Option<(f64, f64)> {
    let alpha = w.column(p).norm_squared();
    let beta = w.column(q).norm_squared();
    let gamma = w.column(p).dot(&w.column(q));
    if alpha <= negligible || beta <= negligible || gamma.abs() <= tol * (alpha * beta).sqrt() {
        return None;
    }
    let zeta = (beta - alpha) / (2.0 * gamma);
    let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
    let cs = 1.0 / (1.0 + t * t).sqrt();
    Some((cs, cs * t))
}

/// Columns (p, q) ← (c·p − s·q, s·p + c·q).
fn rotate(m: &mut DMatrix<f64>, p: usize, q: usize, c: f64, s: f64) {
    for i in 0..m.nrows() {
        let (x, y) = (m[(i, p)], m[(i, q)]);
        m[(i, p)] = c * x - s * y;
        m[(i, q)] = s * x + c * y;
    }
}

/// Moore–Penrose pseudoinverse with the rank tolerance max(m, n)·eps·σ_max, by the
/// one-sided Jacobi SVD above (nalgebra's SVD can return factors that do
/// not reproduce rank-deficient input, and B, A_ρ, J are often rank deficient here).
/// Non-finite input gives a NaN matrix.
pub fn pinv(a: &DMatrix<f64>) -> DMatrix<f64> {
    let (m, n) = a.shape();
    pinv_relative(a, (m.max(n) as f64) * f64::EPSILON)
}

/// [`pinv`] with singular values ≤ `rel`·σ_max taken as zero: for a matrix known only to
/// a relative error `rel` (finite differences), so a direction it maps to that noise is
/// not inverted into a huge one.
pub(crate) fn pinv_relative(a: &DMatrix<f64>, rel: f64) -> DMatrix<f64> {
    pinv_with(a, |smax| rel * smax)
}

/// [`pinv`] with singular values ≤ `tol` (absolute, in `a`'s units) taken as zero: for a
/// cut the caller knows in physical units (a Gauss–Newton step on h(q), say).
pub(crate) fn pinv_absolute(a: &DMatrix<f64>, tol: f64) -> DMatrix<f64> {
    pinv_with(a, |_| tol)
}

/// The pseudoinverse keeping the singular values above `tol(σ_max)`.
fn pinv_with(a: &DMatrix<f64>, tol: impl Fn(f64) -> f64) -> DMatrix<f64> {
    let (m, n) = a.shape();
    if m == 0 || n == 0 {
        return DMatrix::zeros(n, m);
    }
    let Some(svd) = jacobi_svd(a) else {
        return DMatrix::from_element(n, m, f64::NAN);
    };
    let tol = tol(svd.sigma.max());
    let mut out = DMatrix::zeros(n, m);
    for k in 0..n {
        let s = svd.sigma[k];
        if s > tol {
            out += svd.v.column(k) * svd.u.column(k).transpose() / s;
        }
    }
    out
}

/// Largest singular value (0 for an empty matrix, NaN for non-finite input).
pub fn spectral_norm(a: &DMatrix<f64>) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    jacobi_svd(a).map_or(f64::NAN, |s| s.sigma.max())
}

/// Row-major `Vec<Vec<f64>>` of a matrix (the JSON form of every matrix).
pub fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reconstructs_a_rank_deficient_matrix() {
        // A duplicated column (rank 3): the redundant-constraint case.
        let b = DMatrix::from_row_slice(
            5,
            4,
            &[
                0.20, -0.31, 0.66, 0.20, //
                -0.19, -0.04, 0.55, -0.19, //
                0.65, -0.40, -0.40, 0.65, //
                -0.03, -0.58, -0.71, -0.03, //
                -0.70, 0.58, -0.31, -0.70,
            ],
        );
        let s = jacobi_svd(&b).unwrap();
        let back = &s.u * DMatrix::from_diagonal(&s.sigma) * s.v.transpose();
        assert!((back - &b).norm() < 1e-14);
        assert!((s.v.transpose() * &s.v - DMatrix::identity(4, 4)).norm() < 1e-14);
        let mut sv: Vec<f64> = s.sigma.iter().copied().collect();
        sv.sort_by(f64::total_cmp);
        assert!(sv[0] < 1e-15 && sv[1] > 0.1);
    }

    /// The values-only sweeps are bit-identical to the SVD's, also with zero columns
    /// (skipped from the start) and a column that becomes zero on the way.
    #[test]
    fn singular_values_alone_are_the_svds() {
        let cases = [
            DMatrix::from_row_slice(2, 4, &[0.0, 1.0, 0.0, 2.0, 0.0, 2.0, 0.0, 4.0]),
            DMatrix::from_row_slice(3, 3, &[0.3, -1.0, 0.2, 0.0, 0.5, 0.7, 0.0, 0.0, 0.0]),
            DMatrix::from_fn(4, 7, |i, j| ((i * 7 + j) as f64 * 0.37).sin()),
            DMatrix::zeros(0, 3),
        ];
        for a in &cases {
            let full = jacobi_svd(a).unwrap().sigma;
            let alone = jacobi_singular_values(a).unwrap();
            let bits = |v: &DVector<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&full), bits(&alone), "{a}");
            assert_eq!(bits(&all_pairs_sigma(a)), bits(&full), "{a}");
        }
    }

    /// The sweeps over every column pair (before the negligible columns were left out).
    fn all_pairs_sigma(a: &DMatrix<f64>) -> DVector<f64> {
        let (r, c) = a.shape();
        let mut w = a.clone();
        let tol = f64::EPSILON * (r.max(1) as f64);
        let negligible = (f64::EPSILON * a.norm()).powi(2);
        for _ in 0..MAX_SWEEPS {
            let mut rotated = false;
            for p in 0..c {
                for q in p + 1..c {
                    let Some((cs, sn)) = jacobi_rotation(&w, p, q, negligible, tol) else {
                        continue;
                    };
                    rotated = true;
                    rotate(&mut w, p, q, cs, sn);
                }
            }
            if !rotated {
                break;
            }
        }
        DVector::from_fn(c, |k, _| w.column(k).norm())
    }

    #[test]
    fn wide_and_empty_inputs() {
        let a = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let s = jacobi_svd(&a).unwrap();
        let back = &s.u * DMatrix::from_diagonal(&s.sigma) * s.v.transpose();
        assert!((back - &a).norm() < 1e-13);
        assert!(jacobi_svd(&DMatrix::zeros(0, 0)).is_some());
        assert!(jacobi_svd(&DMatrix::from_element(1, 1, f64::NAN)).is_none());
    }

    /// The absolute cut: a wide, rank-deficient J (a duplicated row) gets its Moore–Penrose
    /// inverse; a singular value below the cut is dropped however large the others are.
    #[test]
    fn absolute_pseudoinverse() {
        let j = DMatrix::from_row_slice(
            3,
            4,
            &[
                1.0, 0.5, -0.2, 0.0, 0.3, -1.0, 0.4, 2.0, 1.0, 0.5, -0.2, 0.0,
            ],
        );
        let p = pinv_absolute(&j, 1e-12);
        assert_eq!(p.shape(), (4, 3));
        assert!((&j * &p * &j - &j).norm() < 1e-14);
        assert!((&p * &j * &p - &p).norm() < 1e-14);
        assert!((&j * &p).transpose().relative_eq(&(&j * &p), 1e-14, 1e-14));
        assert!((&p * &j).transpose().relative_eq(&(&p * &j), 1e-14, 1e-14));
        let d = DMatrix::from_diagonal(&DVector::from_row_slice(&[1.0, 1e-13]));
        assert_eq!(pinv_absolute(&d, 1e-12)[(1, 1)], 0.0);
        assert_eq!(pinv(&d)[(1, 1)], 1e13);
        assert!(pinv_absolute(&DMatrix::from_element(1, 1, f64::NAN), 1e-12)[(0, 0)].is_nan());
        assert_eq!(pinv_absolute(&DMatrix::zeros(0, 2), 1e-12).shape(), (2, 0));
    }
}
