//! The errors of the linearize stage.

use crate::dynamics::DynamicsError;
use crate::symbolic::SymbolicError;

/// What went wrong; each message says what to change.
#[derive(Debug, Clone, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum LinearizeError {
    #[error(transparent)]
    #[diagnostic(transparent)]
    OffManifold(Box<OffManifold>),
    #[error(
        "projection onto the constraint manifold did not converge: ‖h‖ = {0:.3e} after {1} steps"
    )]
    #[diagnostic(
        code(hinfgen::linearize::projection),
        help("start from a q₀ closer to the constraints, or check that they are compatible with the joint limits")
    )]
    Projection(f64, usize),
    #[error("user-supplied basis N rejected: {0}")]
    #[diagnostic(
        code(hinfgen::linearize::basis),
        help("[linearization] `basis` must be an orthonormal basis of null(G) (2·n_v rows, n_r columns) and `static_basis` one of its complement (2·n_v rows, n_ρ columns); `hinfgen linearize --json` prints the default N and R")
    )]
    Basis(String),
    /// Carries the dynamics' own code and help (it names the joint or input at fault).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Dynamics(#[from] DynamicsError),
    #[error("exact linearization: {0}")]
    #[diagnostic(code(hinfgen::linearize::exact))]
    Symbolic(#[from] SymbolicError),
    #[error(
        "`exact` derivatives need a robot model (the symbolic dynamics); this plant has none — use `central`"
    )]
    #[diagnostic(code(hinfgen::linearize::exact_needs_robot))]
    ExactNeedsRobot,
    #[error("exact linearization is implemented at w = 0 (∂(J_dᵀw)/∂q is not in the graph)")]
    #[diagnostic(code(hinfgen::linearize::exact_at_w0))]
    ExactNeedsZeroDisturbance,
    #[error("exact linearization: bases, operating point, u or w of the wrong size")]
    #[diagnostic(code(hinfgen::linearize::exact_dimensions))]
    ExactDimensions,
    #[error(transparent)]
    #[diagnostic(transparent)]
    NothingToControl(Box<NothingToControl>),
    #[error("[output] {0}")]
    #[diagnostic(code(hinfgen::linearize::output))]
    Output(String),
    #[error(transparent)]
    #[diagnostic(transparent)]
    OutputBlind(Box<OutputBlind>),
    #[error(transparent)]
    #[diagnostic(transparent)]
    LoadUnit(Box<LoadUnit>),
    #[error(transparent)]
    #[diagnostic(transparent)]
    NoStandingTorque(Box<NoStandingTorque>),
    #[error(transparent)]
    #[diagnostic(transparent)]
    StandingSolve(Box<StandingSolve>),
}

/// What limits the standing margin of `u0 = "equilibrium"` when no torque stands
/// ([`NoStandingTorque`], `super::equilibrium`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MarginKind {
    /// μ f_n − ‖f_t‖: a foot would slip.
    Friction,
    /// f_n: a foot would pull on the floor.
    Normal,
    /// The centre of pressure off its sole: a foot would tip.
    CentreOfPressure,
    /// The torsion of a sole (or of a foot without one).
    Torsion,
    /// A URDF effort limit.
    Effort,
}

crate::names::serde_names!(MarginKind);

/// `u0 = "equilibrium"` found no torque within the effort limits that holds the robot at
/// q₀ with every ground contact on the floor (boxed in [`LinearizeError`]: it carries the
/// spec's text for its label).
#[derive(Debug, Clone, thiserror::Error, miette::Diagnostic)]
#[error("no torque holds the robot at q₀ with every foot on the floor: {reason}")]
#[diagnostic(code(hinfgen::linearize::no_standing_torque), help("{help}"))]
pub struct NoStandingTorque {
    /// The best smallest contact margin (N; ≤ 0), NaN when no holding torque is within the
    /// effort limits at all.
    pub margin_n: f64,
    /// What limits it.
    pub kind: MarginKind,
    /// The contact (or, for an effort limit, the actuator) that limits it.
    pub limiting: String,
    /// What the best torque asks, in one sentence.
    pub reason: String,
    /// The lever.
    pub help: String,
    #[source_code]
    pub src: crate::spec::SpecSource,
    /// The spec's `u0` (or its `[operating_point]`).
    #[label("u0 = \"equilibrium\": the torque with the most contact margin")]
    pub at: Option<miette::SourceSpan>,
}

