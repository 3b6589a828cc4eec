//! A robot as a new user first meets it: the model summary `hinfgen check URDF` prints
//! without a spec, and the commented starter spec `hinfgen init URDF` writes.
//!
//! Both only read the loaded URDF and its model; the starter spec's one computed number
//! (the base height that puts the feet on z = 0) comes from the dynamics' kinematics.

use std::fmt::Write;

use nalgebra::Vector3;

use crate::dynamics::{DynamicsError, Workspace};
use crate::model::{Base, JointKind, Model, ROOT_JOINT};
use crate::present::num;
use crate::urdf::LoadedUrdf;

/// Leaf links (no child joint) whose names say they are feet or toes, in file order:
/// the candidate point contacts of a legged robot.
pub(crate) fn foot_links(loaded: &LoadedUrdf) -> Vec<String> {
    let robot = &loaded.robot;
    robot
        .links
        .iter()
        .filter(|l| !robot.joints.iter().any(|j| j.parent.link == l.name))
        .filter(|l| {
            let n = l.name.to_lowercase();
            n.contains("foot") || n.contains("toe")
        })
        .map(|l| l.name.clone())
        .collect()
}

/// Leaf links in file order.
fn leaf_links(loaded: &LoadedUrdf) -> Vec<String> {
    let robot = &loaded.robot;
    robot
        .links
        .iter()
        .filter(|l| !robot.joints.iter().any(|j| j.parent.link == l.name))
        .map(|l| l.name.clone())
        .collect()
}

fn kind_name(k: &JointKind) -> &'static str {
    match k {
        JointKind::Revolute { .. } => "revolute",
        JointKind::Prismatic { .. } => "prismatic",
        JointKind::Planar { .. } => "planar",
        JointKind::Floating => "floating",
    }
}

fn urdf_kind_name(t: &urdf_rs::JointType) -> &'static str {
    match t {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}

