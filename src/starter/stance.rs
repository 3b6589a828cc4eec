//! The standing posture `hinfgen init` writes for a legged robot on a floating base.
//!
//! A URDF's zero configuration is rarely a stance: legs straight (a singular posture:
//! no joint moves the foot along the leg) or feet far from under the hips (the weight
//! outside the feet, so no torque holds it). What the shipped robots taught is a
//! posture with the knees bent well away from both the straight leg and the joint
//! limits, each foot under its hip, the centre of mass over the middle of the feet and
//! the base level at the height that puts every foot on z = 0. This module finds one
//! by inverse kinematics, leg by leg, and reports how far it is from every limit and
//! from singularity, so that the spec's comment can say so.

use nalgebra::{DMatrix, DVector, Vector3};

use crate::dynamics::{frame_id, DynamicsError, Workspace};
use crate::model::{JointKind, Model};

/// How deep each foot goes below its hip pitch joint, as a fraction of the leg's reach
/// (hip pitch → knee → foot), in the order tried: 0.75 bends a two-segment leg's knee
/// by about 83°, as the shipped solo12 (92°) and bolt; the others are fallbacks when a
/// joint limit does not let the first one through.
const DEPTHS: [f64; 4] = [0.75, 0.85, 0.65, 0.95];

/// The smallest distance to a joint limit an accepted posture keeps, as a fraction of
/// the joint's range.
pub(crate) const LIMIT_MARGIN: f64 = 0.05;

/// The smallest singular value of a leg's foot Jacobian an accepted posture keeps, as
/// a fraction of the leg's reach (m/rad): below it the leg is nearly straight (or
/// folded), and a foot force direction is held by no motor.
pub(crate) const SINGULAR_FRACTION: f64 = 0.1;

/// One leg of the stance.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LegStance {
    /// The foot link.
    pub foot: String,
    /// The knee: the leg's last joint about the lateral axis, when it has one.
    pub knee: Option<String>,
    /// The knee's angle (rad).
    pub knee_angle: f64,
    /// The smallest distance of the leg's joints to their limits, as a fraction of
    /// each joint's range (1 when none has limits).
    pub limit_margin: f64,
    /// The smallest singular value of the foot's linear Jacobian over the leg's joints
    /// over the leg's reach (dimensionless; 0 is a singular posture).
    pub singular_margin: f64,
}

/// A standing posture.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Stance {
    /// The configuration (base at x = y = 0, level, at `height`).
    pub q: DVector<f64>,
    /// The base height that puts every foot on z = 0 (m).
    pub height: f64,
    /// Each foot's depth below its hip as a fraction of the leg's reach.
    pub depth: f64,
    pub legs: Vec<LegStance>,
    /// Horizontal distance from the centre of mass to the middle of the feet (m).
    pub com_offset: f64,
    /// Whether the feet touch the floor on one line (two point feet): the robot can then
    /// turn about it as a rigid body with every joint still, a motion no motor resists.
    pub line_support: bool,
}

/// A leg: the 1-DoF joints from the base to the foot.
struct Leg {
    foot: String,
    frame: usize,
    /// Model joint indices, base first.
    joints: Vec<usize>,
    /// Index into `joints` of the knee and of the hip pitch joint before it.
    knee: Option<usize>,
    hip_pitch: Option<usize>,
    /// Hip pitch → knee → foot length (m), or the whole chain's without a pitch joint.
    reach: f64,
}

/// A joint's range, when it has finite limits.
fn range(model: &Model, j: usize) -> Option<(f64, f64)> {
    let l = &model.joints[j].limits;
    match (l.lower, l.upper) {
        (Some(a), Some(b)) if a.is_finite() && b.is_finite() && b > a => Some((a, b)),
        _ => None,
    }
}

