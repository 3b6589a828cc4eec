//! The main job: the one path from loaded inputs to a verified design that is allowed to
//! become a crate. The CLI (`hinfgen URDF`) and the build-script API ([`crate::Config`])
//! both run [`MainJob::run`], so the same inputs meet the same checks on either path:
//!
//! design (linearize → synthesize → verify, continuous and sampled) → the design artifact
//! (`design.json`'s content) → the gate (the crate's controller on the nonlinear plant, at
//! rest and after a small push) → the nonlinear experiments → the baseline (the same spec
//! without its robustness options) → the files of the crate and its report.
//!
//! A failed check is an error ([`JobError`]) carrying its data, never a printed line: the
//! caller decides how to show it. Progress and stage boundaries reach the caller through
//! an [`Observer`].

mod simulate;
pub mod tune;

pub use simulate::{
    experiment_options, model_links, resolve_design, simulate_command, DesignSource,
    SimulateOptions,
};

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::artifact::{SimulationFigures, StoredDesign};
use crate::codegen::{self, CodegenError};
use crate::design::{self, Design, DesignError, DesignOptions};
use crate::dynamics::RobotPlant;
use crate::inputs::{InputError, Inputs};
use crate::lever::Lever;
use crate::simulate::{self as sim, GateOptions, GateResult, SimError};

/// The stages of a job, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The ε search's SDP solves (progress counts solves).
    Search,
    /// The gate: two nonlinear runs.
    Gate,
    /// The default experiment set (progress counts tasks).
    Experiments,
    /// The spec without its robustness options, designed and simulated (tasks).
    Baseline,
}

/// What a caller sees of a running job. Every method has an empty default.
pub trait Observer: Sync {
    /// `done` of `total` units of `stage` are finished (`total` may grow).
    fn progress(&self, _stage: Stage, _done: usize, _total: usize) {}
    /// `stage` has ended.
    fn finished(&self, _stage: Stage) {}
    /// The design is verified and its artifact assembled (before the gate).
    fn designed(&self, _design: &Design, _artifact: &StoredDesign) {}
    /// The gate's verdict, before the job acts on it.
    fn gated(&self, _gate: &GateResult) {}
    /// The experiments' report (before the baseline runs).
    fn simulated(&self, _simulated: &Simulated) {}
}

/// An observer that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Observer for Silent {}

/// Wall-clock time of each stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Linearize + synthesis + verification, continuous and sampled.
    pub design: Duration,
    pub gate: Duration,
    /// Experiments and baseline.
    pub experiments: Duration,
}

/// The nonlinear experiments' report and the push trajectories of the report's plot.
#[derive(Debug, Clone)]
pub struct Simulated {
    pub report: sim::SimulationReport,
    pub traces: Vec<sim::PushTrace>,
}

/// What a finished job holds: everything a caller writes or prints.
#[derive(Debug, Clone)]
pub struct JobOutput {
    /// The verified design, with its linearization, search and sampled loop.
    pub design: Design,
    /// The design artifact: `design.json`'s content, with the simulation figures and the
    /// baseline when the experiments ran.
    pub artifact: StoredDesign,
    /// The gate's verdict (it holds unless [`MainJob::allow_falling`] let it pass).
    pub gate: GateResult,
    /// The experiments, when [`MainJob::simulate`] is on.
    pub simulated: Option<Simulated>,
    /// The robustness options the baseline was designed without (empty: no baseline).
    pub baseline_without: Vec<String>,
    /// Whether the baseline was taken from the previous run's `design.json`
    /// ([`MainJob::previous_output`]) instead of being designed again.
    pub baseline_reused: bool,
    /// Non-fatal findings, in the order found.
    pub warnings: Vec<String>,
    pub timings: Timings,
    /// What `tune = "auto"` chose (None: the spec's values were used as written).
    pub tuning: Option<tune::Tuning>,
}

crate::error_enum::error_enum! {
/// Why a job stopped. A failure leaves every earlier output untouched: the job writes
/// nothing itself.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum JobError {
    transparent {
        Inputs(InputError),
        Design(DesignError),
        Artifact(crate::artifact::ArtifactError),
        Codegen(CodegenError),
        Simulate(SimError),
        Report(crate::report::ReportError),
        /// The crate's controller does not hold the nonlinear robot.
        Falls(Falls),
        /// `tune = "auto"` found no candidate that holds.
        Untuned(tune::NoTuning),
    }
    /// The robot's plant could not be built at q₀.
    #[error("cannot build the robot's plant at q₀")]
    #[diagnostic(code(hinfgen::job::plant))]
    Plant(#[from] crate::dynamics::DynamicsError),
}
}

