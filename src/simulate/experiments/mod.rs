//! The experiments of `hinfgen simulate`, each returning serializable data.
//!
//! Every run starts with a fresh controller (x̂ = 0) and is judged on ‖q ⊖ q₀‖∞ (rad or
//! m). Independent runs go to rayon's pool; bisections are sequential within a task.
//!
//! * region of attraction ([`RoaEntry`]): per actuated and base coordinate, both signs;
//! * push ([`PushReport`]): w = A·e^(−t) through J_dᵀ only (a push is a force: D₂ w, the
//!   design's sensor channel, is left out), the largest A that recovers;
//! * contact offsets ([`OffsetEntry`]): each constraint row's target moved;
//! * sensor noise ([`NoiseReport`]): white noise of σ per sample;
//! * model error ([`ModelErrorReport`]): masses and inertias scaled, controller unchanged;
//! * linear agreement ([`LinearAgreement`]): a small push against the sampled linear loop
//!   ([`crate::artifact::reference::simulate`]).
//!
//! One file per experiment; here the options, the [`Context`] every experiment runs in
//! (the job's one plant, cloned per task) and the scheduler [`run_experiments`].

mod agreement;
mod model_error;
mod noise;
mod offset;
mod push;
mod roa;
pub(crate) mod slow_modes;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use nalgebra::DVector;
use rayon::prelude::*;
use serde::Serialize;

pub use self::agreement::linear_agreement;
pub use self::model_error::{model_direction, model_one, OFFSET_RESOLUTION};
pub use self::noise::noise;
pub use self::offset::offset_one;
pub use self::push::{push_channel, push_one};
pub use self::roa::{held_by_contacts, roa_coordinates, roa_mode, roa_one, weighed_coordinates};
pub use self::slow_modes::{slow_modes, SlowMode, SLOW_MODES};
pub use crate::artifact::simulation::{
    ContactFigures, LinearAgreement, ModelErrorReport, ModelRun, NoiseReport, OffsetEntry,
    PushReport, PushRun, RestContact, RoaEntry, SimulationFigures,
};
use crate::artifact::StoredDesign;
use crate::dynamics::RobotPlant;
use crate::model::Model;
use crate::simulate::certify::Certificate;
use crate::simulate::run::{simulate_certified, Run, Scenario, SimOptions};
use crate::simulate::SimError;

/// Which experiments to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Experiment {
    /// Region of attraction.
    Roa,
    /// Push recovery.
    Push,
    /// Contact offsets.
    Offset,
    /// Sensor noise.
    Noise,
    /// Model (mass) error.
    Model,
    /// All of them (the default set), with the linear agreement.
    All,
}

crate::names::serde_names!(Experiment);

/// Options of the experiments; [`Default`] is the default set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExperimentOptions {
    /// How the plant is integrated.
    pub sim: SimOptions,
    /// Region of attraction: simulated time (s), first offset tried (rad or m), largest
    /// offset tried, bisection steps after the bracket is found.
    pub roa_duration: f64,
    pub roa_initial: f64,
    pub roa_max: f64,
    pub roa_bisections: usize,
    /// The tangent coordinates the region of attraction measures, among the actuated and
    /// base ones ([`roa_coordinates`]); `None`: all of them, the full table. The default
    /// set of `hinfgen` and `hinfgen simulate` is the coordinates z weighs
    /// ([`weighed_coordinates`]); `hinfgen simulate --experiment roa --all` keeps the full
    /// table.
    pub roa_only: Option<Vec<usize>>,
    /// Push: simulated time (s), first amplitude (the spec's units), largest, bisections.
    pub push_duration: f64,
    pub push_initial: f64,
    pub push_max: f64,
    pub push_bisections: usize,
    /// Contact offset (m, or rad for joint rows) and simulated time (s).
    pub offset: f64,
    pub offset_duration: f64,
    /// Sensor noise σ (sensor units) per sample, seed and simulated time (s).
    pub noise_sigma: f64,
    pub noise_seed: u64,
    pub noise_duration: f64,
    /// Model error: simulated time (s), largest relative errors tried up (+) and down (−),
    /// bisections, the links scaled (all when empty), and the steady offset (rad or m)
    /// beyond which a run does not count as held.
    pub model_duration: f64,
    pub model_max_up: f64,
    pub model_max_down: f64,
    pub model_bisections: usize,
    pub model_links: Vec<String>,
    pub model_max_offset: f64,
    /// Linear agreement: push amplitude (the spec's units, on every channel), time (s).
    pub agreement_amplitude: f64,
    pub agreement_duration: f64,
    /// A run stops as fallen beyond this ‖q ⊖ q₀‖∞ (rad or m).
    pub abort_deviation: f64,
    /// Push, region-of-attraction and model-error runs stop once the sampled linear loop
    /// (for a model-error run, the scaled plant's own) certifies that the rest changes none
    /// of their figures ([`crate::simulate::certify`]); off, every run goes to its end (for
    /// comparison: the figures are the same).
    pub early_stop: bool,
}

