//! The orthogonal decomposition x − x₀ = N r + R ρ (docs/method.md §2) with a documented,
//! deterministic basis.
//!
//! G = [J 0; J_v J] with J_v = ∂(J v)/∂q at (q₀, v₀) (= J̇ for holonomic constraints),
//! so admissible variations satisfy G Δx = 0.
//!
//! **Default basis.** Let J = U Σ Vᵀ, with right singular vectors ordered by decreasing
//! singular value and each vector's sign fixed so that its largest-magnitude entry is
//! positive (the first such entry on ties). The rank of J counts σ > tol with
//! tol = max(nc, nv)·ε_mach·σ_max unless the spec gives one; redundant constraints simply
//! lower the rank.
//! - N_J: the null space of J, taken canonically from the projector P = I − J⁺J by
//!   pivoted Gram–Schmidt (pick the column of P with the largest remaining norm, lowest
//!   index on ties; normalize so the pivot entry is positive). It depends only on the
//!   subspace, not on the SVD's arbitrary rotation of repeated singular values.
//! - N (active states): the columns (a_k; −J⁺J_v a_k) for a_k in N_J, then (0; a_k),
//!   orthonormalized in that order. At v₀ = 0 this is blkdiag(N_J, N_J): r lists the
//!   position coordinates along the manifold, then their velocities.
//! - R (static states), `position` model: (u_k; 0) for the row-space vectors u_k of J:
//!   offsets of h(q) = 0 only. `full` model (the paper's): (u_k; 0), (0; u_k) per k when
//!   J_v = 0, otherwise an orthonormal basis of N's complement by pivoted Gram–Schmidt.

use nalgebra::{DMatrix, DVector};

/// Which perturbations of the constraints are static states: the spec's option itself
/// (`position`: offsets of h(q) = 0 only, n_ρ = rank J; `full`: the paper's position and
/// velocity offsets, n_ρ = rank G).
pub use crate::spec::StaticStates as StaticModel;

/// N, R and what was found on the way.
#[derive(Debug, Clone, PartialEq)]
pub struct Decomposition {
    /// G (2nc × 2nv).
    pub g: DMatrix<f64>,
    /// N: orthonormal basis of null(G) (2nv × n_r).
    pub null_basis: DMatrix<f64>,
    /// R: orthonormal static directions (2nv × n_ρ), orthogonal to N.
    pub static_basis: DMatrix<f64>,
    /// Rank of J (independent constraints).
    pub rank_j: usize,
    /// Rank of G.
    pub rank_g: usize,
    /// Singular values of J, decreasing.
    pub singular_values: Vec<f64>,
    /// Rank tolerance used.
    pub tolerance: f64,
}

/// Fixes the sign of a vector so its largest-magnitude entry is positive.
fn fix_sign(v: &mut DVector<f64>) {
    let mut best = 0;
    for i in 0..v.len() {
        if v[i].abs() > v[best].abs() * (1.0 + 1e-12) {
            best = i;
        }
    }
    if !v.is_empty() && v[best] < 0.0 {
        v.neg_mut();
    }
}

/// Right singular vectors and values of `a` (rows × cols), full set of `cols` vectors,
/// decreasing singular values (zeros appended beyond the rank).
fn right_singular(a: &DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    let n = a.ncols();
    if n == 0 {
        return (Vec::new(), DMatrix::zeros(0, 0));
    }
    // One-sided Jacobi: reliable on rank-deficient input (see crate::linalg) and
    // returns all n right singular vectors.
    let Some(svd) = crate::linalg::jacobi_svd(a) else {
        return (vec![f64::NAN; n], DMatrix::identity(n, n));
    };
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| svd.sigma[j].total_cmp(&svd.sigma[i]).then(i.cmp(&j)));
    let sv: Vec<f64> = order.iter().map(|&i| svd.sigma[i]).collect();
    let mut v = DMatrix::zeros(n, n);
    for (k, &i) in order.iter().enumerate() {
        let mut col = svd.v.column(i).into_owned();
        fix_sign(&mut col);
        v.set_column(k, &col);
    }
    (sv, v)
}

