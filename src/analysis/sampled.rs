//! Sampled-data re-verification: the continuous design implemented at a sample rate.
//!
//! The controller (docs/method.md §4) is the observer x̂̇ = A_c x̂ + B̄ u + L (y − C E x̂), B̄ = [B; 0],
//! with u = K x̂, K = [K_r K_ρ]. Substituting u it is autonomous in y,
//! x̂̇ = A_obs x̂ + L y with A_obs = A_c + B̄ K − L C E. It is implemented at the sample period
//! T as a predictor on the plant's exact sampled model, u and y held over the sample (see
//! [`discretize_controller`]). One sample is, in this order,
//!
//! ```text
//! u[k]   = K x̂[k]                 (output from the current state)
//! x̂[k+1] = Φ x̂[k] + Γ y[k]        (then the update with the current measurement)
//! ```
//!
//! The plant is the reduced linear model with ρ = 0 (its effect is cancelled by K_ρ; the
//! cancellation residual is reported by [`super::verify`]): ṙ = A_r r + B u + D₁ w,
//! y = C E (r, 0) + D₂ w, discretized by zero-order hold at the same T with u and w held over
//! the sample. The loop's state is (r, x̂) and its performance output is
//! z = C₁ r + C₂ e + D₃ w with e = (r, 0) − x̂.

use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

use super::eig::{eigenvalues, spectral_radius};
use super::verify::DesignGains;
use super::LinearModel;
use super::{hinf_norm_discrete, zoh, AnalysisError, DiscreteStateSpace, HinfOptions};

/// Required distance of every sampled-loop eigenvalue from the unit circle: ρ(A) ≤ 1 − this.
pub(crate) const SAMPLED_STABILITY_MARGIN: f64 = 1e-9;

/// The rule of thumb used for the suggested rate when the loop is unstable: at least this many
/// samples per radian of the fastest continuous closed-loop pole, f ≥ 10·|λ|max / (2π).
pub(crate) const SAMPLES_PER_POLE: f64 = 10.0;

/// The discrete controller: x̂[k+1] = Φ x̂[k] + Γ y[k], u[k] = K x̂[k]; with the applied
/// u (e.g. clamped) as an input, x̂[k+1] = Φ_e x̂[k] + Γ_u u[k] + Γ y[k].
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteController {
    /// Sample period T (s).
    pub dt: f64,
    /// Φ = Φ_e + Γ_u K (n × n).
    pub phi: DMatrix<f64>,
    /// Γ = ∫₀ᵀ e^{A_c τ} dτ · L (n × n_y).
    pub gamma: DMatrix<f64>,
    /// K = [K_r K_ρ] (n_u × n).
    pub k: DMatrix<f64>,
    /// Φ_e = e^{A_c T} − Γ C E (n × n).
    pub phi_e: DMatrix<f64>,
    /// Γ_u = ∫₀ᵀ e^{A_c τ} dτ · B̄ (n × n_u).
    pub gamma_u: DMatrix<f64>,
}

/// The plant (ρ = 0) discretized by zero-order hold.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscretePlant {
    /// Sample period T (s).
    pub dt: f64,
    /// e^{A_r T} (n_r × n_r).
    pub phi: DMatrix<f64>,
    /// Input matrix of u (n_r × n_u).
    pub gamma_u: DMatrix<f64>,
    /// Input matrix of w (n_r × n_w).
    pub gamma_w: DMatrix<f64>,
    /// The sensors on r: the first n_r columns of C E (n_y × n_r).
    pub c: DMatrix<f64>,
    /// D₂ (n_y × n_w).
    pub d2: DMatrix<f64>,
}

