//! Resolving every name of a [`Spec`] against a [`Model`]: links (frames), coordinates,
//! and the sizes that depend on the model. All problems are collected before failing.

use std::collections::BTreeMap;

use nalgebra::{UnitQuaternion, Vector3};

use super::error::{ErrorKind, Sink, SpecErrors};
use super::suggest;
use super::types::*;
use crate::model::{JointKind, Model};

/// One coordinate of the model: the joint it belongs to and its place in q and v.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Coordinate {
    joint: usize,
    /// Index among the joint's coordinates.
    k: usize,
    /// Index in v (and in the tangent-space δq).
    v: usize,
}

/// What one `[operating_point] q` entry sets.
#[derive(Debug, Clone, Copy)]
enum QEntry {
    /// The joint's q coordinate `k` directly.
    Slot(usize),
    /// Quaternion component k of (qx, qy, qz, qw).
    Quaternion(usize),
    /// Roll, pitch or yaw (URDF's fixed-axis convention).
    Rpy(usize),
    /// Component k of a rotation vector (axis · angle).
    RotationVector(usize),
}

/// The orientation of a floating joint as the spec writes it; the second field is the
/// component the first entry set (used only while building).
#[derive(Debug, Clone)]
enum Orientation {
    Quaternion([Option<f64>; 4], usize),
    Rpy(Vector3<f64>, usize),
    RotationVector(Vector3<f64>, usize),
}

impl Orientation {
    /// Adds the value of entry `form` (of the same form); `false` when the forms differ.
    fn add(&mut self, form: &Orientation, value: f64) -> bool {
        match (self, form) {
            (Orientation::Quaternion(c, _), Orientation::Quaternion(_, k)) => c[*k] = Some(value),
            (Orientation::Rpy(c, _), Orientation::Rpy(_, k)) => c[*k] = value,
            (Orientation::RotationVector(c, _), Orientation::RotationVector(_, k)) => c[*k] = value,
            _ => return false,
        }
        true
    }

    /// The unit quaternion and, for the quaternion form, the norm it was written with
    /// (1 for the others); `Err` for a zero quaternion. Unwritten quaternion components
    /// are 0.
    fn rotation(&self) -> Result<(UnitQuaternion<f64>, f64), ()> {
        match self {
            Orientation::Quaternion(c, _) => {
                let [x, y, z, w] = c.map(|x| x.unwrap_or(0.0));
                let raw = nalgebra::Quaternion::new(w, x, y, z);
                let norm = raw.norm();
                if !(norm.is_finite() && norm > 1e-12) {
                    return Err(());
                }
                Ok((UnitQuaternion::new_normalize(raw), norm))
            }
            Orientation::Rpy(r, _) => Ok((UnitQuaternion::from_euler_angles(r.x, r.y, r.z), 1.0)),
            Orientation::RotationVector(r, _) => Ok((UnitQuaternion::from_scaled_axis(*r), 1.0)),
        }
    }
}

/// A constraint with its names resolved to model indices.
#[derive(Debug, Clone, PartialEq)]
pub enum ResolvedConstraint {
    /// See [`ConstraintKind::Pin`]; `frame` indexes [`Model::frames`].
    Pin {
        /// Index in `Model::frames`.
        frame: usize,
        /// Point in link coordinates (m).
        point: [f64; 3],
        /// World axes held, in row order.
        axes: Vec<Axis>,
        /// Held value (world, m); `None`: its value at the operating point.
        target: Option<[f64; 3]>,
    },
    /// See [`ConstraintKind::Tie`].
    Tie {
        /// Index in `Model::frames`.
        frame: usize,
        /// Point in link coordinates (m).
        point: [f64; 3],
        /// Index of the second frame in `Model::frames`.
        other_frame: usize,
        /// Point on the second frame (m).
        other_point: [f64; 3],
        /// World axes held, in row order.
        axes: Vec<Axis>,
        /// Held value (world, m); `None`: its value at the operating point.
        target: Option<[f64; 3]>,
    },
    /// See [`ConstraintKind::Weld`].
    Weld {
        /// Index in `Model::frames`.
        frame: usize,
        /// Point in link coordinates (m).
        point: [f64; 3],
        /// Rows in order.
        axes: Vec<PoseAxis>,
        /// Held position (world, m); `None`: its value at the operating point.
        target: Option<[f64; 3]>,
    },
    /// See [`ConstraintKind::Joint`]; `v_index` indexes v (and δq).
    Joint {
        /// Index in v (and δq).
        v_index: usize,
        /// Locked value; `None`: the operating-point value.
        target: Option<f64>,
    },
}

