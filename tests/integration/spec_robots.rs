//! The robot specs in `robots/` parse and check against their URDFs, with the values the
//! paper's examples need.
use std::f64::consts::PI;

use hinfgen::model::{JointKind, Model};
use hinfgen::spec::*;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

fn load(name: &str) -> (Model, CheckedSpec) {
    let dir = format!("{}/robots", env!("CARGO_MANIFEST_DIR"));
    let urdf = std::fs::read_to_string(format!("{dir}/{name}.urdf")).unwrap();
    let model = Model::from_urdf(&urdf_rs::read_from_string(&urdf).unwrap()).unwrap();
    let file = format!("robots/{name}.toml");
    let text = std::fs::read_to_string(format!("{dir}/{name}.toml")).unwrap();
    let spec = Spec::from_toml(&file, &text).unwrap_or_else(|e| panic!("{e}"));
    let checked = spec.check(&model).unwrap_or_else(|e| panic!("{e}"));
    (model, checked)
}

/// World placement of a frame at configuration q (1-DoF joints only).
fn frame_pose(model: &Model, q: &[f64], frame: &str) -> Isometry3<f64> {
    let mut body = vec![Isometry3::identity(); model.bodies.len()];
    for j in &model.joints {
        let x = q[j.idx_q];
        let motion = match &j.kind {
            JointKind::Revolute { axis } => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(axis, x),
            ),
            JointKind::Prismatic { axis } => Isometry3::from_parts(
                Translation3::from(axis.into_inner() * x),
                UnitQuaternion::identity(),
            ),
            other => panic!("not a 1-DoF joint: {other:?}"),
        };
        body[j.body] = body[j.parent] * j.origin * motion;
    }
    let f = &model.frames[model.frame_index(frame).unwrap()];
    body[f.body] * f.placement
}

