//! Independent verification of a synthesized design: the closed loop of docs/method.md §4
//! (eq. 32) built from the gains alone, never from the SDP's certificate.
//!
//! State (r, e), e = x̃ − x̂ ∈ ℝⁿ, with ρ = 0 (its effect is the cancellation residual):
//!
//! ```text
//! A_cl = [A_r + B K_r, −B K; 0, A_c − L C E]     B_cl = [D₁; S D₁ − L D₂]
//! C_cl = [C₁ + D₁₂ K_r, C₂ − D₁₂ K]              D_cl = D₃
//! ```
//!
//! (D₁₂ is the effort term of z, docs/method.md §5c; zero by default.)

use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use super::LinearModel;
use super::{eigenvalues, exp_input_l2, hinf_norm, HinfOptions, StateSpace};
use crate::linalg::spectral_norm;

/// Relative slack allowed between the computed H∞ norm and γ (the norm's own bisection
/// tolerance is 1e-9 relative; the SDP is solved to about 1e-8).
pub(crate) const GAMMA_SLACK: f64 = 1e-6;

/// Slack of the decay-rate check, relative to max(1, α): max Re λ ≤ −α + slack. The
/// eigenvalue routine is accurate to about 1e-12 relative on these loops; the LMI imposes
/// the bound strictly (margin δ), so a pole this close to −α is the solver's tolerance.
pub(crate) const DECAY_SLACK: f64 = 1e-6;

/// The numbers verification found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verification {
    /// γ the design claims.
    pub gamma: f64,
    /// Closed-loop eigenvalues (re, im).
    pub poles: Vec<(f64, f64)>,
    /// max Re λ of the closed loop.
    pub spectral_abscissa: f64,
    /// |λ| of the fastest pole (rad/s).
    pub fastest_pole: f64,
    /// ‖T_wz‖∞ computed by the Hamiltonian iteration (None when unstable).
    pub hinf_norm: Option<f64>,
    /// The decay rate α the design must reach (max Re λ ≤ −α); 0 when none is asked.
    pub min_decay_rate: f64,
    /// With α > 0: ‖T_wz‖∞ of the α-shifted loop (A_cl + αI), the quantity the shifted
    /// LMI certifies below γ (docs/method.md §5c); it bounds ‖T_wz‖∞ from above.
    pub shifted_hinf_norm: Option<f64>,
    /// Frequency of the peak (rad/s; infinite when the peak is the feed-through).
    pub peak_frequency: Option<f64>,
    /// ‖z‖₂/‖w‖₂ for w(t) = e^{−t} from rest, exact (Lyapunov of the augmented system).
    pub l2_ratio_exp: Option<f64>,
    /// ‖A_ρ + B K_ρ‖: how much of ρ reaches ṙ after cancellation.
    pub rho_residual: f64,
    /// ‖K_r‖₂ and ‖L‖₂.
    pub gain_norm_kr: f64,
    pub gain_norm_l: f64,
    /// Whether every check passed.
    pub passed: bool,
    /// What failed, with the numbers.
    pub failure: Option<VerificationFailure>,
}

