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
    let mut c = Checker {
        sink: Sink::new(&spec.source),
        model,
        coordinates,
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
    let (q0, v0) = c.operating_point(&spec.operating_point);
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
    c.dimensions(spec);
    let mut notes = Vec::new();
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
                name.name, self.model.name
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
            match self.coordinates.get(&t.coordinate) {
                Some(c) => out.push(StateTerm {
                    part: t.part,
                    index: c.v,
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

    fn operating_point(&mut self, op: &OperatingPoint) -> (Vec<f64>, Vec<f64>) {
        let mut q: Vec<f64> = self.model.neutral().iter().copied().collect();
        let mut v = vec![0.0; self.model.nv];
        // Rotation vectors of floating joints, applied after all entries are read.
        let mut rotations: BTreeMap<usize, Vector3<f64>> = BTreeMap::new();
        for (name, value) in &op.q {
            let Some(c) = self.coordinate(name, "operating-point coordinate") else {
                continue;
            };
            let joint = &self.model.joints[c.joint];
            match joint.kind {
                JointKind::Floating if c.k >= 3 => {
                    rotations.entry(c.joint).or_insert_with(Vector3::zeros)[c.k - 3] = value.value;
                }
                _ => {
                    if let Some(x) = q.get_mut(joint.idx_q + c.k) {
                        *x = value.value;
                    }
                }
            }
        }
        for (j, r) in rotations {
            let quat = UnitQuaternion::from_scaled_axis(r);
            let idx = self.model.joints[j].idx_q + 3;
            for (i, x) in quat.coords.iter().enumerate() {
                if let Some(slot) = q.get_mut(idx + i) {
                    *slot = *x;
                }
            }
        }
        for (name, value) in &op.v {
            if let Some(c) = self.coordinate(name, "operating-point velocity") {
                if let Some(x) = v.get_mut(c.v) {
                    *x = value.value;
                }
            }
        }
        (q, v)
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