impl ResolvedConstraint {
    /// Number of scalar rows this constraint adds to h(q).
    pub fn rows(&self) -> usize {
        match self {
            ResolvedConstraint::Pin { axes, .. } | ResolvedConstraint::Tie { axes, .. } => {
                axes.len()
            }
            ResolvedConstraint::Weld { axes, .. } => axes.len(),
            ResolvedConstraint::Joint { .. } => 1,
        }
    }
}

/// One term of a linear combination of states: `coefficient · x[part][index]`, with
/// `index` into v (for `Position`, into the tangent-space δq, which has v's layout).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateTerm {
    /// Position (δq) or velocity (v) part.
    pub part: StatePart,
    /// Index in v / δq.
    pub index: usize,
    /// The coefficient.
    pub coefficient: f64,
}

impl StateTerm {
    /// Index in the full state x = (δq, v) of size 2·nv.
    pub fn state_index(&self, nv: usize) -> usize {
        match self.part {
            StatePart::Position => self.index,
            StatePart::Velocity => nv + self.index,
        }
    }
}

/// What a sensor measures, names resolved.
#[derive(Debug, Clone, PartialEq)]
pub enum ResolvedMeasurement {
    /// A row of C in physical coordinates.
    Linear(Vec<StateTerm>),
    /// Small-angle rotation of frame `frame` about a world axis.
    Orientation {
        /// Index in `Model::frames`.
        frame: usize,
        /// The world axis.
        axis: Axis,
    },
    /// Angular velocity of frame `frame` about a world axis.
    AngularRate {
        /// Index in `Model::frames`.
        frame: usize,
        /// The world axis.
        axis: Axis,
    },
}

/// A sensor with names resolved and its full row of D₂.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedSensor {
    /// What it measures.
    pub measurement: ResolvedMeasurement,
    /// Its row of D₂, one entry per disturbance.
    pub noise: Vec<f64>,
}

/// A disturbance with names resolved.
#[derive(Debug, Clone, PartialEq)]
pub enum ResolvedDisturbance {
    /// A force on frame `frame` (see [`DisturbanceKind::Force`]).
    Force {
        /// Index in `Model::frames`.
        frame: usize,
        /// Application point.
        point: ForcePoint,
        /// World direction (not normalized).
        direction: [f64; 3],
    },
    /// A generalized force on coordinate `v_index`.
    Joint {
        /// Index in v.
        v_index: usize,
    },
}

/// A constant load with its map resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedLoad {
    /// Its name (an actuated coordinate's for `[loads] estimate = "actuated"`).
    pub name: String,
    /// Where it acts, resolved like a disturbance.
    pub map: ResolvedDisturbance,
}

