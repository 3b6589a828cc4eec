//! Stage `model`: the kinematic tree hinfgen computes with.
//!
//! Built from a (validated) URDF. Fixed joints are folded into their parent body, so a
//! [`Body`] is one rigid piece carrying the summed inertia of every link welded to it,
//! while every URDF link survives as a [`Frame`] (a body plus a constant placement).
//! Movable joints are stored in depth-first order (children in document order), so a
//! joint's parent body always has a smaller index than its child body: one forward pass
//! over `joints` visits the tree root to leaves. Joint `i` moves body `i + 1`; body 0 is
//! the root link (the world for a fixed base).
//!
//! Units: SI (m, kg, kg·m², rad). Frames: a joint frame is the child link's frame, as in
//! URDF; inertias are about the body's centre of mass in body axes.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

/// What a movable joint allows, with its axis in the joint frame.
#[derive(Debug, Clone, PartialEq)]
pub enum JointKind {
    /// One rotation about `axis` (URDF `revolute` and `continuous`).
    Revolute { axis: Unit<Vector3<f64>> },
    /// One translation along `axis`.
    Prismatic { axis: Unit<Vector3<f64>> },
    /// URDF `planar` with `normal` = its axis: q = (x, y, θ) with x, y along the plane
    /// basis `(u, w)` of the *parent* joint frame and θ about `normal`; v = (ẋ_local,
    /// ẏ_local, θ̇), the child frame's planar velocity in its own axes (as Pinocchio).
    Planar {
        normal: Unit<Vector3<f64>>,
        u: Unit<Vector3<f64>>,
        w: Unit<Vector3<f64>>,
    },
    /// URDF `floating`: q = (x, y, z, qx, qy, qz, qw) (position in the parent frame and
    /// a unit quaternion), v = (v_local, ω_local): the child frame's linear and angular
    /// velocity in its own axes (as Pinocchio's free-flyer).
    Floating,
}

impl JointKind {
    /// Number of configuration coordinates.
    pub fn nq(&self) -> usize {
        match self {
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } => 1,
            JointKind::Planar { .. } => 3,
            JointKind::Floating => 7,
        }
    }
    /// Number of velocity coordinates (degrees of freedom).
    pub fn nv(&self) -> usize {
        match self {
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } => 1,
            JointKind::Planar { .. } => 3,
            JointKind::Floating => 6,
        }
    }
    /// Suffixes naming the velocity coordinates of a multi-DoF joint (`<joint>.<suffix>`).
    pub(crate) fn dof_suffixes(&self) -> &'static [&'static str] {
        match self {
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } => &[""],
            JointKind::Planar { .. } => &["x", "y", "theta"],
            JointKind::Floating => &["vx", "vy", "vz", "wx", "wy", "wz"],
        }
    }

    /// Suffixes naming the tangent-space position directions δq (`q.<joint>.<suffix>` in
    /// state names and sensor rows): a floating joint's are its position `x y z` and its
    /// small rotation `wx wy wz`; other joints' are their velocity suffixes.
    pub(crate) fn tangent_suffixes(&self) -> &'static [&'static str] {
        match self {
            JointKind::Floating => &["x", "y", "z", "wx", "wy", "wz"],
            _ => self.dof_suffixes(),
        }
    }

    /// Suffixes of the configuration coordinates q (`""` for a 1-DoF joint).
    pub(crate) fn q_suffixes(&self) -> &'static [&'static str] {
        match self {
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } => &[""],
            JointKind::Planar { .. } => &["x", "y", "theta"],
            JointKind::Floating => &["x", "y", "z", "qx", "qy", "qz", "qw"],
        }
    }
}

/// `joint` or `joint.suffix`.
fn coordinate_name(joint: &str, suffix: &str) -> String {
    if suffix.is_empty() {
        joint.to_string()
    } else {
        format!("{joint}.{suffix}")
    }
}

/// Position and effort limits as the URDF states them (`None` where absent).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Limits {
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub effort: Option<f64>,
    pub velocity: Option<f64>,
}