impl Default for ExperimentOptions {
    fn default() -> Self {
        ExperimentOptions {
            sim: SimOptions::default(),
            roa_duration: 8.0,
            roa_initial: 0.05,
            roa_max: 1.0,
            roa_bisections: 5,
            roa_only: None,
            push_duration: 10.0,
            push_initial: 10.0,
            push_max: 1e5,
            push_bisections: 5,
            offset: 0.005,
            offset_duration: 5.0,
            noise_sigma: 1e-3,
            noise_seed: 1,
            noise_duration: 5.0,
            model_duration: 8.0,
            model_max_up: 4.0,
            model_max_down: 0.95,
            model_bisections: 5,
            model_links: Vec::new(),
            model_max_offset: 0.25,
            agreement_amplitude: 0.1,
            agreement_duration: 5.0,
            abort_deviation: 1.0,
            early_stop: true,
        }
    }
}

/// What every experiment needs: the job's plant (with the experiments' corrector), the
/// design, the options, and the tallies of every run.
pub struct Context<'a> {
    pub model: &'a Model,
    pub design: &'a StoredDesign,
    pub opts: &'a ExperimentOptions,
    /// The job's plant with [`SimOptions::baumgarte`]: each task clones it (a plant holds
    /// its evaluation buffers, so it is not shared between threads).
    plant: Mutex<RobotPlant<'a>>,
    q0: DVector<f64>,
    done: AtomicUsize,
    /// Simulated samples over all runs.
    samples: AtomicUsize,
    /// max ‖h‖ over runs that did not fail, and over those that did.
    residual: Mutex<(f64, f64)>,
    /// What stops runs early ([`ExperimentOptions::early_stop`]); `None` when off or when
    /// the design cannot be certified on this plant.
    certificate: Option<Certificate>,
}