/// A spec whose every name exists in the model, with indices resolved. Produced by
/// [`Spec::check`]; the vectors are in the orders documented on [`Spec`].
#[derive(Debug, Clone)]
pub struct CheckedSpec {
    /// The spec as parsed.
    pub spec: Spec,
    /// q₀ (length nq): the neutral configuration with the given coordinates set.
    pub q0: Vec<f64>,
    /// v₀ (length nv).
    pub v0: Vec<f64>,
    /// v-indices of the actuated coordinates, in the order of u (columns of S).
    pub actuated: Vec<usize>,
    /// Constraints in file order.
    pub constraints: Vec<ResolvedConstraint>,
    /// Sensors in the order of y.
    pub sensors: Vec<ResolvedSensor>,
    /// Disturbances in the order of w.
    pub disturbances: Vec<ResolvedDisturbance>,
    /// Constant loads estimated as static states: those of `[loads] estimate` (in the
    /// order of u), then the `[[load]]` entries. Empty by default.
    pub loads: Vec<ResolvedLoad>,
    /// C₁ as physical weights (rows over x = (δq, v)) when `[output] weights` is used.
    pub output_weights: Option<Vec<Vec<StateTerm>>>,
    /// `[output] effort`: the weight on each input u_k, in the order of u (all 0: no term).
    pub output_effort: Vec<f64>,
    /// `[output] contact`: the weight on each ground contact's force deviations, in the
    /// order of the ground contacts among the constraints (all 0: no term).
    pub output_contact: Vec<f64>,
    /// Non-fatal findings (e.g. an operating point outside the URDF limits).
    pub notes: Vec<String>,
}

impl CheckedSpec {
    /// Number of scalar constraint rows (rows of G's position block).
    pub fn constraint_rows(&self) -> usize {
        self.constraints.iter().map(ResolvedConstraint::rows).sum()
    }
}

struct Checker<'a, 'm> {
    sink: Sink<'a>,
    model: &'m Model,
    coordinates: BTreeMap<String, Coordinate>,
    coordinate_names: Vec<String>,
    /// v index of each tangent direction name that is not also a coordinate name
    /// (`root_joint.x` … `root_joint.z`), accepted after `q.`.
    tangent: BTreeMap<String, usize>,
    frame_names: Vec<String>,
    /// Frame index by name (the first frame of a name, as `Model::frame_index`).
    frames: BTreeMap<&'m str, usize>,
}

/// Resolves `spec` against `model`; see [`Spec::check`].
pub fn check(spec: &Spec, model: &Model) -> Result<CheckedSpec, SpecErrors> {
    let mut coordinates = BTreeMap::new();
    let names = model.coordinate_names();
    let mut v = 0;
    for (j, joint) in model.joints.iter().enumerate() {
        for k in 0..joint.kind.nv() {
            if let Some(name) = names.get(v) {
                coordinates.insert(name.clone(), Coordinate { joint: j, k, v });
            }
            v += 1;
        }
    }
    let tangent = model
        .tangent_names()
        .into_iter()
        .enumerate()
        .filter(|(_, n)| !coordinates.contains_key(n))
        .map(|(i, n)| (n, i))
        .collect();
    let mut c = Checker {
        sink: Sink::new(&spec.source),
        model,
        coordinates,
        tangent,
        coordinate_names: names,
        frame_names: model.frames.iter().map(|f| f.name.clone()).collect(),
        frames: BTreeMap::new(),
    };
    for (i, f) in model.frames.iter().enumerate() {
        c.frames.entry(f.name.as_str()).or_insert(i);
    }

    let constraints: Vec<_> = spec
        .constraints
        .iter()
        .filter_map(|k| c.constraint(k))
        .collect();
    let actuated: Vec<usize> = spec
        .actuated
        .iter()
        .filter_map(|a| c.coordinate(a, "actuated joint").map(|x| x.v))
        .collect();
    let mut notes = Vec::new();
    let (q0, v0) = c.operating_point(&spec.operating_point, &mut notes);
    let nw = spec.disturbances.len();
    let sensors: Vec<_> = spec
        .sensors
        .iter()
        .filter_map(|s| c.sensor(s, nw))
        .collect();
    let disturbances: Vec<_> = spec
        .disturbances
        .iter()
        .filter_map(|d| c.disturbance(d))
        .collect();
    let loads = c.loads(spec, &actuated);
    let output_weights = match &spec.output.c1 {
        ActiveOutput::Weights(rows) => Some(rows.iter().filter_map(|r| c.terms(r)).collect()),
        ActiveOutput::Block(_) => None,
    };
    let output_effort = c.effort(spec);
    let output_contact = c.contact_weights(spec);
    c.dimensions(spec);
    c.limits(&spec.operating_point, &mut notes);
    let Checker { sink, .. } = c;
    sink.into_result(CheckedSpec {
        spec: spec.clone(),
        q0,
        v0,
        actuated,
        constraints,
        sensors,
        disturbances,
        loads,
        output_weights,
        output_effort,
        output_contact,
        notes,
    })
}

