//! hinfgen: a model compiler from a constrained robot (URDF + constraint spec) to a
//! verified H∞ observer-based controller.
//!
//! The façade (re-exported here) is what a build script or a program needs:
//!
//! ```no_run
//! // The main job, as `hinfgen robots/quadruped.urdf` runs it.
//! let inputs = hinfgen::inputs::load("robots/quadruped.urdf".as_ref(), None)?;
//! let out = hinfgen::MainJob::new().run(&inputs, &hinfgen::job::Silent)?;
//! println!("γ = {}, gate: {}", out.design.gamma(), out.gate.describe());
//! let files = out.crate_files(&inputs)?; // the crate and its report, in memory
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! [`Config`] is the build-script API over the same job. [`Inputs`], [`Design`] (a
//! verified design), [`StoredDesign`] (the design artifact, `design.json`'s content) and
//! the errors ([`JobError`], [`ConfigError`], …) are the types those return.
//!
//! Below the façade, each stage is a module importing only the stages before it
//! (ARCHITECTURE.md): `urdf` / `spec` → `model` → `dynamics` → `symbolic` → `analysis` →
//! `linearize` → `synthesis` → `design` → `artifact` → `simulate` / `codegen` / `report` →
//! `job` → [`Config`] and the CLI. They are public for programs that use one stage (the
//! dynamics of a URDF, a linearization, an H∞ norm); what a stage uses only inside the
//! crate is `pub(crate)`.

pub mod analysis;
pub mod artifact;
pub mod codegen;
pub mod config;
pub mod design;
pub mod dynamics;
mod error_enum;
pub mod inputs;
pub mod job;
pub mod lever;
pub mod linalg;
pub mod linearize;
pub mod model;
pub mod names;
pub mod output;
pub mod present;
pub mod report;
pub mod simulate;
pub mod spec;
pub mod starter;
pub mod symbolic;
pub mod synthesis;
pub mod urdf;

// Clarabel's PSD cone calls 8 BLAS/LAPACK symbols; this crate defines them in pure Rust.
use hinfgen_lapack as _;

pub use artifact::{ArtifactError, StoredDesign};
pub use config::{Config, ConfigError, Generated};
pub use design::{Design, DesignError};
pub use inputs::{InputError, Inputs};
pub use job::{JobError, JobOutput, MainJob};
