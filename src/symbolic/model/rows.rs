//! The constraint rows of [`crate::dynamics::Row`] over symbols: h(q), J(q) and J̇v, as
//! [`crate::dynamics::RobotPlant`] computes them with numbers.

use nalgebra::Vector3;

use super::kinematics::support;
use super::spatial::{cross, dot, rate_map, skew_part, V3};
use super::SymbolicModel;
use crate::dynamics::robot::PointRow;
use crate::dynamics::Row;
use crate::symbolic::graph::Expr;
use crate::symbolic::SymbolicError;

impl SymbolicModel<'_> {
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

    /// `quantity` of each row, in order, each row checked first.
    fn per_row<T>(
        &mut self,
        rows: &[Row],
        quantity: fn(&mut Self, &Row) -> Result<T, SymbolicError>,
    ) -> Result<Vec<T>, SymbolicError> {
        rows.iter()
            .map(|row| {
                self.check_row(row)?;
                quantity(self, row)
            })
            .collect()
    }

    /// `quantity` (of a frame and a point on it) at a point row's point and, for a
    /// relative row, at its other point.
    fn at_points<T>(
        &mut self,
        p: &PointRow<'_>,
        quantity: fn(&mut Self, usize, &Vector3<f64>) -> Result<T, SymbolicError>,
    ) -> Result<(T, Option<T>), SymbolicError> {
        p.at(|frame, point| quantity(self, frame, point))
    }

    /// x − y, or x when there is no y.
    fn less(&mut self, x: Expr, y: Option<Expr>) -> Expr {
        match y {
            Some(y) => self.graph.sub(x, y),
            None => x,
        }
    }

    /// h(q), one entry per row (as [`crate::dynamics::RobotPlant`]).
    pub fn constraint_residual(&mut self, rows: &[Row]) -> Result<Vec<Expr>, SymbolicError> {
        self.per_row(rows, Self::row_residual)
    }

    fn row_residual(&mut self, row: &Row) -> Result<Expr, SymbolicError> {
        if let Some(p) = PointRow::of(row) {
            let (a, b) = self.at_points(&p, Self::frame_point)?;
            let d = self.less(a[p.axis], b.map(|b| b[p.axis]));
            let t = self.graph.constant(p.target);
            return Ok(self.graph.sub(d, t));
        }
        Ok(match row {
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
            Row::Point { .. } | Row::Relative { .. } => unreachable!("a point row"),
        })
    }

    /// J(q) (rows × nv) with respect to the velocity coordinates.
    pub fn constraint_jacobian(&mut self, rows: &[Row]) -> Result<Vec<Vec<Expr>>, SymbolicError> {
        self.per_row(rows, Self::row_jacobian)
    }

    fn row_jacobian(&mut self, row: &Row) -> Result<Vec<Expr>, SymbolicError> {
        let nv = self.model.nv;
        let z = self.graph.zero();
        let mut r = vec![z; nv];
        if let Some(p) = PointRow::of(row) {
            let (a, b) = self.at_points(&p, Self::point_jacobian)?;
            for (k, x) in r.iter_mut().enumerate() {
                *x = self.less(a[k][p.axis], b.as_ref().map(|b| b[k][p.axis]));
            }
            return Ok(r);
        }
        match row {
            Row::Orientation {
                frame,
                axis,
                reference,
                ..
            } => {
                let (_, a) = self.orientation_parts(*frame, reference)?;
                let body = self.frame(*frame)?.body;
                for k in support(self.model, body) {
                    r[k] = dot(&mut self.graph, &a[*axis], &self.subspace[k].ang);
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
            Row::Point { .. } | Row::Relative { .. } => unreachable!("a point row"),
        }
        Ok(r)
    }

    /// J̇(q, v) v, one entry per row.
    pub fn constraint_jdot_v(&mut self, rows: &[Row]) -> Result<Vec<Expr>, SymbolicError> {
        self.per_row(rows, Self::row_jdot_v)
    }

    fn row_jdot_v(&mut self, row: &Row) -> Result<Expr, SymbolicError> {
        if let Some(p) = PointRow::of(row) {
            let (a, b) = self.at_points(&p, Self::point_jdot_v)?;
            return Ok(self.less(a[p.axis], b.map(|b| b[p.axis])));
        }
        Ok(match row {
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
            Row::Point { .. } | Row::Relative { .. } => unreachable!("a point row"),
        })
    }
}
