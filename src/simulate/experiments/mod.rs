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
//!   ([`crate::codegen::reference::simulate`]).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use nalgebra::DVector;
use rayon::prelude::*;
use serde::Serialize;

use super::plant::{scaled_model, Plant};
use super::run::{simulate, Run, Scenario, SimOptions};
use super::SimError;
pub use crate::codegen::simulation::{
    LinearAgreement, ModelErrorReport, ModelRun, NoiseReport, OffsetEntry, PushReport, PushRun,
    RoaEntry, SimulationFigures,
};
use crate::codegen::StoredDesign;
use crate::dynamics;
use crate::model::Model;
use crate::spec::CheckedSpec;

/// Which experiments to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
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
}

impl Default for ExperimentOptions {
    fn default() -> Self {
        ExperimentOptions {
            sim: SimOptions::default(),
            roa_duration: 8.0,
            roa_initial: 0.05,
            roa_max: 1.0,
            roa_bisections: 5,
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
        }
    }
}

/// What every experiment needs.
pub struct Context<'a> {
    pub model: &'a Model,
    pub spec: &'a CheckedSpec,
    pub design: &'a StoredDesign,
    pub opts: &'a ExperimentOptions,
    q0: DVector<f64>,
    done: AtomicUsize,
    /// Simulated samples over all runs.
    samples: AtomicUsize,
    /// max ‖h‖ over runs that did not fail, and over those that did.
    residual: std::sync::Mutex<(f64, f64)>,
}

impl<'a> Context<'a> {
    /// A context; the design must fit the model (see [`super::check_design`]).
    pub fn new(
        model: &'a Model,
        spec: &'a CheckedSpec,
        design: &'a StoredDesign,
        opts: &'a ExperimentOptions,
    ) -> Context<'a> {
        Context {
            model,
            spec,
            design,
            opts,
            q0: DVector::from_column_slice(&design.q0),
            done: AtomicUsize::new(0),
            samples: AtomicUsize::new(0),
            residual: std::sync::Mutex::new((f64::NAN, f64::NAN)),
        }
    }

    /// The plant of `model` (the robot's, or a scaled copy).
    pub fn plant<'m>(&self, model: &'m Model) -> Result<Plant<'m>, SimError> {
        Plant::new(model, self.spec, &self.q0, self.opts.sim.baumgarte)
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

    /// Runs one scenario and books its residual and the progress.
    pub fn run(&self, plant: &mut Plant<'_>, s: &Scenario) -> Result<Run, SimError> {
        let r = simulate(self.design, plant, s, &self.opts.sim)?;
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

    /// The largest ‖h‖ (m or rad) over every run that did not fail; when every run failed,
    /// over those (up to the failure); NaN before any run.
    pub fn residual_max(&self) -> f64 {
        self.residual
            .lock()
            .map(|m| if m.0.is_nan() { m.1 } else { m.0 })
            .unwrap_or(f64::NAN)
    }
}

