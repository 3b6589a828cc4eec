//! Every key of the format parses into the documented values.
use hinfgen::model::Model;
use hinfgen::spec::*;

const FULL: &str = r#"
gravity = ["0", 0, "-9.81"]
actuated = ["joint1", "joint2"]

[[constraint]]
name = "loop"
kind = "tie"
link = "link1"
point = [0, 0, 0.5]
other_link = "tip"
axes = ["y"]
target = [0, 0, 0]

[[constraint]]
name = "lock3"
kind = "joint"
joint = "joint3"
target = "pi/2"

[operating_point]
q = { joint1 = 0.1 }
v = { joint2 = "-0.5" }

[[sensor]]
name = "rate"
kind = "angular_rate"
frame = "link3"
axis = "x"
noise = [0.1, 0.2]

[[sensor]]
name = "s"
row = { "q.joint1" = 2, "v.joint3" = "1/2" }

[[disturbance]]
name = "f"
kind = "force"
link = "link2"
point = [0, 0, 0.25]
direction = [0, 1, 0]

[[disturbance]]
name = "tau3"
kind = "joint"
joint = "joint3"

[output]
weights = [{ "q.joint1" = 1.0 }, { "v.joint2" = 0.5 }]
C2 = "zero"
D3 = [[0, 1], [1, 0]]

[linearization]
method = "exact"
static_states = "full"
rank_tolerance = 1e-9

[synthesis]
search = "grid"
solver = "structured"
kappa_step = 0.01
epsilon = [1e-4, 0.5]
max_gain_kr = 100
max_gain_l = 1000
margin = 0

[codegen]
sample_rate_hz = 500
saturate = false
crate_name = "arm_ctrl"
scalar = "f32"
"#;

#[test]
fn every_key() {
    let urdf = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/three_link.urdf"
    ))
    .unwrap();
    let model = Model::from_urdf(&urdf_rs::read_from_string(&urdf).unwrap()).unwrap();
    let spec = Spec::from_toml("full.toml", FULL).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(spec.gravity, [0.0, 0.0, -9.81]);
    assert_eq!(spec.constraints.len(), 2);
    match &spec.constraint("lock3").unwrap().kind {
        ConstraintKind::Joint { joint, target } => {
            assert_eq!(joint.as_str(), "joint3");
            assert_eq!(*target, Some(std::f64::consts::FRAC_PI_2));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(spec.operating_point.v_of("joint2"), Some(-0.5));
    assert_eq!(spec.operating_point.u0, InputPoint::Equilibrium);
    assert_eq!(spec.output.rows(), 2);
    assert_eq!(spec.linearization.method, LinearizationMethod::Exact);
    assert_eq!(spec.linearization.static_states, StaticStates::Full);
    assert_eq!(spec.linearization.rank_tolerance, Some(1e-9));
    assert_eq!(
        spec.synthesis,
        Synthesis {
            search: Search::Grid,
            kappa_step: 0.01,
            epsilon: [1e-4, 0.5],
            max_gain_kr: Some(100.0),
            max_gain_l: Some(1000.0),
            margin: Some(0.0),
            min_decay_rate: 0.0,
            min_decay_rate_given: false,
            tune: hinfgen::spec::Tune::Off,
            solver: hinfgen::spec::Solver::Structured,
        }
    );
    let checked = spec.check(&model).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        hinfgen::design::DesignOptions::from_spec(&checked)
            .solve
            .solver,
        hinfgen::spec::Solver::Structured
    );
    assert_eq!(
        spec.codegen,
        Codegen {
            sample_rate_hz: 500.0,
            saturate: false,
            crate_name: Some("arm_ctrl".into()),
            scalar: hinfgen::spec::Scalar::F32,
        }
    );
    let c = spec.check(&model).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(c.constraint_rows(), 2);
    assert_eq!(c.q0, [0.1, 0.0, 0.0]);
    assert_eq!(c.v0, [0.0, -0.5, 0.0]);
    let tip = model.frame_index("tip").unwrap();
    let link1 = model.frame_index("link1").unwrap();
    assert_eq!(
        c.constraints[0],
        ResolvedConstraint::Tie {
            frame: link1,
            point: [0.0, 0.0, 0.5],
            other_frame: tip,
            other_point: [0.0; 3],
            axes: vec![Axis::Y],
            target: Some([0.0; 3]),
        }
    );
    assert_eq!(
        c.constraints[1],
        ResolvedConstraint::Joint {
            v_index: 2,
            target: Some(std::f64::consts::FRAC_PI_2)
        }
    );
    assert_eq!(c.sensors[0].noise, [0.1, 0.2]);
    assert_eq!(c.sensors[1].noise, [0.0, 0.0], "absent noise is a zero row");
    assert_eq!(
        c.sensors[1].measurement,
        ResolvedMeasurement::Linear(vec![
            StateTerm {
                part: StatePart::Position,
                index: 0,
                coefficient: 2.0
            },
            StateTerm {
                part: StatePart::Velocity,
                index: 2,
                coefficient: 0.5
            },
        ])
    );
    assert_eq!(c.disturbances[1], ResolvedDisturbance::Joint { v_index: 2 });
    let w = c.output_weights.as_ref().unwrap();
    assert_eq!(
        w[1],
        [StateTerm {
            part: StatePart::Velocity,
            index: 1,
            coefficient: 0.5
        }]
    );
}

