//! The joint-space mass matrix H(q) by the composite-rigid-body algorithm.

use nalgebra::{DMatrix, DVector, Isometry3};

use super::spatial::{inertia_times, spatial_inertia};
use super::workspace::Workspace;
use super::DynamicsError;
use crate::model::Model;

impl Workspace {
    /// Fills the world-frame spatial inertia of every body from the current placements.
    pub(crate) fn update_inertias(&mut self, model: &Model) {
        let masses = super::workspace::inertia_fingerprint(model);
        if self.inertias_of == Some(masses) {
            return;
        }
        for (b, body) in model.bodies.iter().enumerate() {
            let m: &Isometry3<f64> = &self.placements[b];
            let r = m.rotation.to_rotation_matrix();
            let c = m.rotation * body.com + m.translation.vector;
            let ic = r.matrix() * body.inertia * r.matrix().transpose();
            self.inertia[b] = spatial_inertia(body.mass, &c, &ic);
        }
        self.inertias_of = Some(masses);
    }

    /// The joint-space mass matrix H(q) (nv × nv, kg and kg·m² entries in the model's
    /// velocity coordinates), such that the kinetic energy is ½ vᵀ H v. Exactly
    /// symmetric (both triangles written from the same number); positive definite when
    /// every degree of freedom moves some mass. Joint damping and rotor inertia are not
    /// included (as Pinocchio's `crba`). Runs the position stage.
    pub fn mass_matrix(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
    ) -> Result<&DMatrix<f64>, DynamicsError> {
        self.forward_kinematics(model, q)?;
        self.update_inertias(model);
        for b in 0..self.nbodies {
            self.composite[b] = self.inertia[b];
        }
        for (i, j) in model.joints.iter().enumerate().rev() {
            let child = self.composite[i + 1];
            self.composite[j.parent] += child;
        }
        if self.mass_matrix.shape() != (self.nv, self.nv) {
            self.mass_matrix = DMatrix::zeros(self.nv, self.nv);
        }
        self.mass_matrix.fill(0.0);
        for (i, j) in model.joints.iter().enumerate() {
            for k in j.idx_v..j.idx_v + j.kind.nv() {
                let f = inertia_times(&self.composite[i + 1], &self.subspace[k]);
                let mut anc = Some(i);
                while let Some(a) = anc {
                    let ja = &model.joints[a];
                    for l in ja.idx_v..ja.idx_v + ja.kind.nv() {
                        let h = self.subspace[l].dot(&f);
                        self.mass_matrix[(l, k)] = h;
                        self.mass_matrix[(k, l)] = h;
                    }
                    anc = model.bodies[ja.parent].parent_joint;
                }
            }
        }
        Ok(&self.mass_matrix)
    }
}
