//! Synthesis timings (not a test: timings on shared machines are noisy; every figure here is
//! a time or a ratio measured in this run). Prints, per robot (the shipped three-link arms
//! and quadruped, bolt on flat feet, solo12 on four feet from tests/fixtures (issue 17's
//! measured LMI) and the shipped solo12 with its loads):
//!
//! - one Theorem 1 solve at the chosen ε (median of 5; of 3 for solo12) and the whole
//!   design (`auto` search, verification, reproducibility re-solve);
//! - the scaling table: per-solve time against LMI size and Clarabel's variable count, with
//!   the fitted exponents of time ∝ size^k;
//! - the same LMI (docs/method.md §5b, V and U full) through CVXPY + Clarabel
//!   (benches/cvxpy_theorem1.py) with its faster direct solver, as the ratio of times.
//!   Without python3 + cvxpy the column says so and is skipped.
//!
//! With `--grid`, also the dense 300-point log grid that `auto` must match within 1 %.
//!
//! `--trials` lists every ε the search solved.
//!
//!     cargo bench --bench synthesis [-- --grid] [-- --no-solo12] [-- --no-cvxpy] [-- --trials]

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Instant;

use hinfgen::design::{design, DesignOptions};
use hinfgen::linalg::rows;
use hinfgen::linearize::LinearModel;
use hinfgen::synthesis::search::log_points;
use hinfgen::synthesis::theorem1::{assemble, GAIN_BOUND_BACKOFF};
use hinfgen::synthesis::{solve, SolveOptions};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

struct Row {
    name: &'static str,
    lmi: usize,
    nvars: usize,
    solve_ms: f64,
    cvxpy: Option<(String, f64, f64)>,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let has = |a: &str| args.iter().any(|x| x == a);
    let mut robots = vec![
        (
            "three_link_paper",
            "robots/three_link_paper.urdf",
            "robots/three_link_paper.toml",
        ),
        (
            "three_link",
            "robots/three_link.urdf",
            "robots/three_link.toml",
        ),
        (
            "quadruped",
            "robots/quadruped.urdf",
            "robots/quadruped.toml",
        ),
        ("bolt", "robots/bolt.urdf", "robots/bolt.toml"),
    ];
    if !has("--no-solo12") {
        robots.push((
            "solo12",
            "tests/fixtures/urdf/solo12.urdf",
            "tests/fixtures/specs/solo12_floating.toml",
        ));
        robots.push(("solo12_shipped", "robots/solo12.urdf", "robots/solo12.toml"));
    }
    let cvxpy = !has("--no-cvxpy") && cvxpy_available();
    if has("--no-cvxpy") {
        println!("CVXPY column skipped (--no-cvxpy)");
    } else if !cvxpy {
        println!("CVXPY column skipped: python3 with cvxpy and clarabel not found (pip install cvxpy clarabel)");
    }
    println!(
        "robot            n_r n_ρ n_y  LMI  vars  one solve (ms)  iters  search: solves  iters  ms  design ms  γ"
    );
    let mut table = Vec::new();
    for (name, urdf, spec) in robots {
        let inputs = hinfgen::inputs::load(
            std::path::Path::new(&format!("{ROOT}/{urdf}")),
            Some(std::path::Path::new(&format!("{ROOT}/{spec}"))),
        )
        .expect("inputs");
        let opts = DesignOptions::from_spec(&inputs.spec);
        let t = Instant::now();
        let d = design(&inputs.urdf.model, &inputs.spec, &opts, |_, _| {}).expect("design");
        let design_ms = t.elapsed().as_secs_f64() * 1e3;
        let lm = &d.linearization.model;
        let eps = d.chosen.epsilon;
        let repeats = if lm.n() > 12 { 3 } else { 5 };
        let outs: Vec<_> = (0..repeats).map(|_| solve(lm, eps, &opts.solve)).collect();
        let mut times: Vec<f64> = outs.iter().map(|o| o.solve_ms).collect();
        times.sort_by(f64::total_cmp);
        let median = times[repeats / 2];
        let program = assemble(lm, eps, &opts.solve);
        println!(
            "{name:<16} {:>3} {:>3} {:>3} {:>4} {:>5}   {:>10.1}     {:>4}   {:>6} {:>6} {:>8.0} {:>8.0}  {:.6}",
            lm.n_r(),
            lm.n_rho(),
            lm.n_y(),
            d.chosen.lmi_size,
            program.nvars,
            median,
            outs[0].iterations,
            d.search.solves(),
            d.search.iterations(),
            d.search.search_ms,
            design_ms,
            d.gamma(),
        );
        if has("--trials") {
            for t in &d.search.trials {
                println!(
                    "  ε {:.4e}  {:<14} γ {:<12} {:>4} iterations {:>8.0} ms",
                    t.epsilon,
                    t.status.name(),
                    t.gamma.map_or("–".into(), |g| format!("{g:.6}")),
                    t.iterations,
                    t.solve_ms
                );
            }
            println!("  {} iterations over the search", d.search.iterations());
        }
        let cv = cvxpy.then(|| cvxpy_solve(lm, eps, &opts.solve)).flatten();
        if let Some((method, secs, gamma)) = &cv {
            println!(
                "{name:<16} CVXPY + Clarabel ({method}): {:.1} ms per solve (γ {gamma:.6}); hinfgen {:.1}× faster",
                secs * 1e3,
                secs * 1e3 / median
            );
        }
        if has("--grid") {
            let grid = log_points((1e-5, 1.0), 300);
            let t = Instant::now();
            let best = grid
                .iter()
                .filter_map(|&e| solve(lm, e, &opts.solve).gamma)
                .fold(f64::INFINITY, f64::min);
            println!(
                "{name:<16} dense grid: 300 solves, {:.0} ms, best γ {best:.6}; auto/grid γ = {:.4}, solves ratio {:.1}×",
                t.elapsed().as_secs_f64() * 1e3,
                d.gamma() / best,
                300.0 / d.search.solves() as f64
            );
        }
        table.push(Row {
            name,
            lmi: d.chosen.lmi_size,
            nvars: program.nvars,
            solve_ms: median,
            cvxpy: cv,
        });
    }
    println!("\nscaling: per-solve time against size");
    println!("robot            LMI   vars   hinfgen ms   CVXPY ms   ratio");
    for r in &table {
        let (c, ratio) = match &r.cvxpy {
            Some((_, s, _)) => (
                format!("{:>9.1}", s * 1e3),
                format!("{:.1}×", s * 1e3 / r.solve_ms),
            ),
            None => ("        –".into(), "–".into()),
        };
        println!(
            "{:<16} {:>4} {:>6}   {:>10.1}  {c}   {ratio}",
            r.name, r.lmi, r.nvars, r.solve_ms
        );
    }
    // One row per size (the two three-link arms share theirs).
    let mut fit_rows: Vec<&Row> = Vec::new();
    for r in &table {
        if !fit_rows.iter().any(|f| f.lmi == r.lmi) {
            fit_rows.push(r);
        }
    }
    if fit_rows.len() >= 2 {
        let t: Vec<f64> = fit_rows.iter().map(|r| r.solve_ms).collect();
        let by_lmi: Vec<f64> = fit_rows.iter().map(|r| r.lmi as f64).collect();
        let by_vars: Vec<f64> = fit_rows.iter().map(|r| r.nvars as f64).collect();
        println!(
            "fitted: time ∝ LMI^{:.2}, time ∝ vars^{:.2} (least squares on logs, {} sizes)",
            slope(&by_lmi, &t),
            slope(&by_vars, &t),
            fit_rows.len()
        );
    }
}

