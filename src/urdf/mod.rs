//! Stage `urdf`: reading and validating URDF text, with source positions for errors.
//!
//! [`load_file`] and [`load_str`] read a URDF (never running xacro), check it, and return
//! a [`LoadedUrdf`]: the text, the `urdf_rs::Robot`, the kinematic [`Model`] and the
//! warnings, plus a [`SourceMap`] through which later stages (e.g. the constraint spec,
//! which names links and joints) point their own diagnostics at the URDF.
//!
//! Every problem is collected before failing: the error, [`UrdfErrors`], holds one
//! [`UrdfError`] per problem in file order, each naming `file:line:column` in its message
//! and carrying a labelled span, a code (`hinfgen::urdf::…`) and a help text.
//!
//! Checked: well-formed XML, nested at most [`MAX_NESTING`] elements deep (checked on
//! roxmltree's tree before urdf-rs, whose readers recurse, sees the text); no xacro left (`<xacro:…>`, `${…}`, `$(…)`); a `<robot>`
//! root; required names and elements; unique link and joint names; parent and child
//! links exist; one parent per link, one root link, no cycle; finite numbers in
//! `<inertial>`, `<origin>`, `<axis>`, `<limit>`, `<dynamics>` and `<mimic>`; mass ≥ 0;
//! inertia positive semi-definite with principal moments satisfying the triangle
//! inequality (relative tolerance [`inertia::RELATIVE_TOLERANCE`]), except on a link of
//! negligible mass (below [`PLACEHOLDER_MASS_FRACTION`] of the robot's), whose
//! non-physical inertia is a placeholder: a warning, the inertia kept as written when it is
//! positive semi-definite (as Pinocchio loads it) and its negative moments set to zero
//! otherwise; a triangle violation on a link of real mass hanging on a fixed joint is
//! judged on the body it folds into (a warning when that body's summed inertia is
//! physical, as Pinocchio loads it); a non-zero axis for
//! revolute, continuous, prismatic and planar joints; known, supported joint types
//! (`spherical` is refused); lower ≤ upper limits; mimics naming an existing movable
//! joint. Warnings: negative damping (anti-damping), a `<mimic>` on a fixed joint, a
//! placeholder inertia, a welded link's non-physical inertia.
//!
//! # Limitations
//!
//! - `<visual>`, `<collision>`, `<material>`, `<calibration>`, `<safety_controller>`,
//!   `<transmission>` and `<gazebo>` are not checked by hinfgen (they do not enter the
//!   dynamics); should urdf-rs reject one of them, the error points at `<robot>` with
//!   urdf-rs's message, since urdf-rs keeps no positions.
//! - Only the first `<inertial>`, `<axis>`, `<limit>`, `<dynamics>` and `<mimic>` of an
//!   element are read, as urdf-rs does.

mod error;
pub mod inertia;
mod read;
mod source;
mod validate;
mod xacro;
mod xml;

use std::path::Path;

use miette::{NamedSource, SourceSpan};

pub use error::{Src, UrdfError, UrdfErrors, UrdfWarning};
pub use source::{ElementSpans, Location, SourceFile, SourceMap, SourceText};
pub use validate::PLACEHOLDER_MASS_FRACTION;
pub use xml::MAX_NESTING;

use crate::model::{Base, Model, ModelError};
use source::span;

/// A URDF that passed every check, with its text, parsed forms and source map.
#[derive(Debug, Clone)]
pub struct LoadedUrdf {
    /// The text and the name (path) it was loaded under.
    pub source: SourceFile,
    /// The URDF as urdf-rs reads it.
    pub robot: urdf_rs::Robot,
    /// The kinematic tree.
    pub model: Model,
    /// Non-fatal findings, in file order.
    pub warnings: Vec<UrdfWarning>,
    /// Where each link and joint is defined.
    pub source_map: SourceMap,
}

impl LoadedUrdf {
    /// The name (path) the URDF was loaded under.
    pub fn name(&self) -> &str {
        self.source.name()
    }

    /// The URDF text.
    pub fn text(&self) -> &str {
        self.source.text()
    }

    /// The text as a miette source, for diagnostics of later stages that point here.
    pub(crate) fn named_source(&self) -> NamedSource<SourceText> {
        self.source.named_source()
    }

    /// The start tag of `<link name=…>`.
    pub fn link_span(&self, name: &str) -> Option<SourceSpan> {
        self.source_map.link_span(name)
    }

    /// The start tag of `<joint name=…>`.
    pub fn joint_span(&self, name: &str) -> Option<SourceSpan> {
        self.source_map.joint_span(name)
    }

    /// An attribute value of a link or of an element inside it, e.g. `"inertial/mass/value"`.
    pub fn link_attr_span(&self, name: &str, path: &str) -> Option<SourceSpan> {
        self.source_map.link_attr_span(name, path)
    }