/// A movable joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Index of the parent body.
    pub parent: usize,
    /// Index of the body this joint moves (always `joint index + 1`).
    pub body: usize,
    /// Placement of the joint frame (at q = 0) in the parent body frame.
    pub origin: Isometry3<f64>,
    /// First configuration coordinate of this joint in q.
    pub idx_q: usize,
    /// First velocity coordinate of this joint in v.
    pub idx_v: usize,
    /// Viscous friction d (N·m·s/rad or N·s/m): τ_f = −d·q̇. May be negative (the paper's
    /// model uses d = −1, i.e. anti-damping).
    pub damping: f64,
    pub limits: Limits,
}

/// A rigid body: one moving joint's child link plus all links welded to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// The URDF link whose frame is this body's frame.
    pub name: String,
    /// Total mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m); zero for a massless body.
    pub com: Vector3<f64>,
    /// Rotational inertia about the centre of mass, body axes (kg·m²).
    pub inertia: Matrix3<f64>,
    /// The joint moving this body (`None` for the root).
    pub parent_joint: Option<usize>,
}

/// Every URDF link as a frame attached to a body.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The URDF link name.
    pub name: String,
    pub body: usize,
    /// Placement of the link frame in the body frame.
    pub placement: Isometry3<f64>,
}

/// A URDF `<mimic>` between two movable joints: q_joint = multiplier·q_source + offset.
/// The tree dynamics keep both as independent coordinates (as Pinocchio does); the
/// linearization stage adds the relation as a holonomic constraint.
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    pub joint: usize,
    pub source: usize,
    pub multiplier: f64,
    pub offset: f64,
}

/// The kinematic tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub name: String,
    pub bodies: Vec<Body>,
    pub joints: Vec<Joint>,
    pub frames: Vec<Frame>,
    pub mimics: Vec<Mimic>,
    /// Configuration size.
    pub nq: usize,
    /// Velocity size (degrees of freedom).
    pub nv: usize,
    /// Non-fatal findings while building (e.g. a mimic on a fixed joint, which has no effect).
    pub notes: Vec<String>,
}

/// Structural problems found while building the tree. The `urdf` stage reports the same
/// problems with file positions before this is reached; these are the last line of defence.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    #[error("the URDF has no links")]
    NoLinks,
    #[error("the URDF has {0} root links ({1}); a robot needs exactly one")]
    Roots(usize, String),
    #[error("joint `{joint}` names {role} link `{link}`, which does not exist")]
    MissingLink {
        joint: String,
        role: &'static str,
        link: String,
    },
    #[error("link `{0}` is not reachable from the root (a cycle or a second parent)")]
    Unreachable(String),
    #[error("joint `{0}` has a zero axis")]
    ZeroAxis(String),
    #[error("joint `{0}` is of type {1}, which hinfgen does not support")]
    Unsupported(String, &'static str),
    #[error("mimic joint `{joint}` follows `{source_joint}`, which is not a movable joint")]
    MimicSource { joint: String, source_joint: String },
    #[error(
        "the URDF already has a floating joint `{0}`; a free-flyer root cannot be added on top of it"
    )]
    AlreadyFloating(String),
}

/// How the URDF's root link is attached to the world (spec key `base`, CLI `--base`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Base {
    /// As written in the URDF: a root link without a joint is welded to the world.
    #[default]
    Fixed,
    /// A free-flyer joint [`ROOT_JOINT`] between the world and the root link, as
    /// Pinocchio's `buildModelFromUrdf(urdf, JointModelFreeFlyer())`.
    Floating,
}

crate::names::serde_names!(Base);

/// The name of the free-flyer root joint hinfgen adds for `base = "floating"`: Pinocchio's
/// (`buildModelFromUrdf(urdf, JointModelFreeFlyer())`), so that coordinate names agree.
pub const ROOT_JOINT: &str = "root_joint";

/// The name of the world body a free-flyer root joint hangs from (it has no URDF frame).
pub(crate) const WORLD_BODY: &str = "universe";

