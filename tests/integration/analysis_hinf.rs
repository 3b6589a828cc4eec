//! H∞ norm tests: closed forms, feed-through, MIMO, all-pass, random systems vs a sweep,
//! discrete norm vs closed forms and the bilinear transform.

use hinfgen::analysis::{
    bilinear_to_continuous, hinf_norm, hinf_norm_discrete, AnalysisError, DiscreteStateSpace,
    HinfOptions, StateSpace,
};
use nalgebra::DMatrix;

fn dm(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn mat(&mut self, r: usize, c: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| self.next())
    }
}

fn check(sys: &StateSpace, expected: f64, tol: f64, label: &str) -> f64 {
    let r = sys.hinf_norm().unwrap();
    let e = rel(r.norm, expected);
    println!(
        "{label}: norm {:.15} expected {:.15} rel err {e:.2e} peak ω {:.6e} bracket [{:.15}, {:.15}] its {}",
        r.norm, expected, r.peak_frequency, r.lower, r.upper, r.iterations
    );
    assert!(e <= tol, "{label}: rel err {e:e}");
    assert!(r.lower <= r.upper);
    assert!(r.upper <= r.lower * (1.0 + 1e-8));
    e
}

#[test]
fn first_order_lag() {
    for &(k, a) in &[(1.0, 1.0), (3.0, 0.5), (-2.0, 40.0), (1e-3, 1e-3)] {
        let sys =
            StateSpace::strictly_proper(dm(1, 1, &[-a]), dm(1, 1, &[1.0]), dm(1, 1, &[k])).unwrap();
        check(&sys, (k / a).abs(), 1e-6, &format!("k/(s+a) k={k} a={a}"));
        let r = sys.hinf_norm().unwrap();
        assert!(r.peak_frequency.abs() < 1e-6 * a, "peak at 0");
    }
}

fn resonance(w: f64, z: f64) -> StateSpace {
    // ẋ1 = x2, ẋ2 = −w² x1 − 2ζw x2 + w² u, y = x1
    StateSpace::strictly_proper(
        dm(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]),
        dm(2, 1, &[0.0, w * w]),
        dm(1, 2, &[1.0, 0.0]),
    )
    .unwrap()
}

#[test]
fn lightly_damped_resonance() {
    for &z in &[0.01, 0.2, 0.001, 0.5] {
        for &w in &[1.0, 30.0, 0.05] {
            let sys = resonance(w, z);
            let expected = 1.0 / (2.0 * z * (1.0 - z * z).sqrt());
            check(&sys, expected, 1e-6, &format!("resonance ζ={z} ω={w}"));
            let r = sys.hinf_norm().unwrap();
            let wpk = w * (1.0 - 2.0 * z * z).sqrt();
            assert!(
                rel(r.peak_frequency, wpk) < 1e-3,
                "peak {} vs {wpk}",
                r.peak_frequency
            );
        }
    }
}

#[test]
fn feedthrough_peak_at_zero_and_infinity() {
    // (s + b)/(s + a) = 1 + (b − a)/(s + a): A = −a, B = 1, C = b − a, D = 1.
    // |G(jω)|² = (ω² + b²)/(ω² + a²): b > a → peak b/a at ω = 0; b < a → sup 1 at ω = ∞.
    for &(a, b) in &[(1.0, 3.0), (2.0, 0.5), (1.0, 1e-3), (0.1, 100.0)] {
        let sys = StateSpace::new(
            dm(1, 1, &[-a]),
            dm(1, 1, &[1.0]),
            dm(1, 1, &[b - a]),
            dm(1, 1, &[1.0]),
        )
        .unwrap();
        let expected = if b > a { b / a } else { 1.0 };
        check(&sys, expected, 1e-6, &format!("(s+{b})/(s+{a})"));
        let r = sys.hinf_norm().unwrap();
        if b < a {
            assert!(r.peak_frequency.is_infinite());
        } else {
            assert!(r.peak_frequency < 1e-6);
        }
    }
}

