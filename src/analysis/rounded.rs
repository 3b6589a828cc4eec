//! The controller as an f32 crate runs it: the sampled loop with every matrix of the
//! generated step rounded to single precision.
//!
//! An f32 crate stores each constant as the f32 nearest to the design's f64 value, so the
//! loop it closes is not the loop [`super::sampled`] verified. This module re-verifies the
//! loop with the rounded matrices, exactly as the step uses them (K, and Φ, Γ; or, when the
//! torque is clamped, Φ_e, Γ_u, Γ with Φ = Φ_e + Γ_u K formed from the rounded factors):
//! spectral radius, decay rate and H∞ norm. The arithmetic's own rounding (a relative
//! 2⁻²⁴ per operation) is noise on top of this loop; the generated replay test bounds its
//! effect sample by sample (`codegen::rounding`).
//!
//! Why it can matter: at a fast rate Φ ≈ I + A T, and f32 keeps only ~7 digits of the
//! entries near 1, so a loop whose slowest sampled pole sits within ~1e-6 of the unit circle
//! can lose its stability margin to rounding alone.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::eig::spectral_radius;
use super::sampled::SAMPLED_STABILITY_MARGIN;
use super::sampled::{sampled_closed_loop, DiscreteController, DiscretePlant, SampledVerification};
use super::verify::{DECAY_SLACK, GAMMA_SLACK};
use super::{hinf_norm_discrete, AnalysisError, HinfOptions, LinearModel};

/// The unit round-off of IEEE single precision, 2⁻²⁴.
pub const F32_UNIT_ROUNDOFF: f64 = 5.960_464_477_539_063e-8;

/// `x` rounded to the nearest f32 (ties to even), as an f64.
pub fn round_f32(x: f64) -> f64 {
    f64::from(x as f32)
}

fn round_matrix(m: &DMatrix<f64>) -> DMatrix<f64> {
    m.map(round_f32)
}

/// The matrices of the generated step, by the name of their constant in the crate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum StepMatrix {
    GainK,
    ObserverPhi,
    ObserverPhiE,
    ObserverGammaU,
    ObserverGamma,
}

impl StepMatrix {
    fn name(self) -> &'static str {
        match self {
            StepMatrix::GainK => "GAIN_K",
            StepMatrix::ObserverPhi => "OBSERVER_PHI",
            StepMatrix::ObserverPhiE => "OBSERVER_PHI_E",
            StepMatrix::ObserverGammaU => "OBSERVER_GAMMA_U",
            StepMatrix::ObserverGamma => "OBSERVER_GAMMA",
        }
    }

    /// This matrix of `c`.
    fn of(self, c: &DiscreteController) -> &DMatrix<f64> {
        match self {
            StepMatrix::GainK => &c.k,
            StepMatrix::ObserverPhi => &c.phi,
            StepMatrix::ObserverPhiE => &c.phi_e,
            StepMatrix::ObserverGammaU => &c.gamma_u,
            StepMatrix::ObserverGamma => &c.gamma,
        }
    }

    /// The matrices the step reads: the clamping step feeds the applied torque back.
    fn used(clamps: bool) -> &'static [StepMatrix] {
        if clamps {
            &[
                StepMatrix::GainK,
                StepMatrix::ObserverPhiE,
                StepMatrix::ObserverGammaU,
                StepMatrix::ObserverGamma,
            ]
        } else {
            &[
                StepMatrix::GainK,
                StepMatrix::ObserverPhi,
                StepMatrix::ObserverGamma,
            ]
        }
    }
}

