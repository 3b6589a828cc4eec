//! Checks of the URDF document against what the dynamics need, every problem collected
//! with its position: names, tree structure, inertias, axes, joint types, limits, mimics
//! and numbers. Also records the source map of links and joints.

use std::collections::BTreeMap;
use std::ops::Range;

use miette::{LabeledSpan, SourceSpan};
use roxmltree::{Document, Node};

use super::error::{Src, UrdfError, UrdfWarning};
use super::inertia::{self, InertiaProblem};
use super::source::{span, start_tag_end, ElementSpans, Location, SourceFile, SourceMap};

/// What validation found.
pub(crate) struct Checked {
    /// Errors in file order.
    pub errors: Vec<UrdfError>,
    /// Warnings in file order.
    pub warnings: Vec<UrdfWarning>,
    /// Spans of the links and joints.
    pub map: SourceMap,
    /// The `<robot>` start tag.
    pub robot: Range<usize>,
    /// Links whose non-physical inertia is accepted as a placeholder and must be made
    /// positive semi-definite before the model is built (negative moments set to zero),
    /// by link name.
    pub clip_inertia: Vec<String>,
    /// Links of real mass whose inertia violates only the triangle inequality and that
    /// hang on a fixed joint: only the body they are welded to enters the dynamics, so
    /// the verdict waits for the model's summed inertia (an error only if it fails too).
    pub welded: Vec<WeldedTriangle>,
}

/// A triangle-inequality finding on a welded link, decided on the body it folds into.
#[derive(Debug, Clone)]
pub(crate) struct WeldedTriangle {
    pub link: String,
    /// Principal moments, ascending.
    pub moments: [f64; 3],
    /// The `<inertia>` start tag.
    pub tag: Range<usize>,
}

/// A link's mass below this fraction of the robot's total makes its non-physical
/// inertia a placeholder (a warning) rather than an error: such links (ANYmal's and
/// HyQ's `base`, 1e-6 kg) exist to name a frame, and their inertia changes the dynamics
/// by about as little as their mass.
pub const PLACEHOLDER_MASS_FRACTION: f64 = 1e-4;

/// A link inertia that failed [`inertia::check`], decided once the total mass is known.
struct InertiaFinding {
    link: String,
    mass: f64,
    problem: InertiaProblem,
    /// The `<inertia>` start tag.
    tag: Range<usize>,
}

/// URDF joint types.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

impl Kind {
    fn parse(s: &str) -> Option<Kind> {
        Some(match s {
            "revolute" => Kind::Revolute,
            "continuous" => Kind::Continuous,
            "prismatic" => Kind::Prismatic,
            "fixed" => Kind::Fixed,
            "floating" => Kind::Floating,
            "planar" => Kind::Planar,
            _ => return None,
        })
    }
    fn name(self) -> &'static str {
        match self {
            Kind::Revolute => "revolute",
            Kind::Continuous => "continuous",
            Kind::Prismatic => "prismatic",
            Kind::Fixed => "fixed",
            Kind::Floating => "floating",
            Kind::Planar => "planar",
        }
    }
    fn needs_axis(self) -> bool {
        matches!(
            self,
            Kind::Revolute | Kind::Continuous | Kind::Prismatic | Kind::Planar
        )
    }
}

/// The joint types hinfgen accepts, for messages and suggestions.
const KNOWN_TYPES: [&str; 6] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
];

/// A name attribute: its text, the value's range and the element's start tag.
struct Named<'a> {
    name: &'a str,
    value: Range<usize>,
    tag: Range<usize>,
}

/// A link or joint reference inside a joint (`<parent link>`, `<child link>`, `<mimic joint>`).
struct Ref<'a> {
    name: &'a str,
    value: Range<usize>,
}

struct JointInfo<'a> {
    named: Named<'a>,
    /// `None` when the type is missing, unknown or unsupported (already reported).
    kind: Option<Kind>,
    parent: Option<Ref<'a>>,
    child: Option<Ref<'a>>,
    /// The mimic's `joint` reference and the `<mimic>` start tag.
    mimic: Option<(Ref<'a>, Range<usize>)>,
}

struct Cx<'f> {
    file: &'f SourceFile,
    errors: Vec<(usize, UrdfError)>,
    warnings: Vec<(usize, UrdfWarning)>,
    /// The sum of every valid link mass (kg).
    total_mass: f64,
    inertia_findings: Vec<InertiaFinding>,
}

