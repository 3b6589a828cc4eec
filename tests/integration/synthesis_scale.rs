//! Theorem 1 at scale (issue 17): the exact reductions give the γ of the unreduced LMI.

use std::path::Path;

use nalgebra::DMatrix;

use hinfgen::design::{DesignOptions, REPRODUCIBILITY_TOLERANCE};
use hinfgen::linalg::spectral_norm;
use hinfgen::linearize::LinearModel;
use hinfgen::synthesis::theorem1::{assemble, control_basis, observer_basis};
use hinfgen::synthesis::{solve, SolveOptions};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn linearized(urdf: &str, spec: &str) -> (LinearModel, SolveOptions) {
    let inputs = hinfgen::inputs::load(
        Path::new(&format!("{ROOT}/{urdf}")),
        Some(Path::new(&format!("{ROOT}/{spec}"))),
    )
    .expect("inputs");
    let opts = DesignOptions::from_spec(&inputs.spec);
    let lin = hinfgen::linearize::linearize(&inputs.urdf.model, &inputs.spec, &opts.linearize)
        .expect("linearizes");
    (lin.model, opts.solve)
}

/// The numerical rank by nalgebra's SVD (hinfgen's bases come from its own Jacobi SVD).
fn rank(m: &DMatrix<f64>) -> usize {
    let s = m.clone().svd(false, false).singular_values;
    let smax = s.max();
    s.iter().filter(|&&v| v > 1e-12 * smax).count()
}

/// rank [C E, D₂].
fn data_rank(m: &LinearModel) -> usize {
    rank(&DMatrix::from_fn(m.n_y(), m.n() + m.n_w(), |i, j| {
        if j < m.n() {
            m.ce[(i, j)]
        } else {
            m.d2[(i, j - m.n())]
        }
    }))
}

fn orthonormal(b: &DMatrix<f64>) {
    let k = b.ncols();
    assert!((b.transpose() * b - DMatrix::identity(k, k)).abs().max() < 1e-12);
}

/// Solves with U″, V′ and with U, V at one ε: the same γ, gains without a component the
/// data cannot see, and the gain bounds kept. `expect` = (sensor rank, actuator rank) when
/// they are below n_y and n_u.
fn same_gamma_with_and_without(
    urdf: &str,
    spec: &str,
    eps: f64,
    expect: (Option<usize>, Option<usize>),
) {
    let (m, opts) = linearized(urdf, spec);
    assert!(!m.has_effort());
    let rank_y = data_rank(&m);
    let rank_u = rank(&m.b);
    let basis = observer_basis(&m);
    let w = control_basis(&m);
    assert_eq!(
        basis.as_ref().map(|b| b.ncols()),
        expect.0,
        "{spec}: n_y {}",
        m.n_y()
    );
    assert_eq!(
        w.as_ref().map(|b| b.ncols()),
        expect.1,
        "{spec}: n_u {}",
        m.n_u()
    );
    assert_eq!((rank_y < m.n_y()).then_some(rank_y), expect.0);
    assert_eq!((rank_u < m.n_u()).then_some(rank_u), expect.1);
    basis.iter().chain(w.iter()).for_each(orthonormal);
    let reduced = solve(&m, eps, &opts);
    let full = solve(
        &m,
        eps,
        &SolveOptions {
            reduce_gains: false,
            ..opts.clone()
        },
    );
    let (gr, gf) = (
        reduced.gamma.expect("reduced solves"),
        full.gamma.expect("full solves"),
    );
    // The two programs have the same optimum but different iterates; γ is reproducible on
    // these robots to the design's own tolerance for a 1e-8 change of ε (0.1 %), so that is
    // the agreement asked (measured: 2e-4 quadruped, 3e-4 solo12).
    assert!(
        (gr - gf).abs() <= REPRODUCIBILITY_TOLERANCE * gf,
        "{spec}: γ reduced {gr} vs full {gf} ({:?} / {:?})",
        reduced.status,
        full.status
    );
    let program = assemble(&m, eps, &opts);
    assert_eq!(program.v_basis.ncols(), expect.0.unwrap_or(m.n_y()));
    assert_eq!(program.u_basis.ncols(), expect.1.unwrap_or(m.n_u()));
    let gains = reduced.gains.as_ref().expect("gains");
    let (l, k_r) = (&gains.l, &gains.k_r);
    assert_eq!(l.shape(), (m.n(), m.n_y()));
    assert_eq!(k_r.shape(), (m.n_u(), m.n_r()));
    let norm = |a: &DMatrix<f64>| a.clone().svd(false, false).singular_values.max();
    if let Some(ur) = &basis {
        // L y = 0 for y ⊥ range [C E, D₂]: L (I − U_r U_rᵀ) = 0.
        let ny = m.n_y();
        let off = l * (DMatrix::identity(ny, ny) - ur * ur.transpose());
        assert!(
            off.abs().max() <= 1e-9 * l.abs().max(),
            "L off the data's range"
        );
    }
    if let Some(w) = &w {
        // B K_r = B (W Wᵀ) K_r and K_r lies in B's row space: (I − W Wᵀ) K_r = 0.
        let nu = m.n_u();
        let off = (DMatrix::identity(nu, nu) - w * w.transpose()) * k_r;
        assert!(
            off.abs().max() <= 1e-9 * k_r.abs().max(),
            "K_r off B's row space"
        );
    }
    for (g, bound) in [(l, opts.max_gain_l), (k_r, opts.max_gain_kr)] {
        let n = norm(g);
        assert!((spectral_norm(g) - n).abs() <= 1e-9 * n);
        if let Some(k) = bound {
            assert!(n <= k, "gain norm {n} > {k}");
        }
    }
}

