//! Issue 16: published robots as they are. Every fixture URDF loads on a fixed and a
//! floating base (placeholder inertias with their warnings, snapshotted), `hinfgen check`
//! without a spec lists the model, `hinfgen init` writes a spec `check` accepts, and a
//! mimic joint's operating point follows its source.

use std::path::{Path, PathBuf};
use std::process::Command;

use hinfgen::dynamics::{self, ConstrainedPlant, RobotPlant};
use hinfgen::model::Base;
use hinfgen::spec::Spec;
use hinfgen::urdf;
use nalgebra::DVector;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn fixture(p: &str) -> PathBuf {
    Path::new(ROOT).join("tests/fixtures").join(p)
}

fn hinfgen(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .args(args)
        .current_dir(ROOT)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Every URDF of tests/fixtures/urdf/ (the published ones and the placeholder-base one).
fn urdfs() -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(fixture("urdf"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "urdf"))
        .collect();
    out.sort();
    out
}

/// Warnings with the text only (no source excerpt), one per line.
fn warnings_of(loaded: &urdf::LoadedUrdf) -> String {
    loaded
        .warnings
        .iter()
        .map(|w| format!("{w}\n  help: {}", miette::Diagnostic::help(w).unwrap()))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn every_fixture_urdf_loads_fixed_and_floating_with_its_warnings() {
    let mut shown = String::new();
    for path in urdfs() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let rel = format!("tests/fixtures/urdf/{name}");
        let text = std::fs::read_to_string(&path).unwrap();
        let loaded = urdf::load_str(&rel, &text).unwrap_or_else(|e| panic!("{name}: {e:?}"));
        let fixed_nv = loaded.model.nv;
        let has_floating = loaded
            .model
            .joints
            .iter()
            .any(|j| matches!(j.kind, hinfgen::model::JointKind::Floating));
        shown.push_str(&format!(
            "{name}: nv {fixed_nv}\n{}\n",
            warnings_of(&loaded)
        ));
        if !has_floating {
            let floating = loaded.with_base(Base::Floating).unwrap();
            assert_eq!(floating.model.nv, fixed_nv + 6, "{name}");
            // The mass matrix is positive definite at the neutral configuration when the
            // root link carries mass (the legged robots). A massless root (an arm's
            // `world`, the flat quadruped's planar chain) lets its first joint duplicate
            // a free-flyer motion, so H is singular there, as it is in Pinocchio.
            let m = dynamics::mass_matrix(&floating.model, &floating.model.neutral()).unwrap();
            if floating.model.bodies[1].mass > 0.0 {
                assert!(m.cholesky().is_some(), "{name}: not positive definite");
            }
        }
    }
    insta::assert_snapshot!(shown);
}

