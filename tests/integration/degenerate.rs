//! Issue 13: degenerate problems are named, not passed silently. Each fixture in
//! tests/fixtures/degenerate/ is the three-link arm's spec with one thing wrong.

use std::path::PathBuf;

use hinfgen::inputs;
use hinfgen::linearize::{linearize, LinearizeError, LinearizeOptions};

use super::common::root;

fn fixture(name: &str) -> PathBuf {
    root().join(format!("tests/fixtures/degenerate/{name}.toml"))
}

fn lin(name: &str) -> Result<hinfgen::linearize::Linearization, LinearizeError> {
    let inp = inputs::load(&root().join("robots/three_link.urdf"), Some(&fixture(name)))
        .expect("the fixture loads");
    linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default())
}

fn warned(name: &str, needles: &[&str]) {
    let l = lin(name).expect("linearizes");
    assert!(
        l.warnings
            .iter()
            .any(|w| needles.iter().all(|n| w.contains(n))),
        "{name}: no warning with {needles:?} in {:#?}",
        l.warnings
    );
}

#[test]
fn nothing_left_to_control_is_an_error_that_says_why() {
    let err = lin("nothing_to_control").expect_err("n_r = 0");
    let LinearizeError::NothingToControl(n) = &err else {
        panic!("{err:?}");
    };
    assert_eq!((n.nv, n.rows, n.rank), (3, 3, 3));
    let help = miette::Diagnostic::help(&err).expect("a help").to_string();
    assert!(
        help.contains("welded to the world")
            && help.contains("base_link")
            && help.contains("base = \"floating\""),
        "{help}"
    );
}

#[test]
fn degenerate_items_are_named_in_warnings() {
    warned("absorbed_disturbance", &["`tip_push`", "absorb"]);
    warned("duplicate_sensor", &["`q1_again`", "`q1`"]);
    warned("zero_sensor", &["`base_roll`", "measures nothing"]);
    warned("pin_on_root", &["base.y", "hold nothing"]);
    warned("redundant_constraint", &["rank 2", "tip_again.z"]);
}

#[test]
fn the_shipped_robots_raise_none_of_these_warnings() {
    for r in ["three_link", "quadruped"] {
        let inp = inputs::load(&root().join(format!("robots/{r}.urdf")), None).expect("loads");
        let l = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).expect("ok");
        for w in &l.warnings {
            // `estimate = "actuated"` on the quadruped drops the feet's squeeze of the ground,
            // which the constraints absorb: expected, and said once (tests/integration/loads.rs).
            if r == "quadruped" && w.starts_with("the load combination") {
                continue;
            }
            for bad in [
                "absorb",
                "measures nothing",
                "same direction",
                "hold nothing",
                "repeat others",
            ] {
                assert!(!w.contains(bad), "{r}: {w}");
            }
        }
    }
}

/// The main job on n_r = 0: non-zero, the reason, no crate.
#[test]
fn the_main_job_refuses_a_design_with_nothing_to_control() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("crate");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .current_dir(root())
        .args(["robots/three_link.urdf", "--spec"])
        .arg(fixture("nothing_to_control"))
        .arg("--out")
        .arg(&out)
        .output()
        .expect("runs");
    assert_ne!(o.status.code(), Some(0));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("nothing left to control"), "{err}");
    assert!(!out.exists());
}

/// A grid of 4·10⁸ solves is refused before it starts, with its size.
#[test]
fn a_grid_too_large_is_refused_with_its_size() {
    let text = std::fs::read_to_string(root().join("robots/three_link.toml")).expect("reads");
    let text = text.replace(
        "[synthesis]\n",
        "[synthesis]\nsearch = \"grid\"\nkappa_step = 1e-9\n",
    );
    let tmp = tempfile::tempdir().expect("tempdir");
    let spec = tmp.path().join("grid.toml");
    std::fs::write(&spec, text).expect("writes");
    let inp = inputs::load(&root().join("robots/three_link.urdf"), Some(&spec)).expect("loads");
    let opts = hinfgen::design::DesignOptions::from_spec(&inp.spec);
    let err = hinfgen::design::design(&inp.urdf.model, &inp.spec, &opts, |_, _| {})
        .expect_err("too large");
    let hinfgen::design::DesignError::GridTooLarge { solves, .. } = &err else {
        panic!("{err:?}");
    };
    assert!(*solves > 400_000_000, "{solves}");
    assert!(err.to_string().contains(&solves.to_string()));
}

/// Piped (not a terminal), the main job still says how the search goes, on stderr.
#[test]
fn the_search_reports_progress_when_piped() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .current_dir(root())
        .args(["robots/three_link.urdf", "--no-simulate", "--out"])
        .arg(tmp.path().join("c"))
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(0));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("ε search: ") && err.contains(" solves, "),
        "{err}"
    );
}

