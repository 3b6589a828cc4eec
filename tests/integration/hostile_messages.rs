//! Issue 26, items 3 and 4: degenerate designs are errors, and each message leads out.
//! Each fixture in tests/fixtures/hostile/ is a shipped robot's spec with one hostile
//! change; each test checks the error's code, its cause, the spec line it points at and
//! the one lever its help names.

use std::path::PathBuf;

use hinfgen::design::{design, DesignError, DesignOptions};
use hinfgen::inputs::{self, Inputs};
use hinfgen::linearize::{linearize, LinearizeError, LinearizeOptions};
use miette::Diagnostic;

use super::common::root;

fn fixture(name: &str) -> PathBuf {
    root().join(format!("tests/fixtures/hostile/{name}.toml"))
}

fn load(urdf: &str, spec: &str) -> Inputs {
    inputs::load(&root().join(urdf), Some(&fixture(spec))).expect("the fixture loads")
}

fn lin_err(urdf: &str, spec: &str) -> LinearizeError {
    let inp = load(urdf, spec);
    linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).expect_err(spec)
}

fn design_err(urdf: &str, spec: &str) -> DesignError {
    let inp = load(urdf, spec);
    let opts = DesignOptions::from_spec(&inp.spec);
    design(&inp.urdf.model, &inp.spec, &opts, |_, _| {}).expect_err(spec)
}

fn code(e: &dyn Diagnostic) -> String {
    e.code().map(|c| c.to_string()).unwrap_or_default()
}

fn help(e: &dyn Diagnostic) -> String {
    e.help().map(|h| h.to_string()).unwrap_or_default()
}

/// The spec line each label starts on.
fn labelled(e: &dyn Diagnostic, spec: &str) -> Vec<String> {
    let text = std::fs::read_to_string(fixture(spec)).expect("reads");
    assert!(e.source_code().is_some(), "{spec}: no source code");
    e.labels()
        .into_iter()
        .flatten()
        .map(|l| {
            let start = text[..l.offset()].rfind('\n').map_or(0, |i| i + 1);
            let line = &text[start..];
            line[..line.find('\n').unwrap_or(line.len())].to_string()
        })
        .collect()
}

/// 3a: every `[output]` weight 0 (only the effort row left), and z ≡ 0, are errors at
/// `[output]` that name the cause and the weight to give.
#[test]
fn an_output_blind_to_the_state_is_an_error_at_output() {
    for (spec, cause) in [
        (
            "output_effort_only",
            "every weight is 0: only the effort rows are left",
        ),
        ("output_zero", "C1 = \"zero\": z is identically zero"),
    ] {
        let err = lin_err("robots/three_link.urdf", spec);
        assert_eq!(
            code(&err),
            "hinfgen::linearize::output_blind",
            "{spec}: {err}"
        );
        let msg = err.to_string();
        assert!(
            msg.contains(cause) && msg.contains("certifies nothing"),
            "{spec}: {msg}"
        );
        assert_eq!(labelled(&err, spec), ["[output]"], "{spec}");
        let h = help(&err);
        assert!(
            h.contains("non-zero weight") && h.contains("\"q.joint1\""),
            "{spec}: {h}"
        );
        assert!(!h.contains("margin"), "{spec}: {h}");
    }
}

/// 3b: a load unit that makes the load's column vanish (1e-300) or swamp the model
/// (1e300) is an error at `unit`, against the arm's torque scale, with the range 10^±3 of
/// it: gravity's stiffness on `joint1` (121.06 N·m per rad), which is larger there than the
/// largest holding torque (75.41 N·m; the scale is the larger of the two). The stiffness is
/// checked against central differences of g(q) with a 1000× larger step.
#[test]
fn a_load_unit_off_the_robots_scale_is_an_error_at_unit() {
    for (spec, effect) in [("load_unit_tiny", "vanishes"), ("load_unit_huge", "swamps")] {
        let err = lin_err("robots/three_link.urdf", spec);
        assert_eq!(code(&err), "hinfgen::linearize::load_unit", "{spec}: {err}");
        let msg = err.to_string();
        assert!(
            msg.contains(effect)
                && msg.contains("121.0621 N·m")
                && msg.contains("gravity's stiffness")
                && msg.contains("`joint1`"),
            "{spec}: {msg}"
        );
        let line = labelled(&err, spec);
        assert!(
            line.len() == 1 && line[0].starts_with("unit = 1e"),
            "{spec}: {line:?}"
        );
        let h = help(&err);
        assert!(h.contains("between 1.211e-1 and 1.211e5"), "{spec}: {h}");
    }
    let inp = inputs::load(&root().join("robots/three_link.urdf"), None).expect("loads");
    let model = &inp.urdf.model;
    let q0 = nalgebra::DVector::from_vec(inp.spec.q0.clone());
    let j = model.joint_index("joint1").expect("joint1");
    let (iq, iv) = (model.joints[j].idx_q, model.joints[j].idx_v);
    let g = nalgebra::Vector3::from(inp.spec.spec.gravity);
    let h = 1e-3;
    let at = |d: f64| {
        let mut q = q0.clone();
        q[iq] += d;
        hinfgen::dynamics::gravity_torque(model, &q, &g).expect("g(q)")[iv]
    };
    let stiffness = ((at(h) - at(-h)) / (2.0 * h)).abs();
    assert!((stiffness - 121.0621).abs() < 1e-3, "∂g/∂q₁ = {stiffness}");
    // the shipped unit (10, 0.13 of the scale) passes the check
    let inp = inputs::load(&root().join("robots/three_link.urdf"), None).expect("loads");
    linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).expect("linearizes");
}