fn three_link_common(name: &str) -> (Model, CheckedSpec) {
    let (model, c) = load(name);
    let s = &c.spec;
    assert_eq!(s.gravity, [0.0, 0.0, -9.8]);
    assert_eq!(s.actuated_names(), ["joint1"]);
    assert_eq!(c.actuated, [0]);
    assert_eq!(c.q0, [PI / 4.0, -2.0 * PI / 3.0, 0.7 * PI]);
    assert_eq!(c.v0, [0.0; 3]);
    let tip = model.frame_index("tip").unwrap();
    assert_eq!(
        c.constraints,
        [ResolvedConstraint::Pin {
            frame: tip,
            point: [0.0; 3],
            axes: vec![Axis::Y, Axis::Z],
            target: None
        }]
    );
    assert_eq!(c.constraint_rows(), 2);
    // C = [I₃ 0; 0 0 0 1 1 0], D₂ = 0.01·1₄ₓ₁.
    let rows: Vec<Vec<(usize, f64)>> = c
        .sensors
        .iter()
        .map(|s| match &s.measurement {
            ResolvedMeasurement::Linear(t) => t
                .iter()
                .map(|t| (t.state_index(3), t.coefficient))
                .collect(),
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(
        rows,
        [
            vec![(0, 1.0)],
            vec![(1, 1.0)],
            vec![(2, 1.0)],
            vec![(3, 1.0), (4, 1.0)]
        ]
    );
    assert!(c.sensors.iter().all(|s| s.noise == [0.01]));
    let link2 = model.frame_index("link2").unwrap();
    assert_eq!(
        c.disturbances,
        [ResolvedDisturbance::Force {
            frame: link2,
            point: ForcePoint::CenterOfMass,
            direction: [0.0, 0.0, 1.0]
        }]
    );
    assert!(c.notes.is_empty(), "{:?}", c.notes);
    // The pinned tip at q₀ is where docs/method.md §8 says: (y, z) ≈ (−0.2592, 0.7976).
    let p = frame_pose(&model, &c.q0, "tip").translation.vector;
    assert!(
        (p.y + 0.2592).abs() < 1e-4 && (p.z - 0.7976).abs() < 1e-4,
        "{p}"
    );
    (model, c)
}

#[test]
fn three_link_paper_spec() {
    let (_, c) = three_link_common("three_link_paper");
    // The shipped crate holds the arm at its equilibrium torque (the paper's u0 = "zero"
    // lets it fall: tests/fixtures/specs/three_link_paper_u0_zero.toml).
    assert_eq!(c.spec.operating_point.u0, InputPoint::Equilibrium);
    assert_eq!(c.spec.linearization.method, LinearizationMethod::Paper);
    // The paper's z = 1ᵀr + 1ᵀe.
    let s = &c.spec;
    assert_eq!(s.output.c1, ActiveOutput::Block(Block::Ones));
    assert_eq!(s.output.c2, Block::Ones);
    assert_eq!(s.output.d3, Block::Zero);
    assert_eq!(s.output.rows(), 1);
}

#[test]
fn three_link_spec() {
    let (_, c) = three_link_common("three_link");
    assert_eq!(c.spec.operating_point.u0, InputPoint::Equilibrium);
    assert_eq!(c.spec.linearization.method, LinearizationMethod::Central);
    assert_eq!(
        c.spec.synthesis,
        Synthesis {
            max_gain_kr: Some(5000.0),
            max_gain_l: Some(50.0),
            min_decay_rate: 1.0,
            min_decay_rate_given: true,
            ..Synthesis::default()
        }
    );
    // z = 100·δq₁ and 0.001·u (issue 15: a physical output, the effort weighted), and the
    // motor's constant load estimated.
    let s = &c.spec;
    assert!(
        matches!(&s.output.c1, ActiveOutput::Weights(rows) if rows.len() == 1
            && rows[0].len() == 1 && rows[0][0].coordinate == "joint1"
            && rows[0][0].coefficient == 100.0),
        "{:?}",
        s.output.c1
    );
    assert_eq!(s.output.c2, Block::Zero);
    assert_eq!(c.output_effort, [0.001]);
    assert_eq!(c.loads.len(), 1);
    assert_eq!(c.spec.codegen, Codegen::default());
}

#[test]
fn quadruped_spec() {
    let (model, c) = load("quadruped");
    let s = &c.spec;
    assert_eq!(s.gravity, [0.0, 0.0, -9.81]);
    let names = model.coordinate_names();
    let idx = |n: &str| names.iter().position(|x| x == n).unwrap();
    let legs = ["back_hip", "back_knee", "front_hip", "front_knee"];
    assert_eq!(c.actuated, legs.map(idx));
    assert_eq!(c.constraint_rows(), 4);
    assert_eq!(c.sensors.len(), 10);
    assert_eq!(c.disturbances.len(), 1);
    assert_eq!(s.operating_point.u0, InputPoint::Equilibrium);
    assert_eq!(c.q0[idx("base_pitch")], 0.0);
    assert_eq!(c.q0[idx("base_x")], 0.0);
    for (leg, hip, knee) in [
        ("back_foot", "back_hip", "back_knee"),
        ("front_foot", "front_hip", "front_knee"),
    ] {
        assert_eq!(c.q0[idx(hip)], -PI / 6.0);
        assert_eq!(c.q0[idx(knee)], PI / 3.0);
        let foot = frame_pose(&model, &c.q0, leg).translation.vector;
        assert!(foot.z.abs() < 1e-12, "{leg} at {foot}");
    }
    let body = model.frame_index("body").unwrap();
    assert_eq!(
        c.disturbances,
        [ResolvedDisturbance::Force {
            frame: body,
            point: ForcePoint::CenterOfMass,
            direction: [1.0, 0.0, 0.0]
        }]
    );
    // The IMU rows: body pitch and pitch rate.
    let pitch = idx("base_pitch");
    let imu: Vec<_> = c.sensors[8..]
        .iter()
        .map(|s| match &s.measurement {
            ResolvedMeasurement::Linear(t) => t[0].state_index(model.nv),
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(imu, [pitch, model.nv + pitch]);
}

#[test]
fn docs_show_the_robot_specs_verbatim() {
    let root = env!("CARGO_MANIFEST_DIR");
    let doc = std::fs::read_to_string(format!("{root}/docs/spec.md")).unwrap();
    for name in ["three_link_paper", "quadruped"] {
        let text = std::fs::read_to_string(format!("{root}/robots/{name}.toml")).unwrap();
        assert!(
            doc.contains(&format!("```toml\n{text}```")),
            "docs/spec.md is stale for {name}"
        );
    }
    // Every top-level key is documented.
    for key in TOP_LEVEL_KEYS {
        assert!(
            doc.contains(&format!("`{key}`")) || doc.contains(&format!("[{key}]")),
            "{key}"
        );
    }
}

#[test]
fn doc_example_orientation_sensor_checks() {
    let (model, c) = load("quadruped");
    let mut text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/quadruped.toml"
    ))
    .unwrap();
    text.push_str("\n[[sensor]]\nname = \"imu_pitch\"\nkind = \"orientation\"\nframe = \"body\"\naxis = \"y\"\nnoise = 0.01\n");
    let checked = Spec::from_toml("q.toml", &text)
        .unwrap()
        .check(&model)
        .unwrap();
    let body = model.frame_index("body").unwrap();
    assert_eq!(checked.sensors.len(), c.sensors.len() + 1);
    assert_eq!(
        checked.sensors.last().unwrap().measurement,
        ResolvedMeasurement::Orientation {
            frame: body,
            axis: Axis::Y
        }
    );
}
