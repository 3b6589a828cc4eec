use nalgebra::DMatrix;

use super::*;
use crate::linearize::LinearModel;
use crate::synthesis::theorem1::assemble;
use crate::synthesis::SolveOptions;
use crate::synthesis::SolveStatus;

/// A reproducible pseudo-random stream in [−1, 1).
pub(super) struct Rng(u64);
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    pub fn matrix(&mut self, r: usize, c: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| self.next())
    }
    /// A well-conditioned symmetric positive definite matrix.
    pub fn spd(&mut self, n: usize) -> DMatrix<f64> {
        let a = self.matrix(n, n);
        &a * a.transpose() * (0.5 / n as f64) + DMatrix::identity(n, n)
    }
}

/// A small plant with every part of Theorem 1's LMI: static states, an effort term,
/// more sensors than the observer needs.
pub(super) fn small_model(rng: &mut Rng) -> LinearModel {
    let (nr, nrho, nu, nw, ny, nz) = (3, 2, 2, 1, 4, 2);
    let b = rng.matrix(nr, nu);
    let mut ce = rng.matrix(ny, nr + nrho);
    // One redundant sensor: the V reduction has something to do.
    let row = ce.row(0) * 2.0;
    ce.set_row(ny - 1, &row);
    LinearModel {
        a_r: rng.matrix(nr, nr) - DMatrix::identity(nr, nr),
        a_rho: &b * rng.matrix(nu, nrho),
        b,
        d1: rng.matrix(nr, nw),
        ce,
        d2: rng.matrix(ny, nw) * 0.1,
        c1: rng.matrix(nz, nr),
        c2: rng.matrix(nz, nr + nrho),
        d3: rng.matrix(nz, nw) * 0.1,
        d12: rng.matrix(nz, nu),
        k_rho_null: None,
    }
}

/// F_k dense from the expanded coefficients.
fn basis_matrices(lmi: &Lmi, nvars: usize) -> Vec<DMatrix<f64>> {
    let n = lmi.size();
    let mut f = vec![DMatrix::zeros(n, n); nvars];
    for (k, r, c, v) in lmi.coefficients() {
        f[k][(r, c)] += v;
        if r != c {
            f[k][(c, r)] += v;
        }
    }
    f
}

#[test]
fn schur_matches_brute_force_on_theorem1() {
    let mut rng = Rng(7);
    let model = small_model(&mut rng);
    let opts = SolveOptions {
        max_gain_kr: Some(50.0),
        max_gain_l: Some(80.0),
        decay_rate: 0.3,
        ..Default::default()
    };
    let program = assemble(&model, 1e-3, &opts);
    let m = program.nvars;
    let schur = Schur::new(&program.lmis, m).expect("structured");
    let (xs, zs): (Vec<_>, Vec<_>) = program
        .lmis
        .iter()
        .map(|l| (rng.spd(l.size()), rng.spd(l.size())))
        .unzip();
    let got = schur.form(&xs, &zs);
    let mut want = DMatrix::<f64>::zeros(m, m);
    for ((lmi, x), z) in program.lmis.iter().zip(&xs).zip(&zs) {
        let f = basis_matrices(lmi, m);
        let xf: Vec<_> = f.iter().map(|fk| x * fk).collect();
        let zf: Vec<_> = f.iter().map(|fl| z * fl).collect();
        for k in 0..m {
            for l in 0..m {
                want[(k, l)] += (&xf[k] * &zf[l]).trace();
            }
        }
    }
    let scale = want.abs().max();
    let mut worst = 0.0f64;
    for j in 0..m {
        for i in j..m {
            worst = worst.max((got[i + j * m] - want[(i, j)]).abs());
        }
    }
    assert!(worst <= 1e-12 * scale, "worst {worst:e} of {scale:e}");
    // and it is positive definite: it factors
    let mut f = got.clone();
    assert!(schur.factor(&mut f));
}

fn ipm_opts() -> ipm::IpmOptions {
    ipm::IpmOptions {
        tol: 1e-9,
        max_iter: 100,
        stall: false,
        creep: false,
    }
}

