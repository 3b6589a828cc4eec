//! The commented starter spec `hinfgen init URDF` writes: a spec that designs as it is.
//!
//! What the shipped robots taught, written for any robot: a standing posture found by
//! [`super::stance`] (knees bent, feet under the centre of mass, base at the height that
//! puts the feet on the floor), encoders with angles and rates, an IMU on a floating
//! base, the feet as ground contacts with friction, a physical performance output (the
//! base's tilt and height, or the joints' deviations) with the feet's contact margins,
//! constant loads on the motors, a decay rate, and `tune = "auto"` so that the design
//! stage picks the decay rate and gain bounds the sample rate allows. Every choice is
//! commented with why.

use std::fmt::Write;

use nalgebra::Vector3;

use super::stance::{self, Stance};
use super::{foot_links, leaf_links};
use crate::dynamics::{DynamicsError, Workspace};
use crate::model::{Base, Model, ROOT_JOINT};
use crate::urdf::LoadedUrdf;

/// A TOML basic string.
fn toml_str(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A number as TOML reads it back exactly (shortest round trip, always with a point).
fn toml_num(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

/// A posture figure for a comment: 4 significant digits at most.
fn short(x: f64) -> String {
    crate::present::num(x)
}

/// The actuated joints (model indices) and why those.
fn actuated(model: &Model) -> (Vec<usize>, &'static str, Vec<usize>) {
    let mimicking: Vec<usize> = model.mimics.iter().map(|m| m.joint).collect();
    let one_dof: Vec<usize> = (0..model.joints.len())
        .filter(|&j| model.joints[j].kind.nv() == 1 && !mimicking.contains(&j))
        .collect();
    let with_effort: Vec<usize> = one_dof
        .iter()
        .copied()
        .filter(|&j| model.joints[j].limits.effort.is_some())
        .collect();
    if with_effort.is_empty() {
        (
            one_dof.clone(),
            "no joint has a URDF effort limit, so every movable joint is listed",
            one_dof,
        )
    } else {
        (
            with_effort,
            "every movable joint with a URDF effort limit (u in this order)",
            one_dof,
        )
    }
}

/// The posture of a robot without feet (or whose stance was not found): joints at 0,
/// or mid-range when 0 is outside their limits. Returns the joints set off 0.
fn rest_posture(model: &Model, one_dof: &[usize], q: &mut nalgebra::DVector<f64>) -> Vec<usize> {
    let mut set = Vec::new();
    for &j in one_dof {
        let joint = &model.joints[j];
        if let (Some(lo), Some(hi)) = (joint.limits.lower, joint.limits.upper) {
            if !(lo..=hi).contains(&0.0) {
                q[joint.idx_q] = 0.5 * (lo + hi);
                set.push(j);
            }
        }
    }
    set
}

/// The base height that puts the lowest foot on z = 0 (the fallback posture's).
fn lowest_foot_height(
    model: &Model,
    feet: &[String],
    q: &nalgebra::DVector<f64>,
) -> Result<f64, DynamicsError> {
    let mut ws = Workspace::new(model)?;
    ws.forward_kinematics(model, q)?;
    let mut lowest = f64::INFINITY;
    for f in feet {
        let id = crate::dynamics::frame_id(model, f)?;
        lowest = lowest.min(ws.frame_point(model, id, &Vector3::zeros())?.z);
    }
    Ok(-lowest)
}

/// The unit of the motors' constant loads: the torque of the robot's weight on a leg's
/// reach (or an arm's length) shared by the motors, as a power of ten, so that one unit
/// of a load's static state is a load the robot meets.
fn load_unit(model: &Model, n_motors: usize, reach: f64) -> f64 {
    let g = 9.81;
    let t = model.total_mass() * g * reach / n_motors.max(1) as f64;
    if t.is_finite() && t > 0.0 {
        10f64.powf(t.log10().round())
    } else {
        1.0
    }
}

/// The largest acceleration one unit of a load may give a joint (rad/s² or m/s²): a
/// load's column of A_ρ is its unit times the joint's column of M⁻¹, and columns far above
/// this made ur10 (unit 100, its third wrist joint at 1978 rad/s² per N·m: 2e5) infeasible
/// at every ε, where unit 1 (2e3) designs; solo12's shipped spec has 5.6e3.
const LOAD_RESPONSE_CAP: f64 = 1e4;

/// The largest column norm of M(q)⁻¹ over the motors' coordinates (rad/s² per N·m), on a
/// fixed base: the motor whose joint moves least mass.
fn largest_mobility(model: &Model, q: &nalgebra::DVector<f64>, names: &[String]) -> Option<f64> {
    let m = crate::dynamics::mass_matrix(model, q).ok()?;
    let inv = m.cholesky()?.inverse();
    names
        .iter()
        .filter_map(|n| model.joint_index(n).map(|j| model.joints[j].idx_v))
        .map(|i| inv.column(i).norm())
        .filter(|b| b.is_finite() && *b > 0.0)
        .reduce(f64::max)
}

/// The length from the root to the farthest leaf at the posture (m): an arm's reach.
fn reach(model: &Model, q: &nalgebra::DVector<f64>) -> Result<f64, DynamicsError> {
    let mut ws = Workspace::new(model)?;
    ws.forward_kinematics(model, q)?;
    let base = ws.body_placement(0)?.translation.vector;
    let mut r: f64 = 0.0;
    for b in 0..model.bodies.len() {
        r = r.max((ws.body_placement(b)?.translation.vector - base).norm());
    }
    Ok(r)
}

/// The starter spec for `loaded` (whose model already has the root of `base`); see the
/// module. The comments record every choice and the posture's margins.
///
/// # Errors
/// A kinematics failure at the posture.
pub fn starter_spec(loaded: &LoadedUrdf, base: Base) -> Result<String, StarterError> {
    // The model must carry the base the spec will: a fixed-base model given with
    // `Base::Floating` gets its free-flyer root here, or every posture index is shifted
    // (FR_calf_joint took the base's height on a1).
    let based;
    let loaded = if base == Base::Floating && !loaded.model.has_free_flyer_root() {
        based = loaded.clone().with_base(base)?;
        &based
    } else {
        loaded
    };
    Ok(write_spec(loaded, base)?)
}

/// Why `init` could not write a spec.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum StarterError {
    /// The posture's kinematics failed.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The free-flyer root could not be added.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Urdf(#[from] crate::urdf::UrdfErrors),
}

fn write_spec(loaded: &LoadedUrdf, base: Base) -> Result<String, DynamicsError> {
    let model = &loaded.model;
    let (actuated, actuated_note, one_dof) = actuated(model);
    let names: Vec<String> = actuated
        .iter()
        .map(|&j| model.joints[j].name.clone())
        .collect();
    let feet = foot_links(loaded);
    let root_link = model
        .frames
        .first()
        .map_or(String::new(), |f| f.name.clone());
    let floating = base == Base::Floating;
    let legged = floating && !feet.is_empty();

    let mut q = model.neutral();
    let rest_set = rest_posture(model, &one_dof, &mut q);
    let stance: Option<Result<Stance, String>> = if legged {
        Some(stance::stance(model, &feet, &q)?)
    } else {
        None
    };
    if let Some(Ok(s)) = &stance {
        q = s.q.clone();
    } else if legged {
        q[2] = lowest_foot_height(model, &feet, &q)?;
    }

    let mut s = String::new();
    let _ = writeln!(
        s,
        "# hinfgen starter spec for robot `{}` ({}), written by `hinfgen init`.",
        model.name,
        loaded.name()
    );
    let _ = writeln!(
        s,
        "# It designs as it is: `hinfgen URDF --spec THIS` runs the whole job. Every key is\n\
         # documented in docs/spec.md; `hinfgen check URDF --spec THIS` shows the model and the\n\
         # constraints at the posture."
    );
    let _ = writeln!(s);
    if floating {
        let _ = writeln!(
            s,
            "# A free-flyer root joint `{ROOT_JOINT}` between the world and `{root_link}` (Pinocchio's):\n\
             # q = ({ROOT_JOINT}.x, .y, .z, orientation), v = ({ROOT_JOINT}.vx … .wz) in the base's own axes."
        );
        let _ = writeln!(s, "base = \"floating\"");
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "gravity = [0, 0, -9.81]");
    let _ = writeln!(s);
    if legged {
        let _ = writeln!(
            s,
            "# Friction of every foot on the floor: dry rubber on concrete is about 0.8; a polished or\n\
             # wet floor much less. Every figure hinfgen reports holds only while each foot's force\n\
             # stays within it."
        );
        let _ = writeln!(s, "friction = 0.8");
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "# Actuated: {actuated_note}.");
    let list: Vec<String> = names.iter().map(|n| toml_str(n)).collect();
    let _ = writeln!(s, "actuated = [{}]", list.join(", "));
    let _ = writeln!(s);

    write_constraints(&mut s, loaded, &feet, &root_link, floating);
    if let Some(Ok(st)) = &stance {
        if st.line_support {
            let _ = writeln!(
                s,
                "# warning: these feet touch the floor at points on one line: the robot can turn about\n\
                 # warning: that line as a rigid body with every joint still, a motion no motor resists,\n\
                 # warning: so it cannot stand on them (a stick balanced on two points). Give each foot\n\
                 # warning: its sole: `kind = \"weld\"` with `sole = {{ x = [..], y = [..] }}` (the foot's\n\
                 # warning: contact area, from its collision geometry; docs/spec.md), which also resists\n\
                 # warning: tipping.\n"
            );
        }
    }
    write_posture(&mut s, model, &q, stance.as_ref(), &rest_set);
    write_sensors(&mut s, &names, floating, &root_link);
    write_disturbance(&mut s, &names, floating, &root_link);

    // loads on the motors, in a unit the robot meets
    let size = match &stance {
        Some(Ok(st)) => st.height,
        _ => reach(model, &q)?,
    };
    let weight_unit = load_unit(model, names.len(), size);
    let mobility = if floating {
        None
    } else {
        largest_mobility(model, &q, &names)
    };
    let cap = mobility.map(|b| 10f64.powf((LOAD_RESPONSE_CAP / b).log10().floor()));
    let unit = cap.map_or(weight_unit, |c| weight_unit.min(c));
    let _ = writeln!(
        s,
        "# One constant unknown torque per motor (a payload, a spring, a calibration offset),\n\
         # estimated as a static state so the controller removes it instead of leaning on it.\n\
         # Its unit, {} (N·m per unit of state), is the robot's weight times its size shared by\n\
         # the motors, rounded to a power of ten: the scale of the loads the robot meets.",
        short(unit)
    );
    if let (Some(b), true) = (mobility, unit < weight_unit) {
        let _ = writeln!(
            s,
            "# (That is {}, lowered to {}: the lightest joint accelerates {:.0} rad/s² per N·m, and a\n\
             # unit's response must stay under {:.0e} rad/s² for the solver.)",
            short(weight_unit),
            short(unit),
            b,
            LOAD_RESPONSE_CAP
        );
    }
    let _ = writeln!(s, "[loads]");
    let _ = writeln!(s, "estimate = \"actuated\"");
    let _ = writeln!(s, "unit = {}", toml_num(unit));
    let _ = writeln!(s);

    write_output(&mut s, &names, floating, legged);
    let _ = writeln!(
        s,
        "# The design stage picks the decay rate and the gain bounds itself (`tune = \"auto\"`):\n\
         # the fastest closed loop whose sampled loop at sample_rate_hz meets its certified bound\n\
         # and that holds the nonlinear robot; it reports what it chose and what stopped it.\n\
         # Write min_decay_rate, max_gain_kr or max_gain_l to fix one; tune keeps them."
    );
    let _ = writeln!(s, "[synthesis]");
    let _ = writeln!(s, "tune = \"auto\"");
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "# The controller's sample rate: the rate of the robot's control loop (1 kHz is common)."
    );
    let _ = writeln!(s, "[codegen]");
    let _ = writeln!(s, "sample_rate_hz = 1000.0");
    Ok(s)
}