#[test]
fn mimo_diagonal_max_of_channels() {
    // diag(2/(s+1), resonance ζ=0.05 (norm ≈ 10.0125), 3/(s+10)) plus cross feed-through 0
    let z: f64 = 0.05;
    let w: f64 = 4.0;
    let a = dm(
        4,
        4,
        &[
            -1.0,
            0.0,
            0.0,
            0.0, //
            0.0,
            0.0,
            1.0,
            0.0, //
            0.0,
            -w * w,
            -2.0 * z * w,
            0.0, //
            0.0,
            0.0,
            0.0,
            -10.0,
        ],
    );
    let b = dm(
        4,
        3,
        &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, w * w, 0.0, 0.0, 0.0, 1.0],
    );
    let c = dm(
        3,
        4,
        &[2.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0],
    );
    let sys = StateSpace::strictly_proper(a, b, c).unwrap();
    let expected = (1.0 / (2.0 * z * (1.0 - z * z).sqrt())).max(2.0).max(0.3);
    check(&sys, expected, 1e-6, "MIMO diagonal");
}

#[test]
fn all_pass_is_one_everywhere() {
    // (s − a)/(s + a) = 1 − 2a/(s + a); and a 2nd-order all-pass (s² − 2ζws + w²)/(s² + 2ζws + w²)
    let a = 2.0;
    let s1 = StateSpace::new(
        dm(1, 1, &[-a]),
        dm(1, 1, &[1.0]),
        dm(1, 1, &[-2.0 * a]),
        dm(1, 1, &[1.0]),
    )
    .unwrap();
    check(&s1, 1.0, 1e-6, "first-order all-pass");
    let (w, z) = (3.0, 0.1);
    // G = 1 − 4ζw s / (s² + 2ζw s + w²); controllable form, y = −4ζw x2 + u
    let s2 = StateSpace::new(
        dm(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]),
        dm(2, 1, &[0.0, 1.0]),
        dm(1, 2, &[0.0, -4.0 * z * w]),
        dm(1, 1, &[1.0]),
    )
    .unwrap();
    check(&s2, 1.0, 1e-6, "second-order all-pass");
    for &om in &[0.0, 0.1, 1.0, 2.9, 3.0, 10.0, 1e4] {
        for s in [&s1, &s2] {
            let v = s.sigma_max_at(om).unwrap();
            assert!((v - 1.0).abs() < 1e-12, "all-pass |G(j{om})| = {v}");
        }
    }
}

#[test]
fn non_minimal_realization() {
    // 1/(s+1) with an uncontrollable lightly damped mode and an unobservable fast mode.
    let a = dm(
        4,
        4,
        &[
            -1.0, 0.0, 0.0, 0.0, //
            0.0, -0.001, 5.0, 0.0, //
            0.0, -5.0, -0.001, 0.0, //
            0.0, 0.0, 0.0, -100.0,
        ],
    );
    let b = dm(4, 1, &[1.0, 0.0, 0.0, 1.0]);
    let c = dm(1, 4, &[1.0, 1.0, 1.0, 0.0]);
    let sys = StateSpace::strictly_proper(a, b, c).unwrap();
    check(&sys, 1.0, 1e-6, "non-minimal");
}

#[test]
fn unstable_is_an_error() {
    let sys =
        StateSpace::strictly_proper(dm(1, 1, &[0.5]), dm(1, 1, &[1.0]), dm(1, 1, &[1.0])).unwrap();
    assert!(matches!(
        sys.hinf_norm(),
        Err(AnalysisError::UnstableContinuous { .. })
    ));
    let integ =
        StateSpace::strictly_proper(dm(1, 1, &[0.0]), dm(1, 1, &[1.0]), dm(1, 1, &[1.0])).unwrap();
    assert!(integ.hinf_norm().is_err());
}

#[test]
fn static_gain_and_empty() {
    let sys = StateSpace::new(
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, 2),
        DMatrix::zeros(2, 0),
        dm(2, 2, &[3.0, 4.0, 0.0, 0.0]),
    )
    .unwrap();
    assert!(rel(sys.hinf_norm().unwrap().norm, 5.0) < 1e-14);
}

