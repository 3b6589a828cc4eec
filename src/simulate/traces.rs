//! Push trajectories for the report's plot: the nonlinear loop and the sampled linear
//! loop's prediction for the same push, at a few amplitudes.
//!
//! The push is the push experiment's ([`super::experiments::push_one`]): w = A·e^(−t) on
//! the first disturbance channel, through J_dᵀ only (no D₂ w in the sensors); the linear
//! prediction is [`crate::artifact::reference::simulate_with`] with the same w and no
//! feedthrough, its δq the q-rows of N r.

use nalgebra::DVector;
use rayon::prelude::*;

use super::experiments::{Context, ExperimentOptions, PushReport};
use super::SimError;
use crate::artifact::StoredDesign;
use crate::dynamics::RobotPlant;

/// Samples between two recorded points (10 ms at 1 kHz: a 10 s run is 1 001 points).
pub(crate) const TRACE_EVERY: usize = 10;

/// ‖q ⊖ q₀‖∞ (rad or m) of one push, nonlinear and linear, every [`TRACE_EVERY`] samples.
#[derive(Debug, Clone, PartialEq)]
pub struct PushTrace {
    /// The disturbance channel pushed and A of w = A·e^(−t) (the spec's units).
    pub disturbance: String,
    pub amplitude: f64,
    /// Times (s) and the two deviations there.
    pub t: Vec<f64>,
    pub nonlinear: Vec<f64>,
    pub linear: Vec<f64>,
    /// Whether the nonlinear run ended without a fall (it stops at the fall).
    pub completed: bool,
    /// Per ground contact of the plant: its name, μ, and at each time of `t` its normal
    /// force (N) and abs f_t / f_n.
    pub contacts: Vec<ContactTrace>,
}

/// One foot's forces during a traced push.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactTrace {
    pub name: String,
    pub friction: f64,
    pub normal: Vec<f64>,
    pub friction_ratio: Vec<f64>,
}

/// The amplitudes of the plot: a tenth of the push limit, half of it, and the limit (when
/// nothing recovered, the same fractions of the smallest amplitude that failed).
pub fn trace_amplitudes(push: &PushReport) -> Vec<f64> {
    let top = if push.limit > 0.0 && push.limit.is_finite() {
        push.limit
    } else {
        push.fails.unwrap_or(0.0)
    };
    if !(top > 0.0 && top.is_finite()) {
        return Vec::new();
    }
    vec![0.1 * top, 0.5 * top, top]
}

/// One trace per amplitude on the job's `plant` (cloned per run), in parallel (each run is
/// independent and deterministic).
///
/// # Errors
/// When the design does not fit the plant.
pub fn push_traces(
    plant: &RobotPlant<'_>,
    design: &StoredDesign,
    opts: &ExperimentOptions,
    amplitudes: &[f64],
) -> Result<Vec<PushTrace>, SimError> {
    if design.disturbance_names.is_empty() {
        return Ok(Vec::new());
    }
    let ctx = Context::new(plant, design, opts);
    amplitudes.par_iter().map(|&a| one(&ctx, a)).collect()
}

fn one(ctx: &Context<'_>, a: f64) -> Result<PushTrace, SimError> {
    let d = ctx.design;
    let model = ctx.model;
    let plant = ctx.plant();
    let mut s = super::Scenario::at_rest(
        DVector::from_column_slice(&d.q0),
        model.nv,
        d.disturbance_names.len(),
        ctx.opts.push_duration,
    );
    s.abort_deviation = ctx.opts.abort_deviation;
    s.push[0] = a;
    s.feedthrough = false;
    s.record_every = TRACE_EVERY;
    let r = ctx.run(&plant, &s)?;
    let mut w = vec![0.0; d.disturbance_names.len()];
    w[0] = a;
    let lin = crate::artifact::reference::simulate_with(d, &w, r.samples, false);
    let nv = model.nv;
    let n = &d.model.N;
    // δq of the linear loop at sample k: r_0 = 0, r_k = lin.r[k − 1].
    let lin_dev = |k: usize| -> f64 {
        if k == 0 {
            return 0.0;
        }
        let rk = &lin.r[k - 1];
        (0..nv)
            .map(|i| n[i].iter().zip(rk).map(|(a, b)| a * b).sum::<f64>().abs())
            .fold(0.0, f64::max)
    };
    let mut out = PushTrace {
        disturbance: d.disturbance_names[0].clone(),
        amplitude: a,
        t: Vec::new(),
        nonlinear: Vec::new(),
        linear: Vec::new(),
        completed: r.failure.is_none(),
        contacts: plant
            .contacts
            .iter()
            .enumerate()
            .map(|(i, c)| ContactTrace {
                name: c.name.clone(),
                friction: c.friction,
                normal: r.contact_trace.iter().map(|s| s[i].0).collect(),
                friction_ratio: r.contact_trace.iter().map(|s| s[i].1).collect(),
            })
            .collect(),
    };
    for (k, dev) in r.deviation.iter().enumerate().step_by(TRACE_EVERY) {
        out.t.push(k as f64 * r.dt);
        out.nonlinear.push(*dev);
        out.linear.push(lin_dev(k));
    }
    Ok(out)
}
