//! A structured primal-dual interior-point method for Theorem 1's LMIs (issue 28, item 4).
//!
//! Clarabel sees each LMI as a PSD cone and factors a KKT system with a dense block of
//! N(N+1)/2 per cone; here the Newton system is reduced to the m × m Schur complement
//! M_kl = tr(F_k X F_l S⁻¹) (the HKM direction), formed from the `term`s' factors
//! (`schur`) and solved by dense Cholesky (`dense`).
//!
//! - `structure`: an LMI as the solver reads it (stacked term factors, expansion);
//! - `schur`: M from the factors;
//! - `dense`: Cholesky of M.

#[allow(dead_code)] // the solver (next) uses all of it
mod dense;
mod schur;
#[allow(dead_code)]
mod structure;

use nalgebra::DMatrix;

use super::lmi::Lmi;
use structure::Structure;

/// The Schur complement of a program's LMIs, for the solver and its benchmark.
pub struct Schur {
    blocks: Vec<Structure>,
    nvars: usize,
    dense_var: Vec<bool>,
}

impl Schur {
    /// None when some LMI uses a form the structured formulas do not cover.
    pub fn new(lmis: &[Lmi], nvars: usize) -> Option<Schur> {
        let blocks = lmis
            .iter()
            .map(|l| Structure::new(l, nvars))
            .collect::<Option<Vec<_>>>()?;
        let mut dense_var = vec![false; nvars];
        for b in &blocks {
            for (k, _) in &b.dense {
                dense_var[*k] = true;
            }
        }
        Some(Schur {
            blocks,
            nvars,
            dense_var,
        })
    }

    /// Sizes of the LMIs.
    pub fn sizes(&self) -> Vec<usize> {
        self.blocks.iter().map(|b| b.n).collect()
    }

    /// M = Σ_j tr(F_k X_j F_l Z_j) (lower triangle meaningful), column-major m × m.
    pub fn form(&self, x: &[DMatrix<f64>], z: &[DMatrix<f64>]) -> Vec<f64> {
        let m = self.nvars;
        let mut b = vec![0.0; m * m];
        self.form_into(x, z, &mut b);
        b
    }

    fn form_into(&self, x: &[DMatrix<f64>], z: &[DMatrix<f64>], b: &mut [f64]) {
        let m = self.nvars;
        b.iter_mut().for_each(|v| *v = 0.0);
        for ((s, xj), zj) in self.blocks.iter().zip(x).zip(z) {
            schur::add_half(s, xj, zj, &self.dense_var, b, m);
        }
        schur::symmetrize(b, m);
    }

    /// Cholesky of M in place; false if M is not positive definite.
    pub fn factor(&self, m: &mut [f64]) -> bool {
        dense::factor(m, self.nvars)
    }
}

#[cfg(test)]
mod tests;
