//! Runs that stop once the sampled linear loop certifies the rest
//! (`hinfgen::simulate::certify`) report what the full-length runs report: on every
//! shipped robot, the push runs at the stored limits (the last that recovers, the first
//! that fails, on the floor and bolted) give the same verdicts, peaks, settling times,
//! torques and contact violations, and contact extremes within 1e-4 on the safe side
//! (a smaller least force, a larger friction ratio). Model-error runs, certified on the
//! scaled plant's own loop, report exactly the full runs' figures on a sample of scales.
//! The full experiment sets are compared in `benches/early_stop.rs`.

use hinfgen::codegen::StoredDesign;
use hinfgen::inputs::Inputs;
use hinfgen::simulate::certify::Certificate;
use hinfgen::simulate::experiments::{model_one, push_one, roa_one, Context, PushRun};
use hinfgen::simulate::{simulation_plant, ExperimentOptions};

use super::common::root;

fn load(robot: &str) -> (Inputs, StoredDesign) {
    let inputs = hinfgen::inputs::load(&root().join(format!("robots/{robot}.urdf")), None)
        .expect("robot loads");
    let d = hinfgen::config::load_design(&root().join("generated").join(robot).join("design.json"))
        .expect("valid design.json");
    (inputs, d)
}

/// The robot's design and plant, and the experiment options without and with early stops.
fn both_ways(robot: &str) -> (Inputs, StoredDesign, [ExperimentOptions; 2]) {
    let (inputs, d) = load(robot);
    let full = ExperimentOptions {
        early_stop: false,
        ..ExperimentOptions::default()
    };
    (inputs, d, [full, ExperimentOptions::default()])
}

/// The amplitudes at the stored push limits of channel 0 (both sides, floor and bolted).
fn limit_amplitudes(d: &StoredDesign) -> Vec<f64> {
    let p = d
        .simulation
        .as_ref()
        .and_then(|s| s.push.as_ref())
        .expect("stored push figures");
    let mut a = vec![p.limit, p.bolted_limit];
    a.extend(p.fails);
    a.extend(p.bolted_fails);
    a.retain(|x| *x > 0.0);
    a.sort_by(f64::total_cmp);
    a.dedup();
    a
}

fn same_run(robot: &str, full: &PushRun, early: &PushRun) {
    let what = format!("{robot} A = {}", full.amplitude);
    assert_eq!(full.recovered, early.recovered, "{what}");
    assert_eq!(full.bolted_recovered, early.bolted_recovered, "{what}");
    assert_eq!(full.contact_violation, early.contact_violation, "{what}");
    assert_eq!(full.peak, early.peak, "{what}");
    assert_eq!(full.peak_torque, early.peak_torque, "{what}");
    assert_eq!(full.settle_s, early.settle_s, "{what}");
    assert_eq!(full.limit_hit, early.limit_hit, "{what}");
    for (f, e) in full.contacts.iter().zip(&early.contacts) {
        if f == e {
            continue; // also where a foot lifted off: f_n ≤ 0, the ratio ∞
        }
        assert!(e.min_normal <= f.min_normal, "{what}: {e:?} vs {f:?}");
        assert!(
            e.max_friction_ratio >= f.max_friction_ratio,
            "{what}: {e:?} vs {f:?}"
        );
        assert!(
            f.min_normal - e.min_normal <= 1e-4 * f.min_normal.abs(),
            "{what}: {e:?} vs {f:?}"
        );
        assert!(
            e.max_friction_ratio - f.max_friction_ratio <= 1e-4 * f.max_friction_ratio.max(1e-3),
            "{what}: {e:?} vs {f:?}"
        );
    }
}

/// Returns (samples of the full runs, of the early-stopped ones).
fn compare(robot: &str) -> (usize, usize) {
    let (inputs, d, [full_opts, early_opts]) = both_ways(robot);
    let plant = simulation_plant(&inputs.urdf.model, &inputs.spec, &d).expect("plant");
    let full = Context::new(&plant, &d, &full_opts);
    let early = Context::new(&plant, &d, &early_opts);
    let (pf, pe) = (full.plant(), early.plant());
    let mut samples = (0, 0);
    for a in limit_amplitudes(&d) {
        for stop in [false, true] {
            let f = push_one(&full, &pf, 0, a, stop).expect("runs");
            let e = push_one(&early, &pe, 0, a, stop).expect("runs");
            same_run(robot, &f, &e);
        }
    }
    samples.0 += full.samples();
    samples.1 += early.samples();
    eprintln!(
        "{robot}: {} samples full, {} early-stopped",
        samples.0, samples.1
    );
    samples
}

