//! Inverse dynamics by the recursive Newton–Euler algorithm, and what derives from it:
//! bias forces, gravity torque, unconstrained forward dynamics.

use nalgebra::{Cholesky, DVector, Vector3};

use super::spatial::{inertia_times, Motion};
use super::workspace::{check_len, Stage, Workspace};
use super::DynamicsError;
use crate::model::Model;

impl Workspace {
    /// RNEA with optional v and q̈ (None = zero). Leaves τ in `self.tau`.
    fn rnea_impl(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
        v: Option<&DVector<f64>>,
        a: Option<&DVector<f64>>,
        gravity: &Vector3<f64>,
    ) -> Result<&DVector<f64>, DynamicsError> {
        if let Some(v) = v {
            check_len("v", v, model.nv)?;
        }
        if let Some(a) = a {
            check_len("a", a, model.nv)?;
        }
        self.forward_kinematics(model, q)?;
        self.update_inertias(model);
        self.velocity[0] = Motion::zero();
        // Gravity as a fictitious upward acceleration of the root.
        self.acc[0] = Motion::new(-gravity, Vector3::zeros());
        for (i, j) in model.joints.iter().enumerate() {
            let (mut vj, mut aj) = (Motion::zero(), Motion::zero());
            for k in j.idx_v..j.idx_v + j.kind.nv() {
                if let Some(v) = v {
                    vj.add_scaled(&self.subspace[k], v[k]);
                }
                if let Some(a) = a {
                    aj.add_scaled(&self.subspace[k], a[k]);
                }
            }
            let b = i + 1;
            let vb = self.velocity[j.parent].add(&vj);
            let ab = self.acc[j.parent].add(&aj).add(&vb.cross(&vj));
            let inertia = &self.inertia[b];
            self.force[b] =
                inertia_times(inertia, &ab).add(&vb.cross_force(&inertia_times(inertia, &vb)));
            self.velocity[b] = vb;
            self.acc[b] = ab;
        }
        for (i, j) in model.joints.iter().enumerate().rev() {
            let f = self.force[i + 1];
            for k in j.idx_v..j.idx_v + j.kind.nv() {
                self.tau[k] = self.subspace[k].dot(&f);
            }
            if j.parent > 0 {
                self.force[j.parent] = self.force[j.parent].add(&f);
            }
        }
        // The velocity buffers now hold v, but the q̈ = 0 accelerations are stale.
        self.stage = Stage::Position;
        Ok(&self.tau)
    }

    /// Inverse dynamics τ = H(q) a + C(q, v) v + g(q) (N·m / N in the velocity
    /// coordinates) for configuration q (nq), velocity v (nv), acceleration a (nv) and
    /// gravity `gravity` (world axes, m/s², e.g. (0, 0, −9.81)). Excludes joint damping
    /// (as Pinocchio's `rnea`). Runs the position stage.
    pub fn inverse_dynamics(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
        v: &DVector<f64>,
        a: &DVector<f64>,
        gravity: &Vector3<f64>,
    ) -> Result<&DVector<f64>, DynamicsError> {
        self.rnea_impl(model, q, Some(v), Some(a), gravity)
    }

    /// Bias forces C(q, v) v + g(q) = RNEA(q, v, 0) (Pinocchio's `nonlinearEffects`;
    /// no damping). Gravity in world axes, m/s².
    pub fn nonlinear_effects(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
        v: &DVector<f64>,
        gravity: &Vector3<f64>,
    ) -> Result<&DVector<f64>, DynamicsError> {
        self.rnea_impl(model, q, Some(v), None, gravity)
    }

    /// Generalized gravity g(q) = RNEA(q, 0, 0) (Pinocchio's `computeGeneralizedGravity`).
    /// Gravity in world axes, m/s².
    pub fn gravity_torque(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
        gravity: &Vector3<f64>,
    ) -> Result<&DVector<f64>, DynamicsError> {
        self.rnea_impl(model, q, None, None, gravity)
    }

    /// Unconstrained forward dynamics q̈ = H⁻¹ (τ − C v − g) by a Cholesky solve, with τ
    /// the total generalized force (nv; add joint damping yourself if wanted — Pinocchio's
    /// `aba` ignores it). An error when H is not numerically positive definite (e.g. a
    /// massless chain). Runs the position stage.
    pub fn forward_dynamics(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
        v: &DVector<f64>,
        tau: &DVector<f64>,
        gravity: &Vector3<f64>,
    ) -> Result<DVector<f64>, DynamicsError> {
        check_len("tau", tau, model.nv)?;
        let mut rhs = tau - self.nonlinear_effects(model, q, v, gravity)?;
        self.mass_matrix(model, q)?;
        let chol = Cholesky::new(self.mass_matrix.clone())
            .ok_or_else(|| super::singular_mass_matrix(model, &self.mass_matrix))?;
        chol.solve_mut(&mut rhs);
        Ok(rhs)
    }
}
