//! Placements, motions, frame points, point Jacobians and J̇v over symbols, as
//! [`crate::dynamics::kinematics`] computes them with numbers.

use std::ops::Range;

use nalgebra::{Matrix3, Vector3};

use super::spatial::{
    cmat, cross, cvec, identity, mat_mul, mat_vec, placement, quaternion_rotation, rate_map,
    rodrigues, vadd, vscale, Motion, M3, V3,
};
use super::SymbolicModel;
use crate::model::{Frame, Joint, JointKind, Model};
use crate::symbolic::graph::{Expr, Graph};
use crate::symbolic::SymbolicError;

/// The velocity coordinates of joint `j`.
pub(super) fn dofs(j: &Joint) -> Range<usize> {
    j.idx_v..j.idx_v + j.kind.nv()
}

/// The velocity coordinates of the joints between `body` and the root, nearest joint
/// first (each joint's coordinates in order): the columns a point of `body` depends on.
pub(super) fn support(model: &Model, body: usize) -> impl Iterator<Item = usize> + '_ {
    std::iter::successors(model.bodies[body].parent_joint, |&j| {
        model.bodies[model.joints[j].parent].parent_joint
    })
    .flat_map(|j| dofs(&model.joints[j]))
}

/// The world rotation and position of every body and the world motion subspace of every
/// velocity coordinate, at the configuration symbols `q`.
pub(super) fn placements(
    g: &mut Graph,
    model: &Model,
    q: &[Expr],
) -> (Vec<M3>, Vec<V3>, Vec<Motion>) {
    let nb = model.bodies.len();
    let id = identity(g);
    let zero3 = [g.zero(); 3];
    let mz = Motion::zero(g);
    let mut rot = vec![id; nb];
    let mut pos = vec![zero3; nb];
    let mut subspace = vec![mz; model.nv];
    for j in &model.joints {
        let qj = &q[j.idx_q..j.idx_q + j.kind.nq()];
        let (rj, pj): (M3, V3) = match &j.kind {
            JointKind::Revolute { axis } => (rodrigues(g, axis, qj[0]), zero3),
            JointKind::Prismatic { axis } => {
                let a = cvec(g, axis);
                (id, vscale(g, &a, qj[0]))
            }
            JointKind::Planar { normal, u, w } => {
                let uu = cvec(g, u);
                let ww = cvec(g, w);
                let a = vscale(g, &uu, qj[0]);
                let b = vscale(g, &ww, qj[1]);
                (rodrigues(g, normal, qj[2]), vadd(g, &a, &b))
            }
            JointKind::Floating => (
                quaternion_rotation(g, qj[3], qj[4], qj[5], qj[6]),
                [qj[0], qj[1], qj[2]],
            ),
        };
        let (ro, po) = placement(g, &j.origin);
        let rl = mat_mul(g, &ro, &rj);
        let t = mat_vec(g, &ro, &pj);
        let pl = vadd(g, &t, &po);
        let rw = mat_mul(g, &rot[j.parent], &rl);
        let t = mat_vec(g, &rot[j.parent], &pl);
        let pw = vadd(g, &t, &pos[j.parent]);
        for k in 0..j.kind.nv() {
            let s = local_subspace(&j.kind, k);
            let sa = cvec(g, &s.1);
            let sl = cvec(g, &s.0);
            let ang = mat_vec(g, &rw, &sa);
            let lin0 = mat_vec(g, &rw, &sl);
            let pa = cross(g, &pw, &ang);
            let lin = vadd(g, &lin0, &pa);
            subspace[j.idx_v + k] = Motion { lin, ang };
        }
        rot[j.body] = rw;
        pos[j.body] = pw;
    }
    (rot, pos, subspace)
}

/// Per body: the joint velocity S v, the body velocity and its bias acceleration (the
/// acceleration when q̈ = 0), at the velocity symbols `v`.
pub(super) fn motions(
    g: &mut Graph,
    model: &Model,
    subspace: &[Motion],
    v: &[Expr],
) -> (Vec<Motion>, Vec<Motion>, Vec<Motion>) {
    let nb = model.bodies.len();
    let mz = Motion::zero(g);
    let mut joint_velocity = vec![mz; nb];
    let mut velocity = vec![mz; nb];
    let mut bias_acc = vec![mz; nb];
    for j in &model.joints {
        let mut vj = mz;
        for k in dofs(j) {
            let t = subspace[k].scaled(g, v[k]);
            vj = vj.add(g, &t);
        }
        let vb = velocity[j.parent].add(g, &vj);
        let c = vb.cross(g, &vj);
        bias_acc[j.body] = bias_acc[j.parent].add(g, &c);
        velocity[j.body] = vb;
        joint_velocity[j.body] = vj;
    }
    (joint_velocity, velocity, bias_acc)
}