    /// An attribute value of a joint or of an element inside it, e.g. `"limit/lower"`.
    pub fn joint_attr_span(&self, name: &str, path: &str) -> Option<SourceSpan> {
        self.source_map.joint_attr_span(name, path)
    }

    /// This URDF with the root attached as `base` says: unchanged for [`Base::Fixed`], a
    /// free-flyer root joint for [`Base::Floating`] (an error naming the URDF's own
    /// floating joint when it already has one).
    pub fn with_base(mut self, base: Base) -> Result<LoadedUrdf, UrdfErrors> {
        if base == Base::Fixed {
            return Ok(self);
        }
        match self.model.with_free_flyer() {
            Ok(model) => {
                if let Some((link, joint, child)) = massless_floating_root(&self.model) {
                    let at = self.link_span(&link).unwrap_or_else(|| span(0..0));
                    self.warnings.push(UrdfWarning::MasslessFloatingRoot {
                        at: self.location(at),
                        link,
                        joint,
                        child,
                        src: self.named_source(),
                        span: at,
                    });
                }
                self.model = model;
                Ok(self)
            }
            Err(ModelError::AlreadyFloating(joint)) => {
                let at = self.joint_span(&joint).unwrap_or_else(|| span(0..0));
                Err(UrdfErrors::one(
                    self.name(),
                    UrdfError::AlreadyFloating {
                        at: self.location(at),
                        joint,
                        src: self.named_source(),
                        span: at,
                    },
                ))
            }
            Err(e) => Err(UrdfErrors::one(
                self.name(),
                UrdfError::Model {
                    at: self.location(span(0..0)),
                    message: e.to_string(),
                    src: self.named_source(),
                    span: span(0..0),
                },
            )),
        }
    }

    /// The `file:line:column` where a span starts.
    pub fn location(&self, span: SourceSpan) -> Location {
        self.source.location(span.offset())
    }
}

/// Reads and checks the URDF file at `path`. Never panics; every problem found is in the
/// error, in file order.
pub fn load_file(path: impl AsRef<Path>) -> Result<LoadedUrdf, UrdfErrors> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| {
        UrdfErrors::one(
            &name,
            UrdfError::Io {
                path: name.clone(),
                message: e.to_string(),
            },
        )
    })?;
    match String::from_utf8(bytes) {
        Ok(text) => load_source(SourceFile::new(name, text)),
        Err(e) => {
            let valid = e.utf8_error().valid_up_to();
            let byte = e.as_bytes().get(valid).copied().unwrap_or(0);
            let file = SourceFile::new(name, String::from_utf8_lossy(e.as_bytes()).into_owned());
            // the lossy text has the same bytes up to the first invalid one
            let err = UrdfError::NotUtf8 {
                at: file.location(valid),
                byte,
                src: file.named_source(),
                span: span(valid..valid),
            };
            Err(UrdfErrors::one(file.name(), err))
        }
    }
}

/// Checks URDF `text`, naming it `name` in messages (e.g. its path). Never panics.
pub fn load_str(name: &str, text: &str) -> Result<LoadedUrdf, UrdfErrors> {
    load_source(SourceFile::new(name, text))
}

