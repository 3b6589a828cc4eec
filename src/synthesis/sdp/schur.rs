//! The HKM Schur complement M_kl = Σ_j tr(F_k X F_l Z) (Z = S⁻¹) from the factored terms.
//!
//! A term's F_k is w (G + Gᵀ) with G = l_a r_bᵀ (l_a a column of L in block bi, r_b a row
//! of R in block bj): between two terms, tr(F_k X F_l Z) is a sum of four products of
//! entries of Wᵀ X W and Wᵀ Z W (W stacks every term's L and Rᵀ), so M costs a few
//! multiply-adds per entry once those two small Gram matrices are formed. The scalar
//! variables (few, but in whole diagonal blocks) take the dense way: X F_k Z, then ⟨F_l, ·⟩.

use nalgebra::DMatrix;

use super::structure::Structure;

/// Adds this LMI's part of M into `b` (m × m, column-major) in the form M = B + Bᵀ (so
/// only half of the term pairs are visited; see [`symmetrize`]).
pub(crate) fn add_half(
    s: &Structure,
    x: &DMatrix<f64>,
    z: &DMatrix<f64>,
    dense_var: &[bool],
    b: &mut [f64],
    m: usize,
) {
    let gx = s.w.tr_mul(&(x * &s.w));
    let gz = s.w.tr_mul(&(z * &s.w));
    let kk = gx.nrows();
    let (gx, gz) = (gx.as_slice(), gz.as_slice());
    // Rows r0 .. r0 + len of column j of a Gram matrix.
    let col = |j: usize, r0: usize, len: usize| j * kk + r0..j * kk + r0 + len;
    let mut y = Vec::new();
    for (ti, t) in s.terms.iter().enumerate() {
        for u in &s.terms[ti..] {
            let same = std::ptr::eq(t, u);
            let wgt = t.weight * u.weight * if same { 0.5 } else { 1.0 };
            let (p, q) = (u.p, u.q);
            y.resize(p * q, 0.0);
            for &(k, g1, g2) in &t.elems {
                y.iter_mut().for_each(|v| *v = 0.0);
                for g in std::iter::once(g1).chain(g2) {
                    let (a, bb) = (g % t.p, g / t.p);
                    let (la, rb) = (t.l0 + a, t.r0 + bb);
                    let x1 = &gx[col(rb, u.l0, p)];
                    let z2 = &gz[col(la, u.l0, p)];
                    let x3 = &gx[col(la, u.l0, p)];
                    let z4 = &gz[col(rb, u.l0, p)];
                    let z1 = &gz[col(la, u.r0, q)];
                    let x2 = &gx[col(rb, u.r0, q)];
                    let z3 = &gz[col(rb, u.r0, q)];
                    let x4 = &gx[col(la, u.r0, q)];
                    for d in 0..q {
                        let (c1, c2, c3, c4) = (z1[d], x2[d], z3[d], x4[d]);
                        let yd = &mut y[d * p..(d + 1) * p];
                        for c in 0..p {
                            yd[c] += x1[c] * c1 + z2[c] * c2 + x3[c] * c3 + z4[c] * c4;
                        }
                    }
                }
                let bk = &mut b[k * m..(k + 1) * m];
                for &(l, h1, h2) in &u.elems {
                    let v = y[h1] + h2.map_or(0.0, |h| y[h]);
                    bk[l] += wgt * v;
                }
            }
        }
    }
    // Scalar variables: column k of M is ⟨F_l, X F_k Z⟩ over every l.
    let n = s.n;
    let mut col_k = vec![0.0; m];
    for (k, entries) in &s.dense {
        let mut fk = DMatrix::zeros(n, n);
        for &(r, c, v) in entries {
            fk[(r, c)] += v;
            if r != c {
                fk[(c, r)] += v;
            }
        }
        let yk = x * fk * z;
        col_k.iter_mut().for_each(|v| *v = 0.0);
        s.add_adjoint(&yk, &mut col_k);
        let bk = &mut b[k * m..(k + 1) * m];
        for (l, &v) in col_k.iter().enumerate() {
            bk[l] += if dense_var[l] { 0.5 * v } else { v };
        }
    }
}

/// Lower triangle of B + Bᵀ, in place (what the Cholesky factorization reads).
pub(crate) fn symmetrize(b: &mut [f64], m: usize) {
    for j in 0..m {
        b[j * m + j] *= 2.0;
        for i in j + 1..m {
            b[j * m + i] += b[i * m + j];
        }
    }
}