/// The observer discretized at period `dt` (see the module) as a predictor on the exact
/// sampled model of the plant: with (Φ_c, [Γ_u Γ_y]) = zoh(A_c, [B̄ L], T),
///
/// ```text
/// x̂[k+1] = Φ_c x̂[k] + Γ_u u[k] + Γ_y (y[k] − C E x̂[k]) = Φ_e x̂[k] + Γ_u u[k] + Γ_y y[k]
/// ```
///
/// with Φ_e = Φ_c − Γ_y C E, and, for u[k] = K x̂[k], Φ = Φ_e + Γ_u K. The plant's own
/// sampled model Φ_c, Γ_u appears in the prediction, so the estimation error
/// e[k+1] = (Φ_c − Γ_y C E) e[k] + (noise terms) does not depend on u at all: a torque
/// clamped at its limit (fed back through Γ_u as applied) does not corrupt the estimate.
///
/// Measured on the three-link arm, the sampled loop's H∞ norm at 1 kHz against the
/// continuous 2.803802e-3: this form 2.803836e-3 (+0.001 %); zoh(A_c − L C E, [B̄ L]) with
/// u held, 2.820e-3 (+0.6 %); zoh(A_obs, L) with u = K x̂ inside the sample, 3.049e-3
/// (+8.7 %).
///
/// # Errors
/// Shape or non-finite errors, `dt` ≤ 0, expm failure.
pub(crate) fn discretize_controller(
    m: &LinearModel,
    g: DesignGains,
    dt: f64,
) -> Result<DiscreteController, AnalysisError> {
    let (n, nu, ny) = (m.n(), m.n_u(), m.n_y());
    let mut inputs = DMatrix::zeros(n, nu + ny);
    inputs.view_mut((0, 0), (n, nu)).copy_from(&m.b_bar());
    inputs.view_mut((0, nu), (n, ny)).copy_from(g.l);
    let (phi_c, gam) = zoh(&m.a_c(), &inputs, dt)?;
    let k = g.k();
    let gamma_u = gam.view((0, 0), (n, nu)).into_owned();
    let gamma = gam.view((0, nu), (n, ny)).into_owned();
    let phi_e = phi_c - &gamma * &m.ce;
    let phi = &phi_e + &gamma_u * &k;
    Ok(DiscreteController {
        dt,
        phi,
        gamma,
        k,
        phi_e,
        gamma_u,
    })
}

/// The plant with ρ = 0 discretized by zero-order hold at period `dt`.
///
/// # Errors
/// As [`zoh`].
pub(crate) fn discretize_plant(m: &LinearModel, dt: f64) -> Result<DiscretePlant, AnalysisError> {
    let (nr, nu, nw) = (m.n_r(), m.n_u(), m.n_w());
    let mut bw = DMatrix::zeros(nr, nu + nw);
    bw.view_mut((0, 0), (nr, nu)).copy_from(&m.b);
    bw.view_mut((0, nu), (nr, nw)).copy_from(&m.d1);
    let (phi, g) = zoh(&m.a_r, &bw, dt)?;
    Ok(DiscretePlant {
        dt,
        phi,
        gamma_u: g.view((0, 0), (nr, nu)).into_owned(),
        gamma_w: g.view((0, nu), (nr, nw)).into_owned(),
        c: m.ce.view((0, 0), (m.n_y(), nr)).into_owned(),
        d2: m.d2.clone(),
    })
}

/// The state matrix of the sampled loop in (r, x̂): [Φ_p, Γ_u K; Γ C_r, Φ].
pub(crate) fn sampled_loop_a(plant: &DiscretePlant, ctrl: &DiscreteController) -> DMatrix<f64> {
    let (nr, n) = (plant.phi.nrows(), ctrl.phi.nrows());
    let mut a = DMatrix::zeros(nr + n, nr + n);
    a.view_mut((0, 0), (nr, nr)).copy_from(&plant.phi);
    a.view_mut((0, nr), (nr, n))
        .copy_from(&(&plant.gamma_u * &ctrl.k));
    a.view_mut((nr, 0), (n, nr))
        .copy_from(&(&ctrl.gamma * &plant.c));
    a.view_mut((nr, nr), (n, n)).copy_from(&ctrl.phi);
    a
}

/// The sampled loop w → z with state (r, x̂):
///
/// ```text
/// r⁺ = Φ_p r + Γ_u K x̂ + Γ_w w        x̂⁺ = Γ C_r r + Φ x̂ + Γ D₂ w
/// z  = (C₁ + C₂[:, :n_r]) r + (D₁₂ K − C₂) x̂ + D₃ w
/// ```
///
/// # Errors
/// Shape errors.
pub(crate) fn sampled_closed_loop(
    m: &LinearModel,
    plant: &DiscretePlant,
    ctrl: &DiscreteController,
) -> Result<DiscreteStateSpace, AnalysisError> {
    let (nr, n, nw) = (m.n_r(), m.n(), m.n_w());
    let a = sampled_loop_a(plant, ctrl);
    let mut b = DMatrix::zeros(nr + n, nw);
    b.view_mut((0, 0), (nr, nw)).copy_from(&plant.gamma_w);
    b.view_mut((nr, 0), (n, nw))
        .copy_from(&(&ctrl.gamma * &plant.d2));
    let mut c = DMatrix::zeros(m.n_z(), nr + n);
    let c2r = m.c2.view((0, 0), (m.n_z(), nr));
    c.view_mut((0, 0), (m.n_z(), nr)).copy_from(&(&m.c1 + c2r));
    c.view_mut((0, nr), (m.n_z(), n)).copy_from(&(-&m.c2));
    // The effort term reads the held u[k] = K x̂[k] (only with one: see verify::closed_loop).
    if m.has_effort() {
        let d12k = &m.d12 * &ctrl.k;
        let mut c_x = c.view_mut((0, nr), (m.n_z(), n));
        c_x += &d12k;
    }
    DiscreteStateSpace::new(a, b, c, m.d3.clone(), ctrl.dt)
}