fn random_stable(rng: &mut Lcg, n: usize, m: usize, p: usize, with_d: bool) -> StateSpace {
    let mut a = rng.mat(n, n) * 2.0;
    let alpha = hinfgen::analysis::spectral_abscissa(&a).unwrap();
    let shift = alpha + 0.05 + 0.5 * rng.next().abs();
    for i in 0..n {
        a[(i, i)] -= shift;
    }
    let d = if with_d {
        rng.mat(p, m) * 0.3
    } else {
        DMatrix::zeros(p, m)
    };
    StateSpace::new(a, rng.mat(n, m), rng.mat(p, n), d).unwrap()
}

/// Golden-section maximisation of σ_max on [lo, hi].
fn refine(sys: &StateSpace, mut lo: f64, mut hi: f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let f = |w: f64| sys.sigma_max_at(w).unwrap();
    let mut x1 = hi - g * (hi - lo);
    let mut x2 = lo + g * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..200 {
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + g * (hi - lo);
            f2 = f(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - g * (hi - lo);
            f1 = f(x1);
        }
    }
    f1.max(f2).max(f(lo)).max(f(hi))
}

#[test]
fn random_systems_against_dense_sweep() {
    let mut rng = Lcg(12345);
    let mut worst_refine: f64 = 0.0;
    let mut worst_excess: f64 = f64::NEG_INFINITY;
    for case in 0..40 {
        let n = 1 + case % 8;
        let m = 1 + case % 3;
        let p = 1 + (case / 3) % 3;
        let sys = random_stable(&mut rng, n, m, p, case % 2 == 0);
        let r = sys.hinf_norm().unwrap();
        // dense sweep, 6000 log points over [1e-4, 1e4]
        let mut best = (sys.sigma_max_at(0.0).unwrap(), 0usize);
        let k = 6000;
        let ws: Vec<f64> = (0..=k)
            .map(|i| 10f64.powf(-4.0 + 8.0 * i as f64 / k as f64))
            .collect();
        for (i, &w) in ws.iter().enumerate() {
            let s = sys.sigma_max_at(w).unwrap();
            if s > best.0 {
                best = (s, i);
            }
        }
        let sd = hinfgen::analysis::eigenvalues(&(sys.d().transpose() * sys.d()))
            .unwrap()
            .iter()
            .map(|z| z.re)
            .fold(0.0, f64::max)
            .sqrt();
        let sweep_max = best.0.max(sd);
        worst_excess = worst_excess.max((sweep_max - r.norm) / r.norm);
        assert!(
            r.norm >= sweep_max * (1.0 - 1e-12),
            "case {case}: norm {} < sweep {}",
            r.norm,
            sweep_max
        );
        // local refinement around the reported peak (finite) must agree
        if r.peak_frequency.is_finite() && r.peak_frequency > 0.0 {
            let w = r.peak_frequency;
            let fine = refine(&sys, w * 0.9, w * 1.1);
            let e = (fine - r.norm).abs() / r.norm;
            worst_refine = worst_refine.max(e);
            assert!(e < 1e-6, "case {case}: refine {fine} vs {}", r.norm);
            assert!(fine <= r.upper * (1.0 + 1e-12));
        }
        // the sweep's argmax, refined, must not exceed the upper bound
        let i = best.1;
        if i > 0 && i < k {
            let fine = refine(&sys, ws[i - 1], ws[i + 1]);
            assert!(
                fine <= r.upper * (1.0 + 1e-10),
                "case {case}: refined sweep {fine} > upper {}",
                r.upper
            );
        }
    }
    println!("random: worst |refine − norm|/norm = {worst_refine:.2e}, worst (sweep − norm)/norm = {worst_excess:.2e}");
}

