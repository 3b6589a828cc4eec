//! The model's kinematics and dynamics over symbols: the same algorithms as
//! [`crate::dynamics`] (world-frame spatial algebra, CRBA, RNEA), run on [`Expr`]s.
//!
//! Symbols: q (nq, named `q0…`) and v (nv, `v0…`), created by [`SymbolicModel::new`];
//! more (e.g. q̈, λ) with [`SymbolicModel::symbols`]. Floating-joint quaternions enter
//! unnormalized: the rotation is built as R(q̄/|q̄|) by a rational formula (no sqrt),
//! which is what the numeric stage computes after normalizing. Joint axes, origins,
//! masses and inertias are constants, so structural zeros fold away.

// Index loops over coordinate blocks mirror the numeric algorithms line by line.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Isometry3, Matrix3, Vector3};

use super::graph::{Expr, Graph};
use super::SymbolicError;
use crate::dynamics;
use crate::dynamics::Row;
use crate::model::{JointKind, Model};

/// A 3-vector of expressions.
pub type V3 = [Expr; 3];
/// A 3×3 matrix of expressions, row-major.
pub type M3 = [[Expr; 3]; 3];

/// A spatial motion (linear part first) of expressions, at the world origin.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Motion {
    lin: V3,
    ang: V3,
}

/// Spatial inertia at the world origin: mass, first moment h = m c, rotational inertia
/// about the origin I_O (world axes). Sums of these are composite inertias.
#[derive(Debug, Clone, Copy)]
struct Inertia {
    m: Expr,
    h: V3,
    io: M3,
}

fn vadd(g: &mut Graph, a: &V3, b: &V3) -> V3 {
    [g.add(a[0], b[0]), g.add(a[1], b[1]), g.add(a[2], b[2])]
}

fn vsub(g: &mut Graph, a: &V3, b: &V3) -> V3 {
    [g.sub(a[0], b[0]), g.sub(a[1], b[1]), g.sub(a[2], b[2])]
}

fn vscale(g: &mut Graph, a: &V3, s: Expr) -> V3 {
    [g.mul(a[0], s), g.mul(a[1], s), g.mul(a[2], s)]
}

fn dot(g: &mut Graph, a: &V3, b: &V3) -> Expr {
    let x = g.mul(a[0], b[0]);
    let y = g.mul(a[1], b[1]);
    let z = g.mul(a[2], b[2]);
    let s = g.add(x, y);
    g.add(s, z)
}

fn cross(g: &mut Graph, a: &V3, b: &V3) -> V3 {
    let c = |g: &mut Graph, i: usize, j: usize| {
        let l = g.mul(a[i], b[j]);
        let r = g.mul(a[j], b[i]);
        g.sub(l, r)
    };
    [c(g, 1, 2), c(g, 2, 0), c(g, 0, 1)]
}

fn mat_vec(g: &mut Graph, m: &M3, v: &V3) -> V3 {
    [dot(g, &m[0], v), dot(g, &m[1], v), dot(g, &m[2], v)]
}

fn mat_mul(g: &mut Graph, a: &M3, b: &M3) -> M3 {
    let mut out = [[g.zero(); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            let col = [b[0][j], b[1][j], b[2][j]];
            *x = dot(g, &a[i], &col);
        }
    }
    out
}

fn transpose(m: &M3) -> M3 {
    [
        [m[0][0], m[1][0], m[2][0]],
        [m[0][1], m[1][1], m[2][1]],
        [m[0][2], m[1][2], m[2][2]],
    ]
}

fn cvec(g: &mut Graph, v: &Vector3<f64>) -> V3 {
    [g.constant(v.x), g.constant(v.y), g.constant(v.z)]
}

fn cmat(g: &mut Graph, m: &Matrix3<f64>) -> M3 {
    let mut out = [[g.zero(); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = g.constant(m[(i, j)]);
        }
    }
    out
}

fn identity(g: &mut Graph) -> M3 {
    cmat(g, &Matrix3::identity())
}

/// R = c I + s [a]× + (1 − c) a aᵀ, with the diagonal entry of an exactly axis-aligned
/// axis written as 1 (c + (1 − c) = 1).
fn rodrigues(g: &mut Graph, axis: &Vector3<f64>, angle: Expr) -> M3 {
    let s = g.sin(angle);
    let c = g.cos(angle);
    let one = g.one();
    let t = g.sub(one, c);
    let k = dynamics::spatial::skew(axis);
    let mut out = [[g.zero(); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            let aa = axis[i] * axis[j];
            if i == j && aa == 1.0 {
                *x = one;
                continue;
            }
            let sk = g.scale(s, k[(i, j)]);
            let ta = g.scale(t, aa);
            let d = if i == j { c } else { g.zero() };
            let e = g.add(d, sk);
            *x = g.add(e, ta);
        }
    }
    out
}