impl<'f> Cx<'f> {
    fn at(&self, offset: usize) -> Location {
        self.file.location(offset)
    }
    fn src(&self) -> Src {
        self.file.named_source()
    }
    fn error(&mut self, offset: usize, e: UrdfError) {
        self.errors.push((offset, e));
    }
    fn warn(&mut self, offset: usize, w: UrdfWarning) {
        self.warnings.push((offset, w));
    }
    /// Reports the error `make` builds from what every located error carries: where
    /// `range` starts, the file, and `range` as the labelled span.
    fn error_at(
        &mut self,
        range: Range<usize>,
        make: impl FnOnce(Location, Src, SourceSpan) -> UrdfError,
    ) {
        let e = make(self.at(range.start), self.src(), span(range.clone()));
        self.error(range.start, e);
    }

    /// The start tag of an element.
    fn tag(&self, node: Node<'_, '_>) -> Range<usize> {
        let start = node.range().start;
        start..start_tag_end(self.file.text(), start)
    }

    /// A required attribute, reported when missing.
    fn required<'a>(&mut self, node: Node<'a, '_>, attr: &str) -> Option<Ref<'a>> {
        if let Some(a) = node.attribute_node(attr) {
            return Some(Ref {
                name: a.value(),
                value: a.range_value(),
            });
        }
        let tag = self.tag(node);
        self.error_at(tag, |at, src, span| UrdfError::MissingAttribute {
            at,
            element: node.tag_name().name().to_string(),
            attribute: attr.to_string(),
            src,
            span,
        });
        None
    }

    /// A required child element, reported when missing.
    fn required_child<'a, 'i>(&mut self, node: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
        if let Some(c) = child(node, name) {
            return Some(c);
        }
        let tag = self.tag(node);
        self.error_at(tag, |at, src, span| UrdfError::MissingElement {
            at,
            parent: node.tag_name().name().to_string(),
            element: name.to_string(),
            src,
            span,
        });
        None
    }

    /// An optional number attribute: `None` if absent or invalid (invalid is reported).
    fn number(&mut self, node: Node<'_, '_>, attr: &str) -> Option<(f64, Range<usize>)> {
        let a = node.attribute_node(attr)?;
        let range = a.range_value();
        let value = a.value();
        let Ok(x) = value.trim().parse::<f64>() else {
            self.invalid_number(node, attr, value, range, "a number", "`0.5` or `-1e-3`");
            return None;
        };
        if !x.is_finite() {
            self.non_finite(node, attr, value, range);
            return None;
        }
        Some((x, range))
    }

    /// An optional attribute of three numbers: `None` if absent or invalid (reported).
    fn vec3(&mut self, node: Node<'_, '_>, attr: &str) -> Option<([f64; 3], Range<usize>)> {
        let a = node.attribute_node(attr)?;
        let range = a.range_value();
        let value = a.value();
        let parsed: Result<Vec<f64>, _> = value.split_whitespace().map(str::parse).collect();
        match parsed {
            Ok(v) if v.len() == 3 => {
                if v.iter().all(|x| x.is_finite()) {
                    Some(([v[0], v[1], v[2]], range))
                } else {
                    self.non_finite(node, attr, value, range);
                    None
                }
            }
            _ => {
                self.invalid_number(
                    node,
                    attr,
                    value,
                    range,
                    "three numbers separated by spaces",
                    "`0 0 1`",
                );
                None
            }
        }
    }

    fn invalid_number(
        &mut self,
        node: Node<'_, '_>,
        attr: &str,
        value: &str,
        range: Range<usize>,
        expected: &'static str,
        example: &'static str,
    ) {
        self.error_at(range, |at, src, span| UrdfError::InvalidNumber {
            at,
            element: node.tag_name().name().to_string(),
            attribute: attr.to_string(),
            value: value.to_string(),
            expected,
            example,
            src,
            span,
        });
    }

    fn non_finite(&mut self, node: Node<'_, '_>, attr: &str, value: &str, range: Range<usize>) {
        self.error_at(range, |at, src, span| UrdfError::NonFinite {
            at,
            element: node.tag_name().name().to_string(),
            attribute: attr.to_string(),
            value: value.to_string(),
            src,
            span,
        });
    }