/// The program of `u0 = "equilibrium"` did not solve, or its answer failed the check
/// after the solve: a numerical failure, not the spec's.
#[derive(Debug, Clone, thiserror::Error, miette::Diagnostic)]
#[error("the equilibrium torque with the most contact margin could not be computed: {detail}")]
#[diagnostic(
    code(hinfgen::linearize::standing_solve),
    help("a numerical failure of hinfgen's standing-torque program, not of the spec (please report it); `u0 = \"minimum_norm\"` takes the minimum-norm holding torque instead")
)]
pub struct StandingSolve {
    /// What failed.
    pub detail: String,
    #[source_code]
    pub src: crate::spec::SpecSource,
    /// The spec's `u0` (or its `[operating_point]`).
    #[label("u0")]
    pub at: Option<miette::SourceSpan>,
}

/// The operating point is off the constraint manifold (boxed in [`LinearizeError`]: it
/// carries the spec's text for its label).
#[derive(Debug, Clone, thiserror::Error, miette::Diagnostic)]
#[error(
    "the operating point is off the constraint manifold: ‖h(q₀)‖ = {h:.3e}, ‖J q̇₀‖ = {jv:.3e} \
     (tolerance {tol:.1e}); worst row: {worst}"
)]
#[diagnostic(code(hinfgen::linearize::off_manifold), help("{help}"))]
pub struct OffManifold {
    /// ‖h(q₀)‖ (m, or rad for joint rows).
    pub h: f64,
    /// ‖J q̇₀‖.
    pub jv: f64,
    /// The tolerance on both.
    pub tol: f64,
    /// The worst row, named, with its value.
    pub worst: String,
    /// What to change.
    pub help: String,
    /// The spec, so the diagnostic points at the constraint responsible.
    #[source_code]
    pub src: crate::spec::SpecSource,
    /// The `[[constraint]]` table of the worst row (none for a URDF mimic row).
    #[label("{worst}")]
    pub at: Option<miette::SourceSpan>,
}

/// The performance output z puts no weight on the robot's active state (C₁ = 0): γ would
/// bound the effort (or nothing) and certify nothing about the robot.
#[derive(Debug, Clone, thiserror::Error, miette::Diagnostic)]
#[error(
    "[output] does not see the robot's state ({cause}), so a bound γ on z certifies nothing \
     about the robot's motion"
)]
#[diagnostic(code(hinfgen::linearize::output_blind), help("{help}"))]
pub struct OutputBlind {
    /// Why C₁ is zero and what is left of z.
    pub cause: String,
    /// The weight to add.
    pub help: String,
    #[source_code]
    pub src: crate::spec::SpecSource,
    /// The `[output]` table.
    #[label("no weight on a coordinate that moves")]
    pub at: Option<miette::SourceSpan>,
}

/// `[loads] unit` far off the robot's torque scale: the load estimate would vanish from
/// the model or swamp it.
#[derive(Debug, Clone, thiserror::Error, miette::Diagnostic)]
#[error("[loads] unit = {unit:e} is off the robot's scale: {reason}")]
#[diagnostic(code(hinfgen::linearize::load_unit), help("{help}"))]
pub struct LoadUnit {
    pub unit: f64,
    /// The torque scale it was compared with, and what follows.
    pub reason: String,
    /// The range to pick from.
    pub help: String,
    #[source_code]
    pub src: crate::spec::SpecSource,
    /// `unit` in `[loads]`.
    #[label("the load per unit of its static state")]
    pub at: Option<miette::SourceSpan>,
}

/// The constraints hold every degree of freedom, n_r = 0 (boxed in [`LinearizeError`]: it
/// carries the spec's text for its labels).
#[derive(Debug, Clone, thiserror::Error, miette::Diagnostic)]
#[error(
    "nothing left to control: the {rows} constraint rows (rank {rank}) hold all {nv} degrees of \
     freedom of `{robot}`, so no active state remains (n_r = 0){holders}"
)]
#[diagnostic(code(hinfgen::linearize::nothing_to_control), help("{help}"))]
pub struct NothingToControl {
    pub robot: String,
    pub nv: usize,
    pub rows: usize,
    pub rank: usize,
    /// What each constraint holds, beginning with ": " (empty without constraints).
    pub holders: String,
    pub help: String,
    #[source_code]
    pub src: crate::spec::SpecSource,
    /// Each `[[constraint]]`, labelled with what it holds.
    #[label(collection)]
    pub labels: Vec<miette::LabeledSpan>,
}