#[test]
fn options_are_validated() {
    let sys = resonance(1.0, 0.1);
    let o = HinfOptions {
        rel_tol: -1.0,
        ..HinfOptions::default()
    };
    assert!(hinf_norm(&sys, &o).is_err());
    let o = HinfOptions {
        max_iter: 0,
        ..HinfOptions::default()
    };
    assert!(hinf_norm(&sys, &o).is_err());
}

#[test]
fn discrete_first_order_closed_form() {
    // G(z) = k/(z − a): |G(e^{jθ})| = |k|/|e^{jθ} − a|, max at θ = 0 (a > 0) → |k|/(1 − a),
    // at θ = π (a < 0) → |k|/(1 + a)... i.e. |k|/(1 − |a|).
    for &(k, a) in &[(1.0, 0.5), (2.0, -0.7), (0.3, 0.99), (1.0, 0.0)] {
        let sys = DiscreteStateSpace::new(
            dm(1, 1, &[a]),
            dm(1, 1, &[1.0]),
            dm(1, 1, &[k]),
            dm(1, 1, &[0.0]),
            0.01,
        )
        .unwrap();
        let r = sys.hinf_norm().unwrap();
        let expected = k / (1.0 - f64::abs(a));
        let e = rel(r.norm, expected);
        println!(
            "discrete k/(z−a) k={k} a={a}: {} vs {expected} rel {e:.2e} θ={}",
            r.norm, r.peak_theta
        );
        assert!(e < 1e-6);
        if a > 0.0 {
            assert!(r.peak_theta.abs() < 1e-6);
        }
        if a < 0.0 {
            assert!((r.peak_theta - std::f64::consts::PI).abs() < 1e-6);
        }
    }
}

#[test]
fn discrete_matches_tustin_and_zoh_of_resonance() {
    // ZOH of a lightly damped resonance, compare with a sweep on the unit circle, and the
    // bilinear continuous equivalent must take the same values on the axis.
    let c = resonance(2.0, 0.05);
    let d = c.discretize_zoh(0.05).unwrap();
    let r = d.hinf_norm().unwrap();
    let ct = bilinear_to_continuous(&d).unwrap();
    for &w in &[0.0, 0.3, 1.0, 5.0, 100.0] {
        let theta = 2.0 * f64::atan(w);
        let a = ct.sigma_max_at(w).unwrap();
        let b = d.sigma_max_at_theta(theta).unwrap();
        assert!(rel(a, b) < 1e-12, "Tustin mismatch at ω={w}: {a} vs {b}");
    }
    let mut best: f64 = 0.0;
    let k = 20000;
    for i in 0..=k {
        let th = std::f64::consts::PI * i as f64 / k as f64;
        best = best.max(d.sigma_max_at_theta(th).unwrap());
    }
    assert!(r.norm >= best * (1.0 - 1e-12));
    let at_peak = d.sigma_max_at_theta(r.peak_theta).unwrap();
    let e = rel(at_peak, r.norm);
    println!(
        "discrete resonance: norm {} sweep {} at peak {} ({e:.2e})",
        r.norm, best, at_peak
    );
    assert!(e < 1e-9);
    let o = hinf_norm_discrete(&d, &HinfOptions::default()).unwrap();
    assert_eq!(o.norm, r.norm);
    // unstable discrete
    let u = DiscreteStateSpace::new(
        dm(1, 1, &[1.2]),
        dm(1, 1, &[1.0]),
        dm(1, 1, &[1.0]),
        dm(1, 1, &[0.0]),
        1.0,
    )
    .unwrap();
    assert!(matches!(
        u.hinf_norm(),
        Err(AnalysisError::UnstableDiscrete { .. })
    ));
}

