//! Configuration-space helpers: q ⊕ v, q ⊖ q, q̇ from v.
//!
//! Revolute and prismatic coordinates are plain numbers. A planar joint's q = (x, y, θ)
//! moves on SE(2) and a floating joint's q = (x, y, z, qx, qy, qz, qw) on SE(3), both
//! with *local* velocity coordinates (as Pinocchio): integrating a constant v for time
//! dt follows the exponential map (the body keeps a constant body-frame twist).

use nalgebra::{DVector, Matrix3, Rotation3, UnitQuaternion, Vector2, Vector3};

use super::joint::floating_rotation;
use super::spatial::skew;
use super::workspace::check_len;
use super::DynamicsError;
use crate::model::{JointKind, Model};

/// Below this rotation angle (rad) the series expansions replace the closed forms.
const SMALL_ANGLE: f64 = 1e-6;

/// (sin φ / φ, (1 − cos φ) / φ), accurate near φ = 0.
fn se2_coefficients(phi: f64) -> (f64, f64) {
    if phi.abs() < SMALL_ANGLE {
        (1.0 - phi * phi / 6.0, phi / 2.0 - phi * phi * phi / 24.0)
    } else {
        (phi.sin() / phi, (1.0 - phi.cos()) / phi)
    }
}

/// The left Jacobian V(ω) of SO(3) (translation part of the SE(3) exponential).
fn so3_left_jacobian(w: &Vector3<f64>) -> Matrix3<f64> {
    let t = w.norm();
    let k = skew(w);
    let (b, c) = if t < SMALL_ANGLE {
        (0.5 - t * t / 24.0, 1.0 / 6.0 - t * t / 120.0)
    } else {
        ((1.0 - t.cos()) / (t * t), (t - t.sin()) / (t * t * t))
    };
    Matrix3::identity() + k * b + k * k * c
}

/// The inverse of [`so3_left_jacobian`], for |ω| < 2π.
fn so3_left_jacobian_inv(w: &Vector3<f64>) -> Matrix3<f64> {
    let t = w.norm();
    let k = skew(w);
    let c = if t < SMALL_ANGLE {
        1.0 / 12.0 + t * t / 720.0
    } else {
        (1.0 - t * t.sin() / (2.0 * (1.0 - t.cos()))) / (t * t)
    };
    Matrix3::identity() - k * 0.5 + k * k * c
}

/// Wraps an angle to (−π, π].
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * std::f64::consts::PI);
    if w > std::f64::consts::PI {
        w - 2.0 * std::f64::consts::PI
    } else {
        w
    }
}

fn rot2(theta: f64) -> nalgebra::Matrix2<f64> {
    let (s, c) = theta.sin_cos();
    nalgebra::Matrix2::new(c, -s, s, c)
}

/// q ⊕ v·dt: the configuration reached from `q` (nq) by moving with the constant
/// velocity `v` (nv, the model's velocity coordinates) for `dt` seconds. Floating
/// quaternions in the result are unit (the input's are normalized first).
pub fn integrate(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    dt: f64,
) -> Result<DVector<f64>, DynamicsError> {
    check_len("q", q, model.nq)?;
    check_len("v", v, model.nv)?;
    let mut out = q.clone();
    for j in &model.joints {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match &j.kind {
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } => {
                out[iq] = q[iq] + v[iv] * dt
            }
            JointKind::Planar { .. } => {
                let phi = v[iv + 2] * dt;
                let (a, b) = se2_coefficients(phi);
                let (vx, vy) = (v[iv] * dt, v[iv + 1] * dt);
                let local = Vector2::new(a * vx - b * vy, b * vx + a * vy);
                let d = rot2(q[iq + 2]) * local;
                out[iq] = q[iq] + d.x;
                out[iq + 1] = q[iq + 1] + d.y;
                out[iq + 2] = q[iq + 2] + phi;
            }
            JointKind::Floating => {
                let rot = floating_rotation(j, &q.as_slice()[iq..iq + 7])?;
                let lin = Vector3::new(v[iv], v[iv + 1], v[iv + 2]) * dt;
                let ang = Vector3::new(v[iv + 3], v[iv + 4], v[iv + 5]) * dt;
                let p = Vector3::new(q[iq], q[iq + 1], q[iq + 2])
                    + rot * (so3_left_jacobian(&ang) * lin);
                let r = rot * UnitQuaternion::from_scaled_axis(ang);
                out[iq] = p.x;
                out[iq + 1] = p.y;
                out[iq + 2] = p.z;
                out[iq + 3] = r.i;
                out[iq + 4] = r.j;
                out[iq + 5] = r.k;
                out[iq + 6] = r.w;
            }
        }
    }
    Ok(out)
}

