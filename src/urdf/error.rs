//! Diagnostics of the `urdf` stage: every problem names `file:line:column` in its
//! message, carries the source text and a labelled span, a stable code and a help text.

use std::fmt;

use crate::lever::Lever;

use miette::{Diagnostic, LabeledSpan, NamedSource, SourceSpan};

use super::source::{Location, SourceText};

/// The source text of a diagnostic (the URDF file, with its name).
pub type Src = NamedSource<SourceText>;

/// One problem in a URDF file that prevents loading it.
#[derive(Debug, Clone, thiserror::Error, Diagnostic)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file could not be read.
    #[error("{path}: cannot read the URDF: {message}")]
    #[diagnostic(
        code(hinfgen::urdf::io),
        help("check the path and the file's permissions")
    )]
    Io {
        /// The path as given.
        path: String,
        /// The operating system's message.
        message: String,
    },

    /// The file's bytes are not UTF-8 (a URDF saved as Latin-1, say): no XML parser reads it.
    #[error("{at}: the file is not UTF-8: byte 0x{byte:02X} here starts no UTF-8 character")]
    #[diagnostic(
        code(hinfgen::urdf::encoding),
        help("save the URDF as UTF-8 (e.g. `iconv -f latin1 -t utf-8 in.urdf > out.urdf`); an accented letter in a comment or a name is the usual cause")
    )]
    NotUtf8 {
        /// Where the first byte that is not UTF-8 is.
        at: Location,
        /// That byte.
        byte: u8,
        /// The URDF text (invalid bytes shown as U+FFFD).
        #[source_code]
        src: Src,
        /// The byte's position.
        #[label("not UTF-8")]
        span: SourceSpan,
    },

    /// The text is not well-formed XML.
    #[error("{at}: malformed XML: {message}")]
    #[diagnostic(
        code(hinfgen::urdf::xml),
        help("fix the XML syntax here (every element needs a closing tag or `/>`, attribute values need quotes)")
    )]
    Xml {
        /// Where the XML parser stopped.
        at: Location,
        /// What the parser found.
        message: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The position of the problem.
        #[label("here")]
        span: SourceSpan,
    },

    /// Elements are nested deeper than hinfgen reads (a hostile or broken file: a real
    /// URDF nests about five levels).
    #[error(
        "{at}: `<{element}>` is nested more than {limit} elements deep, deeper than hinfgen reads"
    )]
    #[diagnostic(
        code(hinfgen::urdf::too_deep),
        help("a URDF nests only a few levels (`robot` / `link` / `visual` / `geometry` / `mesh`): look for elements that are opened but never closed, e.g. `<link>` written for `<link/>`")
    )]
    TooDeep {
        /// The start of the first element past the limit.
        at: Location,
        /// That element's name.
        element: String,
        /// The deepest nesting accepted.
        limit: usize,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// That element's start tag.
        #[label("more than {limit} levels deep")]
        span: SourceSpan,
    },

    /// The root element is not `<robot>`.
    #[error("{at}: the root element is `<{found}>`, but a URDF's root element must be `<robot>`")]
    #[diagnostic(
        code(hinfgen::urdf::not_robot),
        help("wrap the links and joints in `<robot name=\"…\">…</robot>`")
    )]
    NotRobot {
        /// Where the root element starts.
        at: Location,
        /// The name of the root element found.
        found: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The root element's start tag.
        #[label("expected `<robot>`")]
        span: SourceSpan,
    },

    /// The file still uses xacro macros, properties or substitutions.
    #[error("{at}: this file uses xacro ({construct}); hinfgen reads plain URDF only")]
    #[diagnostic(
        code(hinfgen::urdf::xacro),
        help("expand it with xacro first (`xacro robot.urdf.xacro > robot.urdf`) and load the expanded file")
    )]
    Xacro {
        /// The first xacro construct.
        at: Location,
        /// What was found, e.g. "`<xacro:property>`" or "the substitution `${l/2}`".
        construct: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The xacro construct.
        #[label("xacro")]
        span: SourceSpan,
    },

    /// A required attribute is missing.
    #[error("{at}: `<{element}>` has no `{attribute}` attribute")]
    #[diagnostic(
        code(hinfgen::urdf::missing_attribute),
        help("add `{attribute}=\"…\"` to this `<{element}>`")
    )]
    MissingAttribute {
        /// The element's start.
        at: Location,
        /// The element name.
        element: String,
        /// The attribute name.
        attribute: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The element's start tag.
        #[label("`{attribute}` missing")]
        span: SourceSpan,
    },

    /// A required child element is missing.
    #[error("{at}: `<{parent}>` has no `<{element}>` element")]
    #[diagnostic(
        code(hinfgen::urdf::missing_element),
        help("add a `<{element} …/>` inside this `<{parent}>`")
    )]
    MissingElement {
        /// The parent element's start.
        at: Location,
        /// The parent element name.
        parent: String,
        /// The missing element name.
        element: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The parent's start tag.
        #[label("no `<{element}>` inside")]
        span: SourceSpan,
    },

    /// A number (or vector of numbers) does not parse.
    #[error("{at}: `{attribute}=\"{value}\"` of `<{element}>` is not {expected}")]
    #[diagnostic(
        code(hinfgen::urdf::invalid_number),
        help("write {expected}, e.g. {example}")
    )]
    InvalidNumber {
        /// The attribute value.
        at: Location,
        /// The element name.
        element: String,
        /// The attribute name.
        attribute: String,
        /// The text found.
        value: String,
        /// What was expected ("a number", "three numbers separated by spaces").
        expected: &'static str,
        /// An example of a valid value.
        example: &'static str,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The attribute value.
        #[label("not {expected}")]
        span: SourceSpan,
    },

    /// A number is NaN or infinite.
    #[error("{at}: `{attribute}=\"{value}\"` of `<{element}>` is not a finite number")]
    #[diagnostic(
        code(hinfgen::urdf::non_finite),
        help("write a finite number (NaN and infinity are not physical values here)")
    )]
    NonFinite {
        /// The attribute value.
        at: Location,
        /// The element name.
        element: String,
        /// The attribute name.
        attribute: String,
        /// The text found.
        value: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The attribute value.
        #[label("not finite")]
        span: SourceSpan,
    },

    /// The robot has no `<link>`.
    #[error("{at}: the robot has no `<link>`")]
    #[diagnostic(
        code(hinfgen::urdf::no_links),
        help("a URDF needs at least one `<link name=\"…\">`")
    )]
    NoLinks {
        /// The `<robot>` element.
        at: Location,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `<robot>` start tag.
        #[label("no links in here")]
        span: SourceSpan,
    },

    /// Two links share a name.
    #[error("{at}: link `{name}` is defined twice (first at line {first_line})")]
    #[diagnostic(
        code(hinfgen::urdf::duplicate_link),
        help("rename one of the two links (link names must be unique)")
    )]
    DuplicateLink {
        /// The second definition's name attribute.
        at: Location,
        /// The duplicated name.
        name: String,
        /// Line of the first definition.
        first_line: usize,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The second definition.
        #[label("defined again here")]
        span: SourceSpan,
        /// The first definition.
        #[label("first defined here")]
        first: SourceSpan,
    },

    /// Two joints share a name.
    #[error("{at}: joint `{name}` is defined twice (first at line {first_line})")]
    #[diagnostic(
        code(hinfgen::urdf::duplicate_joint),
        help("rename one of the two joints (joint names must be unique)")
    )]
    DuplicateJoint {
        /// The second definition's name attribute.
        at: Location,
        /// The duplicated name.
        name: String,
        /// Line of the first definition.
        first_line: usize,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The second definition.
        #[label("defined again here")]
        span: SourceSpan,
        /// The first definition.
        #[label("first defined here")]
        first: SourceSpan,
    },

    /// A joint names a parent or child link that is not defined.
    #[error("{at}: joint `{joint}` names {role} link `{link}`, which is not defined")]
    #[diagnostic(code(hinfgen::urdf::missing_link))]
    MissingLink {
        /// The `link` attribute value.
        at: Location,
        /// The joint.
        joint: String,
        /// "parent" or "child".
        role: &'static str,
        /// The undefined link name.
        link: String,
        /// What to do (with a close match when there is one).
        #[help]
        help: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `link` attribute value.
        #[label("no link of this name")]
        span: SourceSpan,
    },

    /// The links do not form one tree: several links have no parent joint.
    #[error("{at}: the robot has {count} root links ({names}); a robot needs exactly one")]
    #[diagnostic(
        code(hinfgen::urdf::roots),
        help("connect every link but one to the tree with a joint (a link without a parent joint is a root)")
    )]
    Roots {
        /// The second root link.
        at: Location,
        /// How many roots.
        count: usize,
        /// Their names, comma separated.
        names: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// Every root link.
        #[label(collection)]
        roots: Vec<LabeledSpan>,
    },

    /// A link is the child of two joints.
    #[error("{at}: link `{link}` is the child of joint `{joint}` and of joint `{first_joint}`; a link can have only one parent joint")]
    #[diagnostic(
        code(hinfgen::urdf::two_parents),
        help("a URDF is a tree: remove one of the two joints, or attach it to another link (closed chains belong in the constraint spec)")
    )]
    TwoParents {
        /// The second joint's `<child link>`.
        at: Location,
        /// The link.
        link: String,
        /// The second joint.
        joint: String,
        /// The first joint.
        first_joint: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The second joint's child.
        #[label("second parent joint")]
        span: SourceSpan,
        /// The first joint's child.
        #[label("first parent joint")]
        first: SourceSpan,
    },

    /// The joints form a closed loop.
    #[error("{at}: the joints form a cycle: {path}")]
    #[diagnostic(
        code(hinfgen::urdf::cycle),
        help("a URDF is a tree: remove one joint of the loop (closed chains belong in the constraint spec as constraints)")
    )]
    Cycle {
        /// The joint closing the loop (the last of the loop in the file).
        at: Location,
        /// The loop, e.g. "a → b → c → a".
        path: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The joint closing the loop.
        #[label("closes the loop")]
        span: SourceSpan,
    },

    /// A link's mass is negative.
    #[error("{at}: link `{link}` has negative mass {mass} kg")]
    #[diagnostic(code(hinfgen::urdf::negative_mass), help("a mass must be ≥ 0 (in kg)"))]
    NegativeMass {
        /// The mass value.
        at: Location,
        /// The link.
        link: String,
        /// The mass.
        mass: f64,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The mass value.
        #[label("negative")]
        span: SourceSpan,
    },

    /// A link's rotational inertia is not positive semi-definite.
    #[error("{at}: the inertia of link `{link}` is not positive semi-definite (principal moments {moments})")]
    #[diagnostic(
        code(hinfgen::urdf::inertia_indefinite),
        help("an inertia matrix has principal moments ≥ 0: check the signs and units of ixx…izz (products of inertia ixy, ixz, iyz are often the culprit)")
    )]
    InertiaIndefinite {
        /// The `<inertia>` element.
        at: Location,
        /// The link.
        link: String,
        /// The principal moments, formatted.
        moments: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `<inertia>` element.
        #[label("a negative principal moment")]
        span: SourceSpan,
    },

    /// A link's principal moments violate the triangle inequality.
    #[error("{at}: the inertia of link `{link}` violates the triangle inequality: principal moments {moments}, but {violation}")]
    #[diagnostic(
        code(hinfgen::urdf::inertia_triangle),
        help("no rigid body has these moments: each principal moment must be at most the sum of the other two; recompute the inertia (e.g. from the CAD model)")
    )]
    InertiaTriangle {
        /// The `<inertia>` element.
        at: Location,
        /// The link.
        link: String,
        /// The principal moments, formatted.
        moments: String,
        /// The failing inequality, e.g. "0.1 + 0.1 < 0.5".
        violation: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `<inertia>` element.
        #[label("not a physical inertia")]
        span: SourceSpan,
    },

    /// A joint that needs an axis has a zero one.
    #[error("{at}: {kind} joint `{joint}` has a zero axis")]
    #[diagnostic(
        code(hinfgen::urdf::zero_axis),
        help("give a non-zero direction, e.g. `<axis xyz=\"0 0 1\"/>`")
    )]
    ZeroAxis {
        /// The `xyz` value.
        at: Location,
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `xyz` value.
        #[label("zero vector")]
        span: SourceSpan,
    },

    /// A joint type URDF does not define.
    #[error("{at}: joint `{joint}` has type `{found}`, which is not a URDF joint type")]
    #[diagnostic(code(hinfgen::urdf::unknown_joint_type))]
    UnknownJointType {
        /// The `type` value.
        at: Location,
        /// The joint.
        joint: String,
        /// The type found.
        found: String,
        /// The valid types (and a close match).
        #[help]
        help: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `type` value.
        #[label("unknown type")]
        span: SourceSpan,
    },

    /// A joint type hinfgen cannot model.
    #[error("{at}: joint `{joint}` is of type `{kind}`, which hinfgen does not support")]
    #[diagnostic(
        code(hinfgen::urdf::unsupported_joint_type),
        help("hinfgen supports revolute, continuous, prismatic, fixed, planar and floating joints; model a ball joint as three revolute joints with massless links between them")
    )]
    UnsupportedJointType {
        /// The `type` value.
        at: Location,
        /// The joint.
        joint: String,
        /// The type.
        kind: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `type` value.
        #[label("not supported")]
        span: SourceSpan,
    },

    /// A limit's lower bound exceeds its upper bound.
    #[error("{at}: joint `{joint}` has lower limit {lower} > upper limit {upper}")]
    #[diagnostic(
        code(hinfgen::urdf::limit_order),
        help("swap `lower` and `upper` (lower ≤ upper)")
    )]
    LimitOrder {
        /// The `lower` value.
        at: Location,
        /// The joint.
        joint: String,
        /// The lower bound.
        lower: f64,
        /// The upper bound.
        upper: f64,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `lower` value.
        #[label("lower")]
        span: SourceSpan,
        /// The `upper` value.
        #[label("upper")]
        upper_span: SourceSpan,
    },

    /// A mimic names a joint that does not exist.
    #[error("{at}: joint `{joint}` mimics joint `{target}`, which is not defined")]
    #[diagnostic(code(hinfgen::urdf::mimic_unknown_joint))]
    MimicUnknownJoint {
        /// The mimic's `joint` value.
        at: Location,
        /// The mimicking joint.
        joint: String,
        /// The undefined joint.
        target: String,
        /// What to do (with a close match when there is one).
        #[help]
        help: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The mimic's `joint` value.
        #[label("no joint of this name")]
        span: SourceSpan,
    },

    /// A mimic follows a fixed joint.
    #[error("{at}: joint `{joint}` mimics joint `{target}`, which is fixed and has no coordinate to follow")]
    #[diagnostic(
        code(hinfgen::urdf::mimic_fixed_source),
        help("name a movable joint in `<mimic joint=\"…\">`, or remove the `<mimic>`")
    )]
    MimicFixedSource {
        /// The mimic's `joint` value.
        at: Location,
        /// The mimicking joint.
        joint: String,
        /// The fixed joint.
        target: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The mimic's `joint` value.
        #[label("a fixed joint")]
        span: SourceSpan,
    },

    /// urdf-rs rejected a file that passed hinfgen's own checks.
    #[error("{at}: urdf-rs cannot read this URDF: {message}")]
    #[diagnostic(
        code(hinfgen::urdf::parser),
        help(
            "urdf-rs does not say where; check the element it names against the URDF specification"
        )
    )]
    Parser {
        /// The `<robot>` element (urdf-rs gives no position).
        at: Location,
        /// urdf-rs's message.
        message: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `<robot>` start tag.
        #[label("in this robot")]
        span: SourceSpan,
    },

    /// `base = "floating"` asked for a free-flyer root, but the URDF already has a
    /// floating joint (hand-added `world` link and `floating` joint).
    #[error("{at}: the URDF already has a floating joint `{joint}`, so `base = \"floating\"` would add a second free flyer")]
    #[diagnostic(
        code(hinfgen::urdf::already_floating),
        help(
            "use one of the two: remove `base = \"floating\"` from the spec (or {}) and keep this joint, or remove the `world` link and this joint from the URDF",
            Lever::FloatingBase
        )
    )]
    AlreadyFloating {
        /// The floating joint.
        at: Location,
        /// Its name.
        joint: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The floating joint.
        #[label("already a floating base")]
        span: SourceSpan,
    },

    /// The kinematic tree could not be built (a problem the checks above missed).
    #[error("{at}: {message}")]
    #[diagnostic(
        code(hinfgen::urdf::model),
        help(
            "fix the element shown; this is also worth reporting as a gap in hinfgen's URDF checks"
        )
    )]
    Model {
        /// The element concerned (or `<robot>`).
        at: Location,
        /// The model builder's message.
        message: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The element concerned.
        #[label("here")]
        span: SourceSpan,
    },
}

