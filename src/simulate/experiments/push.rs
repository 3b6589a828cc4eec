//! Push recovery: w = A·e^(−t) on one channel through J_dᵀ only (a push is a force: D₂ w,
//! the design's sensor channel, is left out), the largest A that recovers.

use super::{bracket, Context, PushRun};
use crate::dynamics::RobotPlant;
use crate::simulate::SimError;

/// One push of amplitude `a` on channel `k`, on `plant` (the context's, see
/// [`Context::plant`]).
pub fn push_one(
    ctx: &Context<'_>,
    plant: &RobotPlant<'_>,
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
    let plant = ctx.plant();
    let mut runs = Vec::new();
    let (lo, hi) = bracket(o.push_initial, o.push_max, o.push_bisections, |a| {
        let r = push_one(ctx, &plant, k, a)?;
        let ok = r.recovered;
        runs.push(r);
        Ok(ok)
    })?;
    Ok((lo, hi, runs))
}
