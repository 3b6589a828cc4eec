//! Stage `dynamics`: numeric rigid-body dynamics on nalgebra (spatial algebra,
//! Featherstone style).
//!
//! Conventions: SI units (m, kg, s, rad, N, N·m). All world quantities are in world
//! axes; spatial vectors are at the world origin, linear part first (see [`spatial`]).
//! Configurations q have `model.nq` entries and velocities/accelerations/forces
//! `model.nv`, in the model's coordinate order ([`Model::coordinate_names`]); planar and
//! floating joints use local velocity coordinates (see [`crate::model::JointKind`]).
//! Quantities named after Pinocchio's (mass matrix, nonlinear effects, gravity torque,
//! inverse and forward dynamics) match Pinocchio's and exclude joint damping, which
//! [`joint_damping_torque`] gives separately.
//!
//! Two APIs: a [`Workspace`] holding reusable buffers (for hot loops), and the free
//! functions below that allocate one per call.
#![warn(missing_docs)]

pub mod baumgarte;
pub mod configuration;
pub mod constrained;
pub mod contact;
mod crba;
pub mod forces;
mod joint;
mod kinematics;
pub mod manifold;
pub mod plant;

mod rnea;
pub mod robot;
pub mod snapshot;
pub mod spatial;
mod workspace;

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3xX, Vector3};

pub use baumgarte::Baumgarte;
pub use configuration::{difference, integrate, normalize, qdot_from_v};
pub use constrained::{
    constrained_forward_dynamics, constrained_forward_dynamics_by, ConstrainedSolution, KktSolve,
    DEFAULT_RANK_TOLERANCE,
};
pub use contact::{ContactState, GroundPoint, ViolationKind};
pub use forces::{coordinate_force, joint_damping_torque};
pub use plant::ConstrainedPlant;
pub use robot::{orientation_rate_map, orientation_residual, ContactWrench, RobotPlant, Row};
pub use snapshot::{snapshot, DynamicsSnapshot, FrameSnapshot};
pub use workspace::{validate_model, Stage, Workspace};

use crate::model::Model;

/// Standard gravity (m/s²) pointing along world −z.
pub const STANDARD_GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