/// 4c: `min_decay_rate = 1e6` on a spec that designs at α = 1: the error names the largest
/// feasible α it found (≥ 1, never 0), and the α named designs.
#[test]
fn an_infeasible_decay_rate_names_a_positive_alpha_that_designs() {
    let spec = "decay_rate_huge";
    let err = design_err("robots/three_link.urdf", spec);
    assert_eq!(code(&err), "hinfgen::synthesis::decay_rate", "{err}");
    let DesignError::DecayRateInfeasible(d) = &err else {
        panic!("{err:?}");
    };
    let largest = d.largest_feasible.expect("α = 0 is feasible");
    assert!(
        largest >= 1.0,
        "{largest}: the shipped spec designs at α = 1"
    );
    let msg = err.to_string();
    assert!(!msg.contains("α = 0"), "{msg}");
    let h = help(&err);
    let named: f64 = h
        .split("set min_decay_rate = ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no α named: {h}"));
    assert!(named > 0.0 && named <= largest, "{named} / {largest}");
    let text = std::fs::read_to_string(fixture(spec)).expect("reads");
    let text = text.replace("min_decay_rate = 1e6", &format!("min_decay_rate = {named}"));
    let tmp = tempfile::tempdir().expect("tempdir");
    let path = tmp.path().join("named.toml");
    std::fs::write(&path, text).expect("writes");
    let inp = inputs::load(&root().join("robots/three_link.urdf"), Some(&path)).expect("loads");
    let opts = DesignOptions::from_spec(&inp.spec);
    let d = design(&inp.urdf.model, &inp.spec, &opts, |_, _| {}).expect("the α named designs");
    assert!(d.verification.spectral_abscissa <= -named * (1.0 - 1e-6));
}

/// 4e: a push not back to 2 % of its peak in the 10 s run: the gate states the rule with
/// the numbers measured, and the help names the decay rate that meets it (0.4 ≥ ln 50/10 s),
/// with which the main job then writes the crate.
#[test]
fn a_slow_push_recovery_states_the_rule_and_names_min_decay_rate() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("crate");
    let main_job = |spec: &std::path::Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_hinfgen"))
            .current_dir(root())
            .args(["robots/three_link.urdf", "--no-simulate", "--spec"])
            .arg(spec)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("runs")
    };
    let o = main_job(&fixture("slow_recovery"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_ne!(o.status.code(), Some(0), "{err}");
    assert!(!out.exists());
    for needle in [
        "does not recover from a small push: the rule is ‖q ⊖ q₀‖∞ back to ≤ 2 % of its peak by the end of the 10 s run",
        "% of its peak",
        "comes back too slowly",
        "ln(50)/10 s = 0.391 rad/s: set [synthesis] min_decay_rate = 0.4",
    ] {
        assert!(err.contains(needle), "no {needle:?} in {err}");
    }
    assert!(!err.contains("leaves it"), "{err}");
    let text = std::fs::read_to_string(fixture("slow_recovery")).expect("reads");
    let fixed = tmp.path().join("fixed.toml");
    let text = text.replace("[synthesis]\n", "[synthesis]\nmin_decay_rate = 0.4\n");
    std::fs::write(&fixed, text).expect("writes");
    let o = main_job(&fixed);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "the lever named fixes it: {err}");
    assert!(out.exists());
}

