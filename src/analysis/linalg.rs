//! Small dense helpers shared by the analysis routines (complex solves, singular values).

use nalgebra::{Complex, ComplexField, DMatrix};

use super::error::{AnalysisError, Result};

pub(crate) type CMatrix = DMatrix<Complex<f64>>;

/// Iteration cap used for nalgebra's SVD (per matrix, generous).
fn svd_cap(r: usize, c: usize) -> usize {
    200 * (r.max(c) + 1)
}

pub(crate) fn to_complex(m: &DMatrix<f64>) -> CMatrix {
    m.map(|x| Complex::new(x, 0.0))
}

/// Singular values of a complex matrix, sorted descending.
pub(crate) fn singular_values_c(m: &CMatrix) -> Result<Vec<f64>> {
    sorted_singular_values(m, "complex SVD")
}

/// Singular values of a real matrix, sorted descending.
pub(crate) fn singular_values_r(m: &DMatrix<f64>) -> Result<Vec<f64>> {
    sorted_singular_values(m, "real SVD")
}

/// Singular values of `m`, sorted descending; `algorithm` names the SVD in a
/// convergence failure.
fn sorted_singular_values<T: ComplexField<RealField = f64>>(
    m: &DMatrix<T>,
    algorithm: &str,
) -> Result<Vec<f64>> {
    if m.is_empty() {
        return Ok(Vec::new());
    }
    if m.iter().any(|z| !z.is_finite()) {
        return Err(AnalysisError::NonFinite {
            what: "matrix passed to the SVD".into(),
        });
    }
    let (r, c) = m.shape();
    let svd = m
        .clone()
        .try_svd(false, false, f64::EPSILON, svd_cap(r, c))
        .ok_or_else(|| AnalysisError::NoConvergence {
            algorithm: algorithm.into(),
            iterations: svd_cap(r, c),
            detail: String::new(),
        })?;
    let mut s: Vec<f64> = svd.singular_values.iter().copied().collect();
    s.sort_by(|a, b| b.total_cmp(a));
    Ok(s)
}

/// Largest singular value of a real matrix (0 for an empty one).
pub(crate) fn sigma_max_r(m: &DMatrix<f64>) -> Result<f64> {
    Ok(singular_values_r(m)?.first().copied().unwrap_or(0.0))
}

/// Solves `m x = rhs` by LU with partial pivoting; error if singular or any entry of the
/// solution is not `finite`.
fn solve_lu<T: ComplexField>(
    m: &DMatrix<T>,
    rhs: &DMatrix<T>,
    context: &str,
    finite: impl Fn(&T) -> bool,
) -> Result<DMatrix<T>> {
    let singular = || AnalysisError::Singular {
        context: context.into(),
    };
    let sol = m.clone().lu().solve(rhs).ok_or_else(singular)?;
    if !sol.iter().all(finite) {
        return Err(singular());
    }
    Ok(sol)
}

/// Solves `m x = rhs` (real) by LU with partial pivoting; error if singular or non-finite.
pub(crate) fn solve_r(m: &DMatrix<f64>, rhs: &DMatrix<f64>, context: &str) -> Result<DMatrix<f64>> {
    solve_lu(m, rhs, context, |x| x.is_finite())
}

/// Solves `m x = rhs` (complex) by LU with partial pivoting; error if singular or non-finite.
pub(crate) fn solve_c(m: &CMatrix, rhs: &CMatrix, context: &str) -> Result<CMatrix> {
    solve_lu(m, rhs, context, |z| z.re.is_finite() && z.im.is_finite())
}

/// 1-norm (max absolute column sum).
pub(crate) fn norm1(m: &DMatrix<f64>) -> f64 {
    (0..m.ncols())
        .map(|j| m.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}
