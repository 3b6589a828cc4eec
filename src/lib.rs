//! hinfgen: a model compiler from a constrained robot (URDF + constraint spec) to a
//! verified H∞ observer-based controller.
//!
//! Stages, each a module importing only the stages before it (ARCHITECTURE.md):
//! `urdf` / `spec` → `model` → `dynamics` → `symbolic` → `analysis` → `linearize` →
//! `synthesis` → `design` → `codegen` / `report` → [`Config`] and the CLI.

pub mod analysis;
pub mod artifact;
pub mod codegen;
pub mod config;
pub mod design;
pub mod dynamics;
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
