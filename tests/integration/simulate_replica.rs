//! The controller in the simulator's loop is the generated crate's `Controller::step`, bit
//! for bit: each shipped crate's `src/controller.rs` is compiled into this test and fed the
//! same measurements as [`hinfgen::simulate::controller::LoopController`] (the replay the
//! crate's own tests use, then measurements from a nonlinear closed-loop run).

use hinfgen::codegen::{reference, StoredDesign};
use hinfgen::dynamics::RobotPlant;
use hinfgen::simulate::controller::{LoopController, Sensors};
use hinfgen::simulate::{simulate, Baumgarte, Scenario, SimOptions};
use nalgebra::DVector;

#[allow(dead_code, clippy::all)]
mod quadruped {
    include!("../../generated/quadruped/src/controller.rs");
}
#[allow(dead_code, clippy::all)]
mod three_link {
    include!("../../generated/three_link/src/controller.rs");
}
#[allow(dead_code, clippy::all)]
mod three_link_paper {
    include!("../../generated/three_link_paper/src/controller.rs");
}

use super::common::root;

fn design(robot: &str) -> StoredDesign {
    hinfgen::config::load_design(&root().join("generated").join(robot).join("design.json"))
        .expect("valid design.json")
}

/// Measurements of a nonlinear closed-loop run (a push of 5 units, D₂ w in the sensors).
fn closed_loop_measurements(robot: &str, d: &StoredDesign, steps: usize) -> Vec<Vec<f64>> {
    let inputs = hinfgen::inputs::load(&root().join(format!("robots/{robot}.urdf")), None)
        .expect("robot loads");
    let model = &inputs.urdf.model;
    let q0 = DVector::from_column_slice(&d.q0);
    let plant = RobotPlant::new(model, &inputs.spec, &q0)
        .expect("plant")
        .with_baumgarte(Baumgarte::default());
    let mut s = Scenario::at_rest(
        q0,
        model.nv,
        d.disturbance_names.len(),
        steps as f64 / d.sample_rate_hz,
    );
    s.push = vec![5.0; d.disturbance_names.len()];
    s.record_every = 1;
    let run = simulate(d, &plant, &s, &SimOptions::default()).expect("runs");
    let mut sensors = Sensors::new(d, model).expect("sensors");
    run.q
        .iter()
        .zip(&run.v)
        .zip(&run.t)
        .map(|((q, v), t)| {
            let mut y = vec![0.0; d.sensor_names.len()];
            let w: Vec<f64> = vec![5.0 * (-t).exp(); d.disturbance_names.len()];
            sensors
                .measure(
                    model,
                    &DVector::from_column_slice(q),
                    &DVector::from_column_slice(v),
                    &w,
                    &mut y,
                )
                .expect("measures");
            y
        })
        .collect()
}

macro_rules! replica_test {
    ($name:ident, $robot:literal, $m:ident) => {
        #[test]
        fn $name() {
            let d = design($robot);
            let mut ys = reference::trajectory(&d, 500).y;
            ys.extend(closed_loop_measurements($robot, &d, 300));
            let mut ours = LoopController::new(&d);
            let mut theirs = $m::Controller::new();
            for (k, y) in ys.iter().enumerate() {
                let a = ours.step(y);
                let yy: [f64; $m::P] = y.as_slice().try_into().expect("n_y");
                let b = theirs.step(&yy).expect("finite");
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a), bits(&b), "{} sample {k}: {a:?} vs {b:?}", $robot);
            }
        }
    };
}

replica_test!(quadruped_is_bit_identical, "quadruped", quadruped);
replica_test!(three_link_is_bit_identical, "three_link", three_link);
replica_test!(
    three_link_paper_is_bit_identical,
    "three_link_paper",
    three_link_paper
);
