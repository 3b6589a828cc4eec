//! A robot from the model and a checked spec, as a [`ConstrainedPlant`].
//!
//! h(q) stacks, in order: the spec's constraints in file order (each selected world axis
//! one row), then one row per URDF mimic relation q_j − m·q_i − o. Targets not given in
//! the spec are the values at the operating point, so h(q₀) = 0 by construction there.
//!
//! The same plant is the simulator's: [`RobotPlant::acceleration`] with a Baumgarte
//! corrector ([`RobotPlant::baumgarte`], `None` for the linearization), a constant load the
//! model does not know ([`RobotPlant::load`], zero unless an experiment sets it), and the
//! URDF effort limits the simulator clamps the torque at ([`RobotPlant::clamp`]). Clone it
//! per thread: a clone has its own evaluation buffers.
//!
//! A weld's rotation rows are the skew part of R(q)·R₀ᵀ, e = ½ vee(M − Mᵀ) with
//! M = R R₀ᵀ (docs/method.md §1b): a polynomial in R, so the symbolic model and the
//! generated crate compute it without trigonometry, and ∂e/∂q = A(M)·J_ω with
//! A = ½(tr M·I − M), which is the angular-velocity Jacobian J_ω at q₀ (M = I).

use std::cell::RefCell;

use nalgebra::{DMatrix, DVector, Matrix3, Point3, Vector3};

use super::baumgarte::Baumgarte;
use super::contact::{ContactState, GroundPoint};
use super::plant::ConstrainedPlant;
use super::workspace::check_dim;
use super::{DynamicsError, Workspace};
use crate::model::Model;
use crate::spec::{
    CheckedSpec, ForcePoint, GroundContact, PoseAxis, ResolvedConstraint, ResolvedDisturbance,
};

/// One scalar constraint row.
#[derive(Debug, Clone, PartialEq)]
pub enum Row {
    /// Component `axis` of the world position of `point` on `frame`, minus `target`.
    Point {
        /// Frame index in the model.
        frame: usize,
        /// The point in the frame's axes (m).
        point: Vector3<f64>,
        /// World axis: 0 = x, 1 = y, 2 = z.
        axis: usize,
        /// The held world coordinate (m).
        target: f64,
    },
    /// Component `axis` of p(frame, point) − p(other, other_point), minus `target`.
    Relative {
        /// Frame index of the first point.
        frame: usize,
        /// The first point in its frame's axes (m).
        point: Vector3<f64>,
        /// Frame index of the second point.
        other: usize,
        /// The second point in its frame's axes (m).
        other_point: Vector3<f64>,
        /// World axis: 0 = x, 1 = y, 2 = z.
        axis: usize,
        /// The held offset along that axis (m).
        target: f64,
    },
    /// Component `axis` of ½ vee(M − Mᵀ), M = R(frame)·`reference`ᵀ, minus `target`: the
    /// small-angle rotation (world axes, rad) of the frame away from `reference`.
    Orientation {
        /// Frame index in the model.
        frame: usize,
        /// World axis of the rotation: 0 = x, 1 = y, 2 = z.
        axis: usize,
        /// The held orientation R₀ (columns = the frame's axes in world axes).
        reference: Matrix3<f64>,
        /// The held value of the row (rad, small-angle); 0 unless a contact offset moves it.
        target: f64,
    },
    /// A velocity coordinate (and its configuration coordinate) locked at `target`.
    Coordinate {
        /// Index in v.
        v_index: usize,
        /// Index in q.
        q_index: usize,
        /// The held value of q\[q_index\] (rad or m).
        target: f64,
    },
    /// q_joint − multiplier·q_source − offset (a URDF mimic), as q indices / v indices.
    Mimic {
        /// q index of the mimicking joint.
        q_joint: usize,
        /// v index of the mimicking joint.
        v_joint: usize,
        /// q index of the source joint.
        q_source: usize,
        /// v index of the source joint.
        v_source: usize,
        /// The URDF `multiplier`.
        multiplier: f64,
        /// The URDF `offset` (rad or m).
        offset: f64,
    },
}