impl UrdfError {
    /// Where the problem is (`None` only for [`UrdfError::Io`]).
    pub fn location(&self) -> Option<&Location> {
        use UrdfError::*;
        match self {
            Io { .. } => None,
            Xml { at, .. }
            | NotUtf8 { at, .. }
            | TooDeep { at, .. }
            | NotRobot { at, .. }
            | Xacro { at, .. }
            | MissingAttribute { at, .. }
            | MissingElement { at, .. }
            | InvalidNumber { at, .. }
            | NonFinite { at, .. }
            | NoLinks { at, .. }
            | DuplicateLink { at, .. }
            | DuplicateJoint { at, .. }
            | MissingLink { at, .. }
            | Roots { at, .. }
            | TwoParents { at, .. }
            | Cycle { at, .. }
            | NegativeMass { at, .. }
            | InertiaIndefinite { at, .. }
            | InertiaTriangle { at, .. }
            | ZeroAxis { at, .. }
            | UnknownJointType { at, .. }
            | UnsupportedJointType { at, .. }
            | LimitOrder { at, .. }
            | MimicUnknownJoint { at, .. }
            | MimicFixedSource { at, .. }
            | Parser { at, .. }
            | AlreadyFloating { at, .. }
            | Model { at, .. } => Some(at),
        }
    }
}

