//! Ground contacts: the spec's `contact`, `friction`, `normal` and `sole` keys (each
//! problem reported at its line), the standing forces against statics (the feet carry the
//! robot's weight and nothing else), and the verdicts of the runs and the gate on robots
//! whose feet lift, slip and tip, and on a bilateral constraint that is never judged.

use hinfgen::dynamics::{ConstrainedPlant, ContactState, RobotPlant, ViolationKind};
use hinfgen::inputs::Inputs;
use hinfgen::linearize::{linearize, LinearizeOptions};
use hinfgen::spec::{Contact, Spec, SpecErrors};
use nalgebra::{DVector, Vector3};

use super::common::root;

fn text(robot: &str) -> String {
    std::fs::read_to_string(root().join(format!("robots/{robot}.toml"))).unwrap()
}

/// The robot with its shipped spec edited by `edit`, loaded as the CLI would.
fn inputs_with(robot: &str, edit: impl Fn(String) -> String) -> Inputs {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join(format!("{robot}.toml"));
    std::fs::write(&spec, edit(text(robot))).unwrap();
    hinfgen::inputs::load(&root().join(format!("robots/{robot}.urdf")), Some(&spec))
        .unwrap_or_else(|e| panic!("{robot}: {e:?}"))
}

/// The spec's u₀ the minimum-norm holding torque (`u0 = "minimum_norm"`): what the states
/// and the gate judge below, whatever it asks of the floor (`u0 = "equilibrium"`, the
/// shipped specs', takes the torque with the most margin, tests/integration/equilibrium.rs).
fn minimum_norm(t: String) -> String {
    assert!(t.contains("u0 = \"equilibrium\""));
    t.replace("u0 = \"equilibrium\"", "u0 = \"minimum_norm\"")
}

fn spec_errors(robot: &str, edit: impl Fn(String) -> String) -> SpecErrors {
    let t = edit(text(robot));
    match Spec::from_toml("edited.toml", &t) {
        Err(e) => e,
        Ok(_) => panic!("accepted:\n{t}"),
    }
}

/// The one error of an edited spec: its line holds `on_line`, its message and help
/// contain `msg` and `help`.
fn refused(robot: &str, edit: impl Fn(String) -> String, on_line: &str, msg: &str, help: &str) {
    let t = edit(text(robot));
    let errs = spec_errors(robot, edit);
    // one problem (each contact the edit touched may report it)
    let e = errs.iter().next().unwrap();
    assert!(
        errs.iter()
            .all(|x| x.message() == e.message() || x.message().contains(msg)),
        "{errs}"
    );
    let line = t.lines().nth(e.line() - 1).unwrap_or("");
    assert!(line.contains(on_line), "line {} is {line:?}: {e}", e.line());
    assert!(e.message().contains(msg), "{}", e.message());
    let h = e.help_text().unwrap_or_default();
    assert!(h.contains(help), "help: {h}");
}

#[test]
fn each_contact_key_is_checked_where_it_is_written() {
    let no_friction = |t: String| t.replace("friction = 0.8\n", "");
    refused(
        "quadruped",
        no_friction,
        "contact = \"ground\"",
        "needs a friction coefficient",
        "friction = 0.8",
    );
    refused(
        "quadruped",
        |t| t.replace("friction = 0.8\n", "friction = -0.1\n"),
        "friction = -0.1",
        "must be a finite number > 0",
        "",
    );
    refused(
        "quadruped",
        |t| t.replacen("axes = [\"x\", \"z\"]", "axes = [\"x\"]", 1),
        "contact = \"ground\"",
        "its rows do not hold the foot along it",
        "add \"z\" to `axes`",
    );
    refused(
        "quadruped",
        |t| {
            t.replacen(
                "contact = \"ground\"",
                "contact = \"ground\"\nsole = { x = [-0.01, 0.01], y = [-0.01, 0.01] }",
                1,
            )
        },
        "sole =",
        "a pin is a point foot",
        "kind = \"weld\"",
    );
    refused(
        "quadruped",
        |t| {
            t.replacen(
                "contact = \"ground\"",
                "contact = \"bilateral\"\nfriction = 0.5",
                1,
            )
        },
        "friction = 0.5",
        "`friction` does not apply to a bilateral constraint",
        "",
    );
    // a number in quotes: the help writes it without them
    refused(
        "quadruped",
        |t| t.replace("friction = 0.8\n", "friction = \"0.8\"\n"),
        "friction = \"0.8\"",
        "found string \"0.8\", expected a number",
        "write the number without quotes: `0.8`",
    );
    refused(
        "quadruped",
        |t| t.replacen("contact = \"ground\"", "contact = \"floor\"", 1),
        "contact = \"floor\"",
        "",
        "",
    );
    refused(
        "bolt",
        |t| {
            t.replace(
                "sole = { x = [-0.0077, 0.0077], y = [-0.003, 0.003] }\n",
                "",
            )
        },
        "contact = \"ground\"",
        "needs its `sole`",
        "hinfgen check",
    );
    refused(
        "bolt",
        |t| t.replacen("x = [-0.0077, 0.0077]", "x = [0.0077, -0.0077]", 1),
        "x = [0.0077, -0.0077]",
        "min < max",
        "",
    );
}

