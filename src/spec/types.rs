//! The parsed spec: plain values, each name and number carrying its byte span in the TOML.
//!
//! Units: SI (m, rad, N, N·m, s). "World" means the model's root frame. Everything here
//! is data; matrices are built by the linearization stage.

use super::error::Source;

pub use super::error::Span;
pub use crate::model::Base;

/// A name written in the spec (a link, joint, coordinate or entry name) and where.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Name {
    /// The name as written.
    pub name: String,
    /// Where it is written (the string literal, quotes included).
    pub span: Span,
}

impl Name {
    /// The name as a `&str`.
    pub fn as_str(&self) -> &str {
        &self.name
    }
}

/// A number written in the spec (a TOML number or an expression string) and where.
#[derive(Debug, Clone, PartialEq)]
pub struct Number {
    /// Its value (always finite).
    pub value: f64,
    /// Where it is written.
    pub span: Span,
}

/// A world axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Axis {
    /// World x.
    X,
    /// World y.
    Y,
    /// World z.
    Z,
}

impl Axis {
    /// 0 for x, 1 for y, 2 for z.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// `"x"`, `"y"` or `"z"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }
}

/// One row of a `weld`: a world axis of the link's position or of its orientation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PoseAxis {
    /// The world position of the welded point along this axis (`"x"`, `"y"`, `"z"`).
    Translation(Axis),
    /// The small-angle rotation of the link about this world axis (`"rx"`, `"ry"`,
    /// `"rz"`).
    Rotation(Axis),
}

impl PoseAxis {
    /// All six, in the default row order of a weld: x, y, z, rx, ry, rz.
    pub(crate) const ALL: [PoseAxis; 6] = [
        PoseAxis::Translation(Axis::X),
        PoseAxis::Translation(Axis::Y),
        PoseAxis::Translation(Axis::Z),
        PoseAxis::Rotation(Axis::X),
        PoseAxis::Rotation(Axis::Y),
        PoseAxis::Rotation(Axis::Z),
    ];

    /// `"x"` … `"z"`, `"rx"` … `"rz"`.
    pub fn as_str(self) -> &'static str {
        match self {
            PoseAxis::Translation(a) => a.as_str(),
            PoseAxis::Rotation(Axis::X) => "rx",
            PoseAxis::Rotation(Axis::Y) => "ry",
            PoseAxis::Rotation(Axis::Z) => "rz",
        }
    }
}

/// Gravity above this (m/s²) is no planet's (Jupiter's is 24.8): a units slip.
pub(crate) const IMPLAUSIBLE_GRAVITY: f64 = 100.0;

/// The whole spec file.
#[derive(Debug, Clone)]
pub struct Spec {
    /// The file name and text (for diagnostics of later stages).
    pub source: Source,
    /// How the URDF's root link is attached to the world; default [`Base::Fixed`] (as the
    /// URDF is written). [`Base::Floating`] adds a free-flyer root joint `root_joint`.
    pub base: Base,
    /// Where `base` is written, if it is.
    pub base_span: Option<Span>,
    /// Gravity acceleration in world axes (m/s²); default `[0, 0, -9.81]`.
    pub gravity: [f64; 3],
    /// The span of each top-level key as written (`gravity`, the `synthesis` of
    /// `[synthesis]`, …), for diagnostics of later stages; absent keys are absent.
    pub key_spans: std::collections::BTreeMap<String, Span>,
    /// The holonomic constraints h(q) = 0, in file order (their rows of G/J in that order).
    pub constraints: Vec<Constraint>,
    /// The top-level `friction`: the friction coefficient of every ground contact that
    /// does not give its own.
    pub friction: Option<f64>,
    /// Coordinates whose generalized force is an input, in the order of u (the selection
    /// matrix S: column k is the unit vector of `actuated[k]`). Never empty.
    pub actuated: Vec<Name>,
    /// The linearization point.
    pub operating_point: OperatingPoint,
    /// Measured outputs y, in the order of y (rows of C and D₂).
    pub sensors: Vec<Sensor>,
    /// Disturbance inputs w, in the order of w (columns of D₁, D₂, D₃).
    pub disturbances: Vec<Disturbance>,
    /// Constant unknown loads estimated as static states (`[loads]`, `[[load]]`; default
    /// none).
    pub loads: Loads,
    /// The performance output z = C₁ r + C₂ e + D₃ w.
    pub output: Output,
    /// Options of the linearization stage.
    pub linearization: Linearization,
    /// Options of the synthesis stage.
    pub synthesis: Synthesis,
    /// Options of the code generator.
    pub codegen: Codegen,
}

