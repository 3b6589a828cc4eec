//! A structured primal-dual interior-point method for Theorem 1's LMIs (issue 28, item 4).
//!
//! Clarabel sees each LMI as a PSD cone and factors a KKT system with a dense block of
//! N(N+1)/2 per cone; here the Newton system is reduced to the m × m Schur complement
//! M_kl = tr(F_k X F_l S⁻¹) (the HKM direction), formed from the `term`s' factors
//! (`schur`) and solved by dense Cholesky (`dense`).
//!
//! - `structure`: an LMI as the solver reads it (stacked term factors, expansion);
//! - `schur`: M from the factors;
//! - `dense`: Cholesky of M;
//! - `ipm`: the interior-point iteration.

mod dense;
pub mod ipm;
mod schur;
mod structure;

use nalgebra::DMatrix;

use super::lmi::{Lmi, Var};
use super::theorem1::{Program, SolveOptions, CREEP_FROM_LMI_SIZE, STALL_FROM_LMI_SIZE};
use structure::Structure;

/// Theorem 1's program (min γ) on the structured solver, with the tolerance, iteration
/// limit and stall rule the Clarabel path uses. None when an LMI is not in a form it
/// covers (the caller then solves with Clarabel).
pub fn solve_program(program: &Program, opts: &SolveOptions) -> Option<ipm::IpmSolution> {
    let schur = Schur::new(&program.lmis, program.nvars)?;
    let mut c = vec![0.0; program.nvars];
    let Var::Scalar { offset } = program.gamma else {
        return None;
    };
    c[offset] = 1.0;
    let size = program.lmis.first().map_or(0, |l| l.size());
    let ipm_opts = ipm::IpmOptions {
        tol: opts.tol,
        max_iter: opts.max_iter,
        stall: size >= STALL_FROM_LMI_SIZE,
        creep: size >= CREEP_FROM_LMI_SIZE,
    };
    Some(ipm::solve(&schur, &c, &ipm_opts))
}

/// A variable whose squared pivot in the Gram matrix of the F_k is below this fraction of
/// its own tr(F_k²) counts as dependent on the variables before it.
const DEPENDENCE: f64 = 1e-10;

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

    /// Variables the LMIs do not pin down, each a combination of earlier ones'
    /// directions (Σ v_k F_k = 0 for some v): the solver holds them at 0, which changes no
    /// F(x) it can reach. Theorem 1 has them when V has more columns than the LMI sees
    /// (V′ multiplies [C E, D₂] only through sym(V′C E) and V′D₂).
    pub fn dependent_variables(&self) -> Vec<usize> {
        let m = self.nvars;
        let id: Vec<_> = self
            .blocks
            .iter()
            .map(|b| DMatrix::identity(b.n, b.n))
            .collect();
        // The Gram matrix tr(F_k F_l): its Cholesky (fast) settles the usual case.
        let gram = self.form(&id, &id);
        let mut l = gram.clone();
        let clean = dense::factor_exact(&mut l, m)
            && (0..m).all(|k| l[k * m + k].powi(2) > DEPENDENCE * gram[k * m + k]);
        if clean {
            return Vec::new();
        }
        // Otherwise Cholesky in variable order, skipping a variable whose pivot vanishes.
        let g = |i: usize, j: usize| {
            if i >= j {
                gram[i + j * m]
            } else {
                gram[j + i * m]
            }
        };
        let mut kept: Vec<usize> = Vec::new();
        let mut rows: Vec<Vec<f64>> = Vec::new(); // L's rows over the kept variables
        let mut dropped = Vec::new();
        for k in 0..m {
            let mut row = Vec::with_capacity(kept.len());
            for (j, &kj) in kept.iter().enumerate() {
                let s: f64 = (0..j).map(|i| row[i] * rows[j][i]).sum();
                row.push((g(k, kj) - s) / rows[j][j]);
            }
            let pivot = g(k, k) - row.iter().map(|v| v * v).sum::<f64>();
            if pivot > DEPENDENCE * g(k, k) && g(k, k) > 0.0 {
                row.push(pivot.sqrt());
                kept.push(k);
                rows.push(row);
            } else {
                dropped.push(k);
            }
        }
        dropped
    }

    /// Cholesky of M in place; false if M is not positive definite.
    pub fn factor(&self, m: &mut [f64]) -> bool {
        dense::factor(m, self.nvars)
    }
}

#[cfg(test)]
mod tests;
