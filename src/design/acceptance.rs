//! When a solve becomes the design: a `Solved` candidate, or an `AlmostSolved` one whose
//! closed loop confirms its bound; then, in the search's order, the first candidate that
//! passes independent verification and whose γ is reproducible (the others before it are
//! [`Rejected`], with the numbers); then its re-verification sampled at the crate's rate.

use rayon::prelude::*;
use serde::Serialize;

use crate::analysis::rounded::verify_rounded;
use crate::analysis::sampled::{
    check_sampled_decay, rate_meeting_bound, verify_sampled, SampledError,
};
use crate::analysis::verify::{
    verify_with_decay, DesignGains, Verification, VerificationFailure, GAMMA_SLACK,
};
use crate::analysis::LinearModel;
use crate::spec::Scalar;
use crate::synthesis::search::SearchResult;
use crate::synthesis::{solve, Gains, SolveOptions, SolveOutcome, SolveStatus};

use super::error::DesignError;
use super::options::DesignOptions;
use super::{design_gains, SampledDesign};

/// Relative change of ε used to check that a candidate's γ is reproducible.
pub const REPRODUCIBILITY_STEP: f64 = 1e-8;
/// Largest relative change of γ accepted for that change of ε (0.1 %).
pub const REPRODUCIBILITY_TOLERANCE: f64 = 1e-3;

/// A candidate with a smaller γ than the chosen one that was not taken.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Rejected {
    /// Its ε.
    pub epsilon: f64,
    /// Why.
    pub reason: Rejection,
}

/// Why a candidate was not taken.
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
pub enum Rejection {
    /// Independent verification failed.
    #[error(transparent)]
    Verification(VerificationFailure),
    /// Independent verification returned no reason (it always should).
    #[error("verification failed without a reason")]
    Unknown,
    /// γ moved by more than [`REPRODUCIBILITY_TOLERANCE`] for a relative change of ε of
    /// [`REPRODUCIBILITY_STEP`].
    #[error("γ is not reproducible there: it moves by {:.3} % when ε moves by a relative {step:e}", drift * 100.0)]
    NotReproducible {
        /// |Δγ|/γ.
        drift: f64,
        /// The relative change of ε tried.
        step: f64,
    },
}

/// The γ a solve offers as a candidate, if any: a `Solved` one's, or an `AlmostSolved`
/// one's when the closed loop confirms its bound (an inaccurate solve counts only then).
pub(super) fn accepted_gamma(
    m: &LinearModel,
    out: &SolveOutcome,
    opts: &SolveOptions,
) -> Option<f64> {
    match (out.status, &out.gains, out.gamma) {
        (SolveStatus::Solved, Some(_), Some(g)) => Some(g),
        (SolveStatus::AlmostSolved, Some(gains), Some(g)) => {
            let v = verify_with_decay(m, design_gains(gains), g, opts.decay_rate);
            v.passed.then_some(g)
        }
        _ => None,
    }
}

/// The candidate taken: its solve, gains, γ and verification.
pub(super) struct Chosen<'r> {
    pub(super) outcome: &'r SolveOutcome,
    pub(super) gains: &'r Gains,
    pub(super) gamma: f64,
    pub(super) verification: Verification,
}

/// The first of the search's candidates that passes independent verification and whose
/// γ is reproducible, and the candidates before it that did not (with why).
pub(super) fn choose<'r>(
    m: &LinearModel,
    result: &'r SearchResult,
    opts: &SolveOptions,
) -> (Option<Chosen<'r>>, Vec<Rejected>) {
    let mut rejected = Vec::new();
    let candidates: Vec<(&SolveOutcome, &Gains, f64)> = result
        .candidates
        .iter()
        .filter_map(|c| Some((c, c.gains.as_ref()?, c.gamma?)))
        .collect();
    // A γ that moves when ε moves by a relative 1e-8 is a point where the interior point
    // method stopped early, not a property of the design problem: the next candidate is
    // taken instead. The re-solves of two candidates run at once (the verdicts are read in
    // order, so the design is the one a serial pass picks; on a hard robot most candidates
    // are rejected and this halves the wall time of the pass).
    let again = |c: &SolveOutcome| solve(m, c.epsilon * (1.0 + REPRODUCIBILITY_STEP), opts).gamma;
    for pair in candidates.chunks(2) {
        let verified: Vec<_> = pair
            .iter()
            .map(|&(c, gains, g)| {
                (
                    c,
                    gains,
                    g,
                    verify_with_decay(m, design_gains(gains), g, opts.decay_rate),
                )
            })
            .collect();
        // per candidate: None when verification rejected it, else the re-solve's γ
        let resolved: Vec<Option<Option<f64>>> = verified
            .par_iter()
            .map(|(c, .., v)| v.passed.then(|| again(c)))
            .collect();
        for ((cand, gains, g, v), resolved) in verified.into_iter().zip(resolved) {
            let Some(regamma) = resolved else {
                rejected.push(Rejected {
                    epsilon: cand.epsilon,
                    reason: v
                        .failure
                        .map_or(Rejection::Unknown, Rejection::Verification),
                });
                continue;
            };
            let drift = regamma.map_or(f64::INFINITY, |a| (a - g).abs() / g);
            if drift > REPRODUCIBILITY_TOLERANCE {
                rejected.push(Rejected {
                    epsilon: cand.epsilon,
                    reason: Rejection::NotReproducible {
                        drift,
                        step: REPRODUCIBILITY_STEP,
                    },
                });
                continue;
            }
            let chosen = Chosen {
                outcome: cand,
                gains,
                gamma: g,
                verification: v,
            };
            return (Some(chosen), rejected);
        }
    }
    (None, rejected)
}