#[test]
fn the_normal_follows_gravity_and_must_be_held() {
    let t = text("quadruped").replacen("gravity = [0, 0, -9.81]", "gravity = [0, -9.81, 0]", 1);
    let errs = match Spec::from_toml("edited.toml", &t) {
        Err(e) => e,
        Ok(_) => panic!("accepted"),
    };
    // the normal is now +y, which neither pin holds
    assert_eq!(errs.len(), 2, "{errs}");
    assert!(
        errs.iter().all(|e| e.message().contains("[0, 1, 0]")),
        "{errs}"
    );
    let spec = Spec::from_toml("q.toml", &text("quadruped")).unwrap();
    let Contact::Ground(g) = &spec.constraints[0].contact else {
        panic!("ground")
    };
    assert_eq!((g.friction, g.normal), (0.8, [0.0, 0.0, 1.0]));
}

/// (plant, q₀, u₀) of a robot's linearization.
fn standing(inputs: &Inputs) -> (RobotPlant<'_>, DVector<f64>, DVector<f64>) {
    let model = &inputs.urdf.model;
    let lin = linearize(model, &inputs.spec, &LinearizeOptions::default()).expect("linearizes");
    let plant = RobotPlant::new(model, &inputs.spec, &lin.q0).expect("plant");
    (plant, lin.q0.clone(), lin.u0.clone())
}

fn states(inputs: &Inputs) -> Vec<ContactState> {
    let (plant, q0, u0) = standing(inputs);
    let v = DVector::zeros(plant.model.nv);
    let w = DVector::zeros(plant.nw());
    plant
        .acceleration_and_contacts(&q0, &v, &u0, &w)
        .expect("forces")
        .1
}

/// Σ m_b p_b / Σ m_b from each body's link frame and its centre of mass.
fn centre_of_mass(model: &hinfgen::model::Model, q: &DVector<f64>) -> Vector3<f64> {
    let mut sum = Vector3::zeros();
    for (b, body) in model.bodies.iter().enumerate() {
        if body.mass == 0.0 {
            continue;
        }
        let frame = model
            .frames
            .iter()
            .position(|f| f.body == b && f.placement == nalgebra::Isometry3::identity())
            .expect("a link frame per body");
        let x = hinfgen::dynamics::frame_placement(model, q, frame).unwrap();
        sum += body.mass * (x * nalgebra::Point3::from(body.com)).coords;
    }
    sum / model.total_mass()
}