/// Why a design failed independent verification, with its numbers (the presenters turn
/// it into text through `Display`).
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
pub enum VerificationFailure {
    /// The closed-loop state space could not be assembled (dimensions, non-finite gains).
    #[error("closed loop could not be formed: {0}")]
    ClosedLoop(String),
    /// The eigenvalue routine failed on the closed loop.
    #[error("closed-loop eigenvalues failed: {0}")]
    Eigenvalues(String),
    /// A pole with Re λ ≥ 0.
    #[error("the closed loop is not Hurwitz: max Re λ = {spectral_abscissa:.3e}")]
    NotHurwitz {
        /// max Re λ (rad/s).
        spectral_abscissa: f64,
    },
    /// A pole slower than the asked decay rate: max Re λ > −α.
    #[error(
        "the closed loop decays too slowly: max Re λ = {spectral_abscissa:.6e} rad/s, but \
         [synthesis] min_decay_rate = {alpha} asks for Re λ ≤ −{alpha} on every pole"
    )]
    DecayTooSlow {
        /// max Re λ (rad/s).
        spectral_abscissa: f64,
        /// The asked α (rad/s).
        alpha: f64,
    },
    /// The α-shifted loop's H∞ norm exceeds γ: the shifted LMI's certificate does not hold.
    #[error(
        "the α-shifted closed loop (α = {alpha}) has H∞ norm {norm:.6e} above the claimed \
         γ = {gamma:.6e}: the decay-rate certificate does not hold"
    )]
    ShiftedBoundExceeded {
        /// ‖T_wz‖∞ of (A_cl + αI, B_cl, C_cl, D_cl).
        norm: f64,
        /// The γ the solver claimed.
        gamma: f64,
        /// α (rad/s).
        alpha: f64,
    },
    /// The H∞ norm computation failed.
    #[error("H∞ norm computation failed: {0}")]
    HinfNorm(String),
    /// The independently computed H∞ norm exceeds the claimed γ.
    #[error("the verified H∞ norm {norm:.6e} exceeds the claimed γ = {gamma:.6e} (relative excess {:.2e})", norm / gamma - 1.0)]
    BoundExceeded {
        /// ‖T_wz‖∞ as computed here.
        norm: f64,
        /// The γ the solver claimed.
        gamma: f64,
    },
}

/// The gains a design consists of: u = K_r r̂ + K_ρ ρ̂, observer gain L.
#[derive(Debug, Clone, Copy)]
pub struct DesignGains<'a> {
    pub k_r: &'a DMatrix<f64>,
    pub k_rho: &'a DMatrix<f64>,
    pub l: &'a DMatrix<f64>,
}

impl DesignGains<'_> {
    /// K = [K_r K_ρ] (n_u × n), the gain on x̂ = (r̂, ρ̂).
    pub fn k(&self) -> DMatrix<f64> {
        let (nu, nr, nrho) = (self.k_r.nrows(), self.k_r.ncols(), self.k_rho.ncols());
        let mut k = DMatrix::zeros(nu, nr + nrho);
        k.view_mut((0, 0), (nu, nr)).copy_from(self.k_r);
        k.view_mut((0, nr), (nu, nrho)).copy_from(self.k_rho);
        k
    }
}

/// The closed loop w → z of eq. 32, with z = C₁ r + C₂ e + D₃ w + D₁₂ u and
/// u = K x̂ = K_r r − K e (ρ = 0): C_cl = [C₁ + D₁₂ K_r, C₂ − D₁₂ K].
pub fn closed_loop(m: &LinearModel, g: DesignGains) -> Result<StateSpace, super::AnalysisError> {
    let (nr, n) = (m.n_r(), m.n());
    let k = g.k();
    let mut a = DMatrix::zeros(nr + n, nr + n);
    a.view_mut((0, 0), (nr, nr))
        .copy_from(&(&m.a_r + &m.b * g.k_r));
    a.view_mut((0, nr), (nr, n)).copy_from(&(-(&m.b * &k)));
    a.view_mut((nr, nr), (n, n))
        .copy_from(&(m.a_c() - g.l * &m.ce));
    let mut s_d1 = DMatrix::zeros(n, m.n_w());
    s_d1.view_mut((0, 0), (nr, m.n_w())).copy_from(&m.d1);
    let mut b = DMatrix::zeros(nr + n, m.n_w());
    b.view_mut((0, 0), (nr, m.n_w())).copy_from(&m.d1);
    b.view_mut((nr, 0), (n, m.n_w()))
        .copy_from(&(s_d1 - g.l * &m.d2));
    let mut c = DMatrix::zeros(m.n_z(), nr + n);
    c.view_mut((0, 0), (m.n_z(), nr)).copy_from(&m.c1);
    c.view_mut((0, nr), (m.n_z(), n)).copy_from(&m.c2);
    // Only with an effort term: adding a zero D₁₂ K would turn −0.0 entries into +0.0.
    if m.has_effort() {
        let (d12kr, d12k) = (&m.d12 * g.k_r, &m.d12 * &k);
        let mut c_r = c.view_mut((0, 0), (m.n_z(), nr));
        c_r += &d12kr;
        let mut c_e = c.view_mut((0, nr), (m.n_z(), n));
        c_e -= &d12k;
    }
    StateSpace::new(a, b, c, m.d3.clone())
}