/// The model summary of `hinfgen check URDF` without a spec: links with masses and the
/// tree, joints with kind, limits and effort, the frames that look like feet, and the
/// names a spec can use for the model of `base`.
pub fn summary(loaded: &LoadedUrdf, base: Base) -> String {
    let model = &loaded.model;
    let robot = &loaded.robot;
    let mut s = String::new();
    let fixed = robot
        .joints
        .iter()
        .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Fixed))
        .count();
    let _ = writeln!(
        s,
        "robot `{}` ({}), base {}",
        model.name,
        loaded.name(),
        base.name()
    );
    let _ = writeln!(
        s,
        "  {} links, {} movable joints, {} fixed joints, {} degrees of freedom (nq = {}), total mass {} kg",
        robot.links.len(),
        model.joints.len(),
        fixed,
        model.nv,
        model.nq,
        num(model.total_mass())
    );
    let _ = writeln!(s, "tree (link, mass kg; joint, kind):");
    let root = model.frames.first().map_or("", |f| f.name.as_str());
    if base == Base::Floating {
        let _ = writeln!(s, "  world");
        let _ = writeln!(
            s,
            "  └ {ROOT_JOINT} (floating, added by base = \"floating\")"
        );
    }
    // Depth-first with an explicit stack: deep chains must not overflow the call stack.
    let mut stack = vec![(root.to_string(), usize::from(base == Base::Floating), None)];
    while let Some((link, depth, via)) = stack.pop() {
        let indent = "  ".repeat(depth + 1);
        if let Some(j) = via {
            let joint: &urdf_rs::Joint = &robot.joints[j];
            let _ = writeln!(
                s,
                "{indent}└ {} ({})",
                joint.name,
                urdf_kind_name(&joint.joint_type)
            );
        }
        let mass = robot
            .links
            .iter()
            .find(|l| l.name == link)
            .map_or(0.0, |l| l.inertial.mass.value);
        let pad = if via.is_some() { "  " } else { "" };
        let _ = writeln!(s, "{indent}{pad}{link} {}", num(mass));
        for (j, joint) in robot.joints.iter().enumerate().rev() {
            if joint.parent.link == link {
                stack.push((joint.child.link.clone(), depth + 1, Some(j)));
            }
        }
    }
    let _ = writeln!(s, "movable joints:");
    for j in &model.joints {
        let lim = match (j.limits.lower, j.limits.upper) {
            (Some(a), Some(b)) => format!(" limits [{}, {}]", num(a), num(b)),
            _ => String::new(),
        };
        let effort = j
            .limits
            .effort
            .map_or(String::new(), |e| format!(" effort {}", num(e)));
        let damping = if j.damping != 0.0 {
            format!(" damping {}", num(j.damping))
        } else {
            String::new()
        };
        let line = format!(
            "  {:<20} {:<9}{lim}{effort}{damping}",
            j.name,
            kind_name(&j.kind)
        );
        let _ = writeln!(s, "{}", line.trim_end());
    }
    for m in &model.mimics {
        let _ = writeln!(
            s,
            "  mimic: {} = {}·{} + {}",
            model.joints[m.joint].name,
            num(m.multiplier),
            model.joints[m.source].name,
            num(m.offset)
        );
    }
    let feet = foot_links(loaded);
    let _ = writeln!(
        s,
        "frames that look like feet (leaf links named foot/toe): {}",
        if feet.is_empty() {
            "none".to_string()
        } else {
            feet.join(", ")
        }
    );
    let _ = writeln!(s, "names a spec can use:");
    let _ = writeln!(
        s,
        "  coordinates (actuated, `joint` constraints and disturbances, q./v. in sensor rows and weights): {}",
        model.coordinate_names().join(", ")
    );
    let _ = writeln!(
        s,
        "  [operating_point] q: {}",
        operating_point_names(model).join(", ")
    );
    let links: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let _ = writeln!(
        s,
        "  links (constraints, IMU sensors, forces): {}",
        links.join(", ")
    );
    if base == Base::Fixed {
        let _ = writeln!(
            s,
            "  (a legged robot: `hinfgen check {} --base floating` lists the names with a free-flyer root)",
            loaded.name()
        );
    }
    let _ = writeln!(
        s,
        "no spec: `hinfgen init {}{}` writes a starting one",
        loaded.name(),
        if base == Base::Floating {
            " --base floating"
        } else {
            ""
        }
    );
    s
}

/// The names `[operating_point] q` takes: 1-DoF joints by name, planar `.x .y .theta`,
/// floating `.x .y .z` and `.roll .pitch .yaw` (or `.qx … .qw`).
fn operating_point_names(model: &Model) -> Vec<String> {
    let mut out = Vec::new();
    for j in &model.joints {
        match j.kind {
            JointKind::Floating => {
                for s in ["x", "y", "z", "roll", "pitch", "yaw"] {
                    out.push(format!("{}.{s}", j.name));
                }
                out.push(format!("(or {0}.qx … {0}.qw)", j.name));
            }
            _ => {
                for s in j.kind.q_suffixes() {
                    out.push(if s.is_empty() {
                        j.name.clone()
                    } else {
                        format!("{}.{s}", j.name)
                    });
                }
            }
        }
    }
    out
}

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