/// A `Point` or `Relative` row: component `axis` of the world position of `a`, less that
/// of `b` when there is one, minus `target`. Each quantity of such a row is the same
/// quantity of `a`'s point, less `b`'s, so the numeric and symbolic rows unpack both
/// variants once here.
pub(crate) struct PointRow<'r> {
    pub(crate) a: (usize, &'r Vector3<f64>),
    pub(crate) b: Option<(usize, &'r Vector3<f64>)>,
    pub(crate) axis: usize,
    pub(crate) target: f64,
}

impl PointRow<'_> {
    /// The row's points, when it is a `Point` or `Relative` row.
    pub(crate) fn of(row: &Row) -> Option<PointRow<'_>> {
        match row {
            Row::Point {
                frame,
                point,
                axis,
                target,
            } => Some(PointRow {
                a: (*frame, point),
                b: None,
                axis: *axis,
                target: *target,
            }),
            Row::Relative {
                frame,
                point,
                other,
                other_point,
                axis,
                target,
            } => Some(PointRow {
                a: (*frame, point),
                b: Some((*other, other_point)),
                axis: *axis,
                target: *target,
            }),
            _ => None,
        }
    }

    /// `quantity` at `a`, then at `b` when there is one (the first error wins).
    pub(crate) fn at<T, E>(
        &self,
        mut quantity: impl FnMut(usize, &Vector3<f64>) -> Result<T, E>,
    ) -> Result<(T, Option<T>), E> {
        let a = quantity(self.a.0, self.a.1)?;
        let b = match self.b {
            Some((frame, point)) => Some(quantity(frame, point)?),
            None => None,
        };
        Ok((a, b))
    }
}

/// Where a disturbance acts, resolved to a frame point.
#[derive(Debug, Clone, PartialEq)]
enum Push {
    Force {
        frame: usize,
        point: Vector3<f64>,
        direction: Vector3<f64>,
    },
    Coordinate(usize),
}

/// The robot as a constrained plant:
///
/// ```text
/// H(q) q̈ = S u − c(q, v) − d·v + f_load + J_d(q)ᵀ w + J(q)ᵀ λ
/// J(q) q̈ + J̇v = 0                        (no corrector)
/// J(q) q̈ + J̇v = −2α J(q) v − β² h(q)     (Baumgarte, the simulator's)
/// ```
///
/// A clone shares nothing mutable with the original (its own evaluation buffers), so
/// threads clone one plant instead of building their own.
#[derive(Clone)]
pub struct RobotPlant<'m> {
    /// The kinematic tree.
    pub model: &'m Model,
    /// Gravity in world axes (m/s²).
    pub gravity: Vector3<f64>,
    /// v-indices of the actuated coordinates (columns of S).
    pub actuated: Vec<usize>,
    /// h(q)'s rows, in the order of the module comment.
    pub rows: Vec<Row>,
    /// A name for each row, e.g. `back_foot.z` or `mimic gripper_b`.
    pub row_names: Vec<String>,
    pushes: Vec<Push>,
    /// Rank tolerance of the KKT solve.
    pub rank_tolerance: f64,
    /// How the KKT solve decides the rows' rank ([`super::KktSolve`]: the SVD by default,
    /// the pivoted QR's fast path on the simulator's plant).
    pub kkt: super::KktSolve,
    /// When the rows are dependent at q₀ (two welded feet that both hold a roll, say): an
    /// orthonormal basis Tᵀ (rank × rows) of J(q₀)'s row combinations that are
    /// independent. The numeric KKT solves use T J and T(J̇v + …) instead of every row, so
    /// the dependence is decided once, at q₀: judged at each state instead, the redundant
    /// singular value, exactly zero at q₀ but O(‖δq‖) beside it, passes the rank cut and
    /// its huge multiplier puts a spurious unstable mode (+28 rad/s on bolt with flat feet
    /// under Baumgarte stabilization) into the simulated plant.
    pub row_basis: Option<DMatrix<f64>>,
    /// Constraint stabilization of the KKT solve: `None` (the default, the linearization's
    /// plant) solves J q̈ + J̇v = 0, `Some` adds the Baumgarte terms (see [`Baumgarte`]).
    pub baumgarte: Option<Baumgarte>,
    /// A constant generalized force (n_v, N·m or N) the model does not know: an actuator
    /// bias or a payload. Zero (the default) adds nothing.
    pub load: DVector<f64>,
    /// URDF effort limit of each actuated coordinate (N·m or N, in the order of
    /// [`RobotPlant::actuated`]), +∞ when the URDF gives none; see [`RobotPlant::clamp`].
    pub effort_limits: Vec<f64>,
    /// The constraints that are feet on the ground, in spec order: which rows hold them
    /// and what the floor allows (see [`RobotPlant::acceleration_and_contacts`]).
    pub contacts: Vec<GroundPoint>,
    ws: RefCell<Workspace>,
}

