//! Stage `simulate`: does the controller hold the real robot? The generated controller's
//! law ([`crate::codegen::reference::ReferenceController`], bit for bit the crate's
//! `Controller::step`) in closed loop with the nonlinear constrained plant of the URDF.
//!
//! * [`plant`]: the plant of a stored design, the robot's own
//!   [`RobotPlant`](crate::dynamics::RobotPlant) (KKT solve, Baumgarte stabilization,
//!   disturbances through J_dᵀ, joint damping, effort limits), and mass-scaled models;
//! * [`integrator`]: fixed-step RK4 on the configuration manifold;
//! * [`controller`]: the controller in the loop and the sensors y = C_physical x + D₂ w + noise;
//! * [`run`]: one closed-loop run, sample by sample with a zero-order hold;
//! * [`experiments`]: region of attraction, push recovery, contact offsets, sensor noise,
//!   model error, agreement with the linear sampled model;
//! * [`mod@gate`]: does the plant stay at x₀ (and if not, why);
//! * [`traces`]: push trajectories with the linear prediction, for the report's plot;
//! * [`output`]: the serializable report and its text table.
//!
//! Units: SI (m, kg, s, rad, N, N·m); q and v in the model's coordinates
//! ([`crate::model::Model::configuration_names`], [`crate::model::Model::coordinate_names`]);
//! deviations are ‖q ⊖ q₀‖∞ over all coordinates (rad for angles, m for translations).

pub mod controller;
pub mod experiments;
pub mod gate;
pub mod integrator;
pub mod output;
pub mod plant;
pub mod run;
pub mod traces;

pub use crate::dynamics::Baumgarte;
pub use experiments::{run_experiments, Experiment, ExperimentOptions};
pub use gate::{gate, GateOptions, GateResult, GateVerdict, RestPoint};
pub use output::SimulationReport;
pub use plant::{scaled_model, simulation_plant};
pub use run::{simulate, DisturbanceTiming, Run, RunFailure, Scenario, SimOptions};
pub use traces::{push_traces, trace_amplitudes, PushTrace};

use std::path::{Path, PathBuf};

use crate::codegen::CodegenError;
use crate::codegen::StoredDesign;
use crate::design::{DesignError, DesignOptions};
use crate::dynamics::DynamicsError;
use crate::inputs::{InputError, Inputs};
use crate::linearize::LinearizeError;

/// Why a simulation could not be set up. (A run that fails — the robot falls, the
/// dynamics become singular — is a result, not an error.)
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum SimError {
    /// The URDF or spec could not be loaded.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Inputs(#[from] InputError),
    /// No design: the design pipeline failed.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Design(#[from] DesignError),
    /// The design file is unreadable or not a design.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Stored(#[from] CodegenError),
    /// The design file is unreadable or not a design.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Artifact(#[from] crate::artifact::ArtifactError),
    /// The plant could not be built at q₀ (the dynamics' error, with its code and help,
    /// is the source).
    #[error("cannot build the plant")]
    #[diagnostic(code(hinfgen::simulate::plant))]
    Plant(
        #[source]
        #[diagnostic_source]
        DynamicsError,
    ),
    /// The dynamics failed at a state (inside a run this ends the run instead).
    #[error("the dynamics failed")]
    #[diagnostic(code(hinfgen::simulate::dynamics))]
    Dynamics(
        #[from]
        #[diagnostic_source]
        DynamicsError,
    ),
    /// The drift or the equilibrium input at the operating point could not be evaluated
    /// (the gate of a stored design, [`RestPoint::evaluate`]).
    #[error(transparent)]
    #[diagnostic(transparent)]
    Linearize(#[from] LinearizeError),
    /// The design was not made for this robot and spec.
    #[error("the design does not fit this robot: {0}")]
    #[diagnostic(
        code(hinfgen::simulate::mismatch),
        help("pass the design made from this URDF and spec (generated/<robot>/design.json), or leave out --design")
    )]
    Mismatch(String),
    /// A link named in `--model-links` that the URDF does not have.
    #[error("--model-links: `{name}` is not a link of {urdf}")]
    #[diagnostic(code(hinfgen::simulate::unknown_link))]
    UnknownLink {
        name: String,
        urdf: String,
        #[help]
        help: String,
    },
    /// An option out of range.
    #[error("invalid simulation option: {0}")]
    #[diagnostic(code(hinfgen::simulate::options))]
    Options(String),
}