#[test]
fn quadruped_early_stopped_pushes_report_the_full_runs_figures() {
    let (full, early) = compare("quadruped");
    // and they do stop early: a test that could not tell would pass on a no-op
    assert!(early * 10 < full * 8, "{early} of {full} samples");
}

#[test]
fn solo12_early_stopped_pushes_report_the_full_runs_figures() {
    compare("solo12");
}

/// The arm's slowest poles sit near the push's own rate (1/s): its forced response and
/// ζ nearly cancel, the bound stays wide and its runs mostly go to their end. What they
/// report must still be the full runs'.
#[test]
fn arms_early_stopped_pushes_report_the_full_runs_figures() {
    for robot in ["three_link", "three_link_paper"] {
        let (full, early) = compare(robot);
        assert!(early <= full, "{robot}: {early} of {full} samples");
    }
}

/// A sole's centre-of-pressure margin has no bound here: bolt's runs go to their end.
#[test]
fn a_robot_on_soles_is_not_certified() {
    let (inputs, d) = load("bolt");
    let plant = simulation_plant(&inputs.urdf.model, &inputs.spec, &d).expect("plant");
    assert!(Certificate::new(&d, &plant).is_none());
    let (inputs, d) = load("quadruped");
    let plant = simulation_plant(&inputs.urdf.model, &inputs.spec, &d).expect("plant");
    assert!(Certificate::new(&d, &plant).is_some());
}

/// Model-error runs at `scales` (each bolted, and stopping at its first violation) both
/// ways: the same figures, every one. Returns (samples of the full runs, of the early ones).
fn compare_model(robot: &str, scales: &[f64]) -> (usize, usize) {
    let (inputs, d, [full_opts, early_opts]) = both_ways(robot);
    let plant = simulation_plant(&inputs.urdf.model, &inputs.spec, &d).expect("plant");
    let full = Context::new(&plant, &d, &full_opts);
    let early = Context::new(&plant, &d, &early_opts);
    for &scale in scales {
        for stop in [false, true] {
            let f = model_one(&full, scale, stop).expect("runs");
            let e = model_one(&early, scale, stop).expect("runs");
            assert_eq!(f, e, "{robot} scale {scale}");
        }
    }
    eprintln!(
        "{robot}: {} samples full, {} early-stopped",
        full.samples(),
        early.samples()
    );
    (full.samples(), early.samples())
}

/// On the quadruped: held runs either side of 1 (they stop), one whose foot lifts off
/// (bolted it holds), one still settling at the end (2.6: it goes full length) and one
/// that does not hold.
#[test]
fn quadruped_early_stopped_model_errors_report_the_full_runs_figures() {
    let (full, early) = compare_model("quadruped", &[0.125, 0.6, 1.4, 2.6, 3.05]);
    assert!(early * 10 < full * 7, "{early} of {full} samples");
}

#[test]
fn solo12_early_stopped_model_errors_report_the_full_runs_figures() {
    compare_model("solo12", &[0.8, 1.2]);
}

/// Region-of-attraction runs keep only their verdict (they end within 2 % of their start,
/// never falling, and whether a foot left the floor): certified, they stop once the end is
/// known, before the deviation is inside the band. Both ways on the quadruped's smallest
/// region (base_z, both signs) and its pitch, with fewer bisections: the same brackets.
#[test]
fn quadruped_early_stopped_regions_of_attraction_are_the_full_runs() {
    let (inputs, d, [mut full_opts, mut early_opts]) = both_ways("quadruped");
    for o in [&mut full_opts, &mut early_opts] {
        o.roa_bisections = 3;
    }
    let plant = simulation_plant(&inputs.urdf.model, &inputs.spec, &d).expect("plant");
    let full = Context::new(&plant, &d, &full_opts);
    let early = Context::new(&plant, &d, &early_opts);
    let names = inputs.urdf.model.tangent_names();
    for coordinate in ["base_z", "base_pitch"] {
        let c = names
            .iter()
            .position(|n| n == coordinate)
            .unwrap_or_else(|| panic!("{coordinate} in {names:?}"));
        for sign in [1.0, -1.0] {
            let f = roa_one(&full, c, sign).expect("runs");
            let e = roa_one(&early, c, sign).expect("runs");
            assert_eq!(f, e, "{coordinate} {sign}");
        }
    }
    let (fs, es) = (full.samples(), early.samples());
    eprintln!("quadruped regions of attraction: {fs} samples full, {es} early-stopped");
    // the full runs stop too, halfway inside the band and nearly at rest: the certificate
    // saves the time from its stop to there (here a fifth)
    assert!(es * 10 < fs * 9, "{es} of {fs} samples");
}