    /// `<origin xyz rpy>` of `node`, if any: only checked.
    fn origin(&mut self, node: Node<'_, '_>) {
        if let Some(o) = child(node, "origin") {
            self.vec3(o, "xyz");
            self.vec3(o, "rpy");
        }
    }
}

/// The first child element named `name` (local name).
fn child<'a, 'i>(node: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

/// The closest candidate to `name` by edit distance, if close enough to be a likely typo.
pub(crate) fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(2);
    candidates
        .into_iter()
        .map(|c| (strsim::levenshtein(name, c), c))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// The URDF version of `<robot version>` (1.0 when absent or malformed, as urdf-rs).
fn version(robot: Node<'_, '_>) -> (u32, u32) {
    robot
        .attribute("version")
        .and_then(|v| {
            let (a, b) = v.trim().split_once('.')?;
            Some((a.parse().ok()?, b.parse().ok()?))
        })
        .unwrap_or((1, 0))
}

/// Runs every check on a parsed, xacro-free document.
pub(crate) fn validate(file: &SourceFile, doc: &Document<'_>) -> Checked {
    let mut cx = Cx {
        file,
        errors: Vec::new(),
        warnings: Vec::new(),
        total_mass: 0.0,
        inertia_findings: Vec::new(),
    };
    let robot = doc.root_element();
    let robot_tag = cx.tag(robot);
    if robot.tag_name().name() != "robot" {
        cx.error_at(robot_tag.clone(), |at, src, span| UrdfError::NotRobot {
            at,
            found: robot.tag_name().name().to_string(),
            src,
            span,
        });
        return finish(cx, SourceMap::default(), robot_tag, Vec::new(), Vec::new());
    }
    let version = version(robot);

    let mut links: Vec<Named<'_>> = Vec::new();
    let mut link_nodes: Vec<Node<'_, '_>> = Vec::new();
    let mut joints: Vec<JointInfo<'_>> = Vec::new();
    let mut joint_nodes: Vec<Node<'_, '_>> = Vec::new();
    let mut link_index: BTreeMap<&str, usize> = BTreeMap::new();
    let mut joint_index: BTreeMap<&str, usize> = BTreeMap::new();

    for node in robot.children().filter(|n| n.is_element()) {
        match node.tag_name().name() {
            "link" => {
                let named = check_link(&mut cx, node);
                let Some(named) = named else { continue };
                if let Some(&first) = link_index.get(named.name) {
                    let f: &Named<'_> = &links[first];
                    let (first_line, first) = (cx.at(f.value.start).line, span(f.value.clone()));
                    cx.error_at(named.value.clone(), |at, src, span| {
                        UrdfError::DuplicateLink {
                            at,
                            name: named.name.to_string(),
                            first_line,
                            src,
                            span,
                            first,
                        }
                    });
                    continue;
                }
                link_index.insert(named.name, links.len());
                links.push(named);
                link_nodes.push(node);
            }
            "joint" => {
                let Some(info) = check_joint(&mut cx, node, version) else {
                    continue;
                };
                if let Some(&first) = joint_index.get(info.named.name) {
                    let f = &joints[first].named;
                    let (first_line, first) = (cx.at(f.value.start).line, span(f.value.clone()));
                    cx.error_at(info.named.value.clone(), |at, src, span| {
                        UrdfError::DuplicateJoint {
                            at,
                            name: info.named.name.to_string(),
                            first_line,
                            src,
                            span,
                            first,
                        }
                    });
                } else {
                    joint_index.insert(info.named.name, joints.len());
                }
                // a duplicate still joins the tree, so it causes no second error there
                joints.push(info);
                joint_nodes.push(node);
            }
            _ => {}
        }
    }

    check_tree(&mut cx, &robot_tag, &links, &link_index, &joints);
    check_mimics(&mut cx, &joints, &joint_index);
    let welded_links: Vec<&str> = joints
        .iter()
        .filter(|j| j.kind == Some(Kind::Fixed))
        .filter_map(|j| j.child.as_ref().map(|c| c.name))
        .collect();
    let (clip_inertia, welded) = decide_inertias(&mut cx, &welded_links);

    let mut map = SourceMap::default();
    for (named, node) in links.iter().zip(&link_nodes) {
        map.links
            .insert(named.name.to_string(), element_spans(named, *node));
    }
    for (info, node) in joints.iter().zip(&joint_nodes) {
        map.joints
            .entry(info.named.name.to_string())
            .or_insert_with(|| element_spans(&info.named, *node));
    }
    finish(cx, map, robot_tag, clip_inertia, welded)
}

/// Turns each non-physical inertia into an error, or, on a link of negligible mass
/// (below [`PLACEHOLDER_MASS_FRACTION`] of the total), into a warning; returns the
/// placeholder links whose inertia must be clipped to positive semi-definite, and the
/// triangle violations on links welded by a fixed joint (`welded_links`), which the
/// model's summed body decides.
fn decide_inertias(cx: &mut Cx<'_>, welded_links: &[&str]) -> (Vec<String>, Vec<WeldedTriangle>) {
    let total = cx.total_mass;
    let mut clip = Vec::new();
    let mut welded = Vec::new();
    for f in std::mem::take(&mut cx.inertia_findings) {
        let at = cx.at(f.tag.start);
        let moments = match &f.problem {
            InertiaProblem::Indefinite { moments } | InertiaProblem::Triangle { moments } => {
                *moments
            }
        };
        let shown = inertia::format_moments(&moments);
        let negligible = f.mass < PLACEHOLDER_MASS_FRACTION * total;
        if let (false, InertiaProblem::Triangle { moments }) = (negligible, &f.problem) {
            if welded_links.contains(&f.link.as_str()) {
                welded.push(WeldedTriangle {
                    link: f.link,
                    moments: *moments,
                    tag: f.tag,
                });
                continue;
            }
        }
        if negligible {
            let indefinite = matches!(f.problem, InertiaProblem::Indefinite { .. });
            let action = if indefinite {
                clip.push(f.link.clone());
                "hinfgen sets its negative principal moments to zero (the nearest positive semi-definite inertia), since a negative moment could make the mass matrix indefinite"
            } else {
                "hinfgen keeps it as written, as Pinocchio does (it is positive semi-definite, so the mass matrix stays positive definite)"
            };
            cx.warn(
                f.tag.start,
                UrdfWarning::PlaceholderInertia {
                    at,
                    link: f.link,
                    mass: inertia::short(f.mass),
                    fraction: inertia::short(f.mass / total),
                    moments: shown,
                    problem: if indefinite {
                        "has a negative principal moment"
                    } else {
                        "violates the triangle inequality"
                    },
                    action,
                    src: cx.src(),
                    span: span(f.tag),
                },
            );
            continue;
        }
        let e = match f.problem {
            InertiaProblem::Indefinite { .. } => UrdfError::InertiaIndefinite {
                at,
                link: f.link,
                moments: shown,
                src: cx.src(),
                span: span(f.tag.clone()),
            },
            InertiaProblem::Triangle { moments } => UrdfError::InertiaTriangle {
                at,
                link: f.link,
                moments: shown,
                violation: format!(
                    "{} + {} < {}",
                    inertia::short(moments[0]),
                    inertia::short(moments[1]),
                    inertia::short(moments[2])
                ),
                src: cx.src(),
                span: span(f.tag.clone()),
            },
        };
        cx.error(f.tag.start, e);
    }
    (clip, welded)
}

fn finish(
    cx: Cx<'_>,
    map: SourceMap,
    robot: Range<usize>,
    clip_inertia: Vec<String>,
    welded: Vec<WeldedTriangle>,
) -> Checked {
    let mut errors = cx.errors;
    let mut warnings = cx.warnings;
    errors.sort_by_key(|(o, _)| *o);
    warnings.sort_by_key(|(o, _)| *o);
    Checked {
        errors: errors.into_iter().map(|(_, e)| e).collect(),
        warnings: warnings.into_iter().map(|(_, w)| w).collect(),
        map,
        robot,
        clip_inertia,
        welded,
    }
}

/// The start tag and every attribute value inside an element (first of each path, in
/// document order).
fn element_spans(named: &Named<'_>, node: Node<'_, '_>) -> ElementSpans {
    let mut attributes = BTreeMap::new();
    for d in node.descendants().filter(|d| d.is_element()) {
        let mut path: Vec<&str> = d
            .ancestors()
            .take_while(|a| *a != node)
            .map(|a| a.tag_name().name())
            .collect();
        path.reverse();
        let prefix: String = path.iter().map(|p| format!("{p}/")).collect();
        for a in d.attributes() {
            attributes
                .entry(format!("{prefix}{}", a.name()))
                .or_insert_with(|| span(a.range_value()));
        }
    }
    ElementSpans {
        element: span(named.tag.clone()),
        attributes,
    }
}

/// Checks one `<link>`: its name and its `<inertial>`.
fn check_link<'a>(cx: &mut Cx<'_>, node: Node<'a, '_>) -> Option<Named<'a>> {
    let tag = cx.tag(node);
    let name = cx.required(node, "name");
    let link_name = name.as_ref().map_or("(unnamed)", |n| n.name);
    // The link's mass when valid (`None`: missing or invalid, already reported).
    let mut link_mass = None;
    if let Some(inertial) = child(node, "inertial") {
        cx.origin(inertial);
        if let Some(mass) = cx.required_child(inertial, "mass") {
            if cx.required(mass, "value").is_some() {
                if let Some((m, range)) = cx.number(mass, "value") {
                    if m < 0.0 {
                        cx.error_at(range, |at, src, span| UrdfError::NegativeMass {
                            at,
                            link: link_name.to_string(),
                            mass: m,
                            src,
                            span,
                        });
                    } else {
                        link_mass = Some(m);
                        cx.total_mass += m;
                    }
                }
            }
        }
        if let Some(i) = cx.required_child(inertial, "inertia") {
            let mut values = [0.0; 6];
            let mut complete = true;
            for (k, attr) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
                .iter()
                .enumerate()
            {
                if cx.required(i, attr).is_none() {
                    complete = false;
                    continue;
                }
                match cx.number(i, attr) {
                    Some((x, _)) => values[k] = x,
                    None => complete = false,
                }
            }
            if complete {
                let [ixx, ixy, ixz, iyy, iyz, izz] = values;
                let itag = cx.tag(i);
                if let Some(problem) = inertia::check(ixx, ixy, ixz, iyy, iyz, izz) {
                    cx.inertia_findings.push(InertiaFinding {
                        link: link_name.to_string(),
                        mass: link_mass.unwrap_or(f64::INFINITY),
                        problem,
                        tag: itag,
                    });
                }
            }
        }
    }
    let name = name?;
    Some(Named {
        name: name.name,
        value: name.value,
        tag,
    })
}