impl Spec {
    /// The spec's file name.
    pub fn file_name(&self) -> &str {
        self.source.name()
    }

    /// Names of the actuated coordinates, in the order of u.
    pub fn actuated_names(&self) -> Vec<&str> {
        self.actuated.iter().map(Name::as_str).collect()
    }

    /// A constraint by name.
    pub fn constraint(&self, name: &str) -> Option<&Constraint> {
        self.constraints.iter().find(|c| c.name.name == name)
    }

    /// Where a top-level key is written, if it is.
    pub(crate) fn key_span(&self, key: &str) -> Option<Span> {
        self.key_spans.get(key).cloned()
    }

    /// A sensor by name.
    pub fn sensor(&self, name: &str) -> Option<&Sensor> {
        self.sensors.iter().find(|s| s.name.name == name)
    }

    /// A disturbance by name.
    pub fn disturbance(&self, name: &str) -> Option<&Disturbance> {
        self.disturbances.iter().find(|d| d.name.name == name)
    }
}

/// One named holonomic constraint (`[[constraint]]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// Its name (unique among constraints).
    pub name: Name,
    /// What it constrains.
    pub kind: ConstraintKind,
    /// Whether it is a foot standing on the ground (pushes only, within its friction cone
    /// and its sole) or a true bilateral constraint (`contact`, default bilateral).
    pub contact: Contact,
    /// The whole `[[constraint]]` table.
    pub span: Span,
}

/// What kind of contact a constraint models (`contact = "ground"` / `"bilateral"`).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Contact {
    /// A closed chain, a grip, a pinned end effector: it holds in every direction and is
    /// never judged (the default, what the constraint rows mean on their own).
    #[default]
    Bilateral,
    /// A foot on the ground: it can push but not pull along `normal`, its tangential force
    /// is bounded by `friction`·(normal force) and, for a weld, its centre of pressure must
    /// stay on `sole`.
    Ground(GroundContact),
}

impl Contact {
    /// The ground contact, if this is one.
    pub fn ground(&self) -> Option<&GroundContact> {
        match self {
            Contact::Ground(g) => Some(g),
            Contact::Bilateral => None,
        }
    }
}

/// A foot on the ground (`contact = "ground"`).
#[derive(Debug, Clone, PartialEq)]
pub struct GroundContact {
    /// Coulomb friction coefficient μ (`friction`, or the top-level `friction`).
    pub friction: f64,
    /// The ground's unit normal in world axes, pointing out of the ground (`normal`, or
    /// −gravity/|gravity|).
    pub normal: [f64; 3],
    /// The support rectangle of a flat foot (`sole`, a weld only), measured from the held
    /// point along the link's x and y axes laid flat on the ground.
    pub sole: Option<Sole>,
    /// Where `contact = "ground"` is written.
    pub span: Span,
}

/// A flat foot's support rectangle (m), measured on the ground from the held point along
/// the link's x axis projected on the ground and the axis across it: the centre of pressure
/// must stay in x ∈ \[x₀, x₁\], y ∈ \[y₀, y₁\]. Torsional friction is that of a uniform
/// pressure over it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sole {
    pub x: [f64; 2],
    pub y: [f64; 2],
}

impl Sole {
    /// The mean distance of the rectangle's points from its centre (m): a uniform pressure
    /// over the sole resists a twist up to μ·f_n times this.
    pub fn torsion_radius(&self) -> f64 {
        // midpoint rule on a 32 × 32 grid: within 0.1 % of the closed form, and obvious
        let (a, b) = (self.x[1] - self.x[0], self.y[1] - self.y[0]);
        let n = 32;
        let mut sum = 0.0;
        for i in 0..n {
            for j in 0..n {
                let x = ((i as f64 + 0.5) / n as f64 - 0.5) * a;
                let y = ((j as f64 + 0.5) / n as f64 - 0.5) * b;
                sum += x.hypot(y);
            }
        }
        sum / (n * n) as f64
    }