#[test]
fn model_sized_checks() {
    let urdf = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/three_link.urdf"
    ))
    .unwrap();
    let model = Model::from_urdf(&urdf_rs::read_from_string(&urdf).unwrap()).unwrap();
    // C₂'s width depends on the static-state model and the reductions: the linearization
    // stage checks it. A user basis needs 2·nv rows, known here.
    let text = FULL.replace(
        "[linearization]",
        "[linearization]\nstatic_basis = [[1, 0], [0, 1]]",
    );
    let e = Spec::from_toml("full.toml", &text)
        .unwrap()
        .check(&model)
        .unwrap_err();
    assert_eq!(e.len(), 1, "{e}");
    assert!(
        e.to_string()
            .contains("`static_basis` has 2 rows but n = 2·nv = 6"),
        "{e}"
    );
    let text = FULL.replace(
        "crate_name = \"arm_ctrl\"",
        "crate_name = \"arm_ctrl\"\n[extra]\n",
    );
    let e = Spec::from_toml("full.toml", &text).unwrap_err();
    assert!(
        e.to_string().contains("unknown top-level key `extra`"),
        "{e}"
    );
}

/// A missing `[[sensor]]` section is reported whatever the other errors say (it was once
/// suppressed when any message mentioned "sensor"), and a present section whose entries
/// all fail is not reported missing as well.
#[test]
fn missing_sections_are_decided_by_presence_not_by_message_text() {
    let base = "gravity = [0, 0, -9.81]\nactuated = [\"j\"]\n";
    let no_sensor = format!(
        "{base}[[disturbance]]\nname = \"sensor_noise\"\nkind = \"force\"\nlink = \"a\"\ndirection = [1, 0, 0]\n\
         [[disturbance]]\nname = \"sensor_noise\"\nkind = \"force\"\nlink = \"a\"\ndirection = [1, 0, 0]\n"
    );
    let errs = Spec::from_toml("s.toml", &no_sensor).expect_err("no sensors");
    let text = errs.to_string();
    assert!(
        text.contains("two disturbances are named `sensor_noise`"),
        "{text}"
    );
    assert!(text.contains("the spec has no `[[sensor]]`"), "{text}");

    let bad_sensor = format!(
        "{base}[[sensor]]\nname = \"s\"\nrow = 3\n\n[[disturbance]]\nname = \"d\"\nkind = \"force\"\nlink = \"a\"\ndirection = [1, 0, 0]\n"
    );
    let errs = Spec::from_toml("s.toml", &bad_sensor).expect_err("bad sensor");
    let text = errs.to_string();
    assert!(!text.contains("the spec has no `[[sensor]]`"), "{text}");
}
