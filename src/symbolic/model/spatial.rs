//! Spatial algebra over expressions: 3-vectors and 3×3 matrices of [`Expr`]s, motions
//! and inertias at the world origin, rotations (Rodrigues, unnormalized quaternions) and
//! the orientation residual's parts, as [`crate::dynamics::spatial`] does with numbers.

use nalgebra::{Isometry3, Matrix3, Vector3};

use crate::dynamics;
use crate::symbolic::graph::{Expr, Graph};

/// A 3-vector of expressions.
pub type V3 = [Expr; 3];
/// A 3×3 matrix of expressions, row-major.
pub type M3 = [[Expr; 3]; 3];

/// A spatial motion (linear part first) of expressions, at the world origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Motion {
    pub(super) lin: V3,
    pub(super) ang: V3,
}

/// Spatial inertia at the world origin: mass, first moment h = m c, rotational inertia
/// about the origin I_O (world axes). Sums of these are composite inertias.
#[derive(Debug, Clone, Copy)]
pub(super) struct Inertia {
    pub(super) m: Expr,
    pub(super) h: V3,
    pub(super) io: M3,
}

pub(super) fn vadd(g: &mut Graph, a: &V3, b: &V3) -> V3 {
    [g.add(a[0], b[0]), g.add(a[1], b[1]), g.add(a[2], b[2])]
}

pub(super) fn vsub(g: &mut Graph, a: &V3, b: &V3) -> V3 {
    [g.sub(a[0], b[0]), g.sub(a[1], b[1]), g.sub(a[2], b[2])]
}

pub(super) fn vscale(g: &mut Graph, a: &V3, s: Expr) -> V3 {
    [g.mul(a[0], s), g.mul(a[1], s), g.mul(a[2], s)]
}

pub(super) fn dot(g: &mut Graph, a: &V3, b: &V3) -> Expr {
    let x = g.mul(a[0], b[0]);
    let y = g.mul(a[1], b[1]);
    let z = g.mul(a[2], b[2]);
    let s = g.add(x, y);
    g.add(s, z)
}

pub(super) fn cross(g: &mut Graph, a: &V3, b: &V3) -> V3 {
    let c = |g: &mut Graph, i: usize, j: usize| {
        let l = g.mul(a[i], b[j]);
        let r = g.mul(a[j], b[i]);
        g.sub(l, r)
    };
    [c(g, 1, 2), c(g, 2, 0), c(g, 0, 1)]
}

pub(super) fn mat_vec(g: &mut Graph, m: &M3, v: &V3) -> V3 {
    [dot(g, &m[0], v), dot(g, &m[1], v), dot(g, &m[2], v)]
}

pub(super) fn mat_mul(g: &mut Graph, a: &M3, b: &M3) -> M3 {
    let mut out = [[g.zero(); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            let col = [b[0][j], b[1][j], b[2][j]];
            *x = dot(g, &a[i], &col);
        }
    }
    out
}

pub(super) fn transpose(m: &M3) -> M3 {
    [
        [m[0][0], m[1][0], m[2][0]],
        [m[0][1], m[1][1], m[2][1]],
        [m[0][2], m[1][2], m[2][2]],
    ]
}

pub(super) fn cvec(g: &mut Graph, v: &Vector3<f64>) -> V3 {
    [g.constant(v.x), g.constant(v.y), g.constant(v.z)]
}

pub(super) fn cmat(g: &mut Graph, m: &Matrix3<f64>) -> M3 {
    let mut out = [[g.zero(); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = g.constant(m[(i, j)]);
        }
    }
    out
}

pub(super) fn identity(g: &mut Graph) -> M3 {
    cmat(g, &Matrix3::identity())
}

/// R = c I + s [a]× + (1 − c) a aᵀ, with the diagonal entry of an exactly axis-aligned
/// axis written as 1 (c + (1 − c) = 1).
pub(super) fn rodrigues(g: &mut Graph, axis: &Vector3<f64>, angle: Expr) -> M3 {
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
pub(super) fn quaternion_rotation(g: &mut Graph, x: Expr, y: Expr, z: Expr, w: Expr) -> M3 {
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
    pub(super) fn zero(g: &mut Graph) -> Motion {
        let z = g.zero();
        Motion {
            lin: [z; 3],
            ang: [z; 3],
        }
    }

    pub(super) fn add(&self, g: &mut Graph, o: &Motion) -> Motion {
        Motion {
            lin: vadd(g, &self.lin, &o.lin),
            ang: vadd(g, &self.ang, &o.ang),
        }
    }

    pub(super) fn scaled(&self, g: &mut Graph, s: Expr) -> Motion {
        Motion {
            lin: vscale(g, &self.lin, s),
            ang: vscale(g, &self.ang, s),
        }
    }

    /// self × m.
    pub(super) fn cross(&self, g: &mut Graph, m: &Motion) -> Motion {
        let a = cross(g, &self.ang, &m.lin);
        let b = cross(g, &self.lin, &m.ang);
        Motion {
            lin: vadd(g, &a, &b),
            ang: cross(g, &self.ang, &m.ang),
        }
    }

    /// self ×* f, with f a force (lin, ang) stored in a Motion.
    pub(super) fn cross_force(&self, g: &mut Graph, f: &Motion) -> Motion {
        let a = cross(g, &self.ang, &f.ang);
        let b = cross(g, &self.lin, &f.lin);
        Motion {
            lin: cross(g, &self.ang, &f.lin),
            ang: vadd(g, &a, &b),
        }
    }

    /// Power pairing with a force.
    pub(super) fn dot(&self, g: &mut Graph, f: &Motion) -> Expr {
        let a = dot(g, &self.lin, &f.lin);
        let b = dot(g, &self.ang, &f.ang);
        g.add(a, b)
    }

    /// lin + ang × p.
    pub(super) fn point_linear(&self, g: &mut Graph, p: &V3) -> V3 {
        let c = cross(g, &self.ang, p);
        vadd(g, &self.lin, &c)
    }
}

impl Inertia {
    pub(super) fn add(&self, g: &mut Graph, o: &Inertia) -> Inertia {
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
    pub(super) fn times(&self, g: &mut Graph, m: &Motion) -> Motion {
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

/// ½ vee(M − Mᵀ), component `axis` (as [`dynamics::orientation_residual`]).
pub(super) fn skew_part(g: &mut Graph, m: &M3, axis: usize) -> Expr {
    let (i, j) = [(2, 1), (0, 2), (1, 0)][axis];
    let d = g.sub(m[i][j], m[j][i]);
    g.scale(d, 0.5)
}

/// ½(tr M·I − M).
pub(super) fn rate_map(g: &mut Graph, m: &M3) -> M3 {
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
pub(super) fn placement(g: &mut Graph, m: &Isometry3<f64>) -> (M3, V3) {
    let r = m.rotation.to_rotation_matrix();
    (cmat(g, r.matrix()), cvec(g, &m.translation.vector))
}