impl Checker<'_, '_> {
    fn frame(&mut self, name: &Name, role: &str) -> Option<usize> {
        if let Some(&i) = self.frames.get(name.name.as_str()) {
            return Some(i);
        }
        let help = suggest::help(
            &name.name,
            self.frame_names.iter().map(String::as_str),
            "the URDF's links",
        );
        self.sink.push(
            ErrorKind::UnknownName,
            &name.span,
            format!(
                "{role} `{}` is not a link of robot `{}`",
                suggest::shorten(&name.name),
                self.model.name
            ),
            "unknown link",
            help,
        );
        None
    }

    fn coordinate(&mut self, name: &Name, role: &str) -> Option<Coordinate> {
        if let Some(c) = self.coordinates.get(&name.name) {
            return Some(*c);
        }
        self.unknown_coordinate(&name.name, &name.span, role, "");
        None
    }

    fn unknown_coordinate(&mut self, name: &str, span: &Span, role: &str, prefix: &str) {
        // A multi-DoF joint's name: point at its coordinates.
        let help = if let Some(j) = self.model.joints.iter().find(|j| j.name == name) {
            let list: Vec<String> = j
                .kind
                .dof_suffixes()
                .iter()
                .map(|s| format!("`{prefix}{name}.{s}`"))
                .collect();
            Some(format!(
                "`{name}` has several coordinates; name one of {}",
                list.join(", ")
            ))
        } else {
            let candidates: Vec<String> = self
                .coordinate_names
                .iter()
                .map(|c| format!("{prefix}{c}"))
                .collect();
            suggest::help(
                &format!("{prefix}{name}"),
                candidates.iter().map(String::as_str),
                "the model's coordinates",
            )
        };
        self.sink.push(
            ErrorKind::UnknownName,
            span,
            format!(
                "{role} `{prefix}{name}` is not a coordinate of robot `{}`",
                self.model.name
            ),
            "unknown coordinate",
            help,
        );
    }

    /// The effort weights in the order of u; a table's names must be actuated coordinates.
    fn effort(&mut self, spec: &Spec) -> Vec<f64> {
        let mut w = vec![0.0; spec.actuated.len()];
        match &spec.output.effort {
            Effort::None => {}
            Effort::All(x) => w.iter_mut().for_each(|v| *v = *x),
            Effort::Each(each) => {
                for (name, x) in each {
                    match spec.actuated.iter().position(|a| a.name == name.name) {
                        Some(k) => w[k] = *x,
                        None => {
                            let help = suggest::help(
                                &name.name,
                                spec.actuated.iter().map(|a| a.name.as_str()),
                                "the actuated coordinates",
                            );
                            let what = if self.coordinates.contains_key(&name.name) {
                                "is a coordinate but not actuated (not in `actuated`)"
                            } else {
                                "is not an actuated coordinate"
                            };
                            self.sink.push(
                                ErrorKind::UnknownName,
                                &name.span,
                                format!("[output] `effort`: `{}` {what}", name.name),
                                "not actuated",
                                help,
                            );
                        }
                    }
                }
            }
        }
        w
    }