impl<'a> Context<'a> {
    /// A context on the job's `plant` (the robot's, built once: [`super::simulation_plant`]),
    /// which the experiments run with the corrector of `opts.sim`; the design must fit the
    /// plant (see [`super::check_design`]).
    pub fn new(
        plant: &RobotPlant<'a>,
        design: &'a StoredDesign,
        opts: &'a ExperimentOptions,
    ) -> Context<'a> {
        // the pivoted QR's KKT solve: the same accelerations to round-off, 3× cheaper on a
        // dozen contact rows
        let plant = plant
            .clone()
            .with_baumgarte(opts.sim.baumgarte)
            .with_kkt(crate::dynamics::KktSolve::PivotedQr);
        let certificate = if opts.early_stop {
            Certificate::new(design, &plant)
        } else {
            None
        };
        Context {
            model: plant.model,
            design,
            opts,
            certificate,
            plant: Mutex::new(plant),
            q0: DVector::from_column_slice(&design.q0),
            done: AtomicUsize::new(0),
            samples: AtomicUsize::new(0),
            residual: Mutex::new((f64::NAN, f64::NAN)),
        }
    }

    /// A copy of the job's plant for one task: its own buffers, and rows that an
    /// experiment may move ([`RobotPlant::offset_row`]).
    pub fn plant(&self) -> RobotPlant<'a> {
        match self.plant.lock() {
            Ok(p) => p.clone(),
            Err(poisoned) => poisoned.into_inner().clone(),
        }
    }

    /// The job's plant on `model`, a mass-scaled copy of the robot's
    /// ([`RobotPlant::on_model`]).
    ///
    /// # Errors
    /// [`SimError::Plant`] when `model` is not the robot's tree.
    pub(crate) fn plant_on<'m>(&self, model: &'m Model) -> Result<RobotPlant<'m>, SimError> {
        let p = match self.plant.lock() {
            Ok(p) => p.on_model(model),
            Err(poisoned) => poisoned.into_inner().on_model(model),
        };
        p.map_err(SimError::Plant)
    }

    fn scenario(&self, q: DVector<f64>, duration: f64) -> Scenario {
        let mut s = Scenario::at_rest(
            q,
            self.model.nv,
            self.design.disturbance_names.len(),
            duration,
        );
        s.abort_deviation = self.opts.abort_deviation;
        s
    }

    /// Runs one scenario on `plant` (one of [`Context::plant`]'s copies) and books its
    /// residual and the progress.
    pub fn run(&self, plant: &RobotPlant<'_>, s: &Scenario) -> Result<Run, SimError> {
        self.run_certified(plant, s, self.certificate.as_ref())
    }

    /// [`Context::run`] with `certificate` (of the design on `plant`) instead of the job's.
    pub(crate) fn run_certified(
        &self,
        plant: &RobotPlant<'_>,
        s: &Scenario,
        certificate: Option<&Certificate>,
    ) -> Result<Run, SimError> {
        let r = simulate_certified(self.design, plant, s, &self.opts.sim, certificate)?;
        if let Ok(mut m) = self.residual.lock() {
            let slot = if r.failure.is_none() {
                &mut m.0
            } else {
                &mut m.1
            };
            *slot = slot.max(r.residual_max);
        }
        self.done.fetch_add(1, Ordering::Relaxed);
        self.samples.fetch_add(r.deviation.len(), Ordering::Relaxed);
        Ok(r)
    }

    /// Samples simulated so far over every run of this context.
    pub fn samples(&self) -> usize {
        self.samples.load(Ordering::Relaxed)
    }

    /// The largest ‖h‖ (m or rad) over every run that did not fail; when every run failed,
    /// over those (up to the failure); NaN before any run.
    pub fn residual_max(&self) -> f64 {
        self.residual
            .lock()
            .map(|m| if m.0.is_nan() { m.1 } else { m.0 })
            .unwrap_or(f64::NAN)
    }
}

/// How many times [`bracket`] halves the first amplitude when it already fails: the limit
/// is then found to within 2⁻¹⁰ of it instead of being reported as 0 (bolt's pads tip
/// below a third of a newton).
const HALVINGS: usize = 10;

