//! Constrained forward dynamics through the KKT system, with a rank-revealing solve so
//! redundant (linearly dependent) constraints are handled.
//!
//! Solves `H q̈ = rhs + Jᵀ λ`, `J q̈ + J̇v = 0` (docs/method.md §1: `[H −Jᵀ; J 0][q̈; λ] =
//! [rhs; −J̇v]`). With H = L Lᵀ (Cholesky) and B = L⁻¹Jᵀ (nv × m) the constraint reads
//! Bᵀ B λ = −J̇v − Bᵀ L⁻¹ rhs; an SVD B = U Σ Vᵀ (one-sided Jacobi, see [`crate::linalg`]) gives the minimum-norm solution
//! λ = −V Σ⁻² Vᵀ J̇v − V Σ⁻¹ Uᵀ L⁻¹ rhs over the singular values kept, and then
//! q̈ = L⁻ᵀ (L⁻¹ rhs + B λ). Working on B instead of J H⁻¹ Jᵀ squares nothing, so rank
//! decisions are made at the precision of J itself.

use nalgebra::{Cholesky, DMatrix, DVector};

use super::workspace::check_dim;
use super::DynamicsError;
use crate::linalg::jacobi_svd;

/// Default relative rank tolerance: singular values of B = L⁻¹Jᵀ below
/// `DEFAULT_RANK_TOLERANCE · σ_max(B)` count as zero (dependent constraints).
pub const DEFAULT_RANK_TOLERANCE: f64 = 1e-10;

/// How the KKT solve decides the constraints' rank.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KktSolve {
    /// Always by the SVD of B = L⁻¹Jᵀ: the design's solves, whose numbers the committed
    /// designs are bit for bit.
    #[default]
    Svd,
    /// By a column-pivoted QR of B when it proves B has full column rank (the SVD would
    /// keep every singular value), by the SVD otherwise: the same solution to round-off at
    /// a fraction of the cost, for the simulator's thousands of solves per run (solo12's
    /// 12 rows: the experiments 3.2× faster).
    PivotedQr,
}

/// The result of [`constrained_forward_dynamics`].
#[derive(Debug, Clone, PartialEq)]
pub struct ConstrainedSolution {
    /// Generalized accelerations q̈ (nv), in the model's velocity coordinates.
    pub qdd: DVector<f64>,
    /// Constraint multipliers λ (m): the minimum-norm set producing the constraint force
    /// Jᵀλ (units of the generalized force per unit of constraint row).
    pub lambda: DVector<f64>,
    /// Numerical rank of J (number of independent constraint rows kept).
    pub rank: usize,
    /// ‖J q̈ + J̇v‖₂ achieved: round-off for consistent constraints, larger when J̇v is not
    /// in the range of J (inconsistent rows), in which case the least-squares q̈ is given.
    pub residual: f64,
}

/// Constrained forward dynamics. `h`: mass matrix (nv × nv, symmetric positive definite;
/// only its lower triangle is read); `rhs`: the total generalized force S τ − c + J_dᵀ w
/// (+ damping) (nv); `j`: constraint Jacobian (m × nv, may be rank deficient or have
/// duplicated rows; m = 0 allowed); `jdot_v`: J̇v (m). `rank_tolerance`: relative
/// tolerance on the singular values of L⁻¹Jᵀ (use [`DEFAULT_RANK_TOLERANCE`]).
///
/// Returns q̈ and the minimum-norm λ with `H q̈ = rhs + Jᵀ λ` and `J q̈ + J̇v = 0`
/// (exactly, up to round-off, when the constraints are consistent). Errors on
/// mismatched sizes, non-finite input, or an H that is not positive definite.
pub fn constrained_forward_dynamics(
    h: &DMatrix<f64>,
    rhs: &DVector<f64>,
    j: &DMatrix<f64>,
    jdot_v: &DVector<f64>,
    rank_tolerance: f64,
) -> Result<ConstrainedSolution, DynamicsError> {
    constrained_forward_dynamics_by(h, rhs, j, jdot_v, rank_tolerance, KktSolve::Svd)
}

