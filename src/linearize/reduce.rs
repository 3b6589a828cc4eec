//! Removal of the equilibrium families the sensors cannot see (issue 6, docs/method.md §7).
//!
//! Let X (n × k) span {v : A_c v = 0, C E v = 0}: directions of the decomposed state
//! (r, ρ) that are equilibria of the open loop and invisible to every sensor (e.g. the
//! whole robot moved together with its contacts). For any constant a, the shifted state
//! x̃ − X a obeys the same equations with the same y (because A_c X = 0 and C E X = 0),
//! so the controller cannot and need not distinguish them. We remove the ρ-components
//! along X: with T an orthonormal basis of span(X_ρ)^⊥ in ℝ^{n_ρ}, every ρ can be shifted
//! into span(T) by some X a, and the reduced model keeps all of r and ρ' = Tᵀρ:
//! R' = R T, A_ρ' = A_ρ T, C E' = [C N, C R T], C₂' = [C₂,r, C₂,ρ T]. The regulated r is
//! then r − X_r a: the state modulo the invisible family. Projecting (r, ρ) as a whole
//! onto X^⊥ instead would mix r and ρ and break Theorem 1's block structure.
//!
//! A purely static invisible and inert direction (A_ρ v = 0, C R v = 0: docs/method.md §7's
//! case) is the special case X_r = 0.

use nalgebra::{DMatrix, DVector};

use super::decompose::orthonormalize;
use crate::analysis::LinearModel;
use crate::linalg::jacobi_svd;

/// Relative tolerance deciding that a direction is invisible and inert: singular values
/// of [A_c; C E] below this times the largest count as zero. Finite differences leave
/// errors of about 1e-9 relative (central) to 1e-4 (paper's one-sided steps).
pub const REDUCTION_TOLERANCE: f64 = 1e-6;

/// What a reduction removed.
#[derive(Debug, Clone, PartialEq)]
pub struct Reduction {
    /// X: the invisible equilibrium family (n × k) in (r, ρ) coordinates.
    pub family: DMatrix<f64>,
    /// T (n_ρ × n_ρ'): the kept static directions.
    pub kept: DMatrix<f64>,
    /// ‖A_c X‖ / ‖A_c‖ and ‖C E X‖ / ‖C E‖ (how exactly invisible and inert).
    pub residuals: (f64, f64),
}

/// Null space of `a` (columns orthonormal) with singular values ≤ tol·σ_max.
fn null_space(a: &DMatrix<f64>, tol: f64) -> DMatrix<f64> {
    let n = a.ncols();
    let Some(svd) = jacobi_svd(a) else {
        return DMatrix::zeros(n, 0);
    };
    let smax = svd.sigma.max();
    let cols: Vec<usize> = (0..n).filter(|&k| svd.sigma[k] <= tol * smax).collect();
    let mut out = DMatrix::zeros(n, cols.len());
    for (i, &k) in cols.iter().enumerate() {
        out.set_column(i, &svd.v.column(k));
    }
    out
}

/// ‖a x‖₂ / ‖a‖₂ over the columns of `x` (0 for a zero `a`).
fn relative_spectral(a: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let na = crate::linalg::spectral_norm(a);
    if na == 0.0 || x.ncols() == 0 {
        0.0
    } else {
        crate::linalg::spectral_norm(&(a * x)) / na
    }
}

/// X: the directions with ‖A_c X‖ ≤ tol·‖A_c‖ and ‖C E X‖ ≤ tol·‖C E‖ (spectral norms).
/// The null space of [A_c; C E] as it stands is tried first (the shipped robots' family,
/// unchanged); when the two blocks' scales differ so much that it lets through directions
/// one block sees (A_c at 1e10, C E at 1: bolt at a posture near a singular leg), the
/// null space of the blocks each scaled to norm 1 is used, which bounds each residual.
fn invisible_family(a_c: &DMatrix<f64>, ce: &DMatrix<f64>, tol: f64) -> DMatrix<f64> {
    let n = a_c.ncols();
    let stack = |a: &DMatrix<f64>, c: &DMatrix<f64>| {
        let mut s = DMatrix::zeros(a.nrows() + c.nrows(), n);
        s.view_mut((0, 0), (a.nrows(), n)).copy_from(a);
        s.view_mut((a.nrows(), 0), (c.nrows(), n)).copy_from(c);
        s
    };
    let x = null_space(&stack(a_c, ce), tol);
    let within =
        |x: &DMatrix<f64>| relative_spectral(a_c, x) <= tol && relative_spectral(ce, x) <= tol;
    if within(&x) {
        return x;
    }
    let unit = |a: &DMatrix<f64>| {
        let na = crate::linalg::spectral_norm(a);
        if na > 0.0 {
            a / na
        } else {
            a.clone()
        }
    };
    // σ_max of the scaled stack is between 1 and √2, so tol/√2 relative keeps each block's
    // residual ≤ tol.
    let x = null_space(&stack(&unit(a_c), &unit(ce)), tol / 2f64.sqrt());
    if within(&x) {
        x
    } else {
        DMatrix::zeros(n, 0)
    }
}