/// Checks one `<joint>` on its own (references are checked once all are read).
fn check_joint<'a>(
    cx: &mut Cx<'_>,
    node: Node<'a, '_>,
    version: (u32, u32),
) -> Option<JointInfo<'a>> {
    let tag = cx.tag(node);
    let name = cx.required(node, "name");
    let joint_name = name.as_ref().map_or("(unnamed)", |n| n.name).to_string();
    let kind = match cx.required(node, "type") {
        None => None,
        Some(t) => match Kind::parse(t.name) {
            Some(k) => Some(k),
            None if t.name == "spherical" => {
                cx.error_at(t.value, |at, src, span| UrdfError::UnsupportedJointType {
                    at,
                    joint: joint_name.clone(),
                    kind: t.name.to_string(),
                    src,
                    span,
                });
                None
            }
            None => {
                let mut help = format!("the joint types are {}", KNOWN_TYPES.join(", "));
                if let Some(s) = did_you_mean(t.name, KNOWN_TYPES) {
                    help = format!("did you mean `{s}`? ({help})");
                }
                cx.error_at(t.value, |at, src, span| UrdfError::UnknownJointType {
                    at,
                    joint: joint_name.clone(),
                    found: t.name.to_string(),
                    help,
                    src,
                    span,
                });
                None
            }
        },
    };
    cx.origin(node);
    let parent = cx
        .required_child(node, "parent")
        .and_then(|p| cx.required(p, "link"));
    let child_ref = cx
        .required_child(node, "child")
        .and_then(|c| cx.required(c, "link"));
    if let Some(axis) = child(node, "axis") {
        if let Some((v, range)) = cx.vec3(axis, "xyz") {
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if let Some(k) = kind.filter(|k| k.needs_axis() && norm <= 1e-12) {
                cx.error_at(range, |at, src, span| UrdfError::ZeroAxis {
                    at,
                    joint: joint_name.clone(),
                    kind: k.name().to_string(),
                    src,
                    span,
                });
            }
        }
    }
    if let Some(limit) = child(node, "limit") {
        let lower = cx.number(limit, "lower");
        let upper = cx.number(limit, "upper");
        cx.number(limit, "effort");
        if version < (1, 2) {
            // urdf-rs requires it before URDF 1.2
            if cx.required(limit, "velocity").is_some() {
                cx.number(limit, "velocity");
            }
        } else {
            cx.number(limit, "velocity");
        }
        if let (Some((lo, lr)), Some((hi, hr))) = (lower, upper) {
            if lo > hi {
                let upper_span = span(hr);
                cx.error_at(lr, |at, src, span| UrdfError::LimitOrder {
                    at,
                    joint: joint_name.clone(),
                    lower: lo,
                    upper: hi,
                    src,
                    span,
                    upper_span,
                });
            }
        }
    }
    if let Some(dynamics) = child(node, "dynamics") {
        if let Some((d, range)) = cx.number(dynamics, "damping") {
            if d < 0.0 {
                cx.warn(
                    range.start,
                    UrdfWarning::NegativeDamping {
                        at: cx.at(range.start),
                        joint: joint_name.clone(),
                        damping: d,
                        src: cx.src(),
                        span: span(range),
                    },
                );
            }
        }
        cx.number(dynamics, "friction");
    }
    let mimic = match child(node, "mimic") {
        None => None,
        Some(m) => {
            cx.number(m, "multiplier");
            cx.number(m, "offset");
            let mtag = cx.tag(m);
            cx.required(m, "joint").map(|r| (r, mtag))
        }
    };
    let name = name?;
    Some(JointInfo {
        named: Named {
            name: name.name,
            value: name.value,
            tag,
        },
        kind,
        parent,
        child: child_ref,
        mimic,
    })
}

