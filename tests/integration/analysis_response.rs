//! Exact e^{−t} response: closed forms, RK4 quadrature on random systems, trajectory.

use hinfgen::analysis::{exp_input_l2, exp_input_trajectory, spectral_abscissa, StateSpace};
use nalgebra::{DMatrix, DVector};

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

#[test]
fn first_order_closed_form() {
    // ẋ = −a x + w, z = x, w = e^{−t}: ∫ z² = 1/(2a(1 + a)) (also for a = 1, z = t e^{−t})
    let one = DVector::from_vec(vec![1.0]);
    let mut worst: f64 = 0.0;
    for &a in &[0.1, 0.5, 1.0, 2.0, 50.0] {
        let sys = StateSpace::strictly_proper(dm(1, 1, &[-a]), dm(1, 1, &[1.0]), dm(1, 1, &[1.0]))
            .unwrap();
        let r = exp_input_l2(&sys, &one, 1.0).unwrap();
        let want = (1.0 / (2.0 * a * (1.0 + a))).sqrt();
        let e = (r.z_l2 - want).abs() / want;
        worst = worst.max(e);
        assert!(e < 1e-12, "a={a}: {} vs {want}", r.z_l2);
        assert!((r.w_l2 - 0.5f64.sqrt()).abs() < 1e-15);
        assert!((r.ratio - want * 2f64.sqrt()).abs() < 1e-12 * r.ratio);
        // trajectory: z(t) = (e^{−t} − e^{−a t})/(a − 1), or t e^{−t} at a = 1
        let ts: Vec<f64> = (0..200).map(|k| k as f64 * 0.05).collect();
        let z = exp_input_trajectory(&sys, &one, 1.0, &ts).unwrap();
        for (t, zk) in ts.iter().zip(&z) {
            let exact = if a == 1.0 {
                t * (-t).exp()
            } else {
                ((-t).exp() - (-a * t).exp()) / (a - 1.0)
            };
            assert!(
                (zk[0] - exact).abs() < 1e-13,
                "a={a} t={t}: {} vs {exact}",
                zk[0]
            );
        }
    }
    println!("first-order e^(-t) L2: worst rel err {worst:.2e}");
}

/// RK4 of the augmented system, accumulating ∫|z|² with the same scheme.
fn rk4_l2(sys: &StateSpace, v: &DVector<f64>, h: f64, t_end: f64) -> f64 {
    let n = sys.n_states();
    let bv = sys.b() * v;
    let dv = sys.d() * v;
    let f = |x: &DVector<f64>, s: f64| sys.a() * x + &bv * s;
    let zsq = |x: &DVector<f64>, s: f64| (sys.c() * x + &dv * s).norm_squared();
    let mut x = DVector::<f64>::zeros(n);
    let mut t: f64 = 0.0;
    let mut acc = 0.0;
    while t < t_end {
        let s0 = (-t).exp();
        let sm = (-(t + h / 2.0)).exp();
        let s1 = (-(t + h)).exp();
        let k1 = f(&x, s0);
        let x2 = &x + &k1 * (h / 2.0);
        let k2 = f(&x2, sm);
        let x3 = &x + &k2 * (h / 2.0);
        let k3 = f(&x3, sm);
        let x4 = &x + &k3 * h;
        let k4 = f(&x4, s1);
        let xn = &x + (&k1 + &k2 * 2.0 + &k3 * 2.0 + &k4) * (h / 6.0);
        // Simpson on [t, t+h] with the midpoint from a cubic Hermite estimate of x(t + h/2)
        let xm = (&x + &xn) * 0.5 + (&k1 - f(&xn, s1)) * (h / 8.0);
        acc += h / 6.0 * (zsq(&x, s0) + 4.0 * zsq(&xm, sm) + zsq(&xn, s1));
        x = xn;
        t += h;
    }
    acc
}

#[test]
fn random_systems_against_quadrature() {
    let mut rng = Lcg(2024);
    let mut worst: f64 = 0.0;
    for case in 0..8 {
        let n = 2 + case % 5;
        let m = 1 + case % 2;
        let p = 1 + case % 3;
        let mut a = rng.mat(n, n) * 2.0;
        let alpha = spectral_abscissa(&a).unwrap();
        for i in 0..n {
            a[(i, i)] -= alpha + 0.3;
        }
        let sys = StateSpace::new(a, rng.mat(n, m), rng.mat(p, n), rng.mat(p, m) * 0.5).unwrap();
        let v = DVector::from_fn(m, |_, _| rng.next());
        let exact = exp_input_l2(&sys, &v, 1.0).unwrap();
        let slowest = -spectral_abscissa(sys.a()).unwrap().max(-1.0);
        let t_end = 45.0 / slowest.min(1.0);
        let quad = rk4_l2(&sys, &v, 2e-3, t_end).sqrt();
        let e = (exact.z_l2 - quad).abs() / quad;
        worst = worst.max(e);
        assert!(
            e < 1e-7,
            "case {case}: exact {} vs quadrature {quad}",
            exact.z_l2
        );
        // L2 gain bound: ratio ≤ ‖G‖∞
        let hn = sys.hinf_norm().unwrap();
        assert!(exact.ratio <= hn.upper * (1.0 + 1e-12));
        assert!((exact.w_l2 - v.norm() / 2f64.sqrt()).abs() < 1e-15);
    }
    println!("random e^(-t) L2 vs RK4+Simpson quadrature: worst rel diff {worst:.2e}");
}

#[test]
fn errors() {
    let sys =
        StateSpace::strictly_proper(dm(1, 1, &[1.0]), dm(1, 1, &[1.0]), dm(1, 1, &[1.0])).unwrap();
    let one = DVector::from_vec(vec![1.0]);
    assert!(exp_input_l2(&sys, &one, 1.0).is_err()); // unstable
    assert!(exp_input_trajectory(&sys, &one, 1.0, &[0.0, 1.0]).is_ok()); // fine for plots
    assert!(exp_input_trajectory(&sys, &one, 1.0, &[1.0, 0.5]).is_err()); // decreasing
    assert!(exp_input_l2(&sys, &DVector::from_vec(vec![1.0, 2.0]), 1.0).is_err());
    assert!(exp_input_l2(&sys, &one, 0.0).is_err());
}