fn write_constraints(
    s: &mut String,
    loaded: &LoadedUrdf,
    feet: &[String],
    root_link: &str,
    floating: bool,
) {
    if floating && !feet.is_empty() {
        let _ = writeln!(
            s,
            "# Each foot (a leaf link named foot/toe) held where it is at the operating point, in x, y, z,\n\
             # standing on the ground: the floor pushes it, never pulls, and holds a sideways force only\n\
             # up to friction·(normal force) (`contact = \"ground\"`; a true grip would be \"bilateral\").\n\
             # A flat foot is `kind = \"weld\"` with its `sole` (docs/spec.md): it also resists tipping."
        );
        for f in feet {
            let _ = writeln!(s, "[[constraint]]");
            let _ = writeln!(s, "name = {}", toml_str(f));
            let _ = writeln!(s, "kind = \"pin\"");
            let _ = writeln!(s, "link = {}", toml_str(f));
            let _ = writeln!(s, "axes = [\"x\", \"y\", \"z\"]");
            let _ = writeln!(s, "contact = \"ground\"");
            let _ = writeln!(s);
        }
        return;
    }
    let leaves = leaf_links(loaded);
    let example = feet
        .first()
        .or(leaves.last())
        .cloned()
        .unwrap_or_else(|| root_link.to_string());
    let _ = writeln!(
        s,
        "# Constraints hold points or coordinates (none here). For example, `{example}` held in the world:\n\
         # [[constraint]]\n\
         # name = {n}\n\
         # kind = \"pin\"\n\
         # link = {n}\n\
         # axes = [\"x\", \"y\", \"z\"]",
        n = toml_str(&example)
    );
    if !floating && !feet.is_empty() {
        let _ = writeln!(
            s,
            "# This robot has feet ({}): a legged robot needs `base = \"floating\"` (`hinfgen init URDF --base floating`).",
            feet.join(", ")
        );
    }
    let _ = writeln!(s);
}

