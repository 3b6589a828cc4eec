//! Timing of the symbolic stage (not a test): solo12's mass matrix + bias forces as
//! emitted straight-line Rust (`benches/generated/solo12_model.rs`, kept fresh by
//! `tests/symbolic_emit.rs`) and as a tape, against the numeric CRBA + RNEA through a
//! reused `Workspace`, in the same run; and the operation counts before and after CSE.
//! Run with `cargo bench --bench symbolic`.

use std::hint::black_box;
use std::time::Instant;

use hinfgen::dynamics::Workspace;
use hinfgen::model::Model;
use hinfgen::symbolic::{Expr, SymbolicModel, Tape};
use nalgebra::{DVector, Vector3};

#[allow(dead_code)]
#[rustfmt::skip]
#[path = "generated/solo12_model.rs"]
mod solo12_model;

/// Median µs per call of `f` over `batches` batches of `per_batch` calls.
fn time_us(mut f: impl FnMut(), per_batch: usize, batches: usize) -> f64 {
    for _ in 0..per_batch {
        f();
    }
    let mut samples: Vec<f64> = (0..batches)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..per_batch {
                f();
            }
            t.elapsed().as_secs_f64() * 1e6 / per_batch as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[batches / 2]
}

fn main() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/urdf/solo12.urdf"
    );
    let text = std::fs::read_to_string(path).expect("solo12.urdf");
    let model = Model::from_urdf(&urdf_rs::read_from_string(&text).expect("urdf")).expect("model");
    let gravity = Vector3::new(0.0, 0.0, -9.81);
    let (nq, nv) = (model.nq, model.nv);
    assert_eq!((nq, nv), (12, 12));
    let qv: Vec<f64> = (0..nq).map(|i| 0.3 * ((i as f64) * 0.7).sin()).collect();
    let vv: Vec<f64> = (0..nv).map(|i| 0.5 * ((i as f64) * 1.3).cos()).collect();
    let q = DVector::from_column_slice(&qv);
    let v = DVector::from_column_slice(&vv);
    let qa: [f64; 12] = qv.clone().try_into().expect("12");
    let va: [f64; 12] = vv.clone().try_into().expect("12");

    // Graph and op counts.
    let t0 = Instant::now();
    let mut s = SymbolicModel::new(&model).expect("symbolic");
    let h: Vec<Expr> = s.mass_matrix().into_iter().flatten().collect();
    let nle = s.nonlinear_effects(&gravity);
    let build_ms = t0.elapsed().as_secs_f64() * 1e3;
    let g = s.graph();
    let ch = g.op_counts(&h).expect("counts");
    let cb = g.op_counts(&nle).expect("counts");
    let mut both = h.clone();
    both.extend(&nle);
    let call = g.op_counts(&both).expect("counts");
    println!(
        "solo12 (nq = nv = 12), graph built in {build_ms:.1} ms, {} nodes",
        g.len()
    );
    println!("operation counts (tree = no sharing, before CSE; dag = after CSE):");
    for (what, c) in [("H(q)", ch), ("c(q,v)", cb), ("H + c", call)] {
        println!(
            "  {what:8} tree {:>10}  dag {:>6}  ({:.1}x fewer; {} sin/cos)",
            c.tree,
            c.dag,
            c.tree as f64 / c.dag as f64,
            c.transcendental
        );
    }

    let mut inputs = s.q().to_vec();
    inputs.extend_from_slice(s.v());
    let tape = Tape::compile(s.graph(), &inputs, &both).expect("tape");
    let mut regs = tape.scratch();
    let mut out = vec![0.0; both.len()];
    let mut x = qv.clone();
    x.extend(&vv);

    // Cross-check before timing.
    let mut ws = Workspace::new(&model).expect("workspace");
    let hn = ws.mass_matrix(&model, &q).expect("crba").clone();
    let bn = ws
        .nonlinear_effects(&model, &q, &v, &gravity)
        .expect("rnea")
        .clone();
    let he = solo12_model::mass_matrix(&qa);
    let be = solo12_model::bias(&qa, &va);
    let damping = hinfgen::dynamics::joint_damping_torque(&model, &v).expect("damping");
    let mut err: f64 = 0.0;
    for i in 0..12 {
        err = err.max((be[i] - (bn[i] - damping[i])).abs());
        for k in 0..12 {
            err = err.max((he[i][k] - hn[(i, k)]).abs());
        }
    }
    println!("emitted vs numeric: max |difference| = {err:.1e}");

    let (per, batches) = (4000, 21);
    let numeric = time_us(
        || {
            black_box(ws.mass_matrix(&model, black_box(&q)).expect("crba"));
            black_box(
                ws.nonlinear_effects(&model, black_box(&q), black_box(&v), &gravity)
                    .expect("rnea"),
            );
        },
        per,
        batches,
    );
    let emitted = time_us(
        || {
            black_box(solo12_model::mass_matrix(black_box(&qa)));
            black_box(solo12_model::bias(black_box(&qa), black_box(&va)));
        },
        per,
        batches,
    );
    let taped = time_us(
        || {
            tape.eval_into(black_box(&x), &mut regs, &mut out)
                .expect("tape");
            black_box(&out);
        },
        per,
        batches,
    );
    println!("H(q) + c(q, v), µs per evaluation (median of {batches} batches of {per}):");
    println!("  numeric CRBA + RNEA (Workspace) {numeric:8.3}");
    println!(
        "  emitted straight-line Rust      {emitted:8.3}   ({:.1}x faster than numeric)",
        numeric / emitted
    );
    println!(
        "  tape ({} instructions)        {taped:8.3}   ({:.2}x numeric)",
        tape.n_instructions(),
        numeric / taped
    );
}