/// The rotation of the unit quaternion (x, y, z, w)/|·| as a rational function of the
/// unnormalized components: R = I + (2/n²)(w[v]× + [v]×²), n² = x² + y² + z² + w².
fn quaternion_rotation(g: &mut Graph, x: Expr, y: Expr, z: Expr, w: Expr) -> M3 {
    let sq = |g: &mut Graph, a: Expr| g.mul(a, a);
    let (xx, yy, zz, ww) = (sq(g, x), sq(g, y), sq(g, z), sq(g, w));
    let n = g.sum(&[xx, yy, zz, ww]);
    let two = g.constant(2.0);
    let s = g.div(two, n);
    let p = |g: &mut Graph, a: Expr, b: Expr| g.mul(a, b);
    let (xy, xz, yz) = (p(g, x, y), p(g, x, z), p(g, y, z));
    let (xw, yw, zw) = (p(g, x, w), p(g, y, w), p(g, z, w));
    let one = g.one();
    let diag = |g: &mut Graph, a: Expr, b: Expr| {
        let t = g.add(a, b);
        let t = g.mul(s, t);
        g.sub(one, t)
    };
    let off = |g: &mut Graph, a: Expr, b: Expr, plus: bool| {
        let t = if plus { g.add(a, b) } else { g.sub(a, b) };
        g.mul(s, t)
    };
    [
        [diag(g, yy, zz), off(g, xy, zw, false), off(g, xz, yw, true)],
        [off(g, xy, zw, true), diag(g, xx, zz), off(g, yz, xw, false)],
        [off(g, xz, yw, false), off(g, yz, xw, true), diag(g, xx, yy)],
    ]
}

impl Motion {
    fn zero(g: &mut Graph) -> Motion {
        let z = g.zero();
        Motion {
            lin: [z; 3],
            ang: [z; 3],
        }
    }

    fn add(&self, g: &mut Graph, o: &Motion) -> Motion {
        Motion {
            lin: vadd(g, &self.lin, &o.lin),
            ang: vadd(g, &self.ang, &o.ang),
        }
    }

    fn scaled(&self, g: &mut Graph, s: Expr) -> Motion {
        Motion {
            lin: vscale(g, &self.lin, s),
            ang: vscale(g, &self.ang, s),
        }
    }

    /// self × m.
    fn cross(&self, g: &mut Graph, m: &Motion) -> Motion {
        let a = cross(g, &self.ang, &m.lin);
        let b = cross(g, &self.lin, &m.ang);
        Motion {
            lin: vadd(g, &a, &b),
            ang: cross(g, &self.ang, &m.ang),
        }
    }

    /// self ×* f, with f a force (lin, ang) stored in a Motion.
    fn cross_force(&self, g: &mut Graph, f: &Motion) -> Motion {
        let a = cross(g, &self.ang, &f.ang);
        let b = cross(g, &self.lin, &f.lin);
        Motion {
            lin: cross(g, &self.ang, &f.lin),
            ang: vadd(g, &a, &b),
        }
    }

    /// Power pairing with a force.
    fn dot(&self, g: &mut Graph, f: &Motion) -> Expr {
        let a = dot(g, &self.lin, &f.lin);
        let b = dot(g, &self.ang, &f.ang);
        g.add(a, b)
    }

    /// lin + ang × p.
    fn point_linear(&self, g: &mut Graph, p: &V3) -> V3 {
        let c = cross(g, &self.ang, p);
        vadd(g, &self.lin, &c)
    }
}

impl Inertia {
    fn add(&self, g: &mut Graph, o: &Inertia) -> Inertia {
        let mut io = self.io;
        for (i, row) in io.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = g.add(*x, o.io[i][j]);
            }
        }
        Inertia {
            m: g.add(self.m, o.m),
            h: vadd(g, &self.h, &o.h),
            io,
        }
    }

    /// The momentum of motion (v, ω): (m v − h × ω, I_O ω + h × v).
    fn times(&self, g: &mut Graph, m: &Motion) -> Motion {
        let mv = vscale(g, &m.lin, self.m);
        let hw = cross(g, &self.h, &m.ang);
        let iw = mat_vec(g, &self.io, &m.ang);
        let hv = cross(g, &self.h, &m.lin);
        Motion {
            lin: vsub(g, &mv, &hw),
            ang: vadd(g, &iw, &hv),
        }
    }
}

