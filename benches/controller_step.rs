//! `Controller::step` of the generated quadruped crate (`generated/quadruped`) against a
//! hand-written nalgebra `SMatrix` version of the same step, in the same run.
//!
//! `cargo bench --bench controller_step`. Reports ns per step (best of 7 rounds) and the
//! floating-point operations of one step.

use std::hint::black_box;
use std::time::Instant;

use gen::{N, P, U};
use nalgebra::{SMatrix, SVector};

/// The generated controller, included as a module (`include!` also keeps `cargo fmt` out of
/// the generated file).
#[allow(dead_code)]
mod gen {
    include!("../generated/quadruped/src/controller.rs");
}

/// The same controller on nalgebra fixed-size matrices.
struct Nalgebra {
    x: SVector<f64, N>,
    phi_e: SMatrix<f64, N, N>,
    gamma_u: SMatrix<f64, N, U>,
    gamma: SMatrix<f64, N, P>,
    k: SMatrix<f64, U, N>,
    y_op: SVector<f64, P>,
    u0: SVector<f64, U>,
    lo: SVector<f64, U>,
    hi: SVector<f64, U>,
}

impl Nalgebra {
    fn new() -> Self {
        Nalgebra {
            x: SVector::zeros(),
            phi_e: SMatrix::from_fn(|i, j| gen::OBSERVER_PHI_E[i][j]),
            gamma_u: SMatrix::from_fn(|i, j| gen::OBSERVER_GAMMA_U[i][j]),
            gamma: SMatrix::from_fn(|i, j| gen::OBSERVER_GAMMA[i][j]),
            k: SMatrix::from_fn(|i, j| gen::GAIN_K[i][j]),
            y_op: SVector::from_column_slice(&gen::Y_OP),
            u0: SVector::from_column_slice(&gen::U0),
            lo: SVector::from_column_slice(&gen::TAU_MIN),
            hi: SVector::from_column_slice(&gen::TAU_MAX),
        }
    }

    fn step(&mut self, y: &SVector<f64, P>) -> Option<SVector<f64, U>> {
        if !y.iter().all(|v| v.is_finite()) {
            return None;
        }
        let dy = y - self.y_op;
        let tau =
            (self.u0 + self.k * self.x).zip_zip_map(&self.lo, &self.hi, |t, l, h| t.clamp(l, h));
        // The update with the torque as applied (the generated crate clamps, so it does too).
        let next = self.phi_e * self.x + self.gamma_u * (tau - self.u0) + self.gamma * dy;
        if !next.iter().all(|v| v.is_finite()) {
            return None;
        }
        self.x = next;
        Some(tau)
    }
}

/// Measurements: the operating point plus a small deterministic excitation. The controller
/// alone (no plant in the loop) need not be stable, so both versions are reset every 1024
/// steps, which keeps every number bounded and costs N stores.
fn inputs(count: usize) -> Vec<[f64; P]> {
    (0..count)
        .map(|k| {
            let mut y = gen::Y_OP;
            for (i, v) in y.iter_mut().enumerate() {
                *v += 1e-3 * ((k * (i + 1)) as f64 * 0.001).sin();
            }
            y
        })
        .collect()
}

fn time<F: FnMut()>(steps: usize, mut f: F) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64() * 1e9 / steps as f64);
    }
    best
}

fn main() {
    let steps = 1 << 20;
    let ys = inputs(1024);
    let yn: Vec<SVector<f64, P>> = ys.iter().map(|y| SVector::from_column_slice(y)).collect();

    // Same outputs (to rounding: the summation orders differ).
    let (mut a, mut b) = (gen::Controller::new(), Nalgebra::new());
    for (y, v) in ys.iter().zip(&yn) {
        let ta = a.step(y).expect("finite");
        let tb = b.step(v).expect("finite");
        for (p, q) in ta.iter().zip(tb.iter()) {
            assert!((p - q).abs() <= 1e-9 * (1.0 + q.abs()), "{p} vs {q}");
        }
    }

    let generated = time(steps, || {
        let mut c = gen::Controller::new();
        let mut acc = 0.0;
        for k in 0..steps {
            if k & 1023 == 0 {
                c.reset();
            }
            let tau = c.step(black_box(&ys[k & 1023])).expect("finite");
            acc += tau[0];
        }
        black_box(acc);
    });
    let nalgebra = time(steps, || {
        let mut c = Nalgebra::new();
        let mut acc = 0.0;
        for k in 0..steps {
            if k & 1023 == 0 {
                c.x = SVector::zeros();
            }
            let tau = c.step(black_box(&yn[k & 1023])).expect("finite");
            acc += tau[0];
        }
        black_box(acc);
    });
    // dy, τ = u₀ + K x̂, τ − u₀, then Φ_e x̂ + Γ_u (τ − u₀) + Γ dy (multiply-adds as 2).
    let flops = P + U * 2 * N + U + U + N * 2 * (N + U + P) + 2 * N;
    println!("quadruped controller step: N = {N} states, P = {P} sensors, U = {U} actuators, {flops} flops per step");
    println!(
        "  generated  {generated:8.1} ns/step  ({:.2} Gflop/s)",
        flops as f64 / generated
    );
    println!(
        "  nalgebra   {nalgebra:8.1} ns/step  ({:.2} Gflop/s)",
        flops as f64 / nalgebra
    );
    println!("  ratio generated / nalgebra = {:.3}", generated / nalgebra);
}
