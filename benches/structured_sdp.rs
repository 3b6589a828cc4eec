//! Does a structured interior-point iteration pay on Theorem 1 (issue 28, item 4)? Per robot
//! at its shipped ε (generated/<robot>/design.json) with the spec's options: one Clarabel
//! solve (its time / its iterations), against one iteration's dominant work of the
//! structured method: forming the Schur complement M_kl = Σ tr(F_k X F_l S⁻¹) from the
//! factored terms at a random interior point, and its dense Cholesky (medians of 5).
//! Then the whole solve with `Solver::Structured` (fallback included) against Clarabel's
//! (median of 3, one for solo12): time, iterations, γ, and whether each one's gains pass
//! the analysis stage's verification.
//!
//!     cargo bench --bench structured_sdp [-- robot ...]

use std::path::Path;
use std::time::Instant;

use hinfgen::analysis::verify::verify_with_decay;
use hinfgen::design::design_gains;
use hinfgen::design::DesignOptions;
use hinfgen::synthesis::sdp::Schur;
use hinfgen::synthesis::theorem1::assemble;
use hinfgen::synthesis::{solve, SolveOptions, Solver};
use nalgebra::DMatrix;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// A reproducible symmetric positive definite matrix.
fn spd(n: usize, seed: &mut u64) -> DMatrix<f64> {
    let mut next = || {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let a = DMatrix::from_fn(n, n, |_, _| next());
    &a * a.transpose() * (0.5 / n as f64) + DMatrix::identity(n, n)
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let robots: Vec<&str> = if args.is_empty() {
        vec![
            "three_link",
            "three_link_paper",
            "quadruped",
            "bolt",
            "solo12",
        ]
    } else {
        args.iter().map(|s| s.as_str()).collect()
    };
    println!("robot        LMIs (sizes)        vars  Clarabel: ms  iters  ms/iter | structured: M ms  chol ms  iter ms | ratio");
    for robot in robots {
        let urdf = format!("{ROOT}/robots/{robot}.urdf");
        let spec = format!("{ROOT}/robots/{robot}.toml");
        let inputs =
            hinfgen::inputs::load(Path::new(&urdf), Some(Path::new(&spec))).expect("inputs");
        let opts = DesignOptions::from_spec(&inputs.spec);
        let lin = hinfgen::linearize::pipeline::linearize(
            &inputs.urdf.model,
            &inputs.spec,
            &opts.linearize,
        )
        .expect("linearize");
        let stored: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(format!("{ROOT}/generated/{robot}/design.json"))
                .expect("design.json"),
        )
        .expect("json");
        let eps = stored["figures"]["epsilon"].as_f64().expect("ε");
        let lm = &lin.model;
        let program = assemble(lm, eps, &opts.solve);
        let schur = Schur::new(&program.lmis, program.nvars).expect("structured form");
        let sizes = schur.sizes();
        let mut seed = 1u64;
        let (xs, zs): (Vec<_>, Vec<_>) = sizes
            .iter()
            .map(|&n| (spd(n, &mut seed), spd(n, &mut seed)))
            .unzip();
        let (mut form_ms, mut chol_ms) = (Vec::new(), Vec::new());
        for _ in 0..5 {
            let t = Instant::now();
            let mut m = schur.form(&xs, &zs);
            form_ms.push(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            assert!(schur.factor(&mut m), "M positive definite");
            chol_ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let repeats = if program.nvars > 500 { 1 } else { 3 };
        let clarabel = SolveOptions {
            solver: Solver::Clarabel,
            ..opts.solve.clone()
        };
        let outs: Vec<_> = (0..repeats).map(|_| solve(lm, eps, &clarabel)).collect();
        let clarabel_ms = median(outs.iter().map(|o| o.solve_ms).collect());
        let iters = outs[0].iterations;
        let per_iter = clarabel_ms / iters as f64;
        let (f, c) = (median(form_ms), median(chol_ms));
        println!(
            "{robot:<12} {:<18} {:>5}   {:>10.1}  {:>5}  {:>7.2} |  {:>14.2}  {:>7.2}  {:>7.2} | {:.1}×  (γ {:.6}, {})",
            format!("{:?}", sizes),
            program.nvars,
            clarabel_ms,
            iters,
            per_iter,
            f,
            c,
            f + c,
            per_iter / (f + c),
            outs[0].gamma.unwrap_or(f64::NAN),
            outs[0].status.name(),
        );
        // The whole structured solve through `solve` (assembly, fallback, gains), and both
        // designs' gains through the analysis stage's verification.
        let structured = SolveOptions {
            solver: Solver::Structured,
            ..opts.solve.clone()
        };
        let t = Instant::now();
        let out = solve(lm, eps, &structured);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let verified = |o: &hinfgen::synthesis::SolveOutcome| match (&o.gains, o.gamma) {
            (Some(g), Some(gamma)) => {
                verify_with_decay(lm, design_gains(g), gamma, opts.solve.decay_rate).passed
            }
            _ => false,
        };
        let g0 = outs[0].gamma.unwrap_or(f64::NAN);
        let gamma = out.gamma.unwrap_or(f64::NAN);
        println!(
            "{robot:<12} structured solve: {ms:.1} ms, {} iterations ({:.2} ms/iter), {}{}, γ {gamma:.6} ({:+.2e} relative to Clarabel), verified {}; Clarabel {clarabel_ms:.1} ms, verified {}: {:.1}× faster",
            out.iterations,
            ms / out.iterations.max(1) as f64,
            out.status.name(),
            out.fell_back_from
                .map_or(String::new(), |(s, n)| format!(" (fell back from {} after {n})", s.name())),
            (gamma - g0) / g0,
            verified(&out),
            verified(&outs[0]),
            clarabel_ms / ms,
        );
    }
}