/// Least-squares slope of ln y against ln x.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

fn cvxpy_available() -> bool {
    Command::new("python3")
        .args(["-c", "import cvxpy, clarabel"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Clarabel's solve time through CVXPY (its faster direct solver, QDLDL or faer) and γ; None
/// when the script fails (reported, not fatal).
fn cvxpy_solve(m: &LinearModel, eps: f64, opts: &SolveOptions) -> Option<(String, f64, f64)> {
    let mut mats = vec![
        ("A_r", &m.a_r),
        ("A_rho", &m.a_rho),
        ("B", &m.b),
        ("D1", &m.d1),
        ("CE", &m.ce),
        ("D2", &m.d2),
        ("C1", &m.c1),
        ("C2", &m.c2),
        ("D3", &m.d3),
    ];
    if m.has_effort() {
        mats.push(("D12", &m.d12));
    }
    let model: serde_json::Map<String, serde_json::Value> = mats
        .iter()
        .map(|(k, a)| (k.to_string(), serde_json::json!(rows(a))))
        .collect();
    let shapes: serde_json::Map<String, serde_json::Value> = mats
        .iter()
        .map(|(k, a)| (k.to_string(), serde_json::json!([a.nrows(), a.ncols()])))
        .collect();
    let back = |k: Option<f64>| k.map(|k| k * (1.0 - GAIN_BOUND_BACKOFF));
    let req = serde_json::json!({
        "model": model, "shapes": shapes, "epsilon": eps, "margin": opts.margin, "tol": opts.tol,
        "max_gain_kr": back(opts.max_gain_kr), "max_gain_l": back(opts.max_gain_l),
        "decay_rate": opts.decay_rate,
        "methods": ["qdldl", "faer"],
    });
    let mut child = Command::new("python3")
        .arg(format!("{ROOT}/benches/cvxpy_theorem1.py"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .ok()?;
    child
        .stdin
        .take()?
        .write_all(req.to_string().as_bytes())
        .ok()?;
    let out = child.wait_with_output().ok()?;
    let mut best: Option<(String, f64, f64)> = None;
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let v: serde_json::Value = serde_json::from_str(line).ok()?;
        let (Some(s), Some(g)) = (v["solve_s"].as_f64(), v["gamma"].as_f64()) else {
            println!("CVXPY + Clarabel: {line}");
            continue;
        };
        let method = v["method"].as_str().unwrap_or("?").to_string();
        println!(
            "  CVXPY + Clarabel {method}: {} in {:.1} ms (with CVXPY's compile {:.1} ms), γ {g:.6}",
            v["status"].as_str().unwrap_or("?"),
            s * 1e3,
            v["total_s"].as_f64().unwrap_or(f64::NAN) * 1e3
        );
        if best.as_ref().is_none_or(|b| s < b.1) {
            best = Some((method, s, g));
        }
    }
    best
}