/// [`constrained_forward_dynamics`] with the rank decided as `kkt` says.
///
/// # Errors
/// As [`constrained_forward_dynamics`].
pub fn constrained_forward_dynamics_by(
    h: &DMatrix<f64>,
    rhs: &DVector<f64>,
    j: &DMatrix<f64>,
    jdot_v: &DVector<f64>,
    rank_tolerance: f64,
    kkt: KktSolve,
) -> Result<ConstrainedSolution, DynamicsError> {
    let nv = h.nrows();
    let m = j.nrows();
    check_dim("mass matrix columns", nv, h.ncols())?;
    check_dim("rhs", nv, rhs.len())?;
    check_dim("constraint Jacobian columns", nv, j.ncols())?;
    check_dim("jdot_v", m, jdot_v.len())?;
    let finite = |s: &[f64]| s.iter().all(|x| x.is_finite());
    if !(finite(h.as_slice())
        && finite(rhs.as_slice())
        && finite(j.as_slice())
        && finite(jdot_v.as_slice()))
    {
        return Err(DynamicsError::NonFinite("constrained dynamics input"));
    }
    let chol = Cholesky::new(h.clone()).ok_or(DynamicsError::SingularMassMatrix)?;
    // the factor in place (its upper triangle unread: the triangular solves use the lower)
    let l = chol.l_dirty();
    // y = L⁻¹ rhs
    let y = l
        .solve_lower_triangular(rhs)
        .ok_or(DynamicsError::SingularMassMatrix)?;
    if m == 0 {
        let qdd = chol.solve(rhs);
        return Ok(ConstrainedSolution {
            qdd,
            lambda: DVector::zeros(0),
            rank: 0,
            residual: 0.0,
        });
    }
    // B = L⁻¹ Jᵀ
    let b = l
        .solve_lower_triangular(&j.transpose())
        .ok_or(DynamicsError::SingularMassMatrix)?;
    // With `PivotedQr`, when the QR proves B has full column rank by a margin (the usual
    // case: the plant passes only independent rows), the minimum-norm λ is the unique one
    // and the QR gives it at a fraction of the Jacobi sweeps' cost; else the SVD decides.
    let fast = match kkt {
        KktSolve::PivotedQr => full_rank_lambda(&b, jdot_v, &y, rank_tolerance),
        KktSolve::Svd => None,
    };
    let (lambda, rank) = match fast {
        Some(lambda) => (lambda, m),
        None => svd_lambda(&b, jdot_v, &y, rank_tolerance)?,
    };
    // q̈ = L⁻ᵀ (y + B λ)
    let z = y + &b * &lambda;
    let qdd = l
        .tr_solve_lower_triangular(&z)
        .ok_or(DynamicsError::SingularMassMatrix)?;
    let residual = (j * &qdd + jdot_v).norm();
    Ok(ConstrainedSolution {
        qdd,
        lambda,
        rank,
        residual,
    })
}

/// The minimum-norm λ of Bᵀ B λ = −J̇v − Bᵀ y over the singular values of B kept by the
/// relative `rank_tolerance` (one-sided Jacobi SVD), and the rank.
fn svd_lambda(
    b: &DMatrix<f64>,
    jdot_v: &DVector<f64>,
    y: &DVector<f64>,
    rank_tolerance: f64,
) -> Result<(DVector<f64>, usize), DynamicsError> {
    let svd = jacobi_svd(b).ok_or(DynamicsError::Decomposition(
        "Jacobi SVD of L⁻¹Jᵀ did not converge",
    ))?;
    let smax = svd.sigma.iter().copied().fold(0.0, f64::max);
    let tol = rank_tolerance.max(0.0) * smax;
    let mut lambda = DVector::zeros(b.ncols());
    let mut rank = 0;
    for (k, &s) in svd.sigma.iter().enumerate() {
        if s <= tol || s == 0.0 {
            continue;
        }
        rank += 1;
        let vk = svd.v.column(k);
        let coef = -(vk.dot(jdot_v) / s + svd.u.column(k).dot(y)) / s;
        lambda.axpy(coef, &vk, 1.0);
    }
    Ok((lambda, rank))
}

