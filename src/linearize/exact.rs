//! Exact linearization (`--method exact`): the derivatives of ψ by implicit
//! differentiation of the KKT system, with every model derivative taken from the
//! symbolic graph ([`crate::symbolic`]).
//!
//! ψ solves `H q̈ = r + Jᵀλ`, `J q̈ + J̇v = 0` with r = S u − c(q, v) − d·v + J_dᵀ w.
//! Differentiating both equations at the numeric (q̈, λ) of the point:
//!
//! ```text
//! H dq̈ = [dr − dH·q̈ + dJᵀ·λ] + Jᵀ dλ
//! J dq̈ + [dJ·q̈ + d(J̇v)] = 0
//! ```
//!
//! which is the same constrained solve as ψ itself (same H, J, rank tolerance) with the
//! brackets as its right-hand side and its "J̇v", so redundant rows are handled the same
//! way (dq̈ is unique even where dλ is not). The graph supplies −dc − dH·q̈ as the
//! derivative of RNEA(q, v, a) at a = q̈, dJᵀλ as that of Jᵀλ at fixed λ, dJ·q̈ likewise,
//! and d(J̇v); all with respect to q and v. Configuration derivatives are mapped to the
//! tangent coordinates of `q ⊕ δq` by the chain rule with Q(q) = ∂(q ⊕ δq)/∂δq at δq = 0
//! (the columns of [`dynamics::qdot_from_v`]; the identity for 1-DoF joints, R(θ) for the
//! planar translation, R and ½ q ⊗ (ω, 0) for a floating joint, whose quaternion is
//! normalized first).
//!
//! Supported: every joint kind of the model, every constraint row kind, at w = 0 (where
//! linearization always takes place). At w ≠ 0 the term ∂(J_dᵀ w)/∂q would be needed and
//! an error is returned.

use nalgebra::{DMatrix, DVector};

use super::error::LinearizeError;
use super::scheme::{OperatingPoint, Projected};
use crate::dynamics::{self, ConstrainedPlant, RobotPlant};
use crate::symbolic::{Expr, SymbolicModel, Tape};

/// ∂ψ/∂(δq, v, u, w) at a point (each nv × ·).
#[derive(Debug, Clone, PartialEq)]
pub struct PsiJacobians {
    /// ∂ψ/∂δq (nv × nv), δq in tangent coordinates.
    pub dq: DMatrix<f64>,
    /// ∂ψ/∂v (nv × nv).
    pub dv: DMatrix<f64>,
    /// ∂ψ/∂u (nv × nu).
    pub du: DMatrix<f64>,
    /// ∂ψ/∂w (nv × nw).
    pub dw: DMatrix<f64>,
    /// q̈ at the point.
    pub qdd: DVector<f64>,
    /// λ at the point (minimum norm).
    pub lambda: DVector<f64>,
}

/// The compiled derivative graph of one plant, reusable at many points.
pub struct ExactModel<'p, 'm> {
    plant: &'p RobotPlant<'m>,
    /// Inputs (q, v, a, λ) → the Jacobian of (RNEA(q,v,a), Jᵀλ, J a, J̇v) w.r.t. (q, v),
    /// row-major.
    tape: Tape,
}

impl<'p, 'm> ExactModel<'p, 'm> {
    /// Builds and compiles the graph for `plant`.
    pub fn new(plant: &'p RobotPlant<'m>) -> Result<Self, LinearizeError> {
        let model = plant.model;
        let (nq, nv, m) = (model.nq, model.nv, plant.rows.len());
        let mut s = SymbolicModel::new(model)?;
        let a = s.symbols("a", nv);
        let lam = s.symbols("lambda", m);
        let tau = s.rnea(Some(&a), &plant.gravity)?;
        let jac = s.constraint_jacobian(&plant.rows)?;
        let jdv = s.constraint_jdot_v(&plant.rows)?;
        let g = s.graph_mut();
        let mut f: Vec<Expr> = tau;
        for k in 0..nv {
            let terms: Vec<Expr> = jac.iter().zip(&lam).map(|(r, &l)| g.mul(r[k], l)).collect();
            f.push(g.sum(&terms));
        }
        for row in &jac {
            let terms: Vec<Expr> = (0..nv).map(|k| g.mul(row[k], a[k])).collect();
            f.push(g.sum(&terms));
        }
        f.extend(jdv);
        let mut wrt = s.q().to_vec();
        wrt.extend_from_slice(s.v());
        let d = s.graph_mut().jacobian(&f, &wrt)?;
        let flat: Vec<Expr> = d.into_iter().flatten().collect();
        let mut inputs = wrt;
        inputs.extend(a);
        inputs.extend(lam);
        debug_assert_eq!(inputs.len(), nq + 2 * nv + m);
        let tape = Tape::compile(s.graph(), &inputs, &flat)?;
        Ok(ExactModel { plant, tape })
    }

    /// Number of tape instructions (for reports).
    pub fn instructions(&self) -> usize {
        self.tape.n_instructions()
    }

