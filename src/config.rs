//! The build-script API, modelled on prost-build:
//!
//! ```no_run
//! // build.rs: the whole pipeline (solves the SDP; seconds).
//! hinfgen::Config::new()
//!     .spec("robots/quadruped.toml")
//!     .compile("robots/quadruped.urdf")?;
//! // or, solver-free: regenerate from a stored design.
//! hinfgen::Config::from_design("generated/quadruped/design.json").generate()?;
//! # Ok::<(), hinfgen::config::ConfigError>(())
//! ```
//!
//! Either writes `<crate_name>.rs` into `OUT_DIR` (or [`Config::out_dir`]), only if its bytes
//! changed, to be used as
//! `mod controller { include!(concat!(env!("OUT_DIR"), "/quadruped_controller.rs")); }`.
//! Inside a build script (`OUT_DIR` set) every input is announced with
//! `cargo:rerun-if-changed=` and every warning and error is printed as `cargo:warning=`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::codegen::{self, CodegenError, SimulationFigures, StoredDesign};
use crate::design::{self, Design, DesignError, DesignOptions};
use crate::inputs::{self, InputError, Inputs};

/// Why a build-script run failed.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum ConfigError {
    #[error(transparent)]
    #[diagnostic(transparent)]
    Inputs(#[from] InputError),
    #[error(transparent)]
    #[diagnostic(transparent)]
    Design(#[from] DesignError),
    #[error(transparent)]
    #[diagnostic(transparent)]
    Codegen(#[from] CodegenError),
    #[error(transparent)]
    #[diagnostic(transparent)]
    Report(#[from] crate::report::ReportError),
    #[error(transparent)]
    #[diagnostic(transparent)]
    Simulate(#[from] crate::simulate::SimError),
    #[error(
        "no output folder: OUT_DIR is not set (not in a build script) and no out_dir was given"
    )]
    #[diagnostic(
        code(hinfgen::config::out_dir),
        help("call .out_dir(…) or run from a build script")
    )]
    NoOutDir,
    #[error("this Config was made with Config::new(); generate() needs Config::from_design(path)")]
    #[diagnostic(
        code(hinfgen::config::no_design),
        help("use .compile(urdf) to run the whole pipeline")
    )]
    NoDesign,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The module file written (or left as it was).
    pub path: PathBuf,
    /// Whether its bytes changed.
    pub changed: bool,
    /// The design it was generated from.
    pub design: StoredDesign,
    /// Non-fatal findings (also printed as `cargo:warning=` in a build script).
    pub warnings: Vec<String>,
}

/// Options of a build-script run; see the module.
#[derive(Debug, Clone, Default)]
pub struct Config {
    spec: Option<PathBuf>,
    out_dir: Option<PathBuf>,
    design: Option<PathBuf>,
    cargo_metadata: Option<bool>,
    /// `Some(false)`: skip the nonlinear experiments (default: run them).
    simulate: Option<bool>,
}

/// Runs linearize → synthesize → verify → sampled re-verification for loaded inputs, and
/// stores the result (`design.json`'s content); `progress(done, total)` reports SDP
/// solves. The one entry point of [`Config::compile`] and the CLI's main job.
///
/// # Errors
/// A failed design, or a sample rate too slow for it (naming the rate needed).
pub fn design_and_store<P: Fn(usize, usize) + Sync>(
    inputs: &Inputs,
    opts: &DesignOptions,
    progress: P,
) -> Result<(Design, StoredDesign), ConfigError> {
    let d = design::design(&inputs.urdf.model, &inputs.spec, opts, progress)?;
    let stored = codegen::store(inputs, &d)?;
    Ok((d, stored))
}

