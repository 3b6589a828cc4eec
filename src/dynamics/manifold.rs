//! The constraint manifold h(q) = 0 of a [`RobotPlant`]: putting a state back on it
//! (Gauss–Newton on h, the minimum-norm velocity correction), its residual, and moving a
//! row's target (a contact that is not where the design assumed it).
//!
//! The pseudoinverses are [`crate::linalg::pinv_absolute`]'s (one-sided Jacobi): J is rank
//! deficient exactly when rows are redundant, where nalgebra's SVD is not reliable.

use nalgebra::DVector;

use super::plant::ConstrainedPlant;
use super::robot::{RobotPlant, Row};
use crate::linalg::pinv_absolute;

/// ‖h‖ at or below which a state is on the manifold (m or rad), and the singular values of
/// J at or below which a direction counts as not moving h (a Gauss–Newton step leaves it).
pub(crate) const PROJECTION_TOLERANCE: f64 = 1e-12;

/// Gauss–Newton steps before [`RobotPlant::project_position`] gives up.
const PROJECTION_STEPS: usize = 20;

impl RobotPlant<'_> {
    /// ‖h(q)‖₂, the constraint residual (m or rad).
    pub fn residual(&self, q: &DVector<f64>) -> f64 {
        self.constraint(q).norm()
    }

    /// Moves the target of constraint row `row` by `delta` (m, or rad for a joint or
    /// weld-rotation row): the contact is `delta` away from where the design assumed it.
    /// Mimic rows move their offset. Nothing for a row that does not exist.
    pub(crate) fn offset_row(&mut self, row: usize, delta: f64) {
        if let Some(r) = self.rows.get_mut(row) {
            match r {
                Row::Point { target, .. }
                | Row::Relative { target, .. }
                | Row::Orientation { target, .. }
                | Row::Coordinate { target, .. } => *target += delta,
                Row::Mimic { offset, .. } => *offset += delta,
            }
        }
    }

    /// Puts (q, v) back on the constraint manifold: Gauss–Newton on h(q) = 0
    /// ([`RobotPlant::project_position`]), then v minus its minimum-norm correction
    /// J⁺ J v onto the null space of J. `None` when the positions do not converge.
    pub fn project(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
    ) -> Option<(DVector<f64>, DVector<f64>)> {
        let q = self.project_position(q, None)?;
        let j = self.constraint_jacobian(&q);
        let jv = &j * v;
        let pinv = pinv_absolute(&j, PROJECTION_TOLERANCE);
        Some((q, v - pinv * jv))
    }

    /// Gauss–Newton on h(q) = 0 from `q` (minimum-norm steps), with coordinate `fixed` (a
    /// velocity index of a 1-DoF joint) kept where it is when given. `None` when it does
    /// not converge to ‖h‖ ≤ [`PROJECTION_TOLERANCE`] in 20 steps (no posture on the
    /// manifold with that coordinate).
    pub fn project_position(&self, q: &DVector<f64>, fixed: Option<usize>) -> Option<DVector<f64>> {
        let mut q = q.clone();
        for _ in 0..PROJECTION_STEPS {
            let h = self.constraint(&q);
            if !h.iter().all(|x| x.is_finite()) {
                return None;
            }
            if h.norm() <= PROJECTION_TOLERANCE {
                return Some(q);
            }
            let mut j = self.constraint_jacobian(&q);
            if let Some(c) = fixed {
                if c < j.ncols() {
                    j.column_mut(c).fill(0.0);
                }
            }
            let step = -(pinv_absolute(&j, PROJECTION_TOLERANCE) * h);
            q = super::integrate(self.model, &q, &step, 1.0).ok()?;
        }
        (self.residual(&q) <= PROJECTION_TOLERANCE).then_some(q)
    }
}