    /// The signed distance (m) of a point (x, y) in the link's frame from the rectangle's
    /// nearest edge: positive inside.
    pub fn margin(&self, x: f64, y: f64) -> f64 {
        (x - self.x[0])
            .min(self.x[1] - x)
            .min(y - self.y[0])
            .min(self.y[1] - y)
    }
}

/// What a constraint holds fixed. Each selected axis is one scalar row of h(q).
#[derive(Debug, Clone, PartialEq)]
pub enum ConstraintKind {
    /// `kind = "pin"`: the world position of `point` (in `link` coordinates) is fixed
    /// along each of `axes`, at `target` (world, m) or, when `None`, at its position in
    /// the operating point.
    Pin {
        /// A URDF link (any frame of the model).
        link: Name,
        /// The point in link coordinates (m); default the link origin.
        point: [f64; 3],
        /// World axes held fixed, in the order of their rows; non-empty, no repeats.
        axes: Vec<Axis>,
        /// World position held (m), only the selected axes matter; `None`: the point's
        /// position at the operating point.
        target: Option<[f64; 3]>,
    },
    /// `kind = "tie"`: the world-axis components of p(link, point) − p(other_link,
    /// other_point) along `axes` are held at `target` or, when `None`, at their value in
    /// the operating point (a closed kinematic loop).
    Tie {
        /// First link.
        link: Name,
        /// Point on the first link, in its coordinates (m).
        point: [f64; 3],
        /// Second link.
        other_link: Name,
        /// Point on the second link, in its coordinates (m).
        other_point: [f64; 3],
        /// World axes of the relative position held fixed.
        axes: Vec<Axis>,
        /// Relative position held (world, m); `None`: its value at the operating point.
        target: Option<[f64; 3]>,
    },
    /// `kind = "weld"`: the link's pose is held: the world position of `point` along the
    /// translation axes (at `target`, or where it is at the operating point) and the
    /// link's orientation about the rotation axes (at its operating-point orientation;
    /// docs/method.md §1b gives the residual).
    Weld {
        /// A URDF link (any frame of the model).
        link: Name,
        /// The point whose position is held, in link coordinates (m); default the origin.
        point: [f64; 3],
        /// Rows in order; non-empty, no repeats; default all six.
        axes: Vec<PoseAxis>,
        /// World position held (m); `None`: the point's position at the operating point.
        target: Option<[f64; 3]>,
    },
    /// `kind = "joint"`: one coordinate locked at `target` (rad or m) or, when `None`,
    /// at its operating-point value.
    Joint {
        /// A coordinate name (see [`crate::model::Model::coordinate_names`]).
        joint: Name,
        /// The locked value.
        target: Option<f64>,
    },
}

/// How the operating-point input u₀ is chosen (`[operating_point] u0`): the one enum of
/// this option, from the spec through the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InputPoint {
    /// u₀ = 0 (what the paper does; the drift Nᵀφ(x₀, 0, 0) is then dropped).
    Zero,
    /// u₀ = the torque that holds x₀ with the most margin at every ground contact, within
    /// the effort limits (the default; docs/method.md §3c). Without ground contacts, or
    /// when only one torque holds x₀, the minimum-norm one.
    #[default]
    Equilibrium,
    /// u₀ = the least-squares (minimum-norm) equilibrium torque, whatever it asks of the
    /// floor.
    MinimumNorm,
}

crate::names::serde_names!(InputPoint);