/// Issue 14: a controller that lets the robot fall is not shipped. The paper's u0 = "zero"
/// never supplies the gravity torque: the main job names the missing torque, exits
/// non-zero and writes nothing.
#[test]
fn the_main_job_refuses_a_controller_that_lets_the_robot_fall() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("crate");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .current_dir(root())
        .args(["robots/three_link_paper.urdf", "--spec"])
        .arg(root().join("tests/fixtures/specs/three_link_paper_u0_zero.toml"))
        .arg("--out")
        .arg(&out)
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_ne!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("does not hold the nonlinear robot"), "{err}");
    assert!(err.contains("75.4"), "names the missing torque: {err}");
    assert!(!out.exists());
}

/// Off the manifold: the error points at the `[[constraint]]` responsible (its line in the
/// spec), and `--project` (offered by the help) is accepted by the main job and moves q₀.
#[test]
fn off_the_manifold_points_at_the_constraint_and_project_works_in_the_main_job() {
    let err = lin("off_manifold").expect_err("off the manifold");
    assert!(matches!(err, LinearizeError::OffManifold(_)), "{err:?}");
    let labels: Vec<_> = miette::Diagnostic::labels(&err).expect("a label").collect();
    let text = std::fs::read_to_string(fixture("off_manifold")).expect("reads");
    let at = labels[0].offset();
    assert!(
        text[at..].starts_with("[[constraint]]\nname = \"tip\""),
        "{}",
        &text[at..at + 40]
    );
    assert!(miette::Diagnostic::source_code(&err).is_some());
    let help = miette::Diagnostic::help(&err).expect("help").to_string();
    // The lever by the library's name (the CLI renders it as its flag, `--project`).
    assert!(
        help.contains(&hinfgen::lever::Lever::Project.to_string()),
        "{help}"
    );

    let tmp = tempfile::tempdir().expect("tempdir");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .current_dir(root())
        .args([
            "robots/three_link.urdf",
            "--project",
            "--allow-falling",
            "--no-simulate",
            "--spec",
        ])
        .arg(fixture("off_manifold"))
        .arg("--out")
        .arg(tmp.path().join("c"))
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("unexpected argument"), "{err}");
    assert!(!err.contains("off the constraint manifold"), "{err}");
}

/// A joint that moves no mass: a positioned URDF warning at load, and the dynamics error
/// names the joint and its link instead of "not positive definite".
#[test]
fn a_massless_joint_is_named_at_load_and_in_the_dynamics_error() {
    let urdf = root().join("tests/fixtures/degenerate/massless_tip.urdf");
    let inp = inputs::load(&urdf, Some(&root().join("robots/three_link.toml"))).expect("loads");
    let w: Vec<_> = inp
        .urdf
        .warnings
        .iter()
        .filter(|w| matches!(w, hinfgen::urdf::UrdfWarning::MasslessJoint { .. }))
        .collect();
    assert_eq!(w.len(), 1, "{:?}", inp.urdf.warnings);
    let text = w[0].to_string();
    assert!(text.contains("massless_tip.urdf:47:3"), "{text}");
    assert!(
        text.contains("`tip_joint`") && text.contains("`tip`"),
        "{text}"
    );
    let err = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default())
        .expect_err("H is singular");
    let LinearizeError::Dynamics(hinfgen::dynamics::DynamicsError::MasslessJoint {
        joint,
        link,
        ..
    }) = &err
    else {
        panic!("{err:?}");
    };
    assert_eq!((joint.as_str(), link.as_str()), ("tip_joint", "tip"));
    let help = miette::Diagnostic::help(&err).expect("help").to_string();
    assert!(help.contains("<inertial>"), "{help}");
    // The shipped robots raise no such warning.
    for r in ["three_link", "quadruped", "three_link_paper"] {
        let u = hinfgen::urdf::load_file(root().join(format!("robots/{r}.urdf"))).expect("loads");
        assert!(
            !u.warnings
                .iter()
                .any(|w| matches!(w, hinfgen::urdf::UrdfWarning::MasslessJoint { .. })),
            "{r}: {:?}",
            u.warnings
        );
    }
}