/// Doubling from `initial` until `ok` fails (or `max` is passed), then `bisections`
/// halvings of the bracket. Returns (largest ok, smallest failing).
fn bracket(
    initial: f64,
    max: f64,
    bisections: usize,
    mut ok: impl FnMut(f64) -> Result<bool, SimError>,
) -> Result<(f64, Option<f64>), SimError> {
    let (mut lo, mut a) = (0.0, initial);
    let hi = loop {
        if ok(a)? {
            lo = a;
            if a >= max {
                return Ok((lo, None));
            }
            a = (2.0 * a).min(max);
        } else {
            break a;
        }
    };
    let mut hi = hi;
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

/// The coordinates the region of attraction is probed along: the actuated ones and the
/// base's (unactuated coordinates whose joint has only unactuated joints above it), as
/// velocity indices in the model's order.
pub fn roa_coordinates(model: &Model, spec: &CheckedSpec) -> Vec<usize> {
    let actuated = |v: usize| spec.actuated.contains(&v);
    let mut out = Vec::new();
    let mut base_joint = vec![false; model.joints.len()];
    for (i, j) in model.joints.iter().enumerate() {
        let range = j.idx_v..j.idx_v + j.kind.nv();
        let parent_ok = match model.bodies[j.parent].parent_joint {
            None => true,
            Some(pj) => base_joint[pj],
        };
        let unactuated = range.clone().all(|v| !actuated(v));
        base_joint[i] = parent_ok && unactuated;
        for v in range {
            if actuated(v) || base_joint[i] {
                out.push(v);
            }
        }
    }
    out
}

/// The coordinates of `coordinates` that the contacts hold to first order: e_c lies in the
/// row space of J(q₀), so no tangent direction of the constraint manifold moves coordinate c
/// and no posture offset along it exists near q₀ (bolt's base y on two flat feet: an offset
/// of 1 mm had no posture on the manifold within reach). Their region of attraction is not
/// measured: it would be 0 by construction, and the report names them instead.
///
/// The design's tangent basis N (x ≈ N r + R ρ; its first n_v rows span the null space of
/// J(q₀)) already answers it: e_c is in J's row space exactly when it is orthogonal to
/// that null space, i.e. when row c of N is zero (here: below 1e-9 of N's largest entry).
pub fn held_by_contacts(design: &StoredDesign, coordinates: &[usize]) -> Vec<usize> {
    let n = &design.model.N;
    let scale = n.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    coordinates
        .iter()
        .copied()
        .filter(|&c| {
            n.get(c)
                .is_some_and(|row| row.iter().all(|x| x.abs() <= 1e-9 * scale))
        })
        .collect()
}

/// Region of attraction along coordinate `c` (velocity index; named by its position
/// direction, [`Model::tangent_names`]) with sign `sign`: the
/// posture q₀ ⊕ (±a·e_c) put back on the manifold by Gauss–Newton with coordinate c held,
/// from rest; it converges when ‖q ⊖ q₀‖∞ ends within 2 % of its start (a run that comes
/// halfway inside that band, nearly at rest, stops early as converged).
pub fn roa_one(ctx: &Context<'_>, c: usize, sign: f64) -> Result<RoaEntry, SimError> {
    let o = ctx.opts;
    let model = ctx.model;
    let mut plant = ctx.plant(model)?;
    let (lo, hi) = bracket(o.roa_initial, o.roa_max, o.roa_bisections, |a| {
        let mut dq = DVector::zeros(model.nv);
        dq[c] = sign * a;
        let Ok(q) = dynamics::integrate(model, &ctx.q0, &dq, 1.0) else {
            return Ok(false);
        };
        let Some(q) = plant.project_position(&q, Some(c)) else {
            return Ok(false);
        };
        let start = dynamics::difference(model, &ctx.q0, &q)
            .map(|d| d.amax())
            .unwrap_or(f64::NAN);
        let mut s = ctx.scenario(q, o.roa_duration);
        s.abort_deviation = o.abort_deviation.max(4.0 * start);
        // Halfway inside the 2 % band and nearly at rest: the loop is in its (stable) linear
        // regime there and its slowest mode only decays further.
        s.converged_below = 0.01 * start;
        let r = ctx.run(&mut plant, &s)?;
        Ok(r.failure.is_none() && r.final_deviation() <= 0.02 * start)
    })?;
    Ok(RoaEntry {
        coordinate: model.tangent_names()[c].clone(),
        sign: if sign > 0.0 { 1 } else { -1 },
        converges: lo,
        fails: hi,
    })
}

/// One push of amplitude `a` on channel `k`.
pub fn push_one(
    ctx: &Context<'_>,
    plant: &mut Plant<'_>,
    k: usize,
    a: f64,
) -> Result<PushRun, SimError> {
    let mut s = ctx.scenario(ctx.q0.clone(), ctx.opts.push_duration);
    s.push[k] = a;
    s.feedthrough = false;
    let r = ctx.run(plant, &s)?;
    Ok(PushRun {
        disturbance: ctx.design.disturbance_names[k].clone(),
        amplitude: a,
        recovered: r.failure.is_none() && r.final_deviation() <= 0.02 * r.peak_deviation,
        peak: r.peak_deviation,
        peak_torque: r.peak_torque,
        settle_s: r.settling_time(),
        limit_hit: r.limit_hit,
    })
}

/// Push recovery on channel `k`: bisection for the largest amplitude that recovers.
pub fn push_channel(
    ctx: &Context<'_>,
    k: usize,
) -> Result<(f64, Option<f64>, Vec<PushRun>), SimError> {
    let o = ctx.opts;
    let mut plant = ctx.plant(ctx.model)?;
    let mut runs = Vec::new();
    let (lo, hi) = bracket(o.push_initial, o.push_max, o.push_bisections, |a| {
        let r = push_one(ctx, &mut plant, k, a)?;
        let ok = r.recovered;
        runs.push(r);
        Ok(ok)
    })?;
    Ok((lo, hi, runs))
}

/// Constraint row `row`'s target moved by `delta`; the robot starts at rest on the moved
/// manifold (Gauss–Newton from q₀).
pub fn offset_one(
    ctx: &Context<'_>,
    row: usize,
    delta: f64,
) -> Result<Option<OffsetEntry>, SimError> {
    let mut plant = ctx.plant(ctx.model)?;
    if matches!(plant.rows()[row], crate::dynamics::Row::Mimic { .. }) {
        return Ok(None);
    }
    plant.offset_row(row, delta);
    let name = plant.row_names()[row].clone();
    let Some(q) = plant.project_position(&ctx.q0, None) else {
        return Ok(Some(OffsetEntry {
            row: name,
            offset: delta,
            settled: false,
            steady_posture: Vec::new(),
            steady_deviation: f64::NAN,
            steady_torque: Vec::new(),
            torque_change: Vec::new(),
            limit_hit: false,
        }));
    };
    let s = ctx.scenario(q, ctx.opts.offset_duration);
    let r = ctx.run(&mut plant, &s)?;
    let qf = DVector::from_column_slice(&r.final_q);
    let dq = dynamics::difference(ctx.model, &ctx.q0, &qf)
        .map(|d| d.as_slice().to_vec())
        .unwrap_or_default();
    let vmax = r.final_v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    Ok(Some(OffsetEntry {
        row: name,
        offset: delta,
        settled: r.failure.is_none() && vmax <= 1e-3,
        steady_deviation: dq.iter().fold(0.0_f64, |m, x| m.max(x.abs())),
        steady_posture: dq,
        torque_change: r
            .final_u
            .iter()
            .zip(&ctx.design.u0)
            .map(|(a, b)| a - b)
            .collect(),
        steady_torque: r.final_u.clone(),
        limit_hit: r.limit_hit,
    }))
}

/// White sensor noise from rest at q₀.
pub fn noise(ctx: &Context<'_>) -> Result<NoiseReport, SimError> {
    let o = ctx.opts;
    let mut plant = ctx.plant(ctx.model)?;
    let mut s = ctx.scenario(ctx.q0.clone(), o.noise_duration);
    s.noise_sigma = o.noise_sigma;
    s.seed = o.noise_seed;
    s.record_every = 1;
    let r = ctx.run(&mut plant, &s)?;
    let nv = ctx.model.nv;
    let n = r.q.len().max(1) as f64;
    let mut rms = vec![0.0; nv];
    for q in &r.q {
        let d = dynamics::difference(ctx.model, &ctx.q0, &DVector::from_column_slice(q))
            .unwrap_or_else(|_| DVector::from_element(nv, f64::NAN));
        for (a, b) in rms.iter_mut().zip(d.iter()) {
            *a += b * b;
        }
    }
    let rms: Vec<f64> = rms.iter().map(|s| (s / n).sqrt()).collect();
    let nu = ctx.design.u0.len();
    let mut ripple = vec![0.0; nu];
    for i in 0..nu {
        let mean = r.u.iter().map(|u| u[i]).sum::<f64>() / n;
        ripple[i] = (r.u.iter().map(|u| (u[i] - mean).powi(2)).sum::<f64>() / n).sqrt();
    }
    Ok(NoiseReport {
        sigma: o.noise_sigma,
        seed: o.noise_seed,
        rms_deviation_max: rms.iter().copied().fold(0.0, f64::max),
        rms_deviation: rms,
        torque_ripple: ripple,
        limit_hit: r.limit_hit,
        fell: r.failure.is_some(),
    })
}

/// One model-error run at mass/inertia scale `scale`.
pub fn model_one(ctx: &Context<'_>, scale: f64) -> Result<ModelRun, SimError> {
    let o = ctx.opts;
    let m = scaled_model(ctx.model, scale, &o.model_links)?;
    let mut plant = ctx.plant(&m)?;
    let s = ctx.scenario(ctx.q0.clone(), o.model_duration);
    let r = ctx.run(&mut plant, &s)?;
    let vmax = r.final_v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let offset = r.final_deviation();
    Ok(ModelRun {
        scale,
        held: r.failure.is_none() && vmax <= 1e-2 && offset <= o.model_max_offset,
        offset,
        peak_torque: r.peak_torque,
        limit_hit: r.limit_hit,
    })
}

/// Model error in one direction (`up`: scale 1 + e, else 1 − e).
pub fn model_direction(ctx: &Context<'_>, up: bool) -> Result<(f64, Vec<ModelRun>), SimError> {
    let o = ctx.opts;
    let max = if up { o.model_max_up } else { o.model_max_down };
    let mut runs = Vec::new();
    let (lo, _) = bracket(0.1_f64.min(max), max, o.model_bisections, |e| {
        let r = model_one(ctx, if up { 1.0 + e } else { 1.0 - e })?;
        let ok = r.held;
        runs.push(r);
        Ok(ok)
    })?;
    Ok((lo, runs))
}

/// The relative peak and L2 differences of two equally long series of vectors.
fn differences(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, f64, f64, f64) {
    let inf = |v: &Vec<f64>| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let pa = a.iter().map(inf).fold(0.0, f64::max);
    let pb = b.iter().map(inf).fold(0.0, f64::max);
    let (mut num, mut den) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        for (p, q) in x.iter().zip(y) {
            num += (p - q) * (p - q);
            den += q * q;
        }
    }
    (pa, pb, (pa - pb).abs() / pb, (num / den).sqrt())
}