/// The linearization point (`[operating_point]`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OperatingPoint {
    /// Coordinate values (rad or m) by coordinate name, in file order; coordinates not
    /// listed are at the model's neutral configuration (0). For a floating joint the
    /// `.vx .vy .vz` entries are the position and `.wx .wy .wz` a rotation vector.
    pub q: Vec<(Name, Number)>,
    /// Velocities (rad/s or m/s) by coordinate name; unlisted ones are 0.
    pub v: Vec<(Name, Number)>,
    /// How u₀ is chosen.
    pub u0: InputPoint,
    /// Where `u0` is written, if it is (for the diagnostics of the linearization).
    pub u0_span: Option<Span>,
}

impl OperatingPoint {
    /// The value given for coordinate `name` in `q`, if any.
    pub fn q_of(&self, name: &str) -> Option<f64> {
        self.q
            .iter()
            .find(|(n, _)| n.name == name)
            .map(|(_, v)| v.value)
    }

    /// The value given for coordinate `name` in `v`, if any.
    pub fn v_of(&self, name: &str) -> Option<f64> {
        self.v
            .iter()
            .find(|(n, _)| n.name == name)
            .map(|(_, v)| v.value)
    }
}

/// Position or velocity part of the state x = (q, v).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum StatePart {
    /// `q.<coordinate>`: a configuration coordinate (tangent-space for floating joints).
    Position,
    /// `v.<coordinate>`: a velocity coordinate.
    Velocity,
}

/// One term `coefficient · x[part, coordinate]` of a linear combination of states.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// Position or velocity.
    pub part: StatePart,
    /// The coordinate name (after the `q.`/`v.` prefix).
    pub coordinate: String,
    /// The coefficient.
    pub coefficient: f64,
    /// Where the key (`"q.joint1"`) is written.
    pub span: Span,
}

/// What a sensor measures.
#[derive(Debug, Clone, PartialEq)]
pub enum Measurement {
    /// `row = { "q.joint1" = 1.0, "v.joint2" = 1.0 }`: a linear combination of states (one
    /// row of C in physical coordinates). Terms in file order, never empty.
    Linear(Vec<Term>),
    /// `kind = "orientation"`: the small-angle rotation of `frame` about the world `axis`
    /// relative to its orientation at the operating point (rad).
    Orientation {
        /// The frame (URDF link).
        frame: Name,
        /// The world axis.
        axis: Axis,
    },
    /// `kind = "angular_rate"`: the angular velocity of `frame` about the world `axis`
    /// (rad/s).
    AngularRate {
        /// The frame (URDF link).
        frame: Name,
        /// The world axis.
        axis: Axis,
    },
}

/// One measured output (`[[sensor]]`): one row of y = C x + D₂ w.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    /// Its name (unique among sensors).
    pub name: Name,
    /// What it measures.
    pub measurement: Measurement,
    /// Its row of D₂: either one number (allowed only when there is at most one
    /// disturbance, then it is that entry) or one number per disturbance. Empty when
    /// `noise` is not given (a zero row).
    pub noise: Vec<f64>,
    /// Where `noise` is written (the table when absent).
    pub noise_span: Span,
    /// The whole `[[sensor]]` table.
    pub span: Span,
}

impl Sensor {
    /// This sensor's row of D₂ for `n_disturbances` disturbances (zeros when `noise` is
    /// absent; a single number fills the row). The checked spec guarantees the length fits.
    pub(crate) fn noise_row(&self, n_disturbances: usize) -> Vec<f64> {
        match self.noise.len() {
            0 => vec![0.0; n_disturbances],
            1 => vec![self.noise[0]; n_disturbances],
            _ => self.noise.clone(),
        }
    }
}

/// Where a disturbance force acts on its link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ForcePoint {
    /// `point = "com"`: the centre of mass of the rigid body the link belongs to (the link
    /// plus every link welded to it by fixed joints).
    CenterOfMass,
    /// `point = [x, y, z]`: a point in link coordinates (m).
    Local([f64; 3]),
}

/// What a disturbance is.
#[derive(Debug, Clone, PartialEq)]
pub enum DisturbanceKind {
    /// `kind = "force"`: w times `direction` (world, N per unit w) applied at `point` on
    /// `link`; its column of J_dᵀ is the point's Jacobian projected on `direction`.
    /// The direction is not normalized: its length scales w.
    Force {
        /// The link (any frame).
        link: Name,
        /// The application point.
        point: ForcePoint,
        /// World direction; never zero.
        direction: [f64; 3],
    },
    /// `kind = "joint"`: a generalized force w on one coordinate (its unit vector is the
    /// column of J_dᵀ).
    Joint {
        /// A coordinate name.
        joint: Name,
    },
}

