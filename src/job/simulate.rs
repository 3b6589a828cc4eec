//! The `hinfgen simulate` job: the design to run (a file given, the committed one made
//! from these inputs, or a fresh design) and the experiments asked for. It lives here, not
//! in `simulate`, because it may design: the simulator itself never calls the solver.

use std::path::{Path, PathBuf};

use super::{default_out_dir, JobError};
use crate::artifact::StoredDesign;
use crate::design::DesignOptions;
use crate::inputs::Inputs;
use crate::lever::Lever;
use crate::simulate::{
    check_design, gate, run_experiments, simulation_plant, Experiment, ExperimentOptions,
    GateOptions, RestPoint, SimError,
};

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
/// simulated silently in place of the one asked for. A file read is intact, its loop
/// re-verified ([`StoredDesign::load`]) and, when given, checked against these inputs
/// ([`StoredDesign::check_inputs`]); the warnings are theirs.
///
/// # Errors
/// An unreadable, invalid or edited design file, one whose loop does not re-verify, one
/// made for other names or dimensions than these inputs', or a failed design.
pub fn resolve_design(
    inputs: &Inputs,
    design: Option<&Path>,
) -> Result<(StoredDesign, DesignSource, Vec<String>), JobError> {
    if let Some(p) = design {
        let file = if p.is_dir() {
            p.join("design.json")
        } else {
            p.to_path_buf()
        };
        let (d, mut warnings) = StoredDesign::load(&file)?;
        warnings.extend(d.check_inputs(&file.display().to_string(), inputs)?);
        return Ok((d, DesignSource::File(file), warnings));
    }
    let committed = default_out_dir(inputs).join("design.json");
    if committed.is_file() {
        let (d, warnings) = StoredDesign::load(&committed)?;
        let here = crate::inputs::input_hash(
            inputs.urdf.text().as_bytes(),
            inputs.spec.spec.source.text().as_bytes(),
        );
        if d.input_hash == here {
            return Ok((d, DesignSource::Committed(committed), warnings));
        }
    }
    let opts = DesignOptions::from_spec(&inputs.spec);
    let d = crate::design::design(&inputs.urdf.model, &inputs.spec, &opts, |_, _| {})?;
    let stored = crate::codegen::store(inputs, &d)?;
    Ok((stored, DesignSource::Designed, Vec::new()))
}

/// What a simulation job is asked for (`hinfgen simulate`'s flags).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateOptions {
    pub experiment: Experiment,
    /// RK4 steps per controller sample (1 to 1000).
    pub substeps: usize,
    /// The links whose masses and inertias the model-error experiment scales (`None`:
    /// all links).
    pub model_links: Option<Vec<String>>,
    /// Sensor noise σ (sensor units, per sample; `None`: the default of
    /// [`ExperimentOptions`]).
    pub noise: Option<f64>,
    /// The region of attraction over every actuated and base coordinate (`--all`), not
    /// only those z weighs.
    pub roa_all: bool,
    /// The controller's scalar type (`None`: the design's `[codegen] scalar`).
    pub scalar: Option<crate::spec::Scalar>,
    pub json: bool,
}

impl Default for SimulateOptions {
    fn default() -> Self {
        SimulateOptions {
            experiment: Experiment::All,
            substeps: 1,
            model_links: None,
            noise: None,
            roa_all: false,
            scalar: None,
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
    opts: &SimulateOptions,
) -> Result<ExperimentOptions, SimError> {
    if opts.substeps == 0 || opts.substeps > 1000 {
        return Err(SimError::Options(format!(
            "{} {}: give 1 to 1000 RK4 steps per controller sample",
            Lever::Substeps,
            opts.substeps
        )));
    }
    let mut out = ExperimentOptions::default();
    out.sim.substeps = opts.substeps;
    if !opts.roa_all {
        out.roa_only = crate::simulate::experiments::weighed_coordinates(
            &inputs.spec.spec,
            &inputs.urdf.model,
        );
    }
    if let Some(sigma) = opts.noise {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(SimError::Options(format!(
                "{} {sigma}: give the sensor noise σ as a finite number ≥ 0 (sensor units)",
                Lever::Noise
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
        return Err(SimError::Options(format!(
            "{} names no link: give a comma-separated list (a,b,c), or none to scale all links",
            Lever::ModelLinks
        )));
    }
    Ok(out)
}

/// The `hinfgen simulate` command: loads the inputs and the design, runs the experiments
/// (with `all`, also the gate, in the text output) and returns what to print (JSON or
/// text) and the warnings about the design ([`resolve_design`]); `progress(done, total)`
/// is called as the experiments' tasks end.
///
/// # Errors
/// Unloadable inputs, no design, a design that does not fit the robot, or bad options.
pub fn simulate_command(
    inputs: &Inputs,
    design: Option<&Path>,
    opts: &SimulateOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(String, Vec<String>), JobError> {
    let exp = experiment_options(inputs, opts)?;
    let (mut stored, source, mut warnings) = resolve_design(inputs, design)?;
    check_design(inputs, &stored)?;
    if let Some(s) = opts.scalar {
        stored.scalar = s;
    }
    if stored.scalar == crate::spec::Scalar::F32 {
        match &stored.figures.rounded_f32 {
            Some(r) if !r.holds => warnings.push(format!(
                "the controller runs in f32, whose rounded loop does not hold: {}",
                r.finding
            )),
            None => warnings.push(
                "the controller runs in f32; this design.json predates the f32 re-verification \
                 (figures.f32): regenerate it"
                    .into(),
            ),
            Some(_) => {}
        }
    }
    let which = opts.experiment;
    let plant = simulation_plant(&inputs.urdf.model, &inputs.spec, &stored)?;
    let mut report = run_experiments(&plant, &stored, which, &exp, progress)?;
    report.design = match &source {
        DesignSource::File(p) | DesignSource::Committed(p) => p.display().to_string(),
        DesignSource::Designed => {
            "designed now (no generated/<robot>/design.json made from this URDF and spec)".into()
        }
    };
    if stored.scalar == crate::spec::Scalar::F32 {
        report.design.push_str(", the controller in f32");
    }
    if opts.json {
        let mut s = report.to_json();
        s.push('\n');
        return Ok((s, warnings));
    }
    let mut text = report.to_text();
    if which == Experiment::All {
        // design.json holds no drift or u_eq: evaluated once, on the job's plant.
        let rest = RestPoint::evaluate(&plant, &stored)?;
        let g = gate(&plant, &stored, &rest, &GateOptions::default())?;
        text.push_str(&format!("gate: {}\n", g.describe()));
    }
    Ok((text, warnings))
}