/// The wrench one ground contact applies ([`RobotPlant::contact_wrenches`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactWrench {
    /// Force on the foot at the held point (world axes, N).
    pub force: Vector3<f64>,
    /// Moment on the foot about the held point (world axes, N·m).
    pub moment: Vector3<f64>,
    /// The sole's x axis on the floor (unit, world).
    pub ex: Vector3<f64>,
    /// The sole's y axis on the floor, n × e_x (unit, world).
    pub ey: Vector3<f64>,
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

impl<'m> RobotPlant<'m> {
    /// Builds the plant; targets left open in the spec are taken at `q0`.
    pub fn new(
        model: &'m Model,
        spec: &CheckedSpec,
        q0: &DVector<f64>,
    ) -> Result<Self, DynamicsError> {
        let mut ws = Workspace::new(model)?;
        ws.forward_kinematics(model, q0)?;
        let axis_name = ["x", "y", "z"];
        let mut rows = Vec::new();
        let mut row_names = Vec::new();
        let mut contacts = Vec::new();
        for (c, constraint) in spec.constraints.iter().zip(&spec.spec.constraints) {
            let cname = c_name(constraint);
            let first_row = rows.len();
            match c {
                ResolvedConstraint::Pin {
                    frame,
                    point,
                    axes,
                    target,
                } => {
                    let axes = axes.iter().map(|&a| PoseAxis::Translation(a));
                    for (row, name) in pose_rows(&ws, model, &cname, *frame, *point, axes, *target)?
                    {
                        rows.push(row);
                        row_names.push(name);
                    }
                }
                ResolvedConstraint::Tie {
                    frame,
                    point,
                    other_frame,
                    other_point,
                    axes,
                    target,
                } => {
                    let p = ws.frame_point(model, *frame, &v3(*point))?
                        - ws.frame_point(model, *other_frame, &v3(*other_point))?;
                    for a in axes {
                        let i = a.index();
                        rows.push(Row::Relative {
                            frame: *frame,
                            point: v3(*point),
                            other: *other_frame,
                            other_point: v3(*other_point),
                            axis: i,
                            target: target.map_or(p[i], |t| t[i]),
                        });
                        row_names.push(format!("{cname}.{}", axis_name[i]));
                    }
                }
                ResolvedConstraint::Weld {
                    frame,
                    point,
                    axes,
                    target,
                } => {
                    let axes = axes.iter().copied();
                    for (row, name) in pose_rows(&ws, model, &cname, *frame, *point, axes, *target)?
                    {
                        rows.push(row);
                        row_names.push(name);
                    }
                }
                ResolvedConstraint::Joint { v_index, target } => {
                    let q_index = q_index_of(model, *v_index);
                    rows.push(Row::Coordinate {
                        v_index: *v_index,
                        q_index,
                        target: target.unwrap_or(q0[q_index]),
                    });
                    row_names.push(cname.clone());
                }
            }
            if let Some(g) = constraint.contact.ground() {
                contacts.push(ground_point(&cname, g, c, &rows, first_row));
            }
        }
        for m in &model.mimics {
            let (j, s) = (&model.joints[m.joint], &model.joints[m.source]);
            rows.push(Row::Mimic {
                q_joint: j.idx_q,
                v_joint: j.idx_v,
                q_source: s.idx_q,
                v_source: s.idx_v,
                multiplier: m.multiplier,
                offset: m.offset,
            });
            row_names.push(format!("mimic {}", j.name));
        }
        let pushes = spec.disturbances.iter().map(|d| push(model, d)).collect();
        let effort_limits = spec
            .actuated
            .iter()
            .map(|&v| model.effort_limit(v).unwrap_or(f64::INFINITY))
            .collect();
        let mut plant = RobotPlant {
            model,
            gravity: v3(spec.spec.gravity),
            actuated: spec.actuated.clone(),
            rows,
            row_names,
            pushes,
            rank_tolerance: super::DEFAULT_RANK_TOLERANCE,
            kkt: super::KktSolve::Svd,
            row_basis: None,
            baumgarte: None,
            load: DVector::zeros(model.nv),
            effort_limits,
            contacts,
            ws: RefCell::new(ws),
        };
        let (j0, _) = plant.rows_jacobian(None)?;
        plant.row_basis = independent_row_basis(&j0);
        Ok(plant)
    }

    /// T J and T·jdv when the rows are dependent at q₀ ([`RobotPlant::row_basis`]), else
    /// the rows as they are.
    pub(crate) fn independent_rows(
        &self,
        jac: DMatrix<f64>,
        jdv: DVector<f64>,
    ) -> (DMatrix<f64>, DVector<f64>) {
        match &self.row_basis {
            Some(t) => (t * jac, t * jdv),
            None => (jac, jdv),
        }
    }