fn write_posture(
    s: &mut String,
    model: &Model,
    q: &nalgebra::DVector<f64>,
    stance: Option<&Result<Stance, String>>,
    rest_set: &[usize],
) {
    let _ = writeln!(s, "[operating_point]");
    let mut entries: Vec<String> = Vec::new();
    let joint_entries = |set: &mut Vec<String>, pred: &dyn Fn(usize) -> bool| {
        for (j, joint) in model.joints.iter().enumerate() {
            if joint.kind.nv() == 1 && pred(j) {
                set.push(format!(
                    "{} = {}",
                    toml_str(&joint.name),
                    toml_num(q[joint.idx_q])
                ));
            }
        }
    };
    match stance {
        Some(Ok(st)) => {
            let knees: Vec<String> = st
                .legs
                .iter()
                .filter_map(|l| l.knee.as_ref().map(|k| format!("{k} {:.2}", l.knee_angle)))
                .collect();
            let limit = st.legs.iter().map(|l| l.limit_margin).fold(1.0, f64::min);
            let sing = st
                .legs
                .iter()
                .map(|l| l.singular_margin)
                .fold(f64::INFINITY, f64::min);
            let _ = writeln!(
                s,
                "# A standing posture found by `hinfgen init`: each foot {:.0} % of its leg's reach below\n\
                 # its hip, the feet centred under the centre of mass, the base level at {:.3} m, which\n\
                 # puts every foot on z = 0; the knees bent backward where their limits allow.\n\
                 # Every joint stays at least {:.0} % of its range from a limit (the floor is {:.0} %),\n\
                 # and each leg's foot Jacobian keeps a smallest singular value of {:.2} of its reach\n\
                 # (0 is a straight leg, a singular posture; the floor is {}).\n\
                 # Knees (rad): {}.",
                100.0 * st.depth,
                st.height,
                (100.0 * limit).min(100.0),
                100.0 * stance::LIMIT_MARGIN,
                sing,
                stance::SINGULAR_FRACTION,
                knees.join(", ")
            );
            entries.push(format!(
                "{} = {}",
                toml_str(&format!("{ROOT_JOINT}.z")),
                toml_num(st.height)
            ));
            joint_entries(&mut entries, &|j| q[model.joints[j].idx_q] != 0.0);
        }
        Some(Err(why)) => {
            let _ = writeln!(
                s,
                "# `hinfgen init` found no standing posture ({why}), so this is the URDF's zero posture\n\
                 # (mid-range where 0 is outside a joint's limits) with the lowest foot on z = 0:\n\
                 # set q so the knees are bent and the feet are under the centre of mass."
            );
            entries.push(format!(
                "{} = {}",
                toml_str(&format!("{ROOT_JOINT}.z")),
                toml_num(q[2])
            ));
            joint_entries(&mut entries, &|j| rest_set.contains(&j));
        }
        None => {
            if rest_set.is_empty() {
                let _ = writeln!(s, "# Every joint at 0 (the URDF's zero configuration).");
            } else {
                let _ = writeln!(
                    s,
                    "# Joints at 0, except those whose URDF limits exclude 0 (mid-range)."
                );
            }
            joint_entries(&mut entries, &|j| rest_set.contains(&j));
        }
    }
    if entries.is_empty() {
        let _ = writeln!(s, "q = {{}}");
    } else {
        let _ = writeln!(s, "q = {{ {} }}", entries.join(", "));
    }
    let holding = if stance.is_some() {
        "# The holding torque with the most margin at every foot (friction, normal force)."
    } else {
        "# The motor torques that hold the posture against gravity."
    };
    let _ = writeln!(s, "{holding}");
    let _ = writeln!(s, "u0 = \"equilibrium\"");
    let _ = writeln!(s);
}

