//! Push recovery: w = A·e^(−t) on one channel through J_dᵀ only (a push is a force: D₂ w,
//! the design's sensor channel, is left out), the largest A that recovers, with the feet on
//! the floor and with them bolted.

use super::{bracket_both_runs, Context, PushRun};
use crate::dynamics::RobotPlant;
use crate::simulate::run::EarlyStop;
use crate::simulate::SimError;

/// One push of amplitude `a` on channel `k`, on `plant` (the context's, see
/// [`Context::plant`]); with `stop_at_violation` it ends at its first contact violation
/// (and has no bolted verdict).
pub fn push_one(
    ctx: &Context<'_>,
    plant: &RobotPlant<'_>,
    k: usize,
    a: f64,
    stop_at_violation: bool,
) -> Result<PushRun, SimError> {
    let mut s = ctx.scenario(ctx.q0.clone(), ctx.opts.push_duration);
    s.push[k] = a;
    s.feedthrough = false;
    s.stop_at_violation = stop_at_violation;
    // recovered: back within 2 % of the peak, the band settle_s is measured on
    s.early_stop = Some(EarlyStop::PeakFraction(0.02));
    let r = ctx.run(plant, &s)?;
    let bolted = r.failure.is_none() && r.final_deviation() <= 0.02 * r.peak_deviation;
    let stopped = stop_at_violation && r.contact_violation.is_some();
    Ok(PushRun {
        disturbance: ctx.design.disturbance_names[k].clone(),
        amplitude: a,
        recovered: bolted && r.contact_violation.is_none(),
        bolted_recovered: (!stopped).then_some(bolted),
        settle_s: r.settling_time(),
        contact_violation: r.contact_violation,
        contacts: r.contacts,
        peak: r.peak_deviation,
        peak_torque: r.peak_torque,
        limit_hit: r.limit_hit,
    })
}

/// The largest amplitude that recovered and the smallest that failed, on the floor and
/// with the feet bolted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelLimits {
    pub floor: (f64, Option<f64>),
    pub bolted: (f64, Option<f64>),
}

/// Push recovery on channel `k`: bisections for the largest amplitude that recovers (both
/// verdicts from the same runs).
pub fn push_channel(
    ctx: &Context<'_>,
    k: usize,
) -> Result<(ChannelLimits, Vec<PushRun>), SimError> {
    let o = ctx.opts;
    let plant = ctx.plant();
    let ((floor, bolted), runs) = bracket_both_runs(
        ctx,
        o.push_initial,
        o.push_max,
        o.push_bisections,
        |a, stop| push_one(ctx, &plant, k, a, stop),
        |r| (r.bolted_recovered, r.recovered),
    )?;
    Ok((ChannelLimits { floor, bolted }, runs))
}