/// Verifies a design claiming ‖T_wz‖∞ < γ.
pub fn verify(m: &LinearModel, g: DesignGains, gamma: f64) -> Verification {
    verify_with_decay(m, g, gamma, 0.0)
}

/// Verifies a design claiming ‖T_wz‖∞ < γ and, with `alpha` > 0, max Re λ ≤ −α (up to
/// [`DECAY_SLACK`]) and ‖T_wz‖∞ of the α-shifted loop < γ.
pub fn verify_with_decay(m: &LinearModel, g: DesignGains, gamma: f64, alpha: f64) -> Verification {
    let mut v = Verification {
        gamma,
        poles: Vec::new(),
        spectral_abscissa: f64::NAN,
        fastest_pole: f64::NAN,
        hinf_norm: None,
        min_decay_rate: alpha,
        shifted_hinf_norm: None,
        peak_frequency: None,
        l2_ratio_exp: None,
        rho_residual: spectral_norm(&(&m.a_rho + &m.b * g.k_rho)),
        gain_norm_kr: spectral_norm(g.k_r),
        gain_norm_l: spectral_norm(g.l),
        passed: false,
        failure: None,
    };
    let sys = match closed_loop(m, g) {
        Ok(s) => s,
        Err(e) => {
            v.failure = Some(VerificationFailure::ClosedLoop(e.to_string()));
            return v;
        }
    };
    let poles: Vec<Complex<f64>> = match eigenvalues(sys.a()) {
        Ok(p) => p,
        Err(e) => {
            v.failure = Some(VerificationFailure::Eigenvalues(e.to_string()));
            return v;
        }
    };
    v.poles = poles.iter().map(|p| (p.re, p.im)).collect();
    v.spectral_abscissa = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
    v.fastest_pole = poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
    if v.spectral_abscissa >= 0.0 {
        v.failure = Some(VerificationFailure::NotHurwitz {
            spectral_abscissa: v.spectral_abscissa,
        });
        return v;
    }
    if alpha > 0.0 && v.spectral_abscissa > -alpha + DECAY_SLACK * alpha.max(1.0) {
        v.failure = Some(VerificationFailure::DecayTooSlow {
            spectral_abscissa: v.spectral_abscissa,
            alpha,
        });
        return v;
    }
    match hinf_norm(&sys, &HinfOptions::default()) {
        Ok(h) => {
            v.hinf_norm = Some(h.norm);
            v.peak_frequency = Some(h.peak_frequency);
        }
        Err(e) => {
            v.failure = Some(VerificationFailure::HinfNorm(e.to_string()));
            return v;
        }
    }
    let dir = DVector::from_element(m.n_w(), 1.0);
    v.l2_ratio_exp = exp_input_l2(&sys, &dir, 1.0).ok().map(|r| r.ratio);
    let norm = v.hinf_norm.unwrap_or(f64::INFINITY);
    if norm > gamma * (1.0 + GAMMA_SLACK) {
        v.failure = Some(VerificationFailure::BoundExceeded { norm, gamma });
        return v;
    }
    if alpha > 0.0 {
        let n = sys.a().nrows();
        let shifted = StateSpace::new(
            sys.a() + DMatrix::<f64>::identity(n, n) * alpha,
            sys.b().clone(),
            sys.c().clone(),
            sys.d().clone(),
        )
        .and_then(|s| hinf_norm(&s, &HinfOptions::default()));
        match shifted {
            Ok(h) => {
                v.shifted_hinf_norm = Some(h.norm);
                if h.norm > gamma * (1.0 + GAMMA_SLACK) {
                    v.failure = Some(VerificationFailure::ShiftedBoundExceeded {
                        norm: h.norm,
                        gamma,
                        alpha,
                    });
                    return v;
                }
            }
            Err(e) => {
                v.failure = Some(VerificationFailure::HinfNorm(e.to_string()));
                return v;
            }
        }
    }
    v.passed = true;
    v
}
