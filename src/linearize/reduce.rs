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

/// Finds the invisible equilibrium family and the reduced model; `None` when there is
/// nothing to remove.
pub fn reduce(m: &LinearModel) -> Option<(LinearModel, Reduction)> {
    let (nr, nrho, n) = (m.n_r(), m.n_rho(), m.n());
    if nrho == 0 {
        return None;
    }
    let a_c = m.a_c();
    let mut stacked = DMatrix::zeros(n + m.n_y(), n);
    stacked.view_mut((0, 0), (n, n)).copy_from(&a_c);
    stacked.view_mut((n, 0), (m.n_y(), n)).copy_from(&m.ce);
    let x = null_space(&stacked, REDUCTION_TOLERANCE);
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
