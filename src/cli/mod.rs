//! The command line's parts: [`args`] (what clap parses), [`commands`] (one function per
//! command), [`print`] (what each shows), [`progress`] (long steps on stderr).

pub(crate) mod args;
pub(crate) mod commands;
pub(crate) mod print;
pub(crate) mod progress;

use miette::{Diagnostic, Report};

/// A failure the binary reports: a diagnostic from a stage or a plain message.
pub(crate) enum Failure {
    Diagnostic(Report),
    Message(String),
}

impl<E: Diagnostic + Send + Sync + 'static> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure::Diagnostic(Report::new(e))
    }
}

/// The CLI's names for the levers library messages point to: its flags.
pub(crate) fn flag(lever: hinfgen::lever::Lever) -> &'static str {
    use hinfgen::lever::Lever;
    match lever {
        Lever::AllowFalling => "--allow-falling",
        Lever::AllowSampledExcess => "--allow-sampled-excess",
        Lever::Project => "--project",
        Lever::Out => "--out",
        Lever::Spec => "--spec",
        Lever::FloatingBase => "--base floating",
        Lever::Design => "--design",
        Lever::NoSimulate => "--no-simulate",
        Lever::Substeps => "--substeps",
        Lever::Noise => "--noise",
        Lever::ModelLinks => "--model-links",
        Lever::OverwriteEdits => "--overwrite-edits",
        _ => lever.library_name(),
    }
}