#[test]
fn largest_eigenvalue_is_min_t_with_a_below_t_i() {
    use crate::synthesis::lmi::Layout;
    let mut rng = Rng(3);
    let a = rng.matrix(5, 5);
    let a = (&a + a.transpose()) * 2.0;
    let mut layout = Layout::default();
    let t = layout.scalar();
    let mut lmi = Lmi::new(&[5]);
    lmi.constant(0, 0, &a);
    lmi.scalar_identity(0, t, -1.0);
    let schur = Schur::new(&[lmi], 1).unwrap();
    let sol = ipm::solve(&schur, &[1.0], &ipm_opts());
    assert_eq!(sol.status, SolveStatus::Solved);
    let lmax = a.symmetric_eigenvalues().max();
    assert!(
        (sol.x[0] - lmax).abs() < 1e-7 * lmax.abs().max(1.0),
        "{} vs {lmax}",
        sol.x[0]
    );
}

#[test]
fn lyapunov_minimum_trace_is_the_equation_solution() {
    use crate::synthesis::lmi::{Form, Layout, Var};
    // min tr P s.t. AᵀP + PA + Q ⪯ 0, P ⪰ 0 (A Hurwitz): P of AᵀP + PA = −Q.
    let n = 4;
    let mut rng = Rng(11);
    let a = rng.matrix(n, n) - DMatrix::identity(n, n) * 3.0;
    let q = rng.spd(n);
    let mut layout = Layout::default();
    let p = layout.sym(n);
    let id = DMatrix::<f64>::identity(n, n);
    let mut lyap = Lmi::new(&[n]);
    lyap.term(0, 0, &a.transpose(), p, &id, Form::Symmetrized);
    lyap.constant(0, 0, &q);
    let mut pos = Lmi::new(&[n]);
    pos.term(0, 0, &(-&id), p, &id, Form::Plain);
    let schur = Schur::new(&[lyap, pos], layout.len()).unwrap();
    let mut c = vec![0.0; layout.len()];
    for i in 0..n {
        c[i * (i + 1) / 2 + i] = 1.0;
    }
    let sol = ipm::solve(&schur, &c, &ipm_opts());
    assert_eq!(sol.status, SolveStatus::Solved);
    // vec(AᵀP + PA) = (I ⊗ Aᵀ + Aᵀ ⊗ I) vec P
    let k = id.kronecker(&a.transpose()) + a.transpose().kronecker(&id);
    let vq = DMatrix::from_column_slice(n * n, 1, (-&q).as_slice());
    let vp = k.lu().solve(&vq).unwrap();
    let want: f64 = (0..n).map(|i| vp[(i + i * n, 0)]).sum();
    let got: f64 = Var::Sym { offset: 0, n }.value(&sol.x).trace();
    assert!((got - want).abs() < 1e-7 * want.abs(), "{got} vs {want}");
}

#[test]
fn theorem1_gamma_matches_clarabel_on_random_plants() {
    for seed in [1u64, 2, 3, 4] {
        let mut rng = Rng(seed);
        let model = small_model(&mut rng);
        for (eps, bounds) in [(1e-2, false), (1e-4, true)] {
            let opts = SolveOptions {
                max_gain_kr: bounds.then_some(200.0),
                max_gain_l: bounds.then_some(500.0),
                ..Default::default()
            };
            let clarabel = crate::synthesis::solve(&model, eps, &opts);
            let program = assemble(&model, eps, &opts);
            let schur = Schur::new(&program.lmis, program.nvars).unwrap();
            let mut c = vec![0.0; program.nvars];
            let crate::synthesis::lmi::Var::Scalar { offset } = program.gamma else {
                unreachable!()
            };
            c[offset] = 1.0;
            let sol = ipm::solve(&schur, &c, &ipm_opts());
            match clarabel.gamma {
                Some(g) => {
                    assert!(
                        sol.status.has_candidate(),
                        "seed {seed} ε {eps}: {:?} (Clarabel γ {g})",
                        sol.status
                    );
                    let rel = (sol.x[offset] - g).abs() / g;
                    eprintln!(
                        "seed {seed} ε {eps}: γ {} vs Clarabel {g}, {} iterations",
                        sol.x[offset], sol.iterations
                    );
                    assert!(
                        rel < 1e-4,
                        "seed {seed} ε {eps}: γ {} vs {g}",
                        sol.x[offset]
                    );
                    // and x is feasible: every F_j(x) ⪯ 0 up to the tolerance
                    for lmi in &program.lmis {
                        let top = lmi.evaluate(&sol.x).symmetric_eigenvalues().max();
                        assert!(top < 1e-8, "seed {seed} ε {eps}: λ_max {top:e}");
                    }
                }
                None => assert!(!sol.status.has_candidate() || sol.x[offset] > 0.0),
            }
        }
    }
}