/// A small push on every channel, nonlinear against the sampled linear loop (w held over
/// each sample and D₂ w in the sensors, as that model has them).
pub fn linear_agreement(ctx: &Context<'_>) -> Result<LinearAgreement, SimError> {
    let o = ctx.opts;
    let d = ctx.design;
    let nv = ctx.model.nv;
    let mut plant = ctx.plant(ctx.model)?;
    let mut s = ctx.scenario(ctx.q0.clone(), o.agreement_duration);
    s.push = vec![o.agreement_amplitude; d.disturbance_names.len()];
    s.record_every = 1;
    let mut sim = o.sim;
    sim.disturbance_timing = super::run::DisturbanceTiming::Held;
    let r = simulate(d, &mut plant, &s, &sim)?;
    ctx.done.fetch_add(1, Ordering::Relaxed);
    ctx.samples.fetch_add(r.deviation.len(), Ordering::Relaxed);
    let steps = r.samples;
    let lin = crate::codegen::reference::simulate(d, o.agreement_amplitude, steps);
    let n = &d.model.N;
    let nr = d.discrete.plant_Phi.len();
    // δq of the linear loop at sample k: the q-rows of N r_k, r_0 = 0, r_k = lin.r[k − 1].
    let mut dq_lin = vec![vec![0.0; nv]];
    for rk in lin.r.iter().take(steps) {
        dq_lin.push(
            (0..nv)
                .map(|i| (0..nr).map(|j| n[i][j] * rk[j]).sum())
                .collect(),
        );
    }
    let dq_nl: Vec<Vec<f64>> =
        r.q.iter()
            .map(|q| {
                dynamics::difference(ctx.model, &ctx.q0, &DVector::from_column_slice(q))
                    .map(|d| d.as_slice().to_vec())
                    .unwrap_or_else(|_| vec![f64::NAN; nv])
            })
            .collect();
    let len = dq_nl.len().min(dq_lin.len());
    let (pn, pl, pd, l2) = differences(&dq_nl[..len], &dq_lin[..len]);
    let du = |t: &Vec<f64>| -> Vec<f64> { t.iter().zip(&d.u0).map(|(a, b)| a - b).collect() };
    let tu_nl: Vec<Vec<f64>> = r.u.iter().map(du).collect();
    let tu_lin: Vec<Vec<f64>> = lin.tau.iter().map(du).collect();
    let lt = tu_nl.len().min(tu_lin.len());
    let (_, _, tpd, tl2) = differences(&tu_nl[..lt], &tu_lin[..lt]);
    let failed = r.failure.is_some();
    Ok(LinearAgreement {
        amplitude: o.agreement_amplitude,
        peak_nonlinear: pn,
        peak_linear: pl,
        peak_difference: pd,
        l2_difference: l2,
        torque_peak_difference: tpd,
        torque_l2_difference: tl2,
        within_2_percent: !failed && pd <= 0.02 && l2 <= 0.02 && tpd <= 0.02 && tl2 <= 0.02,
        failed,
    })
}