/// One disturbance input (`[[disturbance]]`): one entry of w.
#[derive(Debug, Clone, PartialEq)]
pub struct Disturbance {
    /// Its name (unique among disturbances).
    pub name: Name,
    /// Its kind.
    pub kind: DisturbanceKind,
    /// The whole `[[disturbance]]` table.
    pub span: Span,
}

/// Which loads `[loads] estimate` adds: the one enum of this option.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LoadEstimate {
    /// No loads besides the `[[load]]` entries (default).
    #[default]
    None,
    /// One constant generalized force per actuated coordinate (actuator bias, payload,
    /// gravity error as the motors see it), named after the coordinate.
    Actuated,
}

crate::names::serde_names!(LoadEstimate);

/// One constant unknown load (`[[load]]`): a generalized force d with ḋ = 0, estimated as a
/// static state. Its map is a disturbance's (a coordinate's unit vector, or a force at a
/// point of a link through the point's Jacobian).
#[derive(Debug, Clone, PartialEq)]
pub struct Load {
    /// Its name (unique among loads; default: the coordinate or the link).
    pub name: Name,
    /// Where it acts (a `joint` kind carries the coordinate).
    pub kind: DisturbanceKind,
    /// The whole `[[load]]` table.
    pub span: Span,
}

/// `[loads]` and `[[load]]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Loads {
    /// `[loads] estimate`; default `"none"`.
    pub estimate: LoadEstimate,
    /// `[loads] unit`: how much load (N·m or N per unit of the load's map) one unit of a
    /// load's static state is; default 1. It changes only the scaling the synthesis sees.
    pub unit: f64,
    /// Where `unit` is written (`None` when it is not).
    pub unit_span: Option<Span>,
    /// The `[[load]]` entries, in file order (after the `estimate` ones).
    pub entries: Vec<Load>,
}

impl Default for Loads {
    fn default() -> Self {
        Loads {
            estimate: LoadEstimate::None,
            unit: 1.0,
            unit_span: None,
            entries: Vec::new(),
        }
    }
}

impl Loads {
    /// Whether the spec declares no load at all (today's model, unchanged).
    pub fn is_empty(&self) -> bool {
        self.estimate == LoadEstimate::None && self.entries.is_empty()
    }
}

/// A block of the performance output, written as a word or as a matrix.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// `"ones"`: every entry 1 (the paper's 1ᵀ rows).
    Ones,
    /// `"zero"`: every entry 0.
    Zero,
    /// An explicit matrix, row by row; rows all have the same non-zero length.
    Matrix(Vec<Vec<f64>>),
}

impl Block {
    /// Number of rows when explicit.
    pub fn rows(&self) -> Option<usize> {
        match self {
            Block::Matrix(m) => Some(m.len()),
            _ => None,
        }
    }

    /// Number of columns when explicit.
    pub fn cols(&self) -> Option<usize> {
        match self {
            Block::Matrix(m) => m.first().map(Vec::len),
            _ => None,
        }
    }
}

/// How C₁ (acting on the active states r) is given.
#[derive(Debug, Clone, PartialEq)]
pub enum ActiveOutput {
    /// `C1 = …`: directly, in the tool's basis of r (n_r columns).
    Block(Block),
    /// `weights = [ { "q.joint1" = 1.0 }, … ]`: each map is one row W_k of physical
    /// weights on δx; the linearization stage sets C₁ = W N.
    Weights(Vec<Vec<Term>>),
}

/// Weights on a family of named things appended to z: `[output] effort` (the actuators,
/// rows D₁₂ u) and `[output] contact` (the ground contacts' forces).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum RowWeights {
    /// No term (the default; also a weight 0).
    #[default]
    None,
    /// The same weight > 0 on every member.
    All(f64),
    /// Weights ≥ 0 on named members (the others 0).
    Each(Vec<(Name, f64)>),
}