#[test]
fn gain_reduction_is_a_no_op_on_the_three_link_arm() {
    same_gamma_with_and_without(
        "robots/three_link.urdf",
        "tests/fixtures/specs/three_link_ones.toml",
        1e-3,
        (None, None),
    );
}

#[test]
fn gain_reduction_keeps_gamma_on_the_quadruped() {
    same_gamma_with_and_without(
        "robots/quadruped.urdf",
        "tests/fixtures/specs/quadruped_ones.toml",
        1e-3,
        (Some(9), Some(3)),
    );
}

#[test]
#[ignore = "solo12's LMI solved twice (half a minute); .ci/run runs it"]
fn gain_reduction_keeps_gamma_on_solo12() {
    same_gamma_with_and_without(
        "tests/fixtures/urdf/solo12.urdf",
        "tests/fixtures/specs/solo12_floating.toml",
        1e-3,
        (Some(22), Some(6)),
    );
}

/// The stall rule stops only a converged-looking solve whose γ no longer moves.
#[test]
fn the_stall_rule_needs_a_small_gap_and_a_flat_gamma() {
    use hinfgen::synthesis::theorem1::stall_reached;
    let series =
        |step: f64| -> Vec<f64> { (0..12).map(|k| 0.5 * (1.0 + step * k as f64)).collect() };
    let flat = series(1e-6);
    let moving = series(-1e-3);
    // The second test: a creep of ≤ 1e-3 over the window, on a solve ten times tighter
    // than the first test asks (gap and residuals below 1e-8).
    let creeping = series(-9e-5);
    let faster = series(-1.2e-4);
    // (costs, gap, primal residual, dual residual, creep test on, stops, why)
    type Case<'a> = (&'a [f64], f64, f64, f64, bool, bool, &'a str);
    #[rustfmt::skip]
    let cases: [Case; 11] = [
        (&flat, 1e-8, 1e-9, 1e-9, true, true, "flat and converged"),
        (&moving, 1e-8, 1e-9, 1e-9, true, false, "γ still moving"),
        (&flat, 1e-6, 1e-9, 1e-9, true, false, "gap too large"),
        (&flat, 1e-8, 1e-6, 1e-9, true, false, "primal residual too large"),
        (&flat[..10], 1e-8, 1e-9, 1e-9, true, false, "too few iterations"),
        (&creeping, 5e-9, 1e-11, 1e-11, true, true, "creeping, converged tight"),
        (&creeping, 5e-9, 1e-11, 1e-11, false, false, "creep test off below CREEP_FROM_LMI_SIZE"),
        (&flat, 1e-8, 1e-9, 1e-9, false, true, "the first test stays"),
        (&creeping, 5e-8, 1e-11, 1e-11, true, false, "gap 5e-8"),
        (&creeping, 5e-9, 2e-8, 1e-11, true, false, "primal residual 2e-8"),
        (&faster, 5e-9, 1e-11, 1e-11, true, false, "γ moved 1.2e-3"),
    ];
    for (costs, gap, rp, rd, creep, stops, why) in cases {
        assert_eq!(stall_reached(costs, gap, rp, rd, creep), stops, "{why}");
    }
}

/// The shipped quadruped (effort term, loads, α = 1): U = W U″ with W spanning the row
/// space of [B; D₁₂] and V = V′U_rᵀ lose nothing there either.
#[test]
fn gain_reduction_keeps_gamma_with_effort_loads_and_decay_rate() {
    let (m, opts) = linearized("robots/quadruped.urdf", "robots/quadruped.toml");
    assert!(m.has_effort() && opts.decay_rate > 0.0);
    let eps = 1e-3;
    let reduced = solve(&m, eps, &opts);
    let full = solve(
        &m,
        eps,
        &SolveOptions {
            reduce_gains: false,
            ..opts.clone()
        },
    );
    let (gr, gf) = (reduced.gamma.expect("reduced"), full.gamma.expect("full"));
    assert!(
        (gr - gf).abs() <= REPRODUCIBILITY_TOLERANCE * gf,
        "γ reduced {gr} vs full {gf}"
    );
    let g = reduced.gains.as_ref().unwrap();
    let bound = |k: Option<f64>| k.unwrap() * (1.0 + 1e-9);
    assert!(spectral_norm(&g.k_r) <= bound(opts.max_gain_kr));
    assert!(spectral_norm(&g.l) <= bound(opts.max_gain_l));
}

