//! The constrained dynamics as a trait: what linearization and simulation need, so the
//! decomposition, the difference schemes and the integrators are testable on small
//! hand-made systems.

use nalgebra::{DMatrix, DVector};

use super::DynamicsError;

/// A constrained mechanical system H q̈ + c = S u + J_dᵀ w + Jᵀλ, h(q) = 0, with
/// configuration q ∈ ℝ^{nq} and velocity v ∈ ℝ^{nv} (tangent coordinates).
pub trait ConstrainedPlant {
    /// Velocity dimension (degrees of freedom before constraints).
    fn nv(&self) -> usize;
    /// Number of inputs u.
    fn nu(&self) -> usize;
    /// Number of disturbance channels w.
    fn nw(&self) -> usize;
    /// Number of constraint rows (including redundant ones).
    fn nc(&self) -> usize;
    /// q ⊕ dq: moves q along the tangent vector dq ∈ ℝ^{nv}.
    fn integrate(&self, q: &DVector<f64>, dq: &DVector<f64>) -> DVector<f64>;
    /// h(q) ∈ ℝ^{nc}.
    fn constraint(&self, q: &DVector<f64>) -> DVector<f64>;
    /// J(q) = ∂h/∂q (nc × nv), w.r.t. tangent coordinates.
    fn constraint_jacobian(&self, q: &DVector<f64>) -> DMatrix<f64>;
    /// J̇(q, v)·v ∈ ℝ^{nc}.
    fn constraint_jdot_v(&self, q: &DVector<f64>, v: &DVector<f64>) -> DVector<f64>;
    /// Constrained acceleration ψ(q, v, u, w) (the KKT solve), or why it does not exist
    /// there (a singular mass matrix, non-finite input).
    fn acceleration(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        u: &DVector<f64>,
        w: &DVector<f64>,
    ) -> Result<DVector<f64>, DynamicsError>;
}