    /// The plant whose disturbance channels are the spec's constant loads (in the order of
    /// [`CheckedSpec::loads`]) instead of its disturbances: the linearization's ∂φ/∂w of
    /// this plant is the loads' response, taken exactly as D₁ is.
    ///
    /// # Errors
    /// As [`RobotPlant::new`].
    pub(crate) fn for_loads(
        model: &'m Model,
        spec: &CheckedSpec,
        q0: &DVector<f64>,
    ) -> Result<Self, DynamicsError> {
        let mut p = Self::new(model, spec, q0)?;
        p.pushes = spec.loads.iter().map(|l| push(model, &l.map)).collect();
        Ok(p)
    }

    /// This plant with Baumgarte stabilization `baumgarte` (the simulator's plant).
    pub fn with_baumgarte(mut self, baumgarte: Baumgarte) -> Self {
        self.baumgarte = Some(baumgarte);
        self
    }

    /// This plant with the KKT solve `kkt` ([`super::KktSolve::PivotedQr`]: the
    /// simulator's).
    pub fn with_kkt(mut self, kkt: super::KktSolve) -> Self {
        self.kkt = kkt;
        self
    }

    /// This plant (its rows and targets, maps, corrector, load and limits) on `model`: the
    /// same kinematic tree with other inertial parameters (masses and rotational
    /// inertias: the model-error experiment's mass-scaled copy). Nothing of the rows depends on
    /// those, so this is the plant [`RobotPlant::new`] would build on `model`.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidModel`] when `model`'s joints, frames or centres of mass
    /// are not this plant's (another robot, not a re-weighed copy).
    pub fn on_model<'n>(&self, model: &'n Model) -> Result<RobotPlant<'n>, DynamicsError> {
        let mine = self.model;
        let same_tree = model.joints == mine.joints
            && model.frames == mine.frames
            && model.mimics == mine.mimics
            && model.bodies.len() == mine.bodies.len()
            && model
                .bodies
                .iter()
                .zip(&mine.bodies)
                .all(|(a, b)| a.com == b.com && a.parent_joint == b.parent_joint);
        if !same_tree {
            return Err(DynamicsError::InvalidModel(format!(
                "`{}` is not the kinematic tree of the plant's model `{}` (only masses and inertias may differ)",
                model.name, mine.name
            )));
        }
        Ok(RobotPlant {
            model,
            gravity: self.gravity,
            actuated: self.actuated.clone(),
            rows: self.rows.clone(),
            row_names: self.row_names.clone(),
            pushes: self.pushes.clone(),
            rank_tolerance: self.rank_tolerance,
            kkt: self.kkt,
            row_basis: self.row_basis.clone(),
            baumgarte: self.baumgarte,
            load: self.load.clone(),
            effort_limits: self.effort_limits.clone(),
            contacts: self.contacts.clone(),
            ws: RefCell::new(Workspace::new(model)?),
        })
    }

    /// The torque the actuators deliver for the commanded `tau` (n_u): clamped in place at
    /// ±[`RobotPlant::effort_limits`]; returns whether any limit was reached.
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

    fn kinematics(&self, q: &DVector<f64>, v: Option<&DVector<f64>>) -> Result<(), DynamicsError> {
        let mut ws = self.ws.borrow_mut();
        match v {
            Some(v) => ws.forward_kinematics_velocity(self.model, q, v),
            None => ws.forward_kinematics(self.model, q),
        }
    }

    /// J (nc × nv) and, with `v`, J̇v at the kinematics just computed.
    fn rows_jacobian(
        &self,
        want_jdot: Option<&DVector<f64>>,
    ) -> Result<(DMatrix<f64>, DVector<f64>), DynamicsError> {
        let ws = self.ws.borrow();
        let (m, nv) = (self.rows.len(), self.model.nv);
        let mut jac = DMatrix::zeros(m, nv);
        let mut jdv = DVector::zeros(m);
        for (i, row) in self.rows.iter().enumerate() {
            if let Some(p) = PointRow::of(row) {
                let (a, b) = p.at(|f, pt| ws.frame_jacobian_linear(self.model, f, pt))?;
                match b {
                    Some(b) => jac.row_mut(i).copy_from(&(a.row(p.axis) - b.row(p.axis))),
                    None => jac.row_mut(i).copy_from(&a.row(p.axis)),
                }
                if want_jdot.is_some() {
                    let (a, b) = p.at(|f, pt| ws.frame_jdot_v_linear(self.model, f, pt))?;
                    jdv[i] = match b {
                        Some(b) => a[p.axis] - b[p.axis],
                        None => a[p.axis],
                    };
                }
                continue;
            }
            match row {
                Row::Orientation {
                    frame,
                    axis,
                    reference,
                    ..
                } => {
                    let m = ws.frame_rotation(self.model, *frame)? * reference.transpose();
                    let jw = ws.frame_jacobian_angular(self.model, *frame)?;
                    let a = orientation_rate_map(&m);
                    jac.row_mut(i).copy_from(&(a.row(*axis) * &jw));
                    if let Some(v) = want_jdot {
                        let w = &jw * v;
                        // d/dt (A ω) with q̈ = 0: Ȧ ω + A J̇_ω v, Ṁ = [ω]× M.
                        let adot = orientation_rate_map(&(w.cross_matrix() * m));
                        let alpha = ws.frame_jdot_v_angular(self.model, *frame)?;
                        jdv[i] = (adot * w + a * alpha)[*axis];
                    }
                }
                Row::Coordinate { v_index, .. } => jac[(i, *v_index)] = 1.0,
                Row::Mimic {
                    v_joint,
                    v_source,
                    multiplier,
                    ..
                } => {
                    jac[(i, *v_joint)] += 1.0;
                    jac[(i, *v_source)] -= multiplier;
                }
                Row::Point { .. } | Row::Relative { .. } => unreachable!("a point row"),
            }
        }
        Ok((jac, jdv))
    }

    /// Generalized force of each disturbance channel (nv × nw) at the last kinematics.
    fn disturbance_matrix(&self) -> Result<DMatrix<f64>, DynamicsError> {
        let ws = self.ws.borrow();
        let mut out = DMatrix::zeros(self.model.nv, self.pushes.len());
        for (k, p) in self.pushes.iter().enumerate() {
            match p {
                Push::Force {
                    frame,
                    point,
                    direction,
                } => {
                    let f = ws.point_force_generalized(self.model, *frame, point, direction)?;
                    out.set_column(k, &f);
                }
                Push::Coordinate(i) => out[(*i, k)] = 1.0,
            }
        }
        Ok(out)
    }

    /// J_dᵀ (nv × nw) at q: the generalized force per unit of each disturbance.
    pub(crate) fn disturbance_jacobian_t(
        &self,
        q: &DVector<f64>,
    ) -> Result<DMatrix<f64>, DynamicsError> {
        self.kinematics(q, None)?;
        self.disturbance_matrix()
    }

    /// J (nc × nv), J̇v (nc) and J_dᵀ (nv × nw) at (q, v) from one velocity-kinematics
    /// pass: what a simulator's hot loop needs besides h(q), H and the bias.
    #[allow(clippy::type_complexity)]
    pub fn jacobians_at(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
    ) -> Result<(DMatrix<f64>, DVector<f64>, DMatrix<f64>), DynamicsError> {
        self.kinematics(q, Some(v))?;
        let (jac, jdv) = self.rows_jacobian(Some(v))?;
        Ok((jac, jdv, self.disturbance_matrix()?))
    }
}

