//! Model error: masses and inertias scaled (all links or the chosen ones), the controller
//! unchanged; the largest relative error up and down that the loop still holds.

use super::{bracket_both_runs, Context, ModelRun};
use crate::simulate::certify::Certificate;
use crate::simulate::plant::scaled_model;
use crate::simulate::{EarlyStop, SimError};

/// A final offset at most this (rad or m) is reported as 0: a held run's last digits
/// depend on how its slowest mode has decayed by the end (round-off, on the quadruped),
/// which only the full run gives, and a run certified at rest is known to end below it.
pub const OFFSET_RESOLUTION: f64 = 1e-6;
/// The largest ‖v‖∞ at the end (rad/s or m/s) of a run that holds.
const REST_SPEED: f64 = 1e-2;

/// One model-error run at mass/inertia scale `scale`: the job's plant on the scaled model
/// ([`crate::dynamics::RobotPlant::on_model`]); with `stop_at_violation` it ends at its
/// first contact violation (and has no bolted verdict).
pub fn model_one(
    ctx: &Context<'_>,
    scale: f64,
    stop_at_violation: bool,
) -> Result<ModelRun, SimError> {
    let o = ctx.opts;
    let m = scaled_model(ctx.model, scale, &o.model_links)?;
    let plant = ctx.plant_on(&m)?;
    let mut s = ctx.scenario(ctx.q0.clone(), o.model_duration);
    s.stop_at_violation = stop_at_violation;
    // certified on the scaled plant's own loop: it rests at its own fixed point
    let certificate = if o.early_stop {
        Certificate::at_rest(ctx.design, &plant, &o.sim, OFFSET_RESOLUTION)
    } else {
        None
    };
    s.early_stop = Some(EarlyStop::AtRest {
        offset: OFFSET_RESOLUTION,
        speed: REST_SPEED,
    });
    let r = ctx.run_certified(&plant, &s, certificate.as_ref())?;
    let stopped = stop_at_violation && r.contact_violation.is_some();
    // a certified stop: ‖q ⊖ q₀‖∞ ≤ OFFSET_RESOLUTION and ‖v‖∞ ≤ REST_SPEED at the end
    let settled = r.certified_at.is_some();
    let vmax = r.final_v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let offset = match r.final_deviation() {
        _ if settled => 0.0,
        d if d <= OFFSET_RESOLUTION => 0.0,
        d => d,
    };
    let at_rest = settled || vmax <= REST_SPEED;
    let bolted = r.failure.is_none() && at_rest && offset <= o.model_max_offset;
    Ok(ModelRun {
        scale,
        held: bolted && r.contact_violation.is_none(),
        bolted_held: (!stopped).then_some(bolted),
        contact_violation: r.contact_violation,
        offset,
        peak_torque: r.peak_torque,
        limit_hit: r.limit_hit,
    })
}

/// Model error in one direction (`up`: scale 1 + e, else 1 − e): the largest error held
/// on the floor and with the feet bolted, and every run.
pub fn model_direction(
    ctx: &Context<'_>,
    up: bool,
) -> Result<((f64, f64), Vec<ModelRun>), SimError> {
    let o = ctx.opts;
    let max = if up { o.model_max_up } else { o.model_max_down };
    let ((floor, bolted), runs) = bracket_both_runs(
        ctx,
        0.1_f64.min(max),
        max,
        o.model_bisections,
        |e, stop| model_one(ctx, if up { 1.0 + e } else { 1.0 - e }, stop),
        |r| (r.bolted_held, r.held),
    )?;
    Ok(((floor.0, bolted.0), runs))
}
