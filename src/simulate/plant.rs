//! The nonlinear constrained plant: the URDF's rigid-body dynamics with the spec's
//! constraints held by a KKT solve, constraint drift held down by Baumgarte stabilization,
//! the spec's disturbances through their physical maps J_dᵀ, URDF joint damping, and the
//! torque clamped at the URDF effort limits.
//!
//! Equations (SI units, the model's coordinate order; v in the model's velocity
//! coordinates, see [`crate::dynamics`]):
//!
//! ```text
//! H(q) q̈ = S τ − c(q, v) − d·v + J_d(q)ᵀ w + f_load + J(q)ᵀ λ
//! J(q) q̈ + J̇v = −2α J(q) v − β² h(q)
//! ```
//!
//! The constraint rows h, their Jacobian J, J̇v and J_dᵀ come from
//! [`crate::dynamics::RobotPlant`] (the very rows the linearization uses), H and c
//! from CRBA and RNEA on a [`Workspace`], and the KKT solve is
//! [`crate::dynamics::constrained_forward_dynamics`].

use nalgebra::{DMatrix, DVector};

use super::SimError;
use crate::dynamics::ConstrainedPlant;
use crate::dynamics::{self, Workspace};
use crate::dynamics::{RobotPlant, Row};
use crate::model::Model;
use crate::spec::CheckedSpec;

/// Baumgarte gains of the constraint stabilization J q̈ + J̇v = −2α J v − β² h.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Baumgarte {
    /// Velocity gain α (1/s).
    pub alpha: f64,
    /// Position gain β (1/s).
    pub beta: f64,
}

impl Default for Baumgarte {
    /// α = β = 50 /s (the gains of the reference trajectories).
    fn default() -> Self {
        Baumgarte {
            alpha: 50.0,
            beta: 50.0,
        }
    }
}

/// The nonlinear plant of one simulation run (not shared between threads: each run builds
/// its own, which is cheap).
pub struct Plant<'m> {
    model: &'m Model,
    robot: RobotPlant<'m>,
    ws: Workspace,
    /// Constraint stabilization.
    pub baumgarte: Baumgarte,
    /// URDF effort limit of each actuated coordinate (N·m or N), +∞ when absent.
    pub effort_limits: Vec<f64>,
    /// A constant generalized force (n_v, N·m or N) the model does not know: an actuator
    /// bias or a payload (zero unless an experiment sets it).
    pub load: DVector<f64>,
    rhs: DVector<f64>,
}

