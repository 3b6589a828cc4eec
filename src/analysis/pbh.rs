//! Popov–Belevitch–Hautus tests: stabilizability of (A, B) and detectability of (A, C), with the
//! offending eigenvalues and real bases of the offending directions.
//!
//! * Detectability: for each tested eigenvalue λ, M(λ) = [A − λI; C]. A rank drop means there
//!   is v ≠ 0 with A v = λ v, C v = 0: a mode the outputs cannot see. The returned `directions`
//!   span these **state directions** v (right eigenvectors).
//! * Stabilizability: the dual test on (Aᵀ, Bᵀ): uᵀA = λuᵀ, uᵀB = 0. The returned `directions`
//!   span these **state functionals** u (left eigenvectors): the combination uᵀx evolves as
//!   e^{λt} whatever the input.
//!
//! Rank decision (relative): the singular values σ₁ ≥ … ≥ σ_n of M(λ) (complex SVD) count as
//! zero when σ_i ≤ `rank_tol`·σ₁; default `rank_tol` = 1e-8.
//!
//! Eigenvalues are clustered first (|λᵢ − λⱼ| ≤ `cluster_tol`·max(1, ‖A‖₁), default 1e-6)
//! because a defective eigenvalue (Jordan block of size k) is computed only to about ε^{1/k};
//! each cluster is tested at its mean (accurate even for defective eigenvalues) and at each
//! member, and the smallest σ_min is kept. A cluster of complex eigenvalues is tested once (the
//! member with Im λ > 0), the conjugate giving conjugate directions.
//!
//! Real bases: for a complex λ the real and imaginary parts of the complex null vectors are
//! orthonormalized (modified Gram–Schmidt, a vector is dropped when its remaining norm is below
//! 1e-8), so a complex pair yields 2 real directions per deficiency, spanning the real invariant
//! subspace of the pair.

use nalgebra::{Complex, DMatrix};

use super::eig::eigenvalues;
use super::error::{
    check_b_rows, check_c_columns, check_finite, check_square, AnalysisError, Result,
};
use super::linalg::{norm1, to_complex};

/// Which eigenvalues must pass the PBH rank test.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum PbhRegion {
    /// Every eigenvalue: full controllability / observability.
    All,
    /// Continuous time: eigenvalues with Re λ ≥ −margin·max(1, ‖A‖₁).
    ContinuousUnstable {
        /// Relative margin (≥ 0).
        margin: f64,
    },
    /// Discrete time: eigenvalues with |λ| ≥ 1 − margin.
    DiscreteUnstable {
        /// Absolute margin in [0, 1).
        margin: f64,
    },
}

/// Options of [`stabilizability`] / [`detectability`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PbhOptions {
    /// Eigenvalues to test. Default: `ContinuousUnstable { margin: 1e-9 }`.
    pub region: PbhRegion,
    /// Relative rank tolerance (σ_i ≤ rank_tol·σ₁ counts as zero). Default 1e-8.
    pub rank_tol: f64,
    /// Relative eigenvalue clustering radius. Default 1e-6.
    pub cluster_tol: f64,
}

impl Default for PbhOptions {
    fn default() -> Self {
        Self {
            region: PbhRegion::ContinuousUnstable { margin: 1e-9 },
            rank_tol: 1e-8,
            cluster_tol: 1e-6,
        }
    }
}

/// One eigenvalue failing the rank test.
#[derive(Debug, Clone, PartialEq)]
pub struct PbhDefect {
    /// The eigenvalue (cluster representative, Im ≥ 0).
    pub eigenvalue: Complex<f64>,
    /// n − rank M(λ) (complex dimension of the null space).
    pub deficiency: usize,
    /// σ_min(M(λ)) / σ₁(M(λ)).
    pub relative_sigma_min: f64,
    /// Real orthonormal basis (n × k) of the offending directions (see the module for their
    /// meaning in each test).
    pub directions: DMatrix<f64>,
}

/// Outcome of a PBH test.
#[derive(Debug, Clone, PartialEq)]
pub struct PbhReport {
    /// Eigenvalues in the region that fail the rank test.
    pub defects: Vec<PbhDefect>,
    /// Every tested eigenvalue (cluster representative) with its σ_min/σ₁, including those that
    /// pass: a small value flags near-uncontrollability / near-unobservability.
    pub tested: Vec<(Complex<f64>, f64)>,
}

