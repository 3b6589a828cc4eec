//! Levers: the settings a message can point the user to ("… lets it through"), as data.
//!
//! A library message never spells a command-line flag: the same error reaches a build
//! script, where the lever is a [`crate::Config`] method, and the CLI, where it is a flag.
//! Messages hold a [`Lever`]; its `Display` is the library's name for it unless the
//! program installed its own names with [`set_names`] (the CLI does, once, at start, as a
//! miette hook is installed).

use std::fmt;
use std::sync::OnceLock;

/// A setting a message points to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Lever {
    /// Accept a controller that lets the nonlinear robot fall.
    AllowFalling,
    /// Accept a sampled loop above the certified γ.
    AllowSampledExcess,
    /// Move q₀ onto the constraint manifold first.
    Project,
    /// The output folder.
    Out,
    /// The spec file.
    Spec,
    /// A free-flyer root joint for the URDF's root link.
    FloatingBase,
    /// The stored design a command reads.
    Design,
    /// Skip the nonlinear experiments.
    NoSimulate,
    /// RK4 steps per controller sample of the simulator.
    Substeps,
    /// The sensor-noise σ of the noise experiment.
    Noise,
    /// The links the model-error experiment scales.
    ModelLinks,
    /// Replace files of an output folder that the user edited since hinfgen wrote them.
    OverwriteEdits,
}

impl Lever {
    /// The library's name: the method of [`crate::Config`] / [`crate::MainJob`], or the
    /// setting, that pulls this lever.
    pub fn library_name(self) -> &'static str {
        match self {
            Lever::AllowFalling => "allow_falling(true)",
            Lever::AllowSampledExcess => "allow_sampled_excess(true)",
            Lever::Project => "project(true)",
            Lever::Out => "the output folder",
            Lever::Spec => "spec(path)",
            Lever::FloatingBase => "a floating base",
            Lever::Design => "the design file",
            Lever::NoSimulate => "simulate(false)",
            Lever::Substeps => "the RK4 substeps",
            Lever::Noise => "the noise σ",
            Lever::ModelLinks => "the list of links scaled",
            Lever::OverwriteEdits => "Edits::Overwrite (output::Edits)",
        }
    }
}

static NAMES: OnceLock<fn(Lever) -> &'static str> = OnceLock::new();

/// Installs the program's names for the levers (the CLI: its flags). Only the first call
/// takes effect; returns whether this one did.
pub fn set_names(names: fn(Lever) -> &'static str) -> bool {
    NAMES.set(names).is_ok()
}

impl fmt::Display for Lever {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = NAMES
            .get()
            .map_or_else(|| self.library_name(), |n| n(*self));
        f.write_str(name)
    }
}