/// The posture of a robot whose root is a free flyer standing on `feet`: see the
/// module. `start` supplies the joints the stance does not set (and the guess).
///
/// # Errors
/// A kinematics failure, or no posture within the limits for some foot (the message
/// names the foot).
pub(crate) fn stance(
    model: &Model,
    feet: &[String],
    start: &DVector<f64>,
) -> Result<Result<Stance, String>, DynamicsError> {
    let mut ws = Workspace::new(model)?;
    let mut q = start.clone();
    // the base at the origin, level
    if matches!(
        model.joints.first().map(|j| &j.kind),
        Some(JointKind::Floating)
    ) {
        for k in 0..6 {
            q[k] = 0.0;
        }
        q[6] = 1.0;
    }
    ws.forward_kinematics(model, &q)?;
    let mut legs = Vec::new();
    for f in feet {
        legs.push(leg(model, &ws, f)?);
    }
    if legs.iter().any(|l| l.joints.is_empty()) {
        return Ok(Err("a foot moves with no joint of its own".into()));
    }
    let mut last_failure = String::new();
    for depth in DEPTHS {
        match place(model, &mut ws, &legs, &q, depth)? {
            Ok(s) => return Ok(Ok(s)),
            Err(e) => last_failure = e,
        }
    }
    Ok(Err(last_failure))
}

fn leg(model: &Model, ws: &Workspace, foot: &str) -> Result<Leg, DynamicsError> {
    let frame = frame_id(model, foot)?;
    let mut joints = Vec::new();
    let mut j = model.bodies[model.frames[frame].body].parent_joint;
    while let Some(k) = j {
        let jt = &model.joints[k];
        if jt.kind.nv() == 1 && !model.mimics.iter().any(|m| m.joint == k) {
            joints.push(k);
        }
        j = model.bodies[jt.parent].parent_joint;
    }
    joints.reverse();
    // joints about the lateral (y) axis: the sagittal ones that bend the leg
    let pitch: Vec<usize> = (0..joints.len())
        .filter(|&i| {
            let jt = &model.joints[joints[i]];
            match &jt.kind {
                JointKind::Revolute { axis } => ws
                    .body_placement(jt.body)
                    .is_ok_and(|p| (p.rotation * axis.into_inner()).y.abs() > 0.9),
                _ => false,
            }
        })
        .collect();
    let (hip_pitch, knee) = match pitch.as_slice() {
        [.., h, k] => (Some(*h), Some(*k)),
        _ => (None, None),
    };
    let origin = |i: usize| {
        ws.body_placement(model.joints[joints[i]].body)
            .map(|p| p.translation.vector)
    };
    let foot_p = ws.frame_point(model, frame, &Vector3::zeros())?;
    let first = hip_pitch.unwrap_or(0);
    let mut reach = 0.0;
    let mut prev = if joints.is_empty() {
        foot_p
    } else {
        origin(first)?
    };
    for i in first + 1..joints.len() {
        let p = origin(i)?;
        reach += (p - prev).norm();
        prev = p;
    }
    reach += (foot_p - prev).norm();
    Ok(Leg {
        foot: foot.to_string(),
        frame,
        joints,
        knee,
        hip_pitch,
        reach,
    })
}