/// The controller whose matrices in `which` are rounded to f32, the others exact; its Φ is
/// the one the step applies (formed from the rounded Φ_e, Γ_u and K when it clamps).
fn rounded_controller(
    c: &DiscreteController,
    clamps: bool,
    which: &[StepMatrix],
) -> DiscreteController {
    let pick = |m: StepMatrix| {
        if which.contains(&m) {
            round_matrix(m.of(c))
        } else {
            m.of(c).clone()
        }
    };
    let k = pick(StepMatrix::GainK);
    let gamma = pick(StepMatrix::ObserverGamma);
    let phi_e = pick(StepMatrix::ObserverPhiE);
    let gamma_u = pick(StepMatrix::ObserverGammaU);
    let phi = if clamps {
        &phi_e + &gamma_u * &k
    } else {
        pick(StepMatrix::ObserverPhi)
    };
    DiscreteController {
        dt: c.dt,
        phi,
        gamma,
        k,
        phi_e,
        gamma_u,
    }
}

/// The sampled loop with the f32 controller: what `figures.f32` of `design.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoundedVerification {
    /// The unit round-off the matrices were rounded with (2⁻²⁴).
    pub unit_roundoff: f64,
    /// The largest relative change rounding made to an entry of the step's matrices.
    pub largest_entry_change: f64,
    /// Spectral radius of the rounded loop, and its decay rate −ln(radius)/T (rad/s).
    pub spectral_radius: f64,
    pub decay_rate: f64,
    /// ‖T_wz‖∞ of the rounded loop (`None` when it is not Schur stable).
    pub hinf_norm: Option<f64>,
    /// The same three figures of the f64 loop minus the rounded one's (what rounding cost:
    /// radius up, decay rate down, norm up are losses).
    pub radius_change: f64,
    pub decay_rate_change: f64,
    pub hinf_norm_change: Option<f64>,
    /// Whether the rounded loop keeps what the f64 one was accepted with: Schur stable, the
    /// decay rate `min_decay_rate` asks, and the sampled H∞ norm within γ (or within the f64
    /// loop's own norm when the excess was allowed).
    pub holds: bool,
    /// Why not, naming the matrix whose rounding alone costs the most (empty when it holds).
    pub finding: String,
}

