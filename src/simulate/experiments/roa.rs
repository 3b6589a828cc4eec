//! Region of attraction: per actuated and base coordinate, both signs, the largest posture
//! offset from which the loop returns to q₀.

use nalgebra::DVector;

use super::slow_modes::SlowMode;
use super::{bracket_both, Context, RoaEntry};
use crate::artifact::simulation::RoaMode;
use crate::artifact::StoredDesign;
use crate::dynamics;
use crate::model::Model;
use crate::simulate::run::EarlyStop;
use crate::simulate::SimError;
use crate::spec::{ActiveOutput, Spec};

/// The coordinates the region of attraction is probed along: the actuated ones (`actuated`,
/// velocity indices, as [`crate::dynamics::RobotPlant::actuated`]) and the base's
/// (unactuated coordinates whose joint has only unactuated joints above it), as velocity
/// indices in the model's order.
pub fn roa_coordinates(model: &Model, actuated: &[usize]) -> Vec<usize> {
    let actuated = |v: usize| actuated.contains(&v);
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
/// The tangent coordinates the performance output weighs (`[output] weights`, on a
/// position or a rate): the region of attraction's default set measures these, where a
/// fall shows first. `None` when z is given as a matrix on r (`C1 = "ones"` or explicit),
/// which weighs every coordinate: the full table then.
pub fn weighed_coordinates(spec: &Spec, model: &Model) -> Option<Vec<usize>> {
    let ActiveOutput::Weights(rows) = &spec.output.c1 else {
        return None;
    };
    let names = model.tangent_names();
    let mut out: Vec<usize> = rows
        .iter()
        .flatten()
        .filter(|t| t.coefficient != 0.0)
        .filter_map(|t| names.iter().position(|n| *n == t.coordinate))
        .collect();
    out.sort_unstable();
    out.dedup();
    Some(out)
}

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
/// from rest; it converges when ‖q ⊖ q₀‖∞ ends within 2 % of its start (a run stops early
/// as converged once it comes halfway inside that band nearly at rest, or once the sampled
/// loop certifies that it ends within the band without falling).
pub fn roa_one(ctx: &Context<'_>, c: usize, sign: f64) -> Result<RoaEntry, SimError> {
    let mut unit = DVector::zeros(ctx.model.nv);
    unit[c] = 1.0;
    let (floor, bolted) = roa_along(ctx, &unit, Some(c), sign)?;
    Ok(entry(
        ctx.model.tangent_names()[c].clone(),
        sign,
        floor,
        bolted,
        None,
    ))
}

/// Region of attraction along a slow mode's posture direction ([`SlowMode::dq`], tangent
/// to the manifold at q₀, so it is put back on it with no coordinate held).
pub fn roa_mode(ctx: &Context<'_>, mode: &SlowMode, sign: f64) -> Result<RoaEntry, SimError> {
    let (floor, bolted) = roa_along(ctx, &mode.dq, None, sign)?;
    let record = mode.record(&ctx.model.tangent_names());
    Ok(entry(mode.name.clone(), sign, floor, bolted, Some(record)))
}

type Bracket = (f64, Option<f64>);

fn entry(
    coordinate: String,
    sign: f64,
    floor: Bracket,
    bolted: Bracket,
    mode: Option<RoaMode>,
) -> RoaEntry {
    RoaEntry {
        coordinate,
        sign: if sign > 0.0 { 1 } else { -1 },
        converges: floor.0,
        fails: floor.1,
        bolted_converges: bolted.0,
        bolted_fails: bolted.1,
        mode,
    }
}

/// The bisection of offsets ±a·`direction` from rest, the posture projected on the
/// manifold with `hold` kept (floor and bolted brackets).
fn roa_along(
    ctx: &Context<'_>,
    direction: &DVector<f64>,
    hold: Option<usize>,
    sign: f64,
) -> Result<(Bracket, Bracket), SimError> {
    let o = ctx.opts;
    let model = ctx.model;
    let plant = ctx.plant();
    bracket_both(
        ctx,
        o.roa_initial,
        o.roa_max,
        o.roa_bisections,
        |a, stop| {
            let dq = direction * (sign * a);
            let Ok(q) = dynamics::integrate(model, &ctx.q0, &dq, 1.0) else {
                return Ok((Some(false), false));
            };
            let Some(q) = plant.project_position(&q, hold) else {
                return Ok((Some(false), false));
            };
            let start = dynamics::difference(model, &ctx.q0, &q)
                .map(|d| d.amax())
                .unwrap_or(f64::NAN);
            let mut s = ctx.scenario(q, o.roa_duration);
            s.abort_deviation = o.abort_deviation.max(4.0 * start);
            // Halfway inside the 2 % band and nearly at rest: the loop is in its (stable) linear
            // regime there and its slowest mode only decays further.
            s.converged_below = 0.01 * start;
            s.stop_at_violation = stop;
            s.early_stop = Some(EarlyStop::EndsWithin(0.02 * start));
            let r = ctx.run(&plant, &s)?;
            // a certified stop: the run ends within 2 % of its start, never having fallen
            let ends_within = r.certified_at.is_some() || r.final_deviation() <= 0.02 * start;
            let bolted = r.failure.is_none() && ends_within;
            let stopped = stop && r.contact_violation.is_some();
            Ok((
                (!stopped).then_some(bolted),
                bolted && r.contact_violation.is_none(),
            ))
        },
    )
}