/// q1 ⊖ q0: the velocity v (nv) with `integrate(q0, v, 1) = q1`. For planar joints the
/// angle difference is wrapped to (−π, π] and for floating joints the rotation is taken
/// the short way (angle ≤ π), so the identity holds up to whole turns of a planar angle
/// and up to the sign of a quaternion.
pub fn difference(
    model: &Model,
    q0: &DVector<f64>,
    q1: &DVector<f64>,
) -> Result<DVector<f64>, DynamicsError> {
    check_len("q0", q0, model.nq)?;
    check_len("q1", q1, model.nq)?;
    let mut out = DVector::zeros(model.nv);
    for j in &model.joints {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match &j.kind {
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } => out[iv] = q1[iq] - q0[iq],
            JointKind::Planar { .. } => {
                let phi = wrap(q1[iq + 2] - q0[iq + 2]);
                let d = rot2(q0[iq + 2]).transpose()
                    * Vector2::new(q1[iq] - q0[iq], q1[iq + 1] - q0[iq + 1]);
                // local = V d_v with V = [[a, −b], [b, a]]; invert the 2×2 rotation-scaling.
                let (a, b) = se2_coefficients(phi);
                let det = a * a + b * b;
                out[iv] = (a * d.x + b * d.y) / det;
                out[iv + 1] = (-b * d.x + a * d.y) / det;
                out[iv + 2] = phi;
            }
            JointKind::Floating => {
                let r0 = floating_rotation(j, &q0.as_slice()[iq..iq + 7])?;
                let r1 = floating_rotation(j, &q1.as_slice()[iq..iq + 7])?;
                let rel = r0.inverse() * r1;
                let ang = rel.scaled_axis();
                let dp = Vector3::new(
                    q1[iq] - q0[iq],
                    q1[iq + 1] - q0[iq + 1],
                    q1[iq + 2] - q0[iq + 2],
                );
                let lin = so3_left_jacobian_inv(&ang) * (r0.inverse() * dp);
                for k in 0..3 {
                    out[iv + k] = lin[k];
                    out[iv + 3 + k] = ang[k];
                }
            }
        }
    }
    Ok(out)
}

/// The configuration derivative q̇ (nq) for velocity v (nv) at q: planar
/// (ẋ, ẏ) = R(θ)(v_x, v_y), θ̇ = ω; floating ṗ = R v_lin and the quaternion derivative
/// ½ q ⊗ (ω, 0) (of the normalized quaternion); 1-DoF joints q̇ = v.
pub fn qdot_from_v(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<DVector<f64>, DynamicsError> {
    check_len("q", q, model.nq)?;
    check_len("v", v, model.nv)?;
    let mut out = DVector::zeros(model.nq);
    for j in &model.joints {
        let (iq, iv) = (j.idx_q, j.idx_v);
        match &j.kind {
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } => out[iq] = v[iv],
            JointKind::Planar { .. } => {
                let d = rot2(q[iq + 2]) * Vector2::new(v[iv], v[iv + 1]);
                out[iq] = d.x;
                out[iq + 1] = d.y;
                out[iq + 2] = v[iv + 2];
            }
            JointKind::Floating => {
                let rot = floating_rotation(j, &q.as_slice()[iq..iq + 7])?;
                let p = rot * Vector3::new(v[iv], v[iv + 1], v[iv + 2]);
                let w = nalgebra::Quaternion::new(0.0, v[iv + 3], v[iv + 4], v[iv + 5]);
                let dq = rot.into_inner() * w * 0.5;
                for k in 0..3 {
                    out[iq + k] = p[k];
                }
                out[iq + 3] = dq.i;
                out[iq + 4] = dq.j;
                out[iq + 5] = dq.k;
                out[iq + 6] = dq.w;
            }
        }
    }
    Ok(out)
}

/// `q` with every floating quaternion normalized (an error for a zero quaternion).
pub fn normalize(model: &Model, q: &DVector<f64>) -> Result<DVector<f64>, DynamicsError> {
    check_len("q", q, model.nq)?;
    let mut out = q.clone();
    for j in &model.joints {
        if matches!(j.kind, JointKind::Floating) {
            let r = floating_rotation(j, &q.as_slice()[j.idx_q..j.idx_q + 7])?;
            out[j.idx_q + 3] = r.i;
            out[j.idx_q + 4] = r.j;
            out[j.idx_q + 5] = r.k;
            out[j.idx_q + 6] = r.w;
        }
    }
    Ok(out)
}

/// The rotation of a floating joint's q block as a matrix (used by tests and sensors).
pub fn floating_rotation_matrix(
    model: &Model,
    joint: usize,
    q: &DVector<f64>,
) -> Result<Rotation3<f64>, DynamicsError> {
    check_len("q", q, model.nq)?;
    let j = model
        .joints
        .get(joint)
        .ok_or(DynamicsError::UnknownJoint(joint))?;
    if !matches!(j.kind, JointKind::Floating) {
        return Err(DynamicsError::UnknownJoint(joint));
    }
    Ok(floating_rotation(j, &q.as_slice()[j.idx_q..j.idx_q + 7])?.to_rotation_matrix())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn left_jacobian_inverse() {
        for w in [
            Vector3::new(0.3, -1.2, 0.7),
            Vector3::new(1e-8, 0.0, 2e-8),
            Vector3::new(2.5, 0.4, -1.0),
        ] {
            let e = so3_left_jacobian(&w) * so3_left_jacobian_inv(&w) - Matrix3::identity();
            assert!(e.norm() < 1e-12, "{e}");
        }
    }
}