fn vec3(v: &urdf_rs::Vec3) -> Vector3<f64> {
    Vector3::new(v.0[0], v.0[1], v.0[2])
}

/// URDF `<origin xyz rpy>` as an isometry (rpy = fixed-axis roll, pitch, yaw).
pub(crate) fn pose_to_isometry(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let rot = UnitQuaternion::from_euler_angles(p.rpy.0[0], p.rpy.0[1], p.rpy.0[2]);
    Isometry3::from_parts(Translation3::from(vec3(&p.xyz)), rot)
}

/// A deterministic orthonormal basis (u, w) of the plane normal to `n`, with u × w = n:
/// u is the unit vector along the coordinate axis least aligned with n, projected onto
/// the plane. For n = z this gives u = x, w = y.
pub fn plane_basis(n: &Unit<Vector3<f64>>) -> (Unit<Vector3<f64>>, Unit<Vector3<f64>>) {
    let a = n.into_inner().abs();
    let e = if a.x <= a.y && a.x <= a.z {
        Vector3::x()
    } else if a.y <= a.z {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let u = Unit::new_normalize(e - n.into_inner() * n.dot(&e));
    let w = Unit::new_normalize(n.cross(&u));
    (u, w)
}

/// Spatial inertia of a URDF `<inertial>` expressed in the link frame:
/// (mass, com, inertia about com in link axes).
fn link_inertia(inertial: &urdf_rs::Inertial) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let i = &inertial.inertia;
    let local = Matrix3::new(
        i.ixx, i.ixy, i.ixz, //
        i.ixy, i.iyy, i.iyz, //
        i.ixz, i.iyz, i.izz,
    );
    let origin = pose_to_isometry(&inertial.origin);
    let r = origin.rotation.to_rotation_matrix();
    let inertia = r.matrix() * local * r.matrix().transpose();
    (inertial.mass.value, origin.translation.vector, inertia)
}

/// Adds a rigid piece (mass m, com c, inertia ic about c, all in the body frame) to `body`
/// by the parallel-axis theorem.
fn add_inertia(body: &mut Body, m: f64, c: Vector3<f64>, ic: Matrix3<f64>) {
    let total = body.mass + m;
    if total <= 0.0 {
        // Massless pieces carry no inertia worth keeping, but a zero-mass link with a
        // non-zero rotational inertia is still physical (e.g. a flywheel idealization).
        body.inertia += ic;
        return;
    }
    let com = (body.com * body.mass + c * m) / total;
    let shift = |mass: f64, d: Vector3<f64>| -> Matrix3<f64> {
        mass * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
    };
    body.inertia = body.inertia + shift(body.mass, body.com - com) + ic + shift(m, c - com);
    body.com = com;
    body.mass = total;
}