/// The gate's refusal: the verdict, and what fixes it.
#[derive(Debug, Clone, thiserror::Error, miette::Diagnostic)]
#[error(
    "the controller does not hold the nonlinear robot, so no crate was written: {}",
    gate.describe()
)]
#[diagnostic(code(hinfgen::job::falls), help("{}", self.fix()))]
pub struct Falls {
    pub gate: Box<GateResult>,
    /// Whether the spec's u₀ is zero (`u0 = "zero"`): the missing holding torque is then
    /// the likely cause.
    pub u0_zero: bool,
    /// The command that shows the runs (`hinfgen simulate URDF [--spec SPEC]`).
    pub simulate_command: String,
}

impl Falls {
    /// The fix, the command that shows the runs, and the override.
    pub fn fix(&self) -> String {
        if let crate::simulate::GateVerdict::FootLeavesFloor { contact } = &self.gate.verdict {
            return format!(
                "{}; {} writes the crate anyway",
                contact.fix(),
                Lever::AllowFalling
            );
        }
        let fix = if self.u0_zero {
            "set [operating_point] u0 = \"equilibrium\" so the controller supplies the holding torque; "
                .to_string()
        } else {
            // the gate's own lever for its verdict (a slow recovery: the decay rate)
            self.gate.fix().map(|f| f + "; ").unwrap_or_default()
        };
        format!(
            "{fix}`{}` shows the runs; {} writes the crate anyway",
            self.simulate_command,
            Lever::AllowFalling
        )
    }
}

