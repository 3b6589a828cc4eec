//! Discrete-time H∞ norm through the bilinear (Tustin / Cayley) transform.
//!
//! With z = (1 + s)/(1 − s) the unit circle maps onto the imaginary axis (e^{jθ} ↔ jω,
//! θ = 2·atan ω), the open unit disc onto the open left half plane, and
//! G_c(s) = G_d((1 + s)/(1 − s)) has the realization
//!
//! ```text
//! A_c = (A + I)⁻¹(A − I),  B_c = √2 (A + I)⁻¹ B,  C_c = √2 C (A + I)⁻¹,  D_c = D − C (A + I)⁻¹ B.
//! ```
//!
//! Since G_c takes exactly the values of G_d on the boundary, ‖G_d‖∞ = ‖G_c‖∞ *exactly* (not an
//! approximation of a sampled system; the sample period plays no role), and the continuous
//! BBBS algorithm of [`super::hinf`] is applied to (A_c, B_c, C_c, D_c).

use nalgebra::DMatrix;

use super::eig::spectral_radius;
use super::error::{AnalysisError, Result};
use super::hinf::{hinf_norm, HinfOptions};
use super::linalg::solve_r;
use super::system::{DiscreteStateSpace, StateSpace};

/// Result of [`hinf_norm_discrete`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscreteHinfNorm {
    /// ‖G‖∞ = max_θ σ_max(G(e^{jθ})).
    pub norm: f64,
    /// Peak normalized frequency θ in [0, π] (rad/sample).
    pub peak_theta: f64,
    /// Peak frequency in rad/s, θ / dt.
    pub peak_frequency: f64,
    /// Lower bound (attained).
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// Hamiltonian eigenvalue problems solved.
    pub iterations: usize,
}

/// The continuous system with the same H∞ norm (and boundary values) as `sys`, see the module.
///
/// # Errors
/// [`AnalysisError::Singular`] if A + I is singular (−1 is an eigenvalue of A).
pub fn bilinear_to_continuous(sys: &DiscreteStateSpace) -> Result<StateSpace> {
    let n = sys.n_states();
    let eye = DMatrix::<f64>::identity(n, n);
    let inv = solve_r(
        &(sys.a() + &eye),
        &eye,
        "bilinear transform (A + I singular: eigenvalue at z = −1)",
    )?;
    let r2 = std::f64::consts::SQRT_2;
    let ac = &inv * (sys.a() - &eye);
    let bc = &inv * sys.b() * r2;
    let cc = sys.c() * &inv * r2;
    let dc = sys.d() - sys.c() * &inv * sys.b();
    StateSpace::new(ac, bc, cc, dc)
}

/// H∞ norm of a Schur-stable discrete system (ρ(A) < 1 − 1e-12), by the exact bilinear map to
/// continuous time; `opts` are passed to the continuous algorithm (same bracket semantics).
///
/// # Errors
/// [`AnalysisError::UnstableDiscrete`] if ρ(A) ≥ 1 − 1e-12 (norm infinite), plus the errors of
/// [`hinf_norm`].
pub fn hinf_norm_discrete(
    sys: &DiscreteStateSpace,
    opts: &HinfOptions,
) -> Result<DiscreteHinfNorm> {
    let margin = 1e-12;
    let rho = spectral_radius(sys.a())?;
    if sys.n_states() > 0 && rho >= 1.0 - margin {
        return Err(AnalysisError::UnstableDiscrete {
            radius: rho,
            margin,
        });
    }
    let c = bilinear_to_continuous(sys)?;
    let r = hinf_norm(&c, opts)?;
    let theta = if sys.n_states() == 0 {
        0.0
    } else {
        2.0 * r.peak_frequency.atan()
    };
    Ok(DiscreteHinfNorm {
        norm: r.norm,
        peak_theta: theta,
        peak_frequency: theta / sys.dt(),
        lower: r.lower,
        upper: r.upper,
        iterations: r.iterations,
    })
}

impl DiscreteStateSpace {
    /// [`hinf_norm_discrete`] with default options.
    ///
    /// # Errors
    /// As [`hinf_norm_discrete`].
    pub fn hinf_norm(&self) -> Result<DiscreteHinfNorm> {
        hinf_norm_discrete(self, &HinfOptions::default())
    }
}
