//! H∞ norm of a stable continuous-time system (Boyd–Balakrishnan–Bruinsma–Steinbuch iteration).
//!
//! For γ > σ_max(D) let R = γ²I − DᵀD ≻ 0 and
//!
//! ```text
//!        ⎡ A + B R⁻¹ Dᵀ C              B R⁻¹ Bᵀ             ⎤
//! H(γ) = ⎣ −Cᵀ (I + D R⁻¹ Dᵀ) C        −(A + B R⁻¹ Dᵀ C)ᵀ   ⎦ .
//! ```
//!
//! jω is an eigenvalue of H(γ) iff γ is a singular value of G(jω) (H(γ) is the state matrix of
//! the zeros of γ²I − G(jω)ᴴG(jω)); uncontrollable/unobservable modes of A add eigenvalues
//! ±λ(A) that are never on the axis when A is Hurwitz. So H(γ) has an imaginary eigenvalue iff
//! γ ≤ ‖G‖∞ (for γ > σ_max(D)).
//!
//! Iteration: start from a lower bound γ_lb = max of σ_max(D) (ω = ∞), σ_max(G(0)), and
//! σ_max(G(jω)) at the pole magnitudes, the pole imaginary parts and a logarithmic sweep. Then
//! repeat: γ = (1 + 2·rel_tol)·γ_lb; collect the frequencies ω = |Im λ| of the eigenvalues λ of
//! H(γ) with |Re λ| ≤ `imag_axis_tol`·max(|λ|, √ε·‖H‖₁); if there are none, γ is an upper
//! bound and we stop; otherwise evaluate σ_max at the midpoints of consecutive frequencies and
//! raise γ_lb (the step converges quadratically). If no midpoint raises γ_lb above γ, the listed
//! frequencies are numerical artefacts of a tangency at the tolerance level and γ is accepted
//! as the upper bound as well. Extra (spurious) candidate frequencies only cost evaluations;
//! only a *missed* crossing could make the upper bound wrong, hence the generous default
//! tolerance.
//!
//! Guarantees: `lower` is an attained value σ_max(G(j·peak_frequency)) (a true lower bound up to
//! the rounding of one complex solve and SVD); `upper` = (1 + 2·rel_tol)·`lower` is a point where
//! no imaginary-axis eigenvalue of H was found; `norm` = `lower`.

use nalgebra::DMatrix;

use super::eig::eigenvalues;
use super::error::{AnalysisError, Result};
use super::linalg::{norm1, sigma_max_r};
use super::system::StateSpace;

/// Tolerances of [`hinf_norm`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfOptions {
    /// Relative width of the final bracket: upper = (1 + 2·rel_tol)·lower. Default 1e-9.
    pub rel_tol: f64,
    /// An eigenvalue λ of H(γ) counts as imaginary when
    /// |Re λ| ≤ imag_axis_tol·max(|λ|, √ε·‖H‖₁). Default 1e-6 (generous on purpose: see the
    /// module documentation).
    pub imag_axis_tol: f64,
    /// A is accepted as Hurwitz when α(A) < −stability_tol·max(1, ‖A‖₁). Default 1e-12.
    pub stability_tol: f64,
    /// Maximum number of Hamiltonian eigenvalue problems. Default 100.
    pub max_iter: usize,
}

impl Default for HinfOptions {
    fn default() -> Self {
        Self {
            rel_tol: 1e-9,
            imag_axis_tol: 1e-6,
            stability_tol: 1e-12,
            max_iter: 100,
        }
    }
}

/// Result of an H∞ norm computation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfNorm {
    /// ‖G‖∞ (equal to `lower`, an attained value).
    pub norm: f64,
    /// Frequency (rad/s) where `lower` is attained; `f64::INFINITY` when the supremum is the
    /// high-frequency limit σ_max(D); 0 for a static gain (n = 0).
    pub peak_frequency: f64,
    /// Lower bound (attained).
    pub lower: f64,
    /// Upper bound (no imaginary-axis Hamiltonian eigenvalue found there).
    pub upper: f64,
    /// Number of Hamiltonian eigenvalue problems solved.
    pub iterations: usize,
}

