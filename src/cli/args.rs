//! The command line's arguments. Option values that name a library enum (`--base`,
//! `--method`, …) are read by the enum's own serde names, so the spec, the JSON and the
//! flags spell them one way.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use nalgebra::Vector3;

use hinfgen::linearize::{Method, StaticModel};
use hinfgen::model::Base;

/// A value of an enum by its serde name: `"floating"` → `Base::Floating`. An unknown
/// word lists the accepted ones (serde's message).
fn named<T: serde::de::DeserializeOwned>(s: &str) -> Result<T, String> {
    serde_json::from_value(serde_json::Value::String(s.to_string())).map_err(|e| e.to_string())
}

#[derive(Parser)]
#[command(
    name = "hinfgen",
    version,
    about = "URDF + constraint spec → verified H∞ observer-based controller crate",
    args_conflicts_with_subcommands = true
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Option<Command>,
    #[command(flatten)]
    pub(crate) main: MainArgs,
}

#[derive(Args)]
pub(crate) struct MainArgs {
    /// The robot's URDF (its spec is the same path with .toml unless --spec is given).
    pub(crate) urdf: Option<PathBuf>,
    /// The constraint spec (TOML).
    #[arg(long)]
    pub(crate) spec: Option<PathBuf>,
    /// Where to write the generated crate (default generated/<robot>/).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Move q₀ onto the constraint manifold first (Gauss–Newton, joint limits kept).
    #[arg(long)]
    pub(crate) project: bool,
    /// Ship a design whose sampled loop (at the crate's rate) exceeds the certified γ.
    #[arg(long)]
    pub(crate) allow_sampled_excess: bool,
    /// Ship a controller that does not hold the nonlinear robot at rest or after a small
    /// push (the check `hinfgen simulate` makes before every crate is written).
    #[arg(long)]
    pub(crate) allow_falling: bool,
    /// Skip the nonlinear experiments after the gate (region of attraction, pushes,
    /// offsets, noise, model error): the crate, REPORT.md and design.json then say they
    /// were not run and how to run them (`hinfgen simulate`).
    #[arg(long)]
    pub(crate) no_simulate: bool,
    /// Replace files of the output folder that you edited since hinfgen wrote them
    /// (without it, such a file stops the run before the design, named).
    #[arg(long)]
    pub(crate) overwrite_edits: bool,
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Validate the URDF and spec and print a model summary.
    Check {
        urdf: PathBuf,
        #[arg(long)]
        spec: Option<PathBuf>,
        /// How the root link is attached: `fixed` (as the URDF is written) or `floating`
        /// (a free-flyer root joint `root_joint`). Default: the spec's `base`, else fixed.
        #[arg(long, value_parser = named::<Base>)]
        base: Option<Base>,
    },
    /// Write a commented starting spec for a URDF (stdout, or --out).
    Init {
        urdf: PathBuf,
        /// `fixed` (as the URDF is written) or `floating` (a free-flyer root joint).
        #[arg(long, value_parser = named::<Base>, default_value = "fixed")]
        base: Base,
        /// Write the spec here instead of stdout (an existing file is not overwritten).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Evaluate the rigid-body dynamics at a state (Pinocchio's quantities).
    Dynamics {
        urdf: PathBuf,
        /// JSON file {"q": {joint: value}, "v": {…}, "tau": {…}, "a": {…}}; missing entries are 0.
        #[arg(long)]
        at: PathBuf,
        /// Gravity in world axes, m/s² (default 0,0,-9.81).
        #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
        gravity: Option<Vector3<f64>>,
        /// How the root link is attached: `fixed` (default, as the URDF is written) or
        /// `floating` (a free-flyer root joint `root_joint`, as Pinocchio's).
        #[arg(long, value_parser = named::<Base>, default_value = "fixed")]
        base: Base,
        #[arg(long)]
        json: bool,
    },
    /// Linearize on the constraint manifold and run the structural checks.
    Linearize {
        urdf: PathBuf,
        #[arg(long)]
        spec: Option<PathBuf>,
        #[arg(long, value_parser = named::<Method>)]
        method: Option<Method>,
        /// Static-state model (default: the spec's, else position).
        #[arg(long, value_parser = named::<StaticModel>)]
        static_states: Option<StaticModel>,
        /// Move q₀ onto the constraint manifold first (Gauss–Newton, joint limits respected).
        #[arg(long)]
        project: bool,
        #[arg(long)]
        json: bool,
    },
    /// Synthesize the H∞ observer-based controller (Theorem 1) and verify it.
    Synthesize {
        urdf: PathBuf,
        #[arg(long)]
        spec: Option<PathBuf>,
        /// ε search: `auto` (log bracket + bisection, default) or `grid` (the paper's κ grid).
        #[arg(long, value_parser = named::<hinfgen::spec::Search>)]
        search: Option<hinfgen::spec::Search>,
        #[arg(long, value_parser = named::<StaticModel>)]
        static_states: Option<StaticModel>,
        #[arg(long)]
        json: bool,
    },
    /// Design the controller and write REPORT.md with SVG plots (response, γ(ε), poles, σ).
    Report {
        urdf: PathBuf,
        #[arg(long)]
        spec: Option<PathBuf>,
        /// Folder of the report (default generated/<robot>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Leave out the solver's wall-clock timings, so that re-running gives the same bytes.
        #[arg(long)]
        no_timings: bool,
        /// Replace report files that you edited since hinfgen wrote them.
        #[arg(long)]
        overwrite_edits: bool,
    },
    /// Run the controller in closed loop with the nonlinear constrained plant.
    Simulate {
        urdf: PathBuf,
        #[arg(long)]
        spec: Option<PathBuf>,
        /// A design.json or a folder holding one (default: generated/<robot>/design.json
        /// when present, else the design pipeline).
        #[arg(long)]
        design: Option<PathBuf>,
        #[arg(long, value_parser = named::<hinfgen::simulate::Experiment>, default_value = "all")]
        experiment: hinfgen::simulate::Experiment,
        /// RK4 steps per controller sample.
        #[arg(long, default_value_t = 1)]
        substeps: usize,
        /// The links whose masses and inertias the model-error experiment scales
        /// (comma-separated URDF link names; default: all links).
        #[arg(long, value_delimiter = ',', num_args = 1..)]
        model_links: Option<Vec<String>>,
        /// White sensor noise σ per sample (sensor units) of the noise experiment
        /// (default 0.001).
        #[arg(long, value_name = "SIGMA")]
        noise: Option<f64>,
        /// The region of attraction over every actuated and base coordinate (default: the
        /// coordinates the spec's [output] weights name, where a fall shows first); both
        /// also probe the two slowest modes of the state-feedback loop.
        #[arg(long)]
        all: bool,
        /// Run the controller in this scalar type (f64 or f32: the crate's step rounded as
        /// an f32 crate runs it) instead of the design's `[codegen] scalar`.
        #[arg(long, value_parser = named::<hinfgen::spec::Scalar>)]
        scalar: Option<hinfgen::spec::Scalar>,
        #[arg(long)]
        json: bool,
    },
}

pub(crate) fn parse_vec3(s: &str) -> Result<Vector3<f64>, String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("expected X,Y,Z (three numbers), got `{s}`"));
    }
    let mut v = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        v[i] = p
            .trim()
            .parse::<f64>()
            .map_err(|e| format!("`{p}` is not a number: {e}"))?;
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}
