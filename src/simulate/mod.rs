//! Stage `simulate`: does the controller hold the real robot? The generated controller's
//! law ([`crate::codegen::reference::ReferenceController`], bit for bit the crate's
//! `Controller::step`) in closed loop with the nonlinear constrained plant of the URDF.
//!
//! * [`plant`]: the constrained rigid-body dynamics (KKT solve, Baumgarte stabilization,
//!   disturbances through J_dᵀ, joint damping, effort limits), and mass-scaled models;
//! * [`integrator`]: fixed-step RK4 on the configuration manifold;
//! * [`controller`]: the controller in the loop and the sensors y = C_physical x + D₂ w + noise;
//! * [`run`]: one closed-loop run, sample by sample with a zero-order hold;
//! * [`experiments`]: region of attraction, push recovery, contact offsets, sensor noise,
//!   model error, agreement with the linear sampled model;
//! * [`gate`]: does the plant stay at x₀ (and if not, why);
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

pub use experiments::{run_experiments, Experiment, ExperimentOptions};
pub use gate::{gate, GateOptions, GateResult, GateVerdict};
pub use output::SimulationReport;
pub use plant::{scaled_model, Baumgarte, Plant};
pub use run::{simulate, DisturbanceTiming, Run, Scenario, SimOptions};

use std::path::{Path, PathBuf};

use crate::codegen::CodegenError;
use crate::codegen::StoredDesign;
use crate::design::{DesignError, DesignOptions};
use crate::inputs::{InputError, Inputs};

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
    /// The plant could not be built at q₀.
    #[error("cannot build the plant: {0}")]
    #[diagnostic(code(hinfgen::simulate::plant))]
    Plant(String),
    /// The dynamics failed at a state (inside a run this ends the run instead).
    #[error("the dynamics failed: {0}")]
    #[diagnostic(code(hinfgen::simulate::dynamics))]
    Dynamics(String),
    /// The design was not made for this robot and spec.
    #[error("the design does not fit this robot: {0}")]
    #[diagnostic(
        code(hinfgen::simulate::mismatch),
        help("pass the design made from this URDF and spec (generated/<robot>/design.json), or leave out --design")
    )]
    Mismatch(String),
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
/// else `generated/<URDF stem>/design.json` when it exists, else the design pipeline.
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
        return Ok((d, DesignSource::Committed(committed)));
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
    if design.nonlinear.nc != spec.constraint_rows() + model.mimics.len() {
        return mm(format!(
            "{} constraint rows, the spec and URDF give {}",
            design.nonlinear.nc,
            spec.constraint_rows() + model.mimics.len()
        ));
    }
    design.check().map_err(SimError::Mismatch)
}

/// The `hinfgen simulate` command: loads the inputs and the design, runs the experiments
/// (with `all`, also the gate, in the text output) and returns what to print (JSON or
/// text). A progress bar goes to stderr unless `json`.
///
/// # Errors
/// Unloadable inputs, no design, a design that does not fit the robot, or bad options.
pub fn command(
    urdf: &Path,
    spec: Option<&Path>,
    design: Option<&Path>,
    which: Experiment,
    substeps: usize,
    json: bool,
) -> Result<String, SimError> {
    if substeps == 0 || substeps > 1000 {
        return Err(SimError::Options(format!(
            "--substeps {substeps}: give 1 to 1000 RK4 steps per controller sample"
        )));
    }
    let inputs = crate::inputs::load(urdf, spec)?;
    let (stored, source) = resolve_design(&inputs, urdf, design)?;
    check_design(&inputs, &stored)?;
    let mut opts = ExperimentOptions {
        progress: !json,
        ..ExperimentOptions::default()
    };
    opts.sim.substeps = substeps;
    let model = &inputs.urdf.model;
    let mut report = run_experiments(model, &inputs.spec, &stored, which, &opts)?;
    report.design = match &source {
        DesignSource::File(p) | DesignSource::Committed(p) => p.display().to_string(),
        DesignSource::Designed => "designed now (no generated/<robot>/design.json)".into(),
    };
    if json {
        let mut s = report.to_json();
        s.push('\n');
        return Ok(s);
    }
    let mut text = report.to_text();
    if which == Experiment::All {
        let g = gate(model, &inputs.spec, &stored, &GateOptions::default())?;
        text.push_str(&format!("gate: {}\n", g.describe()));
    }
    Ok(text)
}