/// Every leg's foot placed `depth`·reach below its hip pitch joint, the feet centred
/// under the centre of mass.
fn place(
    model: &Model,
    ws: &mut Workspace,
    legs: &[Leg],
    start: &DVector<f64>,
    depth: f64,
) -> Result<Result<Stance, String>, DynamicsError> {
    ws.forward_kinematics(model, start)?;
    let hip = |ws: &Workspace, l: &Leg| -> Result<Vector3<f64>, DynamicsError> {
        let i = l.hip_pitch.unwrap_or(0);
        Ok(ws
            .body_placement(model.joints[l.joints[i]].body)?
            .translation
            .vector)
    };
    let reach = legs.iter().map(|l| l.reach).fold(f64::INFINITY, f64::min);
    let mut z = f64::INFINITY;
    let mut targets = Vec::new();
    for l in legs {
        let h = hip(ws, l)?;
        let f = ws.frame_point(model, l.frame, &Vector3::zeros())?;
        z = z.min(h.z);
        // under the hip, at the foot's own lateral offset
        targets.push(Vector3::new(h.x, f.y, 0.0));
    }
    let z = z - depth * reach;
    for t in &mut targets {
        t.z = z;
    }
    let mut q = start.clone();
    // each leg from the candidate bends: of those clear of the limits and of
    // singularity, the one whose knee points backward (so that every leg bends the same
    // way, as most quadrupeds and bipeds stand), else the clearest
    for (l, t) in legs.iter().zip(&targets) {
        let mut best: Option<((bool, bool, f64), DVector<f64>)> = None;
        for guess in guesses(model, l, &q) {
            let Some(sol) = solve(model, ws, l, &guess, t)? else {
                continue;
            };
            let (margin, sing) = margins(model, ws, l, &sol)?;
            let score = (margin / LIMIT_MARGIN).min(sing / SINGULAR_FRACTION);
            let key = (score >= 1.0, knee_backward(model, ws, l, t)?, score);
            if best.as_ref().is_none_or(|(k, _)| key > *k) {
                best = Some((key, sol));
            }
        }
        match best {
            Some((_, sol)) => q = sol,
            None => {
                return Ok(Err(format!(
                    "no posture within the joint limits puts `{}` {:.3} m below its hip",
                    l.foot,
                    depth * reach
                )))
            }
        }
    }
    // the centre of mass over the middle of the feet: shift the feet, solve again
    let mut com_offset = f64::INFINITY;
    for _ in 0..6 {
        ws.forward_kinematics(model, &q)?;
        let c = com(model, ws)?;
        let mid = targets.iter().fold(Vector3::zeros(), |a, t| a + t) / targets.len() as f64;
        let d = Vector3::new(c.x - mid.x, c.y - mid.y, 0.0);
        com_offset = d.norm();
        if com_offset < 1e-5 * reach {
            break;
        }
        for t in &mut targets {
            *t += d;
        }
        for (l, t) in legs.iter().zip(&targets) {
            match solve(model, ws, l, &q, t)? {
                Some(sol) => q = sol,
                None => {
                    return Ok(Err(format!(
                        "`{}` cannot reach under the centre of mass within its joint limits",
                        l.foot
                    )))
                }
            }
        }
    }
    let mut out = Vec::new();
    for l in legs {
        let (limit_margin, singular_margin) = margins(model, ws, l, &q)?;
        if limit_margin < LIMIT_MARGIN || singular_margin < SINGULAR_FRACTION {
            return Ok(Err(format!(
                "`{}`'s posture is {:.0} % of a range from a joint limit and {:.2} of its reach from singular",
                l.foot,
                100.0 * limit_margin,
                singular_margin
            )));
        }
        let knee = l.knee.map(|k| l.joints[k]);
        out.push(LegStance {
            foot: l.foot.clone(),
            knee: knee.map(|k| model.joints[k].name.clone()),
            knee_angle: knee.map_or(0.0, |k| q[model.joints[k].idx_q]),
            limit_margin,
            singular_margin,
        });
    }
    // rounding noise of the solve (a hip at 1e-15 rad) is a joint at 0
    for l in legs {
        for &j in &l.joints {
            let i = model.joints[j].idx_q;
            if q[i].abs() < 1e-9 {
                q[i] = 0.0;
            }
        }
    }
    // lift the base so the feet stand on z = 0
    let height = -z;
    q[2] += height;
    Ok(Ok(Stance {
        q,
        height,
        depth,
        legs: out,
        com_offset,
        line_support: on_a_line(&targets),
    }))
}

/// Whether the knee (at the last kinematics pass, which [`margins`] left at the
/// candidate) lies behind the line from the hip to the foot target.
fn knee_backward(
    model: &Model,
    ws: &Workspace,
    l: &Leg,
    target: &Vector3<f64>,
) -> Result<bool, DynamicsError> {
    let (Some(k), Some(h)) = (l.knee, l.hip_pitch) else {
        return Ok(false);
    };
    let at = |i: usize| {
        ws.body_placement(model.joints[l.joints[i]].body)
            .map(|p| p.translation.vector)
    };
    let (knee, hip) = (at(k)?, at(h)?);
    Ok(knee.x < 0.5 * (hip.x + target.x))
}

