//! The nonlinear closed loop on every shipped robot (generated/<robot>/design.json with
//! robots/<robot>.urdf + .toml): small-amplitude agreement with the sampled linear loop,
//! the gate (three_link_paper, u0 = "zero", must be reported falling for want of the
//! gravity torque), RK4 at one step per sample against four substeps, and the constraint
//! residual.

use hinfgen::codegen::StoredDesign;
use hinfgen::dynamics::RobotPlant;
use hinfgen::inputs::Inputs;
use hinfgen::simulate::experiments::{linear_agreement, Context};
use hinfgen::simulate::gate::FallReason;
use hinfgen::simulate::{
    gate, simulate, simulation_plant, Baumgarte, ExperimentOptions, GateOptions, GateVerdict,
    RestPoint, Scenario, SimOptions,
};
use nalgebra::DVector;

use super::common::root;

fn load(robot: &str) -> (Inputs, StoredDesign) {
    let inputs = hinfgen::inputs::load(&root().join(format!("robots/{robot}.urdf")), None)
        .expect("robot loads");
    let d = hinfgen::config::load_design(&root().join("generated").join(robot).join("design.json"))
        .expect("valid design.json");
    hinfgen::simulate::check_design(&inputs, &d).expect("design fits the robot");
    (inputs, d)
}

fn agreement(robot: &str) {
    let (inputs, d) = load(robot);
    let opts = ExperimentOptions::default();
    let plant = simulation_plant(&inputs.urdf.model, &inputs.spec, &d).expect("plant");
    let ctx = Context::new(&plant, &d, &opts);
    let a = linear_agreement(&ctx).expect("runs");
    eprintln!("{robot}: {a:?}");
    assert!(!a.failed);
    assert!(a.within_2_percent, "{robot}: {a:?}");
    assert!(a.peak_difference <= 0.02 && a.l2_difference <= 0.02);
}

fn holds(robot: &str) {
    let (inputs, d) = load(robot);
    let plant = simulation_plant(&inputs.urdf.model, &inputs.spec, &d).expect("plant");
    let rest = RestPoint::evaluate(&plant, &d).expect("the drift at x₀");
    let g = gate(&plant, &d, &rest, &GateOptions::default()).expect("runs");
    eprintln!("{robot}: {}", g.describe());
    assert!(g.holds(), "{robot}: {g:?}");
    assert!(g.drift_norm < 1e-6);
    assert!(
        g.constraint_residual_max <= 1e-8,
        "{}",
        g.constraint_residual_max
    );
}

#[test]
fn quadruped_agrees_with_the_linear_model_and_holds() {
    agreement("quadruped");
    holds("quadruped");
}

#[test]
fn three_link_agrees_with_the_linear_model_and_holds() {
    agreement("three_link");
    holds("three_link");
}

#[test]
fn three_link_paper_agrees_with_the_linear_model_and_holds() {
    agreement("three_link_paper");
    holds("three_link_paper");
}

/// The paper's own choice, u0 = "zero", designed and stored as the main job would.
#[test]
fn three_link_paper_falls_for_want_of_the_gravity_torque() {
    let inputs = hinfgen::inputs::load(
        &root().join("robots/three_link_paper.urdf"),
        Some(&root().join("tests/fixtures/specs/three_link_paper_u0_zero.toml")),
    )
    .expect("robot loads");
    let opts = hinfgen::design::DesignOptions::from_spec(&inputs.spec);
    let design = hinfgen::design::design(&inputs.urdf.model, &inputs.spec, &opts, |_, _| {})
        .expect("a design on the linear model");
    let d = hinfgen::codegen::store(&inputs, &design).expect("stored");
    let plant = simulation_plant(&inputs.urdf.model, &inputs.spec, &d).expect("plant");
    let rest = RestPoint::of(&design.linearization);
    // What the design holds is what the stored design alone gives (hinfgen simulate's gate).
    let again = RestPoint::evaluate(&plant, &d).expect("the drift at x₀");
    assert!((&again.drift - &rest.drift).amax() <= 1e-9 * rest.drift.amax());
    assert!((&again.u_eq - &rest.u_eq).amax() <= 1e-9 * rest.u_eq.amax());
    let g = gate(&plant, &d, &rest, &GateOptions::default()).expect("runs");
    eprintln!("three_link_paper: {}", g.describe());
    assert!(!g.holds());
    let GateVerdict::LeavesRest { at_s, reason } = &g.verdict else {
        panic!("expected a fall at rest: {g:?}");
    };
    assert!(*at_s < 0.3, "left x₀ at {at_s} s");
    let FallReason::Drift {
        missing_torque,
        u0_zero,
        drift_norm,
        ..
    } = reason
    else {
        panic!("expected the drift as the reason: {reason:?}");
    };
    assert!(*u0_zero);
    assert!(*drift_norm > 1.0);
    assert_eq!(missing_torque.len(), 1);
    assert_eq!(missing_torque[0].0, "joint1");
    assert!(
        (missing_torque[0].1 + 75.4).abs() < 0.05,
        "{missing_torque:?}"
    );
    assert!(g.describe().contains("joint1 -75.4"), "{}", g.describe());
}

#[test]
fn one_rk4_step_per_sample_agrees_with_four_substeps() {
    let (inputs, d) = load("quadruped");
    let model = &inputs.urdf.model;
    let q0 = DVector::from_column_slice(&d.q0);
    let mut s = Scenario::at_rest(q0.clone(), model.nv, 1, 5.0);
    // Large enough to leave the linear regime (the shipped quadruped, bolted, recovers up
    // to 610 N).
    s.push = vec![400.0];
    s.feedthrough = false;
    s.record_every = 10;
    let mut runs = Vec::new();
    for substeps in [1, 4] {
        let plant = RobotPlant::new(model, &inputs.spec, &q0)
            .expect("plant")
            .with_baumgarte(Baumgarte::default());
        let opts = SimOptions {
            substeps,
            ..SimOptions::default()
        };
        runs.push(simulate(&d, &plant, &s, &opts).expect("runs"));
    }
    let (a, b) = (&runs[0], &runs[1]);
    assert!(a.failure.is_none() && b.failure.is_none());
    assert!(a.peak_deviation > 0.1, "a real push: {}", a.peak_deviation);
    let mut worst: f64 = 0.0;
    for (qa, qb) in a.q.iter().zip(&b.q) {
        for (x, y) in qa.iter().zip(qb) {
            worst = worst.max((x - y).abs());
        }
    }
    eprintln!(
        "1 vs 4 substeps: max |Δq| = {worst:.3e}, residuals {:.2e} {:.2e}",
        a.residual_max, b.residual_max
    );
    // RK4's error per step is O((|λ|max T)^5): with the fastest pole at 237 rad/s and
    // T = 1 ms, a few 1e-8 of a 0.1 rad excursion
    assert!(
        worst <= 1e-6 * a.peak_deviation,
        "{worst:e} of {}",
        a.peak_deviation
    );
    assert!(a.residual_max <= 1e-8 && b.residual_max <= 1e-8);
}