/// The nonlinear closed loop of a finished design: `hinfgen simulate`'s default
/// experiment set, whose figures go into `stored.simulation` (and so into `design.json`
/// and the crate's README), and the push trajectories of the report's plot.
/// `progress(done, total)` reports the experiments' tasks.
///
/// # Errors
/// A plant that cannot be built, or a design that does not fit the inputs.
pub fn simulate_into(
    inputs: &Inputs,
    stored: &mut StoredDesign,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Simulated, ConfigError> {
    use crate::simulate::{self as sim, Experiment, ExperimentOptions};
    sim::check_design(inputs, stored)?;
    let plant = sim::simulation_plant(&inputs.urdf.model, &inputs.spec, stored)?;
    let opts = ExperimentOptions::default();
    let report = sim::run_experiments(&plant, stored, Experiment::All, &opts, progress)?;
    let amplitudes = report
        .figures
        .push
        .as_ref()
        .map(sim::trace_amplitudes)
        .unwrap_or_default();
    let traces = sim::push_traces(&plant, stored, &opts, &amplitudes)?;
    stored.simulation = Some(report.figures.clone());
    Ok(Simulated { report, traces })
}

/// The options [`baseline_into`] leaves out that `spec` uses, by spec key.
pub fn robustness_options(spec: &crate::spec::CheckedSpec) -> Vec<String> {
    let mut out = Vec::new();
    if !spec.loads.is_empty() {
        out.push("loads".to_string());
    }
    if spec.spec.synthesis.min_decay_rate > 0.0 {
        out.push("min_decay_rate".to_string());
    }
    out
}

/// "Before" of the report's before/after table: the same inputs designed without constant
/// loads and without `min_decay_rate`, then pushed and given a mass error (the two
/// experiments these options are for), into `stored.baseline`. Nothing when the spec uses
/// neither. A spec that cannot be designed without them is recorded with the reason, not
/// an error: the design that was asked for exists.
///
/// # Errors
/// A plant that cannot be built for the design without the options.
pub fn baseline_into(
    inputs: &Inputs,
    opts: &DesignOptions,
    stored: &mut StoredDesign,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<(), ConfigError> {
    use crate::simulate::{self as sim, Experiment, ExperimentOptions};
    let without = robustness_options(&inputs.spec);
    if without.is_empty() {
        stored.baseline = None;
        return Ok(());
    }
    let mut plain = inputs.clone();
    plain.spec.loads.clear();
    plain.spec.spec.synthesis.min_decay_rate = 0.0;
    let mut plain_opts = opts.clone();
    plain_opts.solve.decay_rate = 0.0;
    let mut baseline = crate::codegen::Baseline {
        without,
        gamma: None,
        spectral_abscissa: None,
        error: None,
        push: None,
        model_error: None,
    };
    match design_and_store(&plain, &plain_opts, |_, _| {}) {
        Err(e) => baseline.error = Some(e.to_string()),
        Ok((d, plain_stored)) => {
            baseline.gamma = Some(d.gamma());
            baseline.spectral_abscissa = Some(plain_stored.figures.spectral_abscissa);
            let xo = ExperimentOptions::default();
            let plant = sim::simulation_plant(&plain.urdf.model, &plain.spec, &plain_stored)?;
            let run = |which| sim::run_experiments(&plant, &plain_stored, which, &xo, progress);
            baseline.push = run(Experiment::Push)?.figures.push;
            baseline.model_error = run(Experiment::Model)?.figures.model_error;
        }
    }
    stored.baseline = Some(baseline);
    Ok(())
}

/// What [`simulate_into`] ran: the report (with its timings) and the push trajectories.
#[derive(Debug, Clone)]
pub struct Simulated {
    pub report: crate::simulate::SimulationReport,
    pub traces: Vec<crate::simulate::PushTrace>,
}

/// The report's view of a simulation: plain data (the report stage knows no simulator).
fn report_data(
    inputs: &Inputs,
    stored: &StoredDesign,
    figures: &SimulationFigures,
    sim: &Simulated,
) -> crate::report::SimulationData {
    let model = &inputs.urdf.model;
    // The region of attraction names position offsets (`root_joint.z`, not `.vz`).
    let names = model.tangent_names();
    let disturbance_units = stored
        .disturbance_names
        .iter()
        .zip(&inputs.spec.spec.disturbances)
        .map(|(n, d)| {
            let unit = match d.kind {
                crate::spec::DisturbanceKind::Force { .. } => "N",
                crate::spec::DisturbanceKind::Joint { .. } => "N·m or N",
            };
            (n.clone(), unit.to_string())
        })
        .collect();
    crate::report::SimulationData {
        figures: figures.clone(),
        coordinate_units: (0..model.nv)
            .map(|v| (names[v].clone(), coordinate_unit(model, v).to_string()))
            .collect(),
        disturbance_units,
        traces: sim.traces.clone(),
        baseline: stored.baseline.clone(),
    }
}

/// "m" for a translation coordinate (prismatic, a planar or floating joint's first
/// ones), else "rad".
fn coordinate_unit(model: &crate::model::Model, v: usize) -> &'static str {
    use crate::model::JointKind;
    for j in &model.joints {
        if v >= j.idx_v && v < j.idx_v + j.kind.nv() {
            let k = v - j.idx_v;
            return match j.kind {
                JointKind::Prismatic { .. } => "m",
                JointKind::Planar { .. } if k < 2 => "m",
                JointKind::Floating if k < 3 => "m",
                _ => "rad",
            };
        }
    }
    "rad"
}

/// The main job's output folder: the controller crate and, beside it, `REPORT.md` with
/// its plots, rendered without timings so that the same inputs give the same bytes.
/// `simulated`: the nonlinear experiments [`simulate_into`] ran on `stored` (`None`:
/// skipped, and the report says so).
///
/// # Errors
/// A template or report that cannot be rendered.
pub fn crate_with_report(
    inputs: &Inputs,
    design: &Design,
    stored: &StoredDesign,
    simulated: Option<&Simulated>,
) -> Result<BTreeMap<String, String>, ConfigError> {
    let mut files = codegen::crate_files(stored)?;
    let sampled = &stored.figures.sampled;
    let data = match (simulated, &stored.simulation) {
        (Some(sim), Some(figures)) => Some(report_data(inputs, stored, figures, sim)),
        _ => None,
    };
    let report = crate::report::render(
        design,
        inputs,
        &crate::report::ReportOptions {
            discrete_poles: Some(&sampled.poles),
            sample_period: Some(sampled.dt),
            timings: false,
            simulation: data.as_ref(),
        },
    )?;
    files.extend(report.files);
    Ok(files)
}

impl Config {
    /// Defaults: spec beside the URDF, output to `OUT_DIR`.
    pub fn new() -> Config {
        Config::default()
    }

    /// Regenerates from a stored `design.json` (as written beside every generated crate)
    /// without solving anything; see [`Config::generate`].
    pub fn from_design(path: impl AsRef<Path>) -> Config {
        Config {
            design: Some(path.as_ref().to_path_buf()),
            ..Config::default()
        }
    }

    /// The constraint spec (default: the URDF path with `.toml`).
    pub fn spec(&mut self, path: impl AsRef<Path>) -> &mut Config {
        self.spec = Some(path.as_ref().to_path_buf());
        self
    }

    /// Where the module is written (default: `OUT_DIR`).
    pub fn out_dir(&mut self, path: impl AsRef<Path>) -> &mut Config {
        self.out_dir = Some(path.as_ref().to_path_buf());
        self
    }

    /// Whether to print `cargo:` lines (default: when `OUT_DIR` is set, i.e. in a build script).
    pub fn cargo_metadata(&mut self, on: bool) -> &mut Config {
        self.cargo_metadata = Some(on);
        self
    }

    /// Whether [`Config::compile`] runs the nonlinear experiments of `hinfgen simulate` on
    /// the design (default: yes; seconds to tens of seconds). Their figures are in
    /// [`Generated::design`]`.simulation`; a run whose small-push response departs from
    /// the linear model by more than 2 % is a warning.
    pub fn simulate(&mut self, on: bool) -> &mut Config {
        self.simulate = Some(on);
        self
    }

    fn cargo(&self) -> bool {
        self.cargo_metadata
            .unwrap_or_else(|| std::env::var_os("OUT_DIR").is_some())
    }

    fn out(&self) -> Result<PathBuf, ConfigError> {
        match &self.out_dir {
            Some(p) => Ok(p.clone()),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or(ConfigError::NoOutDir),
        }
    }

    fn rerun(&self, path: &Path) {
        if self.cargo() {
            println!("cargo:rerun-if-changed={}", path.display());
        }
    }

    fn finish<T>(&self, r: Result<T, ConfigError>) -> Result<T, ConfigError> {
        if let (Err(e), true) = (&r, self.cargo()) {
            for line in e.to_string().lines() {
                println!("cargo:warning=hinfgen: {line}");
            }
        }
        r
    }

    fn emit(
        &self,
        stored: StoredDesign,
        mut warnings: Vec<String>,
    ) -> Result<Generated, ConfigError> {
        warnings.extend(stored.figures.sampled.warnings.iter().cloned());
        let text = codegen::module(&stored)?;
        let path = self.out()?.join(format!("{}.rs", stored.crate_name));
        let changed = codegen::write_if_changed(&path, &text)?;
        if self.cargo() {
            for w in &warnings {
                println!("cargo:warning=hinfgen: {w}");
            }
        }
        Ok(Generated {
            path,
            changed,
            design: stored,
            warnings,
        })
    }

    /// The whole pipeline for `urdf` (with [`Config::from_design`]: only checks that the
    /// stored design was made from these inputs, warning when not, and regenerates from it).
    ///
    /// # Errors
    /// Invalid inputs, no design, a sample rate too slow, or an I/O failure; inside a build
    /// script each is also printed as `cargo:warning=`.
    pub fn compile(&self, urdf: impl AsRef<Path>) -> Result<Generated, ConfigError> {
        let urdf = urdf.as_ref();
        let r = (|| {
            let spec_path = inputs::default_spec_path(urdf, self.spec.as_deref());
            self.rerun(urdf);
            self.rerun(&spec_path);
            if self.design.is_some() {
                let mut g = self.generate_inner()?;
                let hash = codegen::input_hash(
                    &std::fs::read(urdf).map_err(|e| io(urdf, e))?,
                    &std::fs::read(&spec_path).map_err(|e| io(&spec_path, e))?,
                );
                if hash != g.design.input_hash {
                    let w = format!(
                        "the stored design was made from other inputs than {} + {}; regenerate it with `hinfgen {}`",
                        urdf.display(),
                        spec_path.display(),
                        urdf.display()
                    );
                    if self.cargo() {
                        println!("cargo:warning=hinfgen: {w}");
                    }
                    g.warnings.push(w);
                }
                return Ok(g);
            }
            let inputs = inputs::load(urdf, Some(&spec_path))?;
            let mut warnings: Vec<String> =
                inputs.urdf.warnings.iter().map(|w| w.to_string()).collect();
            warnings.extend(inputs.spec.notes.iter().cloned());
            let opts = DesignOptions::from_spec(&inputs.spec);
            let (d, mut stored) = design_and_store(&inputs, &opts, |_, _| {})?;
            warnings.extend(d.linearization.warnings.iter().cloned());
            if self.simulate.unwrap_or(true) {
                simulate_into(&inputs, &mut stored, &|_, _| {})?;
                baseline_into(&inputs, &opts, &mut stored, &|_, _| {})?;
                if let Some(a) = stored
                    .simulation
                    .as_ref()
                    .and_then(|s| s.linear_agreement.as_ref())
                {
                    if !a.within_2_percent {
                        warnings.push(format!(
                            "the nonlinear robot's response to a small push departs from the linear model's by {:.2} % (peak), {:.2} % (L2): `hinfgen simulate` shows the runs",
                            100.0 * a.peak_difference,
                            100.0 * a.l2_difference
                        ));
                    }
                }
            }
            self.emit(stored, warnings)
        })();
        self.finish(r)
    }

    /// Regenerates from the stored design of [`Config::from_design`], solver-free.
    ///
    /// # Errors
    /// [`ConfigError::NoDesign`] for a `Config::new()`; an unreadable or invalid design file.
    pub fn generate(&self) -> Result<Generated, ConfigError> {
        let r = self.generate_inner();
        self.finish(r)
    }

    fn generate_inner(&self) -> Result<Generated, ConfigError> {
        let path = self.design.as_ref().ok_or(ConfigError::NoDesign)?;
        self.rerun(path);
        let stored = load_design(path)?;
        self.emit(stored, Vec::new())
    }
}

fn io(path: &Path, e: std::io::Error) -> ConfigError {
    ConfigError::Codegen(CodegenError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Reads and checks a `design.json`.
///
/// # Errors
/// I/O and format errors naming the file.
pub fn load_design(path: &Path) -> Result<StoredDesign, ConfigError> {
    Ok(StoredDesign::read(path)?)
}
