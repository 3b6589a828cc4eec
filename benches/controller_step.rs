//! `Controller::step` of the generated quadruped crate (`generated/quadruped`) against a
//! hand-written nalgebra `SMatrix` version of the same step, the same design emitted in f32
//! (`benches/generated/quadruped_f32_controller.rs`, kept fresh by the test suite), and the
//! crate's C ABI called from C (`benches/c/step_bench.c`, built with the system `cc` against
//! the crate's staticlib), all in the same run.
//!
//! `cargo bench --bench controller_step`. Reports ns per step (best of 7 rounds), each as a
//! ratio to the f64 Rust step, and the floating-point operations of one step.

use std::hint::black_box;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

use gen::{N, P, U};
use nalgebra::{SMatrix, SVector};

/// The generated controller, included as a module (`include!` also keeps `cargo fmt` out of
/// the generated file).
#[allow(dead_code)]
mod gen {
    include!("../generated/quadruped/src/controller.rs");
}

/// The same design emitted with `[codegen] scalar = "f32"`.
#[allow(dead_code)]
mod gen32 {
    include!("generated/quadruped_f32_controller.rs");
}

/// The C harness's ns per step: the crate built as a staticlib with `capi`, the harness with
/// `cc -O2`; `None` (with the reason printed) when a tool is missing.
fn c_call_ns() -> Option<f64> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let crate_dir = root.join("generated/quadruped");
    let target = root.join("target/bench-capi");
    let built = Command::new(env!("CARGO"))
        .args([
            "rustc",
            "--quiet",
            "--release",
            "--lib",
            "--features",
            "capi,panic-handler",
        ])
        .args(["--crate-type", "staticlib", "--manifest-path"])
        .arg(crate_dir.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(&target)
        .status()
        .ok()?;
    if !built.success() {
        println!("  C call: the staticlib did not build");
        return None;
    }
    let exe = target.join("step_bench");
    let cc = std::env::var_os("CC").unwrap_or_else(|| "cc".into());
    let compiled = Command::new(&cc)
        .args(["-O2", "-std=c99", "-I"])
        .arg(crate_dir.join("include"))
        .arg(root.join("benches/c/step_bench.c"))
        .arg(target.join("release/libquadruped_controller.a"))
        .args(["-lm", "-o"])
        .arg(&exe)
        .status();
    if !compiled.is_ok_and(|s| s.success()) {
        println!("  C call: {cc:?} did not compile benches/c/step_bench.c");
        return None;
    }
    let out = Command::new(&exe).output().ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    text.split_whitespace().nth(1)?.parse().ok()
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

    let ys32: Vec<[f32; P]> = ys.iter().map(|y| y.map(|v| v as f32)).collect();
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
    let generated_f32 = time(steps, || {
        let mut c = gen32::Controller::new();
        let mut acc = 0.0;
        for k in 0..steps {
            if k & 1023 == 0 {
                c.reset();
            }
            let tau = c.step(black_box(&ys32[k & 1023])).expect("finite");
            acc += tau[0];
        }
        black_box(acc);
    });
    let c_call = c_call_ns();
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
    println!(
        "  f32        {generated_f32:8.1} ns/step  ({:.2} Gflop/s), {:.3}× the f64 step",
        flops as f64 / generated_f32,
        generated_f32 / generated
    );
    if let Some(c) = c_call {
        println!(
            "  C call     {c:8.1} ns/step  ({:.2} Gflop/s), {:.3}× the f64 Rust step",
            flops as f64 / c,
            c / generated
        );
    }
    println!("  ratio generated / nalgebra = {:.3}", generated / nalgebra);
}
