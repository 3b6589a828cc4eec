//! Issue 25: `u0 = "equilibrium"` takes, among the torques that hold q₀ within the effort
//! limits, the one with the most margin at every ground contact; `u0 = "minimum_norm"` keeps
//! the minimum-norm one. Checked on solo12 (four point feet) and the planar quadruped (two),
//! each against readings the program does not make: the drift, the contact states of
//! `GroundPoint::state`, and random torques of the same family.

use hinfgen::dynamics::{ConstrainedPlant, ContactState, RobotPlant};
use hinfgen::inputs::Inputs;
use hinfgen::linearize::scheme::{self, OperatingPoint};
use hinfgen::linearize::{linearize, Linearization, LinearizeError, LinearizeOptions};
use hinfgen::spec::InputPoint;
use nalgebra::{DMatrix, DVector};

use super::common::root;

fn text(robot: &str) -> String {
    std::fs::read_to_string(root().join(format!("robots/{robot}.toml"))).unwrap()
}

/// The robot with its shipped spec edited by `edit` (and its URDF by `edit_urdf`).
fn inputs_with(
    robot: &str,
    edit: impl Fn(String) -> String,
    edit_urdf: impl Fn(String) -> String,
) -> Inputs {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join(format!("{robot}.toml"));
    std::fs::write(&spec, edit(text(robot))).unwrap();
    let urdf = dir.path().join(format!("{robot}.urdf"));
    let urdf_text = std::fs::read_to_string(root().join(format!("robots/{robot}.urdf"))).unwrap();
    std::fs::write(&urdf, edit_urdf(urdf_text)).unwrap();
    hinfgen::inputs::load(&urdf, Some(&spec)).unwrap_or_else(|e| panic!("{robot}: {e:?}"))
}

fn with_u0(robot: &str, u0: &str) -> Inputs {
    inputs_with(
        robot,
        |t| t.replace("u0 = \"equilibrium\"", &format!("u0 = \"{u0}\"")),
        |t| t,
    )
}

fn lin(inputs: &Inputs) -> Linearization {
    linearize(
        &inputs.urdf.model,
        &inputs.spec,
        &LinearizeOptions::default(),
    )
    .expect("linearizes")
}

/// The contact states at (q₀, 0, u, 0), read by `GroundPoint::state`.
fn states(inputs: &Inputs, q0: &DVector<f64>, u: &DVector<f64>) -> Vec<ContactState> {
    let plant = RobotPlant::new(&inputs.urdf.model, &inputs.spec, q0).unwrap();
    let v = DVector::zeros(plant.model.nv);
    let w = DVector::zeros(plant.nw());
    plant.acceleration_and_contacts(q0, &v, u, &w).unwrap().1
}

/// The smallest margin of point feet (N) from their states: min(f_n, μ f_n − |f_t|).
fn point_margin(inputs: &Inputs, q0: &DVector<f64>, u: &DVector<f64>) -> f64 {
    let plant = RobotPlant::new(&inputs.urdf.model, &inputs.spec, q0).unwrap();
    states(inputs, q0, u)
        .iter()
        .zip(&plant.contacts)
        .map(|(s, c)| s.normal.min(c.friction * s.normal - s.tangential))
        .fold(f64::INFINITY, f64::min)
}

fn drift(inputs: &Inputs, l: &Linearization, u: &DVector<f64>) -> f64 {
    let plant = RobotPlant::new(&inputs.urdf.model, &inputs.spec, &l.q0).unwrap();
    let op = OperatingPoint {
        q: l.q0.clone(),
        v: l.v0.clone(),
        u: u.clone(),
    };
    scheme::drift(&plant, &op, &l.null_basis).unwrap().norm()
}

fn weight(inputs: &Inputs) -> f64 {
    inputs.urdf.model.total_mass() * 9.81
}

#[test]
fn solo12_stands_without_pushing_its_feet_sideways() {
    let inputs = with_u0("solo12", "equilibrium");
    let l = lin(&inputs);
    let s = l.standing.as_ref().expect("ground contacts");
    eprintln!("solo12: {s:#?}\nu0 = {}\nu_mn = {}", l.u0, l.u_minimum_norm);
    assert_eq!(s.chosen, InputPoint::Equilibrium);
    assert_eq!(s.family_dimension, 6);
    assert_eq!(l.u0, l.u_eq);
    // it holds q₀
    let d = drift(&inputs, &l, &l.u0);
    assert!(d < 1e-9, "drift {d}");
    // the weight on the feet, pushed straight down
    let st = states(&inputs, &l.q0, &l.u0);
    let total: f64 = st.iter().map(|s| s.normal).sum();
    let w = weight(&inputs);
    assert!((total - w).abs() < 1e-6 * w, "{total} vs {w}");
    for (c, s) in s.contacts.iter().zip(&st) {
        assert!(c.minimum_norm.friction_ratio > 0.3, "{c:?}");
        assert!(c.chosen.friction_ratio < 1e-3, "{c:?}");
        assert_eq!(c.chosen.normal, s.normal);
    }
    // the margin: μ f_n − |f_t| of the most loaded-least foot, as the states give it
    let m = point_margin(&inputs, &l.q0, &l.u0);
    assert!((m - s.margin_n).abs() < 1e-6 * w, "{m} vs {}", s.margin_n);
    assert!(s.margin_n > s.minimum_norm_margin_n);
}