/// `[output] effort`: the control-effort weight on each actuator.
pub type Effort = RowWeights;

/// The performance output z = C₁ r + C₂ e + D₃ w (`[output]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// C₁ (n_z × n_r); default `"ones"`.
    pub c1: ActiveOutput,
    /// C₂ (n_z × n, n = 2·nv, on the full estimation error e); default `"ones"`.
    pub c2: Block,
    /// D₃ (n_z × n_w); default `"zero"`.
    pub d3: Block,
    /// The effort weight; default none.
    pub effort: Effort,
    /// The weight on each ground contact's force deviations (`[output] contact`); default
    /// none.
    pub contact: RowWeights,
    /// Where `contact` is written (empty when it is not).
    pub contact_span: Span,
    /// Span of the `[output]` table (or of the file start when absent).
    pub span: Span,
}

impl Default for Output {
    fn default() -> Output {
        Output {
            c1: ActiveOutput::Block(Block::Ones),
            c2: Block::Ones,
            d3: Block::Zero,
            effort: Effort::None,
            contact: RowWeights::None,
            contact_span: 0..0,
            span: 0..0,
        }
    }
}

impl Output {
    /// n_z: the number of rows given by any explicit matrix or weight list (they agree in
    /// a parsed spec), or 1 when every block is a word.
    pub fn rows(&self) -> usize {
        let c1 = match &self.c1 {
            ActiveOutput::Block(b) => b.rows(),
            ActiveOutput::Weights(w) => Some(w.len()),
        };
        c1.or(self.c2.rows()).or(self.d3.rows()).unwrap_or(1)
    }
}

/// Which linearization the next stage computes: the one enum of this option, from the
/// spec (`method = "central"`) through the CLI (`--method`) to the JSON (`"method"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LinearizationMethod {
    /// One-sided differences with the paper's steps (1e-4 for states and w, 1e-5 for u),
    /// drift dropped: reproduces the paper's printed matrices.
    Paper,
    /// Central differences (the default).
    #[default]
    Central,
    /// Exact derivatives from the symbolic stage.
    Exact,
}

crate::names::serde_names!(LinearizationMethod);

/// Which perturbations of the constraints are static states ρ: the one enum of this
/// option (spec `static_states`, CLI `--static-states`, JSON `"static_states"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StaticStates {
    /// Only the position components (default; avoids undetectable velocity statics).
    #[default]
    Position,
    /// All of R's columns, as the paper does.
    Full,
}

crate::names::serde_names!(StaticStates);

/// `[linearization]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Linearization {
    /// Default `"central"`.
    pub method: LinearizationMethod,
    /// A user-supplied N, row by row (n = 2·nv rows, n_r columns); `None`: computed.
    pub basis: Option<Vec<Vec<f64>>>,
    /// Where `basis` is written (`0..0` when absent).
    pub basis_span: Span,
    /// A user-supplied R (static directions), row by row (2·nv rows, n_ρ columns);
    /// `None`: computed.
    pub static_basis: Option<Vec<Vec<f64>>>,
    /// Where `static_basis` is written (`0..0` when absent).
    pub static_basis_span: Span,
    /// Default `"position"`.
    pub static_states: StaticStates,
    /// Singular values below this count as zero in rank decisions; `None`: the stage's
    /// default.
    pub rank_tolerance: Option<f64>,
}

/// How ε is searched: the one enum of this option (spec `search`, CLI `--search`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Search {
    /// The stage picks (default).
    #[default]
    Auto,
    /// A plain grid over the range.
    Grid,
}

crate::names::serde_names!(Search);

/// Which interior-point method solves Theorem 1 (spec `solver`; docs/method.md §5f).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// The structured solver from a main LMI of 100 rows on, Clarabel below it (default).
    #[default]
    Auto,
    /// Clarabel on PSD cones.
    Clarabel,
    /// The structured HKM solver of `synthesis::sdp` (Schur complement from the factored
    /// terms, dense Cholesky), falling back to Clarabel at an ε where it gives no candidate.
    Structured,
}