/// Gravity in the wrong units: the help names gravity (not "actuate more joints"), and the
/// label points at the `gravity` line.
#[test]
fn implausible_gravity_is_named_as_the_cause() {
    let inp = inputs::load(
        &root().join("robots/three_link.urdf"),
        Some(&fixture("huge_gravity")),
    )
    .expect("loads");
    let l = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).expect("ok");
    assert!(
        l.warnings
            .iter()
            .any(|w| w.contains("gravity has magnitude 9.800e12")),
        "{:?}",
        l.warnings
    );
    let opts = hinfgen::design::DesignOptions::from_spec(&inp.spec);
    let err = hinfgen::design::design(&inp.urdf.model, &inp.spec, &opts, |_, _| {})
        .expect_err("ill posed");
    assert!(
        matches!(err, hinfgen::design::DesignError::IllPosed { .. }),
        "{err:?}"
    );
    let help = miette::Diagnostic::help(&err).expect("help").to_string();
    assert!(help.contains("fix `gravity`"), "{help}");
    assert!(!help.contains("actuate more"), "{help}");
    let label = miette::Diagnostic::labels(&err)
        .and_then(|mut l| l.next())
        .expect("a label");
    let text = std::fs::read_to_string(fixture("huge_gravity")).expect("reads");
    assert!(text[label.offset()..].starts_with("gravity = [0, 0, -9.8e12]"));
}

/// `--project` prints the projected q₀ as a spec line; pasted back, the point is on the
/// manifold without `--project` (an independent check of the printed digits).
#[test]
fn the_projected_operating_point_is_printed_and_reads_back_onto_the_manifold() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .current_dir(root())
        .args(["linearize", "robots/three_link.urdf", "--project", "--spec"])
        .arg(fixture("off_manifold"))
        .output()
        .expect("runs");
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let line = out
        .lines()
        .find_map(|l| l.trim().strip_prefix("[operating_point] q = "))
        .expect("the projected q₀ line");
    let text = std::fs::read_to_string(fixture("off_manifold")).expect("reads");
    let fixed: String = text
        .lines()
        .map(|l| {
            if l.starts_with("q = ") {
                format!("q = {line}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_ne!(fixed, text, "the fixture has a `q = ` line");
    let spec = tmp.path().join("fixed.toml");
    std::fs::write(&spec, fixed).expect("writes");
    let inp = inputs::load(&root().join("robots/three_link.urdf"), Some(&spec)).expect("loads");
    let l = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default())
        .expect("on the manifold without --project");
    assert!(l.manifold_residual.0 <= 1e-12, "{:?}", l.manifold_residual);
}

/// solo12 as published (no floating joint) on four pinned feet: its base is welded to the
/// world, so nothing is left to control; the error says so and how to free the base.
#[test]
fn a_published_legged_robot_with_a_welded_base_is_refused_with_the_reason() {
    let inp = inputs::load(
        &root().join("tests/fixtures/urdf/solo12.urdf"),
        Some(&fixture("solo12_fixed")),
    )
    .expect("loads");
    let err =
        linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).expect_err("n_r = 0");
    let LinearizeError::NothingToControl(n) = &err else {
        panic!("{err:?}");
    };
    assert_eq!((n.nv, n.rows, n.rank), (12, 12, 12));
    let help = miette::Diagnostic::help(&err).expect("a help").to_string();
    assert!(
        help.contains("base_link") && help.contains("floating"),
        "{help}"
    );
}

/// Issue 29: an f32 crate whose rounded loop breaks the bound is not shipped. At 10 MHz
/// the paper arm's Φ_e sits within two f32 steps of I: the design names the matrix and the
/// lever, exits non-zero and writes nothing; the same spec in f64 passes the same design
/// stage (`synthesize`: the main job's gate would simulate ten million samples a second).
#[test]
fn the_main_job_refuses_an_f32_crate_that_rounding_breaks() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let spec = root().join("tests/fixtures/specs/three_link_paper_f32_10mhz.toml");
    let run = |spec: &std::path::Path, out: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_hinfgen"))
            .current_dir(root())
            .args(["robots/three_link_paper.urdf", "--no-simulate", "--spec"])
            .arg(spec)
            .arg("--out")
            .arg(out)
            .output()
            .expect("runs")
    };
    let out = tmp.path().join("f32");
    let o = run(&spec, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_ne!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("hinfgen::codegen::f32_rounding"), "{err}");
    assert!(err.contains("above the bound γ"), "{err}");
    assert!(err.contains("OBSERVER_PHI_E"), "names the matrix: {err}");
    assert!(err.contains("sample_rate_hz"), "names the lever: {err}");
    assert!(!out.exists());
    let f64_spec = tmp.path().join("f64.toml");
    let text = std::fs::read_to_string(&spec).expect("reads");
    std::fs::write(
        &f64_spec,
        text.replace("scalar = \"f32\"", "scalar = \"f64\""),
    )
    .expect("write");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .current_dir(root())
        .args(["synthesize", "robots/three_link_paper.urdf", "--spec"])
        .arg(&f64_spec)
        .output()
        .expect("runs");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
