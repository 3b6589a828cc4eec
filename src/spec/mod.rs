//! Stage `spec`: the constraint spec (TOML) and its checks against the model.
//!
//! [`Spec::from_toml`] reads the file (syntax, keys, types, values — everything that does
//! not need the robot); [`Spec::check`] resolves every link, joint and coordinate name
//! against a [`Model`] and returns a [`CheckedSpec`] with model indices. Both collect all
//! problems before failing and return them as [`SpecErrors`], each a miette diagnostic
//! pointing at the TOML. The format is documented in `docs/spec.md`.
//!
//! Nothing here builds matrices: the linearization stage turns the checked spec into G,
//! S, C, D₁, D₂, C₁, C₂, D₃.

mod error;
mod expr;
mod names;
mod parse;
mod raw;
pub mod suggest;
mod types;

pub use error::{ErrorKind, Source, SpecError, SpecErrors, SpecSource};
pub use expr::{eval as eval_expression, ExprError, MAX_DEPTH as MAX_EXPRESSION_DEPTH};
pub use names::{
    CheckedSpec, ResolvedConstraint, ResolvedDisturbance, ResolvedMeasurement, ResolvedSensor,
    StateTerm,
};
pub use parse::TOP_LEVEL_KEYS;
pub use types::*;

use crate::model::Model;

impl Spec {
    /// Parses a spec file. `file_name` is only used in messages (`file:line:column`).
    /// Never panics; every problem found is in the returned [`SpecErrors`].
    pub fn from_toml(file_name: &str, text: &str) -> Result<Spec, SpecErrors> {
        parse::parse(file_name, text)
    }

    /// Resolves every name against `model` (links, joints, coordinates) and checks the
    /// sizes that depend on it. All problems are reported at once.
    pub fn check(&self, model: &Model) -> Result<CheckedSpec, SpecErrors> {
        names::check(self, model)
    }
}