/// Statics: at rest the feet's forces sum to the weight, and their moment about the
/// centre of mass vanishes; an independent reading of the multipliers (the contact
/// module only maps rows to world forces, nothing here uses it).
fn weight_is_carried(robot: &str) {
    let inputs = inputs_with(robot, |t| t);
    let (plant, q0, u0) = standing(&inputs);
    let model = &inputs.urdf.model;
    let v = DVector::zeros(model.nv);
    let w = DVector::zeros(plant.nw());
    let lambda = plant.row_forces(&q0, &v, &u0, &w).unwrap();
    let mass = model.total_mass();
    let com = centre_of_mass(model, &q0);
    let (mut force, mut moment) = (Vector3::zeros(), Vector3::zeros());
    for c in &plant.contacts {
        let f = Vector3::from_fn(|i, _| c.force_rows[i].map_or(0.0, |r| lambda[r]));
        let p = hinfgen::dynamics::frame_placement(model, &q0, c.frame).unwrap()
            * nalgebra::Point3::from(c.point);
        force += f;
        moment += (p.coords - com).cross(&f);
    }
    let weight = mass * 9.81;
    eprintln!("{robot}: feet carry {force:?} for a weight of {weight} N, moment {moment:?}");
    assert!(
        (force.z - weight).abs() < 1e-6 * weight,
        "{force:?} vs {weight}"
    );
    assert!(force.x.abs() < 1e-6 * weight && force.y.abs() < 1e-6 * weight);
    assert!(moment.norm() < 1e-6 * weight, "{moment:?}");
    let st = states(&inputs);
    let normal: f64 = st.iter().map(|s| s.normal).sum();
    assert!((normal - weight).abs() < 1e-6 * weight);
}

#[test]
fn the_quadruped_s_feet_carry_its_weight() {
    weight_is_carried("quadruped");
    let st = states(&inputs_with("quadruped", |t| t));
    assert!(st.iter().all(|s| s.violation.is_none()), "{st:?}");
}

#[test]
fn solo12_s_feet_carry_its_weight_and_its_minimum_norm_u0_pushes_them_sideways() {
    weight_is_carried("solo12");
    // the minimum-norm u₀ spreads every foot at a third of its normal force (what MuJoCo
    // measured with the crate made from it: |f_t|/f_n = 0.33 at each foot)
    for s in states(&inputs_with("solo12", minimum_norm)) {
        assert!((s.friction_ratio - 0.327).abs() < 0.005, "{s:?}");
    }
    // the torque with the most margin pushes them straight down
    for s in states(&inputs_with("solo12", |t| t)) {
        assert!(s.friction_ratio < 1e-3, "{s:?}");
    }
}

#[test]
fn a_floor_without_enough_friction_makes_every_foot_slip_at_rest() {
    let edit = |t: String| t.replace("friction = 0.8", "friction = 0.3");
    let st = states(&inputs_with("solo12", |t| minimum_norm(edit(t))));
    assert!(
        st.iter().all(|s| s.violation == Some(ViolationKind::Slip)),
        "{st:?}"
    );
    // μ = 0.3 is plenty for the torque that pushes the feet straight down
    let st = states(&inputs_with("solo12", edit));
    assert!(st.iter().all(|s| s.violation.is_none()), "{st:?}");
}

#[test]
fn a_foot_the_weight_leans_away_from_lifts_off() {
    // gravity tilted backwards beyond the feet's base (g_x/g_z = 0.92 > 0.25 m / 0.52 m):
    // the weight's line passes behind the back foot, so the front one would have to pull;
    // the floor stays level (`normal`) and grips (μ = 10) so that nothing slips first
    let inputs = inputs_with("quadruped", |t| {
        minimum_norm(t)
            .replace("gravity = [0, 0, -9.81]", "gravity = [-9, 0, -9.81]")
            .replace("friction = 0.8", "friction = 10.0")
            .replace(
                "contact = \"ground\"",
                "contact = \"ground\"\nnormal = [0, 0, 1]",
            )
    });
    let st = states(&inputs);
    eprintln!("{st:?}");
    assert_eq!(st[0].violation, None, "{st:?}");
    assert_eq!(st[1].violation, Some(ViolationKind::LiftOff), "{st:?}");
    assert!(st[1].normal < 0.0);
}

#[test]
fn a_sole_too_small_for_the_standing_moment_tips() {
    // the left sole moved 2 cm forward of the pad: the standing centre of pressure (1 mm
    // behind the pad's middle) is 21 mm behind the sole's heel
    let inputs = inputs_with("bolt", |t| {
        minimum_norm(t).replacen("x = [-0.0077, 0.0077]", "x = [0.02, 0.03]", 1)
    });
    let st = states(&inputs);
    eprintln!("{st:?}");
    assert_eq!(st[0].violation, Some(ViolationKind::Tip));
    let m = st[0].cop_margin.unwrap();
    assert!(m < -0.015 && m > -0.03, "{m}");
}

