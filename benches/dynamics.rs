//! Timing of the dynamics hot path (not a test): mass matrix (CRBA) and bias forces
//! (RNEA) through a reused `Workspace`, for solo12 and a generated 30-link chain.
//! Run with `cargo bench --bench dynamics`. Prints µs per evaluation (median of batches).

use std::hint::black_box;
use std::time::Instant;

use hinfgen::dynamics::{Workspace, STANDARD_GRAVITY};
use hinfgen::model::Model;
use nalgebra::DVector;

fn chain_urdf(n: usize) -> String {
    let mut s = String::from("<robot name=\"chain\">\n<link name=\"base\"/>\n");
    for i in 0..n {
        let axis = ["1 0 0", "0 1 0", "0 0 1"][i % 3];
        s += &format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"0 0 0.1\"/><mass value=\"{m}\"/>\
             <inertia ixx=\"0.01\" iyy=\"0.012\" izz=\"0.008\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n\
             <joint name=\"j{i}\" type=\"revolute\"><parent link=\"{p}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"0 0.02 0.2\" rpy=\"0.1 0 0\"/><axis xyz=\"{axis}\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"5\"/></joint>\n",
            m = 1.0 + 0.1 * i as f64,
            p = if i == 0 { "base".to_string() } else { format!("l{}", i - 1) },
        );
    }
    s + "</robot>\n"
}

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

fn bench(name: &str, model: &Model) {
    let mut ws = Workspace::new(model).expect("workspace");
    let q = DVector::from_fn(model.nq, |i, _| 0.3 * ((i as f64) * 0.7).sin());
    let v = DVector::from_fn(model.nv, |i, _| 0.5 * ((i as f64) * 1.3).cos());
    let tau = DVector::from_fn(model.nv, |i, _| 0.1 * i as f64);
    let (per, batches) = (2000, 15);
    let h = time_us(
        || {
            black_box(ws.mass_matrix(model, black_box(&q)).expect("crba"));
        },
        per,
        batches,
    );
    let b = time_us(
        || {
            black_box(
                ws.nonlinear_effects(model, black_box(&q), black_box(&v), &STANDARD_GRAVITY)
                    .expect("rnea"),
            );
        },
        per,
        batches,
    );
    let both = time_us(
        || {
            black_box(ws.mass_matrix(model, black_box(&q)).expect("crba"));
            black_box(
                ws.nonlinear_effects(model, black_box(&q), black_box(&v), &STANDARD_GRAVITY)
                    .expect("rnea"),
            );
        },
        per,
        batches,
    );
    let fd = time_us(
        || {
            black_box(
                ws.forward_dynamics(model, black_box(&q), &v, &tau, &STANDARD_GRAVITY)
                    .expect("fd"),
            );
        },
        per,
        batches,
    );
    println!(
        "{name:>10} (nv = {:2}): mass matrix {h:7.2} µs | bias {b:6.2} µs | mass matrix + bias {both:7.2} µs | forward dynamics {fd:7.2} µs",
        model.nv
    );
}

fn main() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/urdf/solo12.urdf"
    );
    let text = std::fs::read_to_string(path).expect("solo12.urdf");
    let solo = Model::from_urdf(&urdf_rs::read_from_string(&text).expect("parse")).expect("model");
    bench("solo12", &solo);
    let chain = Model::from_urdf(&urdf_rs::read_from_string(&chain_urdf(30)).expect("parse"))
        .expect("model");
    bench("chain30", &chain);
}