/// A finding that does not prevent loading, reported beside the loaded URDF.
#[derive(Debug, Clone, thiserror::Error, Diagnostic)]
#[non_exhaustive]
pub enum UrdfWarning {
    /// Negative joint damping: the joint feeds energy into the system.
    #[error("{at}: joint `{joint}` has negative damping d = {damping} (anti-damping: friction that pushes the joint along; the paper's own model needs d = −1)")]
    #[diagnostic(
        code(hinfgen::urdf::anti_damping),
        severity(Warning),
        help("keep it if you mean it (the open loop is then unstable); otherwise write `damping` ≥ 0")
    )]
    NegativeDamping {
        /// The `damping` value.
        at: Location,
        /// The joint.
        joint: String,
        /// The damping (N·m·s/rad or N·s/m).
        damping: f64,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `damping` value.
        #[label("negative damping")]
        span: SourceSpan,
    },

    /// A link of negligible mass whose inertia is not physical: loaded, as Pinocchio
    /// does, with what hinfgen does about it.
    #[error("{at}: link `{link}` has a placeholder inertia: mass {mass} kg ({fraction} of the robot's), and its inertia {problem} (principal moments {moments}); {action}")]
    #[diagnostic(
        code(hinfgen::urdf::placeholder_inertia),
        severity(Warning),
        help("links below 1e-4 of the robot's mass are taken as placeholders (a frame with a token inertia); give the link a physical inertia, or none, to silence this")
    )]
    PlaceholderInertia {
        /// The `<inertia>` element.
        at: Location,
        /// The link.
        link: String,
        /// Its mass, formatted.
        mass: String,
        /// Its mass as a fraction of the total, formatted.
        fraction: String,
        /// The principal moments, formatted.
        moments: String,
        /// What is wrong.
        problem: &'static str,
        /// What hinfgen does with it.
        action: &'static str,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `<inertia>` element.
        #[label("placeholder inertia")]
        span: SourceSpan,
    },

    /// A link of real mass whose moments violate the triangle inequality, welded by a
    /// fixed joint to a body whose summed inertia is physical.
    #[error("{at}: the inertia of link `{link}` violates the triangle inequality (principal moments {moments}), but the link is welded by fixed joints to body `{body}`, whose summed inertia is physical (moments {body_moments}): hinfgen uses only the sum, as Pinocchio does")]
    #[diagnostic(
        code(hinfgen::urdf::welded_inertia),
        severity(Warning),
        help("no rigid body has these moments on its own (CAD exports of sensor housings often do this); recompute the link's inertia to silence this")
    )]
    WeldedInertia {
        /// The `<inertia>` element.
        at: Location,
        /// The link.
        link: String,
        /// Its principal moments, formatted.
        moments: String,
        /// The body it folds into.
        body: String,
        /// That body's principal moments, formatted.
        body_moments: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `<inertia>` element.
        #[label("not physical on its own")]
        span: SourceSpan,
    },

    /// A `<mimic>` on a fixed joint, which has no coordinate to drive.
    #[error("{at}: joint `{joint}` is fixed, so its `<mimic>` has no effect")]
    #[diagnostic(
        code(hinfgen::urdf::mimic_on_fixed),
        severity(Warning),
        help("remove the `<mimic>`, or make the joint movable if it should follow `{target}`")
    )]
    MimicOnFixed {
        /// The `<mimic>` element.
        at: Location,
        /// The fixed joint.
        joint: String,
        /// The joint it names.
        target: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `<mimic>` element.
        #[label("ignored")]
        span: SourceSpan,
    },

    /// A movable joint whose child subtree has neither mass nor inertia: its coordinate
    /// moves nothing, so the mass matrix is singular and no forward dynamics exists.
    #[error("{at}: joint `{joint}` moves no mass: link `{link}` and every link below it have no mass and no inertia")]
    #[diagnostic(
        code(hinfgen::urdf::massless_joint),
        severity(Warning),
        help("kinematics work, but dynamics, `linearize` and designs fail: give `{link}` an <inertial>, or make `{joint}` fixed if it only places a frame")
    )]
    MasslessJoint {
        /// The `<joint>` start tag.
        at: Location,
        /// The joint.
        joint: String,
        /// Its child link.
        link: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The `<joint>` start tag.
        #[label("moves no mass")]
        span: SourceSpan,
    },

    /// `base = "floating"` on a root link without mass or inertia that carries the robot
    /// through one movable joint: a motion of the free flyer undone by that joint moves no
    /// mass, so the mass matrix is singular (Pinocchio's is too).
    #[error("{at}: `base = \"floating\"` attaches the free flyer to link `{link}`, which has no mass and no inertia: a base motion that joint `{joint}` undoes moves no mass, so the mass matrix is singular and dynamics, `linearize` and designs fail")]
    #[diagnostic(
        code(hinfgen::urdf::massless_floating_root),
        severity(Warning),
        help("remove link `{link}` and joint `{joint}` from the URDF so the free flyer attaches to `{child}`, give `{link}` the base's inertia, or keep `base = \"fixed\"` if the robot is bolted down")
    )]
    MasslessFloatingRoot {
        /// The root `<link>` start tag.
        at: Location,
        /// The massless root link.
        link: String,
        /// Its one movable child joint.
        joint: String,
        /// That joint's child link.
        child: String,
        /// The URDF text.
        #[source_code]
        src: Src,
        /// The root `<link>` start tag.
        #[label("no mass, no inertia")]
        span: SourceSpan,
    },
}