/// Orthonormal basis of the column space of the projector-like matrix `p` by pivoted
/// Gram–Schmidt, taking `k` columns, pivot entries positive.
pub(crate) fn pivoted_basis(p: &DMatrix<f64>, k: usize) -> DMatrix<f64> {
    let n = p.nrows();
    let mut work = p.clone();
    let mut out = DMatrix::zeros(n, k);
    for col in 0..k {
        let mut best = 0;
        let mut best_norm = -1.0;
        for j in 0..work.ncols() {
            let nj = work.column(j).norm();
            if nj > best_norm * (1.0 + 1e-10) {
                best = j;
                best_norm = nj;
            }
        }
        if best_norm <= 0.0 {
            break;
        }
        let mut q = work.column(best) / best_norm;
        if q[best] < 0.0 {
            q.neg_mut();
        }
        for j in 0..work.ncols() {
            let d = q.dot(&work.column(j));
            let update = &q * d;
            let mut c = work.column_mut(j);
            c -= update;
        }
        out.set_column(col, &q);
    }
    out
}

/// Orthonormalizes columns in order (modified Gram–Schmidt, twice for stability).
pub(crate) fn orthonormalize(a: &DMatrix<f64>) -> DMatrix<f64> {
    let mut q = a.clone();
    for j in 0..q.ncols() {
        for _ in 0..2 {
            for i in 0..j {
                let d = q.column(i).dot(&q.column(j));
                let qi = q.column(i).into_owned();
                let mut c = q.column_mut(j);
                c.axpy(-d, &qi, 1.0);
            }
        }
        let nrm = q.column(j).norm();
        if nrm > 0.0 {
            let mut c = q.column_mut(j);
            c /= nrm;
        }
    }
    q
}

/// The rank of J as [`decompose`] counts it (its `rank_j`: the same singular values, the
/// same tolerance), without building G, N or R: O(nc·nv) memory, and no nv² work for
/// the columns of J that are zero (`hinfgen check` on a long chain).
pub fn constraint_rank(j: &DMatrix<f64>, tolerance: Option<f64>) -> usize {
    let (nc, nv) = j.shape();
    if nv == 0 {
        return 0;
    }
    // NaN singular values (a non-finite J) count as rank 0, as in `decompose`.
    let Some(sv) = crate::linalg::jacobi_singular_values(j) else {
        return 0;
    };
    let smax = sv.iter().copied().max_by(f64::total_cmp).unwrap_or(0.0);
    let tol = tolerance.unwrap_or((nc.max(nv) as f64) * f64::EPSILON * smax);
    sv.iter().filter(|&&s| s > tol).count()
}

