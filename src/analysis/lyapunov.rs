//! Continuous and discrete Lyapunov equations.
//!
//! * [`lyap_continuous`]: AᵀX + XA + Q = 0.
//! * [`lyap_discrete`]:   AᵀXA − X + Q = 0.
//!
//! (For the controllability Gramian pass Aᵀ and BBᵀ.)
//!
//! Method: Bartels–Stewart on the real Schur form A = U T Uᵀ (nalgebra, bounded iterations):
//! TᵀY + YT = −UᵀQU is solved one diagonal block (1×1 or 2×2) of T at a time with a dense LU of
//! size n or 2n, then X = U Y Uᵀ. The discrete equation is mapped to a continuous one by the
//! Cayley transform A_c = (A + I)⁻¹(A − I), Q_c = 2(A + I)⁻ᵀQ(A + I)⁻¹ (same X). The relative
//! residual ‖res‖_F / (‖A‖_F²‖X‖_F (discrete) or 2‖A‖_F‖X‖_F (continuous) + ‖Q‖_F) is checked;
//! if the Schur form fails or this residual exceeds 1e-10, the equation is solved again by the
//! Kronecker (vectorized) n²×n² LU when n ≤ 40, and the solution with the smaller residual is
//! returned. A symmetric Q gives a symmetrized X.
//!
//! The solution is unique iff λᵢ + λⱼ ≠ 0 (continuous) / λᵢλⱼ ≠ 1 (discrete) for all pairs;
//! near such a pair the solution is ill-conditioned (small residual, possibly large error).

use nalgebra::DMatrix;

use super::error::{check_finite, check_square, dim_err, AnalysisError, Result};
use super::linalg::solve_r;

const KRON_MAX: usize = 40;
const RES_TOL: f64 = 1e-10;

fn check_aq(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<()> {
    check_square("A", a)?;
    check_square("Q", q)?;
    if q.nrows() != a.nrows() {
        return Err(dim_err(
            "Q vs A",
            format!("{0}x{0}", a.nrows()),
            format!("{}x{}", q.nrows(), q.ncols()),
        ));
    }
    check_finite("A", a)?;
    check_finite("Q", q)
}

fn is_symmetric(q: &DMatrix<f64>) -> bool {
    let s = q.norm().max(f64::MIN_POSITIVE);
    (q - q.transpose()).norm() <= 1e-14 * s
}

fn sym(x: DMatrix<f64>) -> DMatrix<f64> {
    (&x + x.transpose()) * 0.5
}

fn residual_cont(a: &DMatrix<f64>, q: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let r = a.transpose() * x + x * a + q;
    r.norm() / (2.0 * a.norm() * x.norm() + q.norm()).max(f64::MIN_POSITIVE)
}

fn residual_disc(a: &DMatrix<f64>, q: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let r = a.transpose() * x * a - x + q;
    r.norm() / (a.norm() * a.norm() * x.norm() + x.norm() + q.norm()).max(f64::MIN_POSITIVE)
}

/// Bartels–Stewart for AᵀX + XA + Q = 0; `None` if the Schur form fails or a block is singular.
fn bartels_stewart(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let schur = a.clone().try_schur(f64::EPSILON, 200 * n.max(1))?;
    let (u, t) = schur.unpack();
    let ct = u.transpose() * q * &u;
    let tt = t.transpose();
    let mut y = DMatrix::<f64>::zeros(n, n);
    let mut j = 0;
    while j < n {
        let bs = if j + 1 < n && t[(j + 1, j)] != 0.0 {
            2
        } else {
            1
        };
        if bs == 2 && j + 2 < n && t[(j + 2, j + 1)] != 0.0 {
            return None; // not quasi-triangular
        }
        // rhs = −C̃_J − Σ_{k<j} Y_k T_{k,J}
        let mut rhs = -ct.columns(j, bs).into_owned();
        if j > 0 {
            rhs -= y.columns(0, j) * t.view((0, j), (j, bs));
        }
        if bs == 1 {
            let mut m = tt.clone();
            for i in 0..n {
                m[(i, i)] += t[(j, j)];
            }
            let sol = solve_r(&m, &rhs, "").ok()?;
            y.column_mut(j).copy_from(&sol.column(0));
        } else {
            let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
            m.view_mut((0, 0), (n, n)).copy_from(&tt);
            m.view_mut((n, n), (n, n)).copy_from(&tt);
            for i in 0..n {
                m[(i, i)] += t[(j, j)];
                m[(n + i, n + i)] += t[(j + 1, j + 1)];
                m[(i, n + i)] += t[(j + 1, j)];
                m[(n + i, i)] += t[(j, j + 1)];
            }
            let mut r = DMatrix::<f64>::zeros(2 * n, 1);
            r.view_mut((0, 0), (n, 1)).copy_from(&rhs.column(0));
            r.view_mut((n, 0), (n, 1)).copy_from(&rhs.column(1));
            let sol = solve_r(&m, &r, "").ok()?;
            y.column_mut(j).copy_from(&sol.view((0, 0), (n, 1)));
            y.column_mut(j + 1).copy_from(&sol.view((n, 0), (n, 1)));
        }
        j += bs;
    }
    Some(&u * y * u.transpose())
}

/// Kronecker solve of (I⊗Aᵀ + Aᵀ⊗I) vec X = −vec Q (continuous) or (Aᵀ⊗Aᵀ − I) vec X = −vec Q.
fn kronecker(a: &DMatrix<f64>, q: &DMatrix<f64>, discrete: bool) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    let nn = n * n;
    let mut k = DMatrix::<f64>::zeros(nn, nn);
    // vec is column-major: X[(i, j)] ↦ i + n·j
    for j in 0..n {
        for i in 0..n {
            let row = i + n * j;
            if discrete {
                // (AᵀXA)(i,j) = Σ_{k,l} A(k,i) X(k,l) A(l,j)
                for l in 0..n {
                    for kk in 0..n {
                        k[(row, kk + n * l)] += a[(kk, i)] * a[(l, j)];
                    }
                }
                k[(row, row)] -= 1.0;
            } else {
                // (AᵀX)(i,j) = Σ_k A(k,i) X(k,j);  (XA)(i,j) = Σ_l X(i,l) A(l,j)
                for kk in 0..n {
                    k[(row, kk + n * j)] += a[(kk, i)];
                    k[(row, i + n * kk)] += a[(kk, j)];
                }
            }
        }
    }
    let rhs = DMatrix::from_iterator(nn, 1, q.iter().map(|v| -v));
    let sol = solve_r(
        &k,
        &rhs,
        "Lyapunov equation (Kronecker form): eigenvalue pair makes it singular",
    )?;
    Ok(DMatrix::from_column_slice(n, n, sol.as_slice()))
}