/// Relative singular-value cut for dependent rows at q₀: far above rounding (the rows are
/// exact kinematics), far below any real geometry.
const ROW_DEPENDENCE_TOLERANCE: f64 = 1e-9;

/// Tᵀ of [`RobotPlant::row_basis`]: the left singular vectors of J(q₀) with σ above
/// [`ROW_DEPENDENCE_TOLERANCE`]·σ_max, or `None` when every row is independent.
fn independent_row_basis(j0: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let m = j0.nrows();
    if m == 0 {
        return None;
    }
    // the SVD of J₀ᵀ (n_v × m, tall): its V holds J₀'s left singular vectors
    let svd = crate::linalg::jacobi_svd(&j0.transpose())?;
    let smax = svd.sigma.max();
    let keep: Vec<usize> = (0..svd.sigma.len())
        .filter(|&k| svd.sigma[k] > ROW_DEPENDENCE_TOLERANCE * smax)
        .collect();
    if keep.len() == m || keep.is_empty() {
        return None;
    }
    let mut t = DMatrix::zeros(keep.len(), m);
    for (r, &k) in keep.iter().enumerate() {
        t.row_mut(r).copy_from(&svd.v.column(k).transpose());
    }
    Some(t)
}

/// Where a disturbance (or a load, mapped alike) acts.
fn push(model: &Model, d: &ResolvedDisturbance) -> Push {
    match d {
        ResolvedDisturbance::Force {
            frame,
            point,
            direction,
        } => {
            let local = match point {
                ForcePoint::Local(p) => v3(*p),
                ForcePoint::CenterOfMass => {
                    let f = &model.frames[*frame];
                    let com = model.bodies[f.body].com;
                    (f.placement.inverse() * Point3::from(com)).coords
                }
            };
            Push::Force {
                frame: *frame,
                point: local,
                direction: v3(*direction),
            }
        }
        ResolvedDisturbance::Joint { v_index } => Push::Coordinate(*v_index),
    }
}

