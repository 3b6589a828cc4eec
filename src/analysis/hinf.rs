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
//! Iteration: start from a lower bound γ_lb = max of σ_max(D) (ω = ∞), σ_max(G(0)),
//! σ_max(G(jω)) at the pole magnitudes, the pole imaginary parts and a logarithmic sweep, and a
//! local maximisation (grid + golden section) around every lightly damped pole (|Re λ| ≤
//! 0.1·|λ|), whose resonance peak lies within a few |Re λ| of Im λ. Then
//! repeat: γ = (1 + 2·rel_tol)·γ_lb; collect the frequencies ω = |Im λ| of the eigenvalues λ of
//! H(γ) with |Re λ| ≤ `imag_axis_tol`·max(|λ|, √ε·‖H‖₁); if there are none, γ is an upper
//! bound and we stop; otherwise evaluate σ_max at the midpoints of consecutive frequencies and
//! raise γ_lb (the step converges quadratically). If no midpoint raises γ_lb above γ, the listed
//! frequencies are numerical artefacts of a tangency at the tolerance level and γ is accepted
//! as the upper bound as well. Before accepting an upper bound, a local search (grid + golden
//! section) of σ_max is run around every eigenvalue of H(γ) with |Re λ| ≤ 0.1·|λ|, because an
//! unstructured QR perturbs a nearly double imaginary pair by about √(ε‖H‖), which can push true
//! crossings far off the axis when the poles span many decades; if it finds σ_max > γ the
//! iteration continues from there. Extra (spurious) candidate frequencies only cost evaluations;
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
            if z.im > 0.0 && z.re.abs() <= NEAR_AXIS * mag {
                // lightly damped pole (ζ ≤ 0.1): its resonance peak lies within a few |Re λ|
                let (s, w) = local_max(sys, z.im, z.re.abs().max(1e-6 * mag))?;
                if s > lb {
                    lb = s;
                    w_peak = w;
                }
            }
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
            if refine_near_axis(sys, &ev, gamma, &mut lb, &mut w_peak)? {
                continue;
            }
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
        if !improved && !refine_near_axis(sys, &ev, gamma, &mut lb, &mut w_peak)? {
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

/// Relative distance to the axis below which an eigenvalue of H(γ) triggers a local search.
const NEAR_AXIS: f64 = 0.1;

/// Safeguard against eigenvalues of H(γ) pushed off the axis by rounding (a nearly double
/// imaginary pair is perturbed by about √(ε‖H‖), which can exceed `imag_axis_tol` when the
/// poles span many decades). For every eigenvalue with |Re λ| ≤ 0.1·|λ|, σ_max is maximised on
/// [|Im λ| − 4r, |Im λ| + 4r], r = max(|Re λ|, 1e-6·|λ|), by a 33-point grid followed by golden
/// section on the best grid cell. Returns `true` (and raises the lower bound) if a value above
/// γ was found.
fn refine_near_axis(
    sys: &StateSpace,
    ev: &[nalgebra::Complex<f64>],
    gamma: f64,
    lb: &mut f64,
    w_peak: &mut f64,
) -> Result<bool> {
    let mut found = false;
    for z in ev.iter().filter(|z| z.im >= 0.0) {
        let mag = z.norm();
        if mag == 0.0 || z.re.abs() > NEAR_AXIS * mag {
            continue;
        }
        let (s, w) = local_max(sys, z.im, z.re.abs().max(1e-6 * mag))?;
        if s > *lb {
            *lb = s;
            *w_peak = w;
        }
        if s > gamma {
            found = true;
        }
    }
    Ok(found)
}

/// Maximum of σ_max on [w0 − 4r, w0 + 4r] ∩ [0, ∞): 33-point grid, then 60 golden-section
/// steps on the best grid cell. Returns (value, frequency).
fn local_max(sys: &StateSpace, w0: f64, r: f64) -> Result<(f64, f64)> {
    let lo = (w0 - 4.0 * r).max(0.0);
    let hi = w0 + 4.0 * r;
    let k = 32;
    let step = (hi - lo) / k as f64;
    let mut best = (f64::NEG_INFINITY, lo);
    for i in 0..=k {
        let w = lo + step * i as f64;
        let s = sys.sigma_max_at(w)?;
        if s > best.0 {
            best = (s, w);
        }
    }
    let (mut a, mut b) = ((best.1 - step).max(0.0), best.1 + step);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let mut f1 = sys.sigma_max_at(x1)?;
    let mut f2 = sys.sigma_max_at(x2)?;
    for _ in 0..60 {
        if f1 < f2 {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = sys.sigma_max_at(x2)?;
        } else {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = sys.sigma_max_at(x1)?;
        }
    }
    Ok([best, (f1, x1), (f2, x2)]
        .into_iter()
        .fold(
            (f64::NEG_INFINITY, lo),
            |acc, v| if v.0 > acc.0 { v } else { acc },
        ))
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