/// Failures of the dynamics stage. Never a panic: every index and size is checked.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum DynamicsError {
    /// A vector or matrix has the wrong size.
    #[error("{what} has {got} entries, expected {expected}")]
    #[diagnostic(code(hinfgen::dynamics::dimension))]
    Dimension {
        /// Which input.
        what: &'static str,
        /// The size it must have.
        expected: usize,
        /// The size it has.
        got: usize,
    },
    /// A floating joint's quaternion is zero or not finite.
    #[error("floating joint `{joint}` has a zero or non-finite quaternion")]
    #[diagnostic(
        code(hinfgen::dynamics::quaternion),
        help("q = (x, y, z, qx, qy, qz, qw); the identity is (0, 0, 0, 1)")
    )]
    BadQuaternion {
        /// The joint's name.
        joint: String,
    },
    /// H is not numerically positive definite.
    #[error("the mass matrix is not positive definite (a degree of freedom moves no mass?)")]
    #[diagnostic(code(hinfgen::dynamics::singular_mass_matrix))]
    SingularMassMatrix,
    /// H is singular because one coordinate moves no mass (its diagonal entry is zero).
    #[error(
        "the mass matrix is singular: joint `{joint}`{coordinate} moves no mass — link \
         `{link}` and everything below it have zero mass and zero inertia along its motion"
    )]
    #[diagnostic(
        code(hinfgen::dynamics::massless_joint),
        help("give link `{link}` an <inertial> in the URDF, or make joint `{joint}` fixed if it only places a frame")
    )]
    MasslessJoint {
        /// The joint whose coordinate has a zero diagonal entry of H.
        joint: String,
        /// Empty for a one-coordinate joint, else " (coordinate k)".
        coordinate: String,
        /// The link that joint moves.
        link: String,
    },
    /// A decomposition failed.
    #[error("numerical decomposition failed: {0}")]
    #[diagnostic(code(hinfgen::dynamics::decomposition))]
    Decomposition(&'static str),
    /// Input contains NaN or infinity.
    #[error("{0} contains NaN or infinite values")]
    #[diagnostic(code(hinfgen::dynamics::non_finite))]
    NonFinite(&'static str),
    /// A frame index out of range.
    #[error("no frame with index {0}")]
    #[diagnostic(code(hinfgen::dynamics::unknown_frame))]
    UnknownFrame(usize),
    /// A frame name not in the model.
    #[error("no frame (URDF link) named `{0}`")]
    #[diagnostic(code(hinfgen::dynamics::unknown_frame))]
    UnknownFrameName(String),
    /// A body index out of range.
    #[error("no body with index {0}")]
    #[diagnostic(code(hinfgen::dynamics::unknown_body))]
    UnknownBody(usize),
    /// A joint index out of range (or of the wrong kind for the request).
    #[error("no suitable joint with index {0}")]
    #[diagnostic(code(hinfgen::dynamics::unknown_joint))]
    UnknownJoint(usize),
    /// A velocity-coordinate index out of range.
    #[error("no velocity coordinate with index {0}")]
    #[diagnostic(code(hinfgen::dynamics::unknown_coordinate))]
    UnknownCoordinate(usize),
    /// The workspace was made for a different model.
    #[error("the workspace was built for a model of a different shape")]
    #[diagnostic(code(hinfgen::dynamics::workspace_mismatch))]
    WorkspaceMismatch,
    /// A frame query needs a kinematics stage that has not been run for the current state.
    #[error("this query needs the {needed:?} kinematics stage; call forward_kinematics(_velocity) first")]
    #[diagnostic(code(hinfgen::dynamics::stage))]
    Stage {
        /// The stage the query needs.
        needed: Stage,
    },
    /// The model's tree is inconsistent.
    #[error("inconsistent model: {0}")]
    #[diagnostic(code(hinfgen::dynamics::invalid_model))]
    InvalidModel(String),
}

/// Index of the frame (URDF link) named `name`.
pub fn frame_id(model: &Model, name: &str) -> Result<usize, DynamicsError> {
    model
        .frame_index(name)
        .ok_or_else(|| DynamicsError::UnknownFrameName(name.to_string()))
}

/// H(q) (nv × nv), see [`Workspace::mass_matrix`].
pub fn mass_matrix(model: &Model, q: &DVector<f64>) -> Result<DMatrix<f64>, DynamicsError> {
    Ok(Workspace::new(model)?.mass_matrix(model, q)?.clone())
}

/// C(q, v) v + g(q) (nv), see [`Workspace::nonlinear_effects`].
pub fn nonlinear_effects(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    gravity: &Vector3<f64>,
) -> Result<DVector<f64>, DynamicsError> {
    Ok(Workspace::new(model)?
        .nonlinear_effects(model, q, v, gravity)?
        .clone())
}

/// g(q) (nv), see [`Workspace::gravity_torque`].
pub fn gravity_torque(
    model: &Model,
    q: &DVector<f64>,
    gravity: &Vector3<f64>,
) -> Result<DVector<f64>, DynamicsError> {
    Ok(Workspace::new(model)?
        .gravity_torque(model, q, gravity)?
        .clone())
}

/// τ = H a + C v + g (nv), see [`Workspace::inverse_dynamics`].
pub fn inverse_dynamics(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
    gravity: &Vector3<f64>,
) -> Result<DVector<f64>, DynamicsError> {
    Ok(Workspace::new(model)?
        .inverse_dynamics(model, q, v, a, gravity)?
        .clone())
}

/// q̈ = H⁻¹(τ − C v − g) (nv), see [`Workspace::forward_dynamics`].
pub fn forward_dynamics(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
    gravity: &Vector3<f64>,
) -> Result<DVector<f64>, DynamicsError> {
    Workspace::new(model)?.forward_dynamics(model, q, v, tau, gravity)
}

/// The error for a mass matrix `h` of `model` that is not positive definite: the joint
/// responsible when a coordinate's diagonal entry vanishes (relative to the largest),
/// else the plain [`DynamicsError::SingularMassMatrix`].
pub(crate) fn singular_mass_matrix(model: &Model, h: &nalgebra::DMatrix<f64>) -> DynamicsError {
    let n = h.nrows().min(h.ncols());
    let scale = (0..n).map(|k| h[(k, k)].abs()).fold(0.0, f64::max);
    let Some(k) = (0..n).find(|&k| h[(k, k)] <= 1e-12 * scale.max(f64::MIN_POSITIVE)) else {
        return DynamicsError::SingularMassMatrix;
    };
    let Some(joint) = model
        .joints
        .iter()
        .find(|j| k >= j.idx_v && k < j.idx_v + j.kind.nv())
    else {
        return DynamicsError::SingularMassMatrix;
    };
    let coordinate = if joint.kind.nv() == 1 {
        String::new()
    } else {
        format!(" (its coordinate {})", k - joint.idx_v)
    };
    DynamicsError::MasslessJoint {
        joint: joint.name.clone(),
        coordinate,
        link: model
            .bodies
            .get(joint.body)
            .map_or_else(String::new, |b| b.name.clone()),
    }
}

/// Replaces a bare [`DynamicsError::SingularMassMatrix`] from a solve with `h` by one
/// naming the joint responsible; other errors pass through.
pub(crate) fn name_massless(
    e: DynamicsError,
    model: &Model,
    h: &nalgebra::DMatrix<f64>,
) -> DynamicsError {
    match e {
        DynamicsError::SingularMassMatrix => singular_mass_matrix(model, h),
        e => e,
    }
}

/// A workspace after the position stage at q.
fn kinematics_at(model: &Model, q: &DVector<f64>) -> Result<Workspace, DynamicsError> {
    let mut ws = Workspace::new(model)?;
    ws.forward_kinematics(model, q)?;
    Ok(ws)
}

/// World placement of frame `frame` at q, see [`Workspace::frame_placement`].
pub fn frame_placement(
    model: &Model,
    q: &DVector<f64>,
    frame: usize,
) -> Result<Isometry3<f64>, DynamicsError> {
    kinematics_at(model, q)?.frame_placement(model, frame)
}

/// Linear Jacobian (3 × nv, world axes) of a point (coordinates `point` in frame
/// `frame`) at q, see [`Workspace::frame_jacobian_linear`].
pub fn frame_jacobian_linear(
    model: &Model,
    q: &DVector<f64>,
    frame: usize,
    point: &Vector3<f64>,
) -> Result<Matrix3xX<f64>, DynamicsError> {
    kinematics_at(model, q)?.frame_jacobian_linear(model, frame, point)
}

/// Angular Jacobian (3 × nv, world axes) of frame `frame` at q, see
/// [`Workspace::frame_jacobian_angular`].
pub fn frame_jacobian_angular(
    model: &Model,
    q: &DVector<f64>,
    frame: usize,
) -> Result<Matrix3xX<f64>, DynamicsError> {
    kinematics_at(model, q)?.frame_jacobian_angular(model, frame)
}

/// J̇v (m/s², world axes) of a point on frame `frame` at (q, v), see
/// [`Workspace::frame_jdot_v_linear`].
pub fn frame_jdot_v_linear(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    frame: usize,
    point: &Vector3<f64>,
) -> Result<Vector3<f64>, DynamicsError> {
    let mut ws = Workspace::new(model)?;
    ws.forward_kinematics_velocity(model, q, v)?;
    ws.frame_jdot_v_linear(model, frame, point)
}

/// Generalized force Jᵀf (nv) of a world-axes force `force` (N) at a point on frame
/// `frame` at q, see [`Workspace::point_force_generalized`].
pub fn point_force_generalized(
    model: &Model,
    q: &DVector<f64>,
    frame: usize,
    point: &Vector3<f64>,
    force: &Vector3<f64>,
) -> Result<DVector<f64>, DynamicsError> {
    kinematics_at(model, q)?.point_force_generalized(model, frame, point, force)
}