/// One independent job of the experiment set.
enum Task {
    Push(usize),
    ModelUp,
    ModelDown,
    Roa(usize, f64),
    Offset(usize),
    Noise,
    Agreement,
}

enum Outcome {
    Push(f64, Option<f64>, Vec<PushRun>),
    Model(bool, f64, Vec<ModelRun>),
    Roa(RoaEntry),
    Offset(Option<OffsetEntry>),
    Noise(NoiseReport),
    Agreement(LinearAgreement),
}

/// Runs the chosen experiments (with [`Experiment::All`] also the linear agreement) in
/// parallel on rayon's pool; `progress(done, total)` is called as each independent task
/// (a bisection, a run) ends, from rayon's threads. The report is the same whatever the
/// order the tasks end in: results are gathered in task order.
///
/// # Errors
/// [`SimError`] when the plant cannot be built or the design does not fit it.
pub fn run_experiments(
    model: &Model,
    spec: &CheckedSpec,
    design: &StoredDesign,
    which: Experiment,
    opts: &ExperimentOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<SimulationReport, SimError> {
    let t0 = Instant::now();
    let ctx = Context::new(model, spec, design, opts);
    let want = |e: Experiment| which == Experiment::All || which == e;
    let mut tasks = Vec::new();
    if want(Experiment::Push) {
        tasks.extend((0..design.disturbance_names.len()).map(Task::Push));
    }
    if want(Experiment::Model) {
        tasks.push(Task::ModelUp);
        tasks.push(Task::ModelDown);
    }
    let mut held = Vec::new();
    if want(Experiment::Roa) {
        let coordinates = roa_coordinates(model, spec);
        held = held_by_contacts(ctx.design, &coordinates);
        for c in coordinates.into_iter().filter(|c| !held.contains(c)) {
            tasks.push(Task::Roa(c, 1.0));
            tasks.push(Task::Roa(c, -1.0));
        }
    }
    if want(Experiment::Offset) {
        let rows = ctx.plant(model)?.rows().len();
        tasks.extend((0..rows).map(Task::Offset));
    }
    if want(Experiment::Noise) {
        tasks.push(Task::Noise);
    }
    if which == Experiment::All {
        tasks.push(Task::Agreement);
    }
    let finished = AtomicUsize::new(0);
    progress(0, tasks.len());
    let outcomes: Vec<(Outcome, f64)> = tasks
        .par_iter()
        .map(|t| {
            let start = Instant::now();
            let o = match t {
                Task::Push(k) => push_channel(&ctx, *k).map(|(a, b, c)| Outcome::Push(a, b, c)),
                Task::ModelUp => {
                    model_direction(&ctx, true).map(|(l, r)| Outcome::Model(true, l, r))
                }
                Task::ModelDown => {
                    model_direction(&ctx, false).map(|(l, r)| Outcome::Model(false, l, r))
                }
                Task::Roa(c, s) => roa_one(&ctx, *c, *s).map(Outcome::Roa),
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
    let mut model_err: Option<ModelErrorReport> = None;
    for (o, secs) in outcomes {
        match o {
            Outcome::Push(limit, fails, runs) => {
                timings.push_s += secs;
                let p = push.get_or_insert(PushReport {
                    limit: f64::INFINITY,
                    fails: None,
                    runs: Vec::new(),
                });
                p.limit = p.limit.min(limit);
                p.fails = match (p.fails, fails) {
                    (Some(a), Some(b)) => Some(a.min(b)),
                    (a, b) => a.or(b),
                };
                p.runs.extend(runs);
            }
            Outcome::Model(up, limit, runs) => {
                timings.model_s += secs;
                let m = model_err.get_or_insert(ModelErrorReport {
                    limit_up: 0.0,
                    limit_down: 0.0,
                    links: opts.model_links.clone(),
                    runs: Vec::new(),
                });
                if up {
                    m.limit_up = limit;
                } else {
                    m.limit_down = limit;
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
    report.figures.push = push;
    report.figures.model_error = model_err;
    report.figures.constraint_residual_max = ctx.residual_max();
    timings.runs = ctx.done.load(Ordering::Relaxed);
    timings.robot_s = ctx.samples.load(Ordering::Relaxed) as f64 / design.sample_rate_hz;
    timings.wall_s = t0.elapsed().as_secs_f64();
    report.timings = timings;
    Ok(report)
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
