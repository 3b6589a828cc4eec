//! One Theorem 1 solve at a given ε, for profiling large robots (issue 17): prints the
//! linearization's sizes, then per repeat the solve's time, iterations, status and γ.
//! The direct solver is `DirectSolver::Auto` unless `qdldl` or `faer` is given;
//! `full` solves for U and V themselves instead of U″ and V′ (docs/method.md §5d).
//!
//!     cargo run --release --example solve_once -- URDF SPEC EPS [REPEATS] [qdldl|faer] [full]

use std::path::Path;

use hinfgen::synthesis::DirectSolver;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, urdf, spec, eps, rest @ ..] = args.as_slice() else {
        return Err("usage: solve_once URDF SPEC EPS [REPEATS] [qdldl|faer] [full]".into());
    };
    let inputs = hinfgen::inputs::load(Path::new(urdf), Some(Path::new(spec)))?;
    let eps: f64 = eps.parse()?;
    let repeats: usize = rest.first().map_or(Ok(1), |r| r.parse())?;
    let mut opts = hinfgen::design::DesignOptions::from_spec(&inputs.spec);
    let flags: Vec<&str> = rest.iter().skip(1).map(String::as_str).collect();
    opts.solve.direct_solver = if flags.contains(&"qdldl") {
        DirectSolver::Qdldl
    } else if flags.contains(&"faer") {
        DirectSolver::Faer
    } else {
        DirectSolver::Auto
    };
    opts.solve.reduce_gains = !flags.contains(&"full");
    let t = std::time::Instant::now();
    let lin = hinfgen::linearize::linearize(&inputs.urdf.model, &inputs.spec, &opts.linearize)?;
    println!(
        "linearized in {:.0} ms: n_r = {}, n_ρ = {}, {} sensors",
        t.elapsed().as_secs_f64() * 1e3,
        lin.model.n_r(),
        lin.model.n_rho(),
        lin.sensor_names.len()
    );
    let program = hinfgen::synthesis::theorem1::assemble(&lin.model, eps, &opts.solve);
    let cones: Vec<usize> = program.lmis.iter().map(|l| l.size()).collect();
    println!(
        "{} variables (U″ {} × {}, V′ {} × {}), PSD cones {cones:?}",
        program.nvars,
        program.u_basis.ncols(),
        lin.model.n_r(),
        lin.model.n(),
        program.v_basis.ncols()
    );
    for _ in 0..repeats {
        let o = hinfgen::synthesis::solve(&lin.model, eps, &opts.solve);
        println!(
            "solve {:.0} ms, {} iterations, {:?}, γ = {:?}, LMI {}",
            o.solve_ms, o.iterations, o.status, o.gamma, o.lmi_size
        );
    }
    Ok(())
}