/// λ of Bᵀ B λ = −J̇v − Bᵀ y by Householder QR with column pivoting, B Π = Q R, when that
/// factorization proves that the SVD would keep every singular value: σ_min(B) ≥
/// 3 |r_mm| / √(4^m + 6m − 1) (Faddeev, Kublanovskaya and Faddeeva's bound for a
/// triangular R whose diagonal dominates its rows, which column pivoting gives) above
/// `rank_tolerance` · ‖B‖_F ≥ `rank_tolerance` · σ_max(B). Then λ is unique and Πᵀλ = −R⁻¹ (R⁻ᵀ Πᵀ J̇v + Qᵀ y).
/// `None` when B may be rank deficient (or is wider than tall): the SVD decides.
fn full_rank_lambda(
    b: &DMatrix<f64>,
    jdot_v: &DVector<f64>,
    y: &DVector<f64>,
    rank_tolerance: f64,
) -> Option<DVector<f64>> {
    let (n, m) = b.shape();
    if m > n || m > 24 {
        return None;
    }
    let mut a = b.clone();
    let mut qty = y.clone();
    let mut perm: Vec<usize> = (0..m).collect();
    let mut house = vec![0.0; n];
    let frobenius = b.norm();
    for k in 0..m {
        // the column of largest remaining norm (recomputed: no downdating drift)
        let norm2 =
            |a: &DMatrix<f64>, j: usize| -> f64 { (k..n).map(|i| a[(i, j)] * a[(i, j)]).sum() };
        let (p, largest) = (k..m)
            .map(|j| (j, norm2(&a, j)))
            .fold((k, -1.0), |best, c| if c.1 > best.1 { c } else { best });
        if p != k {
            a.swap_columns(k, p);
            perm.swap(k, p);
        }
        let alpha = largest.sqrt();
        if alpha == 0.0 {
            return None;
        }
        // Householder reflector H = I − 2 v vᵀ/(vᵀv) mapping a[k.., k] to −sign(a_kk) α e_k
        let beta = if a[(k, k)] >= 0.0 { -alpha } else { alpha };
        let v = &mut house[..n - k];
        for (vi, i) in v.iter_mut().zip(k..n) {
            *vi = a[(i, k)];
        }
        v[0] -= beta;
        let v = &*v;
        let vtv: f64 = v.iter().map(|x| x * x).sum();
        if vtv > 0.0 {
            for j in k + 1..m {
                let d: f64 = v.iter().zip(k..n).map(|(vi, i)| vi * a[(i, j)]).sum();
                let f = 2.0 * d / vtv;
                for (vi, i) in v.iter().zip(k..n) {
                    a[(i, j)] -= f * vi;
                }
            }
            let d: f64 = v.iter().zip(k..n).map(|(vi, i)| vi * qty[i]).sum();
            let f = 2.0 * d / vtv;
            for (vi, i) in v.iter().zip(k..n) {
                qty[i] -= f * vi;
            }
        }
        a[(k, k)] = beta;
    }
    let r = |i: usize, j: usize| a[(i, j)];
    let mf = m as f64;
    let sigma_min_lower =
        3.0 * r(m - 1, m - 1).abs() / (4f64.powi(m as i32) + 6.0 * mf - 1.0).sqrt();
    // (a NaN bound proves nothing either)
    if sigma_min_lower.partial_cmp(&(rank_tolerance.max(0.0) * frobenius))
        != Some(std::cmp::Ordering::Greater)
    {
        return None;
    }
    // Rᵀ s = Πᵀ J̇v (forward), then R x = −(s + (Qᵀy)[..m]) (backward), λ = Π x
    let mut s = DVector::from_fn(m, |i, _| jdot_v[perm[i]]);
    for i in 0..m {
        let mut acc = s[i];
        for l in 0..i {
            acc -= r(l, i) * s[l];
        }
        s[i] = acc / r(i, i);
    }
    let mut x = DVector::from_fn(m, |i, _| -(s[i] + qty[i]));
    for i in (0..m).rev() {
        let mut acc = x[i];
        for l in i + 1..m {
            acc -= r(i, l) * x[l];
        }
        x[i] = acc / r(i, i);
    }
    let mut lambda = DVector::zeros(m);
    for (i, &pi) in perm.iter().enumerate() {
        lambda[pi] = x[i];
    }
    Some(lambda)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic pseudo-random matrix (entries in [−1, 1)).
    fn matrix(r: usize, c: usize, seed: u64) -> DMatrix<f64> {
        let mut x = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        DMatrix::from_fn(r, c, |_, _| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
    }

    #[test]
    fn the_qr_path_gives_the_svds_multipliers_on_full_rank_input() {
        for (seed, (n, m)) in [(7, 4), (12, 12), (18, 12), (9, 1), (24, 20)]
            .iter()
            .enumerate()
        {
            let b = matrix(*n, *m, seed as u64);
            let jdv = matrix(*m, 1, 100 + seed as u64).column(0).into_owned();
            let y = matrix(*n, 1, 200 + seed as u64).column(0).into_owned();
            let qr = full_rank_lambda(&b, &jdv, &y, DEFAULT_RANK_TOLERANCE)
                .expect("a random full-rank B is proven full rank");
            let (svd, rank) = svd_lambda(&b, &jdv, &y, DEFAULT_RANK_TOLERANCE).unwrap();
            assert_eq!(rank, *m);
            let scale = svd.amax().max(1.0);
            assert!(
                (&qr - &svd).amax() <= 1e-11 * scale,
                "{n}×{m}: QR {qr} vs SVD {svd}"
            );
            // and it solves the normal equations
            let res = b.transpose() * &b * &qr + &jdv + b.transpose() * &y;
            assert!(res.amax() <= 1e-10 * scale, "residual {res}");
        }
    }

    #[test]
    fn a_rank_deficient_or_wide_b_is_left_to_the_svd() {
        let mut b = matrix(7, 4, 3);
        let c = b.column(0) * 2.0;
        b.set_column(3, &c);
        let jdv = DVector::from_element(4, 0.5);
        let y = DVector::from_element(7, 0.25);
        assert!(full_rank_lambda(&b, &jdv, &y, DEFAULT_RANK_TOLERANCE).is_none());
        // a nearly dependent column within the tolerance's reach is the SVD's call too
        let mut near = b.clone();
        near[(0, 3)] += 1e-12;
        assert!(full_rank_lambda(&near, &jdv, &y, DEFAULT_RANK_TOLERANCE).is_none());
        let wide = matrix(3, 5, 4);
        assert!(full_rank_lambda(&wide, &DVector::zeros(5), &DVector::zeros(3), 1e-10).is_none());
        // the whole solve still handles the dependent rows (rank 3 of 4)
        let h = DMatrix::<f64>::identity(7, 7) * 2.0;
        let j = b.transpose();
        let sol =
            constrained_forward_dynamics(&h, &y, &j, &DVector::zeros(4), DEFAULT_RANK_TOLERANCE)
                .unwrap();
        assert_eq!(sol.rank, 3);
        assert!(sol.residual <= 1e-12, "residual {}", sol.residual);
    }
}
