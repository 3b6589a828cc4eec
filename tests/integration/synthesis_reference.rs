//! Theorem 1 through Clarabel + the pure-Rust LAPACK provider against an independent
//! CVXPY assembly of the full eq. 34 (tests/fixtures/synthesis/theorem1.json, made by
//! tools/reference/theorem1_reference.py).

use hinfgen::linearize::LinearModel;
use hinfgen::synthesis::theorem1::GAIN_BOUND_BACKOFF;
use hinfgen::synthesis::{solve, SolveOptions, SolveStatus};
use nalgebra::DMatrix;

fn mat(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    let (r, c) = (rows.len(), rows.first().map_or(0, Vec::len));
    DMatrix::from_fn(r, c, |i, j| rows[i][j])
}

fn model(m: &serde_json::Value) -> LinearModel {
    LinearModel {
        a_r: mat(&m["A_r"]),
        a_rho: mat(&m["A_rho"]),
        b: mat(&m["B"]),
        d1: mat(&m["D1"]),
        ce: mat(&m["CE"]),
        d2: mat(&m["D2"]),
        c1: mat(&m["C1"]),
        c2: mat(&m["C2"]),
        d3: mat(&m["D3"]),
        d12: DMatrix::zeros(mat(&m["C1"]).nrows(), mat(&m["B"]).ncols()),
        k_rho_null: None,
    }
}

#[test]
fn gamma_matches_cvxpy_full_form() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/synthesis/theorem1.json"
    ))
    .unwrap();
    let data: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut compared = 0;
    for case in data["cases"].as_array().unwrap() {
        let m = model(&case["model"]);
        let eps = case["epsilon"].as_f64().unwrap();
        // hinfgen imposes bounds GAIN_BOUND_BACKOFF tighter; undo that to compare.
        let loosen = |k: Option<f64>| k.map(|k| k / (1.0 - GAIN_BOUND_BACKOFF));
        let opts = SolveOptions {
            max_gain_kr: loosen(case["max_gain_kr"].as_f64()),
            max_gain_l: loosen(case["max_gain_l"].as_f64()),
            // the reference uses this margin too; it is small enough that the reduced
            // (§5b) and full (eq. 34) forms agree to solver precision
            margin: 1e-9,
            ..Default::default()
        };
        if let Ok(dir) = std::env::var("DUMP") {
            let name = case["name"].as_str().unwrap();
            let path = format!("{dir}/{name}_{eps}_{}.json", opts.max_gain_kr.is_some());
            std::fs::write(
                path,
                hinfgen::synthesis::theorem1::dump_conic_json(&m, eps, &opts),
            )
            .unwrap();
        }
        let out = solve(&m, eps, &opts);
        let want = case["gamma"].as_f64().unwrap();
        let name = case["name"].as_str().unwrap();
        println!(
            "{name} eps={eps} bounds={:?}/{:?}: {:?} γ={:?} ref {want} ({} it, {:.1} ms)",
            opts.max_gain_kr, opts.max_gain_l, out.status, out.gamma, out.iterations, out.solve_ms
        );
        if std::env::var("PROBE").is_ok() {
            continue;
        }
        assert!(
            matches!(out.status, SolveStatus::Solved | SolveStatus::AlmostSolved),
            "{name} at ε = {eps}: {:?}",
            out.status
        );
        let got = out.gamma.unwrap();
        // Bounded problems have an attained optimum: compare tightly. Unbounded ones
        // approach their infimum with growing gains, so solvers stop at nearby points.
        let tol = if opts.max_gain_kr.is_some() {
            2e-4
        } else {
            1e-2
        };
        assert!(
            (got - want).abs() <= tol * want,
            "{name} at ε = {eps}: γ = {got}, CVXPY {want}"
        );
        compared += 1;
    }
    assert_eq!(compared, 18);
}
