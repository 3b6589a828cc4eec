//! Stage `artifact`: a finished design as data, below the stages that read it.
//!
//! [`StoredDesign`] is `design.json`'s content: the implemented discrete controller, the
//! model it was verified on and its figures; the nonlinear experiments' figures
//! ([`SimulationFigures`]) and the baseline ([`Baseline`]) are filled in by the main job.
//! `simulate` runs it, `codegen` renders it, `report` states it; none of them re-derives
//! what it holds. [`reference`] is the controller's step on the host, bit for bit the
//! generated crate's.

pub mod reference;
pub mod simulation;
pub mod stored;

pub use simulation::{Baseline, SimulationFigures};
pub use stored::{assemble, StoredDesign};

/// Why a design artifact could not be assembled or read.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum ArtifactError {
    /// A `design.json` that does not parse or is inconsistent, or a design verified at
    /// another sample rate than the spec's.
    #[error("{0}")]
    #[diagnostic(
        code(hinfgen::artifact::invalid),
        help("regenerate the design with this hinfgen (the main job writes design.json)")
    )]
    Invalid(String),
    /// The kinematics failed at the operating point.
    #[error("the kinematics at the operating point failed")]
    #[diagnostic(code(hinfgen::artifact::kinematics))]
    Kinematics(#[from] crate::dynamics::DynamicsError),
    #[error("cannot read {path}")]
    #[diagnostic(
        code(hinfgen::artifact::io),
        help("check that the file exists and is readable")
    )]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
}