impl Model {
    /// Builds the tree from a parsed URDF. Never panics on malformed input: structural
    /// problems come back as [`ModelError`].
    pub fn from_urdf(robot: &urdf_rs::Robot) -> Result<Model, ModelError> {
        if robot.links.is_empty() {
            return Err(ModelError::NoLinks);
        }
        let link_index: BTreeMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        // children[link] = joints (document order) whose parent is that link
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        let mut has_parent = vec![false; robot.links.len()];
        for (j, joint) in robot.joints.iter().enumerate() {
            let p = *link_index.get(joint.parent.link.as_str()).ok_or_else(|| {
                ModelError::MissingLink {
                    joint: joint.name.clone(),
                    role: "parent",
                    link: joint.parent.link.clone(),
                }
            })?;
            let c = *link_index.get(joint.child.link.as_str()).ok_or_else(|| {
                ModelError::MissingLink {
                    joint: joint.name.clone(),
                    role: "child",
                    link: joint.child.link.clone(),
                }
            })?;
            children[p].push(j);
            has_parent[c] = true;
        }
        let roots: Vec<usize> = (0..robot.links.len()).filter(|&i| !has_parent[i]).collect();
        if roots.len() != 1 {
            let names: Vec<&str> = roots
                .iter()
                .map(|&i| robot.links[i].name.as_str())
                .collect();
            return Err(ModelError::Roots(roots.len(), names.join(", ")));
        }
        let root = roots[0];

        let mut model = Model {
            name: robot.name.clone(),
            bodies: Vec::new(),
            joints: Vec::new(),
            frames: Vec::new(),
            mimics: Vec::new(),
            nq: 0,
            nv: 0,
            notes: Vec::new(),
        };
        model.bodies.push(Body {
            name: robot.links[root].name.clone(),
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
            parent_joint: None,
        });
        let mut visited = vec![false; robot.links.len()];
        let mut joint_of_urdf: BTreeMap<&str, usize> = BTreeMap::new();
        visited[root] = true;
        model.visit_link(&robot.links[root], 0, Isometry3::identity());
        // Depth-first preorder with an explicit stack (deep chains must not overflow the
        // call stack): entries are (URDF joint, parent body, placement of its parent link
        // in that body). Children are pushed in reverse so they pop in document order.
        let mut stack: Vec<(usize, usize, Isometry3<f64>)> = children[root]
            .iter()
            .rev()
            .map(|&j| (j, 0, Isometry3::identity()))
            .collect();
        while let Some((j, body, placement)) = stack.pop() {
            let joint = &robot.joints[j];
            let child = link_index[joint.child.link.as_str()];
            if visited[child] {
                return Err(ModelError::Unreachable(robot.links[child].name.clone()));
            }
            visited[child] = true;
            let origin = placement * pose_to_isometry(&joint.origin);
            let (child_body, child_placement) = match model.joint_kind(joint)? {
                None => (body, origin),
                Some(kind) => {
                    let index = model.joints.len();
                    let new_body = model.bodies.len();
                    let continuous = matches!(joint.joint_type, urdf_rs::JointType::Continuous);
                    let lim = &joint.limit;
                    // URDF < 1.2 writes absent limits as 0, 0 and 1.2 as ±inf: both mean
                    // "unbounded". Planar and floating joints have no single-range limit.
                    let one_dof = kind.nv() == 1;
                    let bounded = !continuous
                        && one_dof
                        && lim.lower.is_finite()
                        && lim.upper.is_finite()
                        && lim.lower < lim.upper;
                    let positive = |x: f64| (x.is_finite() && x > 0.0).then_some(x);
                    let limits = Limits {
                        lower: bounded.then_some(lim.lower),
                        upper: bounded.then_some(lim.upper),
                        effort: positive(lim.effort),
                        velocity: positive(lim.velocity),
                    };
                    let (idx_q, idx_v) = (model.nq, model.nv);
                    model.nq += kind.nq();
                    model.nv += kind.nv();
                    model.joints.push(Joint {
                        name: joint.name.clone(),
                        kind,
                        parent: body,
                        body: new_body,
                        origin,
                        idx_q,
                        idx_v,
                        damping: joint.dynamics.as_ref().map_or(0.0, |d| d.damping),
                        limits,
                    });
                    model.bodies.push(Body {
                        name: joint.child.link.clone(),
                        mass: 0.0,
                        com: Vector3::zeros(),
                        inertia: Matrix3::zeros(),
                        parent_joint: Some(index),
                    });
                    joint_of_urdf.insert(joint.name.as_str(), index);
                    (new_body, Isometry3::identity())
                }
            };
            model.visit_link(&robot.links[child], child_body, child_placement);
            for &c in children[child].iter().rev() {
                stack.push((c, child_body, child_placement));
            }
        }
        if let Some(i) = visited.iter().position(|v| !v) {
            return Err(ModelError::Unreachable(robot.links[i].name.clone()));
        }
        for joint in &robot.joints {
            let Some(m) = &joint.mimic else { continue };
            let Some(&target) = joint_of_urdf.get(joint.name.as_str()) else {
                model.notes.push(format!(
                    "mimic on fixed joint `{}` has no effect on the dynamics",
                    joint.name
                ));
                continue;
            };
            let source =
                *joint_of_urdf
                    .get(m.joint.as_str())
                    .ok_or_else(|| ModelError::MimicSource {
                        joint: joint.name.clone(),
                        source_joint: m.joint.clone(),
                    })?;
            model.mimics.push(Mimic {
                joint: target,
                source,
                multiplier: m.multiplier.unwrap_or(1.0),
                offset: m.offset.unwrap_or(0.0),
            });
        }
        Ok(model)
    }

