//! The reusable evaluation buffers ([`Workspace`]), sized once for a model.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6};

use super::spatial::{Force, Motion};
use super::DynamicsError;
use crate::model::Model;

/// What the kinematic buffers of a [`Workspace`] currently hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Nothing computed yet.
    Empty,
    /// Body placements and motion subspaces for the last q.
    Position,
    /// Also body velocities and the q̈ = 0 accelerations for the last (q, v).
    Velocity,
}

/// Buffers reused across evaluations so the hot loops of linearization allocate
/// (almost) nothing. Create one per model with [`Workspace::new`]; every function taking
/// a workspace checks that it was made for a model of the same shape.
///
/// All spatial quantities are at the world origin in world axes (see
/// [`super::spatial`]). Frame queries (`frame_*`) read the kinematics of the last
/// `forward_kinematics*` call (or of any dynamics call, which runs the position stage).
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(crate) nbodies: usize,
    pub(crate) nq: usize,
    pub(crate) nv: usize,
    /// World placement of each body frame.
    pub(crate) placements: Vec<Isometry3<f64>>,
    /// Motion subspace column of each velocity coordinate, world frame.
    pub(crate) subspace: Vec<Motion>,
    /// Body velocities (world frame).
    pub(crate) velocity: Vec<Motion>,
    /// Body accelerations with q̈ = 0 and no gravity (world frame): gives J̇v.
    pub(crate) bias_acc: Vec<Motion>,
    /// Body accelerations of the last RNEA pass (including the gravity offset).
    pub(crate) acc: Vec<Motion>,
    /// Spatial inertia of each body, world frame.
    pub(crate) inertia: Vec<Matrix6<f64>>,
    /// Composite (subtree) inertia of each body, world frame.
    pub(crate) composite: Vec<Matrix6<f64>>,
    /// Net force transmitted by each body's joint, world frame.
    pub(crate) force: Vec<Force>,
    /// Output of the last mass-matrix evaluation (0 × 0 until the first: the nv² buffer
    /// is allocated by the first call, not by kinematics-only users).
    pub(crate) mass_matrix: DMatrix<f64>,
    /// Output of the last RNEA evaluation.
    pub(crate) tau: DVector<f64>,
    pub(crate) stage: Stage,
    /// What the placements and subspaces were computed for, so that the several
    /// evaluations of one dynamics solve at the same q (the bias, the constraint, its
    /// Jacobian, the mass matrix) run the position stage once: the model's address and q
    /// bit for bit (`None`: nothing valid).
    pub(crate) kinematics_of: Option<(usize, Vec<u64>)>,
    /// Whether `inertia` holds the world inertias of the current placements, and for
    /// which masses ([`inertia_fingerprint`]).
    pub(crate) inertias_of: Option<u64>,
}

/// A hash of every body's mass, centre of mass and inertia: the world inertias of one
/// set of placements are reused only for the same masses (a workspace may be handed a
/// mass-scaled copy of its model).
pub(crate) fn inertia_fingerprint(model: &Model) -> u64 {
    // a multiply–rotate mix (as FxHash): this runs at every dynamics evaluation
    let mut h = 0u64;
    let mut mix =
        |x: f64| h = (h.rotate_left(5) ^ x.to_bits()).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    for b in &model.bodies {
        mix(b.mass);
        b.com.iter().chain(b.inertia.iter()).for_each(|&x| mix(x));
    }
    h
}

impl Workspace {
    /// Buffers for `model`, after checking that the model's tree is consistent (indices
    /// in range, parents before children, coordinate blocks contiguous).
    pub fn new(model: &Model) -> Result<Workspace, DynamicsError> {
        validate_model(model)?;
        let nb = model.bodies.len();
        Ok(Workspace {
            nbodies: nb,
            nq: model.nq,
            nv: model.nv,
            placements: vec![Isometry3::identity(); nb],
            subspace: vec![Motion::zero(); model.nv],
            velocity: vec![Motion::zero(); nb],
            bias_acc: vec![Motion::zero(); nb],
            acc: vec![Motion::zero(); nb],
            inertia: vec![Matrix6::zeros(); nb],
            composite: vec![Matrix6::zeros(); nb],
            force: vec![Force::zero(); nb],
            mass_matrix: DMatrix::zeros(0, 0),
            tau: DVector::zeros(model.nv),
            stage: Stage::Empty,
            kinematics_of: None,
            inertias_of: None,
        })
    }

    /// What the kinematic buffers currently hold.
    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// The mass matrix of the last [`Workspace::mass_matrix`] call (nv × nv; 0 × 0 before
    /// the first call).
    pub fn last_mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass_matrix
    }

    /// Errors unless this workspace was built for a model of `model`'s shape.
    pub(crate) fn check(&self, model: &Model) -> Result<(), DynamicsError> {
        if self.nbodies != model.bodies.len() || self.nq != model.nq || self.nv != model.nv {
            return Err(DynamicsError::WorkspaceMismatch);
        }
        Ok(())
    }
}

/// Checks the structural invariants the algorithms index by, so that they cannot panic
/// on a hand-built [`Model`].
pub fn validate_model(model: &Model) -> Result<(), DynamicsError> {
    let bad = |why: String| Err(DynamicsError::InvalidModel(why));
    if model.bodies.len() != model.joints.len() + 1 {
        return bad(format!(
            "{} bodies for {} joints (need joints + 1)",
            model.bodies.len(),
            model.joints.len()
        ));
    }
    if model.bodies[0].parent_joint.is_some() {
        return bad("body 0 (the root) has a parent joint".into());
    }
    let (mut nq, mut nv) = (0, 0);
    for (i, j) in model.joints.iter().enumerate() {
        if j.body != i + 1 || j.parent > i || model.bodies[i + 1].parent_joint != Some(i) {
            return bad(format!(
                "joint {i} (`{}`) must move body {} and have a parent body < {}",
                j.name,
                i + 1,
                i + 1
            ));
        }
        if j.idx_q != nq || j.idx_v != nv {
            return bad(format!(
                "joint `{}` has non-contiguous coordinate indices",
                j.name
            ));
        }
        nq += j.kind.nq();
        nv += j.kind.nv();
    }
    if nq != model.nq || nv != model.nv {
        return bad(format!(
            "nq/nv are {}/{} but the joints sum to {nq}/{nv}",
            model.nq, model.nv
        ));
    }
    for f in &model.frames {
        if f.body >= model.bodies.len() {
            return bad(format!("frame `{}` is on missing body {}", f.name, f.body));
        }
    }
    Ok(())
}

/// Errors unless `x` has `expected` entries.
pub(crate) fn check_len(
    what: &'static str,
    x: &DVector<f64>,
    expected: usize,
) -> Result<(), DynamicsError> {
    check_dim(what, expected, x.len())
}

/// `what` has size `got`, which must be `expected`.
pub(crate) fn check_dim(
    what: &'static str,
    expected: usize,
    got: usize,
) -> Result<(), DynamicsError> {
    if got != expected {
        return Err(DynamicsError::Dimension {
            what,
            expected,
            got,
        });
    }
    Ok(())
}