    /// ∂ψ at (q, v, u, w).
    pub fn psi_jacobians(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        u: &DVector<f64>,
        w: &DVector<f64>,
    ) -> Result<PsiJacobians, LinearizeError> {
        let plant = self.plant;
        let model = plant.model;
        let (nq, nv, m) = (model.nq, model.nv, plant.rows.len());
        let (nu, nw) = (plant.nu(), plant.nw());
        if u.len() != nu || w.len() != nw {
            return Err(LinearizeError::ExactDimensions);
        }
        if w.iter().any(|x| *x != 0.0) {
            return Err(LinearizeError::ExactNeedsZeroDisturbance);
        }
        let q = dynamics::normalize(model, q)?;
        // The point: the same numbers ψ uses.
        let h = dynamics::mass_matrix(model, &q)?;
        let mut rhs = -dynamics::nonlinear_effects(model, &q, v, &plant.gravity)?;
        rhs += dynamics::joint_damping_torque(model, v)?;
        for (k, &i) in plant.actuated.iter().enumerate() {
            rhs[i] += u[k];
        }
        let jd_t = plant.disturbance_jacobian_t(&q)?;
        let jac = plant.constraint_jacobian(&q);
        let jdv = plant.constraint_jdot_v(&q, v);
        let tol = plant.rank_tolerance;
        let sol = dynamics::constrained_forward_dynamics(&h, &rhs, &jac, &jdv, tol)
            .map_err(|e| dynamics::name_massless(e, model, &h))?;

        let mut x: Vec<f64> = q.iter().copied().collect();
        x.extend(v.iter());
        x.extend(sol.qdd.iter());
        x.extend(sol.lambda.iter());
        let d = self.tape.eval(&x)?;
        let cols = nq + nv;
        let rows = 2 * nv + 2 * m;
        let dmat = DMatrix::from_row_slice(rows, cols, &d);
        // Q(q): ∂(q ⊕ δq)/∂δq at δq = 0.
        let mut tangent = DMatrix::zeros(nq, nv);
        for k in 0..nv {
            let mut e = DVector::zeros(nv);
            e[k] = 1.0;
            tangent.set_column(k, &dynamics::qdot_from_v(model, &q, &e)?);
        }
        let dq = dmat.columns(0, nq) * &tangent;
        let dv = dmat.columns(nq, nv).into_owned();
        let (tau, jtl, ja, jdv_r) = (0, nv, 2 * nv, 2 * nv + m);
        let solve = |r: &DVector<f64>, c: &DVector<f64>| -> Result<DVector<f64>, LinearizeError> {
            Ok(dynamics::constrained_forward_dynamics(&h, r, &jac, c, tol)?.qdd)
        };
        let mut out_q = DMatrix::zeros(nv, nv);
        let mut out_v = DMatrix::zeros(nv, nv);
        for k in 0..nv {
            let r = dq.view((jtl, k), (nv, 1)) - dq.view((tau, k), (nv, 1));
            let c = dq.view((ja, k), (m, 1)) + dq.view((jdv_r, k), (m, 1));
            out_q.set_column(
                k,
                &solve(&r.column(0).into_owned(), &c.column(0).into_owned())?,
            );
            let mut r = -dv.view((tau, k), (nv, 1)).into_owned();
            let c = dv.view((jdv_r, k), (m, 1)).into_owned();
            for j in &model.joints {
                if (j.idx_v..j.idx_v + j.kind.nv()).contains(&k) {
                    r[k] -= j.damping;
                }
            }
            out_v.set_column(
                k,
                &solve(&r.column(0).into_owned(), &c.column(0).into_owned())?,
            );
        }
        let zero_c = DVector::zeros(m);
        let mut out_u = DMatrix::zeros(nv, nu);
        for (k, &i) in plant.actuated.iter().enumerate() {
            let mut r = DVector::zeros(nv);
            r[i] = 1.0;
            out_u.set_column(k, &solve(&r, &zero_c)?);
        }
        let mut out_w = DMatrix::zeros(nv, nw);
        for k in 0..nw {
            out_w.set_column(k, &solve(&jd_t.column(k).into_owned(), &zero_c)?);
        }
        Ok(PsiJacobians {
            dq: out_q,
            dv: out_v,
            du: out_u,
            dw: out_w,
            qdd: sol.qdd,
            lambda: sol.lambda,
        })
    }
}

/// A_r, A_ρ, B, D₁ with exact derivatives (φ = (v, ψ), states x₀ ⊕ δ).
pub(crate) fn project_robot(
    plant: &RobotPlant,
    op: &OperatingPoint,
    null_basis: &DMatrix<f64>,
    static_basis: &DMatrix<f64>,
) -> Result<Projected, LinearizeError> {
    let nv = plant.model.nv;
    let dims_ok = null_basis.nrows() == 2 * nv
        && static_basis.nrows() == 2 * nv
        && op.q.len() == plant.model.nq
        && op.v.len() == nv;
    if !dims_ok {
        return Err(LinearizeError::ExactDimensions);
    }
    let exact = ExactModel::new(plant)?;
    let d = exact.psi_jacobians(&op.q, &op.v, &op.u, &DVector::zeros(plant.nw()))?;
    let mut phi_x = DMatrix::zeros(2 * nv, 2 * nv);
    phi_x
        .view_mut((0, nv), (nv, nv))
        .copy_from(&DMatrix::identity(nv, nv));
    phi_x.view_mut((nv, 0), (nv, nv)).copy_from(&d.dq);
    phi_x.view_mut((nv, nv), (nv, nv)).copy_from(&d.dv);
    let lift = |x: &DMatrix<f64>| {
        let mut out = DMatrix::zeros(2 * nv, x.ncols());
        out.view_mut((nv, 0), (nv, x.ncols())).copy_from(x);
        out
    };
    let nt = null_basis.transpose();
    Ok(Projected {
        a_r: &nt * &phi_x * null_basis,
        a_rho: &nt * &phi_x * static_basis,
        b: &nt * lift(&d.du),
        d1: &nt * lift(&d.dw),
    })
}