/// ½ vee(M − Mᵀ): the rotation vector of M to first order (|e| = sin θ for a rotation by
/// θ), zero at M = I.
pub fn orientation_residual(m: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    )
}

/// A(M) = ½(tr M·I − M): d/dt [`orientation_residual`]\(M) = A(M)·ω when Ṁ = \[ω\]× M
/// (ω the world angular velocity), from \[ω\]×M + Mᵀ\[ω\]× = \[(tr M·I − M) ω\]×.
pub fn orientation_rate_map(m: &Matrix3<f64>) -> Matrix3<f64> {
    0.5 * (Matrix3::identity() * m.trace() - m)
}

fn c_name(c: &crate::spec::Constraint) -> String {
    c.name.as_str().to_string()
}

/// The rows of a pin or weld on `frame`, in the order of `axes`, each with its name
/// `{cname}.{axis}`: the world position of `point` along each translation axis (at
/// `target`, or where it is at the operating point) and the frame's orientation about
/// each rotation axis (at its operating-point orientation).
fn pose_rows(
    ws: &Workspace,
    model: &Model,
    cname: &str,
    frame: usize,
    point: [f64; 3],
    axes: impl Iterator<Item = PoseAxis>,
    target: Option<[f64; 3]>,
) -> Result<Vec<(Row, String)>, DynamicsError> {
    let p = ws.frame_point(model, frame, &v3(point))?;
    let reference = ws.frame_rotation(model, frame)?;
    Ok(axes
        .map(|a| {
            let row = match a {
                PoseAxis::Translation(t) => {
                    let i = t.index();
                    Row::Point {
                        frame,
                        point: v3(point),
                        axis: i,
                        target: target.map_or(p[i], |t| t[i]),
                    }
                }
                PoseAxis::Rotation(r) => Row::Orientation {
                    frame,
                    axis: r.index(),
                    reference,
                    target: 0.0,
                },
            };
            (row, format!("{cname}.{}", a.as_str()))
        })
        .collect())
}

/// The ground contact of a pin or weld whose rows are `rows[first..]`.
fn ground_point(
    name: &str,
    g: &GroundContact,
    c: &ResolvedConstraint,
    rows: &[Row],
    first: usize,
) -> GroundPoint {
    let (frame, point) = match c {
        ResolvedConstraint::Pin { frame, point, .. }
        | ResolvedConstraint::Weld { frame, point, .. } => (*frame, v3(*point)),
        // the spec admits ground contacts on pins and welds only
        _ => (0, Vector3::zeros()),
    };
    let mut force_rows = [None; 3];
    let mut moment_rows = [None; 3];
    let mut reference = Matrix3::identity();
    for (i, row) in rows.iter().enumerate().skip(first) {
        match row {
            Row::Point { axis, .. } => force_rows[*axis] = Some(i),
            Row::Orientation {
                axis, reference: r, ..
            } => {
                moment_rows[*axis] = Some(i);
                reference = *r;
            }
            _ => {}
        }
    }
    GroundPoint {
        name: name.to_string(),
        friction: g.friction,
        normal: v3(g.normal),
        frame,
        point,
        sole: g.sole,
        torsion_radius: g.sole.map_or(0.0, |s| s.torsion_radius()),
        force_rows,
        moment_rows,
        reference,
    }
}

/// The configuration index of a velocity coordinate of a 1-DoF joint (or the first of
/// its joint's block otherwise).
fn q_index_of(model: &Model, v_index: usize) -> usize {
    for j in &model.joints {
        if v_index >= j.idx_v && v_index < j.idx_v + j.kind.nv() {
            return j.idx_q + (v_index - j.idx_v).min(j.kind.nq() - 1);
        }
    }
    0
}

