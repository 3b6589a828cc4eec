//! Eigenvalues, expm, ZOH and Lyapunov solvers.

use hinfgen::analysis::{
    c2d_zoh, eigenvalues, expm, is_hurwitz, is_schur_stable, lyap_continuous, lyap_discrete,
    spectral_abscissa, spectral_radius, zoh, StateSpace,
};
use nalgebra::{Complex, DMatrix};

fn dm(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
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

/// Max over `got` of the distance to the nearest unused `want` (a matching, greedy).
fn match_err(got: &[Complex<f64>], want: &[Complex<f64>]) -> f64 {
    assert_eq!(got.len(), want.len());
    let mut used = vec![false; want.len()];
    let mut worst: f64 = 0.0;
    for g in got {
        let (j, d) = want
            .iter()
            .enumerate()
            .filter(|(j, _)| !used[*j])
            .map(|(j, w)| (j, (g - w).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        used[j] = true;
        worst = worst.max(d);
    }
    worst
}

#[test]
fn eigenvalues_known_cases() {
    // companion matrix of (s+1)(s+2)(s+3)(s²+2s+5): roots −1, −2, −3, −1±2j
    // poly: (s³+6s²+11s+6)(s²+2s+5) = s⁵ + 8s⁴ + 28s³ + 58s² + 67s + 30
    let c = dm(
        5,
        5,
        &[
            -8.0, -28.0, -58.0, -67.0, -30.0, //
            1.0, 0.0, 0.0, 0.0, 0.0, //
            0.0, 1.0, 0.0, 0.0, 0.0, //
            0.0, 0.0, 1.0, 0.0, 0.0, //
            0.0, 0.0, 0.0, 1.0, 0.0,
        ],
    );
    let want = [
        Complex::new(-1.0, 0.0),
        Complex::new(-2.0, 0.0),
        Complex::new(-3.0, 0.0),
        Complex::new(-1.0, 2.0),
        Complex::new(-1.0, -2.0),
    ];
    let e = match_err(&eigenvalues(&c).unwrap(), &want);
    println!("companion: {e:.2e}");
    assert!(e < 1e-10);
    // cyclic permutation (stalls unshifted/standard-shift QR): eigenvalues = 4th roots of unity
    let p = dm(
        4,
        4,
        &[
            0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
        ],
    );
    let want = [
        Complex::new(1.0, 0.0),
        Complex::new(-1.0, 0.0),
        Complex::new(0.0, 1.0),
        Complex::new(0.0, -1.0),
    ];
    let e = match_err(&eigenvalues(&p).unwrap(), &want);
    println!("permutation: {e:.2e}");
    assert!(e < 1e-12);
    // zero, 1x1, empty, badly scaled
    assert_eq!(eigenvalues(&DMatrix::zeros(3, 3)).unwrap().len(), 3);
    assert!(eigenvalues(&DMatrix::zeros(0, 0)).unwrap().is_empty());
    let s = dm(3, 3, &[1.0, 1e6, 0.0, 1e-6, 2.0, 1e8, 0.0, 1e-8, 3.0]);
    let ev = eigenvalues(&s).unwrap();
    let tr: f64 = ev.iter().map(|z| z.re).sum();
    assert!((tr - 6.0).abs() < 1e-9);
    assert!(eigenvalues(&dm(2, 3, &[0.0; 6])).is_err());
    assert!(eigenvalues(&dm(1, 1, &[f64::INFINITY])).is_err());
}

#[test]
fn eigenvalues_random_vs_nalgebra() {
    let mut rng = Lcg(7);
    let mut worst: f64 = 0.0;
    for n in 2..25 {
        let a = rng.mat(n, n);
        let mine = eigenvalues(&a).unwrap();
        let theirs: Vec<Complex<f64>> = a
            .clone()
            .try_schur(1e-15, 100000)
            .unwrap()
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect();
        let e = match_err(&mine, &theirs);
        worst = worst.max(e);
        // conjugate symmetry and trace
        let tr: f64 = mine.iter().map(|z| z.re).sum();
        assert!((tr - a.trace()).abs() < 1e-10 * n as f64);
        let im: f64 = mine.iter().map(|z| z.im).sum();
        assert!(im.abs() < 1e-10);
    }
    println!("random vs nalgebra Schur: worst {worst:.2e}");
    assert!(worst < 1e-9);
}

#[test]
fn stability_predicates() {
    let a = dm(2, 2, &[0.0, 1.0, -4.0, -0.02]);
    assert!(is_hurwitz(&a, 1e-9).unwrap());
    assert!(!is_hurwitz(&a, 0.02).unwrap());
    assert!((spectral_abscissa(&a).unwrap() + 0.01).abs() < 1e-12);
    let d = dm(2, 2, &[0.5, 0.4, -0.4, 0.5]);
    assert!((spectral_radius(&d).unwrap() - (0.41f64).sqrt()).abs() < 1e-14);
    assert!(is_schur_stable(&d, 1e-9).unwrap());
    assert!(!is_schur_stable(&(d * 2.0), 1e-9).unwrap());
    assert!(is_hurwitz(&a, -1.0).is_err());
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |s, x| s.max(x.abs()))
}

#[test]
fn expm_closed_forms() {
    // diagonal
    let d = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![-3.0, 0.0, 1.5, 20.0]));
    let e = expm(&d).unwrap();
    let mut worst: f64 = 0.0;
    for i in 0..4 {
        worst = worst.max((e[(i, i)] - d[(i, i)].exp()).abs() / d[(i, i)].exp());
    }
    println!("expm diagonal rel err {worst:.2e}");
    // a few squarings (‖A‖₁ = 20 → s = 2) amplify rounding: allow a few hundred ε
    assert!(worst < 1e-13);
    // nilpotent: strictly upper shift N (4x4) times t: e^{tN} = I + tN + t²N²/2 + t³N³/6
    for &t in &[0.1, 1.0, 7.0] {
        let mut n = DMatrix::<f64>::zeros(4, 4);
        for i in 0..3 {
            n[(i, i + 1)] = t;
        }
        let e = expm(&n).unwrap();
        let n2 = &n * &n;
        let want = DMatrix::identity(4, 4) + &n + &n2 / 2.0 + &n2 * &n / 6.0;
        let err = max_abs(&(e - &want)) / max_abs(&want);
        println!("expm nilpotent t={t} rel err {err:.2e}");
        assert!(err < 1e-14);
    }
    // rotation: e^{[[0, −θ],[θ, 0]]} = [[cos, −sin],[sin, cos]]
    for &th in &[0.3, 3.0, 100.0] {
        let e = expm(&dm(2, 2, &[0.0, -th, th, 0.0])).unwrap();
        let want = dm(2, 2, &[th.cos(), -th.sin(), th.sin(), th.cos()]);
        let err = max_abs(&(e - want));
        println!("expm rotation θ={th} abs err {err:.2e}");
        assert!(err < 1e-12 * th.max(1.0));
    }
    assert!(expm(&dm(1, 2, &[0.0, 0.0])).is_err());
    assert!(expm(&dm(1, 1, &[f64::NAN])).is_err());
    assert!(expm(&dm(1, 1, &[1000.0])).is_err()); // overflow → error, not inf
}

