//! Stage `codegen`: the generated, self-contained `no_std` controller crate.
//!
//! Three tiers, as in prost-build: [`crate::Config`] (build scripts and the CLI) over the
//! pure steps here: [`store`] (design → [`StoredDesign`], after the sampled-data
//! re-verification) → [`crate_files`] / [`module`] (strings, no disk) → [`write_crate`] /
//! [`write_if_changed`] (atomic, only when bytes change).
//!
//! The controller and its step order are documented in [`crate::analysis::sampled`];
//! [`reference`] re-implements the generated step on the host for the replayed trajectory.

pub mod reference;
pub mod render;
pub mod simulation;
pub mod stored;
pub mod write;

pub use crate::inputs::{file_hash, input_hash};
pub use render::{crate_files, f64_literal, module, REPLAY_STEPS};
pub use simulation::{Baseline, SimulationFigures};
pub use stored::{store, StoredDesign};
pub use write::{write_crate, write_if_changed};

use crate::analysis::sampled::SampledError;

/// Why no crate was generated. A failure leaves any previous output untouched.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum CodegenError {
    #[error(transparent)]
    #[diagnostic(transparent)]
    Sampled(#[from] SampledError),
    #[error(transparent)]
    #[diagnostic(transparent)]
    Output(#[from] crate::output::OutputError),
    #[error("{0}")]
    #[diagnostic(code(hinfgen::codegen::invalid))]
    Invalid(String),
    #[error("kinematics at the operating point failed: {0}")]
    #[diagnostic(code(hinfgen::codegen::kinematics))]
    Kinematics(String),
    #[error("{path}: {message}")]
    #[diagnostic(
        code(hinfgen::codegen::io),
        help("check that the folder exists and is writable")
    )]
    Io { path: String, message: String },
}
