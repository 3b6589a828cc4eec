//! Contact offsets: each constraint row's target moved, the robot started at rest on the
//! moved manifold.

use nalgebra::DVector;

use super::{Context, OffsetEntry};
use crate::dynamics::{self, Row};
use crate::simulate::SimError;

/// Constraint row `row`'s target moved by `delta`; the robot starts at rest on the moved
/// manifold (Gauss–Newton from q₀). `None` for a mimic row (a relation, not a contact).
pub fn offset_one(
    ctx: &Context<'_>,
    row: usize,
    delta: f64,
) -> Result<Option<OffsetEntry>, SimError> {
    let mut plant = ctx.plant();
    if matches!(plant.rows[row], Row::Mimic { .. }) {
        return Ok(None);
    }
    plant.offset_row(row, delta);
    let name = plant.row_names[row].clone();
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
            contact_violation: None,
        }));
    };
    let s = ctx.scenario(q, ctx.opts.offset_duration);
    let r = ctx.run(&plant, &s)?;
    let qf = DVector::from_column_slice(&r.final_q);
    let dq = dynamics::difference(ctx.model, &ctx.q0, &qf)
        .map(|d| d.as_slice().to_vec())
        .unwrap_or_default();
    let vmax = r.final_v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    Ok(Some(OffsetEntry {
        row: name,
        offset: delta,
        settled: r.failure.is_none() && vmax <= 1e-3 && r.contact_violation.is_none(),
        contact_violation: r.contact_violation.clone(),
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
