//! Per-joint kinematics: the joint transform M_J(q) and the joint motion subspace S,
//! both in the joint's child (body) frame.
//!
//! For every supported kind S is constant in the child frame (revolute, prismatic, and
//! planar and floating joints with *local* velocity coordinates), so the joint's own
//! velocity-product term S˙q̇ vanishes in that frame.

use nalgebra::{Isometry3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};

use super::spatial::Motion;
use super::DynamicsError;
use crate::model::{Joint, JointKind};

/// Smallest quaternion norm accepted before normalization.
pub(crate) const MIN_QUATERNION_NORM: f64 = 1e-12;

/// The unit quaternion stored in a floating joint's q block `(x, y, z, qx, qy, qz, qw)`,
/// normalized; an error when its norm is (nearly) zero or not finite.
pub(crate) fn floating_rotation(
    joint: &Joint,
    qj: &[f64],
) -> Result<UnitQuaternion<f64>, DynamicsError> {
    let raw = Quaternion::new(qj[6], qj[3], qj[4], qj[5]);
    let norm = raw.norm();
    if !(norm.is_finite() && norm > MIN_QUATERNION_NORM) {
        return Err(DynamicsError::BadQuaternion {
            joint: joint.name.clone(),
        });
    }
    Ok(Unit::new_unchecked(raw / norm))
}

/// Placement of the child frame relative to the joint frame at configuration `qj`
/// (the joint's block of q; its length is checked by the caller).
pub(crate) fn joint_transform(joint: &Joint, qj: &[f64]) -> Result<Isometry3<f64>, DynamicsError> {
    Ok(match &joint.kind {
        JointKind::Revolute { axis } => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(axis, qj[0]),
        ),
        JointKind::Prismatic { axis } => Isometry3::from_parts(
            Translation3::from(axis.into_inner() * qj[0]),
            UnitQuaternion::identity(),
        ),
        JointKind::Planar { normal, u, w } => Isometry3::from_parts(
            Translation3::from(u.into_inner() * qj[0] + w.into_inner() * qj[1]),
            UnitQuaternion::from_axis_angle(normal, qj[2]),
        ),
        JointKind::Floating => Isometry3::from_parts(
            Translation3::new(qj[0], qj[1], qj[2]),
            floating_rotation(joint, qj)?,
        ),
    })
}

/// Column `k` of the joint's motion subspace, in the child frame (at its origin, in its
/// axes): the child's spatial velocity relative to the parent per unit of velocity
/// coordinate `k`.
pub(crate) fn local_subspace(kind: &JointKind, k: usize) -> Motion {
    let z = Vector3::zeros();
    match kind {
        JointKind::Revolute { axis } => Motion::new(z, axis.into_inner()),
        JointKind::Prismatic { axis } => Motion::new(axis.into_inner(), z),
        JointKind::Planar { normal, u, w } => match k {
            0 => Motion::new(u.into_inner(), z),
            1 => Motion::new(w.into_inner(), z),
            _ => Motion::new(z, normal.into_inner()),
        },
        JointKind::Floating => {
            let mut e = Vector3::zeros();
            e[k % 3] = 1.0;
            if k < 3 {
                Motion::new(e, z)
            } else {
                Motion::new(z, e)
            }
        }
    }
}