impl ConstrainedPlant for RobotPlant<'_> {
    fn nv(&self) -> usize {
        self.model.nv
    }
    fn nu(&self) -> usize {
        self.actuated.len()
    }
    fn nw(&self) -> usize {
        self.pushes.len()
    }
    fn nc(&self) -> usize {
        self.rows.len()
    }
    fn integrate(&self, q: &DVector<f64>, dq: &DVector<f64>) -> DVector<f64> {
        super::integrate(self.model, q, dq, 1.0).unwrap_or_else(|_| q.clone())
    }
    fn constraint(&self, q: &DVector<f64>) -> DVector<f64> {
        let mut h = DVector::zeros(self.rows.len());
        if self.kinematics(q, None).is_err() {
            h.fill(f64::NAN);
            return h;
        }
        let ws = self.ws.borrow();
        for (i, row) in self.rows.iter().enumerate() {
            if let Some(p) = PointRow::of(row) {
                h[i] = match p.at(|f, pt| ws.frame_point(self.model, f, pt)) {
                    Ok((a, Some(b))) => a[p.axis] - b[p.axis] - p.target,
                    Ok((a, None)) => a[p.axis] - p.target,
                    Err(_) => f64::NAN,
                };
                continue;
            }
            h[i] = match row {
                Row::Orientation {
                    frame,
                    axis,
                    reference,
                    target,
                } => ws.frame_rotation(self.model, *frame).map_or(f64::NAN, |r| {
                    orientation_residual(&(r * reference.transpose()))[*axis] - target
                }),
                Row::Coordinate {
                    q_index, target, ..
                } => q[*q_index] - target,
                Row::Mimic {
                    q_joint,
                    q_source,
                    multiplier,
                    offset,
                    ..
                } => q[*q_joint] - multiplier * q[*q_source] - offset,
                Row::Point { .. } | Row::Relative { .. } => unreachable!("a point row"),
            };
        }
        h
    }
    fn constraint_jacobian(&self, q: &DVector<f64>) -> DMatrix<f64> {
        match self
            .kinematics(q, None)
            .and_then(|_| self.rows_jacobian(None))
        {
            Ok((j, _)) => j,
            Err(_) => DMatrix::from_element(self.rows.len(), self.model.nv, f64::NAN),
        }
    }
    fn constraint_jdot_v(&self, q: &DVector<f64>, v: &DVector<f64>) -> DVector<f64> {
        match self
            .kinematics(q, Some(v))
            .and_then(|_| self.rows_jacobian(Some(v)))
        {
            Ok((_, jdv)) => jdv,
            Err(_) => DVector::from_element(self.rows.len(), f64::NAN),
        }
    }
    /// The constrained acceleration of the struct's equations. Bit for bit, each part in
    /// a fixed order: −c, then −d·v (as [`super::joint_damping_torque`]), S u, the load when
    /// it is not zero, each nonzero disturbance channel's J_dᵀ column scaled by its w (for
    /// one nonzero channel, as the linearization's differences perturb them, exactly
    /// J_dᵀw), and with a corrector J̇v + ((J v)·2α + h·β²) as one sum, in that order (the
    /// committed simulation figures are this sum); then the KKT solve on the independent
    /// rows ([`RobotPlant::row_basis`]).
    fn acceleration(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        u: &DVector<f64>,
        w: &DVector<f64>,
    ) -> Result<DVector<f64>, DynamicsError> {
        Ok(self.solve(q, v, u, w)?.qdd)
    }
}