/// The commented starter spec `hinfgen init` writes for `loaded` (whose model already
/// has the root of `base`): every movable 1-DoF joint with an effort limit actuated (all
/// of them when none has one; mimicking joints follow their source), the URDF's joints
/// at 0 (or mid-range when 0 is outside their limits), encoders on every actuated
/// joint, on a floating base an IMU on the root link, the feet pinned and the base at
/// the height that puts the lowest foot on z = 0, one push and bounded gains.
pub fn starter_spec(loaded: &LoadedUrdf, base: Base) -> Result<String, DynamicsError> {
    let model = &loaded.model;
    let mimicking: Vec<usize> = model.mimics.iter().map(|m| m.joint).collect();
    let one_dof: Vec<usize> = (0..model.joints.len())
        .filter(|&j| model.joints[j].kind.nv() == 1 && !mimicking.contains(&j))
        .collect();
    let with_effort: Vec<usize> = one_dof
        .iter()
        .copied()
        .filter(|&j| model.joints[j].limits.effort.is_some())
        .collect();
    let (actuated, actuated_note) = if with_effort.is_empty() {
        (
            one_dof.clone(),
            "no joint has a URDF effort limit, so every movable joint is listed",
        )
    } else {
        (
            with_effort.clone(),
            "every movable joint with a URDF effort limit (u in this order)",
        )
    };
    let names: Vec<String> = actuated
        .iter()
        .map(|&j| model.joints[j].name.clone())
        .collect();
    let feet = foot_links(loaded);
    let root_link = model
        .frames
        .first()
        .map_or(String::new(), |f| f.name.clone());

    // q₀: joints at 0, or mid-range when 0 is outside their limits.
    let mut q = model.neutral();
    let mut op: Vec<(String, f64)> = Vec::new();
    for &j in &one_dof {
        let joint = &model.joints[j];
        if let (Some(lo), Some(hi)) = (joint.limits.lower, joint.limits.upper) {
            if !(lo..=hi).contains(&0.0) {
                let mid = 0.5 * (lo + hi);
                q[joint.idx_q] = mid;
                op.push((joint.name.clone(), mid));
            }
        }
    }
    let floating = base == Base::Floating;
    let mut height = None;
    if floating && !feet.is_empty() {
        let mut ws = Workspace::new(model)?;
        ws.forward_kinematics(model, &q)?;
        let mut lowest = f64::INFINITY;
        for f in &feet {
            let id = crate::dynamics::frame_id(model, f)?;
            lowest = lowest.min(ws.frame_point(model, id, &Vector3::zeros())?.z);
        }
        let z = -lowest;
        q[2] = z;
        height = Some(z);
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
        "# Every key is documented in docs/spec.md. Check it with `hinfgen check URDF --spec THIS`,\n\
         # then `hinfgen linearize` shows what the sensors see before a design is attempted."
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
    if floating && !feet.is_empty() {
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

    if floating && !feet.is_empty() {
        let _ = writeln!(
            s,
            "# Each foot (a leaf link named foot/toe) held where it is at the operating point, in x, y, z,\n\
             # standing on the ground: the floor pushes it, never pulls, and holds a sideways force only\n\
             # up to friction·(normal force) (`contact = \"ground\"`; a true grip would be \"bilateral\")."
        );
        for f in &feet {
            let _ = writeln!(s, "[[constraint]]");
            let _ = writeln!(s, "name = {}", toml_str(f));
            let _ = writeln!(s, "kind = \"pin\"");
            let _ = writeln!(s, "link = {}", toml_str(f));
            let _ = writeln!(s, "axes = [\"x\", \"y\", \"z\"]");
            let _ = writeln!(s, "contact = \"ground\"");
            let _ = writeln!(s);
        }
    } else {
        let leaves = leaf_links(loaded);
        let example = feet
            .first()
            .or(leaves.last())
            .cloned()
            .unwrap_or_else(|| root_link.clone());
        let _ = writeln!(
            s,
            "# Constraints hold points or coordinates (none yet). For example, `{example}` held in the world:\n\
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

    let _ = writeln!(s, "[operating_point]");
    let mut entries: Vec<String> = Vec::new();
    if let Some(z) = height {
        let _ = writeln!(
            s,
            "# The base at the height that puts the lowest foot on z = 0, level (the identity orientation)."
        );
        entries.push(format!(
            "{} = {}",
            toml_str(&format!("{ROOT_JOINT}.z")),
            toml_num(z)
        ));
    }
    if !op.is_empty() {
        let _ = writeln!(
            s,
            "# Joints at 0, except those whose URDF limits exclude 0 (mid-range)."
        );
    } else {
        let _ = writeln!(s, "# Every joint at 0 (the URDF's zero configuration).");
    }
    for (n, x) in &op {
        entries.push(format!("{} = {}", toml_str(n), toml_num(*x)));
    }
    if entries.is_empty() {
        let _ = writeln!(s, "q = {{}}");
    } else {
        let _ = writeln!(s, "q = {{ {} }}", entries.join(", "));
    }
    let _ = writeln!(s, "u0 = \"equilibrium\"");
    let _ = writeln!(s);

    let _ = writeln!(s, "# Encoders: the angle of every actuated joint.");
    for n in &names {
        let _ = writeln!(s, "[[sensor]]");
        let _ = writeln!(s, "name = {}", toml_str(&format!("q_{n}")));
        let _ = writeln!(s, "row = {{ {} = 1.0 }}", toml_str(&format!("q.{n}")));
        let _ = writeln!(s, "noise = 0.01");
        let _ = writeln!(s);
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
                let _ = writeln!(s, "frame = {}", toml_str(&root_link));
                let _ = writeln!(s, "axis = \"{axis}\"");
                let _ = writeln!(s, "noise = 0.01");
                let _ = writeln!(s);
            }
        }
    }

    // One disturbance channel, the same table either way: a push on a floating base,
    // else a generalized force on the first actuated joint.
    let (about, name, kind, at) = if floating {
        (
            "a horizontal push on the base's centre of mass (N per unit of w)".to_string(),
            "push",
            "force",
            format!(
                "link = {}\npoint = \"com\"\ndirection = [1, 0, 0]",
                toml_str(&root_link)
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
    let _ = writeln!(s, "[output]");
    let _ = writeln!(s, "C1 = \"ones\"");
    let _ = writeln!(s, "C2 = \"ones\"");
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "# Bounded gains keep the problem well posed and the controller implementable at 1 kHz."
    );
    let _ = writeln!(s, "[synthesis]");
    let _ = writeln!(s, "max_gain_kr = 100.0");
    let _ = writeln!(s, "max_gain_l = 50.0");
    Ok(s)
}

/// What `hinfgen check URDF --spec SPEC` prints: the robot (links, joints with their
/// limits and damping, mimic relations) and the spec (constraint rows and their rank at
/// q₀, the residual ‖h(q₀)‖, actuators, sensors, disturbances, outputs, notes).
///
/// # Errors
/// When the plant cannot be built at q₀ (kinematics that fail there).
pub fn check_summary(inputs: &crate::inputs::Inputs) -> Result<String, DynamicsError> {
    use crate::dynamics::ConstrainedPlant;
    let model = &inputs.urdf.model;
    let mut out = String::new();
    let fixed = inputs
        .urdf
        .robot
        .joints
        .iter()
        .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Fixed))
        .count();
    let _ = writeln!(out, "robot `{}` ({})", model.name, inputs.urdf.name());
    let _ = writeln!(
        out,
        "  {} links, {} movable joints, {} fixed joints, {} degrees of freedom, total mass {} kg",
        inputs.urdf.robot.links.len(),
        model.joints.len(),
        fixed,
        model.nv,
        num(model.total_mass())
    );
    for j in &model.joints {
        let lim = match (j.limits.lower, j.limits.upper) {
            (Some(a), Some(b)) => format!(" limits [{}, {}]", num(a), num(b)),
            _ => String::new(),
        };
        let damping = if j.damping != 0.0 {
            format!(" damping {}", num(j.damping))
        } else {
            String::new()
        };
        let _ = writeln!(
            out,
            "    {:<20} {:<9}{lim}{damping}",
            j.name,
            kind_name(&j.kind)
        );
    }
    for m in &model.mimics {
        let _ = writeln!(
            out,
            "    mimic: {} = {}·{} + {}",
            model.joints[m.joint].name,
            num(m.multiplier),
            model.joints[m.source].name,
            num(m.offset)
        );
    }
    let spec = &inputs.spec;
    let _ = writeln!(out, "spec {}", inputs.spec_path.display());
    let q0 = nalgebra::DVector::from_vec(spec.q0.clone());
    let plant = crate::dynamics::RobotPlant::new(model, spec, &q0)?;
    let h = plant.constraint(&q0);
    let j = plant.constraint_jacobian(&q0);
    let rank =
        crate::linearize::decompose::constraint_rank(&j, spec.spec.linearization.rank_tolerance);
    let _ = writeln!(
        out,
        "  {} constraint rows ({}), rank {}",
        plant.row_names.len(),
        plant.row_names.join(", "),
        rank
    );
    let _ = writeln!(out, "  residual ‖h(q₀)‖ = {:.3e}", h.norm());
    let _ = writeln!(out, "  actuated: {}", spec.spec.actuated_names().join(", "));
    let _ = writeln!(
        out,
        "  {} sensors, {} disturbances, {} performance outputs",
        spec.sensors.len(),
        spec.disturbances.len(),
        spec.spec.output.rows()
    );
    for c in &spec.spec.constraints {
        if let Some(g) = c.contact.ground() {
            let sole = g.sole.map_or_else(String::new, |so| {
                format!(
                    ", sole x [{}, {}] y [{}, {}] m",
                    num(so.x[0]),
                    num(so.x[1]),
                    num(so.y[0]),
                    num(so.y[1])
                )
            });
            let _ = writeln!(
                out,
                "  `{}` stands on the ground: μ = {}, normal [{}, {}, {}]{sole}",
                c.name.as_str(),
                num(g.friction),
                num(g.normal[0] + 0.0),
                num(g.normal[1] + 0.0),
                num(g.normal[2] + 0.0)
            );
        }
        if let Some(link) = constraint_link(&c.kind) {
            for line in collision_lines(&inputs.urdf.robot, link) {
                let _ = writeln!(out, "    {line}");
            }
        }
    }
    for n in &spec.notes {
        let _ = writeln!(out, "  note: {n}");
    }
    Ok(out)
}

/// The link a pin or weld holds.
fn constraint_link(k: &crate::spec::ConstraintKind) -> Option<&str> {
    match k {
        crate::spec::ConstraintKind::Pin { link, .. }
        | crate::spec::ConstraintKind::Weld { link, .. } => Some(link.as_str()),
        _ => None,
    }
}

/// The collision geometry of `link` as the URDF gives it, one line each ("collision: box
/// 0.1 × 0.04 × 0.02 m at [0, 0, -0.01]"): what a user measures a foot's sole from.
fn collision_lines(robot: &urdf_rs::Robot, link: &str) -> Vec<String> {
    let Some(l) = robot.links.iter().find(|l| l.name == link) else {
        return Vec::new();
    };
    let v = |a: &urdf_rs::Vec3| format!("[{}, {}, {}]", num(a[0]), num(a[1]), num(a[2]));
    let lines: Vec<String> = l
        .collision
        .iter()
        .map(|c| {
            let shape = match &c.geometry {
                urdf_rs::Geometry::Box { size } => {
                    format!(
                        "box {} × {} × {} m",
                        num(size[0]),
                        num(size[1]),
                        num(size[2])
                    )
                }
                urdf_rs::Geometry::Sphere { radius } => {
                    format!("sphere of radius {} m", num(*radius))
                }
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    format!(
                        "cylinder of radius {} m, length {} m",
                        num(*radius),
                        num(*length)
                    )
                }
                urdf_rs::Geometry::Capsule { radius, length } => {
                    format!(
                        "capsule of radius {} m, length {} m",
                        num(*radius),
                        num(*length)
                    )
                }
                urdf_rs::Geometry::Mesh { filename, scale } => format!(
                    "mesh {filename}{} (its size is in the mesh file)",
                    scale
                        .as_ref()
                        .map_or_else(String::new, |sc| format!(" scaled {}", v(sc)))
                ),
            };
            format!(
                "collision of `{link}`: {shape} at {} rpy {}",
                v(&c.origin.xyz),
                v(&c.origin.rpy)
            )
        })
        .collect();
    if lines.is_empty() {
        vec![format!("`{link}` has no collision geometry in the URDF")]
    } else {
        lines
    }
}