impl PbhReport {
    /// `true` iff no tested eigenvalue fails.
    pub fn is_ok(&self) -> bool {
        self.defects.is_empty()
    }
}

/// PBH stabilizability of (A, B) (or controllability with [`PbhRegion::All`]).
///
/// # Errors
/// Shape/finiteness errors, invalid options, eigenvalue/SVD failures.
pub fn stabilizability(a: &DMatrix<f64>, b: &DMatrix<f64>, opts: &PbhOptions) -> Result<PbhReport> {
    check_square("A", a)?;
    check_b_rows(a, b)?;
    check_finite("B", b)?;
    pbh_core(&a.transpose(), &b.transpose(), opts)
}

/// PBH detectability of (A, C) (or observability with [`PbhRegion::All`]).
///
/// # Errors
/// Shape/finiteness errors, invalid options, eigenvalue/SVD failures.
pub fn detectability(a: &DMatrix<f64>, c: &DMatrix<f64>, opts: &PbhOptions) -> Result<PbhReport> {
    check_square("A", a)?;
    check_c_columns(a, c)?;
    check_finite("C", c)?;
    pbh_core(a, c, opts)
}

fn check_opts(o: &PbhOptions) -> Result<()> {
    let bad = |name: &str, v: f64| AnalysisError::InvalidParameter {
        name: name.into(),
        reason: format!("out of range: {v}"),
    };
    if !(o.rank_tol.is_finite() && o.rank_tol >= 0.0 && o.rank_tol < 1.0) {
        return Err(bad("rank_tol", o.rank_tol));
    }
    if !(o.cluster_tol.is_finite() && o.cluster_tol >= 0.0) {
        return Err(bad("cluster_tol", o.cluster_tol));
    }
    match o.region {
        PbhRegion::All => {}
        PbhRegion::ContinuousUnstable { margin } => {
            if !(margin.is_finite() && margin >= 0.0) {
                return Err(bad("margin", margin));
            }
        }
        PbhRegion::DiscreteUnstable { margin } => {
            if !(margin.is_finite() && (0.0..1.0).contains(&margin)) {
                return Err(bad("margin", margin));
            }
        }
    }
    Ok(())
}

/// (σ_min/σ₁, λ, singular values, Vᴴ) of one tested point.
type Candidate = (f64, Complex<f64>, Vec<f64>, DMatrix<Complex<f64>>);

/// Right null-space test of [A − λI; C] over the clustered eigenvalues of A.
fn pbh_core(a: &DMatrix<f64>, c: &DMatrix<f64>, opts: &PbhOptions) -> Result<PbhReport> {
    check_opts(opts)?;
    let n = a.nrows();
    let ev = eigenvalues(a)?;
    let scale = norm1(a).max(1.0);
    let radius = opts.cluster_tol * scale;

    // greedy clustering
    let mut clusters: Vec<Vec<Complex<f64>>> = Vec::new();
    for z in ev {
        match clusters.iter_mut().find(|cl| {
            let mean = cl.iter().sum::<Complex<f64>>() / cl.len() as f64;
            (z - mean).norm() <= radius
        }) {
            Some(cl) => cl.push(z),
            None => clusters.push(vec![z]),
        }
    }

    let mut report = PbhReport {
        defects: Vec::new(),
        tested: Vec::new(),
    };
    for cl in clusters {
        let mut mean = cl.iter().sum::<Complex<f64>>() / cl.len() as f64;
        if mean.im.abs() <= radius {
            mean.im = 0.0;
        }
        if mean.im < 0.0 {
            continue;
        }
        let in_region = match opts.region {
            PbhRegion::All => true,
            PbhRegion::ContinuousUnstable { margin } => mean.re >= -margin * scale,
            PbhRegion::DiscreteUnstable { margin } => mean.norm() >= 1.0 - margin,
        };
        if !in_region {
            continue;
        }
        let mut candidates = vec![mean];
        candidates.extend(
            cl.iter()
                .filter(|z| z.im >= 0.0 || mean.im == 0.0)
                .map(|z| {
                    if mean.im == 0.0 {
                        Complex::new(z.re, 0.0)
                    } else {
                        *z
                    }
                }),
        );
        let mut best: Option<Candidate> = None;
        for lam in candidates {
            let (sv, vt) = null_svd(a, c, lam)?;
            let s1 = sv.first().copied().unwrap_or(0.0);
            let smin = sv.last().copied().unwrap_or(0.0);
            let rel = if s1 > 0.0 { smin / s1 } else { 0.0 };
            if best.as_ref().is_none_or(|b| rel < b.0) {
                best = Some((rel, lam, sv, vt));
            }
        }
        let Some((rel, lam, sv, vt)) = best else {
            continue;
        };
        report.tested.push((lam, rel));
        let s1 = sv.first().copied().unwrap_or(0.0);
        let null_idx: Vec<usize> = (0..sv.len())
            .filter(|&i| s1 == 0.0 || sv[i] <= opts.rank_tol * s1)
            .collect();
        if null_idx.is_empty() {
            continue;
        }
        // rows of vt are conjugated right singular vectors
        let mut raw: Vec<Vec<f64>> = Vec::new();
        for &i in &null_idx {
            let v: Vec<Complex<f64>> = (0..n).map(|j| vt[(i, j)].conj()).collect();
            raw.push(v.iter().map(|z| z.re).collect());
            raw.push(v.iter().map(|z| z.im).collect());
        }
        let basis = gram_schmidt(raw, n);
        report.defects.push(PbhDefect {
            eigenvalue: lam,
            deficiency: null_idx.len(),
            relative_sigma_min: rel,
            directions: basis,
        });
    }
    Ok(report)
}