fn check_opts(o: &HinfOptions) -> Result<()> {
    let bad = |name: &str, v: f64| AnalysisError::InvalidParameter {
        name: name.into(),
        reason: format!("must be finite and > 0, got {v}"),
    };
    if !(o.rel_tol.is_finite() && o.rel_tol > 0.0) {
        return Err(bad("rel_tol", o.rel_tol));
    }
    if !(o.imag_axis_tol.is_finite() && o.imag_axis_tol > 0.0) {
        return Err(bad("imag_axis_tol", o.imag_axis_tol));
    }
    if !(o.stability_tol.is_finite() && o.stability_tol >= 0.0) {
        return Err(bad("stability_tol", o.stability_tol));
    }
    if o.max_iter == 0 {
        return Err(AnalysisError::InvalidParameter {
            name: "max_iter".into(),
            reason: "must be ≥ 1".into(),
        });
    }
    Ok(())
}

/// Hamiltonian H(γ) of the module documentation; `None` if R is not positive definite.
fn hamiltonian(sys: &StateSpace, gamma: f64) -> Option<DMatrix<f64>> {
    let (a, b, c, d) = (sys.a(), sys.b(), sys.c(), sys.d());
    let n = a.nrows();
    let m = b.ncols();
    let p = c.nrows();
    let r = DMatrix::<f64>::identity(m, m) * (gamma * gamma) - d.transpose() * d;
    let rinv = r.cholesky()?.inverse();
    let f = a + b * &rinv * d.transpose() * c;
    let g = b * &rinv * b.transpose();
    let q = c.transpose() * (DMatrix::<f64>::identity(p, p) + d * &rinv * d.transpose()) * c;
    let mut h = DMatrix::<f64>::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(&f);
    h.view_mut((0, n), (n, n)).copy_from(&g);
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-f.transpose()));
    if h.iter().any(|x| !x.is_finite()) {
        return None;
    }
    Some(h)
}

/// Checks α(A) < −tol·max(1, ‖A‖₁) and returns the eigenvalues of A.
pub(crate) fn require_hurwitz(a: &DMatrix<f64>, tol: f64) -> Result<Vec<nalgebra::Complex<f64>>> {
    let ev = eigenvalues(a)?;
    let alpha = ev.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
    let margin = tol * norm1(a).max(1.0);
    if ev.is_empty() || alpha < -margin {
        Ok(ev)
    } else {
        Err(AnalysisError::UnstableContinuous {
            abscissa: alpha,
            margin,
        })
    }
}

