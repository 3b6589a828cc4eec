//! A serializable dump of every dynamics quantity at one state, with the keys of the
//! Pinocchio reference files (for `hinfgen dynamics --json`).

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector, Matrix3, Matrix3xX, Vector3};
use serde::Serialize;

use super::forces::joint_damping_torque;
use super::workspace::{check_len, Workspace};
use super::DynamicsError;
use crate::model::Model;

/// Kinematics of one frame (URDF link), world axes, SI units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameSnapshot {
    /// Link origin in world coordinates (m).
    pub position: [f64; 3],
    /// Link axes in world axes, row-major rotation matrix.
    pub rotation: Vec<Vec<f64>>,
    /// Linear Jacobian of the link origin (3 × nv, world axes, row-major).
    pub jacobian_linear: Vec<Vec<f64>>,
    /// Classical acceleration of the link origin at q̈ = 0 (m/s², world axes).
    pub jdot_v_linear: [f64; 3],
}

/// Every dynamics quantity at (q, v, τ, a). Vectors are in hinfgen's coordinate order
/// (`coordinates`, from [`Model::coordinate_names`]; `q` has nq entries, joint by joint
/// as documented on [`crate::model::JointKind`]). Matrices are row-major. Pinocchio-named
/// quantities exclude joint damping, which is reported alone in `joint_damping_torque`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DynamicsSnapshot {
    /// Names of the velocity coordinates, in order.
    pub coordinates: Vec<String>,
    /// Gravity used (m/s², world axes).
    pub gravity: [f64; 3],
    /// Configuration (nq).
    pub q: Vec<f64>,
    /// Velocity (nv).
    pub v: Vec<f64>,
    /// Generalized force used for `forward_dynamics` (nv).
    pub tau: Vec<f64>,
    /// Acceleration used for `inverse_dynamics` (nv).
    pub a: Vec<f64>,
    /// H(q) (nv × nv).
    pub mass_matrix: Vec<Vec<f64>>,
    /// C(q, v) v + g(q) (nv).
    pub nonlinear_effects: Vec<f64>,
    /// g(q) (nv).
    pub gravity_torque: Vec<f64>,
    /// H⁻¹ (τ − C v − g) (nv); `null` when H is not positive definite.
    pub forward_dynamics: Option<Vec<f64>>,
    /// H a + C v + g (nv).
    pub inverse_dynamics: Vec<f64>,
    /// −d·v (nv).
    pub joint_damping_torque: Vec<f64>,
    /// Every frame by link name.
    pub frames: BTreeMap<String, FrameSnapshot>,
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn rows3(m: &Matrix3xX<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn rot_rows(m: &Matrix3<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Evaluates every quantity of [`DynamicsSnapshot`] at configuration q (nq), velocity v
/// (nv), generalized force τ (nv), acceleration a (nv) and gravity (world axes, m/s²).
pub fn snapshot(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
    a: &DVector<f64>,
    gravity: &Vector3<f64>,
) -> Result<DynamicsSnapshot, DynamicsError> {
    check_len("tau", tau, model.nv)?;
    let mut ws = Workspace::new(model)?;
    let mass_matrix = rows(ws.mass_matrix(model, q)?);
    let nonlinear_effects = ws
        .nonlinear_effects(model, q, v, gravity)?
        .as_slice()
        .to_vec();
    let gravity_torque = ws.gravity_torque(model, q, gravity)?.as_slice().to_vec();
    let inverse_dynamics = ws
        .inverse_dynamics(model, q, v, a, gravity)?
        .as_slice()
        .to_vec();
    let forward_dynamics = match ws.forward_dynamics(model, q, v, tau, gravity) {
        Ok(x) => Some(x.as_slice().to_vec()),
        Err(DynamicsError::SingularMassMatrix | DynamicsError::MasslessJoint { .. }) => None,
        Err(e) => return Err(e),
    };
    let joint_damping_torque = joint_damping_torque(model, v)?.as_slice().to_vec();
    ws.forward_kinematics_velocity(model, q, v)?;
    let mut frames = BTreeMap::new();
    let zero = Vector3::zeros();
    for (i, f) in model.frames.iter().enumerate() {
        let placement = ws.frame_placement(model, i)?;
        frames.insert(
            f.name.clone(),
            FrameSnapshot {
                position: arr(&placement.translation.vector),
                rotation: rot_rows(&ws.frame_rotation(model, i)?),
                jacobian_linear: rows3(&ws.frame_jacobian_linear(model, i, &zero)?),
                jdot_v_linear: arr(&ws.frame_jdot_v_linear(model, i, &zero)?),
            },
        );
    }
    Ok(DynamicsSnapshot {
        coordinates: model.coordinate_names(),
        gravity: arr(gravity),
        q: q.as_slice().to_vec(),
        v: v.as_slice().to_vec(),
        tau: tau.as_slice().to_vec(),
        a: a.as_slice().to_vec(),
        mass_matrix,
        nonlinear_effects,
        gravity_torque,
        forward_dynamics,
        inverse_dynamics,
        joint_damping_torque,
        frames,
    })
}