/// Starting guesses of a leg's joints: the knee bent either way (as its limits allow)
/// with the hip pitch at minus half of it, so the foot starts near under the hip.
fn guesses(model: &Model, l: &Leg, q: &DVector<f64>) -> Vec<DVector<f64>> {
    let (Some(k), Some(h)) = (l.knee, l.hip_pitch) else {
        return vec![q.clone()];
    };
    let (kj, hj) = (l.joints[k], l.joints[h]);
    let inside = |j: usize, x: f64| range(model, j).is_none_or(|(a, b)| a < x && x < b);
    let mut out = Vec::new();
    for bend in [1.2, -1.2] {
        let mut g = q.clone();
        let knee = if inside(kj, bend) {
            bend
        } else {
            match range(model, kj) {
                // the bend's side of the range, or skip it
                Some((a, b)) if (bend > 0.0) == (a + b > 0.0) => 0.5 * (a + b),
                _ => continue,
            }
        };
        g[model.joints[kj].idx_q] = knee;
        let hp = -0.5 * knee;
        if inside(hj, hp) {
            g[model.joints[hj].idx_q] = hp;
        }
        out.push(g);
    }
    if out.is_empty() {
        out.push(q.clone());
    }
    out
}

/// Damped least squares on the leg's joints, within their limits (kept
/// [`LIMIT_MARGIN`]/2 inside): the configuration whose foot is at `target`, or `None`.
fn solve(
    model: &Model,
    ws: &mut Workspace,
    l: &Leg,
    start: &DVector<f64>,
    target: &Vector3<f64>,
) -> Result<Option<DVector<f64>>, DynamicsError> {
    let mut q = start.clone();
    let cols: Vec<usize> = l.joints.iter().map(|&j| model.joints[j].idx_v).collect();
    let lambda = 1e-3 * l.reach;
    for _ in 0..300 {
        ws.forward_kinematics(model, &q)?;
        let e = target - ws.frame_point(model, l.frame, &Vector3::zeros())?;
        if e.norm() < 1e-10 * l.reach.max(1e-3) {
            return Ok(Some(q));
        }
        let jf = ws.frame_jacobian_linear(model, l.frame, &Vector3::zeros())?;
        let j = DMatrix::from_fn(3, cols.len(), |r, c| jf[(r, cols[c])]);
        let jjt = &j * j.transpose() + DMatrix::identity(3, 3) * lambda * lambda;
        let Some(y) = jjt
            .cholesky()
            .map(|c| c.solve(&DMatrix::from_column_slice(3, 1, e.as_slice())))
        else {
            return Ok(None);
        };
        let mut dq = j.transpose() * y;
        let big = dq.amax();
        if big > 0.2 {
            dq *= 0.2 / big;
        }
        for (c, &jt) in l.joints.iter().enumerate() {
            let i = model.joints[jt].idx_q;
            let mut x = q[i] + dq[c];
            if let Some((a, b)) = range(model, jt) {
                let m = 0.5 * LIMIT_MARGIN * (b - a);
                x = x.clamp(a + m, b - m);
            }
            q[i] = x;
        }
    }
    Ok(None)
}

