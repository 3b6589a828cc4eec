use nalgebra::DMatrix;

use super::*;
use crate::linearize::LinearModel;
use crate::synthesis::theorem1::assemble;
use crate::synthesis::SolveOptions;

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