/// H∞ norm ‖G‖∞ = sup_ω σ_max(G(jω)) of a Hurwitz-stable continuous system, with the default
/// [`HinfOptions`] semantics documented on the module.
///
/// Handles D ≠ 0, MIMO, non-minimal realizations, lightly damped poles, peaks at ω = 0 and at
/// ω = ∞ (then `norm` = σ_max(D) and `peak_frequency` = ∞).
///
/// # Errors
/// [`AnalysisError::UnstableContinuous`] if A is not Hurwitz (the norm is infinite);
/// [`AnalysisError::NoConvergence`] (with the bracket reached) after `max_iter` iterations;
/// eigenvalue/SVD failures; invalid options.
pub fn hinf_norm(sys: &StateSpace, opts: &HinfOptions) -> Result<HinfNorm> {
    check_opts(opts)?;
    let poles = require_hurwitz(sys.a(), opts.stability_tol)?;
    let n = sys.n_states();
    let sd = sigma_max_r(sys.d())?;
    if sys.n_inputs() == 0 || sys.n_outputs() == 0 || n == 0 {
        return Ok(HinfNorm {
            norm: sd,
            peak_frequency: 0.0,
            lower: sd,
            upper: sd,
            iterations: 0,
        });
    }

    // ---- initial lower bound ----
    let mut lb = sd;
    let mut w_peak = f64::INFINITY;
    let probe = |w: f64, lb: &mut f64, w_peak: &mut f64| -> Result<()> {
        let s = sys.sigma_max_at(w)?;
        if s > *lb {
            *lb = s;
            *w_peak = w;
        }
        Ok(())
    };
    probe(0.0, &mut lb, &mut w_peak)?;
    let mut wmin = f64::INFINITY;
    let mut wmax: f64 = 0.0;
    for z in &poles {
        let mag = z.norm();
        if mag > 0.0 {
            wmin = wmin.min(mag);
            wmax = wmax.max(mag);
            probe(mag, &mut lb, &mut w_peak)?;
        }
        if z.im.abs() > 0.0 {
            probe(z.im.abs(), &mut lb, &mut w_peak)?;
        }
    }
    if wmax > 0.0 {
        let lo = (wmin / 10.0).log10();
        let hi = (wmax * 10.0).log10();
        let k = 40;
        for i in 0..=k {
            let w = 10f64.powf(lo + (hi - lo) * i as f64 / k as f64);
            probe(w, &mut lb, &mut w_peak)?;
        }
    }
    if lb == 0.0 {
        // σ vanishes at every probe: for a rational G this means G ≡ 0.
        return Ok(HinfNorm {
            norm: 0.0,
            peak_frequency: 0.0,
            lower: 0.0,
            upper: 0.0,
            iterations: 0,
        });
    }

    // ---- BBBS iteration ----
    let sqrt_eps = f64::EPSILON.sqrt();
    for it in 1..=opts.max_iter {
        let gamma = (1.0 + 2.0 * opts.rel_tol) * lb;
        let h = hamiltonian(sys, gamma).ok_or_else(|| AnalysisError::Singular {
            context: format!("H∞ Hamiltonian at γ = {gamma:.6e} (γ²I − DᵀD not positive definite)"),
        })?;
        let hscale = norm1(&h);
        let ev = eigenvalues(&h)?;
        let mut ws: Vec<f64> = ev
            .iter()
            .filter(|z| z.re.abs() <= opts.imag_axis_tol * z.norm().max(sqrt_eps * hscale))
            .map(|z| z.im.abs())
            .collect();
        if ws.is_empty() {
            return Ok(HinfNorm {
                norm: lb,
                peak_frequency: w_peak,
                lower: lb,
                upper: gamma,
                iterations: it,
            });
        }
        ws.sort_by(f64::total_cmp);
        ws.dedup_by(|x, y| (*x - *y).abs() <= 1e-14 * x.abs().max(y.abs()));
        let mut improved = false;
        if ws.len() == 1 {
            // a single (tangential) crossing: probe it directly
            let s = sys.sigma_max_at(ws[0])?;
            if s > lb {
                lb = s;
                w_peak = ws[0];
            }
            improved = s > gamma;
        } else {
            for pair in ws.windows(2) {
                let mid = 0.5 * (pair[0] + pair[1]);
                let s = sys.sigma_max_at(mid)?;
                if s > lb {
                    lb = s;
                    w_peak = mid;
                }
                if s > gamma {
                    improved = true;
                }
            }
        }
        if !improved {
            return Ok(HinfNorm {
                norm: lb,
                peak_frequency: w_peak,
                lower: lb,
                upper: gamma.max(lb * (1.0 + 2.0 * opts.rel_tol)),
                iterations: it,
            });
        }
    }
    Err(AnalysisError::NoConvergence {
        algorithm: "H∞ norm (BBBS)".into(),
        iterations: opts.max_iter,
        detail: format!("; lower bound reached {lb:.12e} at ω = {w_peak:.6e} rad/s"),
    })
}

impl StateSpace {
    /// [`hinf_norm`] with default [`HinfOptions`].
    ///
    /// # Errors
    /// As [`hinf_norm`].
    pub fn hinf_norm(&self) -> Result<HinfNorm> {
        hinf_norm(self, &HinfOptions::default())
    }
}