/// The leg's smallest limit margin (fraction of range) and its foot Jacobian's
/// smallest singular value over its reach, at `q`.
fn margins(
    model: &Model,
    ws: &mut Workspace,
    l: &Leg,
    q: &DVector<f64>,
) -> Result<(f64, f64), DynamicsError> {
    ws.forward_kinematics(model, q)?;
    let limit = l
        .joints
        .iter()
        .filter_map(|&j| {
            range(model, j).map(|(a, b)| {
                let x = q[model.joints[j].idx_q];
                ((x - a).min(b - x) / (b - a)).max(0.0)
            })
        })
        .fold(1.0, f64::min);
    let jf = ws.frame_jacobian_linear(model, l.frame, &Vector3::zeros())?;
    let cols: Vec<usize> = l.joints.iter().map(|&j| model.joints[j].idx_v).collect();
    let j = DMatrix::from_fn(3, cols.len(), |r, c| jf[(r, cols[c])]);
    // a leg of fewer than three joints moves its foot in fewer directions: its smallest
    // singular value among those it has
    let sv = j.singular_values();
    let n = cols.len().min(3);
    let sing = sv.iter().copied().take(n).fold(f64::INFINITY, f64::min) / l.reach.max(1e-9);
    Ok((limit, sing))
}

/// Whether the floor points lie on one line (in the floor's plane).
fn on_a_line(points: &[Vector3<f64>]) -> bool {
    if points.len() <= 2 {
        return true;
    }
    let d = DMatrix::from_fn(2, points.len() - 1, |r, c| points[c + 1][r] - points[0][r]);
    let sv = d.singular_values();
    let (big, small) = (sv.max(), sv.min());
    big == 0.0 || small < 1e-3 * big
}

/// The world centre of mass at the last kinematics pass.
fn com(model: &Model, ws: &Workspace) -> Result<Vector3<f64>, DynamicsError> {
    let mut m = 0.0;
    let mut c = Vector3::zeros();
    for (i, b) in model.bodies.iter().enumerate() {
        let p = ws.body_placement(i)? * nalgebra::Point3::from(b.com);
        c += b.mass * p.coords;
        m += b.mass;
    }
    Ok(if m > 0.0 { c / m } else { c })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Base;

    fn solo12() -> (Model, Vec<String>) {
        let text = include_str!("../../robots/solo12.urdf");
        let loaded = crate::urdf::load_str("solo12.urdf", text)
            .and_then(|u| u.with_base(Base::Floating))
            .unwrap();
        let feet = super::super::foot_links(&loaded);
        (loaded.model, feet)
    }

    /// The posture found puts every foot on z = 0 under the centre of mass, with the
    /// knees bent, inside the limits and away from singularity (checked by forward
    /// kinematics here, not by the solver's own numbers).
    #[test]
    fn solo12_stands_on_its_feet_with_bent_knees() {
        let (model, feet) = solo12();
        let s = stance(&model, &feet, &model.neutral()).unwrap().unwrap();
        let mut ws = Workspace::new(&model).unwrap();
        ws.forward_kinematics(&model, &s.q).unwrap();
        let mut mid = Vector3::zeros();
        for f in &feet {
            let p = ws
                .frame_point(&model, frame_id(&model, f).unwrap(), &Vector3::zeros())
                .unwrap();
            assert!(p.z.abs() < 1e-9, "{f} at z = {}", p.z);
            mid += p / feet.len() as f64;
        }
        let c = com(&model, &ws).unwrap();
        assert!((c.x - mid.x).hypot(c.y - mid.y) < 1e-4, "{c} vs {mid}");
        assert!(s.height > 0.15 && s.height < 0.35, "{}", s.height);
        assert!(!s.line_support);
        for l in &s.legs {
            assert!(l.knee_angle.abs() > 0.8, "{l:?}");
            assert!(l.singular_margin >= SINGULAR_FRACTION, "{l:?}");
            assert!(l.limit_margin >= LIMIT_MARGIN, "{l:?}");
        }
    }

    #[test]
    fn two_point_feet_stand_on_a_line() {
        let pts = |v: &[[f64; 2]]| -> Vec<Vector3<f64>> {
            v.iter().map(|p| Vector3::new(p[0], p[1], 0.0)).collect()
        };
        assert!(on_a_line(&pts(&[[0.0, 0.1], [0.0, -0.1]])));
        assert!(on_a_line(&pts(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]])));
        assert!(!on_a_line(&pts(&[[0.2, 0.1], [0.2, -0.1], [-0.2, 0.1]])));
    }
}