    /// The contact weights in the order of the ground contacts; a table's names must be
    /// ground contacts, and a weight needs at least one.
    fn contact_weights(&mut self, spec: &Spec) -> Vec<f64> {
        let ground: Vec<&str> = spec
            .constraints
            .iter()
            .filter(|c| c.contact.ground().is_some())
            .map(|c| c.name.name.as_str())
            .collect();
        let mut w = vec![0.0; ground.len()];
        let span = match &spec.output.contact {
            RowWeights::None => return w,
            RowWeights::All(x) => {
                w.iter_mut().for_each(|v| *v = *x);
                spec.output.contact_span.clone()
            }
            RowWeights::Each(each) => {
                for (name, x) in each {
                    match ground.iter().position(|g| *g == name.name) {
                        Some(k) => w[k] = *x,
                        None => {
                            let help = suggest::help(
                                &name.name,
                                ground.iter().copied(),
                                "the ground contacts",
                            );
                            let bilateral =
                                spec.constraints.iter().any(|c| c.name.name == name.name);
                            let (what, help) = if bilateral {
                                (
                                    "is a bilateral constraint, not a ground contact",
                                    Some(format!(
                                        "contact outputs weigh the forces of feet on the floor: write `contact = \"ground\"` \
                                         (and a `friction`) in the [[constraint]] `{}`, or remove it here",
                                        name.name
                                    )),
                                )
                            } else {
                                ("is not a ground contact", help)
                            };
                            self.sink.push(
                                ErrorKind::UnknownName,
                                &name.span,
                                format!("[output] `contact`: `{}` {what}", name.name),
                                "not a ground contact",
                                help,
                            );
                        }
                    }
                }
                return w;
            }
        };
        if ground.is_empty() {
            self.sink.push(
                ErrorKind::InvalidValue,
                &span,
                "[output] `contact` weighs the ground contacts, but no [[constraint]] is one",
                "no ground contact",
                Some(
                    "write `contact = \"ground\"` and a `friction` in the [[constraint]] of each foot on the floor, \
                     or remove `contact` from [output]"
                        .into(),
                ),
            );
        }
        w
    }

    fn constraint(&mut self, c: &Constraint) -> Option<ResolvedConstraint> {
        match &c.kind {
            ConstraintKind::Pin {
                link,
                point,
                axes,
                target,
            } => Some(ResolvedConstraint::Pin {
                frame: self.frame(link, "constraint link")?,
                point: *point,
                axes: axes.clone(),
                target: *target,
            }),
            ConstraintKind::Weld {
                link,
                point,
                axes,
                target,
            } => Some(ResolvedConstraint::Weld {
                frame: self.frame(link, "constraint link")?,
                point: *point,
                axes: axes.clone(),
                target: *target,
            }),
            ConstraintKind::Tie {
                link,
                point,
                other_link,
                other_point,
                axes,
                target,
            } => {
                let frame = self.frame(link, "constraint link");
                let other = self.frame(other_link, "constraint other_link");
                if let (Some(a), Some(b)) = (frame, other) {
                    if self.model.frames[a].body == self.model.frames[b].body {
                        self.sink.push(
                            ErrorKind::InvalidValue,
                            &other_link.span,
                            format!(
                                "constraint `{}` ties `{}` to `{}`, which are the same rigid body",
                                c.name.name, link.name, other_link.name
                            ),
                            "same body as `link`",
                            Some(
                                "a tie between two points of one rigid body constrains nothing"
                                    .into(),
                            ),
                        );
                        return None;
                    }
                }
                Some(ResolvedConstraint::Tie {
                    frame: frame?,
                    point: *point,
                    other_frame: other?,
                    other_point: *other_point,
                    axes: axes.clone(),
                    target: *target,
                })
            }
            ConstraintKind::Joint { joint, target } => Some(ResolvedConstraint::Joint {
                v_index: self.coordinate(joint, "locked joint")?.v,
                target: *target,
            }),
        }
    }

    fn terms(&mut self, terms: &[Term]) -> Option<Vec<StateTerm>> {
        let mut out = Vec::new();
        let mut ok = true;
        for t in terms {
            let prefix = match t.part {
                StatePart::Position => "q.",
                StatePart::Velocity => "v.",
            };
            let tangent = match t.part {
                StatePart::Position => self.tangent.get(&t.coordinate).copied(),
                StatePart::Velocity => None,
            };
            match self.coordinates.get(&t.coordinate).map(|c| c.v).or(tangent) {
                Some(index) => out.push(StateTerm {
                    part: t.part,
                    index,
                    coefficient: t.coefficient,
                }),
                None => {
                    let (coordinate, span) = (t.coordinate.clone(), t.span.clone());
                    self.unknown_coordinate(&coordinate, &span, "state", prefix);
                    ok = false;
                }
            }
        }
        ok.then_some(out)
    }