/// Builds G, N and R at the operating point. `j` is J (nc × nv), `j_v` is ∂(J v)/∂q.
pub fn decompose(
    j: &DMatrix<f64>,
    j_v: &DMatrix<f64>,
    model: StaticModel,
    tolerance: Option<f64>,
) -> Decomposition {
    let (nc, nv) = j.shape();
    let mut g = DMatrix::zeros(2 * nc, 2 * nv);
    g.view_mut((0, 0), (nc, nv)).copy_from(j);
    g.view_mut((nc, 0), (nc, nv)).copy_from(j_v);
    g.view_mut((nc, nv), (nc, nv)).copy_from(j);

    let (sv, v) = right_singular(j);
    let smax = sv.first().copied().unwrap_or(0.0);
    let tol = tolerance.unwrap_or((nc.max(nv) as f64) * f64::EPSILON * smax);
    let rank = sv.iter().filter(|&&s| s > tol).count();
    let row_space = v.columns(0, rank).into_owned();
    let projector = DMatrix::identity(nv, nv) - &row_space * row_space.transpose();
    let n_j = pivoted_basis(&projector, nv - rank);

    // J⁺ J_v on the null directions: J b = −J_v a has the minimum-norm solution
    // b = −V_r Σ_r⁻¹ U_rᵀ J_v a, written here with the row-space basis and J.
    let jv_a = j_v * &n_j;
    let correction = if rank > 0 && jv_a.norm() > 0.0 {
        let jr = j * &row_space; // nc × rank, full column rank
        -(&row_space * (crate::linalg::pinv(&jr) * jv_a))
    } else {
        DMatrix::zeros(nv, nv - rank)
    };
    let k = nv - rank;
    let mut raw = DMatrix::zeros(2 * nv, 2 * k);
    raw.view_mut((0, 0), (nv, k)).copy_from(&n_j);
    raw.view_mut((nv, 0), (nv, k)).copy_from(&correction);
    raw.view_mut((nv, k), (nv, k)).copy_from(&n_j);
    let null_basis = orthonormalize(&raw);

    let jv_zero = j_v.norm() <= tol;
    let static_basis = match model {
        // (u_k; 0) ⟂ N always: N's position parts lie in null(J).
        StaticModel::Position => {
            let mut r = DMatrix::zeros(2 * nv, rank);
            r.view_mut((0, 0), (nv, rank)).copy_from(&row_space);
            r
        }
        StaticModel::Full if jv_zero => {
            let mut r = DMatrix::zeros(2 * nv, 2 * rank);
            for c in 0..rank {
                r.view_mut((0, 2 * c), (nv, 1))
                    .copy_from(&row_space.column(c));
                r.view_mut((nv, 2 * c + 1), (nv, 1))
                    .copy_from(&row_space.column(c));
            }
            r
        }
        StaticModel::Full => {
            let proj = DMatrix::identity(2 * nv, 2 * nv) - &null_basis * null_basis.transpose();
            pivoted_basis(&proj, 2 * rank)
        }
    };
    // rank G measured on its own SVD (the basis above assumes J_v null(J) ⊆ range(J), so
    // that rank G = 2 rank J; a measured value shows when that does not hold).
    let rank_g = crate::linalg::jacobi_svd(&g).map_or(2 * rank, |svd| {
        let gmax = svd.sigma.iter().fold(0.0f64, |m, s| m.max(*s));
        let tol_g = tolerance.unwrap_or((2 * nc.max(nv)) as f64 * f64::EPSILON * gmax);
        svd.sigma.iter().filter(|&&s| s > tol_g).count()
    });
    Decomposition {
        g,
        null_basis,
        static_basis,
        rank_j: rank,
        rank_g,
        singular_values: sv,
        tolerance: tol,
    }
}

/// The orthonormal matrix closest to `a` (its polar factor U Vᵀ, for a = U Σ Vᵀ): unlike
/// Gram–Schmidt it treats every column alike, so a basis printed to few digits is
/// restored without favouring its first column.
pub(crate) fn nearest_orthonormal(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let svd = crate::linalg::jacobi_svd(a)?;
    if svd.sigma.iter().any(|&s| s <= 1e-12) {
        return None;
    }
    Some(&svd.u * svd.v.transpose())
}