/// Finds the invisible equilibrium family and the reduced model; `None` when there is
/// nothing to remove.
pub fn reduce(m: &LinearModel) -> Option<(LinearModel, Reduction)> {
    let (nr, nrho) = (m.n_r(), m.n_rho());
    if nrho == 0 {
        return None;
    }
    let a_c = m.a_c();
    let x = invisible_family(&a_c, &m.ce, REDUCTION_TOLERANCE);
    if x.ncols() == 0 {
        return None;
    }
    let x_rho = x.rows(nr, nrho).into_owned();
    if x_rho.norm() < 1e-9 {
        return None; // a purely active family: a real sensor gap, not removable
    }
    // span(X_ρ) and its complement in ℝ^{n_ρ}
    let span = null_space(&x_rho.transpose(), 1e-9);
    let kept = orthonormalize(&span); // complement of span(X_ρ) = null(X_ρᵀ)
    if kept.ncols() == nrho {
        return None; // X has no static part: nothing to remove here
    }
    let rel = |a: &DMatrix<f64>, b: &DMatrix<f64>| {
        let nb = b.norm();
        if nb == 0.0 {
            0.0
        } else {
            (a).norm() / nb
        }
    };
    let residuals = (rel(&(&a_c * &x), &a_c), rel(&(&m.ce * &x), &m.ce));
    let nk = kept.ncols();
    let mut ce = DMatrix::zeros(m.n_y(), nr + nk);
    ce.view_mut((0, 0), (m.n_y(), nr))
        .copy_from(&m.ce.columns(0, nr));
    ce.view_mut((0, nr), (m.n_y(), nk))
        .copy_from(&(m.ce.columns(nr, nrho) * &kept));
    let mut c2 = DMatrix::zeros(m.n_z(), nr + nk);
    c2.view_mut((0, 0), (m.n_z(), nr))
        .copy_from(&m.c2.columns(0, nr));
    c2.view_mut((0, nr), (m.n_z(), nk))
        .copy_from(&(m.c2.columns(nr, nrho) * &kept));
    let reduced = LinearModel {
        a_r: m.a_r.clone(),
        a_rho: &m.a_rho * &kept,
        b: m.b.clone(),
        d1: m.d1.clone(),
        ce,
        d2: m.d2.clone(),
        c1: m.c1.clone(),
        c2,
        d3: m.d3.clone(),
        d12: m.d12.clone(),
        k_rho_null: m.k_rho_null.as_ref().map(|z| z * &kept),
    };
    Some((
        reduced,
        Reduction {
            family: x,
            kept,
            residuals,
        },
    ))
}

/// Expresses a direction of (r, ρ) physically: δx = E v.
pub fn physical(e: &DMatrix<f64>, v: &DVector<f64>) -> DVector<f64> {
    e * v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A_c at 1e10 (a stiff active pair) beside C E at 1: ρ₁ is measured, ρ₂ is not. Only
    /// ρ₂ is an invisible equilibrium; stacking the two blocks unscaled (σ_max ≈ 1e10)
    /// would also remove ρ₁ (its C E column, 1, is below 1e-6·1e10).
    #[test]
    fn a_measured_static_direction_is_kept_whatever_the_scale_of_a_c() {
        let m = LinearModel {
            a_r: DMatrix::from_row_slice(2, 2, &[0.0, 1e10, 1e10, 0.0]),
            a_rho: DMatrix::zeros(2, 2),
            b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            d1: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            ce: DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]),
            d2: DMatrix::from_element(2, 1, 0.01),
            c1: DMatrix::from_element(1, 2, 1.0),
            c2: DMatrix::from_element(1, 4, 1.0),
            d3: DMatrix::zeros(1, 1),
            d12: DMatrix::zeros(1, 1),
            k_rho_null: None,
        };
        let (reduced, red) = reduce(&m).expect("ρ₂ is removed");
        assert_eq!(reduced.n_rho(), 1);
        assert_eq!(red.family.ncols(), 1);
        // the removed direction is ρ₂ alone
        assert!(
            (red.family[(3, 0)].abs() - 1.0).abs() < 1e-12,
            "{}",
            red.family
        );
        assert!(red.residuals.0 <= REDUCTION_TOLERANCE && red.residuals.1 <= REDUCTION_TOLERANCE);
    }
}