/// Parent and child links exist, one parent per link, one root, no cycle.
fn check_tree(
    cx: &mut Cx<'_>,
    robot_tag: &Range<usize>,
    links: &[Named<'_>],
    link_index: &BTreeMap<&str, usize>,
    joints: &[JointInfo<'_>],
) {
    if links.is_empty() {
        cx.error_at(robot_tag.clone(), |at, src, span| UrdfError::NoLinks {
            at,
            src,
            span,
        });
        return;
    }
    let missing = |cx: &mut Cx<'_>, joint: &str, role: &'static str, r: &Ref<'_>| {
        let help = match did_you_mean(r.name, link_index.keys().copied()) {
            Some(s) => format!(
                "did you mean `{s}`? (or define `<link name=\"{}\"/>`)",
                r.name
            ),
            None => format!(
                "define `<link name=\"{}\">` or name an existing link",
                r.name
            ),
        };
        cx.error_at(r.value.clone(), |at, src, span| UrdfError::MissingLink {
            at,
            joint: joint.to_string(),
            role,
            link: r.name.to_string(),
            help,
            src,
            span,
        });
    };
    // parent_of[child link] = (parent link if it exists, joint index)
    let mut parent_of: Vec<Option<(Option<usize>, usize)>> = vec![None; links.len()];
    for (j, joint) in joints.iter().enumerate() {
        let name = joint.named.name;
        let p = joint.parent.as_ref().and_then(|r| {
            let i = link_index.get(r.name).copied();
            if i.is_none() {
                missing(cx, name, "parent", r);
            }
            i
        });
        let c = joint.child.as_ref().and_then(|r| {
            let i = link_index.get(r.name).copied();
            if i.is_none() {
                missing(cx, name, "child", r);
            }
            i
        });
        // a joint with a missing parent still gives its child a parent, so the child
        // is not reported as a second root too
        let (Some(c), Some(cref)) = (c, joint.child.as_ref()) else {
            continue;
        };
        match parent_of[c] {
            None => parent_of[c] = Some((p, j)),
            Some((_, first)) => {
                let first_child = joints[first]
                    .child
                    .as_ref()
                    .map_or(0..0, |r| r.value.clone());
                cx.error(
                    cref.value.start,
                    UrdfError::TwoParents {
                        at: cx.at(cref.value.start),
                        link: cref.name.to_string(),
                        joint: name.to_string(),
                        first_joint: joints[first].named.name.to_string(),
                        src: cx.src(),
                        span: span(cref.value.clone()),
                        first: span(first_child),
                    },
                );
            }
        }
    }
    let roots: Vec<usize> = (0..links.len())
        .filter(|&l| parent_of[l].is_none())
        .collect();
    if roots.len() > 1 {
        let second = &links[roots[1]];
        let names: Vec<String> = roots
            .iter()
            .map(|&r| format!("`{}`", links[r].name))
            .collect();
        cx.error(
            second.tag.start,
            UrdfError::Roots {
                at: cx.at(second.tag.start),
                count: roots.len(),
                names: names.join(", "),
                src: cx.src(),
                roots: roots
                    .iter()
                    .map(|&r| {
                        LabeledSpan::new_with_span(
                            Some(format!("root `{}`", links[r].name)),
                            span(links[r].tag.clone()),
                        )
                    })
                    .collect(),
            },
        );
    }
    // cycles: walk up the (single) parents from each link
    const NEW: u8 = 0;
    const ON_PATH: u8 = 1;
    const DONE: u8 = 2;
    let mut state = vec![NEW; links.len()];
    for start in 0..links.len() {
        let mut path = Vec::new();
        let mut cur = start;
        loop {
            match state[cur] {
                DONE => break,
                ON_PATH => {
                    let k = path.iter().position(|&l| l == cur).unwrap_or(0);
                    report_cycle(cx, links, joints, &parent_of, &path[k..]);
                    break;
                }
                _ => {
                    state[cur] = ON_PATH;
                    path.push(cur);
                    match parent_of[cur] {
                        Some((Some(p), _)) => cur = p,
                        _ => break,
                    }
                }
            }
        }
        for l in path {
            state[l] = DONE;
        }
    }
}

/// Reports the cycle `ring` (links, each the child of the next, the last the child of
/// the first) at its joint that comes last in the file.
fn report_cycle(
    cx: &mut Cx<'_>,
    links: &[Named<'_>],
    joints: &[JointInfo<'_>],
    parent_of: &[Option<(Option<usize>, usize)>],
    ring: &[usize],
) {
    let Some(&first) = ring.first() else { return };
    // parent → child order: first, last, …, second, first
    let mut names: Vec<&str> = vec![links[first].name];
    names.extend(ring.iter().rev().map(|&l| links[l].name));
    let closing = ring
        .iter()
        .filter_map(|&l| parent_of[l].map(|(_, j)| j))
        .max_by_key(|&j| joints[j].named.tag.start);
    let Some(j) = closing else { return };
    let tag = joints[j].named.tag.clone();
    cx.error_at(tag, |at, src, span| UrdfError::Cycle {
        at,
        path: names.join(" → "),
        src,
        span,
    });
}

/// Mimics name existing, movable joints; a mimic on a fixed joint is only a warning.
fn check_mimics(cx: &mut Cx<'_>, joints: &[JointInfo<'_>], joint_index: &BTreeMap<&str, usize>) {
    for joint in joints {
        let Some((target, mtag)) = &joint.mimic else {
            continue;
        };
        let name = joint.named.name.to_string();
        let Some(&t) = joint_index.get(target.name) else {
            let help = match did_you_mean(target.name, joint_index.keys().copied()) {
                Some(s) => format!("did you mean `{s}`?"),
                None => "name an existing movable joint in `<mimic joint=\"…\">`".to_string(),
            };
            cx.error_at(target.value.clone(), |at, src, span| {
                UrdfError::MimicUnknownJoint {
                    at,
                    joint: name,
                    target: target.name.to_string(),
                    help,
                    src,
                    span,
                }
            });
            continue;
        };
        if joint.kind == Some(Kind::Fixed) {
            cx.warn(
                mtag.start,
                UrdfWarning::MimicOnFixed {
                    at: cx.at(mtag.start),
                    joint: name,
                    target: target.name.to_string(),
                    src: cx.src(),
                    span: span(mtag.clone()),
                },
            );
        } else if joint.kind.is_some() && joints[t].kind == Some(Kind::Fixed) {
            cx.error_at(target.value.clone(), |at, src, span| {
                UrdfError::MimicFixedSource {
                    at,
                    joint: name,
                    target: target.name.to_string(),
                    src,
                    span,
                }
            });
        }
    }
}