/// What the sampled-data re-verification found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampledVerification {
    /// Sample rate (Hz) and period (s).
    pub sample_rate_hz: f64,
    pub dt: f64,
    /// Eigenvalues (re, im) of the sampled loop.
    pub poles: Vec<(f64, f64)>,
    /// Their largest modulus (< 1 − [`SAMPLED_STABILITY_MARGIN`]).
    pub spectral_radius: f64,
    /// ‖T_wz‖∞ of the sampled loop (discrete-time, over the unit circle).
    pub hinf_norm: f64,
    /// Where it peaks (rad/s, in [0, π/T]).
    pub peak_frequency: f64,
    /// The continuous design's γ, for comparison.
    pub continuous_gamma: f64,
    /// |λ|max of the continuous closed loop (rad/s).
    pub continuous_fastest_pole: f64,
    /// Findings that are not failures (e.g. the sampled norm exceeds γ).
    pub warnings: Vec<String>,
}

/// Why the sampled loop is not acceptable.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum SampledError {
    #[error(
        "sample rate too slow: at {rate_hz} Hz the sampled closed loop is unstable (spectral radius \
         {radius:.6} ≥ 1 − {SAMPLED_STABILITY_MARGIN:.0e}); it needs a faster rate: stable at {needed} \
         (fastest continuous closed-loop pole |λ| = {fastest_pole:.4e} rad/s; the rule \
         f ≥ 10·|λ|/(2π) gives {rule_hz:.4e} Hz)"
    )]
    #[diagnostic(
        code(hinfgen::analysis::sample_rate),
        help(
            "raise [codegen] sample_rate_hz to at least the rate named, or bound the gains \
             ([synthesis] max_gain_kr / max_gain_l) so that the closed loop is slower"
        )
    )]
    TooSlow {
        rate_hz: f64,
        radius: f64,
        /// The lowest rate (found by doubling) at which the loop is stable, as text.
        needed: String,
        needed_hz: Option<f64>,
        fastest_pole: f64,
        rule_hz: f64,
    },
    #[error(
        "the sampled loop at {rate_hz} Hz decays too slowly: spectral radius {radius:.9} > \
         e^(−αT) = {bound:.9} for [synthesis] min_decay_rate α = {alpha} (its decay rate \
         −ln(radius)/T is {rate:.6} rad/s)"
    )]
    #[diagnostic(
        code(hinfgen::analysis::sampled_decay),
        help(
            "raise [codegen] sample_rate_hz (the continuous loop meets α; sampling slows it), \
             or lower min_decay_rate"
        )
    )]
    DecayTooSlow {
        rate_hz: f64,
        radius: f64,
        /// e^(−αT).
        bound: f64,
        alpha: f64,
        /// −ln(radius)/T (rad/s).
        rate: f64,
    },
    #[error("sampled-data analysis failed: {0}")]
    #[diagnostic(code(hinfgen::analysis::sampled))]
    Analysis(#[from] AnalysisError),
}

/// Checks the sampled loop's spectral radius against e^(−αT) (slack
/// [`super::verify::DECAY_SLACK`]·max(1, α) on the rate −ln(radius)/T): the discrete image
/// of max Re λ ≤ −α.
///
/// # Errors
/// [`SampledError::DecayTooSlow`] with the numbers.
pub(crate) fn check_sampled_decay(v: &SampledVerification, alpha: f64) -> Result<(), SampledError> {
    if alpha <= 0.0 {
        return Ok(());
    }
    let rate = -v.spectral_radius.ln() / v.dt;
    if rate >= alpha - super::verify::DECAY_SLACK * alpha.max(1.0) {
        return Ok(());
    }
    Err(SampledError::DecayTooSlow {
        rate_hz: v.sample_rate_hz,
        radius: v.spectral_radius,
        bound: (-alpha * v.dt).exp(),
        alpha,
        rate,
    })
}

fn loop_radius(m: &LinearModel, g: DesignGains, dt: f64) -> Result<f64, AnalysisError> {
    let ctrl = discretize_controller(m, g, dt)?;
    let plant = discretize_plant(m, dt)?;
    let cl = sampled_closed_loop(m, &plant, &ctrl)?;
    spectral_radius(cl.a())
}