/// The disturbances in another unit (×1000, past the solver's rescaling threshold): the
/// solver sees D₁ brought back by a power of ten and γ is scaled back: the ε search picks
/// the same gains (K_r within 3e-5 measured) and a γ 1000× the original's within 5 %
/// (2.0 % measured, both at ε = 1e-5, the end of the range). Theorem 1 is not homogeneous
/// in w's unit, its ε-terms are constants, so the two programs are not the same and γ
/// differs by what that costs; at one fixed ε it differs by 4×.
#[test]
fn gamma_follows_the_disturbances_unit_across_the_rescaling() {
    use hinfgen::synthesis::search::search;
    use hinfgen::synthesis::theorem1::{disturbance_scale, MAX_DISTURBANCE_GAIN};
    let inputs = hinfgen::inputs::load(
        Path::new(&format!("{ROOT}/robots/three_link.urdf")),
        Some(Path::new(&format!("{ROOT}/robots/three_link.toml"))),
    )
    .expect("inputs");
    let opts = DesignOptions::from_spec(&inputs.spec);
    let m = hinfgen::linearize::linearize(&inputs.urdf.model, &inputs.spec, &opts.linearize)
        .expect("linearizes")
        .model;
    let mut big = m.clone();
    for d in [&mut big.d1, &mut big.d2, &mut big.d3] {
        *d *= 1000.0;
    }
    assert!(spectral_norm(&big.d1) > MAX_DISTURBANCE_GAIN);
    assert_eq!(disturbance_scale(&big), 0.1);
    assert_eq!(disturbance_scale(&m), 1.0);
    let best = |model: &LinearModel| {
        let r = search(
            &opts.search,
            |eps| {
                let out = solve(model, eps, &opts.solve);
                let g = out.gamma;
                (out, g)
            },
            |_, _| {},
        );
        r.best.expect("a design")
    };
    let (b0, b1) = (best(&m), best(&big));
    let (g0, g1) = (b0.gamma.unwrap(), b1.gamma.unwrap() / 1000.0);
    let k0 = b0.gains.unwrap().k_r;
    let k1 = b1.gains.unwrap().k_r;
    let moved = (&k1 - &k0).norm() / k0.norm();
    assert!(moved < 1e-3, "K_r moved by {moved:e}");
    assert!(
        (g1 - g0).abs() <= 5e-2 * g0,
        "γ {g0} vs {g1} (×1000 rescaled back)"
    );
}

/// The quadruped with one motor's column of B (and D₁₂) ×100, as an arm's light wrist
/// beside its shoulder: the columns now spread past `MAX_INPUT_SPREAD`, so the solver
/// meets U = S W̃ U″ with S balancing them. It is the same LMI in U: γ equals the unbalanced
/// solve's to the design's reproducibility tolerance, and the gain bound holds on K_r
/// itself (the bound is imposed on S W̃ U″, not on U″).
#[test]
fn balanced_inputs_keep_gamma_and_the_gain_bound() {
    use hinfgen::synthesis::theorem1::{input_scale, MAX_INPUT_SPREAD};
    let (m, opts) = linearized("robots/quadruped.urdf", "robots/quadruped.toml");
    assert!(
        input_scale(&m).is_none(),
        "the shipped quadruped is solved as it is"
    );
    let mut light = m.clone();
    light.b.column_mut(3).scale_mut(100.0);
    light.d12.column_mut(3).scale_mut(100.0);
    let norms: Vec<f64> = (0..light.n_u()).map(|j| light.b.column(j).norm()).collect();
    let spread = norms.iter().cloned().fold(0.0, f64::max)
        / norms.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread > MAX_INPUT_SPREAD, "spread {spread}");
    let s = input_scale(&light).expect("balanced");
    // every balanced column within √10 of the smallest
    for (j, n) in norms.iter().enumerate() {
        let r = n * s[(j, j)] / norms.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(
            (1.0 / 10f64.sqrt()..=10f64.sqrt()).contains(&r),
            "column {j}: {r}"
        );
    }
    assert_eq!(s[(3, 3)], 0.001, "972.6 / 2.851 = 341: three decades");
    let eps = 1e-3;
    let balanced = solve(&light, eps, &opts);
    let plain = solve(
        &light,
        eps,
        &SolveOptions {
            balance_inputs: false,
            ..opts.clone()
        },
    );
    let (gb, gp) = (
        balanced.gamma.expect("balanced"),
        plain.gamma.expect("plain"),
    );
    assert!(
        (gb - gp).abs() <= REPRODUCIBILITY_TOLERANCE * gp,
        "γ balanced {gb} vs plain {gp}"
    );
    let g = balanced.gains.as_ref().unwrap();
    assert!(spectral_norm(&g.k_r) <= opts.max_gain_kr.unwrap() * (1.0 + 1e-9));
    assert!(spectral_norm(&g.l) <= opts.max_gain_l.unwrap() * (1.0 + 1e-9));
}