/// The model over symbols q and v, with the position and velocity stages built.
#[derive(Debug, Clone)]
pub struct SymbolicModel<'m> {
    model: &'m Model,
    graph: Graph,
    q: Vec<Expr>,
    v: Vec<Expr>,
    rot: Vec<M3>,
    pos: Vec<V3>,
    /// World motion subspace per velocity coordinate.
    subspace: Vec<Motion>,
    /// Joint velocity S v per body (zero for the root).
    joint_velocity: Vec<Motion>,
    velocity: Vec<Motion>,
    bias_acc: Vec<Motion>,
    inertia: Option<Vec<Inertia>>,
}

impl<'m> SymbolicModel<'m> {
    /// Builds q, v and the kinematics of every body. An error for an inconsistent model.
    pub fn new(model: &'m Model) -> Result<SymbolicModel<'m>, SymbolicError> {
        dynamics::validate_model(model).map_err(|e| SymbolicError::Model(e.to_string()))?;
        let mut g = Graph::new();
        let q: Vec<Expr> = (0..model.nq).map(|i| g.symbol(&format!("q{i}"))).collect();
        let v: Vec<Expr> = (0..model.nv).map(|i| g.symbol(&format!("v{i}"))).collect();
        let nb = model.bodies.len();
        let id = identity(&mut g);
        let zero3 = [g.zero(); 3];
        let mz = Motion::zero(&mut g);
        let mut rot = vec![id; nb];
        let mut pos = vec![zero3; nb];
        let mut subspace = vec![mz; model.nv];
        for j in &model.joints {
            let qj = &q[j.idx_q..j.idx_q + j.kind.nq()];
            let (rj, pj): (M3, V3) = match &j.kind {
                JointKind::Revolute { axis } => (rodrigues(&mut g, axis, qj[0]), zero3),
                JointKind::Prismatic { axis } => {
                    let a = cvec(&mut g, axis);
                    (id, vscale(&mut g, &a, qj[0]))
                }
                JointKind::Planar { normal, u, w } => {
                    let uu = cvec(&mut g, u);
                    let ww = cvec(&mut g, w);
                    let a = vscale(&mut g, &uu, qj[0]);
                    let b = vscale(&mut g, &ww, qj[1]);
                    (rodrigues(&mut g, normal, qj[2]), vadd(&mut g, &a, &b))
                }
                JointKind::Floating => (
                    quaternion_rotation(&mut g, qj[3], qj[4], qj[5], qj[6]),
                    [qj[0], qj[1], qj[2]],
                ),
            };
            let (ro, po) = placement(&mut g, &j.origin);
            let rl = mat_mul(&mut g, &ro, &rj);
            let t = mat_vec(&mut g, &ro, &pj);
            let pl = vadd(&mut g, &t, &po);
            let rw = mat_mul(&mut g, &rot[j.parent], &rl);
            let t = mat_vec(&mut g, &rot[j.parent], &pl);
            let pw = vadd(&mut g, &t, &pos[j.parent]);
            for k in 0..j.kind.nv() {
                let s = local_subspace(&j.kind, k);
                let sa = cvec(&mut g, &s.1);
                let sl = cvec(&mut g, &s.0);
                let ang = mat_vec(&mut g, &rw, &sa);
                let lin0 = mat_vec(&mut g, &rw, &sl);
                let pa = cross(&mut g, &pw, &ang);
                let lin = vadd(&mut g, &lin0, &pa);
                subspace[j.idx_v + k] = Motion { lin, ang };
            }
            rot[j.body] = rw;
            pos[j.body] = pw;
        }
        let mut joint_velocity = vec![mz; nb];
        let mut velocity = vec![mz; nb];
        let mut bias_acc = vec![mz; nb];
        for j in &model.joints {
            let mut vj = mz;
            for k in j.idx_v..j.idx_v + j.kind.nv() {
                let t = subspace[k].scaled(&mut g, v[k]);
                vj = vj.add(&mut g, &t);
            }
            let vb = velocity[j.parent].add(&mut g, &vj);
            let c = vb.cross(&mut g, &vj);
            bias_acc[j.body] = bias_acc[j.parent].add(&mut g, &c);
            velocity[j.body] = vb;
            joint_velocity[j.body] = vj;
        }
        Ok(SymbolicModel {
            model,
            graph: g,
            q,
            v,
            rot,
            pos,
            subspace,
            joint_velocity,
            velocity,
            bias_acc,
            inertia: None,
        })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        self.model
    }

    /// The graph holding every expression.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// The graph, for building more expressions.
    pub fn graph_mut(&mut self) -> &mut Graph {
        &mut self.graph
    }

    /// The configuration symbols (nq).
    pub fn q(&self) -> &[Expr] {
        &self.q
    }

    /// The velocity symbols (nv).
    pub fn v(&self) -> &[Expr] {
        &self.v
    }

    /// `n` new symbols named `<prefix>0…`.
    pub fn symbols(&mut self, prefix: &str, n: usize) -> Vec<Expr> {
        (0..n)
            .map(|i| self.graph.symbol(&format!("{prefix}{i}")))
            .collect()
    }

    /// World rotation (row-major) and position of body `body`.
    pub fn body_placement(&self, body: usize) -> Result<(M3, V3), SymbolicError> {
        match (self.rot.get(body), self.pos.get(body)) {
            (Some(r), Some(p)) => Ok((*r, *p)),
            _ => Err(SymbolicError::Model(format!("no body {body}"))),
        }
    }

    fn frame(&self, frame: usize) -> Result<&crate::model::Frame, SymbolicError> {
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

    /// M = R(frame)·R₀ᵀ and A(M) = ½(tr M·I − M), as [`dynamics::orientation_rate_map`].
    fn orientation_parts(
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
        let mut joint = self.model.bodies[body].parent_joint;
        while let Some(j) = joint {
            let jt = &self.model.joints[j];
            for k in jt.idx_v..jt.idx_v + jt.kind.nv() {
                cols[k] = self.subspace[k].point_linear(&mut self.graph, &p);
            }
            joint = self.model.bodies[jt.parent].parent_joint;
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

    fn inertias(&mut self) -> Vec<Inertia> {
        if let Some(i) = &self.inertia {
            return i.clone();
        }
        let g = &mut self.graph;
        let mut out = Vec::with_capacity(self.model.bodies.len());
        for (b, body) in self.model.bodies.iter().enumerate() {
            let (r, p) = (&self.rot[b], &self.pos[b]);
            let com = cvec(g, &body.com);
            let rc = mat_vec(g, r, &com);
            let c = vadd(g, &rc, p);
            let m = g.constant(body.mass);
            let h = vscale(g, &c, m);
            let ic = cmat(g, &body.inertia);
            let t = mat_mul(g, r, &ic);
            let icw = mat_mul(g, &t, &transpose(r));
            // I_O = I_c + m (|c|² I − c cᵀ) = I_c + |c|²·m I − h cᵀ
            let cc = dot(g, &c, &c);
            let mcc = g.mul(m, cc);
            let mut io = icw;
            for i in 0..3 {
                for j in 0..3 {
                    let hc = g.mul(h[i], c[j]);
                    let base = if i == j {
                        g.add(icw[i][j], mcc)
                    } else {
                        icw[i][j]
                    };
                    io[i][j] = g.sub(base, hc);
                }
            }
            out.push(Inertia { m, h, io });
        }
        self.inertia = Some(out.clone());
        out
    }

    /// H(q) (nv × nv, row-major rows) by the composite-rigid-body algorithm; entries
    /// between coordinates on different branches are the constant 0.
    pub fn mass_matrix(&mut self) -> Vec<Vec<Expr>> {
        let inertia = self.inertias();
        let model = self.model;
        let g = &mut self.graph;
        let mut comp = inertia;
        for (i, j) in model.joints.iter().enumerate().rev() {
            let child = comp[i + 1];
            comp[j.parent] = comp[j.parent].add(g, &child);
        }
        let z = g.zero();
        let mut h = vec![vec![z; model.nv]; model.nv];
        for (i, j) in model.joints.iter().enumerate() {
            for k in j.idx_v..j.idx_v + j.kind.nv() {
                let f = comp[i + 1].times(g, &self.subspace[k]);
                let mut anc = Some(i);
                while let Some(a) = anc {
                    let ja = &model.joints[a];
                    for l in ja.idx_v..ja.idx_v + ja.kind.nv() {
                        let e = self.subspace[l].dot(g, &f);
                        h[l][k] = e;
                        h[k][l] = e;
                    }
                    anc = model.bodies[ja.parent].parent_joint;
                }
            }
        }
        h
    }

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
                for k in j.idx_v..j.idx_v + j.kind.nv() {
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
            for k in j.idx_v..j.idx_v + j.kind.nv() {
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

    /// Joint damping torque −d·v (as [`dynamics::joint_damping_torque`]).
    pub fn damping_torque(&mut self) -> Vec<Expr> {
        let g = &mut self.graph;
        let z = g.zero();
        let mut out = vec![z; self.model.nv];
        for j in &self.model.joints {
            for k in j.idx_v..j.idx_v + j.kind.nv() {
                out[k] = g.scale(self.v[k], -j.damping);
            }
        }
        out
    }

    fn check_row(&self, row: &Row) -> Result<(), SymbolicError> {
        let (nq, nv, nf) = (self.model.nq, self.model.nv, self.model.frames.len());
        let ok = match row {
            Row::Point { frame, axis, .. } | Row::Orientation { frame, axis, .. } => {
                *frame < nf && *axis < 3
            }
            Row::Relative {
                frame, other, axis, ..
            } => *frame < nf && *other < nf && *axis < 3,
            Row::Coordinate {
                v_index, q_index, ..
            } => *v_index < nv && *q_index < nq,
            Row::Mimic {
                q_joint,
                v_joint,
                q_source,
                v_source,
                ..
            } => *q_joint < nq && *q_source < nq && *v_joint < nv && *v_source < nv,
        };
        if ok {
            Ok(())
        } else {
            Err(SymbolicError::Model(format!(
                "constraint row {row:?} refers to a missing frame, axis or coordinate"
            )))
        }
    }

    /// h(q), one entry per row (as [`crate::dynamics::RobotPlant`]).
    pub fn constraint_residual(&mut self, rows: &[Row]) -> Result<Vec<Expr>, SymbolicError> {
        let mut out = Vec::with_capacity(rows.len());
        for row in rows {
            self.check_row(row)?;
            let e = match row {
                Row::Point {
                    frame,
                    point,
                    axis,
                    target,
                } => {
                    let p = self.frame_point(*frame, point)?;
                    let t = self.graph.constant(*target);
                    self.graph.sub(p[*axis], t)
                }
                Row::Relative {
                    frame,
                    point,
                    other,
                    other_point,
                    axis,
                    target,
                } => {
                    let a = self.frame_point(*frame, point)?;
                    let b = self.frame_point(*other, other_point)?;
                    let d = self.graph.sub(a[*axis], b[*axis]);
                    let t = self.graph.constant(*target);
                    self.graph.sub(d, t)
                }
                Row::Orientation {
                    frame,
                    axis,
                    reference,
                    target,
                } => {
                    let (m, _) = self.orientation_parts(*frame, reference)?;
                    let e = skew_part(&mut self.graph, &m, *axis);
                    let t = self.graph.constant(*target);
                    self.graph.sub(e, t)
                }
                Row::Coordinate {
                    q_index, target, ..
                } => {
                    let t = self.graph.constant(*target);
                    self.graph.sub(self.q[*q_index], t)
                }
                Row::Mimic {
                    q_joint,
                    q_source,
                    multiplier,
                    offset,
                    ..
                } => {
                    let ms = self.graph.scale(self.q[*q_source], *multiplier);
                    let d = self.graph.sub(self.q[*q_joint], ms);
                    let o = self.graph.constant(*offset);
                    self.graph.sub(d, o)
                }
            };
            out.push(e);
        }
        Ok(out)
    }

    /// J(q) (rows × nv) with respect to the velocity coordinates.
    pub fn constraint_jacobian(&mut self, rows: &[Row]) -> Result<Vec<Vec<Expr>>, SymbolicError> {
        let nv = self.model.nv;
        let mut out = Vec::with_capacity(rows.len());
        for row in rows {
            self.check_row(row)?;
            let z = self.graph.zero();
            let mut r = vec![z; nv];
            match row {
                Row::Point {
                    frame, point, axis, ..
                } => {
                    let cols = self.point_jacobian(*frame, point)?;
                    for (x, c) in r.iter_mut().zip(&cols) {
                        *x = c[*axis];
                    }
                }
                Row::Relative {
                    frame,
                    point,
                    other,
                    other_point,
                    axis,
                    ..
                } => {
                    let a = self.point_jacobian(*frame, point)?;
                    let b = self.point_jacobian(*other, other_point)?;
                    for (k, x) in r.iter_mut().enumerate() {
                        *x = self.graph.sub(a[k][*axis], b[k][*axis]);
                    }
                }
                Row::Orientation {
                    frame,
                    axis,
                    reference,
                    ..
                } => {
                    let (_, a) = self.orientation_parts(*frame, reference)?;
                    let body = self.frame(*frame)?.body;
                    let mut joint = self.model.bodies[body].parent_joint;
                    while let Some(j) = joint {
                        let jt = &self.model.joints[j];
                        for k in jt.idx_v..jt.idx_v + jt.kind.nv() {
                            r[k] = dot(&mut self.graph, &a[*axis], &self.subspace[k].ang);
                        }
                        joint = self.model.bodies[jt.parent].parent_joint;
                    }
                }
                Row::Coordinate { v_index, .. } => r[*v_index] = self.graph.one(),
                Row::Mimic {
                    v_joint,
                    v_source,
                    multiplier,
                    ..
                } => {
                    let mut dense = vec![0.0; nv];
                    dense[*v_joint] += 1.0;
                    dense[*v_source] -= multiplier;
                    for (x, d) in r.iter_mut().zip(dense) {
                        *x = self.graph.constant(d);
                    }
                }
            }
            out.push(r);
        }
        Ok(out)
    }

    /// J̇(q, v) v, one entry per row.
    pub fn constraint_jdot_v(&mut self, rows: &[Row]) -> Result<Vec<Expr>, SymbolicError> {
        let mut out = Vec::with_capacity(rows.len());
        for row in rows {
            self.check_row(row)?;
            let e = match row {
                Row::Point {
                    frame, point, axis, ..
                } => self.point_jdot_v(*frame, point)?[*axis],
                Row::Relative {
                    frame,
                    point,
                    other,
                    other_point,
                    axis,
                    ..
                } => {
                    let a = self.point_jdot_v(*frame, point)?;
                    let b = self.point_jdot_v(*other, other_point)?;
                    self.graph.sub(a[*axis], b[*axis])
                }
                Row::Orientation {
                    frame,
                    axis,
                    reference,
                    ..
                } => {
                    // d/dt (A ω) with q̈ = 0: Ȧ ω + A J̇_ω v, where Ṁ = [ω]× M.
                    let (m, a) = self.orientation_parts(*frame, reference)?;
                    let body = self.frame(*frame)?.body;
                    let w = self.velocity[body].ang;
                    let alpha = self.bias_acc[body].ang;
                    let g = &mut self.graph;
                    let cols: Vec<V3> = (0..3)
                        .map(|j| cross(g, &w, &[m[0][j], m[1][j], m[2][j]]))
                        .collect();
                    let mdot = [
                        [cols[0][0], cols[1][0], cols[2][0]],
                        [cols[0][1], cols[1][1], cols[2][1]],
                        [cols[0][2], cols[1][2], cols[2][2]],
                    ];
                    let adot = rate_map(g, &mdot);
                    let x = dot(g, &adot[*axis], &w);
                    let y = dot(g, &a[*axis], &alpha);
                    g.add(x, y)
                }
                Row::Coordinate { .. } | Row::Mimic { .. } => self.graph.zero(),
            };
            out.push(e);
        }
        Ok(out)
    }
}

/// ½ vee(M − Mᵀ), component `axis` (as [`dynamics::orientation_residual`]).
fn skew_part(g: &mut Graph, m: &M3, axis: usize) -> Expr {
    let (i, j) = [(2, 1), (0, 2), (1, 0)][axis];
    let d = g.sub(m[i][j], m[j][i]);
    g.scale(d, 0.5)
}

/// ½(tr M·I − M).
fn rate_map(g: &mut Graph, m: &M3) -> M3 {
    let tr = g.sum(&[m[0][0], m[1][1], m[2][2]]);
    let mut out = [[g.zero(); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            let e = if i == j {
                g.sub(tr, m[i][j])
            } else {
                g.neg(m[i][j])
            };
            *x = g.scale(e, 0.5);
        }
    }
    out
}

/// A constant isometry as (R row-major, p).
fn placement(g: &mut Graph, m: &Isometry3<f64>) -> (M3, V3) {
    let r = m.rotation.to_rotation_matrix();
    (cmat(g, r.matrix()), cvec(g, &m.translation.vector))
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
