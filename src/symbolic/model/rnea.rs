//! Inverse dynamics over symbols by the recursive Newton–Euler algorithm, and the joint
//! damping torque, as [`crate::dynamics::rnea`] computes them with numbers.

use nalgebra::Vector3;

use super::kinematics::dofs;
use super::spatial::{cvec, Motion};
use super::SymbolicModel;
use crate::symbolic::graph::Expr;
use crate::symbolic::SymbolicError;

impl SymbolicModel<'_> {
    /// Inverse dynamics H a + C v + g (no damping) by RNEA; `a = None` gives the
    /// nonlinear effects C v + g. An error if `a` has the wrong length.
    pub fn rnea(
        &mut self,
        a: Option<&[Expr]>,
        gravity: &Vector3<f64>,
    ) -> Result<Vec<Expr>, SymbolicError> {
        if let Some(a) = a {
            if a.len() != self.model.nv {
                return Err(SymbolicError::Inputs {
                    expected: self.model.nv,
                    got: a.len(),
                });
            }
        }
        let inertia = self.inertias();
        let model = self.model;
        let g = &mut self.graph;
        let nb = model.bodies.len();
        let mz = Motion::zero(g);
        let mut acc = vec![mz; nb];
        acc[0].lin = cvec(g, &-gravity);
        let mut force = vec![mz; nb];
        for j in &model.joints {
            let b = j.body;
            let mut aj = mz;
            if let Some(a) = a {
                for k in dofs(j) {
                    let t = self.subspace[k].scaled(g, a[k]);
                    aj = aj.add(g, &t);
                }
            }
            let vb = self.velocity[b];
            let c = vb.cross(g, &self.joint_velocity[b]);
            let ab = acc[j.parent].add(g, &aj);
            let ab = ab.add(g, &c);
            let ia = inertia[b].times(g, &ab);
            let iv = inertia[b].times(g, &vb);
            let gyro = vb.cross_force(g, &iv);
            force[b] = ia.add(g, &gyro);
            acc[b] = ab;
        }
        let z = g.zero();
        let mut tau = vec![z; model.nv];
        for j in model.joints.iter().rev() {
            let f = force[j.body];
            for k in dofs(j) {
                tau[k] = self.subspace[k].dot(g, &f);
            }
            if j.parent > 0 {
                force[j.parent] = force[j.parent].add(g, &f);
            }
        }
        Ok(tau)
    }

    /// C(q, v) v + g(q) (Pinocchio's nonlinear effects; no damping).
    pub fn nonlinear_effects(&mut self, gravity: &Vector3<f64>) -> Vec<Expr> {
        self.rnea(None, gravity).unwrap_or_default()
    }

    /// Joint damping torque −d·v (as [`crate::dynamics::joint_damping_torque`]).
    pub fn damping_torque(&mut self) -> Vec<Expr> {
        let g = &mut self.graph;
        let z = g.zero();
        let mut out = vec![z; self.model.nv];
        for j in &self.model.joints {
            for k in dofs(j) {
                out[k] = g.scale(self.v[k], -j.damping);
            }
        }
        out
    }
}