/// Where the stored design of a run comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum DesignSource {
    /// A `design.json` given (or found in a folder given).
    File(PathBuf),
    /// The committed `generated/<robot>/design.json`.
    Committed(PathBuf),
    /// Designed now by the pipeline.
    Designed,
}

/// The design to simulate: `design` (a `design.json` or a folder holding one) when given,
/// else `generated/<URDF stem>/design.json` when it was made from these very inputs (its
/// input hash), else the design pipeline: a committed design of another spec would be
/// simulated silently in place of the one asked for.
///
/// # Errors
/// An unreadable or invalid design file, or a failed design.
pub fn resolve_design(
    inputs: &Inputs,
    urdf: &Path,
    design: Option<&Path>,
) -> Result<(StoredDesign, DesignSource), SimError> {
    if let Some(p) = design {
        let file = if p.is_dir() {
            p.join("design.json")
        } else {
            p.to_path_buf()
        };
        let d = StoredDesign::read(&file)?;
        return Ok((d, DesignSource::File(file)));
    }
    let stem = urdf
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let committed = Path::new("generated").join(&stem).join("design.json");
    if committed.is_file() {
        let d = StoredDesign::read(&committed)?;
        let here = crate::inputs::input_hash(
            inputs.urdf.text().as_bytes(),
            inputs.spec.spec.source.text().as_bytes(),
        );
        if d.input_hash == here {
            return Ok((d, DesignSource::Committed(committed)));
        }
    }
    let opts = DesignOptions::from_spec(&inputs.spec);
    let d = crate::design::design(&inputs.urdf.model, &inputs.spec, &opts, |_, _| {})?;
    let stored = crate::codegen::store(inputs, &d)?;
    Ok((stored, DesignSource::Designed))
}

/// Checks that `design` was made for `inputs` (dimensions and names of u, y, w, q₀).
///
/// # Errors
/// [`SimError::Mismatch`] naming the first difference.
pub fn check_design(inputs: &Inputs, design: &StoredDesign) -> Result<(), SimError> {
    let model = &inputs.urdf.model;
    let spec = &inputs.spec;
    let mm = |m: String| Err(SimError::Mismatch(m));
    if design.q0.len() != model.nq || design.v0.len() != model.nv {
        return mm(format!(
            "q0/v0 have {}/{} entries, the robot nq = {}, nv = {}",
            design.q0.len(),
            design.v0.len(),
            model.nq,
            model.nv
        ));
    }
    if design.input_names.len() != spec.actuated.len() {
        return mm(format!(
            "{} inputs, the spec actuates {}",
            design.input_names.len(),
            spec.actuated.len()
        ));
    }
    if design.sensor_names.len() != spec.sensors.len() {
        return mm(format!(
            "{} sensors, the spec has {}",
            design.sensor_names.len(),
            spec.sensors.len()
        ));
    }
    if design.disturbance_names.len() != spec.disturbances.len() {
        return mm(format!(
            "{} disturbances, the spec has {}",
            design.disturbance_names.len(),
            spec.disturbances.len()
        ));
    }
    if let Some(nl) = design.nonlinear.as_ref() {
        if nl.nc != spec.constraint_rows() + model.mimics.len() {
            return mm(format!(
                "{} constraint rows, the spec and URDF give {}",
                nl.nc,
                spec.constraint_rows() + model.mimics.len()
            ));
        }
    }
    design.check().map_err(SimError::Mismatch)
}

/// What `hinfgen simulate` was asked for (its flags).
#[derive(Debug, Clone, PartialEq)]
pub struct CommandOptions {
    pub experiment: Experiment,
    /// RK4 steps per controller sample (1 to 1000).
    pub substeps: usize,
    /// The links whose masses and inertias the model-error experiment scales (`None`:
    /// all links).
    pub model_links: Option<Vec<String>>,
    /// Sensor noise σ (sensor units, per sample; `None`: the default of
    /// [`ExperimentOptions`]).
    pub noise: Option<f64>,
    pub json: bool,
}

