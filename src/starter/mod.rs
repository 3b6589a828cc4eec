//! A robot as a new user first meets it: the model summary `hinfgen check URDF` prints
//! without a spec, and the commented starter spec `hinfgen init URDF` writes.
//!
//! Both only read the loaded URDF and its model; the starter spec's one computed number
//! (the base height that puts the feet on z = 0) comes from the dynamics' kinematics.

use std::fmt::Write;

use crate::dynamics::DynamicsError;
use crate::model::{Base, JointKind, Model, ROOT_JOINT};
use crate::present::num;
use crate::urdf::LoadedUrdf;

mod spec;
mod stance;

pub use spec::{starter_spec, StarterError};

/// Leaf links (no child joint) whose names say they are feet, toes, soles or (a humanoid's
/// last leg link, g1's `left_ankle_roll_link`) ankles, in file order: the candidate point
/// contacts of a legged robot.
pub(crate) fn foot_links(loaded: &LoadedUrdf) -> Vec<String> {
    let robot = &loaded.robot;
    robot
        .links
        .iter()
        .filter(|l| !robot.joints.iter().any(|j| j.parent.link == l.name))
        .filter(|l| {
            let n = l.name.to_lowercase();
            ["foot", "toe", "sole", "ankle"]
                .iter()
                .any(|k| n.contains(k))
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

#[cfg(test)]
mod tests {
    /// Feet are found by the leaf's name: a humanoid's last leg link (`ankle`, as on g1),
    /// a `sole`, a `foot` or a `toe`; a hand is not one.
    #[test]
    fn a_humanoids_ankle_leaf_is_a_foot() {
        let link = |n: &str| {
            format!(
                "<link name=\"{n}\"><inertial><mass value=\"1\"/>\
                 <inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/>\
                 </inertial></link>"
            )
        };
        let joint = |p: &str, c: &str| {
            format!(
                "<joint name=\"{c}_joint\" type=\"revolute\"><parent link=\"{p}\"/><child link=\"{c}\"/>\
                 <axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/></joint>"
            )
        };
        let leaves = [
            "left_ankle_roll_link",
            "right_sole",
            "rear_toe",
            "left_rubber_hand",
        ];
        let mut text = format!("<robot name=\"h\">{}", link("pelvis"));
        for l in leaves {
            text += &link(l);
            text += &joint("pelvis", l);
        }
        text += "</robot>";
        let loaded = crate::urdf::load_str("h.urdf", &text).expect("loads");
        assert_eq!(
            super::foot_links(&loaded),
            ["left_ankle_roll_link", "right_sole", "rear_toe"]
        );
    }
}
