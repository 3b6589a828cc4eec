//! The mass matrix H(q) over symbols by the composite-rigid-body algorithm, as
//! [`crate::dynamics::crba`] computes it with numbers.

// Index loops over the 3×3 blocks mirror the numeric algorithm line by line.
#![allow(clippy::needless_range_loop)]

use super::kinematics::{dofs, support};
use super::spatial::{cmat, cvec, dot, mat_mul, mat_vec, transpose, vadd, vscale, Inertia};
use super::SymbolicModel;
use crate::symbolic::graph::Expr;

impl SymbolicModel<'_> {
    /// Every body's spatial inertia at the world origin (built once, then cached).
    pub(super) fn inertias(&mut self) -> Vec<Inertia> {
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
            for k in dofs(j) {
                let f = comp[i + 1].times(g, &self.subspace[k]);
                for l in support(model, j.body) {
                    let e = self.subspace[l].dot(g, &f);
                    h[l][k] = e;
                    h[k][l] = e;
                }
            }
        }
        h
    }
}
