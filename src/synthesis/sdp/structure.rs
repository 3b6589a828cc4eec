//! One LMI's data as the structured solver reads it: each `term` as two column groups of a
//! stacked matrix W (its L placed in block bi, its Rᵀ placed in block bj), the scalar
//! variables' coefficients as sparse lists, and the expansion for products with F.

use nalgebra::DMatrix;

use crate::synthesis::lmi::{Form, Lmi, Var};

/// A term's columns in W and the grid of unit directions its variable's elements take.
#[derive(Debug, Clone)]
pub(crate) struct TermCols {
    /// scale · (½ for a diagonal block's plain term, whose matrix is already symmetric and
    /// so counted once in F = w (G + Gᵀ)).
    pub weight: f64,
    /// W[:, l0 .. l0 + p] = L placed in block bi (p = rows of the variable as L sees it).
    pub l0: usize,
    pub p: usize,
    /// W[:, r0 .. r0 + q] = Rᵀ placed in block bj.
    pub r0: usize,
    pub q: usize,
    /// (x index, grid index a + b·p of a direction E_ab, a second direction for a
    /// symmetric off-diagonal element).
    pub elems: Vec<(usize, usize, Option<usize>)>,
}

/// A sparse symmetric matrix's upper entries (row, col, value).
pub(crate) type Entries = Vec<(usize, usize, f64)>;

/// One LMI for the structured solver.
#[derive(Debug, Clone)]
pub(crate) struct Structure {
    pub n: usize,
    pub w: DMatrix<f64>,
    pub terms: Vec<TermCols>,
    /// The scalar variables (γ, the gain bounds' α, β), handled densely: (x index, F_k's
    /// upper entries (row, col, value)).
    pub dense: Vec<(usize, Entries)>,
    /// Every coefficient (x index, row, col, value), row ≤ col: F(x) and Fᵀ-products.
    pub coef: Vec<(usize, usize, usize, f64)>,
    /// F₀ as a full symmetric matrix.
    pub constant: DMatrix<f64>,
}

impl Structure {
    /// None for a term form the Schur formulas do not cover (a symmetrized off-diagonal
    /// block) or a variable index outside `nvars`.
    pub fn new(lmi: &Lmi, nvars: usize) -> Option<Structure> {
        let n = lmi.size();
        let offsets = lmi.offsets();
        let mut cols: Vec<(usize, usize, DMatrix<f64>)> = Vec::new(); // (row offset, width, data)
        let mut terms = Vec::new();
        let mut k_total = 0;
        for t in lmi.factored() {
            if matches!(t.var, Var::Scalar { .. }) {
                continue; // scalars go the dense way, from the expansion
            }
            if t.bi != t.bj && t.form == Form::Symmetrized {
                return None;
            }
            let (rows, cols_v) = t.var.shape();
            // The direction E_ab of Xᵀ is E_ba of X: p, q are the sizes L and R see.
            let transposed = t.form == Form::Transposed;
            let (p, q) = if transposed {
                (cols_v, rows)
            } else {
                (rows, cols_v)
            };
            if t.l.ncols() != p || t.r.nrows() != q {
                return None;
            }
            let dir = |a: usize, b: usize| {
                if transposed {
                    b + a * p
                } else {
                    a + b * p
                }
            };
            let elems = match t.var {
                Var::Sym { offset, n } => {
                    let mut out = Vec::with_capacity(n * (n + 1) / 2);
                    let mut k = offset;
                    for b in 0..n {
                        for a in 0..=b {
                            out.push((k, dir(a, b), (a != b).then(|| dir(b, a))));
                            k += 1;
                        }
                    }
                    out
                }
                Var::Full { offset, rows, cols } => {
                    let mut out = Vec::with_capacity(rows * cols);
                    for b in 0..cols {
                        for a in 0..rows {
                            out.push((offset + a + b * rows, dir(a, b), None));
                        }
                    }
                    out
                }
                Var::Scalar { .. } => unreachable!(),
            };
            if elems.iter().any(|e| e.0 >= nvars) {
                return None;
            }
            let half = if t.bi == t.bj && t.form != Form::Symmetrized {
                0.5
            } else {
                1.0
            };
            let l0 = k_total;
            cols.push((offsets[t.bi], p, t.l.clone()));
            let r0 = k_total + p;
            cols.push((offsets[t.bj], q, t.r.transpose()));
            k_total += p + q;
            terms.push(TermCols {
                weight: t.scale * half,
                l0,
                p,
                r0,
                q,
                elems,
            });
        }
        let mut w = DMatrix::zeros(n, k_total);
        let mut c0 = 0;
        for (row0, width, data) in cols {
            w.view_mut((row0, c0), (data.nrows(), width))
                .copy_from(&data);
            c0 += width;
        }
        let coef: Vec<_> = lmi.coefficients().collect();
        if coef
            .iter()
            .any(|&(k, r, c, _)| k >= nvars || r > c || c >= n)
        {
            return None;
        }
        let mut dense: Vec<(usize, Entries)> = Vec::new();
        let mut factored = vec![false; nvars];
        for t in &terms {
            for e in &t.elems {
                factored[e.0] = true;
            }
        }
        for &(k, r, c, v) in &coef {
            if factored[k] {
                continue;
            }
            match dense.iter_mut().find(|d| d.0 == k) {
                Some(d) => d.1.push((r, c, v)),
                None => dense.push((k, vec![(r, c, v)])),
            }
        }
        let mut constant = lmi.constant_matrix().clone();
        for c in 0..n {
            for r in 0..c {
                constant[(c, r)] = constant[(r, c)];
            }
        }
        Some(Structure {
            n,
            w,
            terms,
            dense,
            coef,
            constant,
        })
    }

    /// F(x) = F₀ + Σ x_k F_k, full symmetric.
    pub fn evaluate(&self, x: &[f64]) -> DMatrix<f64> {
        let mut f = self.constant.clone();
        self.add_linear(x, &mut f);
        f
    }

    /// f += Σ x_k F_k (the linear part only).
    pub fn add_linear(&self, x: &[f64], f: &mut DMatrix<f64>) {
        for &(k, r, c, v) in &self.coef {
            let d = v * x[k];
            f[(r, c)] += d;
            if r != c {
                f[(c, r)] += d;
            }
        }
    }

    /// out_k += ⟨F_k, Y⟩ = tr(F_k Y) for every variable k (Y need not be symmetric).
    pub fn add_adjoint(&self, y: &DMatrix<f64>, out: &mut [f64]) {
        for &(k, r, c, v) in &self.coef {
            out[k] += if r == c {
                v * y[(r, c)]
            } else {
                v * (y[(r, c)] + y[(c, r)])
            };
        }
    }
}
