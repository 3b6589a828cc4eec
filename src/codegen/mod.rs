//! Stage `codegen`: the generated, self-contained `no_std` controller crate.
//!
//! Three tiers, as in prost-build: [`crate::Config`] (build scripts and the CLI) over the
//! pure steps here: [`store`] (design → [`StoredDesign`], after the sampled-data
//! re-verification) → [`crate_files`] / [`module`] (strings, no disk) → [`write_crate`] /
//! [`write_if_changed`] (atomic, only when bytes change).
//!
//! The controller and its step order are documented in [`crate::analysis::sampled`];
//! [`reference`] re-implements the generated step on the host for the replayed trajectory.

pub mod model;
pub mod render;
pub mod rounding;
pub mod write;

// The artifact's paths as they were when it lived here (users' build scripts name them).
pub use crate::artifact::{reference, simulation, stored};
pub use crate::artifact::{Baseline, SimulationFigures, StoredDesign};
pub use crate::inputs::{file_hash, input_hash};
pub use model::{nonlinear, with_model};
pub use render::{crate_files, f64_literal, module, REPLAY_STEPS};
pub use write::{write_crate, write_if_changed};

/// `design.json`'s complete content for a verified design: the artifact
/// ([`crate::artifact::assemble`]) with its `model` module emitted for the robot's plant.
///
/// # Errors
/// As [`crate::artifact::assemble`] and [`nonlinear`].
pub fn store(
    inputs: &crate::inputs::Inputs,
    design: &crate::design::Design,
) -> Result<StoredDesign, CodegenError> {
    let artifact = crate::artifact::assemble(inputs, design)?;
    let q0 = &design.linearization.q0;
    let plant = crate::dynamics::RobotPlant::new(&inputs.urdf.model, &inputs.spec, q0)?;
    with_model(artifact, &plant, q0)
}

use crate::analysis::sampled::SampledError;

crate::error_enum::error_enum! {
/// Why no crate was generated. A failure leaves any previous output untouched.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum CodegenError {
    transparent {
        Sampled(SampledError),
        Output(crate::output::OutputError),
        Artifact(crate::artifact::ArtifactError),
    }
    /// The symbolic dynamics could not be emitted.
    #[error("emitting the model module failed")]
    #[diagnostic(code(hinfgen::codegen::symbolic))]
    Symbolic(#[from] crate::symbolic::SymbolicError),
    /// The numeric dynamics failed at a reference state of the model module's test.
    #[error("the dynamics failed at a reference state of the model module")]
    #[diagnostic(code(hinfgen::codegen::dynamics))]
    Dynamics(#[from] crate::dynamics::DynamicsError),
    #[error("{0}")]
    #[diagnostic(code(hinfgen::codegen::invalid))]
    Invalid(String),
    #[error("{path}: {message}")]
    #[diagnostic(
        code(hinfgen::codegen::io),
        help("check that the folder exists and is writable")
    )]
    Io { path: String, message: String },
}
}