fn write_sensors(s: &mut String, names: &[String], floating: bool, root_link: &str) {
    let _ = writeln!(
        s,
        "# Encoders: the angle and the rate of every actuated joint (a motor driver reports both;\n\
         # without the rates the observer must differentiate the angles, and the loop is slower)."
    );
    for (prefix, coord) in [("q", "q"), ("v", "v")] {
        for n in names {
            let _ = writeln!(s, "[[sensor]]");
            let _ = writeln!(s, "name = {}", toml_str(&format!("{prefix}_{n}")));
            let _ = writeln!(s, "row = {{ {} = 1.0 }}", toml_str(&format!("{coord}.{n}")));
            let _ = writeln!(s, "noise = 0.01");
            let _ = writeln!(s);
        }
    }
    if floating {
        let _ = writeln!(
            s,
            "# An IMU on `{root_link}`: its orientation and angular rate about the world axes."
        );
        for (kind, prefix) in [("orientation", "imu_angle"), ("angular_rate", "imu_rate")] {
            for axis in ["x", "y", "z"] {
                let _ = writeln!(s, "[[sensor]]");
                let _ = writeln!(s, "name = \"{prefix}_{axis}\"");
                let _ = writeln!(s, "kind = \"{kind}\"");
                let _ = writeln!(s, "frame = {}", toml_str(root_link));
                let _ = writeln!(s, "axis = \"{axis}\"");
                let _ = writeln!(s, "noise = 0.01");
                let _ = writeln!(s);
            }
        }
    }
}