#[test]
fn a_placeholder_is_negligible_and_a_real_mass_stays_an_error() {
    let loaded = urdf::load_file(fixture("urdf/placeholder_base.urdf")).unwrap();
    let texts: Vec<String> = loaded.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(texts.len(), 2, "{texts:#?}");
    assert!(
        texts[0].contains("link `base`") && texts[0].contains("keeps it as written"),
        "{}",
        texts[0]
    );
    assert!(
        texts[1].contains("link `imu`") && texts[1].contains("negative principal moments to zero"),
        "{}",
        texts[1]
    );
    // file:line of each <inertia>
    let text = std::fs::read_to_string(fixture("urdf/placeholder_base.urdf")).unwrap();
    let line_of = |needle: &str| text[..text.find(needle).unwrap()].matches('\n').count() + 1;
    assert!(
        texts[0].contains(&format!(
            "placeholder_base.urdf:{}:",
            line_of("<inertia ixx=\"0.000001\"")
        )),
        "{}",
        texts[0]
    );
    assert!(
        texts[1].contains(&format!(
            "placeholder_base.urdf:{}:",
            line_of("<inertia ixx=\"0.00000001\"")
        )),
        "{}",
        texts[1]
    );

    // Kept vs left out: the placeholders change the floating-base dynamics by about their
    // mass (1.1e-6 kg of 2.5 kg), far below anything a design resolves.
    let with = loaded.with_base(Base::Floating).unwrap().model;
    let without = urdf::load_file(fixture("urdf/solo12.urdf"))
        .unwrap()
        .with_base(Base::Floating)
        .unwrap()
        .model;
    assert!((with.total_mass() - without.total_mass() - 1.1e-6).abs() < 1e-12);
    let names = with.configuration_names();
    let mut q = with.neutral();
    for (k, n) in names.iter().enumerate().skip(7) {
        q[k] = 0.3 * ((k as f64) * 0.7).sin() + if n.ends_with("KFE") { 0.8 } else { 0.0 };
    }
    let m1 = dynamics::mass_matrix(&with, &q).unwrap();
    let m0 = dynamics::mass_matrix(&without, &q).unwrap();
    let rel = (&m1 - &m0).amax() / m0.amax();
    eprintln!("placeholder kept vs absent: max |ΔM| / max |M| = {rel:.3e}");
    assert!(rel > 0.0 && rel < 1e-5, "{rel}");
    assert!(m1.cholesky().is_some());

    // The same inertias on a link that carries real mass remain errors.
    let heavy = text.replacen("<mass value=\"0.000001\"/>", "<mass value=\"1.0\"/>", 1);
    let err = urdf::load_str("heavy.urdf", &heavy).unwrap_err();
    let shown = format!("{:?}", miette::Report::new(err));
    assert!(
        shown.contains("hinfgen::urdf::inertia_triangle") && shown.contains("link `base`"),
        "{shown}"
    );
}

