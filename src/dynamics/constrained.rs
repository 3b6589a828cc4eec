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
    let l = chol.l();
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
    let svd = jacobi_svd(&b).ok_or(DynamicsError::Decomposition(
        "Jacobi SVD of L⁻¹Jᵀ did not converge",
    ))?;
    let smax = svd.sigma.iter().copied().fold(0.0, f64::max);
    let tol = rank_tolerance.max(0.0) * smax;
    let mut lambda = DVector::zeros(m);
    let mut rank = 0;
    for (k, &s) in svd.sigma.iter().enumerate() {
        if s <= tol || s == 0.0 {
            continue;
        }
        rank += 1;
        let vk = svd.v.column(k);
        let coef = -(vk.dot(jdot_v) / s + svd.u.column(k).dot(&y)) / s;
        lambda.axpy(coef, &vk, 1.0);
    }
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