#[test]
fn a_bilateral_constraint_is_never_judged() {
    // the paper arm's end effector is pinned and pulls on its pin; nothing judges it
    let inputs = hinfgen::inputs::load(&root().join("robots/three_link_paper.urdf"), None).unwrap();
    let (plant, q0, u0) = standing(&inputs);
    assert!(plant.contacts.is_empty());
    let v = DVector::zeros(plant.model.nv);
    let lambda = plant
        .row_forces(&q0, &v, &u0, &DVector::zeros(plant.nw()))
        .unwrap();
    assert!(lambda.iter().any(|l| *l < 0.0), "the pin pulls: {lambda}");
    let d = hinfgen::config::load_design(&root().join("generated/three_link_paper/design.json"))
        .unwrap();
    let sim = d.simulation.as_ref().expect("simulated");
    let push = sim.push.as_ref().unwrap();
    assert!(sim.contacts.is_empty());
    assert_eq!(push.limit, push.bolted_limit);
    assert!(push
        .runs
        .iter()
        .all(|r| r.contact_violation.is_none() && Some(r.recovered) == r.bolted_recovered));
}

/// The main job refuses a design whose standing forces the floor cannot give, naming the
/// foot, the force and the fix, before any crate is written (and `allow_falling` lets it
/// through with the verdict as a warning).
#[test]
fn the_gate_refuses_a_stance_the_floor_cannot_hold() {
    use hinfgen::job::{JobError, Silent};
    use hinfgen::simulate::GateVerdict;
    // the quadruped's minimum-norm standing forces need abs f_t / f_n = 0.018 at the back
    // foot (the torque with the most margin needs none)
    let inputs = inputs_with("quadruped", |t| {
        minimum_norm(t).replace("friction = 0.8", "friction = 0.01")
    });
    let err = hinfgen::MainJob::new()
        .simulate(false)
        .run(&inputs, &Silent)
        .expect_err("refused");
    let JobError::Falls(f) = &err else {
        panic!("{err:?}")
    };
    let GateVerdict::FootLeavesFloor { contact } = &f.gate.verdict else {
        panic!("{:?}", f.gate.verdict)
    };
    assert_eq!(contact.violation, Some(ViolationKind::Slip));
    assert!(
        (contact.friction_ratio - 0.0178).abs() < 5e-4,
        "{contact:?}"
    );
    let text = err.to_string();
    assert!(
        text.contains("needs friction abs f_t/f_n") || text.contains("needs friction"),
        "{text}"
    );
    assert!(f.fix().contains("raise `friction`"), "{}", f.fix());
    let out = hinfgen::MainJob::new()
        .simulate(false)
        .allow_falling(true)
        .run(&inputs, &Silent)
        .expect("allowed");
    assert!(
        out.warnings.iter().any(|w| w.contains("needs friction")),
        "{:?}",
        out.warnings
    );
}

/// A push the pins hold but the floor does not: the quadruped's back foot slips at 40 N
/// (the run goes on, bolted, and recovers); at 20 N nothing leaves the floor.
#[test]
fn a_push_beyond_the_floor_limit_slips_a_foot_the_pins_hold() {
    use hinfgen::simulate::experiments::{push_one, Context};
    use hinfgen::simulate::ExperimentOptions;
    let inputs = inputs_with("quadruped", |t| t);
    let stored =
        hinfgen::codegen::StoredDesign::read(&root().join("generated/quadruped/design.json"))
            .unwrap();
    let plant =
        hinfgen::simulate::simulation_plant(&inputs.urdf.model, &inputs.spec, &stored).unwrap();
    let opts = ExperimentOptions::default();
    let ctx = Context::new(&plant, &stored, &opts);
    let slips = push_one(&ctx, &ctx.plant(), 0, 40.0, false).unwrap();
    let v = slips.contact_violation.as_ref().expect("a violation");
    assert_eq!(
        (v.contact.as_str(), v.kind),
        ("back_foot", ViolationKind::Slip)
    );
    assert!(v.t > 0.0 && v.t < 1.0, "{v:?}");
    assert_eq!(slips.bolted_recovered, Some(true));
    assert!(!slips.recovered);
    // stopped at the violation: no bolted verdict, the same violation
    let stopped = push_one(&ctx, &ctx.plant(), 0, 40.0, true).unwrap();
    assert_eq!(stopped.bolted_recovered, None);
    assert_eq!(stopped.contact_violation, slips.contact_violation);
    let holds = push_one(&ctx, &ctx.plant(), 0, 20.0, false).unwrap();
    assert!(
        holds.recovered && holds.contact_violation.is_none(),
        "{holds:?}"
    );
    let back = holds.contacts[0];
    assert!(
        back.min_normal > 0.0 && back.max_friction_ratio < 0.8,
        "{back:?}"
    );
}

