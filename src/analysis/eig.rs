//! Eigenvalues of a real nonsymmetric matrix and the stability tests built on them.
//!
//! Method: Parlett–Reinsch balancing (diagonal similarity by powers of two, exact in floating
//! point), Householder reduction to upper Hessenberg form (nalgebra), then the implicit
//! double-shift (Francis) QR iteration with ad-hoc exceptional shifts after 10 and 20 stagnant
//! iterations. A sub-diagonal entry is declared zero when |h(k,k−1)| ≤ ε·(|h(k−1,k−1)| + |h(k,k)|)
//! with ε = `f64::EPSILON`. If the iteration does not converge within 30 iterations per
//! eigenvalue, nalgebra's real Schur decomposition is tried as a fallback before giving up.
//!
//! Accuracy: backward stable, so a simple eigenvalue is accurate to about ε‖A‖·κ(λ); an
//! eigenvalue of a Jordan block of size k is only accurate to about (ε‖A‖)^{1/k}.

use nalgebra::{Complex, DMatrix};

use super::error::{check_finite, check_square, AnalysisError, Result};

/// Default margin for [`is_hurwitz`] / [`is_schur_stable`] when callers have no better value.
pub const DEFAULT_STABILITY_MARGIN: f64 = 1e-9;

/// All eigenvalues of the real square matrix `a`, in no particular order; complex eigenvalues
/// come in exact conjugate pairs (λ, λ̄), the one with positive imaginary part first.
///
/// # Errors
/// [`AnalysisError::NotSquare`], [`AnalysisError::NonFinite`], or
/// [`AnalysisError::NoConvergence`] if neither the QR iteration nor the fallback converges.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    check_square("matrix", a)?;
    check_finite("matrix", a)?;
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    if n == 1 {
        return Ok(vec![Complex::new(a[(0, 0)], 0.0)]);
    }
    let mut m = a.clone();
    balance(&mut m);
    let h = nalgebra::linalg::Hessenberg::new(m.clone()).unpack_h();
    if let Some(ev) = hqr(h.clone(), 30) {
        if ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            return Ok(ev);
        }
    }
    // Fallback: nalgebra's Schur with a bounded number of iterations.
    let max_it = 100 * n;
    // The fallback's output is checked like the QR iteration's: every caller folds the
    // eigenvalues with f64::max, which would silently drop a NaN.
    let ev: Option<Vec<Complex<f64>>> = m
        .try_schur(f64::EPSILON, max_it)
        .map(|s| s.complex_eigenvalues().iter().copied().collect());
    let finite = |ev: &Vec<Complex<f64>>| ev.iter().all(|z| z.re.is_finite() && z.im.is_finite());
    match ev {
        Some(ev) if finite(&ev) => Ok(ev),
        // Last: the QR iteration again with LAPACK's budget (an exceptional shift every
        // 10 stagnant iterations, up to 30·max(10, n) for an eigenvalue); clusters of equal
        // eigenvalues (a sampled loop's static states at e^(−αT)) can need it. Tried
        // after the others so that what they computed before stays bit for bit.
        _ => match hqr(h, 30 * n.max(10)) {
            Some(ev) if finite(&ev) => Ok(ev),
            _ => Err(AnalysisError::NoConvergence {
                algorithm: "nonsymmetric eigenvalue QR iteration".into(),
                iterations: max_it,
                detail: String::new(),
            }),
        },
    }
}

/// Spectral abscissa α(A) = max Re λ(A); −∞ for an empty matrix.
///
/// # Errors
/// As [`eigenvalues`].
pub fn spectral_abscissa(a: &DMatrix<f64>) -> Result<f64> {
    Ok(eigenvalues(a)?
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max))
}

/// Spectral radius ρ(A) = max |λ(A)|; 0 for an empty matrix.
///
/// # Errors
/// As [`eigenvalues`].
pub fn spectral_radius(a: &DMatrix<f64>) -> Result<f64> {
    Ok(eigenvalues(a)?.iter().map(|z| z.norm()).fold(0.0, f64::max))
}

/// Continuous-time stability: `true` iff α(A) < −`margin`.
///
/// `margin` is absolute (in 1/s) and must be ≥ 0; use e.g. [`DEFAULT_STABILITY_MARGIN`]. Because
/// computed eigenvalues carry an error of order ε‖A‖ (more for defective ones), a matrix with an
/// eigenvalue within that distance of the threshold can be classified either way.
///
/// # Errors
/// As [`eigenvalues`], plus [`AnalysisError::InvalidParameter`] for a negative/non-finite margin.
pub fn is_hurwitz(a: &DMatrix<f64>, margin: f64) -> Result<bool> {
    check_margin(margin)?;
    Ok(spectral_abscissa(a)? < -margin)
}