/// The lowest rate `rate_hz · 2^k` (k = 1..=30) at which the sampled loop is stable.
pub(crate) fn stable_rate_by_doubling(
    m: &LinearModel,
    g: DesignGains,
    rate_hz: f64,
) -> Option<f64> {
    (1..=30)
        .map(|k| rate_hz * f64::powi(2.0, k))
        .find(|&f| loop_radius(m, g, 1.0 / f).is_ok_and(|r| r <= 1.0 - SAMPLED_STABILITY_MARGIN))
}

/// The lowest rate `rate_hz · 2^k` (k = 1..=12) at which the sampled loop is stable and
/// its H∞ norm is within `gamma` (relative slack [`super::verify::GAMMA_SLACK`]).
pub(crate) fn rate_meeting_bound(
    m: &LinearModel,
    g: DesignGains,
    gamma: f64,
    rate_hz: f64,
) -> Option<f64> {
    (1..=12).map(|k| rate_hz * f64::powi(2.0, k)).find(|&f| {
        let dt = 1.0 / f;
        let norm = (|| -> Result<f64, AnalysisError> {
            let ctrl = discretize_controller(m, g, dt)?;
            let plant = discretize_plant(m, dt)?;
            let cl = sampled_closed_loop(m, &plant, &ctrl)?;
            if spectral_radius(cl.a())? > 1.0 - SAMPLED_STABILITY_MARGIN {
                return Ok(f64::INFINITY);
            }
            Ok(hinf_norm_discrete(&cl, &HinfOptions::default())?.norm)
        })();
        norm.is_ok_and(|n| n <= gamma * (1.0 + super::verify::GAMMA_SLACK))
    })
}