crate::names::serde_names!(Solver);

/// Whether the design stage picks the decay rate and the gain bounds (spec `tune`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Tune {
    /// The spec's `min_decay_rate`, `max_gain_kr`, `max_gain_l` as written (default).
    #[default]
    Off,
    /// The largest decay rate, with gain bounds, whose sampled loop meets its bound at the
    /// crate's rate and whose controller holds the nonlinear robot; the values the spec
    /// writes are kept.
    Auto,
}

crate::names::serde_names!(Tune);

/// `[synthesis]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Synthesis {
    /// Default `"auto"`.
    pub search: Search,
    /// Step of the κ grid; > 0, default 0.001.
    pub kappa_step: f64,
    /// Range of ε searched, `[low, high]` with 0 < low < high; default `[1e-5, 1.0]`.
    pub epsilon: [f64; 2],
    /// Bound on the entries' size of K_r (none by default); > 0.
    pub max_gain_kr: Option<f64>,
    /// Bound on the size of L (none by default); > 0.
    pub max_gain_l: Option<f64>,
    /// Strictness margin of the LMIs (≥ 0; `None`: the stage's default).
    pub margin: Option<f64>,
    /// α (rad/s, ≥ 0): every closed-loop pole must have Re λ ≤ −α; default 0 (none).
    pub min_decay_rate: f64,
    /// Whether `min_decay_rate` was written (a tuned design keeps it).
    pub min_decay_rate_given: bool,
    /// Default [`Tune::Off`].
    pub tune: Tune,
    /// Default [`Solver::Auto`].
    pub solver: Solver,
}

impl Default for Synthesis {
    fn default() -> Synthesis {
        Synthesis {
            search: Search::Auto,
            kappa_step: 0.001,
            epsilon: [1e-5, 1.0],
            max_gain_kr: None,
            max_gain_l: None,
            margin: None,
            min_decay_rate: 0.0,
            min_decay_rate_given: false,
            tune: Tune::Off,
            solver: Solver::Auto,
        }
    }
}

/// The controller's default sample rate (Hz).
pub(crate) const DEFAULT_SAMPLE_RATE_HZ: f64 = 1000.0;

/// `[codegen]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Codegen {
    /// Controller sample rate (Hz); > 0, default 1000.
    pub sample_rate_hz: f64,
    /// Clamp u to the URDF effort limits; default true.
    pub saturate: bool,
    /// Name of the generated crate; `None`: derived from the robot name.
    pub crate_name: Option<String>,
    /// The floating-point type the crate's matrices and step use; default f64.
    pub scalar: Scalar,
}

/// The floating-point type of the generated controller (spec `[codegen] scalar`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scalar {
    /// IEEE double precision (default).
    #[default]
    F64,
    /// IEEE single precision, for FPUs without double precision (Cortex-M4F/M33): every
    /// constant is rounded to f32 and the design re-verifies the loop as rounded.
    F32,
}

crate::names::serde_names!(Scalar);

impl Default for Codegen {
    fn default() -> Codegen {
        Codegen {
            sample_rate_hz: DEFAULT_SAMPLE_RATE_HZ,
            saturate: true,
            crate_name: None,
            scalar: Scalar::F64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The words specs, the CLI, scripts reading the JSON use: serde's names, pinned.
    #[test]
    fn option_words_are_the_serde_names() {
        crate::names::assert_serde_names!(Base, ["fixed", "floating"]);
        crate::names::assert_serde_names!(LoadEstimate, ["none", "actuated"]);
        crate::names::assert_serde_names!(LinearizationMethod, ["paper", "central", "exact"]);
        crate::names::assert_serde_names!(StaticStates, ["position", "full"]);
        crate::names::assert_serde_names!(Search, ["auto", "grid"]);
        crate::names::assert_serde_names!(Solver, ["auto", "clarabel", "structured"]);
        crate::names::assert_serde_names!(InputPoint, ["zero", "equilibrium", "minimum_norm"]);
        crate::names::assert_serde_names!(Scalar, ["f64", "f32"]);
    }
}
