//! Model error: masses and inertias scaled (all links or the chosen ones), the controller
//! unchanged; the largest relative error up and down that the loop still holds.

use super::{bracket_both_runs, Context, ModelRun};
use crate::simulate::plant::scaled_model;
use crate::simulate::SimError;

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
    let r = ctx.run(&plant, &s)?;
    let stopped = stop_at_violation && r.contact_violation.is_some();
    let vmax = r.final_v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let offset = r.final_deviation();
    let bolted = r.failure.is_none() && vmax <= 1e-2 && offset <= o.model_max_offset;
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