impl Default for CommandOptions {
    fn default() -> Self {
        CommandOptions {
            experiment: Experiment::All,
            substeps: 1,
            model_links: None,
            noise: None,
            json: false,
        }
    }
}

/// The experiment options of `opts` for `model`: the links checked against the URDF's
/// (an unknown name gets a "did you mean"), σ finite and ≥ 0, substeps in range.
///
/// # Errors
/// [`SimError::UnknownLink`] or [`SimError::Options`] naming the flag and the fix.
pub fn experiment_options(
    inputs: &Inputs,
    opts: &CommandOptions,
) -> Result<ExperimentOptions, SimError> {
    if opts.substeps == 0 || opts.substeps > 1000 {
        return Err(SimError::Options(format!(
            "--substeps {}: give 1 to 1000 RK4 steps per controller sample",
            opts.substeps
        )));
    }
    let mut out = ExperimentOptions::default();
    out.sim.substeps = opts.substeps;
    if let Some(sigma) = opts.noise {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(SimError::Options(format!(
                "--noise {sigma}: give the sensor noise σ as a finite number ≥ 0 (sensor units)"
            )));
        }
        out.noise_sigma = sigma;
    }
    if let Some(links) = &opts.model_links {
        out.model_links = model_links(inputs, links)?;
    }
    Ok(out)
}

/// The links of `--model-links`, checked against the URDF's links (duplicates dropped,
/// the order kept).
///
/// # Errors
/// [`SimError::UnknownLink`] for a name that is no link of the URDF, or an empty list.
pub fn model_links(inputs: &Inputs, links: &[String]) -> Result<Vec<String>, SimError> {
    let model = &inputs.urdf.model;
    // Every URDF link is a frame of the model (links welded by fixed joints included).
    let names: Vec<&str> = model.frames.iter().map(|f| f.name.as_str()).collect();
    let mut out: Vec<String> = Vec::new();
    for l in links {
        let l = l.trim();
        if l.is_empty() {
            continue;
        }
        if model.frame_index(l).is_none() {
            return Err(SimError::UnknownLink {
                name: l.to_string(),
                urdf: inputs.urdf.name().to_string(),
                help: crate::spec::suggest::help(l, names.iter().copied(), "its links")
                    .unwrap_or_else(|| "the URDF has no links".into()),
            });
        }
        if !out.iter().any(|o| o == l) {
            out.push(l.to_string());
        }
    }
    if out.is_empty() {
        return Err(SimError::Options(
            "--model-links names no link: give a comma-separated list (a,b,c), or leave the flag out to scale all links".into(),
        ));
    }
    Ok(out)
}

/// The `hinfgen simulate` command: loads the inputs and the design, runs the experiments
/// (with `all`, also the gate, in the text output) and returns what to print (JSON or
/// text); `progress(done, total)` is called as the experiments' tasks end.
///
/// # Errors
/// Unloadable inputs, no design, a design that does not fit the robot, or bad options.
pub fn command(
    urdf: &Path,
    spec: Option<&Path>,
    design: Option<&Path>,
    opts: &CommandOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<String, SimError> {
    let inputs = crate::inputs::load(urdf, spec)?;
    let exp = experiment_options(&inputs, opts)?;
    let (stored, source) = resolve_design(&inputs, urdf, design)?;
    check_design(&inputs, &stored)?;
    let which = opts.experiment;
    let plant = simulation_plant(&inputs.urdf.model, &inputs.spec, &stored)?;
    let mut report = run_experiments(&plant, &stored, which, &exp, progress)?;
    report.design = match &source {
        DesignSource::File(p) | DesignSource::Committed(p) => p.display().to_string(),
        DesignSource::Designed => {
            "designed now (no generated/<robot>/design.json made from this URDF and spec)".into()
        }
    };
    if opts.json {
        let mut s = report.to_json();
        s.push('\n');
        return Ok(s);
    }
    let mut text = report.to_text();
    if which == Experiment::All {
        // design.json holds no drift or u_eq: evaluated once, on the job's plant.
        let rest = RestPoint::evaluate(&plant, &stored)?;
        let g = gate(&plant, &stored, &rest, &GateOptions::default())?;
        text.push_str(&format!("gate: {}\n", g.describe()));
    }
    Ok(text)
}