fn load_source(file: SourceFile) -> Result<LoadedUrdf, UrdfErrors> {
    let doc = xml::parse(&file).map_err(|e| UrdfErrors::one(file.name(), *e))?;
    if let Some(e) = xacro::check(&file, &doc) {
        return Err(UrdfErrors::one(file.name(), e));
    }
    let checked = validate::validate(&file, &doc);
    if !checked.errors.is_empty() {
        return Err(UrdfErrors {
            file: file.name().to_string(),
            errors: checked.errors,
            warnings: checked.warnings,
        });
    }
    // The document is not needed past this point: free it before urdf-rs reads the text.
    let pieces = read::pieces(&doc);
    drop(doc);
    let robot_span = span(checked.robot.clone());
    let fail = |e: UrdfError| UrdfErrors {
        file: file.name().to_string(),
        errors: vec![e],
        warnings: Vec::new(),
    };
    let robot = read::robot(file.text(), &checked.robot, pieces.as_deref()).map_err(|e| {
        fail(UrdfError::Parser {
            at: file.location(robot_span.offset()),
            message: e.to_string(),
            src: file.named_source(),
            span: robot_span,
        })
    })?;
    // `robot` stays as urdf-rs reads the text; only the model sees clipped placeholders.
    let built = if checked.clip_inertia.is_empty() {
        Model::from_urdf(&robot)
    } else {
        let mut clipped = robot.clone();
        clip_placeholder_inertias(&mut clipped, &checked.clip_inertia);
        Model::from_urdf(&clipped)
    };
    let model = built.map_err(|e| {
        let at = model_error_span(&checked.map, &e).unwrap_or(robot_span);
        fail(UrdfError::Model {
            at: file.location(at.offset()),
            message: e.to_string(),
            src: file.named_source(),
            span: at,
        })
    })?;
    let mut warnings = checked.warnings;
    let mut welded_errors = Vec::new();
    for w in &checked.welded {
        let at = span(w.tag.clone());
        let body = model
            .frame_index(&w.link)
            .map(|f| &model.bodies[model.frames[f].body]);
        let body_ok = body.and_then(|b| {
            let i = &b.inertia;
            let problem = inertia::check(
                i[(0, 0)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 1)],
                i[(1, 2)],
                i[(2, 2)],
            );
            problem.is_none().then_some(b)
        });
        match body_ok {
            Some(b) => warnings.push(UrdfWarning::WeldedInertia {
                at: file.location(at.offset()),
                link: w.link.clone(),
                moments: inertia::format_moments(&w.moments),
                body: b.name.clone(),
                body_moments: inertia::format_moments(&inertia::moments(&b.inertia)),
                src: file.named_source(),
                span: at,
            }),
            None => welded_errors.push(UrdfError::InertiaTriangle {
                at: file.location(at.offset()),
                link: w.link.clone(),
                moments: inertia::format_moments(&w.moments),
                violation: format!(
                    "{} + {} < {}, and the body it is welded to sums to no physical inertia either",
                    inertia::short(w.moments[0]),
                    inertia::short(w.moments[1]),
                    inertia::short(w.moments[2])
                ),
                src: file.named_source(),
                span: at,
            }),
        }
    }
    if !welded_errors.is_empty() {
        return Err(UrdfErrors {
            file: file.name().to_string(),
            errors: welded_errors,
            warnings,
        });
    }
    warnings.extend(massless_joints(&model).into_iter().map(|(joint, link)| {
        let at = checked.map.joint_span(&joint).unwrap_or(robot_span);
        UrdfWarning::MasslessJoint {
            at: file.location(at.offset()),
            joint,
            link,
            src: file.named_source(),
            span: at,
        }
    }));
    Ok(LoadedUrdf {
        source: file.clone(),
        robot,
        model,
        warnings,
        source_map: checked.map,
    })
}

/// (joint, child link) of every movable joint whose subtree carries no mass and no
/// inertia. One pass from the leaves up: the model numbers every body after its parent.
fn massless_joints(model: &Model) -> Vec<(String, String)> {
    let n = model.bodies.len();
    let mut heavy: Vec<bool> = model
        .bodies
        .iter()
        .map(|b| b.mass > 0.0 || b.inertia.iter().any(|&x| x != 0.0))
        .collect();
    for j in model.joints.iter().rev() {
        if j.body < n && j.parent < n && heavy[j.body] {
            heavy[j.parent] = true;
        }
    }
    model
        .joints
        .iter()
        .filter(|j| j.body < n && !heavy[j.body])
        .map(|j| (j.name.clone(), model.bodies[j.body].name.clone()))
        .collect()
}

/// (root link, joint, child link) when the root body of a fixed-base `model` has no mass
/// and no inertia and carries everything else through one movable joint: every motion of
/// that joint is also a free-flyer motion, so with a free flyer on the root the two undo
/// each other and move no mass.
fn massless_floating_root(model: &Model) -> Option<(String, String, String)> {
    let root = model.bodies.first()?;
    if root.mass > 0.0 || root.inertia.iter().any(|&x| x != 0.0) {
        return None;
    }
    let mut children = model.joints.iter().filter(|j| j.parent == 0);
    let (j, None) = (children.next()?, children.next()) else {
        return None;
    };
    Some((
        root.name.clone(),
        j.name.clone(),
        model.bodies[j.body].name.clone(),
    ))
}

/// Makes the placeholder inertias validation accepted with a negative principal moment
/// positive semi-definite (their warning says so).
fn clip_placeholder_inertias(robot: &mut urdf_rs::Robot, links: &[String]) {
    for link in robot.links.iter_mut().filter(|l| links.contains(&l.name)) {
        let i = &mut link.inertial.inertia;
        let m = nalgebra::Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        let c = inertia::clip_to_semidefinite(m);
        (i.ixx, i.ixy, i.ixz) = (c[(0, 0)], c[(0, 1)], c[(0, 2)]);
        (i.iyy, i.iyz, i.izz) = (c[(1, 1)], c[(1, 2)], c[(2, 2)]);
    }
}

/// The element a model error is about, where it names one.
fn model_error_span(map: &SourceMap, e: &ModelError) -> Option<SourceSpan> {
    match e {
        ModelError::MissingLink { joint, .. }
        | ModelError::MimicSource { joint, .. }
        | ModelError::ZeroAxis(joint)
        | ModelError::Unsupported(joint, _) => map.joint_span(joint),
        ModelError::Unreachable(link) => map.link_span(link),
        _ => None,
    }
}
