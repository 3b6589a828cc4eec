//! Stage `artifact`: a finished design as data, below the stages that read it.
//!
//! [`StoredDesign`] is `design.json`'s content: the implemented discrete controller, the
//! model it was verified on and its figures; the nonlinear experiments' figures
//! ([`SimulationFigures`]) and the baseline ([`Baseline`]) are filled in by the main job.
//! `simulate` runs it, `codegen` renders it, `report` states it; none of them re-derives
//! what it holds. [`reference`] is the controller's step on the host, bit for bit the
//! generated crate's.

pub mod checked;
mod integrity;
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
    /// A `design.json` whose parts are not the ones hinfgen wrote: a part's SHA-256 is not
    /// the one its `integrity` records (or that record is gone).
    #[error("{path} was edited after hinfgen wrote it: {changes}")]
    #[diagnostic(
        code(hinfgen::artifact::tampered),
        help(
            "a design.json is hinfgen's output, not an input: regenerate it with `hinfgen {urdf}` \
             (the URDF it was made from, with its spec)"
        )
    )]
    Tampered {
        path: String,
        /// What differs, e.g. "discrete.K was changed".
        changes: String,
        /// The design's URDF file name (`urdf_file`).
        urdf: String,
    },
    /// The stored discrete loop is not what its figures say (re-verified on reading).
    #[error("{path}: {what}")]
    #[diagnostic(
        code(hinfgen::artifact::reverify),
        help(
            "the design's matrices and figures disagree, so its certificate does not hold: \
             regenerate it with `hinfgen {urdf}`"
        )
    )]
    Reverify {
        path: String,
        what: String,
        urdf: String,
    },
    /// A design read for a URDF and spec whose names or dimensions are not the design's.
    #[error("{path} was made for other inputs than {inputs}: {what}")]
    #[diagnostic(
        code(hinfgen::artifact::other_inputs),
        help(
            "give the design made from these inputs, or make one from them with `hinfgen {urdf}`"
        )
    )]
    OtherInputs {
        path: String,
        /// "URDF + spec" as given.
        inputs: String,
        what: String,
        /// The URDF given.
        urdf: String,
    },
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
