//! The generated crate's `model` module: the robot's dynamics emitted from the symbolic
//! graph, with the numeric stage's values at reference states for the crate's own test.
//! Emitted only here, when a design becomes a crate.

use nalgebra::DVector;

use super::CodegenError;
use crate::artifact::stored::{clean, mat, ModelCheck, StoredDesign, StoredNonlinear};
use crate::dynamics::{ConstrainedPlant, RobotPlant};

/// `artifact` with its `model` module (see [`nonlinear`]) for the plant it was designed
/// on, at its operating point `q0`: the complete content of `design.json`.
///
/// # Errors
/// As [`nonlinear`].
pub fn with_model(
    mut artifact: StoredDesign,
    plant: &RobotPlant,
    q0: &DVector<f64>,
) -> Result<StoredDesign, CodegenError> {
    artifact.nonlinear = Some(nonlinear(plant, q0)?);
    Ok(artifact)
}

/// Emits the `model` module of `plant` (the robot's constraint rows and gravity) and
/// evaluates the numeric dynamics at three reference states around `q0`.
///
/// # Errors
/// [`CodegenError::Symbolic`] when emission fails, [`CodegenError::Dynamics`] when the
/// numeric dynamics fail at a reference state.
pub fn nonlinear(plant: &RobotPlant, q0: &DVector<f64>) -> Result<StoredNonlinear, CodegenError> {
    let model = plant.model;
    let source = crate::symbolic::emit::model_module(model, &plant.rows, &plant.gravity)?;
    let vec = |v: &DVector<f64>| -> Vec<f64> { v.iter().copied().map(clean).collect() };
    let wave =
        |i: usize, k: usize, scale: f64| (((i * 7 + k * 13 + 3) as f64) * 0.77).sin() * scale;
    let mut checks = Vec::new();
    for k in 0..3 {
        let q = if k == 0 {
            q0.clone()
        } else {
            let dq = DVector::from_fn(model.nv, |i, _| wave(i, k, 0.2));
            crate::dynamics::integrate(model, q0, &dq, 1.0)?
        };
        let v = DVector::from_fn(model.nv, |i, _| wave(i + 5, k, 0.8));
        let h = plant.constraint(&q);
        let j = plant.constraint_jacobian(&q);
        let jdv = plant.constraint_jdot_v(&q, &v);
        let mm = crate::dynamics::mass_matrix(model, &q)?;
        let bias = crate::dynamics::nonlinear_effects(model, &q, &v, &plant.gravity)?
            - crate::dynamics::joint_damping_torque(model, &v)?;
        checks.push(ModelCheck {
            q: vec(&q),
            v: vec(&v),
            h: vec(&h),
            J: mat(&j),
            jdot_v: vec(&jdv),
            H: mat(&mm),
            bias: vec(&bias),
        });
    }
    Ok(StoredNonlinear {
        nq: model.nq,
        nv: model.nv,
        nc: plant.rows.len(),
        gravity: [plant.gravity.x, plant.gravity.y, plant.gravity.z],
        source,
        checks,
    })
}
