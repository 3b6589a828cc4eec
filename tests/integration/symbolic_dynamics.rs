//! The symbolic dynamics (graph → tape) against the numeric, Pinocchio-checked stage:
//! every fixture URDF and random trees (fixed, planar and floating bases).
//!
//! Tolerance per entry: |symbolic − numeric| ≤ 1e-10 · max(1, |numeric|).

use hinfgen::dynamics::{self, Workspace};
use hinfgen::model::{JointKind, Model};
use hinfgen::symbolic::{Expr, SymbolicModel, Tape};
use nalgebra::{DVector, Vector3};
use proptest::prelude::*;

const TOL: f64 = 1e-10;
const G: Vector3<f64> = Vector3::new(0.3, -0.2, -9.81);

/// Every quantity as one flat list of outputs, in a fixed order, and the same list
/// computed numerically.
struct Quantities {
    tape: Tape,
    nv: usize,
}

fn points(model: &Model) -> Vec<(usize, Vector3<f64>)> {
    (0..model.frames.len())
        .map(|f| (f, Vector3::new(0.05 * f as f64, -0.1, 0.2)))
        .collect()
}

fn build(model: &Model) -> Quantities {
    let mut s = SymbolicModel::new(model).unwrap();
    let a = s.symbols("a", model.nv);
    let mut out: Vec<Expr> = Vec::new();
    for row in s.mass_matrix() {
        out.extend(row);
    }
    out.extend(s.nonlinear_effects(&G));
    out.extend(s.rnea(Some(&a), &G).unwrap());
    out.extend(s.damping_torque());
    for (f, p) in points(model) {
        out.extend(s.frame_point(f, &p).unwrap());
        for c in s.point_jacobian(f, &p).unwrap() {
            out.extend(c);
        }
        out.extend(s.point_jdot_v(f, &p).unwrap());
    }
    let mut inputs = s.q().to_vec();
    inputs.extend_from_slice(s.v());
    inputs.extend_from_slice(&a);
    let tape = Tape::compile(s.graph(), &inputs, &out).unwrap();
    Quantities { tape, nv: model.nv }
}

fn numeric(model: &Model, q: &DVector<f64>, v: &DVector<f64>, a: &DVector<f64>) -> Vec<f64> {
    let mut ws = Workspace::new(model).unwrap();
    let mut out = Vec::new();
    let h = ws.mass_matrix(model, q).unwrap().clone();
    for i in 0..model.nv {
        for k in 0..model.nv {
            out.push(h[(i, k)]);
        }
    }
    out.extend(ws.nonlinear_effects(model, q, v, &G).unwrap().iter());
    out.extend(ws.inverse_dynamics(model, q, v, a, &G).unwrap().iter());
    out.extend(dynamics::joint_damping_torque(model, v).unwrap().iter());
    ws.forward_kinematics_velocity(model, q, v).unwrap();
    for (f, p) in points(model) {
        out.extend(ws.frame_point(model, f, &p).unwrap().iter());
        let j = ws.frame_jacobian_linear(model, f, &p).unwrap();
        for k in 0..model.nv {
            out.extend(j.column(k).iter());
        }
        out.extend(ws.frame_jdot_v_linear(model, f, &p).unwrap().iter());
    }
    out
}

/// Worst scaled error of the symbolic quantities at (q, v, a).
fn worst_error(
    model: &Model,
    qs: &Quantities,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
) -> f64 {
    assert_eq!(qs.nv, model.nv);
    let mut x: Vec<f64> = q.iter().copied().collect();
    x.extend(v.iter());
    x.extend(a.iter());
    let sym = qs.tape.eval(&x).unwrap();
    let num = numeric(model, q, v, a);
    assert_eq!(sym.len(), num.len());
    sym.iter()
        .zip(&num)
        .map(|(s, n)| (s - n).abs() / n.abs().max(1.0))
        .fold(0.0, f64::max)
}

fn load(path: &str) -> Model {
    let text = std::fs::read_to_string(path).unwrap();
    Model::from_urdf(&urdf_rs::read_from_string(&text).unwrap()).unwrap()
}

#[test]
fn fixtures_agree_with_numeric_dynamics() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/urdf");
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "urdf"))
        .collect();
    names.sort();
    assert!(names.len() >= 7);
    for path in names {
        let model = load(path.to_str().unwrap());
        let qs = build(&model);
        let mut worst: f64 = 0.0;
        for t in 0..5 {
            let f = |i: usize, s: f64| (((i * 7 + t * 13) as f64) * 0.37).sin() * s;
            let q = DVector::from_fn(model.nq, |i, _| f(i, 2.0));
            let v = DVector::from_fn(model.nv, |i, _| f(i + 3, 1.5));
            let a = DVector::from_fn(model.nv, |i, _| f(i + 5, 3.0));
            worst = worst.max(worst_error(&model, &qs, &q, &v, &a));
        }
        println!("{}: worst scaled error {worst:.2e}", path.display());
        assert!(worst <= TOL, "{}: {worst:e}", path.display());
    }
}

use crate::common::{random_model, Draw};

fn random_state(
    model: &Model,
    xs: &[f64],
    unit_quaternion: bool,
) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    let mut d = Draw { xs, at: 0 };
    let mut q = DVector::from_fn(model.nq, |_, _| 2.0 * d.next());
    for j in &model.joints {
        if matches!(j.kind, JointKind::Floating) {
            let r = d.rotation();
            // An unnormalized quaternion exercises the normalization inside R(q).
            let s = if unit_quaternion { 1.0 } else { 0.5 + d.unit() };
            q[j.idx_q + 3] = r.i * s;
            q[j.idx_q + 4] = r.j * s;
            q[j.idx_q + 5] = r.k * s;
            q[j.idx_q + 6] = r.w * s;
        }
    }
    let v = DVector::from_fn(model.nv, |_, _| 2.0 * d.next());
    let a = DVector::from_fn(model.nv, |_, _| 3.0 * d.next());
    (q, v, a)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn random_trees_agree_with_numeric_dynamics(
        n in 1usize..=6,
        base in 0u8..4,
        xs in prop::collection::vec(-1.0f64..1.0, 400),
        unit in any::<bool>(),
    ) {
        let model = random_model(n, base, &xs[..300]);
        let qs = build(&model);
        let (q, v, a) = random_state(&model, &xs[300..], unit);
        let worst = worst_error(&model, &qs, &q, &v, &a);
        prop_assert!(worst <= TOL, "base {} n {}: {:e}", base, n, worst);
    }
}
