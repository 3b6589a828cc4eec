//! The simulator against independent data: the shipped quadruped design in closed loop with
//! the nonlinear plant, computed with Pinocchio 4.1 and the generated crate's own step
//! (`tests/fixtures/nonlinear/`, copied from the project's reference data; each file's
//! `experiment`, `plant` and `controller` fields say how: feet held in x and z, Baumgarte
//! 2·50 J v + 50² h, RK4 with one 1 ms step per sample, torque held, no joint damping in
//! this URDF, a push on the body's centre of mass as a force only).
//!
//! The reference evaluates w(t) at t, t, t, t + h for the four RK4 stages (found here: with
//! that convention every q matches to round-off, 1e-14 rad). hinfgen's default is the
//! classical t, t + h/2, t + h/2, t + h, which differs from it by an O(h) error in the
//! impulse of w: a few 1e-4 of the peak.

use hinfgen::codegen::StoredDesign;
use hinfgen::dynamics::RobotPlant;
use hinfgen::simulate::{simulate, Baumgarte, DisturbanceTiming, Scenario, SimOptions};
use nalgebra::DVector;
use serde::Deserialize;

#[derive(Deserialize)]
struct Reference {
    experiment: String,
    plant: String,
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    u: Vec<Vec<f64>>,
    constraint_residual_max: f64,
}

use super::common::root;

/// max |q − q_ref| (rad or m), the reference's peak ‖q − q₀‖∞, max |τ − τ_ref|.
fn compare(amplitude: f64, file: &str, timing: DisturbanceTiming) -> (f64, f64, f64) {
    let fx = root().join("tests/fixtures/nonlinear");
    let text = std::fs::read_to_string(fx.join("quadruped.design.json")).expect("fixture");
    let design = StoredDesign::from_json("quadruped.design.json", &text).expect("format 3 reads");
    let r: Reference =
        serde_json::from_str(&std::fs::read_to_string(fx.join(file)).expect("fixture"))
            .expect("reference json");
    assert!(r.experiment.contains(&format!("{amplitude}")));
    assert!(
        r.plant.contains("2\u{b7}50 J v + 50\u{b2} h"),
        "{}",
        r.plant
    );
    let inputs = hinfgen::inputs::load(&root().join("robots/quadruped.urdf"), None).expect("loads");
    hinfgen::simulate::check_design(&inputs, &design).expect("fits");
    let model = &inputs.urdf.model;
    let q0 = DVector::from_column_slice(&design.q0);
    let plant = RobotPlant::new(model, &inputs.spec, &q0)
        .expect("plant")
        .with_baumgarte(Baumgarte {
            alpha: 50.0,
            beta: 50.0,
        });
    let mut sc = Scenario::at_rest(q0, model.nv, 1, 20.0);
    sc.push = vec![amplitude];
    sc.feedthrough = false;
    sc.record_every = 100;
    let opts = SimOptions {
        substeps: 1,
        disturbance_timing: timing,
        ..SimOptions::default()
    };
    let run = simulate(&design, &plant, &sc, &opts).expect("runs");
    assert!(run.failure.is_none());
    assert_eq!(run.t.len(), r.t.len());
    let peak =
        r.q.iter()
            .map(|q| {
                q.iter()
                    .zip(&design.q0)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
    let (mut qerr, mut uerr) = (0.0_f64, 0.0_f64);
    for k in 0..r.t.len() {
        assert!((run.t[k] - r.t[k]).abs() < 1e-9);
        for (a, b) in r.q[k].iter().zip(&run.q[k]) {
            qerr = qerr.max((a - b).abs());
        }
        for (a, b) in r.u[k].iter().zip(&run.u[k]) {
            uerr = uerr.max((a - b).abs());
        }
    }
    assert!(run.residual_max <= 1e-8);
    assert!(r.constraint_residual_max <= 1e-8);
    eprintln!("{file} {timing:?}: max |q − q_ref| = {qerr:.3e} (peak {peak:.3e}), max |τ − τ_ref| = {uerr:.3e}, residual {:.2e} (reference {:.2e})", run.residual_max, r.constraint_residual_max);
    (qerr, peak, uerr)
}

#[test]
fn push_10n_reproduces_pinocchio() {
    let (q, peak, u) = compare(
        10.0,
        "quadruped_push_10N.json",
        DisturbanceTiming::ReferenceStages,
    );
    assert!(q <= 1e-6 * peak, "{q:e} vs peak {peak:e}");
    assert!(u <= 1e-9, "{u:e}");
    let (q, peak, _) = compare(10.0, "quadruped_push_10N.json", DisturbanceTiming::Stages);
    assert!(
        q <= 1e-3 * peak,
        "classical RK4 stages: {q:e} vs peak {peak:e}"
    );
}

#[test]
fn push_40n_reproduces_pinocchio() {
    let (q, peak, u) = compare(
        40.0,
        "quadruped_push_40N.json",
        DisturbanceTiming::ReferenceStages,
    );
    assert!(q <= 1e-6 * peak, "{q:e} vs peak {peak:e}");
    assert!(u <= 1e-8, "{u:e}");
}