/// Checks a user-supplied basis (N, or R with `inside = false`): the right shape,
/// nearly orthonormal, and nearly inside null(G) (N) or orthogonal to `other` (R ⟂ N).
/// Returns it projected exactly onto that subspace and made orthonormal (nearest
/// orthonormal matrix), or a message saying what is wrong.
pub(crate) fn check_user_basis(
    projector: &DMatrix<f64>,
    basis: &DMatrix<f64>,
    expected_cols: usize,
    tol: f64,
) -> Result<DMatrix<f64>, String> {
    let rows = projector.nrows();
    if basis.nrows() != rows || basis.ncols() != expected_cols {
        return Err(format!(
            "it is {}×{}, expected {}×{} (2·n_v rows, one column per direction)",
            basis.nrows(),
            basis.ncols(),
            rows,
            expected_cols
        ));
    }
    let outside = (basis - projector * basis).abs().max();
    if outside > tol {
        return Err(format!(
            "it leaves its subspace: max |(I − P) basis| = {outside:.3e} > {tol:.1e}"
        ));
    }
    let gram = basis.transpose() * basis - DMatrix::identity(expected_cols, expected_cols);
    let orth = gram.abs().max();
    if orth > tol {
        return Err(format!(
            "it is not orthonormal: max |BᵀB − I| = {orth:.3e} > {tol:.1e}"
        ));
    }
    nearest_orthonormal(&(projector * basis)).ok_or_else(|| "its columns are dependent".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_is_orthonormal_and_spans_null_space() {
        let j = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 0.5, -0.3, 0.7, 1.1]);
        let jv = DMatrix::from_row_slice(2, 3, &[0.2, 0.0, -0.1, 0.05, 0.3, 0.0]);
        for model in [StaticModel::Position, StaticModel::Full] {
            let d = decompose(&j, &jv, model, None);
            let n = &d.null_basis;
            assert_eq!(n.ncols(), 2);
            assert!((&d.g * n).abs().max() < 1e-12);
            let e = DMatrix::from_fn(6, n.ncols() + d.static_basis.ncols(), |r, c| {
                if c < n.ncols() {
                    n[(r, c)]
                } else {
                    d.static_basis[(r, c - n.ncols())]
                }
            });
            let gram = e.transpose() * &e;
            assert!((gram - DMatrix::identity(e.ncols(), e.ncols())).abs().max() < 1e-12);
        }
    }

    #[test]
    fn redundant_rows_lower_the_rank() {
        let j = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.5, -0.3, 0.7, 1.1, 2.0, 4.0, 1.0]);
        let d = decompose(&j, &DMatrix::zeros(3, 3), StaticModel::Position, Some(1e-9));
        assert_eq!(d.rank_j, 2);
        assert_eq!(d.null_basis.ncols(), 2);
        assert_eq!(d.static_basis.ncols(), 2);
    }

    /// `constraint_rank` is `decompose(…).rank_j`, on full, redundant, zero-column, empty
    /// and non-finite J, with and without a given tolerance.
    #[test]
    fn constraint_rank_is_the_rank_decompose_counts() {
        let cases = [
            DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 0.5, -0.3, 0.7, 1.1]),
            DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.5, -0.3, 0.7, 1.1, 2.0, 4.0, 1.0]),
            DMatrix::from_row_slice(2, 5, &[0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 2.0, 0.0, 2.0, 0.0]),
            DMatrix::from_row_slice(1, 3, &[1e-300, 0.0, 1.0]),
            DMatrix::zeros(0, 4),
            DMatrix::zeros(2, 0),
            DMatrix::from_element(2, 2, f64::NAN),
        ];
        for j in &cases {
            for tol in [None, Some(1e-9)] {
                let d = decompose(
                    j,
                    &DMatrix::zeros(j.nrows(), j.ncols()),
                    StaticModel::Position,
                    tol,
                );
                assert_eq!(constraint_rank(j, tol), d.rank_j, "{j} {tol:?}");
            }
        }
    }

    #[test]
    fn basis_does_not_depend_on_row_order() {
        let j = DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 0.0]);
        let j2 = DMatrix::from_row_slice(2, 3, &[1.0, 1.0, 0.0, 2.0, 2.0, 0.0]);
        let a = decompose(&j, &DMatrix::zeros(1, 3), StaticModel::Position, Some(1e-9));
        let b = decompose(
            &j2,
            &DMatrix::zeros(2, 3),
            StaticModel::Position,
            Some(1e-9),
        );
        assert!((a.null_basis - b.null_basis).abs().max() < 1e-12);
    }
}