/// The gate refuses a stance that lifts a foot off or tips one too, each with its kind (on
/// the minimum-norm torque: with `u0 = "equilibrium"` the linearization refuses both
/// already, `hinfgen::linearize::no_standing_torque`).
#[test]
fn the_gate_names_a_lift_off_and_a_tip() {
    use hinfgen::job::{JobError, Silent};
    use hinfgen::simulate::GateVerdict;
    let lifts = inputs_with("quadruped", |t| {
        minimum_norm(t)
            .replace("gravity = [0, 0, -9.81]", "gravity = [-9, 0, -9.81]")
            .replace("friction = 0.8", "friction = 10.0")
            .replace(
                "contact = \"ground\"",
                "contact = \"ground\"\nnormal = [0, 0, 1]",
            )
    });
    let tips = inputs_with("bolt", |t| {
        minimum_norm(t).replacen("x = [-0.0077, 0.0077]", "x = [0.02, 0.03]", 1)
    });
    for (inputs, kind, name) in [
        (lifts, ViolationKind::LiftOff, "front_foot"),
        (tips, ViolationKind::Tip, "FL_FOOT"),
    ] {
        let err = hinfgen::MainJob::new()
            .simulate(false)
            .run(&inputs, &Silent)
            .err();
        let Some(JobError::Falls(f)) = &err else {
            panic!("{name}: {err:?}")
        };
        let GateVerdict::FootLeavesFloor { contact } = &f.gate.verdict else {
            panic!("{:?}", f.gate.verdict)
        };
        assert_eq!(
            (contact.name.as_str(), contact.violation),
            (name, Some(kind))
        );
        assert!(!contact.fix().is_empty());
    }
}

/// Every shipped design.json holds the floor and the bolted figures under the keys users'
/// scripts read.
#[test]
fn every_shipped_design_has_the_floor_keys() {
    for robot in [
        "quadruped",
        "solo12",
        "bolt",
        "three_link",
        "three_link_paper",
    ] {
        let text =
            std::fs::read_to_string(root().join(format!("generated/{robot}/design.json"))).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let sim = &v["simulation"];
        for key in ["limit", "fails", "bolted_limit", "bolted_fails", "runs"] {
            assert!(
                sim["push"].get(key).is_some(),
                "{robot}: simulation.push.{key}"
            );
        }
        for key in [
            "limit_up",
            "limit_down",
            "bolted_limit_up",
            "bolted_limit_down",
        ] {
            assert!(
                sim["model_error"].get(key).is_some(),
                "{robot}: simulation.model_error.{key}"
            );
        }
        assert!(
            sim["roa"][0].get("converges").is_some()
                && sim["roa"][0].get("bolted_converges").is_some()
        );
        assert!(sim["push"]["runs"]
            .as_array()
            .unwrap()
            .iter()
            .all(|r| r.get("contact_violation").is_some()));
        let contacts = sim["contacts"].as_array().expect("simulation.contacts");
        let ground = !matches!(robot, "three_link" | "three_link_paper");
        assert_eq!(!contacts.is_empty(), ground, "{robot}");
        for c in contacts {
            for key in ["name", "kind", "friction", "rest", "at_push_limit"] {
                assert!(c.get(key).is_some(), "{robot}: contacts[].{key}");
            }
            for key in ["normal", "friction_ratio", "cop_margin"] {
                assert!(c["rest"].get(key).is_some(), "{robot}: rest.{key}");
            }
            for key in ["min_normal", "max_friction_ratio", "min_cop_margin"] {
                assert!(
                    c["at_push_limit"].get(key).is_some(),
                    "{robot}: at_push_limit.{key}"
                );
            }
        }
        if !ground {
            assert_eq!(sim["push"]["limit"], sim["push"]["bolted_limit"], "{robot}");
        }
    }
}