/// 4f: n_r = 0 on a fixed-base arm with its root welded: the error names the weld that
/// holds nothing (the root is fixed already) and the one that holds every joint, and
/// points at both tables.
#[test]
fn nothing_to_control_names_and_points_at_the_welds_responsible() {
    let spec = "weld_root_fixed_base";
    let err = lin_err("robots/three_link.urdf", spec);
    assert_eq!(
        code(&err),
        "hinfgen::linearize::nothing_to_control",
        "{err}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains("`root` holds nothing new: its link is already fixed to the world")
            && msg.contains("`hand` alone holds every degree of freedom (3 of 3)"),
        "{msg}"
    );
    let labels: Vec<String> = err
        .labels()
        .into_iter()
        .flatten()
        .filter_map(|l| l.label().map(str::to_string))
        .collect();
    assert_eq!(labels.len(), 2, "{labels:?}");
    assert!(labels[0].starts_with("`root`") && labels[1].starts_with("`hand`"));
    let text = std::fs::read_to_string(fixture(spec)).expect("reads");
    for (l, name) in err.labels().into_iter().flatten().zip(["root", "hand"]) {
        assert!(
            text[l.offset()..].starts_with(&format!("[[constraint]]\nname = \"{name}\"")),
            "{name}"
        );
    }
    let h = help(&err);
    assert!(h.contains("`root` holds nothing and can go"), "{h}");
}

/// 4g: solo12 with straight legs (init's q₀ = 0): the weakly controllable mode is blamed
/// on the singular posture, with the legs named and the knees to bend, not on a missing
/// motor.
#[test]
fn straight_legs_are_named_as_a_singular_posture() {
    let err = design_err("robots/solo12.urdf", "solo12_straight_legs");
    let h = help(&err);
    assert_eq!(code(&err), "hinfgen::synthesis::no_solution", "{err}");
    for needle in [
        "the posture is singular",
        "`FL_FOOT` (FL_HAA, FL_HFE, FL_KFE)",
        "`HR_FOOT` (HR_HAA, HR_HFE, HR_KFE)",
        "Bend the knees in [operating_point] q",
    ] {
        assert!(h.contains(needle), "no {needle:?} in {h}");
    }
    assert!(!h.contains("a motor on a joint"), "{h}");
    assert!(!h.contains("but;"), "{h}");
}

/// 4d: when the gain bounds limit the decay rate, the help names the α that designs, the
/// bounds, and the sample rate they then meet; the α named designs, and `tune = "auto"`
/// on the same spec without its decay rate finds a combination that holds.
#[test]
fn two_limits_meeting_are_named_and_tune_resolves_them() {
    let e = design_err("robots/three_link.urdf", "decay_rate_bounded");
    assert_eq!(code(&e), "hinfgen::synthesis::decay_rate", "{e}");
    let h = help(&e);
    assert!(
        h.contains("two limits meet") && h.contains("1000 Hz"),
        "{h}"
    );
    assert!(h.contains("max_gain_kr = 5000, max_gain_l = 50"), "{h}");
    let DesignError::DecayRateInfeasible(info) = &e else {
        panic!("{e}")
    };
    let named = info.largest_feasible.expect("a positive α is named");
    assert!(named > 0.5 && named < 3.0, "{named}");
    // the α named designs with the same bounds
    let inp = load("robots/three_link.urdf", "decay_rate_bounded");
    let mut opts = DesignOptions::from_spec(&inp.spec);
    opts.solve.decay_rate = named;
    design(&inp.urdf.model, &inp.spec, &opts, |_, _| {}).expect("the α named designs");
    // tune = "auto" with the decay rate left out: a design that holds
    let text = std::fs::read_to_string(fixture("decay_rate_bounded")).unwrap();
    let text = text.replace("min_decay_rate = 3.0", "tune = \"auto\"");
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("tuned.toml");
    std::fs::write(&spec, text).unwrap();
    let inp = inputs::load(&root().join("robots/three_link.urdf"), Some(&spec)).unwrap();
    let out = hinfgen::job::MainJob::new()
        .simulate(false)
        .run(&inp, &hinfgen::job::Silent)
        .expect("tune finds a combination that holds");
    let t = out.tuning.expect("tuned");
    assert!(
        t.chosen.min_decay_rate >= hinfgen::job::tune::ALPHA_FLOOR,
        "{t:?}"
    );
    assert_eq!(
        t.chosen.max_gain_kr,
        Some(5000.0),
        "the bounds written are kept"
    );
    assert!(out.gate.holds());
}