#[test]
fn expm_inverse_identity_and_nalgebra() {
    let mut rng = Lcg(99);
    let mut worst_inv: f64 = 0.0;
    let mut worst_na: f64 = 0.0;
    for (k, n) in [1usize, 2, 3, 5, 8, 12, 20].iter().enumerate() {
        for &scale in &[0.01, 0.5, 2.0, 10.0] {
            let a = rng.mat(*n, *n) * scale;
            let e = expm(&a).unwrap();
            let ei = expm(&(-&a)).unwrap();
            let prod = &e * &ei - DMatrix::<f64>::identity(*n, *n);
            // κ grows like e^{2‖A‖}: normalise by ‖e^A‖‖e^{−A}‖
            let err = max_abs(&prod) / (max_abs(&e) * max_abs(&ei)).max(1.0);
            worst_inv = worst_inv.max(err);
            let na = a.clone().exp();
            let d = max_abs(&(&e - &na)) / max_abs(&na);
            worst_na = worst_na.max(d);
            let _ = k;
        }
    }
    println!(
        "expm: worst ‖e^A e^−A − I‖ (normalised) {worst_inv:.2e}, worst vs nalgebra {worst_na:.2e}"
    );
    assert!(worst_inv < 1e-12);
    assert!(worst_na < 1e-11);
}