/// Singular values (descending, n of them) and Vᴴ (n×n, rows matching) of [A − λI; C].
fn null_svd(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    lam: Complex<f64>,
) -> Result<(Vec<f64>, DMatrix<Complex<f64>>)> {
    let n = a.nrows();
    let p = c.nrows();
    // pad with zero rows so the SVD always has n singular values (rows ≥ columns)
    let rows = (n + p).max(n);
    let mut m = DMatrix::<Complex<f64>>::zeros(rows, n);
    m.view_mut((0, 0), (n, n)).copy_from(&to_complex(a));
    for i in 0..n {
        m[(i, i)] -= lam;
    }
    m.view_mut((n, 0), (p, n)).copy_from(&to_complex(c));
    let cap = 200 * (rows + 1);
    let svd =
        m.try_svd(false, true, f64::EPSILON, cap)
            .ok_or_else(|| AnalysisError::NoConvergence {
                algorithm: "complex SVD (PBH test)".into(),
                iterations: cap,
                detail: String::new(),
            })?;
    let vt = svd.v_t.ok_or_else(|| AnalysisError::NoConvergence {
        algorithm: "complex SVD (PBH test, V not returned)".into(),
        iterations: cap,
        detail: String::new(),
    })?;
    let mut idx: Vec<usize> = (0..svd.singular_values.len()).collect();
    idx.sort_by(|&i, &j| svd.singular_values[j].total_cmp(&svd.singular_values[i]));
    let sv: Vec<f64> = idx.iter().map(|&i| svd.singular_values[i]).collect();
    let mut vt_sorted = DMatrix::<Complex<f64>>::zeros(idx.len(), n);
    for (r, &i) in idx.iter().enumerate() {
        vt_sorted.row_mut(r).copy_from(&vt.row(i));
    }
    Ok((sv, vt_sorted))
}

/// Modified Gram–Schmidt; vectors whose remaining norm is < 1e-8 (after normalizing the input
/// vector) are dropped. Returns an n × k matrix.
fn gram_schmidt(raw: Vec<Vec<f64>>, n: usize) -> DMatrix<f64> {
    let mut basis: Vec<nalgebra::DVector<f64>> = Vec::new();
    for v in raw {
        let mut v = nalgebra::DVector::from_vec(v);
        let nv = v.norm();
        if nv == 0.0 {
            continue;
        }
        v /= nv;
        for _ in 0..2 {
            for q in &basis {
                let d = q.dot(&v);
                v -= q * d;
            }
        }
        let r = v.norm();
        if r > 1e-8 {
            basis.push(v / r);
        }
    }
    let mut m = DMatrix::<f64>::zeros(n, basis.len());
    for (j, q) in basis.iter().enumerate() {
        m.column_mut(j).copy_from(q);
    }
    m
}
