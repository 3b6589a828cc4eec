//! Synthesis timings on the shipped robots (not a test: timings on shared machines are
//! noisy). Prints, per robot: one Theorem 1 solve at the chosen ε (median of 5), the
//! whole `auto` search, and — with `--grid` — the dense 300-point log grid that `auto`
//! must match within 1 % with at least 10× fewer solves.
//!
//!     cargo bench --bench synthesis [-- --grid]

use std::time::Instant;

use hinfgen::design::{design, DesignOptions};
use hinfgen::spec::Spec;
use hinfgen::synthesis::search::log_points;
use hinfgen::synthesis::solve;

fn main() {
    let grid = std::env::args().any(|a| a == "--grid");
    let root = env!("CARGO_MANIFEST_DIR");
    println!("robot            n_r n_ρ  LMI   one solve (ms)  auto: solves  ms      γ");
    for name in ["three_link_paper", "quadruped"] {
        let model = hinfgen::urdf::load_file(format!("{root}/robots/{name}.urdf"))
            .expect("robot")
            .model;
        let text = std::fs::read_to_string(format!("{root}/robots/{name}.toml")).expect("spec");
        let spec = Spec::from_toml(name, &text)
            .expect("spec parses")
            .check(&model)
            .expect("spec checks");
        let opts = DesignOptions::from_spec(&spec);
        let t = Instant::now();
        let d = design(&model, &spec, &opts, |_, _| {}).expect("design");
        let design_ms = t.elapsed().as_secs_f64() * 1e3;
        let lm = &d.linearization.model;
        let mut times: Vec<f64> = (0..5)
            .map(|_| solve(lm, d.chosen.epsilon, &opts.solve).solve_ms)
            .collect();
        times.sort_by(f64::total_cmp);
        println!(
            "{name:<16} {:>3} {:>3} {:>4}   {:>10.1}      {:>6}  {:>7.0} {:.6}  (design incl. linearization {design_ms:.0} ms)",
            lm.n_r(),
            lm.n_rho(),
            d.chosen.lmi_size,
            times[2],
            d.search.solves(),
            d.search.search_ms,
            d.gamma(),
        );
        if grid {
            let eps = log_points((1e-5, 1.0), 300);
            let t = Instant::now();
            let best = eps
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
    }
}