/// One disturbance channel, the same table either way: a push on a floating base, else
/// a generalized force on the first actuated joint.
fn write_disturbance(s: &mut String, names: &[String], floating: bool, root_link: &str) {
    let (about, name, kind, at) = if floating {
        (
            "a horizontal push on the base's centre of mass (N per unit of w)".to_string(),
            "push",
            "force",
            format!(
                "link = {}\npoint = \"com\"\ndirection = [1, 0, 0]",
                toml_str(root_link)
            ),
        )
    } else {
        let first = names.first().cloned().unwrap_or_default();
        (
            format!("a generalized force on `{first}` (N·m or N per unit of w)"),
            "disturbance",
            "joint",
            format!("joint = {}", toml_str(&first)),
        )
    };
    let _ = writeln!(s, "# w: {about}.");
    let _ = writeln!(s, "[[disturbance]]");
    let _ = writeln!(s, "name = \"{name}\"");
    let _ = writeln!(s, "kind = \"{kind}\"");
    let _ = writeln!(s, "{at}");
    let _ = writeln!(s);
}

fn write_output(s: &mut String, names: &[String], floating: bool, legged: bool) {
    if floating {
        let _ = writeln!(
            s,
            "# z: the base's roll and pitch (weight 10) and height (5), what a fall starts with{}.",
            if legged {
                ", and each\n# foot's margins to lifting and slipping (`contact = 1`, docs/method.md §1d)"
            } else {
                ""
            }
        );
        let _ = writeln!(s, "[output]");
        if legged {
            let _ = writeln!(s, "contact = 1");
        }
        let _ = writeln!(s, "weights = [");
        for (c, w) in [("wx", 10), ("wy", 10), ("z", 5)] {
            let _ = writeln!(s, "  {{ \"q.{ROOT_JOINT}.{c}\" = {w} }},");
        }
        let _ = writeln!(s, "]");
    } else {
        let _ = writeln!(
            s,
            "# z: each actuated joint's deviation from the posture (rad or m), one row each."
        );
        let _ = writeln!(s, "[output]");
        let _ = writeln!(s, "weights = [");
        for n in names {
            let _ = writeln!(s, "  {{ {} = 1 }},", toml_str(&format!("q.{n}")));
        }
        let _ = writeln!(s, "]");
    }
    let _ = writeln!(
        s,
        "# The estimation error is not weighed (C2 = \"zero\"): z measures the robot, not the\n\
         # observer."
    );
    let _ = writeln!(s, "C2 = \"zero\"");
    let _ = writeln!(s);
}