    fn sensor(&mut self, s: &Sensor, nw: usize) -> Option<ResolvedSensor> {
        let measurement = match &s.measurement {
            Measurement::Linear(t) => ResolvedMeasurement::Linear(self.terms(t)?),
            Measurement::Orientation { frame, axis } => ResolvedMeasurement::Orientation {
                frame: self.frame(frame, "sensor frame")?,
                axis: *axis,
            },
            Measurement::AngularRate { frame, axis } => ResolvedMeasurement::AngularRate {
                frame: self.frame(frame, "sensor frame")?,
                axis: *axis,
            },
        };
        Some(ResolvedSensor {
            measurement,
            noise: s.noise_row(nw),
        })
    }

    fn disturbance(&mut self, d: &Disturbance) -> Option<ResolvedDisturbance> {
        match &d.kind {
            DisturbanceKind::Force {
                link,
                point,
                direction,
            } => Some(ResolvedDisturbance::Force {
                frame: self.frame(link, "disturbance link")?,
                point: *point,
                direction: *direction,
            }),
            DisturbanceKind::Joint { joint } => Some(ResolvedDisturbance::Joint {
                v_index: self.coordinate(joint, "disturbance joint")?.v,
            }),
        }
    }

    fn loads(&mut self, spec: &Spec, actuated: &[usize]) -> Vec<ResolvedLoad> {
        let mut out = Vec::new();
        if spec.loads.estimate == LoadEstimate::Actuated {
            for &v in actuated {
                out.push(ResolvedLoad {
                    name: self.coordinate_names[v].clone(),
                    map: ResolvedDisturbance::Joint { v_index: v },
                });
            }
        }
        for l in &spec.loads.entries {
            if out.iter().any(|o| o.name == l.name.name) {
                self.sink.push(
                    ErrorKind::Duplicate,
                    &l.name.span,
                    format!(
                        "load `{}` is already estimated by `[loads] estimate = \"actuated\"`",
                        l.name.name
                    ),
                    "a second load of this name",
                    Some("give this `[[load]]` another `name`, or remove it".into()),
                );
                continue;
            }
            let d = Disturbance {
                name: l.name.clone(),
                kind: l.kind.clone(),
                span: l.span.clone(),
            };
            if let Some(map) = self.disturbance(&d) {
                out.push(ResolvedLoad {
                    name: l.name.name.clone(),
                    map,
                });
            }
        }
        out
    }