/// Discrete-time stability: `true` iff ρ(A) < 1 − `margin`.
///
/// `margin` is absolute and must be in [0, 1). Same caveat on eigenvalue accuracy as
/// [`is_hurwitz`].
///
/// # Errors
/// As [`eigenvalues`], plus [`AnalysisError::InvalidParameter`] for a bad margin.
pub fn is_schur_stable(a: &DMatrix<f64>, margin: f64) -> Result<bool> {
    check_margin(margin)?;
    if margin >= 1.0 {
        return Err(AnalysisError::InvalidParameter {
            name: "margin".into(),
            reason: format!("must be < 1 for the unit circle, got {margin}"),
        });
    }
    Ok(spectral_radius(a)? < 1.0 - margin)
}

fn check_margin(margin: f64) -> Result<()> {
    if !(margin.is_finite() && margin >= 0.0) {
        return Err(AnalysisError::InvalidParameter {
            name: "margin".into(),
            reason: format!("must be finite and ≥ 0, got {margin}"),
        });
    }
    Ok(())
}

/// Parlett–Reinsch balancing in place with powers of two (no rounding error is introduced).
/// Rows/columns whose off-diagonal part is zero are left alone.
pub(crate) fn balance(m: &mut DMatrix<f64>) {
    let n = m.nrows();
    for _sweep in 0..200 {
        let mut changed = false;
        for i in 0..n {
            let mut col = 0.0;
            let mut row = 0.0;
            for j in 0..n {
                if j != i {
                    col += m[(j, i)].abs();
                    row += m[(i, j)].abs();
                }
            }
            if col == 0.0 || row == 0.0 {
                continue;
            }
            let total = col + row;
            let mut f = 1.0;
            let mut c = col;
            while c < row / 2.0 {
                f *= 2.0;
                c *= 4.0;
            }
            while c > row * 2.0 {
                f /= 2.0;
                c /= 4.0;
            }
            // here c = col·f², so (c + row)/f = col·f + row/f is the new off-diagonal sum
            if (c + row) / f < 0.95 * total {
                // column i scaled by f, row i by 1/f
                changed = true;
                for j in 0..n {
                    m[(i, j)] /= f;
                    m[(j, i)] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
}

/// Francis double-shift QR on an upper Hessenberg matrix; eigenvalues only, with an
/// exceptional shift after every 10 stagnant iterations. Returns `None` if an eigenvalue
/// needs more than `max_its` iterations.
fn hqr(mut h: DMatrix<f64>, max_its: usize) -> Option<Vec<Complex<f64>>> {
    let n = h.nrows();
    let eps = f64::EPSILON;
    let mut out: Vec<Complex<f64>> = Vec::with_capacity(n);
    let anorm = h.iter().fold(0.0_f64, |s, x| s + x.abs());
    if anorm == 0.0 {
        return Some(vec![Complex::new(0.0, 0.0); n]);
    }
    let mut shift_total = 0.0;
    let mut hi = n as isize - 1;
    let mut its = 0usize;
    while hi >= 0 {
        let u = hi as usize;
        // find l: the lowest index of the active unreduced block
        let mut l = u;
        while l > 0 {
            let mut s = h[(l - 1, l - 1)].abs() + h[(l, l)].abs();
            if s == 0.0 {
                s = anorm;
            }
            if h[(l, l - 1)].abs() <= eps * s {
                h[(l, l - 1)] = 0.0;
                break;
            }
            l -= 1;
        }
        let x = h[(u, u)];
        if l == u {
            out.push(Complex::new(x + shift_total, 0.0));
            hi -= 1;
            its = 0;
            continue;
        }
        let y = h[(u - 1, u - 1)];
        let w = h[(u, u - 1)] * h[(u - 1, u)];
        if l == u - 1 {
            let p = 0.5 * (y - x);
            let q = p * p + w;
            let z = q.abs().sqrt();
            let xs = x + shift_total;
            if q >= 0.0 {
                let z = p + if p >= 0.0 { z } else { -z };
                let e1 = xs + z;
                let e2 = if z != 0.0 { xs - w / z } else { e1 };
                out.push(Complex::new(e1, 0.0));
                out.push(Complex::new(e2, 0.0));
            } else {
                out.push(Complex::new(xs + p, z));
                out.push(Complex::new(xs + p, -z));
            }
            hi -= 2;
            its = 0;
            continue;
        }
        if its >= max_its {
            return None;
        }
        let (mut x, mut y, mut w) = (x, y, w);
        if its > 0 && its % 10 == 0 {
            shift_total += x;
            for i in 0..=u {
                h[(i, i)] -= x;
            }
            let s = h[(u, u - 1)].abs() + h[(u - 1, u - 2)].abs();
            x = 0.75 * s;
            y = x;
            w = -0.4375 * s * s;
        }
        its += 1;
        // look for two consecutive small sub-diagonal elements
        let mut m = u - 2;
        let (mut p, mut q, mut r);
        loop {
            let z = h[(m, m)];
            let rr = x - z;
            let ss = y - z;
            p = (rr * ss - w) / h[(m + 1, m)] + h[(m, m + 1)];
            q = h[(m + 1, m + 1)] - z - rr - ss;
            r = h[(m + 2, m + 1)];
            let s = p.abs() + q.abs() + r.abs();
            p /= s;
            q /= s;
            r /= s;
            if m == l {
                break;
            }
            let uu = h[(m, m - 1)].abs() * (q.abs() + r.abs());
            let vv = p.abs() * (h[(m - 1, m - 1)].abs() + z.abs() + h[(m + 1, m + 1)].abs());
            if uu <= eps * vv {
                break;
            }
            m -= 1;
        }
        for i in (m + 2)..=u {
            h[(i, i - 2)] = 0.0;
            if i != m + 2 {
                h[(i, i - 3)] = 0.0;
            }
        }
        // double-shift QR sweep on rows/columns m..=u of the block l..=u
        let mut k = m;
        while k < u {
            let mut xk = 0.0;
            if k != m {
                p = h[(k, k - 1)];
                q = h[(k + 1, k - 1)];
                r = if k != u - 1 { h[(k + 2, k - 1)] } else { 0.0 };
                xk = p.abs() + q.abs() + r.abs();
                if xk != 0.0 {
                    p /= xk;
                    q /= xk;
                    r /= xk;
                }
            }
            let norm = (p * p + q * q + r * r).sqrt();
            let s = if p >= 0.0 { norm } else { -norm };
            if s != 0.0 {
                if k == m {
                    if l != m {
                        h[(k, k - 1)] = -h[(k, k - 1)];
                    }
                } else {
                    h[(k, k - 1)] = -s * xk;
                }
                p += s;
                let vx = p / s;
                let vy = q / s;
                let vz = r / s;
                q /= p;
                r /= p;
                for j in k..=u {
                    let mut pp = h[(k, j)] + q * h[(k + 1, j)];
                    if k != u - 1 {
                        pp += r * h[(k + 2, j)];
                        h[(k + 2, j)] -= pp * vz;
                    }
                    h[(k + 1, j)] -= pp * vy;
                    h[(k, j)] -= pp * vx;
                }
                let imax = if u < k + 3 { u } else { k + 3 };
                for i in l..=imax {
                    let mut pp = vx * h[(i, k)] + vy * h[(i, k + 1)];
                    if k != u - 1 {
                        pp += vz * h[(i, k + 2)];
                        h[(i, k + 2)] -= pp * r;
                    }
                    h[(i, k + 1)] -= pp * q;
                    h[(i, k)] -= pp;
                }
            }
            k += 1;
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The primary path (own QR iteration) must converge on its own, without the fallback.
    #[test]
    fn hqr_converges_without_fallback() {
        let mut state = 11u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for n in 2..40 {
            let a = DMatrix::from_fn(n, n, |_, _| next());
            let h = nalgebra::linalg::Hessenberg::new(a.clone()).unpack_h();
            let ev = hqr(h, 30).expect("hqr converged");
            assert_eq!(ev.len(), n);
            let tr: f64 = ev.iter().map(|z| z.re).sum();
            assert!((tr - a.trace()).abs() < 1e-10 * n as f64);
        }
        // permutation matrix: needs the exceptional shift
        let mut p = DMatrix::<f64>::zeros(6, 6);
        for i in 0..6 {
            p[((i + 1) % 6, i)] = 1.0;
        }
        let h = nalgebra::linalg::Hessenberg::new(p).unpack_h();
        let ev = hqr(h, 30).expect("hqr converged on a permutation");
        for z in ev {
            assert!((z.norm() - 1.0).abs() < 1e-12);
        }
    }
}