    /// Records a link as a frame of `body` and adds its inertia to the body.
    fn visit_link(&mut self, link: &urdf_rs::Link, body: usize, placement: Isometry3<f64>) {
        self.frames.push(Frame {
            name: link.name.clone(),
            body,
            placement,
        });
        let (m, c, ic) = link_inertia(&link.inertial);
        if m != 0.0 || ic != Matrix3::zeros() {
            let r = placement.rotation.to_rotation_matrix();
            let c_body = placement * nalgebra::Point3::from(c);
            let ic_body = r.matrix() * ic * r.matrix().transpose();
            add_inertia(&mut self.bodies[body], m, c_body.coords, ic_body);
        }
    }

    /// The movable kind of a URDF joint, `None` for a fixed joint.
    fn joint_kind(&self, joint: &urdf_rs::Joint) -> Result<Option<JointKind>, ModelError> {
        let unit_axis = || {
            let axis = vec3(&joint.axis.xyz);
            // A NaN norm would pass try_new's `<=` test, so check finiteness first.
            if !axis.iter().all(|x| x.is_finite()) {
                return Err(ModelError::ZeroAxis(joint.name.clone()));
            }
            Unit::try_new(axis, 1e-12).ok_or_else(|| ModelError::ZeroAxis(joint.name.clone()))
        };
        Ok(match joint.joint_type {
            urdf_rs::JointType::Fixed => None,
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                Some(JointKind::Revolute { axis: unit_axis()? })
            }
            urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic { axis: unit_axis()? }),
            urdf_rs::JointType::Planar => {
                let normal = unit_axis()?;
                let (u, w) = plane_basis(&normal);
                Some(JointKind::Planar { normal, u, w })
            }
            urdf_rs::JointType::Floating => Some(JointKind::Floating),
            urdf_rs::JointType::Spherical => {
                return Err(ModelError::Unsupported(joint.name.clone(), "spherical"))
            }
        })
    }

    /// The same robot with a free-flyer joint [`ROOT_JOINT`] between the world and the
    /// URDF's root link (Pinocchio's `JointModelFreeFlyer` root): q gains
    /// (x, y, z, qx, qy, qz, qw) of the root link in the world in front, v gains
    /// (vx, vy, vz, wx, wy, wz) in the root link's own axes. Body 0 becomes a massless
    /// world body without a frame; every other index shifts by one joint / body.
    /// A model that already has a floating joint is refused (two free flyers in series
    /// would make the base's motion ambiguous).
    pub(crate) fn with_free_flyer(&self) -> Result<Model, ModelError> {
        if let Some(j) = self
            .joints
            .iter()
            .find(|j| matches!(j.kind, JointKind::Floating))
        {
            return Err(ModelError::AlreadyFloating(j.name.clone()));
        }
        let root = JointKind::Floating;
        let (dq, dv) = (root.nq(), root.nv());
        let mut bodies = Vec::with_capacity(self.bodies.len() + 1);
        bodies.push(Body {
            name: WORLD_BODY.to_string(),
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
            parent_joint: None,
        });
        for b in &self.bodies {
            bodies.push(Body {
                parent_joint: Some(b.parent_joint.map_or(0, |j| j + 1)),
                ..b.clone()
            });
        }
        let mut joints = Vec::with_capacity(self.joints.len() + 1);
        joints.push(Joint {
            name: ROOT_JOINT.to_string(),
            kind: root,
            parent: 0,
            body: 1,
            origin: Isometry3::identity(),
            idx_q: 0,
            idx_v: 0,
            damping: 0.0,
            limits: Limits::default(),
        });
        for j in &self.joints {
            joints.push(Joint {
                parent: j.parent + 1,
                body: j.body + 1,
                idx_q: j.idx_q + dq,
                idx_v: j.idx_v + dv,
                ..j.clone()
            });
        }
        Ok(Model {
            name: self.name.clone(),
            bodies,
            joints,
            frames: self
                .frames
                .iter()
                .map(|f| Frame {
                    body: f.body + 1,
                    ..f.clone()
                })
                .collect(),
            mimics: self
                .mimics
                .iter()
                .map(|m| Mimic {
                    joint: m.joint + 1,
                    source: m.source + 1,
                    ..m.clone()
                })
                .collect(),
            nq: self.nq + dq,
            nv: self.nv + dv,
            notes: self.notes.clone(),
        })
    }

    /// Whether the model has a free-flyer root added by [`Self::with_free_flyer`].
    pub fn has_free_flyer_root(&self) -> bool {
        self.joints.first().is_some_and(|j| {
            j.name == ROOT_JOINT && j.parent == 0 && matches!(j.kind, JointKind::Floating)
        }) && self.bodies[0].name == WORLD_BODY
    }

    /// Index of a movable joint by name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Index of a frame (URDF link) by name.
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// Names of the velocity coordinates in order: the joint name for a 1-DoF joint,
    /// `<joint>.<suffix>` for planar and floating joints (see [`JointKind::dof_suffixes`]).
    pub fn coordinate_names(&self) -> Vec<String> {
        self.names_by(self.nv, JointKind::dof_suffixes)
    }

    /// Names of the tangent-space position directions δq, in v's order (see
    /// [`JointKind::tangent_suffixes`]): `root_joint.x`, not the velocity name
    /// `root_joint.vx`, for the base's height.
    pub fn tangent_names(&self) -> Vec<String> {
        self.names_by(self.nv, JointKind::tangent_suffixes)
    }

    /// Names of the configuration coordinates q, joint by joint: a 1-DoF joint's name,
    /// `<planar>.x|y|theta`, `<floating>.x|y|z|qx|qy|qz|qw`.
    pub fn configuration_names(&self) -> Vec<String> {
        self.names_by(self.nq, JointKind::q_suffixes)
    }

    /// `coordinate_name(joint, suffix)` for every joint and each of its `suffixes`, in
    /// joint order (`len` of them).
    fn names_by(
        &self,
        len: usize,
        suffixes: fn(&JointKind) -> &'static [&'static str],
    ) -> Vec<String> {
        let mut names = Vec::with_capacity(len);
        for j in &self.joints {
            for s in suffixes(&j.kind) {
                names.push(coordinate_name(&j.name, s));
            }
        }
        names
    }

    /// The index in q of a configuration coordinate named as in [`Self::configuration_names`].
    pub fn configuration_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().find_map(|j| {
            j.kind
                .q_suffixes()
                .iter()
                .position(|s| coordinate_name(&j.name, s) == name)
                .map(|k| j.idx_q + k)
        })
    }

    /// The URDF effort limit (N or N·m) of the 1-DoF joint moving velocity coordinate
    /// `v`, when it has a finite positive one.
    pub(crate) fn effort_limit(&self, v: usize) -> Option<f64> {
        self.joints
            .iter()
            .find(|j| v >= j.idx_v && v < j.idx_v + j.kind.nv() && j.kind.nv() == 1)
            .and_then(|j| j.limits.effort)
            .filter(|e| e.is_finite() && *e > 0.0)
    }

    /// Total mass (kg).
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// The neutral configuration: zeros, identity quaternions for floating joints.
    pub fn neutral(&self) -> nalgebra::DVector<f64> {
        let mut q = nalgebra::DVector::zeros(self.nq);
        for j in &self.joints {
            if matches!(j.kind, JointKind::Floating) {
                q[j.idx_q + 6] = 1.0;
            }
        }
        q
    }
}