/// Column `k` of a joint's motion subspace in its child frame, as (lin, ang).
fn local_subspace(kind: &JointKind, k: usize) -> (Vector3<f64>, Vector3<f64>) {
    let z = Vector3::zeros();
    match kind {
        JointKind::Revolute { axis } => (z, axis.into_inner()),
        JointKind::Prismatic { axis } => (axis.into_inner(), z),
        JointKind::Planar { normal, u, w } => match k {
            0 => (u.into_inner(), z),
            1 => (w.into_inner(), z),
            _ => (z, normal.into_inner()),
        },
        JointKind::Floating => {
            let mut e = Vector3::zeros();
            e[k % 3] = 1.0;
            if k < 3 {
                (e, z)
            } else {
                (z, e)
            }
        }
    }
}

impl SymbolicModel<'_> {
    /// World rotation (row-major) and position of body `body`.
    pub fn body_placement(&self, body: usize) -> Result<(M3, V3), SymbolicError> {
        match (self.rot.get(body), self.pos.get(body)) {
            (Some(r), Some(p)) => Ok((*r, *p)),
            _ => Err(SymbolicError::Model(format!("no body {body}"))),
        }
    }

    pub(super) fn frame(&self, frame: usize) -> Result<&Frame, SymbolicError> {
        self.model
            .frames
            .get(frame)
            .ok_or_else(|| SymbolicError::Model(format!("no frame {frame}")))
    }

    /// World position of the point with coordinates `point` in frame `frame`.
    pub fn frame_point(&mut self, frame: usize, point: &Vector3<f64>) -> Result<V3, SymbolicError> {
        let f = self.frame(frame)?;
        let local = (f.placement * nalgebra::Point3::from(*point)).coords;
        let body = f.body;
        let g = &mut self.graph;
        let l = cvec(g, &local);
        let t = mat_vec(g, &self.rot[body], &l);
        Ok(vadd(g, &t, &self.pos[body]))
    }

    /// World rotation of frame `frame` (row-major; columns = the frame's axes).
    fn frame_rotation(&mut self, frame: usize) -> Result<M3, SymbolicError> {
        let f = self.frame(frame)?;
        let local = *f.placement.rotation.to_rotation_matrix().matrix();
        let body = f.body;
        let l = cmat(&mut self.graph, &local);
        Ok(mat_mul(&mut self.graph, &self.rot[body], &l))
    }

    /// M = R(frame)·R₀ᵀ and A(M) = ½(tr M·I − M), as [`crate::dynamics::orientation_rate_map`].
    pub(super) fn orientation_parts(
        &mut self,
        frame: usize,
        reference: &Matrix3<f64>,
    ) -> Result<(M3, M3), SymbolicError> {
        let r = self.frame_rotation(frame)?;
        let g = &mut self.graph;
        let r0t = cmat(g, &reference.transpose());
        let m = mat_mul(g, &r, &r0t);
        Ok((m, rate_map(g, &m)))
    }

    /// The point's linear Jacobian (world axes) as nv columns.
    pub fn point_jacobian(
        &mut self,
        frame: usize,
        point: &Vector3<f64>,
    ) -> Result<Vec<V3>, SymbolicError> {
        let p = self.frame_point(frame, point)?;
        let body = self.frame(frame)?.body;
        let z = self.graph.zero();
        let mut cols = vec![[z; 3]; self.model.nv];
        for k in support(self.model, body) {
            cols[k] = self.subspace[k].point_linear(&mut self.graph, &p);
        }
        Ok(cols)
    }

    /// J̇v of the point (world axes): its acceleration when q̈ = 0 and g = 0.
    pub fn point_jdot_v(
        &mut self,
        frame: usize,
        point: &Vector3<f64>,
    ) -> Result<V3, SymbolicError> {
        let p = self.frame_point(frame, point)?;
        let body = self.frame(frame)?.body;
        let g = &mut self.graph;
        let acc = self.bias_acc[body].point_linear(g, &p);
        let vel = self.velocity[body].point_linear(g, &p);
        let c = cross(g, &self.velocity[body].ang, &vel);
        Ok(vadd(g, &acc, &c))
    }
}