/// When a decay rate is asked, the two limits meet: α needs fast gains, the rate needs
/// slow ones, and the gain bounds set between them; says so, with the settings in force.
fn meeting_limits(opts: &DesignOptions) -> String {
    let alpha = opts.solve.decay_rate;
    if alpha <= 0.0 {
        return String::new();
    }
    let bounds = match (opts.solve.max_gain_kr, opts.solve.max_gain_l) {
        (Some(k), Some(l)) => format!("max_gain_kr = {k}, max_gain_l = {l}"),
        (Some(k), None) => format!("max_gain_kr = {k}"),
        (None, Some(l)) => format!("max_gain_l = {l}"),
        (None, None) => "no gain bounds".to_string(),
    };
    format!(
        ". Two limits meet here: min_decay_rate = {alpha} needs gains fast enough for every pole at \
         Re λ ≤ −{alpha}, and {} Hz needs them slow; with {bounds} these gains break γ sampled, so \
         tighter bounds make α = {alpha} infeasible unless min_decay_rate is lowered with them (a lower \
         α and the bounds together, or the faster rate, are the ways out)",
        opts.sample_rate_hz
    )
}

/// Re-verifies the chosen gains sampled at the crate's rate: an unstable sampled loop is
/// an error naming the rate needed; a sampled norm above γ is one too, unless
/// `allow_sampled_excess` (then the finding stays in the verification's warnings).
pub(super) fn sampled_design(
    m: &LinearModel,
    g: DesignGains,
    gamma: f64,
    opts: &DesignOptions,
    clamps: bool,
) -> Result<SampledDesign, DesignError> {
    let (verification, controller, plant) = verify_sampled(m, g, gamma, opts.sample_rate_hz)?;
    check_sampled_decay(&verification, opts.solve.decay_rate)?;
    if verification.hinf_norm > gamma * (1.0 + GAMMA_SLACK) && !opts.allow_sampled_excess {
        // a probe of what would do: a verdict-only design (the tuner's candidates, the
        // baseline) skips its up to twelve re-verifications
        let rate_needed_hz = opts
            .diagnose_failures
            .then(|| rate_meeting_bound(m, g, gamma, opts.sample_rate_hz))
            .flatten();
        let faster = match rate_needed_hz {
            Some(f) => format!(
                "raise [codegen] sample_rate_hz to {f} Hz (the first doubling that holds γ)"
            ),
            None => "raise [codegen] sample_rate_hz".to_string(),
        };
        return Err(DesignError::SampledBoundExceeded {
            rate_hz: opts.sample_rate_hz,
            norm: verification.hinf_norm,
            gamma,
            fastest_pole: verification.continuous_fastest_pole,
            rate_needed_hz,
            help: format!(
                "{faster}, or slow the closed loop by bounding the gains ([synthesis] max_gain_kr / max_gain_l){}; \
                 {} ships it anyway, with the sampled norm stated",
                meeting_limits(opts),
                crate::lever::Lever::AllowSampledExcess
            ),
        });
    }
    // The f64 loop was accepted within γ, unless its excess was allowed (then it states its
    // own norm, and so does the rounded loop).
    let bound = (verification.hinf_norm <= gamma * (1.0 + GAMMA_SLACK)).then_some(gamma);
    let rounded = verify_rounded(
        m,
        &plant,
        &controller,
        &verification,
        clamps,
        opts.solve.decay_rate,
        bound,
    )
    .map_err(SampledError::from)?;
    if opts.scalar == Scalar::F32 && !rounded.holds {
        return Err(DesignError::RoundingBreaks {
            finding: rounded.finding.clone(),
            rate_hz: opts.sample_rate_hz,
        });
    }
    Ok(SampledDesign {
        verification,
        controller,
        plant,
        rounded,
    })
}
