//! Generalized forces that are not part of the rigid-body (Pinocchio) quantities: joint
//! damping and disturbances.

use nalgebra::{DVector, Matrix3xX, Vector3};

use super::workspace::{check_len, Workspace};
use super::DynamicsError;
use crate::model::Model;

/// Viscous joint friction τ_f = −d·v (N·m or N per velocity coordinate) with d each
/// joint's URDF `<dynamics damping>`; a planar or floating joint applies its d to each of
/// its velocity coordinates. Kept apart from every Pinocchio-named quantity (Pinocchio
/// ignores damping): add it to τ before forward dynamics.
pub fn joint_damping_torque(
    model: &Model,
    v: &DVector<f64>,
) -> Result<DVector<f64>, DynamicsError> {
    check_len("v", v, model.nv)?;
    let mut out = DVector::zeros(model.nv);
    for j in &model.joints {
        for k in j.idx_v..(j.idx_v + j.kind.nv()).min(model.nv) {
            out[k] = -j.damping * v[k];
        }
    }
    Ok(out)
}

/// The generalized force (nv) of a pure force on one velocity coordinate: `magnitude`
/// (N·m or N) on coordinate `coordinate`, zero elsewhere.
pub fn coordinate_force(
    model: &Model,
    coordinate: usize,
    magnitude: f64,
) -> Result<DVector<f64>, DynamicsError> {
    if coordinate >= model.nv {
        return Err(DynamicsError::UnknownCoordinate(coordinate));
    }
    let mut out = DVector::zeros(model.nv);
    out[coordinate] = magnitude;
    Ok(out)
}

impl Workspace {
    /// The generalized force Jᵀ f (nv) of a force `force` (N, world axes) applied at the
    /// point with coordinates `point` (m) in frame `frame`, with J the point's linear
    /// Jacobian at the last kinematics pass. `jacobian` is scratch space (3 × nv).
    pub(crate) fn point_force_generalized_into(
        &self,
        model: &Model,
        frame: usize,
        point: &Vector3<f64>,
        force: &Vector3<f64>,
        jacobian: &mut Matrix3xX<f64>,
        out: &mut DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.frame_jacobian_linear_into(model, frame, point, jacobian)?;
        if out.len() != model.nv {
            *out = DVector::zeros(model.nv);
        }
        jacobian.tr_mul_to(force, out);
        Ok(())
    }

    /// [`Workspace::point_force_generalized_into`], allocating.
    pub fn point_force_generalized(
        &self,
        model: &Model,
        frame: usize,
        point: &Vector3<f64>,
        force: &Vector3<f64>,
    ) -> Result<DVector<f64>, DynamicsError> {
        let mut jac = Matrix3xX::zeros(model.nv);
        let mut out = DVector::zeros(model.nv);
        self.point_force_generalized_into(model, frame, point, force, &mut jac, &mut out)?;
        Ok(out)
    }
}