/// Re-verifies the sampled loop of `plant` and `ctrl` (verified as `v`) with the step's
/// matrices rounded to f32. `alpha` is the decay rate asked (0: none), `bound` the H∞ bound
/// the f64 loop was accepted with (`None` when its excess over γ was allowed: then the
/// rounded norm is reported, not bounded).
///
/// # Errors
/// When an eigenvalue or norm computation fails.
pub fn verify_rounded(
    m: &LinearModel,
    plant: &DiscretePlant,
    ctrl: &DiscreteController,
    v: &SampledVerification,
    clamps: bool,
    alpha: f64,
    bound: Option<f64>,
) -> Result<RoundedVerification, AnalysisError> {
    let used = StepMatrix::used(clamps);
    let figures = |which: &[StepMatrix]| -> Result<(f64, Option<f64>), AnalysisError> {
        let c = rounded_controller(ctrl, clamps, which);
        let cl = sampled_closed_loop(m, plant, &c)?;
        let radius = spectral_radius(cl.a())?;
        let norm = if radius < 1.0 - SAMPLED_STABILITY_MARGIN {
            Some(hinf_norm_discrete(&cl, &HinfOptions::default())?.norm)
        } else {
            None
        };
        Ok((radius, norm))
    };
    let (radius, norm) = figures(used)?;
    let dt = v.dt;
    let decay = -radius.ln() / dt;
    let decay_f64 = -v.spectral_radius.ln() / dt;
    let stable = norm.is_some();
    let decays = alpha <= 0.0 || decay >= alpha - DECAY_SLACK * alpha.max(1.0);
    let within = norm.is_some_and(|n| bound.is_none_or(|b| n <= b * (1.0 + GAMMA_SLACK)));
    let holds = stable && decays && within;
    let finding = if holds {
        String::new()
    } else {
        // The matrix whose rounding alone moves the broken figure most.
        let mut worst = (used[0], f64::NEG_INFINITY);
        for &s in used {
            let (r, n) = figures(&[s])?;
            let cost = if !stable || !decays {
                r - v.spectral_radius
            } else {
                n.map_or(f64::INFINITY, |n| n - v.hinf_norm)
            };
            if cost > worst.1 {
                worst = (s, cost);
            }
        }
        let what = if !stable {
            format!(
                "the loop is not Schur stable: spectral radius {radius:.9} (f64: {:.9})",
                v.spectral_radius
            )
        } else if !decays {
            format!(
                "the decay rate falls to {decay:.6} rad/s (f64: {decay_f64:.6}) below min_decay_rate = {alpha}"
            )
        } else {
            format!(
                "the sampled H∞ norm rises to {:.6e} (f64: {:.6e}) above the bound γ = {:.6e}",
                norm.unwrap_or(f64::INFINITY),
                v.hinf_norm,
                bound.unwrap_or(f64::INFINITY)
            )
        };
        format!(
            "with its matrices rounded to f32 {what}; rounding {} alone costs the most",
            worst.0.name()
        )
    };
    let largest_entry_change = used
        .iter()
        .map(|&s| {
            s.of(ctrl)
                .iter()
                .filter(|e| **e != 0.0)
                .map(|e| ((round_f32(*e) - e) / e).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    Ok(RoundedVerification {
        unit_roundoff: F32_UNIT_ROUNDOFF,
        largest_entry_change,
        spectral_radius: radius,
        decay_rate: decay,
        hinf_norm: norm,
        radius_change: radius - v.spectral_radius,
        decay_rate_change: decay - decay_f64,
        hinf_norm_change: norm.map(|n| n - v.hinf_norm),
        holds,
        finding,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_is_to_the_nearest_single() {
        assert_eq!(round_f32(1.0), 1.0);
        assert_eq!(round_f32(0.1), f64::from(0.1_f32));
        // 1 + 2⁻²⁴ is a tie between 1 and 1 + 2⁻²³: to even, 1.
        assert_eq!(round_f32(1.0 + F32_UNIT_ROUNDOFF), 1.0);
        let x = 1.0 + 3.0 * F32_UNIT_ROUNDOFF;
        assert_eq!(round_f32(x), 1.0 + 4.0 * F32_UNIT_ROUNDOFF);
        assert_eq!(F32_UNIT_ROUNDOFF, f64::from(f32::EPSILON) / 2.0);
    }

    /// A scalar loop r⁺ = φ r + γu u, u = k x̂, with an observer on r: the clamping form's
    /// Φ is formed from the rounded factors, the plain form's is rounded itself.
    #[test]
    fn the_step_matrices_are_rounded_as_the_step_uses_them() {
        let c = DiscreteController {
            dt: 1e-3,
            phi: DMatrix::from_element(1, 1, 0.1 + 0.2),
            gamma: DMatrix::from_element(1, 1, 1.0 / 3.0),
            k: DMatrix::from_element(1, 1, -2.0 / 3.0),
            phi_e: DMatrix::from_element(1, 1, 0.7),
            gamma_u: DMatrix::from_element(1, 1, 0.1),
        };
        let plain = rounded_controller(&c, false, StepMatrix::used(false));
        assert_eq!(plain.phi[(0, 0)], round_f32(0.1 + 0.2));
        assert_eq!(plain.k[(0, 0)], round_f32(-2.0 / 3.0));
        // Φ_e and Γ_u are not read by the plain step.
        assert_eq!(plain.phi_e[(0, 0)], 0.7);
        let clamped = rounded_controller(&c, true, StepMatrix::used(true));
        let want = round_f32(0.7) + round_f32(0.1) * round_f32(-2.0 / 3.0);
        assert_eq!(clamped.phi[(0, 0)], want);
        let none = rounded_controller(&c, true, &[]);
        assert_eq!(
            none,
            DiscreteController {
                phi: DMatrix::from_element(1, 1, 0.7 + 0.1 * (-2.0 / 3.0)),
                ..c.clone()
            }
        );
    }

    /// ṙ = −a r + u + w, y = r, K_r = k, L = l, sampled at 1 kHz.
    fn scalar_loop(
        a: f64,
        k: f64,
        l: f64,
    ) -> (
        LinearModel,
        DiscreteController,
        DiscretePlant,
        SampledVerification,
    ) {
        let one = |x: f64| DMatrix::from_element(1, 1, x);
        let m = LinearModel {
            a_r: one(-a),
            a_rho: DMatrix::zeros(1, 0),
            b: one(1.0),
            d1: one(1.0),
            ce: one(1.0),
            d2: one(0.0),
            c1: one(1.0),
            c2: one(0.0),
            d3: one(0.0),
            d12: one(0.0),
            k_rho_null: None,
        };
        let (k_r, k_rho, l) = (one(k), DMatrix::zeros(1, 0), one(l));
        let g = super::super::verify::DesignGains {
            k_r: &k_r,
            k_rho: &k_rho,
            l: &l,
        };
        let (v, c, p) = super::super::sampled::verify_sampled(&m, g, 1e3, 1000.0).expect("stable");
        (m, c, p, v)
    }

    #[test]
    fn a_well_damped_loop_keeps_its_figures() {
        let (m, c, p, v) = scalar_loop(1.0, -3.0, 4.0);
        for clamps in [false, true] {
            let r = verify_rounded(&m, &p, &c, &v, clamps, 0.5, Some(1e3)).expect("computes");
            assert!(r.holds, "{r:?}");
            assert!(r.finding.is_empty());
            assert!(r.largest_entry_change <= F32_UNIT_ROUNDOFF);
            // Rounding moves the pole by about u·|Φ|, nothing like the margin.
            assert!(r.radius_change.abs() < 1e-6, "{r:?}");
            let n = r.hinf_norm.expect("stable");
            assert!(
                (n / v.hinf_norm - 1.0).abs() < 1e-5,
                "{n} vs {}",
                v.hinf_norm
            );
        }
    }

    #[test]
    fn a_pole_within_the_f32_spacing_of_one_is_lost_and_named() {
        // The observer pole e^(−(a + l)T) with (a + l) T = 1e-8: below f32's spacing under 1
        // (6e-8), so its Φ entry rounds to 1.
        let (m, c, p, v) = scalar_loop(1e-5, 0.0, 0.0);
        assert!(v.spectral_radius < 1.0 - SAMPLED_STABILITY_MARGIN);
        let r = verify_rounded(&m, &p, &c, &v, false, 0.0, None).expect("computes");
        assert!(!r.holds);
        assert!(r.hinf_norm.is_none());
        assert!(r.spectral_radius >= 1.0 - SAMPLED_STABILITY_MARGIN, "{r:?}");
        assert!(r.finding.contains("not Schur stable"), "{}", r.finding);
        assert!(r.finding.contains("OBSERVER_PHI "), "{}", r.finding);
        // Clamping: Φ_e is what is rounded.
        let r = verify_rounded(&m, &p, &c, &v, true, 0.0, None).expect("computes");
        assert!(
            !r.holds && r.finding.contains("OBSERVER_PHI_E"),
            "{}",
            r.finding
        );
    }

    #[test]
    fn a_norm_at_its_bound_is_lost_to_rounding_and_the_bound_is_named() {
        let (m, c, p, v) = scalar_loop(1.0, -3.0, 4.0);
        // The f64 loop exactly at the bound: rounding's few 1e-7 of the norm break it
        // (direction depends on the entries; here it rises).
        let r = verify_rounded(&m, &p, &c, &v, false, 0.0, Some(v.hinf_norm)).expect("computes");
        let change = r.hinf_norm_change.expect("stable");
        assert_eq!(r.holds, change <= v.hinf_norm * GAMMA_SLACK, "{r:?}");
        if !r.holds {
            assert!(r.finding.contains("above the bound γ"), "{}", r.finding);
        }
    }
}