/// Builder methods that each turn one of [`MainJob`]'s options on or off: by value on
/// `MainJob` itself, or, with `via field`, by `&mut` on a builder holding its `MainJob` in
/// `field` ([`crate::Config`]), through `MainJob`'s own method of the same name.
macro_rules! switches {
    ($($(#[$m:meta])* $name:ident),* $(,)?) => {$(
        $(#[$m])*
        pub fn $name(mut self, on: bool) -> MainJob {
            self.$name = on;
            self
        }
    )*};
    (via $job:ident: $($(#[$m:meta])* $name:ident),* $(,)?) => {$(
        $(#[$m])*
        pub fn $name(&mut self, on: bool) -> &mut Self {
            self.$job = std::mem::take(&mut self.$job).$name(on);
            self
        }
    )*};
}
pub(crate) use switches;

/// The main job's options, built once (as Clarabel's settings are), then [`MainJob::run`].
#[derive(Debug, Clone, PartialEq)]
pub struct MainJob {
    project: bool,
    allow_sampled_excess: bool,
    allow_falling: bool,
    simulate: bool,
    previous: Option<PathBuf>,
}

impl Default for MainJob {
    fn default() -> Self {
        MainJob {
            project: false,
            allow_sampled_excess: false,
            allow_falling: false,
            simulate: true,
            previous: None,
        }
    }
}

impl MainJob {
    /// Defaults: q₀ as the spec gives it, every check enforced, experiments run.
    pub fn new() -> MainJob {
        MainJob::default()
    }

    switches! {
        /// Move q₀ onto the constraint manifold first (Gauss–Newton, joint limits kept).
        project,
        /// Accept a design whose sampled loop (at the crate's rate) exceeds the certified γ
        /// (the sampled norm is then stated as a warning).
        allow_sampled_excess,
        /// Accept a controller that lets the nonlinear robot leave x₀ at rest or after a small
        /// push (the verdict is then a warning).
        allow_falling,
        /// Run the nonlinear experiments and the baseline (default: yes).
        simulate,
    }

    /// The folder an earlier run wrote (the CLI's output folder, before it is replaced):
    /// what that run computed from the same inputs is taken from its `design.json` instead
    /// of being computed again. Today that is the baseline, whose [`key`] digests all it
    /// depends on, hinfgen's build included; anything else there is left as it is.
    ///
    /// [`key`]: crate::artifact::Baseline::key
    pub fn previous_output(mut self, dir: impl AsRef<Path>) -> MainJob {
        self.previous = Some(dir.as_ref().to_path_buf());
        self
    }

    /// The design options this job uses for `inputs`.
    pub(crate) fn design_options(&self, inputs: &Inputs) -> DesignOptions {
        let mut opts = DesignOptions::from_spec(&inputs.spec);
        opts.linearize.project = self.project;
        opts.allow_sampled_excess = self.allow_sampled_excess;
        opts
    }

    /// Runs the job on loaded inputs.
    ///
    /// # Errors
    /// A failed design, a design artifact that cannot be assembled, a plant that cannot be
    /// built, or a controller that lets the robot fall ([`JobError::Falls`], unless
    /// allowed).
    pub fn run(&self, inputs: &Inputs, observer: &dyn Observer) -> Result<JobOutput, JobError> {
        let mut warnings: Vec<String> = inputs
            .urdf
            .warnings
            .iter()
            .map(ToString::to_string)
            .collect();
        warnings.extend(inputs.spec.notes.iter().cloned());
        let t = Instant::now();
        let opts = self.design_options(inputs);
        let tuned_inputs;
        let (design, tuning, inputs, opts) =
            if inputs.spec.spec.synthesis.tune == crate::spec::Tune::Auto {
                let (design, tuning) = self.tune(inputs, &opts, observer)?;
                tuned_inputs = tune::resolved(inputs, &tuning.chosen);
                let o = tune::with_knobs(&opts, &tuning.chosen);
                (design, Some(tuning), &tuned_inputs, o)
            } else {
                let design = design::design(&inputs.urdf.model, &inputs.spec, &opts, |d, n| {
                    observer.progress(Stage::Search, d, n)
                })?;
                (design, None, inputs, opts)
            };
        observer.finished(Stage::Search);
        let lin = &design.linearization;
        // The job's one plant, at the design's operating point: the crate's model module
        // is emitted from it, and the gate and every experiment run clones of it.
        let plant = crate::dynamics::RobotPlant::new(&inputs.urdf.model, &inputs.spec, &lin.q0)?;
        let mut artifact =
            codegen::with_model(crate::artifact::assemble(inputs, &design)?, &plant, &lin.q0)?;
        artifact.tuning = tuning.clone();
        warnings.extend(design.linearization.warnings.iter().cloned());
        warnings.extend(artifact.figures.sampled.warnings.iter().cloned());
        let t_design = t.elapsed();
        observer.designed(&design, &artifact);

        let t = Instant::now();
        let gate = sim::gate(
            &plant,
            &artifact,
            &sim::RestPoint::of(lin),
            &GateOptions::default(),
        )?;
        observer.finished(Stage::Gate);
        observer.gated(&gate);
        if !gate.holds() {
            if !self.allow_falling {
                return Err(Falls {
                    gate: Box::new(gate),
                    u0_zero: inputs.spec.spec.operating_point.u0 == crate::spec::InputPoint::Zero,
                    simulate_command: simulate_command_line(inputs),
                }
                .into());
            }
            warnings.push(format!(
                "the controller does not hold the nonlinear robot (allowed): {}",
                gate.describe()
            ));
        }
        warnings.extend(gate.thin_margins.iter().cloned());
        let t_gate = t.elapsed();

        let t = Instant::now();
        let mut baseline_without = Vec::new();
        let mut baseline_reused = false;
        let simulated = if self.simulate {
            let s = simulate_into(inputs, &plant, &mut artifact, &|d, n| {
                observer.progress(Stage::Experiments, d, n)
            })?;
            observer.finished(Stage::Experiments);
            observer.simulated(&s);
            warnings.extend(floor_margin_warning(inputs, &s.report.figures));
            if let Some(a) = &s.report.figures.linear_agreement {
                if !a.within_2_percent {
                    warnings.push(format!(
                        "the nonlinear robot's response to a small push departs from the linear model's by {:.2} % (peak), {:.2} % (L2): `hinfgen simulate` shows the runs",
                        100.0 * a.peak_difference,
                        100.0 * a.l2_difference
                    ));
                }
            }
            baseline_without = robustness_options(&inputs.spec);
            baseline_reused = baseline_into(
                inputs,
                &opts,
                &mut artifact,
                self.previous.as_deref(),
                &|d, n| observer.progress(Stage::Baseline, d, n),
            )?;
            observer.finished(Stage::Baseline);
            Some(s)
        } else {
            None
        };
        Ok(JobOutput {
            design,
            artifact,
            gate,
            simulated,
            baseline_without,
            baseline_reused,
            warnings,
            timings: Timings {
                design: t_design,
                gate: t_gate,
                experiments: t.elapsed(),
            },
            tuning,
        })
    }

    /// `tune = "auto"`: every candidate designed, verified and gated (see [`tune`]).
    fn tune(
        &self,
        inputs: &Inputs,
        opts: &DesignOptions,
        observer: &dyn Observer,
    ) -> Result<(Design, tune::Tuning), JobError> {
        let model = &inputs.urdf.model;
        let done = std::sync::atomic::AtomicUsize::new(0);
        let attempt = |k: &tune::Knobs| -> Result<(tune::Attempt, Option<String>), JobError> {
            let mut o = tune::with_knobs(opts, k);
            // a candidate's failure is a verdict, not a message: no probe of what would do
            o.diagnose_failures = false;
            let base = done.load(std::sync::atomic::Ordering::Relaxed);
            let r = design::design(model, &inputs.spec, &o, |d, n| {
                observer.progress(Stage::Search, base + d, base + n)
            });
            let a = tune::classify(r)?;
            let tune::Attempt::Designed(d) = &a else {
                return Ok((a, None));
            };
            done.fetch_add(d.search.solves(), std::sync::atomic::Ordering::Relaxed);
            let resolved = tune::resolved(inputs, k);
            let plant =
                crate::dynamics::RobotPlant::new(model, &resolved.spec, &d.linearization.q0)?;
            let artifact = codegen::with_model(
                crate::artifact::assemble(&resolved, d)?,
                &plant,
                &d.linearization.q0,
            )?;
            let gate = sim::gate(
                &plant,
                &artifact,
                &sim::RestPoint::of(&d.linearization),
                &GateOptions::default(),
            )?;
            let falls = (!gate.holds()).then(|| gate.describe());
            Ok((a, falls))
        };
        tune::tune(inputs, opts, attempt)
    }
}

impl JobOutput {
    /// The main job's output folder: the controller crate and, beside it, `REPORT.md` with
    /// its plots, rendered without timings so that the same inputs give the same bytes.
    ///
    /// # Errors
    /// A template or report that cannot be rendered.
    pub fn crate_files(&self, inputs: &Inputs) -> Result<BTreeMap<String, String>, JobError> {
        let mut files = codegen::crate_files(&self.artifact)?;
        let data = match (&self.simulated, &self.artifact.simulation) {
            (Some(sim), Some(figures)) => Some(report_data(inputs, &self.artifact, figures, sim)),
            _ => None,
        };
        let report = crate::report::render(
            &self.design,
            inputs,
            &crate::report::ReportOptions {
                timings: false,
                simulation: data.as_ref(),
                tuning: self.tuning.as_ref(),
                ..Default::default()
            },
        )?;
        files.extend(report.files);
        Ok(files)
    }
}

/// A push limit on the floor below this fraction of the robot's weight is a thin margin:
/// the robot stands, but a touch knocks it over.
const THIN_PUSH_FRACTION: f64 = 0.05;

/// The warning when the ground contacts leave the loop almost no margin: the floor push
/// limit below [`THIN_PUSH_FRACTION`] of the robot's weight (bolt on its 15 × 6 mm pads:
/// 0.09 N, 0.7 %).
fn floor_margin_warning(inputs: &Inputs, f: &SimulationFigures) -> Option<String> {
    let p = f.push.as_ref().filter(|_| f.on_floor())?;
    let g = inputs.spec.spec.gravity;
    let weight = inputs.urdf.model.total_mass() * (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    // a NaN limit (no push run) is no finding
    if p.limit.is_nan() || p.limit >= THIN_PUSH_FRACTION * weight {
        return None;
    }
    let why = p
        .fails
        .and_then(|a| p.runs.iter().find(|r| r.amplitude == a))
        .and_then(|r| r.contact_violation.as_ref())
        .map(|v| format!(" ({})", v.describe()))
        .unwrap_or_default();
    Some(format!(
        "on the floor the controller holds pushes only up to {} ({:.2} % of the robot's weight, {} N; bolted: {}): the ground contacts leave it almost no margin{why}; a foot's real sole, or a stance with the feet wider apart, is what widens it",
        crate::present::num(p.limit),
        100.0 * p.limit / weight,
        crate::present::num(weight),
        crate::present::num(p.bolted_limit)
    ))
}

/// The folder a robot's crate goes to unless the caller names one: `generated/<robot>/`,
/// `<robot>` the artifact's robot name (the URDF's file stem). The one place this default
/// is decided (the main job, `hinfgen report` and `hinfgen simulate`'s committed design
/// all use it).
pub fn default_out_dir(inputs: &Inputs) -> PathBuf {
    Path::new("generated").join(crate::artifact::stored::robot_name(inputs))
}

/// `hinfgen simulate URDF [--spec SPEC]` for these inputs: the command a user runs to see
/// the nonlinear runs.
fn simulate_command_line(inputs: &Inputs) -> String {
    let urdf = inputs.urdf.name();
    let beside = crate::inputs::default_spec_path(Path::new(urdf), None);
    if beside == inputs.spec_path {
        format!("hinfgen simulate {urdf}")
    } else {
        format!(
            "hinfgen simulate {urdf} --spec {}",
            inputs.spec_path.display()
        )
    }
}

/// The nonlinear closed loop of a finished design: `hinfgen simulate`'s default
/// experiment set, whose figures go into `stored.simulation` (and so into `design.json`
/// and the crate's README), and the push trajectories of the report's plot.
///
/// # Errors
/// A plant that cannot be built, or a design that does not fit the inputs.
pub(crate) fn simulate_into(
    inputs: &Inputs,
    plant: &RobotPlant,
    stored: &mut StoredDesign,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Simulated, JobError> {
    use crate::simulate::{Experiment, ExperimentOptions};
    sim::check_design(inputs, stored)?;
    let opts = ExperimentOptions {
        roa_only: sim::experiments::weighed_coordinates(&inputs.spec.spec, &inputs.urdf.model),
        ..ExperimentOptions::default()
    };
    let report = sim::run_experiments(plant, stored, Experiment::All, &opts, progress)?;
    let amplitudes = report
        .figures
        .push
        .as_ref()
        .map(sim::trace_amplitudes)
        .unwrap_or_default();
    let traces = sim::push_traces(plant, stored, &opts, &amplitudes)?;
    stored.simulation = Some(report.figures.clone());
    Ok(Simulated { report, traces })
}

/// The options [`baseline_into`] leaves out that `spec` uses, by spec key.
pub(crate) fn robustness_options(spec: &crate::spec::CheckedSpec) -> Vec<String> {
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
pub(crate) fn baseline_into(
    inputs: &Inputs,
    opts: &DesignOptions,
    stored: &mut StoredDesign,
    previous: Option<&Path>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<bool, JobError> {
    use crate::simulate::{Experiment, ExperimentOptions};
    let without = robustness_options(&inputs.spec);
    if without.is_empty() {
        stored.baseline = None;
        return Ok(false);
    }
    let (plain, plain_opts) = without_options(inputs, opts);
    let xo = ExperimentOptions::default();
    let key = baseline_key(inputs, &plain_opts, &xo);
    if let Some(mut b) = previous.and_then(|dir| previous_baseline(dir, &key)) {
        // the same design without them, whichever of the options this spec uses
        b.without = without;
        stored.baseline = Some(b);
        return Ok(true);
    }
    let mut baseline = crate::artifact::Baseline {
        without,
        gamma: None,
        spectral_abscissa: None,
        error: None,
        push: None,
        model_error: None,
        key: Some(key),
    };
    match design::design(&plain.urdf.model, &plain.spec, &plain_opts, |_, _| {})
        .map_err(JobError::from)
        .and_then(|d| Ok((crate::artifact::assemble(&plain, &d)?, d)))
    {
        Err(e) => baseline.error = Some(e.to_string()),
        Ok((plain_stored, d)) => {
            baseline.gamma = Some(d.gamma());
            baseline.spectral_abscissa = Some(plain_stored.figures.spectral_abscissa);
            let plant = sim::simulation_plant(&plain.urdf.model, &plain.spec, &plain_stored)?;
            let both = [Experiment::Push, Experiment::Model];
            let f =
                sim::experiments::run_experiment_set(&plant, &plain_stored, &both, &xo, progress)?
                    .figures;
            baseline.push = f.push;
            baseline.model_error = f.model_error;
        }
    }
    stored.baseline = Some(baseline);
    Ok(false)
}

/// The baseline's inputs and design options: `inputs` and `opts` without loads and
/// without a decay-rate bound.
fn without_options(inputs: &Inputs, opts: &DesignOptions) -> (Inputs, DesignOptions) {
    let mut plain = inputs.clone();
    plain.spec.loads.clear();
    plain.spec.spec.synthesis.min_decay_rate = 0.0;
    let mut plain_opts = opts.clone();
    plain_opts.solve.decay_rate = 0.0;
    // the baseline records its failure's message, not a probe of what would have worked
    plain_opts.diagnose_failures = false;
    (plain, plain_opts)
}

/// [`crate::artifact::Baseline::key`] for `inputs` designed with `plain_opts` and measured
/// with `xo`: the build of hinfgen, the URDF's bytes, the spec parsed with `[loads]`,
/// `[[load]]` and `min_decay_rate` taken out (written back canonically, so an edit of a
/// comment, of the layout or of those options keeps the key), and the options' values.
pub(crate) fn baseline_key(
    inputs: &Inputs,
    plain_opts: &DesignOptions,
    xo: &crate::simulate::ExperimentOptions,
) -> String {
    use sha2::{Digest, Sha256};
    let text = inputs.spec.spec.source.text();
    let spec = match text.parse::<toml::Table>() {
        Ok(mut t) => {
            t.remove("loads");
            t.remove("load");
            if let Some(toml::Value::Table(s)) = t.get_mut("synthesis") {
                s.remove("min_decay_rate");
            }
            toml::to_string(&t).unwrap_or_else(|_| text.to_string())
        }
        Err(_) => text.to_string(),
    };
    let mut h = Sha256::new();
    let mut part = |bytes: &[u8]| {
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(bytes);
    };
    part(b"hinfgen-baseline-v1");
    part(env!("HINFGEN_BUILD_ID").as_bytes());
    part(inputs.urdf.text().as_bytes());
    part(spec.as_bytes());
    part(format!("{:?}", inputs.spec.spec.base).as_bytes());
    part(format!("{plain_opts:?}").as_bytes());
    part(format!("{xo:?}").as_bytes());
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// The baseline of `dir`'s `design.json` when it is intact and was computed from what
/// `key` digests; `None` otherwise (no file, another format, an edited file, other
/// inputs): the baseline is then designed again.
fn previous_baseline(dir: &Path, key: &str) -> Option<crate::artifact::Baseline> {
    let d = StoredDesign::read(&dir.join("design.json")).ok()?;
    d.baseline.filter(|b| b.key.as_deref() == Some(key))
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The three-link arm's inputs with its spec text passed through `edit`.
    fn three_link(edit: impl Fn(&str) -> String) -> Inputs {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
        let dir = tempfile::tempdir().expect("a temporary folder");
        let spec = std::fs::read_to_string(root.join("three_link.toml")).expect("the spec");
        let path = dir.path().join("three_link.toml");
        std::fs::write(&path, edit(&spec)).expect("the edited spec written");
        crate::inputs::load(&root.join("three_link.urdf"), Some(&path)).expect("inputs load")
    }

    fn key(inputs: &Inputs) -> String {
        let (_, opts) = without_options(inputs, &MainJob::new().design_options(inputs));
        baseline_key(
            inputs,
            &opts,
            &crate::simulate::ExperimentOptions::default(),
        )
    }

    /// The key digests what the baseline depends on and nothing else: the options it is
    /// designed without, comments and layout leave it; a weight, a gain bound or the URDF
    /// change it.
    #[test]
    fn the_baseline_key_changes_with_what_the_baseline_depends_on() {
        let base = key(&three_link(str::to_string));
        assert_eq!(base.len(), 64);
        let same = [
            three_link(|s| s.replace("min_decay_rate = 1.0", "min_decay_rate = 1.5")),
            three_link(|s| s.replace("unit = 10.0", "unit = 20.0")),
            three_link(|s| format!("# a comment\n\n{}", s.replace(" = ", "  =  "))),
        ];
        for (i, inputs) in same.iter().enumerate() {
            assert_eq!(key(inputs), base, "edit {i} should keep the key");
        }
        let other = [
            three_link(|s| s.replace("\"q.joint1\" = 100", "\"q.joint1\" = 50")),
            three_link(|s| s.replace("max_gain_l = 50.0", "max_gain_l = 40.0")),
        ];
        for (i, inputs) in other.iter().enumerate() {
            assert_ne!(key(inputs), base, "edit {i} should change the key");
        }
        // another URDF text (a comment: the model is the same, the bytes are not)
        let mut inputs = three_link(str::to_string);
        let text = format!("{}\n<!-- edited -->\n", inputs.urdf.text());
        inputs.urdf = crate::urdf::load_str("three_link.urdf", &text).expect("urdf parses");
        assert_ne!(key(&inputs), base);
    }
}