/// Doubling from `initial` until `ok` fails (or `max` is passed), or halving it until `ok`
/// holds (at most [`HALVINGS`] times) when it fails at once, then `bisections` halvings of
/// the bracket. Returns (largest ok, smallest failing).
fn bracket(
    initial: f64,
    max: f64,
    bisections: usize,
    mut ok: impl FnMut(f64) -> Result<bool, SimError>,
) -> Result<(f64, Option<f64>), SimError> {
    let (mut lo, mut hi) = (0.0, initial);
    if ok(initial)? {
        // doubling up to the first failure
        lo = initial;
        loop {
            if lo >= max {
                return Ok((lo, None));
            }
            hi = (2.0 * lo).min(max);
            if !ok(hi)? {
                break;
            }
            lo = hi;
        }
    } else {
        // halving down to the first success
        for _ in 0..HALVINGS {
            if ok(0.5 * hi)? {
                lo = 0.5 * hi;
                break;
            }
            hi *= 0.5;
        }
        if lo == 0.0 {
            return Ok((0.0, Some(hi)));
        }
    }
    for _ in 0..bisections {
        let mid = 0.5 * (lo + hi);
        if ok(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok((lo, Some(hi)))
}

/// Both limits of a monotone experiment from one set of runs: `run(a, stop)` gives (the
/// verdict with the feet bolted, the verdict on the floor); the bolted bracket is found
/// first and the floor's reuses every run it already made (the same amplitudes recur: the
/// doubling is the same). An amplitude only the floor's bracket asks for is run with
/// `stop` set: it may end at its first contact violation, which decides it (its bolted
/// verdict is then `None`). Returns (floor, bolted), each (largest ok, smallest failing);
/// with no ground contact on `ctx`'s plant the two are the same.
#[allow(clippy::type_complexity)]
fn bracket_both(
    ctx: &Context<'_>,
    initial: f64,
    max: f64,
    bisections: usize,
    mut run: impl FnMut(f64, bool) -> Result<(Option<bool>, bool), SimError>,
) -> Result<((f64, Option<f64>), (f64, Option<f64>)), SimError> {
    let floor = !ctx.plant().contacts.is_empty();
    let mut seen: Vec<(f64, bool)> = Vec::new();
    let bolted = bracket(initial, max, bisections, |a| {
        let (b, f) = run(a, false)?;
        seen.push((a, f));
        Ok(b.unwrap_or(false))
    })?;
    let on_floor = if floor {
        bracket(initial, max, bisections, |a| {
            match seen.iter().find(|(x, _)| *x == a) {
                Some((_, f)) => Ok(*f),
                None => Ok(run(a, true)?.1),
            }
        })?
    } else {
        bolted
    };
    Ok((on_floor, bolted))
}

/// [`bracket_both`] keeping every run: `run(a, stop)` makes one and `verdicts` reads its
/// (bolted, floor) verdicts. Returns (floor, bolted) and the runs in the order made.
#[allow(clippy::type_complexity)]
fn bracket_both_runs<R>(
    ctx: &Context<'_>,
    initial: f64,
    max: f64,
    bisections: usize,
    mut run: impl FnMut(f64, bool) -> Result<R, SimError>,
    verdicts: impl Fn(&R) -> (Option<bool>, bool),
) -> Result<(((f64, Option<f64>), (f64, Option<f64>)), Vec<R>), SimError> {
    let mut runs = Vec::new();
    let limits = bracket_both(ctx, initial, max, bisections, |a, stop| {
        let r = run(a, stop)?;
        let v = verdicts(&r);
        runs.push(r);
        Ok(v)
    })?;
    Ok((limits, runs))
}

/// One independent job of the experiment set.
enum Task {
    Push(usize),
    ModelUp,
    ModelDown,
    Roa(usize, f64),
    RoaMode(usize, f64),
    Offset(usize),
    Noise,
    Agreement,
}

enum Outcome {
    Push(push::ChannelLimits, Vec<PushRun>),
    Model(bool, (f64, f64), Vec<ModelRun>),
    Roa(RoaEntry),
    Offset(Option<OffsetEntry>),
    Noise(NoiseReport),
    Agreement(LinearAgreement),
}

/// Runs the chosen experiments (with [`Experiment::All`] also the linear agreement) on the
/// job's `plant` (cloned per task) in parallel on rayon's pool; `progress(done, total)` is called as each independent task
/// (a bisection, a run) ends, from rayon's threads. The report is the same whatever the
/// order the tasks end in: results are gathered in task order.
///
/// # Errors
/// [`SimError`] when the design does not fit the plant.
pub fn run_experiments(
    plant: &RobotPlant<'_>,
    design: &StoredDesign,
    which: Experiment,
    opts: &ExperimentOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<SimulationReport, SimError> {
    run_experiment_set(plant, design, &[which], opts, progress)
}

/// [`run_experiments`] for several experiments at once: their tasks share the pool (the
/// baseline's push and model error, one task and two, keep both cores busy), the report
/// holds each one's figures as its own run would.
///
/// # Errors
/// As [`run_experiments`].
pub fn run_experiment_set(
    plant: &RobotPlant<'_>,
    design: &StoredDesign,
    set: &[Experiment],
    opts: &ExperimentOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<SimulationReport, SimError> {
    let t0 = Instant::now();
    let model = plant.model;
    let ctx = Context::new(plant, design, opts);
    let all = set.contains(&Experiment::All);
    let want = |e: Experiment| all || set.contains(&e);
    let mut tasks = Vec::new();
    if want(Experiment::Push) {
        tasks.extend((0..design.disturbance_names.len()).map(Task::Push));
    }
    if want(Experiment::Model) {
        tasks.push(Task::ModelUp);
        tasks.push(Task::ModelDown);
    }
    let mut held = Vec::new();
    let mut modes = Vec::new();
    if want(Experiment::Roa) {
        let mut coordinates = roa_coordinates(model, &plant.actuated);
        if let Some(only) = &opts.roa_only {
            let kept: Vec<usize> = coordinates
                .iter()
                .copied()
                .filter(|c| only.contains(c))
                .collect();
            // z weighing none of them (an arm's tool point): the full table
            if !kept.is_empty() {
                coordinates = kept;
            }
        }
        held = held_by_contacts(ctx.design, &coordinates);
        for c in coordinates.into_iter().filter(|c| !held.contains(c)) {
            tasks.push(Task::Roa(c, 1.0));
            tasks.push(Task::Roa(c, -1.0));
        }
        modes = slow_modes::slow_modes(design, model.nv, slow_modes::SLOW_MODES);
        for k in 0..modes.len() {
            tasks.push(Task::RoaMode(k, 1.0));
            tasks.push(Task::RoaMode(k, -1.0));
        }
    }
    if want(Experiment::Offset) {
        tasks.extend((0..plant.rows.len()).map(Task::Offset));
    }
    if want(Experiment::Noise) {
        tasks.push(Task::Noise);
    }
    if all {
        tasks.push(Task::Agreement);
    }
    let finished = AtomicUsize::new(0);
    progress(0, tasks.len());
    let outcomes: Vec<(Outcome, f64)> = tasks
        .par_iter()
        .map(|t| {
            let start = Instant::now();
            let o = match t {
                Task::Push(k) => push_channel(&ctx, *k).map(|(l, r)| Outcome::Push(l, r)),
                Task::ModelUp => {
                    model_direction(&ctx, true).map(|(l, r)| Outcome::Model(true, l, r))
                }
                Task::ModelDown => {
                    model_direction(&ctx, false).map(|(l, r)| Outcome::Model(false, l, r))
                }
                Task::Roa(c, s) => roa_one(&ctx, *c, *s).map(Outcome::Roa),
                Task::RoaMode(k, s) => roa_mode(&ctx, &modes[*k], *s).map(Outcome::Roa),
                Task::Offset(i) => offset_one(&ctx, *i, opts.offset).map(Outcome::Offset),
                Task::Noise => noise(&ctx).map(Outcome::Noise),
                Task::Agreement => linear_agreement(&ctx).map(Outcome::Agreement),
            }?;
            progress(finished.fetch_add(1, Ordering::Relaxed) + 1, tasks.len());
            Ok((o, start.elapsed().as_secs_f64()))
        })
        .collect::<Result<_, SimError>>()?;
    let mut report = SimulationReport::empty(design);
    let names = model.tangent_names();
    report.figures.roa_held_by_contacts = held.iter().map(|&c| names[c].clone()).collect();
    let mut timings = Timings::default();
    let mut push: Option<PushReport> = None;
    let mut push_limit_run: Option<PushRun> = None;
    let mut model_err: Option<ModelErrorReport> = None;
    for (o, secs) in outcomes {
        match o {
            Outcome::Push(l, runs) => {
                timings.push_s += secs;
                let p = push.get_or_insert(PushReport {
                    limit: f64::INFINITY,
                    fails: None,
                    bolted_limit: f64::INFINITY,
                    bolted_fails: None,
                    runs: Vec::new(),
                });
                let least = |a: Option<f64>, b: Option<f64>| match (a, b) {
                    (Some(a), Some(b)) => Some(a.min(b)),
                    (a, b) => a.or(b),
                };
                if l.floor.0 < p.limit {
                    push_limit_run = runs.iter().find(|r| r.amplitude == l.floor.0).cloned();
                }
                p.limit = p.limit.min(l.floor.0);
                p.fails = least(p.fails, l.floor.1);
                p.bolted_limit = p.bolted_limit.min(l.bolted.0);
                p.bolted_fails = least(p.bolted_fails, l.bolted.1);
                p.runs.extend(runs);
            }
            Outcome::Model(up, limit, runs) => {
                timings.model_s += secs;
                let m = model_err.get_or_insert(ModelErrorReport {
                    limit_up: 0.0,
                    limit_down: 0.0,
                    bolted_limit_up: 0.0,
                    bolted_limit_down: 0.0,
                    links: opts.model_links.clone(),
                    runs: Vec::new(),
                });
                if up {
                    (m.limit_up, m.bolted_limit_up) = limit;
                } else {
                    (m.limit_down, m.bolted_limit_down) = limit;
                }
                m.runs.extend(runs);
            }
            Outcome::Roa(e) => {
                timings.roa_s += secs;
                report.figures.roa.get_or_insert_with(Vec::new).push(e);
            }
            Outcome::Offset(e) => {
                timings.offset_s += secs;
                let v = report.figures.offset.get_or_insert_with(Vec::new);
                v.extend(e);
            }
            Outcome::Noise(n) => {
                timings.noise_s += secs;
                report.figures.noise = Some(n);
            }
            Outcome::Agreement(a) => {
                timings.agreement_s += secs;
                report.figures.linear_agreement = Some(a);
            }
        }
    }
    if let Some(m) = &mut model_err {
        m.runs.sort_by(|a, b| {
            a.scale
                .partial_cmp(&b.scale)
                .unwrap_or(std::cmp::Ordering::Equal)
        });
    }
    report.figures.contacts = contact_figures(plant, design, push_limit_run.as_ref())?;
    report.figures.push = push;
    report.figures.model_error = model_err;
    report.figures.constraint_residual_max = ctx.residual_max();
    timings.runs = ctx.done.load(Ordering::Relaxed);
    timings.robot_s = ctx.samples.load(Ordering::Relaxed) as f64 / design.sample_rate_hz;
    timings.wall_s = t0.elapsed().as_secs_f64();
    report.timings = timings;
    Ok(report)
}

/// `simulation.contacts[]`: each ground contact of `plant` standing at (q₀, u₀), and its
/// extremes over `at_limit`, the push at the floor limit.
///
/// # Errors
/// [`SimError::Plant`] when the standing forces cannot be computed (the dynamics fail at
/// q₀).
pub fn contact_figures(
    plant: &RobotPlant<'_>,
    design: &StoredDesign,
    at_limit: Option<&PushRun>,
) -> Result<Vec<ContactFigures>, SimError> {
    let rest = standing_forces(plant, design)?;
    Ok(plant
        .contacts
        .iter()
        .zip(rest)
        .enumerate()
        .map(|(i, (c, r))| ContactFigures {
            name: c.name.clone(),
            kind: if c.sole.is_some() { "sole" } else { "point" }.into(),
            friction: c.friction,
            rest: RestContact {
                normal: r.normal,
                friction_ratio: r.friction_ratio,
                cop_margin: r.cop_margin,
            },
            at_push_limit: at_limit.and_then(|p| p.contacts.get(i).copied()),
        })
        .collect())
}

/// The state of each ground contact standing at q₀ under u₀ (at rest, no push, the plant
/// without its corrector: the linearization's forces).
///
/// # Errors
/// [`SimError::Plant`] when the dynamics fail at q₀.
pub fn standing_forces(
    plant: &RobotPlant<'_>,
    design: &StoredDesign,
) -> Result<Vec<crate::dynamics::ContactState>, SimError> {
    let mut p = plant.clone();
    p.baumgarte = None;
    let q0 = DVector::from_column_slice(&design.q0);
    let v = DVector::zeros(p.model.nv);
    let u0 = DVector::from_column_slice(&design.u0);
    let w = DVector::zeros(design.disturbance_names.len());
    p.acceleration_and_contacts(&q0, &v, &u0, &w)
        .map(|(_, states)| states)
        .map_err(SimError::Plant)
}

/// Wall-clock time per experiment (s, summed over its parallel tasks, so the parts may
/// add up to more than `wall_s`), the number of closed-loop runs and the total.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Timings {
    pub roa_s: f64,
    pub push_s: f64,
    pub offset_s: f64,
    pub noise_s: f64,
    pub model_s: f64,
    pub agreement_s: f64,
    pub runs: usize,
    /// Robot time simulated over all runs (s).
    pub robot_s: f64,
    pub wall_s: f64,
}

/// Everything `hinfgen simulate` found: the figures (`design.json`'s `simulation`) and
/// the timings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulationReport {
    /// The robot (URDF stem) and where the design came from (text output only: the JSON
    /// keys are exactly those of the module doc).
    #[serde(skip)]
    pub robot: String,
    #[serde(skip)]
    pub design: String,
    #[serde(flatten)]
    pub figures: SimulationFigures,
    pub timings: Timings,
}

impl SimulationReport {
    /// A report with nothing run yet.
    pub fn empty(design: &StoredDesign) -> SimulationReport {
        SimulationReport {
            robot: design.robot.clone(),
            design: String::new(),
            figures: SimulationFigures::empty(),
            timings: Timings::default(),
        }
    }
}