impl<'m> Plant<'m> {
    /// The plant of `model` + `spec` with its constraint targets taken at `q0` (where the
    /// spec leaves them open), as the linearization builds them.
    ///
    /// # Errors
    /// [`SimError::Plant`] when the model is inconsistent or the kinematics fail at `q0`.
    pub fn new(
        model: &'m Model,
        spec: &CheckedSpec,
        q0: &DVector<f64>,
        baumgarte: Baumgarte,
    ) -> Result<Plant<'m>, SimError> {
        let robot = RobotPlant::new(model, spec, q0).map_err(|e| SimError::Plant(e.to_string()))?;
        let ws = Workspace::new(model).map_err(|e| SimError::Plant(e.to_string()))?;
        let effort_limits = robot
            .actuated
            .iter()
            .map(|&v| model.effort_limit(v).unwrap_or(f64::INFINITY))
            .collect();
        Ok(Plant {
            model,
            robot,
            ws,
            baumgarte,
            effort_limits,
            load: DVector::zeros(model.nv),
            rhs: DVector::zeros(model.nv),
        })
    }

    /// The model the plant is built from.
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// Number of velocity coordinates n_v.
    pub fn nv(&self) -> usize {
        self.model.nv
    }

    /// Number of disturbance channels n_w.
    pub fn nw(&self) -> usize {
        self.robot.nw()
    }

    /// The constraint rows (targets included), in the order of h.
    pub fn rows(&self) -> &[Row] {
        &self.robot.rows
    }

    /// Names of the constraint rows (`back_foot.z`, …).
    pub fn row_names(&self) -> &[String] {
        &self.robot.row_names
    }

    /// Moves the target of constraint row `row` by `delta` (m, or rad for a joint or
    /// weld-rotation row):
    /// the contact is `delta` away from where the design assumed it. Mimic rows move their
    /// offset.
    pub fn offset_row(&mut self, row: usize, delta: f64) {
        if let Some(r) = self.robot.rows.get_mut(row) {
            match r {
                Row::Point { target, .. }
                | Row::Relative { target, .. }
                | Row::Orientation { target, .. }
                | Row::Coordinate { target, .. } => *target += delta,
                Row::Mimic { offset, .. } => *offset += delta,
            }
        }
    }

    /// h(q) (m or rad per row).
    pub fn constraint(&self, q: &DVector<f64>) -> DVector<f64> {
        self.robot.constraint(q)
    }

    /// J(q) (n_c × n_v).
    pub fn constraint_jacobian(&self, q: &DVector<f64>) -> DMatrix<f64> {
        self.robot.constraint_jacobian(q)
    }

    /// ‖h(q)‖₂, the constraint residual (m or rad).
    pub fn residual(&self, q: &DVector<f64>) -> f64 {
        self.robot.constraint(q).norm()
    }

    /// The torque the actuators deliver for the commanded `tau`: clamped at ±effort
    /// limit, and whether any limit was reached.
    pub fn clamp(&self, tau: &mut [f64]) -> bool {
        let mut hit = false;
        for (t, &l) in tau.iter_mut().zip(&self.effort_limits) {
            if t.abs() >= l {
                hit = true;
                *t = t.clamp(-l, l);
            }
        }
        hit
    }

    /// q̈ (n_v) at (q, v) with actuator torques `tau` (n_u, already clamped) and
    /// disturbance `w` (n_w, the spec's units: N for a force, N·m or N for a joint).
    ///
    /// # Errors
    /// [`SimError::Dynamics`] when the KKT solve fails (a non-finite state, or a singular
    /// mass matrix): the run has failed.
    pub fn acceleration(
        &mut self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        tau: &[f64],
        w: &[f64],
    ) -> Result<DVector<f64>, SimError> {
        let derr = |e: dynamics::DynamicsError| SimError::Dynamics(e.to_string());
        let model = self.model;
        let nle = self
            .ws
            .nonlinear_effects(model, q, v, &self.robot.gravity)
            .map_err(derr)?;
        self.rhs.copy_from(nle);
        self.rhs.neg_mut();
        for joint in &model.joints {
            for k in joint.idx_v..joint.idx_v + joint.kind.nv() {
                self.rhs[k] -= joint.damping * v[k];
            }
        }
        for (k, &i) in self.robot.actuated.iter().enumerate() {
            self.rhs[i] += tau[k];
        }
        if self.load.iter().any(|&f| f != 0.0) {
            self.rhs += &self.load;
        }
        let h = self.robot.constraint(q);
        let (jac, jdv, jd) = self.robot.jacobians_at(q, v).map_err(derr)?;
        for (k, &wk) in w.iter().enumerate() {
            if wk != 0.0 {
                self.rhs.axpy(wk, &jd.column(k), 1.0);
            }
        }
        let Baumgarte { alpha, beta } = self.baumgarte;
        // one term added to J̇v, in this order: the committed figures are bit-for-bit this sum
        let jdv = jdv + ((&jac * v) * (2.0 * alpha) + h * (beta * beta));
        let (jac, jdv) = self.robot.independent_rows(jac, jdv);
        let mass = self.ws.mass_matrix(model, q).map_err(derr)?;
        let sol = dynamics::constrained_forward_dynamics(
            mass,
            &self.rhs,
            &jac,
            &jdv,
            self.robot.rank_tolerance,
        )
        .map_err(|e| derr(dynamics::name_massless(e, model, mass)))?;
        Ok(sol.qdd)
    }

    /// Puts (q, v) back on the constraint manifold: Gauss–Newton on h(q) = 0 (minimum-norm
    /// steps), then v projected onto the null space of J. Returns `None` when it does not
    /// converge to ‖h‖ ≤ 1e-12 in 20 steps.
    pub fn project(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
    ) -> Option<(DVector<f64>, DVector<f64>)> {
        let q = self.project_position(q, None)?;
        let j = self.robot.constraint_jacobian(&q);
        let jv = &j * v;
        let pinv = j.clone().pseudo_inverse(1e-12).ok()?;
        Some((q, v - pinv * jv))
    }

    /// Gauss–Newton on h(q) = 0 from `q`, with coordinate `fixed` (a velocity index of a
    /// 1-DoF joint) kept where it is when given. `None` when it does not converge to
    /// ‖h‖ ≤ 1e-12 in 20 steps (no posture on the manifold with that coordinate).
    pub fn project_position(&self, q: &DVector<f64>, fixed: Option<usize>) -> Option<DVector<f64>> {
        let mut q = q.clone();
        for _ in 0..20 {
            let h = self.robot.constraint(&q);
            if !h.iter().all(|x| x.is_finite()) {
                return None;
            }
            if h.norm() <= 1e-12 {
                return Some(q);
            }
            let mut j = self.robot.constraint_jacobian(&q);
            if let Some(c) = fixed {
                if c < j.ncols() {
                    j.column_mut(c).fill(0.0);
                }
            }
            let pinv = j.pseudo_inverse(1e-12).ok()?;
            let step = -(pinv * h);
            q = dynamics::integrate(self.model, &q, &step, 1.0).ok()?;
        }
        (self.robot.constraint(&q).norm() <= 1e-12).then_some(q)
    }
}

/// A copy of `model` with the masses and rotational inertias of `links` (URDF link names
/// of moving bodies; all bodies when empty) multiplied by `scale` (centres of mass kept).
///
/// # Errors
/// [`SimError::Options`] for a scale that is not positive and finite, or a link that is
/// not a body of the model (links welded to a body by a fixed joint are scaled with it).
pub fn scaled_model(model: &Model, scale: f64, links: &[String]) -> Result<Model, SimError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(SimError::Options(format!(
            "mass scale {scale} is not a positive number"
        )));
    }
    let mut out = model.clone();
    let bodies: Vec<usize> = if links.is_empty() {
        (0..out.bodies.len()).collect()
    } else {
        let mut b = Vec::new();
        for l in links {
            match model.frame_index(l) {
                Some(f) => b.push(model.frames[f].body),
                None => {
                    return Err(SimError::Options(format!(
                        "no link `{l}` in the model to scale"
                    )))
                }
            }
        }
        b.sort_unstable();
        b.dedup();
        b
    };
    for i in bodies {
        out.bodies[i].mass *= scale;
        out.bodies[i].inertia *= scale;
    }
    Ok(out)
}