#[test]
fn dimension_errors() {
    assert!(matches!(
        StateSpace::new(
            dm(2, 2, &[0.0; 4]),
            dm(1, 1, &[0.0]),
            dm(1, 2, &[0.0; 2]),
            dm(1, 1, &[0.0])
        ),
        Err(AnalysisError::Dimension { .. })
    ));
    assert!(matches!(
        StateSpace::new(
            dm(2, 1, &[0.0; 2]),
            dm(2, 1, &[0.0; 2]),
            dm(1, 2, &[0.0; 2]),
            dm(1, 1, &[0.0])
        ),
        Err(AnalysisError::NotSquare { .. })
    ));
    assert!(matches!(
        StateSpace::new(
            dm(1, 1, &[f64::NAN]),
            dm(1, 1, &[0.0]),
            dm(1, 1, &[0.0]),
            dm(1, 1, &[0.0])
        ),
        Err(AnalysisError::NonFinite { .. })
    ));
    assert!(DiscreteStateSpace::new(
        dm(1, 1, &[0.0]),
        dm(1, 1, &[0.0]),
        dm(1, 1, &[0.0]),
        dm(1, 1, &[0.0]),
        0.0
    )
    .is_err());
}

/// Block-diagonal chain of resonances (ωᵢ, ζᵢ) with random input/output mixing.
fn multi_resonance(rng: &mut Lcg, modes: &[(f64, f64)], m: usize, p: usize) -> StateSpace {
    let n = 2 * modes.len();
    let mut a = DMatrix::<f64>::zeros(n, n);
    for (k, &(w, z)) in modes.iter().enumerate() {
        a[(2 * k, 2 * k + 1)] = 1.0;
        a[(2 * k + 1, 2 * k)] = -w * w;
        a[(2 * k + 1, 2 * k + 1)] = -2.0 * z * w;
    }
    // random similarity to hide the structure
    let t = DMatrix::<f64>::identity(n, n) + rng.mat(n, n) * 0.3;
    let ti = t.clone().try_inverse().unwrap();
    StateSpace::new(
        &t * a * &ti,
        &t * rng.mat(n, m),
        rng.mat(p, n) * &ti,
        rng.mat(p, m) * 0.1,
    )
    .unwrap()
}

#[test]
fn hard_cases_stress() {
    let mut rng = Lcg(777);
    let mut worst: f64 = 0.0;
    let cases: Vec<Vec<(f64, f64)>> = vec![
        vec![(1.0, 1e-5), (1.001, 1e-5)],
        vec![(1e-3, 0.01), (1.0, 0.001), (1e3, 0.02)],
        vec![(5.0, 0.002), (5.01, 0.003), (5.02, 0.001), (20.0, 0.3)],
        (0..12)
            .map(|k| (1.0 + 0.37 * k as f64, 0.005 + 0.001 * k as f64))
            .collect(),
    ];
    for (ci, modes) in cases.iter().enumerate() {
        for &(m, p) in &[(1usize, 1usize), (2, 3)] {
            let sys = multi_resonance(&mut rng, modes, m, p);
            let r = sys.hinf_norm().unwrap();
            let at = sys.sigma_max_at(r.peak_frequency).unwrap();
            assert!(
                (at - r.norm).abs() <= 1e-12 * r.norm,
                "lower bound must be attained"
            );
            // refine on a fine grid around every mode
            let mut best: f64 = 0.0;
            for &(w, _) in modes {
                let lo = w * 0.95;
                let hi = w * 1.05;
                let k = 5000;
                let mut bi = 0;
                let mut bv = 0.0;
                for i in 0..=k {
                    let om = lo + (hi - lo) * i as f64 / k as f64;
                    let s = sys.sigma_max_at(om).unwrap();
                    if s > bv {
                        bv = s;
                        bi = i;
                    }
                }
                let step = (hi - lo) / k as f64;
                let om = lo + step * bi as f64;
                best = best.max(refine(&sys, om - step, om + step));
            }
            let e = (best - r.norm) / r.norm;
            worst = worst.max(e);
            println!(
                "stress case {ci} ({m}x{p}): norm {:.12e} refined-grid {:.12e} rel {e:.2e} its {}",
                r.norm, best, r.iterations
            );
            assert!(
                best <= r.upper * (1.0 + 1e-10),
                "grid {best} exceeds upper {}",
                r.upper
            );
        }
    }
    println!("stress: worst (grid − norm)/norm = {worst:.2e}");
}