    fn operating_point(
        &mut self,
        op: &OperatingPoint,
        notes: &mut Vec<String>,
    ) -> (Vec<f64>, Vec<f64>) {
        let mut q: Vec<f64> = self.model.neutral().iter().copied().collect();
        let mut v = vec![0.0; self.model.nv];
        // The orientation of each floating joint, by the one form it is written in,
        // applied after all entries are read.
        let mut orientations: BTreeMap<usize, Orientation> = BTreeMap::new();
        let mut set_by_user = vec![false; self.model.joints.len()];
        for (name, value) in &op.q {
            let Some((joint, entry)) = self.q_entry(name) else {
                continue;
            };
            set_by_user[joint] = true;
            let idx = self.model.joints[joint].idx_q;
            let form = match entry {
                QEntry::Slot(k) => {
                    if let Some(x) = q.get_mut(idx + k) {
                        *x = value.value;
                    }
                    continue;
                }
                QEntry::Quaternion(k) => Orientation::Quaternion([None; 4], k),
                QEntry::Rpy(k) => Orientation::Rpy(Vector3::zeros(), k),
                QEntry::RotationVector(k) => Orientation::RotationVector(Vector3::zeros(), k),
            };
            let slot = orientations.entry(joint).or_insert(form.clone());
            if !slot.add(&form, value.value) {
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &name.span,
                    format!(
                        "`{}` mixes two ways of writing the orientation of floating joint `{}`",
                        name.name, self.model.joints[joint].name
                    ),
                    "second orientation form",
                    Some(format!(
                        "write it one way: `{j}.roll`/`.pitch`/`.yaw` (fixed-axis, rad), or `{j}.qx`/`.qy`/`.qz`/`.qw` (a quaternion), or the rotation vector `{j}.wx`/`.wy`/`.wz` (rad)",
                        j = self.model.joints[joint].name
                    )),
                );
            }
        }
        for (j, o) in orientations {
            let joint = &self.model.joints[j];
            let quat = match o.rotation() {
                Ok((quat, norm)) => {
                    if (norm - 1.0).abs() > 1e-9 {
                        notes.push(format!(
                            "operating point: the quaternion of `{}` has norm {norm} and is used normalized",
                            joint.name
                        ));
                    }
                    quat
                }
                Err(()) => {
                    let at =
                        op.q.iter()
                            .find(|(n, _)| n.name.starts_with(&format!("{}.q", joint.name)))
                            .map_or(0..0, |(n, _)| n.span.clone());
                    self.sink.push(
                        ErrorKind::InvalidValue,
                        &at,
                        format!(
                            "the quaternion of floating joint `{}` in [operating_point] q is zero",
                            joint.name
                        ),
                        "here",
                        Some(
                            "give a unit quaternion (qx, qy, qz, qw), e.g. qw = 1 for the identity"
                                .into(),
                        ),
                    );
                    continue;
                }
            };
            for (i, x) in quat.coords.iter().enumerate() {
                if let Some(slot) = q.get_mut(joint.idx_q + 3 + i) {
                    *slot = *x;
                }
            }
        }
        self.apply_mimics(&mut q, &set_by_user, notes);
        for (name, value) in &op.v {
            if let Some(c) = self.coordinate(name, "operating-point velocity") {
                if let Some(x) = v.get_mut(c.v) {
                    *x = value.value;
                }
            }
        }
        (q, v)
    }

    /// A name of `[operating_point] q`: a 1-DoF joint's name, a planar joint's `.x .y
    /// .theta`, a floating joint's `.x .y .z`, `.qx .qy .qz .qw`, `.roll .pitch .yaw`, or
    /// the older `.vx .vy .vz` (position) and `.wx .wy .wz` (rotation vector). An unknown
    /// name is reported and gives `None`.
    fn q_entry(&mut self, name: &Name) -> Option<(usize, QEntry)> {
        if let Some((joint, suffix)) = name.name.rsplit_once('.') {
            if let Some(j) = self.model.joint_index(joint) {
                if matches!(self.model.joints[j].kind, JointKind::Floating) {
                    let entry = match suffix {
                        "x" | "vx" => Some(QEntry::Slot(0)),
                        "y" | "vy" => Some(QEntry::Slot(1)),
                        "z" | "vz" => Some(QEntry::Slot(2)),
                        "qx" => Some(QEntry::Quaternion(0)),
                        "qy" => Some(QEntry::Quaternion(1)),
                        "qz" => Some(QEntry::Quaternion(2)),
                        "qw" => Some(QEntry::Quaternion(3)),
                        "roll" => Some(QEntry::Rpy(0)),
                        "pitch" => Some(QEntry::Rpy(1)),
                        "yaw" => Some(QEntry::Rpy(2)),
                        "wx" => Some(QEntry::RotationVector(0)),
                        "wy" => Some(QEntry::RotationVector(1)),
                        "wz" => Some(QEntry::RotationVector(2)),
                        _ => None,
                    };
                    if let Some(e) = entry {
                        return Some((j, e));
                    }
                    let joint = &self.model.joints[j].name;
                    self.sink.push(
                        ErrorKind::UnknownName,
                        &name.span,
                        format!(
                            "operating-point coordinate `{}` is not a coordinate of floating joint `{joint}`",
                            name.name
                        ),
                        "unknown coordinate",
                        Some(format!(
                            "name the position `{joint}.x`, `.y`, `.z` and the orientation `{joint}.roll`, `.pitch`, `.yaw` (rad) or `{joint}.qx`, `.qy`, `.qz`, `.qw`"
                        )),
                    );
                    return None;
                }
            }
        }
        let c = self.coordinate(name, "operating-point coordinate")?;
        Some((c.joint, QEntry::Slot(c.k)))
    }

    /// Sets every mimicking coordinate the spec leaves unset to its relation
    /// q = multiplier·q_source + offset, so that q₀ is on the mimic constraints by
    /// construction; notes each one that moves.
    fn apply_mimics(&self, q: &mut [f64], set_by_user: &[bool], notes: &mut Vec<String>) {
        // A mimic may follow a mimic: repeat until the chain has propagated.
        for _ in 0..self.model.mimics.len() {
            for m in &self.model.mimics {
                if set_by_user.get(m.joint).copied().unwrap_or(true) {
                    continue;
                }
                let (Some(target), Some(source)) = (
                    self.model.joints.get(m.joint),
                    self.model.joints.get(m.source),
                ) else {
                    continue;
                };
                if target.kind.nq() != 1 || source.kind.nq() != 1 {
                    continue;
                }
                if let Some(&s) = q.get(source.idx_q) {
                    if let Some(t) = q.get_mut(target.idx_q) {
                        *t = m.multiplier * s + m.offset;
                    }
                }
            }
        }
        for m in &self.model.mimics {
            if set_by_user.get(m.joint).copied().unwrap_or(true) {
                continue;
            }
            let target = &self.model.joints[m.joint];
            let value = q.get(target.idx_q).copied().unwrap_or(0.0);
            if value != 0.0 {
                notes.push(format!(
                    "operating point: {} = {}·{} + {} = {value} (its URDF <mimic>; set `{}` in [operating_point] q to override)",
                    target.name, m.multiplier, self.model.joints[m.source].name, m.offset, target.name
                ));
            }
        }
    }

    fn limits(&self, op: &OperatingPoint, notes: &mut Vec<String>) {
        for (name, value) in &op.q {
            let Some(c) = self.coordinates.get(&name.name) else {
                continue;
            };
            let joint = &self.model.joints[c.joint];
            if joint.kind.nv() != 1 {
                continue;
            }
            let l = &joint.limits;
            let below = l.lower.is_some_and(|lo| value.value < lo);
            let above = l.upper.is_some_and(|hi| value.value > hi);
            if below || above {
                notes.push(format!(
                    "{}: operating point {} = {} is outside the URDF limits [{}, {}]",
                    self.sink.source.location(name.span.start),
                    name.name,
                    value.value,
                    l.lower.unwrap_or(f64::NEG_INFINITY),
                    l.upper.unwrap_or(f64::INFINITY)
                ));
            }
        }
    }

    /// Sizes that need the model: a user basis has 2·nv rows.
    fn dimensions(&mut self, spec: &Spec) {
        let n = 2 * self.model.nv;
        // C₂'s width depends on the static-state model and the reductions, so the
        // linearization stage checks it.
        let bases = [
            (
                "basis",
                &spec.linearization.basis,
                &spec.linearization.basis_span,
            ),
            (
                "static_basis",
                &spec.linearization.static_basis,
                &spec.linearization.static_basis_span,
            ),
        ];
        for (key, basis, span) in bases {
            if let Some(b) = basis {
                if b.len() != n {
                    self.sink.push(
                        ErrorKind::Dimension,
                        span,
                        format!(
                            "[linearization] `{key}` has {} rows but n = 2·nv = {n}",
                            b.len()
                        ),
                        "here",
                        Some("write it row by row: one row per state of x = (δq, v)".into()),
                    );
                }
            }
        }
    }
}