impl RobotPlant<'_> {
    /// The multiplier of every row of h (n_c): the force (N) or moment (N·m) each row
    /// applies in H q̈ = … + Jᵀλ, at (q, v) under torque `u` and disturbance `w` (with the
    /// plant's corrector and load). Dependent rows share their combination's multiplier
    /// (λ = Tᵀ λ_T, the minimum-norm split, [`RobotPlant::row_basis`]).
    ///
    /// # Errors
    /// As the acceleration.
    pub fn row_forces(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        u: &DVector<f64>,
        w: &DVector<f64>,
    ) -> Result<DVector<f64>, DynamicsError> {
        let sol = self.solve(q, v, u, w)?;
        Ok(self.rows_lambda(&sol))
    }

    /// The per-row multipliers of a solve on the independent rows.
    fn rows_lambda(&self, sol: &super::ConstrainedSolution) -> DVector<f64> {
        match &self.row_basis {
            Some(t) => t.transpose() * &sol.lambda,
            None => sol.lambda.clone(),
        }
    }

    /// The acceleration (bit for bit [`ConstrainedPlant::acceleration`]) and the state of
    /// each ground contact ([`RobotPlant::contacts`]) from the same solve: its wrench from
    /// the multipliers ([`RobotPlant::row_forces`]) and what the floor makes of it. A
    /// simulator judges the contacts at each sample from its first RK4 stage, at no extra
    /// cost.
    ///
    /// # Errors
    /// As the acceleration.
    pub fn acceleration_and_contacts(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        u: &DVector<f64>,
        w: &DVector<f64>,
    ) -> Result<(DVector<f64>, Vec<ContactState>), DynamicsError> {
        let sol = self.solve(q, v, u, w)?;
        if self.contacts.is_empty() {
            return Ok((sol.qdd, Vec::new()));
        }
        let lambda = self.rows_lambda(&sol);
        let states = self
            .contacts
            .iter()
            .zip(self.contact_rotations()?)
            .map(|(c, rot)| c.state(lambda.as_slice(), &rot))
            .collect();
        Ok((sol.qdd, states))
    }

    /// Each ground contact's frame rotation at the configuration of the last solve (the
    /// solve leaves the kinematics at its q).
    fn contact_rotations(&self) -> Result<Vec<Matrix3<f64>>, DynamicsError> {
        let ws = self.ws.borrow();
        self.contacts
            .iter()
            .map(|c| ws.frame_rotation(self.model, c.frame))
            .collect()
    }

    /// The wrench of each ground contact ([`RobotPlant::contacts`]) at (q, v) under `u` and
    /// `w`, from the solve of [`RobotPlant::row_forces`]: per contact the force and moment at
    /// the held point (world axes, [`GroundPoint::wrench`]) and the sole's axes on the floor
    /// (e_x, e_y) ([`GroundPoint::floor_axes`]). What the equilibrium torque and the
    /// contact outputs of z are built from.
    ///
    /// # Errors
    /// As the acceleration.
    pub fn contact_wrenches(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        u: &DVector<f64>,
        w: &DVector<f64>,
    ) -> Result<Vec<ContactWrench>, DynamicsError> {
        let sol = self.solve(q, v, u, w)?;
        let lambda = self.rows_lambda(&sol);
        Ok(self
            .contacts
            .iter()
            .zip(self.contact_rotations()?)
            .map(|(c, rot)| {
                let (force, moment) = c.wrench(lambda.as_slice(), &rot);
                let (ex, ey) = c.floor_axes(&rot);
                ContactWrench {
                    force,
                    moment,
                    ex,
                    ey,
                }
            })
            .collect())
    }

    /// The KKT solve of [`ConstrainedPlant::acceleration`]: q̈ and the multipliers of the
    /// independent rows.
    fn solve(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        u: &DVector<f64>,
        w: &DVector<f64>,
    ) -> Result<super::ConstrainedSolution, DynamicsError> {
        let model = self.model;
        check_dim("u", self.actuated.len(), u.len())?;
        check_dim("w", self.pushes.len(), w.len())?;
        let mut rhs = {
            let mut ws = self.ws.borrow_mut();
            -ws.nonlinear_effects(model, q, v, &self.gravity)?.clone()
        };
        rhs += super::joint_damping_torque(model, v)?;
        for (k, &i) in self.actuated.iter().enumerate() {
            rhs[i] += u[k];
        }
        if self.load.iter().any(|&f| f != 0.0) {
            check_dim("load", model.nv, self.load.len())?;
            rhs += &self.load;
        }
        let h = self.baumgarte.map(|_| self.constraint(q));
        self.kinematics(q, Some(v))?;
        if w.iter().any(|&x| x != 0.0) {
            let jd = self.disturbance_matrix()?;
            for (k, &wk) in w.iter().enumerate() {
                if wk != 0.0 {
                    rhs.axpy(wk, &jd.column(k), 1.0);
                }
            }
        }
        let (jac, jdv) = self.rows_jacobian(Some(v))?;
        let jdv = match (self.baumgarte, h) {
            // one term added to J̇v, in this order: the committed figures are bit-for-bit this sum
            (Some(Baumgarte { alpha, beta }), Some(h)) => {
                jdv + ((&jac * v) * (2.0 * alpha) + h * (beta * beta))
            }
            _ => jdv,
        };
        let (jac, jdv) = self.independent_rows(jac, jdv);
        // H read in the workspace (the solve takes its own copy to factor): no second copy
        let mut ws = self.ws.borrow_mut();
        let h = ws.mass_matrix(model, q)?;
        super::constrained_forward_dynamics_by(h, &rhs, &jac, &jdv, self.rank_tolerance, self.kkt)
            .map_err(|e| super::name_massless(e, model, h))
    }
}