/// Solves the continuous Lyapunov equation AᵀX + XA + Q = 0 (method and tolerances on the module).
///
/// # Errors
/// Shape/finiteness errors; [`AnalysisError::Singular`] if no method produced a solution
/// (e.g. λᵢ + λⱼ = 0) or n > 40 and the Schur route failed.
pub fn lyap_continuous(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    solve(
        a,
        q,
        false,
        |_| bartels_stewart(a, q),
        |x| residual_cont(a, q, x),
    )
}

/// The checks, the n = 0 case and the choice of solution both equations share: the Schur
/// route's solution `first(n)` (symmetrized for a symmetric Q) unless its residual `res` is
/// above the tolerance and the Kronecker form (n ≤ [`KRON_MAX`]) does better.
fn solve(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
    discrete: bool,
    first: impl FnOnce(usize) -> Option<DMatrix<f64>>,
    res: impl Fn(&DMatrix<f64>) -> f64,
) -> Result<DMatrix<f64>> {
    check_aq(a, q)?;
    let n = a.nrows();
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let symq = is_symmetric(q);
    let fin = |x: DMatrix<f64>| if symq { sym(x) } else { x };
    let first = first(n)
        .filter(|x| x.iter().all(|v| v.is_finite()))
        .map(fin);
    let r1 = first.as_ref().map(&res).unwrap_or(f64::INFINITY);
    if r1 <= RES_TOL {
        if let Some(x) = first {
            return Ok(x);
        }
    }
    if n <= KRON_MAX {
        if let Ok(x2) = kronecker(a, q, discrete).map(&fin) {
            let r2 = res(&x2);
            if r2 < r1 || first.is_none() {
                return Ok(x2);
            }
        }
    }
    first.ok_or_else(|| AnalysisError::Singular {
        context: "Lyapunov equation (Schur form failed or eigenvalue pair makes it singular)"
            .into(),
    })
}

/// Solves the discrete Lyapunov (Stein) equation AᵀXA − X + Q = 0 (method and tolerances on the
/// module).
///
/// # Errors
/// As [`lyap_continuous`] (singular when λᵢλⱼ = 1 for some pair).
pub fn lyap_discrete(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let cayley = |n| {
        let eye = DMatrix::<f64>::identity(n, n);
        let inv = solve_r(&(a + &eye), &eye, "").ok()?;
        let ac = &inv * (a - &eye);
        let qc = inv.transpose() * q * &inv * 2.0;
        bartels_stewart(&ac, &qc)
    };
    solve(a, q, true, cayley, |x| residual_disc(a, q, x))
}