#[test]
fn check_without_a_spec_lists_the_model_and_the_names() {
    let (code, out, err) = hinfgen(&[
        "check",
        "tests/fixtures/urdf/solo12.urdf",
        "--base",
        "floating",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("root_joint.vx") && out.contains("root_joint.roll"),
        "{out}"
    );
    assert!(out.contains("FL_FOOT, FR_FOOT, HL_FOOT, HR_FOOT"), "{out}");
    insta::assert_snapshot!("check_solo12_floating", out);
    let (code, out, err) = hinfgen(&["check", "tests/fixtures/urdf/ur5_robot.urdf"]);
    assert_eq!(code, 0, "{err}");
    insta::assert_snapshot!("check_ur5_fixed", out);
}

/// `init`'s spec parses, checks against the model and puts q₀ on its constraints.
fn init_round_trip(urdf: &str, base: &str, snapshot: &str) {
    let (code, spec, err) = hinfgen(&["init", urdf, "--base", base]);
    assert_eq!(code, 0, "{err}");
    insta::assert_snapshot!(snapshot, spec);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("starter.toml");
    std::fs::write(&path, &spec).unwrap();
    let (code, out, err) = hinfgen(&["check", urdf, "--spec", path.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("residual ‖h(q₀)‖ = 0.000e0"), "{out}");
    let inputs = hinfgen::inputs::load(Path::new(ROOT).join(urdf).as_path(), Some(&path)).unwrap();
    let q0 = DVector::from_vec(inputs.spec.q0.clone());
    let plant = RobotPlant::new(&inputs.urdf.model, &inputs.spec, &q0).unwrap();
    assert!(plant.constraint(&q0).norm() < 1e-12);
    // --out writes the same text and never overwrites.
    let (code, _, err) = hinfgen(&[
        "init",
        urdf,
        "--base",
        base,
        "--out",
        path.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("does not overwrite"), "{err}");
}

#[test]
fn init_writes_a_spec_check_accepts() {
    init_round_trip(
        "tests/fixtures/urdf/solo12.urdf",
        "floating",
        "init_solo12_floating",
    );
    init_round_trip(
        "tests/fixtures/urdf/ur5_robot.urdf",
        "fixed",
        "init_ur5_fixed",
    );
}

#[test]
fn solo12_starter_stands_on_its_feet() {
    let loaded = urdf::load_file(fixture("urdf/solo12.urdf"))
        .unwrap()
        .with_base(Base::Floating)
        .unwrap();
    let text = hinfgen::starter::starter_spec(&loaded, Base::Floating).unwrap();
    let spec = Spec::from_toml("starter.toml", &text).unwrap();
    let checked = spec.check(&loaded.model).unwrap();
    let q0 = DVector::from_vec(checked.q0.clone());
    let mut ws = dynamics::Workspace::new(&loaded.model).unwrap();
    ws.forward_kinematics(&loaded.model, &q0).unwrap();
    let mut lowest = f64::INFINITY;
    for foot in ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"] {
        let f = dynamics::frame_id(&loaded.model, foot).unwrap();
        lowest = lowest.min(ws.frame_placement(&loaded.model, f).unwrap().translation.z);
    }
    assert!(lowest.abs() < 1e-12, "lowest foot at z = {lowest}");
    assert!(checked.q0[2] > 0.1, "base height {}", checked.q0[2]);
}

/// Issue 27: `init` writes a posture the robot stands in, for every legged robot the
/// project holds: every foot on z = 0 (forward kinematics here, not the writer's
/// numbers), the knees bent, the feet's constraint rows of full rank (not a singular,
/// straight-legged posture), and a holding torque with every foot pushing on the floor
/// within friction (the linearization's `u0 = "equilibrium"` finds one, else it errors).
#[test]
fn init_postures_stand_on_the_floor() {
    for (file, knees) in [
        (
            "urdf/solo12.urdf",
            &["FL_KFE", "FR_KFE", "HL_KFE", "HR_KFE"][..],
        ),
        (
            "urdf/a1.urdf",
            &[
                "FR_calf_joint",
                "FL_calf_joint",
                "RR_calf_joint",
                "RL_calf_joint",
            ][..],
        ),
    ] {
        let loaded = urdf::load_file(fixture(file))
            .unwrap()
            .with_base(Base::Floating)
            .unwrap();
        let text = hinfgen::starter::starter_spec(&loaded, Base::Floating).unwrap();
        assert!(
            text.contains("A standing posture found by `hinfgen init`"),
            "{file}: {text}"
        );
        let spec = Spec::from_toml("starter.toml", &text).unwrap();
        let checked = spec.check(&loaded.model).unwrap();
        let model = &loaded.model;
        let q0 = DVector::from_vec(checked.q0.clone());
        let mut ws = dynamics::Workspace::new(model).unwrap();
        ws.forward_kinematics(model, &q0).unwrap();
        for c in &checked.spec.constraints {
            let hinfgen::spec::ConstraintKind::Pin { link, .. } = &c.kind else {
                panic!("{file}: a foot is a pin");
            };
            let f = dynamics::frame_id(model, link.as_str()).unwrap();
            let z = ws.frame_placement(model, f).unwrap().translation.z;
            assert!(z.abs() < 1e-9, "{file}: {} at z = {z}", link.as_str());
        }
        for k in knees {
            let j = &model.joints[model.joint_index(k).unwrap()];
            assert!(
                q0[j.idx_q].abs() > 0.8,
                "{file}: knee {k} at {}",
                q0[j.idx_q]
            );
        }
        let plant = RobotPlant::new(model, &checked, &q0).unwrap();
        let jac = plant.constraint_jacobian(&q0);
        let sv = jac.clone().singular_values();
        let rank = sv.iter().filter(|s| **s > 1e-6 * sv[0]).count();
        assert_eq!(rank, jac.nrows(), "{file}: σ = {sv}");
        let lin = hinfgen::linearize::linearize(
            model,
            &checked,
            &hinfgen::linearize::LinearizeOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{file}: {e}"));
        let standing = lin.standing.as_ref().expect("ground contacts");
        assert!(standing.margin_n > 0.0, "{file}: {standing:?}");
    }
}

#[test]
fn a_mimic_joint_follows_its_source_at_the_operating_point() {
    let inputs = hinfgen::inputs::load(
        &fixture("mimic/mimic_arm.urdf"),
        Some(&fixture("mimic/mimic_arm.toml")),
    )
    .unwrap();
    let j2 = inputs.urdf.model.joints[inputs.urdf.model.joint_index("joint2").unwrap()].idx_q;
    assert!((inputs.spec.q0[j2] - (2.0 * 0.3 + 0.1)).abs() < 1e-15);
    assert!(
        inputs
            .spec
            .notes
            .iter()
            .any(|n| n.contains("joint2 = 2·joint1 + 0.1")),
        "{:?}",
        inputs.spec.notes
    );
    let lin = hinfgen::linearize::linearize(
        &inputs.urdf.model,
        &inputs.spec,
        &hinfgen::linearize::LinearizeOptions::default(),
    )
    .expect("on the manifold");
    assert!(
        lin.manifold_residual.0 < 1e-12,
        "{:?}",
        lin.manifold_residual
    );
    // one free coordinate: (δq₁, v₁)
    assert_eq!(lin.decomposition.null_basis.ncols(), 2);
}

#[test]
fn the_base_orientation_can_be_written_three_ways() {
    let loaded = urdf::load_file(fixture("urdf/solo12.urdf"))
        .unwrap()
        .with_base(Base::Floating)
        .unwrap();
    let base = "actuated = [\"FL_HAA\"]\n[[sensor]]\nname = \"s\"\nrow = { \"q.FL_HAA\" = 1.0 }\n[[disturbance]]\nname = \"w\"\nkind = \"joint\"\njoint = \"FL_HAA\"\n";
    let q0 = |op: &str| {
        let text = format!("{base}[operating_point]\nq = {{ {op} }}\n");
        let spec = Spec::from_toml("t.toml", &text).unwrap();
        spec.check(&loaded.model).map(|c| (c.q0, c.notes))
    };
    let yaw = 0.4_f64;
    let (a, _) = q0("\"root_joint.z\" = 0.3, \"root_joint.yaw\" = 0.4").unwrap();
    let (b, notes) = q0(&format!(
        "\"root_joint.z\" = 0.3, \"root_joint.qz\" = {}, \"root_joint.qw\" = {}",
        2.0 * (yaw / 2.0).sin(),
        2.0 * (yaw / 2.0).cos()
    ))
    .unwrap();
    let (c, _) = q0("\"root_joint.vz\" = 0.3, \"root_joint.wz\" = 0.4").unwrap();
    for q in [&a, &b, &c] {
        assert!((q[2] - 0.3).abs() < 1e-15);
        assert!(
            (q[5] - (yaw / 2.0).sin()).abs() < 1e-15 && (q[6] - (yaw / 2.0).cos()).abs() < 1e-15,
            "{q:?}"
        );
    }
    assert!(
        notes
            .iter()
            .any(|n| n.contains("norm 2") && n.contains("normalized")),
        "{notes:?}"
    );
    let err = q0("\"root_joint.yaw\" = 0.4, \"root_joint.qw\" = 1").unwrap_err();
    assert!(format!("{:?}", miette::Report::new(err)).contains("mixes two ways"));
    let err = q0("\"root_joint.qw\" = 0").unwrap_err();
    assert!(format!("{:?}", miette::Report::new(err)).contains("is zero"));
    let err = q0("\"root_joint.heading\" = 0").unwrap_err();
    assert!(format!("{:?}", miette::Report::new(err)).contains("root_joint.roll"));
}

/// `dynamics --base floating --at` takes the `root_joint.*` names and gives Pinocchio's
/// free-flyer numbers.
#[test]
fn dynamics_state_file_takes_root_joint_names() {
    let text =
        std::fs::read_to_string(fixture("pinocchio_floating/solo12.floating.pinocchio.json"))
            .unwrap();
    let reference: serde_json::Value = serde_json::from_str(&text).unwrap();
    let sample = &reference["samples"][1];
    let joints: Vec<String> = reference["coordinates"].as_array().unwrap()[1..]
        .iter()
        .map(|c| c.as_str().unwrap().to_string())
        .collect();
    let qn: Vec<String> = ["x", "y", "z", "qx", "qy", "qz", "qw"]
        .iter()
        .map(|s| format!("root_joint.{s}"))
        .chain(joints.iter().cloned())
        .collect();
    let vn: Vec<String> = ["vx", "vy", "vz", "wx", "wy", "wz"]
        .iter()
        .map(|s| format!("root_joint.{s}"))
        .chain(joints.iter().cloned())
        .collect();
    let map = |names: &[String], key: &str| -> serde_json::Value {
        names
            .iter()
            .zip(sample[key].as_array().unwrap())
            .map(|(n, x)| (n.clone(), x.clone()))
            .collect::<serde_json::Map<_, _>>()
            .into()
    };
    let state = serde_json::json!({"q": map(&qn, "q"), "v": map(&vn, "v"), "tau": map(&vn, "tau"), "a": map(&vn, "a")});
    let dir = tempfile::tempdir().unwrap();
    let at = dir.path().join("state.json");
    std::fs::write(&at, state.to_string()).unwrap();
    let (code, out, err) = hinfgen(&[
        "dynamics",
        "tests/fixtures/urdf/solo12.urdf",
        "--base",
        "floating",
        "--at",
        at.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let ours: serde_json::Value = serde_json::from_str(&out).unwrap();
    let coords: Vec<String> = serde_json::from_value(ours["coordinates"].clone()).unwrap();
    let idx: Vec<usize> = vn
        .iter()
        .map(|n| coords.iter().position(|c| c == n).unwrap())
        .collect();
    let mut worst: f64 = 0.0;
    for key in ["nonlinear_effects", "inverse_dynamics", "forward_dynamics"] {
        for (i, r) in sample[key].as_array().unwrap().iter().enumerate() {
            let r = r.as_f64().unwrap();
            let o = ours[key][idx[i]].as_f64().unwrap();
            worst = worst.max((o - r).abs() / r.abs().max(1.0));
        }
    }
    for (i, row) in sample["mass_matrix"].as_array().unwrap().iter().enumerate() {
        for (j, r) in row.as_array().unwrap().iter().enumerate() {
            let r = r.as_f64().unwrap();
            let o = ours["mass_matrix"][idx[i]][idx[j]].as_f64().unwrap();
            worst = worst.max((o - r).abs() / r.abs().max(1.0));
        }
    }
    assert!(worst < 1e-9, "worst {worst:e}");
    // A fixed-base name list in the error when a root_joint name is used without --base.
    let (code, _, err) = hinfgen(&[
        "dynamics",
        "tests/fixtures/urdf/solo12.urdf",
        "--at",
        at.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(
        err.contains("root_joint") && err.contains("--base floating"),
        "{err}"
    );
}

/// `base = "floating"` warns about a massless root link exactly when the floating model's
/// mass matrix is singular at the neutral configuration (checked independently: its
/// smallest eigenvalue is below 1e-12 of its largest), and the warning names the link,
/// its joint and the fix.
#[test]
fn a_massless_floating_root_is_warned_exactly_when_the_mass_matrix_is_singular() {
    let mut warned = Vec::new();
    for path in urdfs() {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let loaded = urdf::load_file(&path).unwrap();
        if loaded
            .model
            .joints
            .iter()
            .any(|j| matches!(j.kind, hinfgen::model::JointKind::Floating))
        {
            continue;
        }
        let floating = loaded.with_base(Base::Floating).unwrap();
        let m = dynamics::mass_matrix(&floating.model, &floating.model.neutral()).unwrap();
        let warning = floating
            .warnings
            .iter()
            .find(|w| matches!(w, urdf::UrdfWarning::MasslessFloatingRoot { .. }));
        let eig = m.symmetric_eigenvalues();
        let singular = eig.min() <= 1e-12 * eig.max();
        assert_eq!(warning.is_some(), singular, "{name}: warning {warning:?}");
        if let Some(w) = warning {
            let help = miette::Diagnostic::help(w).unwrap().to_string();
            assert!(
                help.contains("remove link") && help.contains("base = \"fixed\""),
                "{help}"
            );
            warned.push(format!("{name}: {w}"));
        }
    }
    let three = warned
        .iter()
        .find(|w| w.starts_with("three_link.urdf"))
        .expect("three_link's base_link is massless");
    assert!(
        three.contains("link `base_link`") && three.contains("joint `joint1`"),
        "{three}"
    );
}

/// Issue 27: bolt as published stands on two point feet, which no torque can balance (the
/// robot turns about the line through them with every joint still); `init` says so on
/// stderr and in the spec, and names the lever (flat feet with their soles).
#[test]
fn init_states_why_two_point_feet_cannot_stand() {
    let (code, spec, err) = hinfgen(&[
        "init",
        "tests/fixtures/urdf/bolt.urdf",
        "--base",
        "floating",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("cannot stand on them") && err.contains("kind = \"weld\""),
        "{err}"
    );
    assert!(
        spec.contains("# warning: so it cannot stand on them"),
        "{spec}"
    );
    // a quadruped's four feet are no line
    let (code, _, err) = hinfgen(&[
        "init",
        "tests/fixtures/urdf/solo12.urdf",
        "--base",
        "floating",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("cannot stand"), "{err}");
}

/// Issue 27: on an arm whose last wrist joint moves a few grams (ur10: its column of M⁻¹ at
/// q₀ is 1978 rad/s² per N·m), `init` lowers the load unit from the weight rule's 100 N·m to
/// the power of ten that keeps one unit's response under 1e4 rad/s² (with 100 the design was
/// infeasible at every candidate; with 1 it designs: α 0.5 rad/s, γ 34.2, 2.5 min). On the
/// other fixed-base fixtures the weight rule stands, and the response bound holds on all.
#[test]
fn init_keeps_a_load_units_response_within_the_solvers_reach() {
    for (robot, lowered) in [
        ("ur10_robot", Some(1.0)),
        ("ur5_robot", None),
        ("talos_left_arm", None),
        ("double_pendulum", None),
    ] {
        let loaded = urdf::load_file(fixture(&format!("urdf/{robot}.urdf"))).unwrap();
        let text = hinfgen::starter::starter_spec(&loaded, Base::Fixed).unwrap();
        let unit: f64 = text
            .lines()
            .find_map(|l| l.strip_prefix("unit = "))
            .and_then(|v| v.parse().ok())
            .expect("a load unit");
        assert_eq!(text.contains("lowered to"), lowered.is_some(), "{robot}");
        if let Some(u) = lowered {
            assert_eq!(unit, u, "{robot}");
        }
        // independently: the spec's q₀, M(q₀)⁻¹ by nalgebra, the actuated columns
        let dir = tempfile::tempdir().unwrap();
        let spec = dir.path().join("s.toml");
        std::fs::write(&spec, &text).unwrap();
        let inputs = hinfgen::inputs::load(&fixture(&format!("urdf/{robot}.urdf")), Some(&spec))
            .expect("the init spec loads");
        let model = &inputs.urdf.model;
        let q0 = DVector::from_vec(inputs.spec.q0.clone());
        let inv = dynamics::mass_matrix(model, &q0)
            .unwrap()
            .try_inverse()
            .expect("M invertible");
        let largest = inputs
            .spec
            .actuated
            .iter()
            .map(|&i| inv.column(i).norm())
            .fold(0.0, f64::max);
        assert!(
            unit * largest <= 1e4,
            "{robot}: unit {unit} × {largest:.1} rad/s² per N·m"
        );
        if robot == "ur10_robot" {
            assert!((largest - 1978.4).abs() < 1.0, "{largest}");
        }
    }
}

/// `starter_spec` given a model without its free-flyer root and `Base::Floating` (as a
/// library caller may, from `urdf::load_file`) writes the same spec as `init`, which loads
/// with the base: once, the fixed-base model shifted every posture index by the root's
/// seven coordinates and a1's `FR_calf_joint` took the base's height (−1.148 for −1.448).
#[test]
fn starter_spec_adds_the_floating_base_itself() {
    for file in ["urdf/a1.urdf", "urdf/solo12.urdf"] {
        let raw = urdf::load_file(fixture(file)).unwrap();
        let based = raw.clone().with_base(Base::Floating).unwrap();
        let a = hinfgen::starter::starter_spec(&raw, Base::Floating).unwrap();
        let b = hinfgen::starter::starter_spec(&based, Base::Floating).unwrap();
        assert_eq!(a, b, "{file}");
    }
}

/// ANYmal C's camera housings (example-robot-data) carry 0.16 kg each with moments no
/// rigid body has; they hang on fixed joints, so only the body they fold into enters the
/// dynamics. That body decides: a warning when its sum is physical, the error otherwise.
#[test]
fn a_welded_link_is_judged_by_the_body_it_folds_into() {
    let robot = |base_inertial: &str| {
        format!(
            r#"<robot name="welded">
  <link name="base">{base_inertial}</link>
  <link name="camera">
    <inertial>
      <origin xyz="0.1 0 0.05"/>
      <mass value="0.16"/>
      <inertia ixx="0.000637051" ixy="0.000484569" ixz="0.000424211" iyy="0.000929402" iyz="5.138e-06" izz="0.000484569"/>
    </inertial>
  </link>
  <joint name="camera_mount" type="fixed">
    <parent link="base"/>
    <child link="camera"/>
  </joint>
  <link name="leg">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="hip" type="revolute">
    <parent link="base"/>
    <child link="leg"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="10"/>
  </joint>
</robot>"#
        )
    };
    let heavy = r#"<inertial><mass value="5"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;
    let loaded = urdf::load_str("welded.urdf", &robot(heavy)).unwrap();
    let texts: Vec<String> = loaded.warnings.iter().map(|w| w.to_string()).collect();
    assert_eq!(texts.len(), 1, "{texts:#?}");
    assert!(
        texts[0].starts_with("welded.urdf:7:")
            && texts[0].contains("link `camera`")
            && texts[0].contains("body `base`"),
        "{}",
        texts[0]
    );
    // the summed body really is physical: its moments pass the triangle inequality
    let base = &loaded.model.bodies[0];
    let mut m: Vec<f64> = base
        .inertia
        .symmetric_eigenvalues()
        .iter()
        .copied()
        .collect();
    m.sort_by(f64::total_cmp);
    assert!(m[0] > 0.0 && m[0] + m[1] >= m[2], "{m:?}");

    // With nothing to fold into, the camera's own moments are the body's: an error.
    let err = urdf::load_str("welded.urdf", &robot("")).unwrap_err();
    assert_eq!(err.errors.len(), 1);
    let text = err.errors[0].to_string();
    assert!(
        text.starts_with("welded.urdf:7:")
            && text.contains("violates the triangle inequality")
            && text.contains("welded to sums to no physical inertia"),
        "{text}"
    );
    // On a moving joint the link is its own body: still an error, as before.
    let moving = robot(heavy).replace(r#"type="fixed""#, r#"type="continuous""#);
    let err = urdf::load_str("welded.urdf", &moving).unwrap_err();
    assert!(err.errors[0].to_string().contains("link `camera` violates"));
}