#[test]
fn zoh_scalar_closed_form() {
    for &(a, b, dt) in &[
        (-2.0, 3.0, 0.1),
        (0.5, 1.0, 0.01),
        (-100.0, 1.0, 1.0),
        (1e-9, 2.0, 0.5),
    ] {
        let (phi, gam) = zoh(&dm(1, 1, &[a]), &dm(1, 1, &[b]), dt).unwrap();
        let want_phi = (a * dt).exp();
        let want_gam = b * (a * dt).exp_m1() / a;
        let e1 = (phi[(0, 0)] - want_phi).abs() / want_phi;
        let e2 = (gam[(0, 0)] - want_gam).abs() / want_gam.abs();
        println!("zoh a={a} dt={dt}: Φ rel {e1:.2e}, Γ rel {e2:.2e}");
        assert!(e1 < 1e-14 && e2 < 1e-13);
    }
    // singular A: double integrator, Γ = [dt²/2; dt]
    let (phi, gam) = zoh(
        &dm(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        &dm(2, 1, &[0.0, 1.0]),
        0.2,
    )
    .unwrap();
    assert!((phi[(0, 1)] - 0.2).abs() < 1e-15);
    assert!((gam[(0, 0)] - 0.02).abs() < 1e-15 && (gam[(1, 0)] - 0.2).abs() < 1e-15);
    let sys =
        StateSpace::strictly_proper(dm(1, 1, &[-1.0]), dm(1, 1, &[1.0]), dm(1, 1, &[1.0])).unwrap();
    let d = c2d_zoh(&sys, 0.1).unwrap();
    assert_eq!(d.dt(), 0.1);
    assert!(zoh(&dm(1, 1, &[1.0]), &dm(1, 1, &[1.0]), -1.0).is_err());
}

#[test]
fn lyapunov_continuous_and_discrete() {
    // scalar: 2aX + q = 0 → X = −q/(2a); discrete: a²X − X + q = 0 → X = q/(1 − a²)
    let x = lyap_continuous(&dm(1, 1, &[-2.0]), &dm(1, 1, &[3.0])).unwrap();
    assert!((x[(0, 0)] - 0.75).abs() < 1e-15);
    let x = lyap_discrete(&dm(1, 1, &[0.5]), &dm(1, 1, &[3.0])).unwrap();
    assert!((x[(0, 0)] - 4.0).abs() < 1e-14);
    let mut rng = Lcg(3);
    let mut worst_c: f64 = 0.0;
    let mut worst_d: f64 = 0.0;
    let mut worst_kr: f64 = 0.0;
    for n in [2usize, 3, 6, 10, 25, 45] {
        let mut a = rng.mat(n, n);
        let alpha = spectral_abscissa(&a).unwrap();
        for i in 0..n {
            a[(i, i)] -= alpha + 0.3;
        }
        let g = rng.mat(n, n);
        let q = &g * g.transpose();
        let x = lyap_continuous(&a, &q).unwrap();
        let r = (a.transpose() * &x + &x * &a + &q).norm() / (a.norm() * x.norm());
        worst_c = worst_c.max(r);
        assert!(
            x.clone().cholesky().is_some(),
            "Gramian must be positive definite"
        );
        // discrete with a Schur-stable matrix
        let rho = spectral_radius(&a).unwrap();
        let ad = &a / (rho * 1.2);
        let xd = lyap_discrete(&ad, &q).unwrap();
        let rd = (ad.transpose() * &xd * &ad - &xd + &q).norm() / xd.norm();
        worst_d = worst_d.max(rd);
        // cross-check against an explicit Kronecker solve for small n
        if n <= 10 {
            let nn = n * n;
            let mut k = DMatrix::<f64>::zeros(nn, nn);
            let at = a.transpose();
            let eye = DMatrix::<f64>::identity(n, n);
            k += eye.kronecker(&at) + at.kronecker(&eye);
            let rhs = DMatrix::from_iterator(nn, 1, q.iter().map(|v| -v));
            let sol = k.lu().solve(&rhs).unwrap();
            let xk = DMatrix::from_column_slice(n, n, sol.as_slice());
            worst_kr = worst_kr.max((&xk - &x).norm() / x.norm());
        }
    }
    println!(
        "lyap: worst cont residual {worst_c:.2e}, disc {worst_d:.2e}, vs Kronecker {worst_kr:.2e}"
    );
    assert!(worst_c < 1e-12 && worst_d < 1e-12 && worst_kr < 1e-10);
    // singular (λ = 0) → error, not panic or garbage
    assert!(lyap_continuous(&dm(1, 1, &[0.0]), &dm(1, 1, &[1.0])).is_err());
    assert!(lyap_discrete(&dm(1, 1, &[1.0]), &dm(1, 1, &[1.0])).is_err());
}