/// Re-verifies the design `g` (continuous bound `gamma`) sampled at `rate_hz`.
///
/// # Errors
/// [`SampledError::TooSlow`] naming the rate needed when the sampled loop is not Schur stable;
/// [`SampledError::Analysis`] when a computation fails.
pub fn verify_sampled(
    m: &LinearModel,
    g: DesignGains,
    gamma: f64,
    rate_hz: f64,
) -> Result<(SampledVerification, DiscreteController, DiscretePlant), SampledError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(AnalysisError::InvalidParameter {
            name: "sample_rate_hz".into(),
            reason: format!("must be finite and > 0, got {rate_hz}"),
        }
        .into());
    }
    let dt = 1.0 / rate_hz;
    let ctrl = discretize_controller(m, g, dt)?;
    let plant = discretize_plant(m, dt)?;
    let cl = sampled_closed_loop(m, &plant, &ctrl)?;
    let poles: Vec<Complex<f64>> = eigenvalues(cl.a())?;
    let radius = poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let cont = super::verify::closed_loop(m, g)?;
    let fastest_pole = eigenvalues(cont.a())?
        .iter()
        .map(|p| p.norm())
        .fold(0.0, f64::max);
    if radius > 1.0 - SAMPLED_STABILITY_MARGIN {
        let needed_hz = stable_rate_by_doubling(m, g, rate_hz);
        let needed = match needed_hz {
            Some(f) => format!("{f} Hz (the first doubling of the rate that is)"),
            None => format!("more than {} Hz", rate_hz * f64::powi(2.0, 30)),
        };
        return Err(SampledError::TooSlow {
            rate_hz,
            radius,
            needed,
            needed_hz,
            fastest_pole,
            rule_hz: SAMPLES_PER_POLE * fastest_pole / (2.0 * std::f64::consts::PI),
        });
    }
    let h = hinf_norm_discrete(&cl, &HinfOptions::default())?;
    let mut warnings = Vec::new();
    if h.norm > gamma {
        warnings.push(format!(
            "the sampled loop's H∞ norm {:.6e} exceeds the continuous γ = {gamma:.6e} \
             (by {:.2}%); a faster sample rate brings it closer",
            h.norm,
            100.0 * (h.norm / gamma - 1.0)
        ));
    }
    let v = SampledVerification {
        sample_rate_hz: rate_hz,
        dt,
        poles: poles.iter().map(|p| (p.re, p.im)).collect(),
        spectral_radius: radius,
        hinf_norm: h.norm,
        peak_frequency: h.peak_frequency,
        continuous_gamma: gamma,
        continuous_fastest_pole: fastest_pole,
        warnings,
    };
    Ok((v, ctrl, plant))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scalar plant ṙ = r + u + w, y = r + 0.1 w, no static state.
    fn toy(kr: f64, l: f64) -> (LinearModel, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let m = LinearModel {
            a_r: DMatrix::from_element(1, 1, 1.0),
            a_rho: DMatrix::zeros(1, 0),
            b: DMatrix::from_element(1, 1, 1.0),
            d1: DMatrix::from_element(1, 1, 1.0),
            ce: DMatrix::from_element(1, 1, 1.0),
            d2: DMatrix::from_element(1, 1, 0.1),
            c1: DMatrix::from_element(1, 1, 1.0),
            c2: DMatrix::from_element(1, 1, 1.0),
            d3: DMatrix::zeros(1, 1),
            d12: DMatrix::zeros(1, 1),
            k_rho_null: None,
        };
        let k_r = DMatrix::from_element(1, 1, kr);
        let k_rho = DMatrix::zeros(1, 0);
        let l = DMatrix::from_element(1, 1, l);
        (m, k_r, k_rho, l)
    }

    #[test]
    fn slow_design_is_stable_and_close_to_continuous() {
        let (m, k_r, k_rho, l) = toy(-3.0, 4.0);
        let g = DesignGains {
            k_r: &k_r,
            k_rho: &k_rho,
            l: &l,
        };
        let (v, ctrl, _) = verify_sampled(&m, g, 10.0, 1000.0).expect("stable");
        assert!(v.spectral_radius < 1.0);
        // The plant's sampled model: Φ_c = e^{T}, Γ_u = (e^{T} − 1)·B, Γ = (e^{T} − 1)·L;
        // Φ_e = Φ_c − Γ C E and Φ = Φ_e + Γ_u K = e^{T} − (4 + 3)(e^{T} − 1).
        let et = 1e-3f64.exp();
        assert!((ctrl.gamma_u[(0, 0)] - (et - 1.0)).abs() < 1e-15);
        assert!((ctrl.gamma[(0, 0)] - 4.0 * (et - 1.0)).abs() < 1e-15);
        assert!((ctrl.phi_e[(0, 0)] - (et - 4.0 * (et - 1.0))).abs() < 1e-14);
        assert!((ctrl.phi[(0, 0)] - (et - 7.0 * (et - 1.0))).abs() < 1e-14);
        // The loop's peak is at ω = 0, where the held-input discretization is exact.
        let cont = crate::analysis::hinf_norm(
            &super::super::verify::closed_loop(&m, g).unwrap(),
            &HinfOptions::default(),
        )
        .unwrap()
        .norm;
        assert!(
            (v.hinf_norm / cont - 1.0).abs() < 1e-9,
            "{} vs {cont}",
            v.hinf_norm
        );
    }

    #[test]
    fn sampled_decay_is_the_discrete_image_of_alpha() {
        // ṙ = r + u + w with K_r = −3, L = 4: both continuous poles at −2 and −3.
        let (m, k_r, k_rho, l) = toy(-3.0, 4.0);
        let g = DesignGains {
            k_r: &k_r,
            k_rho: &k_rho,
            l: &l,
        };
        let (v, _, _) = verify_sampled(&m, g, 10.0, 1000.0).expect("stable");
        // Sampled poles e^(−2T) and (with the predictor) 1 − 4(e^T − 1) + … ≈ e^(−3T).
        let rate = -v.spectral_radius.ln() / v.dt;
        assert!((rate - 2.0).abs() < 1e-2, "{rate}");
        assert!(check_sampled_decay(&v, 1.9).is_ok());
        assert!(check_sampled_decay(&v, 0.0).is_ok());
        let err = check_sampled_decay(&v, 2.5).expect_err("slower than 2.5");
        assert!(matches!(err, SampledError::DecayTooSlow { .. }));
        assert!(err.to_string().contains("decays too slowly"), "{err}");
    }

    #[test]
    fn fast_design_at_slow_rate_names_the_rate_needed() {
        let (m, k_r, k_rho, l) = toy(-3000.0, 4000.0);
        let g = DesignGains {
            k_r: &k_r,
            k_rho: &k_rho,
            l: &l,
        };
        let err = verify_sampled(&m, g, 10.0, 100.0).expect_err("too slow");
        match &err {
            SampledError::TooSlow {
                needed_hz, rule_hz, ..
            } => {
                let f = needed_hz.expect("found by doubling");
                assert!(f > 100.0);
                assert!(*rule_hz > 1000.0);
                // And at that rate it is indeed stable.
                assert!(verify_sampled(&m, g, 10.0, f).is_ok());
            }
            other => panic!("unexpected {other:?}"),
        }
        assert!(err.to_string().contains("sample rate too slow"));
    }
}