impl UrdfWarning {
    /// Where the finding is.
    pub fn location(&self) -> &Location {
        match self {
            UrdfWarning::NegativeDamping { at, .. }
            | UrdfWarning::MimicOnFixed { at, .. }
            | UrdfWarning::MasslessJoint { at, .. }
            | UrdfWarning::MasslessFloatingRoot { at, .. }
            | UrdfWarning::PlaceholderInertia { at, .. }
            | UrdfWarning::WeldedInertia { at, .. } => at,
        }
    }
}

/// Every problem found in one URDF file, in file order. Loading fails with this when at
/// least one error was found; the warnings found on the way travel along.
#[derive(Debug, Diagnostic)]
#[diagnostic(code(hinfgen::urdf::invalid))]
pub struct UrdfErrors {
    /// The file path or name.
    pub file: String,
    /// The errors, in file order (never empty).
    #[related]
    pub errors: Vec<UrdfError>,
    /// Warnings found before failing.
    pub warnings: Vec<UrdfWarning>,
}

impl UrdfErrors {
    pub(crate) fn one(file: &str, error: UrdfError) -> UrdfErrors {
        UrdfErrors {
            file: file.to_string(),
            errors: vec![error],
            warnings: Vec::new(),
        }
    }
}

impl fmt::Display for UrdfErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.errors.len() {
            1 => write!(f, "{}: 1 problem in the URDF:", self.file)?,
            n => write!(f, "{}: {n} problems in the URDF:", self.file)?,
        }
        for e in &self.errors {
            write!(f, "\n  {e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for UrdfErrors {}
