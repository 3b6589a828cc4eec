//! Timing of the nonlinear closed-loop simulator (not a test), on the shipped quadruped
//! (`generated/quadruped/design.json` with `robots/quadruped.urdf`):
//!
//! * one plant acceleration (KKT solve with Baumgarte terms), µs;
//! * 20 s of robot time (20 000 samples at 1 kHz, one RK4 step each, the controller in
//!   the loop) — the aim is under 1 s of one core; reported as samples per second;
//! * the whole default experiment set (rayon, all cores), s;
//! * per shipped robot, one acceleration at a state off q₀ with the design's KKT solve (the
//!   SVD) and the simulator's (the pivoted QR, `KktSolve::PivotedQr`), and their ratio,
//!   measured in the same run, with the largest difference of the two accelerations.
//!
//! `cargo bench --bench simulate` (best of several rounds; the machine may be shared).

use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use hinfgen::dynamics::{ConstrainedPlant, KktSolve, RobotPlant};
use hinfgen::simulate::{
    run_experiments, simulate, Baumgarte, Experiment, ExperimentOptions, Scenario, SimOptions,
};
use nalgebra::DVector;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let inputs = hinfgen::inputs::load(&root.join("robots/quadruped.urdf"), None)
        .expect("robots/quadruped.urdf loads");
    let design = hinfgen::config::load_design(&root.join("generated/quadruped/design.json"))
        .expect("generated/quadruped/design.json");
    let model = &inputs.urdf.model;
    let q0 = DVector::from_column_slice(&design.q0);
    let robot = RobotPlant::new(model, &inputs.spec, &q0).expect("plant builds");
    let plant = robot.clone().with_baumgarte(Baumgarte::default());

    // One acceleration.
    let v = DVector::from_fn(model.nv, |i, _| 0.1 * (i as f64 + 1.0).sin());
    let tau = DVector::from_column_slice(&design.u0);
    let w = DVector::from_element(1, 1.0);
    let best = per_acceleration(&plant, &q0, &v, &tau, &w);
    println!("plant acceleration (KKT + Baumgarte), quadruped: {best:.2} µs");

    // 20 s of robot time with a push.
    let mut s = Scenario::at_rest(q0.clone(), model.nv, 1, 20.0);
    s.push = vec![10.0];
    s.feedthrough = false;
    let opts = SimOptions::default();
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        let r = simulate(&design, &plant, &s, &opts).expect("runs");
        best = best.min(t.elapsed().as_secs_f64());
        assert!(r.failure.is_none());
    }
    println!(
        "closed loop, 20 s of robot time (20 000 samples, 1 RK4 step each): {best:.3} s on one core = {:.0} samples/s ({:.1}× real time)",
        20_000.0 / best,
        20.0 / best
    );

    // The whole default set.
    let t = Instant::now();
    let report = run_experiments(
        &robot,
        &design,
        Experiment::All,
        &ExperimentOptions::default(),
        &|_, _| {},
    )
    .expect("experiments run");
    println!(
        "default experiment set: {} runs in {:.2} s wall on {} threads (push limit {:.2} N, residual {:.1e})",
        report.timings.runs,
        t.elapsed().as_secs_f64(),
        rayon::current_num_threads(),
        report.figures.push.as_ref().map_or(f64::NAN, |p| p.limit),
        report.figures.constraint_residual_max
    );

    kkt_ratios(root);
}

/// Best-of-rounds time (µs) of one acceleration of `plant` at (q, v, u, w).
fn per_acceleration(
    plant: &RobotPlant<'_>,
    q: &DVector<f64>,
    v: &DVector<f64>,
    u: &DVector<f64>,
    w: &DVector<f64>,
) -> f64 {
    let n = 5_000;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..n {
            black_box(
                plant
                    .acceleration(black_box(q), v, u, w)
                    .expect("evaluates"),
            );
        }
        best = best.min(t.elapsed().as_secs_f64() * 1e6 / n as f64);
    }
    best
}

/// The KKT solve of the design (SVD) against the simulator's (pivoted QR), per robot.
fn kkt_ratios(root: &Path) {
    println!("KKT solve per acceleration (with Baumgarte), SVD (the design's) vs pivoted QR (the simulator's):");
    for robot in ["three_link", "quadruped", "bolt", "solo12"] {
        let inputs = hinfgen::inputs::load(&root.join(format!("robots/{robot}.urdf")), None)
            .expect("the shipped robot loads");
        let design =
            hinfgen::config::load_design(&root.join(format!("generated/{robot}/design.json")))
                .expect("its design");
        let model = &inputs.urdf.model;
        let q0 = DVector::from_column_slice(&design.q0);
        let svd = RobotPlant::new(model, &inputs.spec, &q0)
            .expect("plant builds")
            .with_baumgarte(Baumgarte::default());
        let qr = svd.clone().with_kkt(KktSolve::PivotedQr);
        // a state off q₀ and off rest, so every term of the solve is at work
        let dq = DVector::from_fn(model.nv, |i, _| 0.01 * (i as f64 + 1.0).cos());
        let q = hinfgen::dynamics::integrate(model, &q0, &dq, 1.0).expect("integrates");
        let v = DVector::from_fn(model.nv, |i, _| 0.1 * (i as f64 + 1.0).sin());
        let u = DVector::from_column_slice(&design.u0);
        let w = DVector::from_element(design.disturbance_names.len(), 1.0);
        let a = svd.acceleration(&q, &v, &u, &w).expect("evaluates");
        let b = qr.acceleration(&q, &v, &u, &w).expect("evaluates");
        let diff = (&a - &b).amax() / a.amax().max(1.0);
        let (t_svd, t_qr) = (
            per_acceleration(&svd, &q, &v, &u, &w),
            per_acceleration(&qr, &q, &v, &u, &w),
        );
        println!(
            "  {robot}: {} rows, {t_svd:.2} µs vs {t_qr:.2} µs = {:.2}× (accelerations differ by {diff:.1e} relative)",
            svd.rows.len(),
            t_svd / t_qr
        );
    }
}
