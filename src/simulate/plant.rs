//! The nonlinear constrained plant of the simulator is the robot's own
//! [`RobotPlant`] (one `acceleration` for the linearization
//! and the simulator): the URDF's rigid-body dynamics with the spec's constraints held by a
//! KKT solve, constraint drift held down by Baumgarte stabilization
//! ([`crate::dynamics::Baumgarte`]), the spec's disturbances through their physical maps
//! J_dᵀ, URDF joint damping, and the torque clamped at the URDF effort limits
//! ([`RobotPlant::clamp`]):
//!
//! ```text
//! H(q) q̈ = S τ − c(q, v) − d·v + J_d(q)ᵀ w + f_load + J(q)ᵀ λ
//! J(q) q̈ + J̇v = −2α J(q) v − β² h(q)
//! ```
//!
//! Here: the plant of a stored design, and the mass-scaled models of the model-error
//! experiment.

use nalgebra::DVector;

use super::SimError;
use crate::artifact::StoredDesign;
use crate::dynamics::RobotPlant;
use crate::model::Model;
use crate::spec::CheckedSpec;

/// The robot's plant for `design` (its constraint targets taken at the design's q₀ where
/// the spec leaves them open, as the linearization took them), without a corrector: the
/// experiments add theirs ([`super::SimOptions::baumgarte`]). Build it once per job and
/// hand it to the gate and the experiments, which clone it per run.
///
/// # Errors
/// [`SimError::Plant`] when the model is inconsistent or the kinematics fail at q₀.
pub fn simulation_plant<'m>(
    model: &'m Model,
    spec: &CheckedSpec,
    design: &StoredDesign,
) -> Result<RobotPlant<'m>, SimError> {
    let q0 = DVector::from_column_slice(&design.q0);
    RobotPlant::new(model, spec, &q0).map_err(SimError::Plant)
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
