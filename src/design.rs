//! The design pipeline: linearize → structural checks → ε search on Theorem 1 →
//! independent verification. Only a verified candidate becomes a [`Design`].

use std::collections::BTreeMap;

use serde::Serialize;

use crate::analysis::sampled::{
    check_sampled_decay, rate_meeting_bound, verify_sampled, DiscreteController, DiscretePlant,
    SampledError, SampledVerification,
};
use crate::analysis::verify::{
    verify_with_decay, DesignGains, Verification, VerificationFailure, GAMMA_SLACK,
};
use crate::linearize::{self, Linearization, LinearizeError, LinearizeOptions};
use crate::model::Model;
use crate::spec::CheckedSpec;
use crate::synthesis::search::{search, SearchOptions, SearchResult};
use crate::synthesis::{solve, SolveOptions, SolveOutcome, SolveStatus};
use rayon::prelude::*;

mod decay_limit;

/// Relative change of ε used to check that a candidate's γ is reproducible.
pub const REPRODUCIBILITY_STEP: f64 = 1e-8;
/// Largest relative change of γ accepted for that change of ε (0.1 %).
pub const REPRODUCIBILITY_TOLERANCE: f64 = 1e-3;

/// Everything that steers a design; defaults come from the spec's `[synthesis]` and
/// `[codegen]`.
#[derive(Debug, Clone)]
pub struct DesignOptions {
    pub linearize: LinearizeOptions,
    pub solve: SolveOptions,
    pub search: SearchOptions,
    /// The rate the controller runs at (Hz): the design is re-verified sampled at it.
    pub sample_rate_hz: f64,
    /// Accept a design whose sampled loop exceeds the certified γ (still stable): the
    /// CLI's `--allow-sampled-excess`. Off by default: the bound the crate states must hold
    /// for the crate as it runs.
    pub allow_sampled_excess: bool,
}

impl Default for DesignOptions {
    fn default() -> Self {
        DesignOptions {
            linearize: LinearizeOptions::default(),
            solve: SolveOptions::default(),
            search: SearchOptions::default(),
            sample_rate_hz: crate::spec::DEFAULT_SAMPLE_RATE_HZ,
            allow_sampled_excess: false,
        }
    }
}

impl DesignOptions {
    /// The spec's choices (search kind, κ step, ε range, gain bounds, margin).
    pub fn from_spec(spec: &CheckedSpec) -> DesignOptions {
        let s = &spec.spec.synthesis;
        let mut solve = SolveOptions {
            max_gain_kr: s.max_gain_kr,
            max_gain_l: s.max_gain_l,
            ..Default::default()
        };
        if let Some(m) = s.margin {
            solve.margin = m;
        }
        solve.decay_rate = s.min_decay_rate;
        DesignOptions {
            linearize: LinearizeOptions::default(),
            solve,
            search: SearchOptions {
                kind: s.search,
                kappa_step: s.kappa_step,
                epsilon_range: (s.epsilon[0], s.epsilon[1]),
                ..Default::default()
            },
            sample_rate_hz: spec.spec.codegen.sample_rate_hz,
            allow_sampled_excess: false,
        }
    }
}

/// A verified design.
#[derive(Debug, Clone)]
pub struct Design {
    pub linearization: Linearization,
    pub search: SearchResult,
    /// The chosen solve.
    pub chosen: SolveOutcome,
    /// Its gains.
    pub gains: crate::synthesis::Gains,
    pub verification: Verification,
    /// The controller as the crate runs it (sampled, zero-order hold) and its
    /// re-verification at the crate's rate.
    pub sampled: SampledDesign,
    /// Candidates with a smaller γ that were not taken, in the order tried.
    pub rejected: Vec<Rejected>,
}

/// The design sampled at the crate's rate.
#[derive(Debug, Clone)]
pub struct SampledDesign {
    /// Spectral radius, discrete H∞ norm and poles of the sampled loop.
    pub verification: SampledVerification,
    /// The discrete observer and gain the crate runs.
    pub controller: DiscreteController,
    /// The plant's exact sampled model (for the replayed trajectory).
    pub plant: DiscretePlant,
}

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

/// Why no design came out; every message carries the numbers and what to change.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum DesignError {
    #[error(transparent)]
    #[diagnostic(transparent)]
    Linearize(#[from] LinearizeError),
    #[error(transparent)]
    #[diagnostic(transparent)]
    IllPosed(Box<IllPosed>),
    #[error(transparent)]
    #[diagnostic(transparent)]
    NoSolution(Box<NoSolution>),
    #[error(transparent)]
    #[diagnostic(transparent)]
    DecayRateInfeasible(Box<DecayRateInfeasible>),
    #[error("every candidate failed independent verification; best: {reason}{physical}")]
    #[diagnostic(
        code(hinfgen::synthesis::verification_failed),
        help("tighten the solver (smaller [synthesis] margin is not it: raise it, e.g. margin = 1e-6) or bound the gains")
    )]
    VerificationFailed {
        reason: String,
        /// The physical cause when one is found ([`weak_control_note`]), else empty.
        physical: String,
    },
    #[error(
        "the ε grid would take {solves} solves (κ step {step:e} over ε in [{lo:.1e}, {hi:.1e}]); \
         more than the {max} a design may run"
    )]
    #[diagnostic(
        code(hinfgen::synthesis::grid_too_large),
        help("raise [synthesis] kappa_step (0.001 is the paper's: {paper} solves here), narrow `epsilon`, or use search = \"auto\" (about 11 solves, same best γ on the shipped robots)")
    )]
    GridTooLarge {
        solves: usize,
        step: f64,
        lo: f64,
        hi: f64,
        max: usize,
        paper: usize,
    },
    #[error(transparent)]
    #[diagnostic(transparent)]
    Sampled(#[from] SampledError),
    #[error(
        "the controller as it runs, sampled at {rate_hz} Hz, breaks the certified bound: its H∞ norm \
         {norm:.4e} is {:.2} % above γ = {gamma:.4e} (fastest closed-loop pole |λ| = {fastest_pole:.4e} rad/s)",
        100.0 * (norm / gamma - 1.0)
    )]
    #[diagnostic(code(hinfgen::design::sampled_bound), help("{help}"))]
    SampledBoundExceeded {
        rate_hz: f64,
        norm: f64,
        gamma: f64,
        fastest_pole: f64,
        /// The first doubling of the rate at which the sampled norm is within γ, if any.
        rate_needed_hz: Option<f64>,
        help: String,
    },
}

/// The structural checks failed: nothing an SDP could fix (boxed in [`DesignError`]: it
/// carries the spec's text for its label).
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[error("the design problem is ill posed before any SDP: {findings}")]
#[diagnostic(code(hinfgen::synthesis::ill_posed), help("{help}"))]
pub struct IllPosed {
    pub findings: String,
    pub help: String,
    /// The spec, so the diagnostic points at the part to change.
    #[source_code]
    pub src: crate::spec::SpecSource,
    /// `actuated` (not stabilizable), the last `[[sensor]]` (not detectable) or `gravity`
    /// (a scale that swamps the checks).
    #[label("{label}")]
    pub at: Option<miette::SourceSpan>,
    pub label: String,
}

/// No ε gave a design with every pole at Re λ ≤ −α.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[error(
    "no ε in [{lo:.1e}, {hi:.1e}] gave a design with every closed-loop pole at Re λ ≤ −{alpha} \
     ([synthesis] min_decay_rate; {solves} solves: {statuses}); {limit}"
)]
#[diagnostic(code(hinfgen::synthesis::decay_rate), help("{help}"))]
pub struct DecayRateInfeasible {
    pub alpha: f64,
    pub lo: f64,
    pub hi: f64,
    pub solves: usize,
    pub statuses: String,
    /// The largest α found feasible, if any (see `design/decay_limit.rs`).
    pub largest_feasible: Option<f64>,
    /// What the probe found, as text.
    pub limit: String,
    pub help: String,
}

/// No ε gave an accepted solve.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[error(
    "no ε in [{lo:.1e}, {hi:.1e}] gave a solution Theorem 1 accepts ({solves} solves: {statuses})"
)]
#[diagnostic(code(hinfgen::synthesis::no_solution), help("{help}"))]
pub struct NoSolution {
    pub lo: f64,
    pub hi: f64,
    pub solves: usize,
    pub statuses: String,
    pub help: String,
    #[source_code]
    pub src: crate::spec::SpecSource,
    /// The `[synthesis]` table, when the spec has one.
    #[label("these bounds and this range")]
    pub at: Option<miette::SourceSpan>,
}

fn statuses_text(s: &SearchResult) -> String {
    s.statuses_by_name()
        .iter()
        .map(|(k, v)| format!("{v}× {k}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Controllability margins σ_min[A_r − λI, B]/σ₁ below this make Theorem 1's solves
/// ill-conditioned: on the shipped robots the smallest is above 1e-2 (bolt on flat feet
/// 0.012), on bolt balancing on two point feet 2e-4.
pub const WEAK_CONTROL_MARGIN: f64 = 1e-3;

/// When an unstable mode is barely controllable (PBH margin below
/// [`WEAK_CONTROL_MARGIN`]): a sentence naming it, its motion (the eigenvector's position
/// part) and the margin, beginning with "; ". `None` otherwise.
pub fn weak_control_note(lin: &linearize::Linearization) -> Option<String> {
    let tested = &lin.checks.stabilizability.as_ref()?.tested;
    let (lambda, margin) = tested
        .iter()
        .copied()
        .filter(|(_, m)| m.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    if margin >= WEAK_CONTROL_MARGIN {
        return None;
    }
    let a = &lin.model.a_r;
    let n = a.nrows();
    // the mode's shape: the right singular vector of A_r − λI for its smallest σ (real λ)
    let motion = if lambda.im.abs() <= 1e-9 * lambda.norm().max(1.0) {
        let shifted = a - nalgebra::DMatrix::identity(n, n) * lambda.re;
        crate::linalg::jacobi_svd(&shifted).map(|svd| {
            let k = svd.sigma.imin();
            let x = &lin.null_basis * svd.v.column(k);
            let nq = x.len() / 2;
            let names = &lin.state_names[..nq];
            let dir =
                crate::linearize::findings::Direction::new(&x.rows(0, nq).into_owned(), names);
            format!(" ({dir})")
        })
    } else {
        None
    };
    Some(format!(
        "; the unstable mode at λ = {:.3} rad/s{} is barely controllable: σ_min[A_r − λI, B]/σ₁ = {:.3e} \
         (below {WEAK_CONTROL_MARGIN:e}): the motors hardly reach it, the LMI needs huge gains for it \
         and its solves are ill-conditioned. Change the actuation or the contacts (point feet held flat \
         with kind = \"weld\", or a motor on a joint that mode moves)",
        lambda.re,
        motion.unwrap_or_default(),
        margin
    ))
}

/// Runs the whole design. `progress(done, total)` reports solves (total 0 = unknown).
pub fn design<P: Fn(usize, usize) + Sync>(
    model: &Model,
    spec: &CheckedSpec,
    opts: &DesignOptions,
    progress: P,
) -> Result<Design, DesignError> {
    let lin = linearize::linearize(model, spec, &opts.linearize)?;
    let c = &lin.checks;
    if !c.stabilizable || !c.detectable {
        return Err(ill_posed(spec, &lin));
    }
    if opts.search.kind == crate::spec::Search::Grid {
        let (step, range) = (opts.search.kappa_step, opts.search.epsilon_range);
        let solves = crate::synthesis::search::kappa_grid_len(step, range);
        if solves > crate::synthesis::search::MAX_GRID_SOLVES {
            return Err(DesignError::GridTooLarge {
                solves,
                step,
                lo: range.0,
                hi: range.1,
                max: crate::synthesis::search::MAX_GRID_SOLVES,
                paper: crate::synthesis::search::kappa_grid_len(0.001, range),
            });
        }
    }
    let m = &lin.model;
    let evaluate = |eps: f64| -> (SolveOutcome, Option<f64>) {
        let out = solve(m, eps, &opts.solve);
        let accepted = match (out.status, &out.gains, out.gamma) {
            (SolveStatus::Solved, Some(_), Some(g)) => Some(g),
            // An inaccurate solve counts only when the closed loop confirms its bound.
            (SolveStatus::AlmostSolved, Some(gains), Some(g)) => {
                let v = verify_with_decay(m, design_gains(gains), g, opts.solve.decay_rate);
                v.passed.then_some(g)
            }
            _ => None,
        };
        (out, accepted)
    };
    let result = search(&opts.search, evaluate, progress);
    let mut rejected = Vec::new();
    let candidates: Vec<(&SolveOutcome, &crate::synthesis::Gains, f64)> = result
        .candidates
        .iter()
        .filter_map(|c| Some((c, c.gains.as_ref()?, c.gamma?)))
        .collect();
    // A γ that moves when ε moves by a relative 1e-8 is a point where the interior point
    // method stopped early, not a property of the design problem: the next candidate is
    // taken instead. The re-solves of two candidates run at once (the verdicts are read in
    // order, so the design is the one a serial pass picks; on a hard robot most candidates
    // are rejected and this halves the wall time of the pass).
    let again =
        |c: &SolveOutcome| solve(m, c.epsilon * (1.0 + REPRODUCIBILITY_STEP), &opts.solve).gamma;
    for pair in candidates.chunks(2) {
        let verified: Vec<_> = pair
            .iter()
            .map(|&(c, gains, g)| {
                (
                    c,
                    gains,
                    g,
                    verify_with_decay(m, design_gains(gains), g, opts.solve.decay_rate),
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
            let sampled = sampled_design(m, design_gains(gains), g, opts)?;
            return Ok(Design {
                gains: gains.clone(),
                chosen: cand.clone(),
                verification: v,
                sampled,
                search: result.clone(),
                linearization: lin,
                rejected,
            });
        }
    }
    if let Some(r) = rejected.first() {
        return Err(DesignError::VerificationFailed {
            reason: format!("at ε = {:.4e}: {}", r.epsilon, r.reason),
            physical: weak_control_note(&lin).unwrap_or_default(),
        });
    }
    if opts.solve.decay_rate > 0.0 {
        return Err(decay_rate_infeasible(m, opts, &result));
    }
    Err(DesignError::NoSolution(Box::new(NoSolution {
        lo: opts.search.epsilon_range.0,
        hi: opts.search.epsilon_range.1,
        solves: result.solves(),
        statuses: statuses_text(&result),
        help: match weak_control_note(&lin) {
            Some(note) => format!("the structural checks passed, but{note}"),
            None => "the structural checks passed, so widen [synthesis] epsilon, relax max_gain_kr / max_gain_l, \
                     or try search = \"grid\" to see γ(ε)"
                .into(),
        },
        src: spec.spec.source.named_source(),
        at: spec
            .spec
            .key_span("synthesis")
            .map(miette::SourceSpan::from),
    })))
}

/// The ill-posed error: what the checks found, pointed at the spec's part to change.
fn ill_posed(spec: &CheckedSpec, lin: &Linearization) -> DesignError {
    let c = &lin.checks;
    let s = &spec.spec;
    let g = nalgebra::Vector3::from(s.gravity).norm();
    let mut findings = Vec::new();
    let mut help = Vec::new();
    let mut at = None;
    let mut label = String::new();
    if g > crate::spec::IMPLAUSIBLE_GRAVITY {
        // The checks' rank tolerance is relative to ‖A‖, which gravity then dominates:
        // the inputs and sensors look negligible, so "more actuators" would not help.
        help.push(format!(
            "gravity has magnitude {g:.3e} m/s² (Earth's is 9.81, and spec units are SI): it swamps \
             the inputs and sensors in the checks; fix `gravity`"
        ));
        at = s.key_span("gravity");
        label = "implausible gravity".into();
    }
    if !c.stabilizable {
        findings.push(format!(
            "(A_r, B) is not stabilizable: {}",
            crate::linearize::findings::texts(&c.uncontrollable_modes).join("; ")
        ));
        if g <= crate::spec::IMPLAUSIBLE_GRAVITY {
            help.push("actuate more joints (`actuated` in the spec)".to_string());
            if at.is_none() {
                at = span_of(s.actuated.iter().map(|n| n.span.clone()));
                label = "add the joint that moves the named direction".into();
            }
        }
    }
    if !c.detectable {
        findings.push(format!(
            "(A_c, C E) is not detectable: {}",
            crate::linearize::findings::texts(&c.undetectable_modes).join("; ")
        ));
        if g <= crate::spec::IMPLAUSIBLE_GRAVITY {
            help.push(match lin.static_model {
                linearize::StaticModel::Position => {
                    "add a [[sensor]] that sees the named direction".to_string()
                }
                _ => "add a [[sensor]] that sees the named direction, or use static_states = \"position\" \
                      (velocity static states are often invisible)"
                    .to_string(),
            });
            if at.is_none() {
                at = s.sensors.last().map(|x| x.span.clone());
                label = "add a sensor after this one".into();
            }
        }
    }
    DesignError::IllPosed(Box::new(IllPosed {
        findings: findings.join("; "),
        help: help.join("; "),
        src: s.source.named_source(),
        at: at.map(miette::SourceSpan::from),
        label,
    }))
}

/// The span from the first to the last of `spans`.
fn span_of(spans: impl Iterator<Item = std::ops::Range<usize>>) -> Option<std::ops::Range<usize>> {
    spans.reduce(|a, b| a.start.min(b.start)..a.end.max(b.end))
}

/// The error for an infeasible `min_decay_rate`, with the largest α that is feasible and
/// whether the gain bounds limit it.
fn decay_rate_infeasible(
    m: &crate::analysis::LinearModel,
    opts: &DesignOptions,
    result: &SearchResult,
) -> DesignError {
    let alpha = opts.solve.decay_rate;
    let (lo, hi) = opts.search.epsilon_range;
    let probe =
        decay_limit::decay_limit(m, &opts.solve, alpha, (lo, hi), opts.search.bracket_points);
    let bounds = match (opts.solve.max_gain_kr, opts.solve.max_gain_l) {
        (Some(k), Some(l)) => format!("max_gain_kr = {k}, max_gain_l = {l}"),
        (Some(k), None) => format!("max_gain_kr = {k}"),
        (None, Some(l)) => format!("max_gain_l = {l}"),
        (None, None) => String::new(),
    };
    let mut limit = match probe.largest {
        Some((a, eps)) => format!(
            "the largest decay rate found feasible is α = {a:.4} rad/s (at ε = {eps:.3e}; halving α, then bisection to 1/32 of the step)"
        ),
        None => "not even α = 0 is feasible on the probed ε".to_string(),
    };
    let help = match probe.feasible_without_bounds {
        Some(true) => {
            limit.push_str(&format!(
                "; without the gain bounds ({bounds}) α = {alpha} is feasible, so the bounds limit it"
            ));
            format!(
                "lower min_decay_rate to the α named, or raise the gain bounds ({bounds}): faster poles need larger gains"
            )
        }
        Some(false) => {
            limit.push_str(&format!(
                "; without the gain bounds ({bounds}) no probed ε solves α = {alpha} either, so they are not the only limit"
            ));
            "lower min_decay_rate to the α named, or widen [synthesis] epsilon".to_string()
        }
        None => "lower min_decay_rate to the α named, or widen [synthesis] epsilon".to_string(),
    };
    DesignError::DecayRateInfeasible(Box::new(DecayRateInfeasible {
        alpha,
        lo,
        hi,
        solves: result.solves(),
        statuses: statuses_text(result),
        largest_feasible: probe.largest.map(|p| p.0),
        limit,
        help,
    }))
}

/// Re-verifies the chosen gains sampled at the crate's rate: an unstable sampled loop is
/// an error naming the rate needed; a sampled norm above γ is one too, unless
/// `allow_sampled_excess` (then the finding stays in the verification's warnings).
fn sampled_design(
    m: &crate::analysis::LinearModel,
    g: DesignGains,
    gamma: f64,
    opts: &DesignOptions,
) -> Result<SampledDesign, DesignError> {
    let (verification, controller, plant) = verify_sampled(m, g, gamma, opts.sample_rate_hz)?;
    check_sampled_decay(&verification, opts.solve.decay_rate)?;
    if verification.hinf_norm > gamma * (1.0 + GAMMA_SLACK) && !opts.allow_sampled_excess {
        let rate_needed_hz = rate_meeting_bound(m, g, gamma, opts.sample_rate_hz);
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
                "{faster}, or slow the closed loop by bounding the gains ([synthesis] max_gain_kr / max_gain_l); \
                 --allow-sampled-excess ships it anyway, with the sampled norm stated"
            ),
        });
    }
    Ok(SampledDesign {
        verification,
        controller,
        plant,
    })
}

/// The gains of a solve in the form the analysis stage takes.
pub fn design_gains(g: &crate::synthesis::Gains) -> DesignGains<'_> {
    DesignGains {
        k_r: &g.k_r,
        k_rho: &g.k_rho,
        l: &g.l,
    }
}

/// JSON of a design (`hinfgen synthesize --json`); keys are stable.
#[derive(Debug, Clone, Serialize)]
pub struct DesignJson {
    pub gamma: f64,
    pub epsilon: f64,
    pub kappa: f64,
    pub status: String,
    pub n_r: usize,
    pub n_rho: usize,
    #[serde(rename = "K_r")]
    pub k_r: Vec<Vec<f64>>,
    #[serde(rename = "K_rho")]
    pub k_rho: Vec<Vec<f64>>,
    #[serde(rename = "L")]
    pub l: Vec<Vec<f64>>,
    pub solves: usize,
    pub statuses: BTreeMap<String, usize>,
    pub closed_loop: ClosedLoopJson,
    pub poles: Vec<[f64; 2]>,
    pub hinf_norm: f64,
    pub peak_frequency: f64,
    pub l2_ratio_exp: Option<f64>,
    pub rho_residual: f64,
    pub gain_norms: BTreeMap<String, f64>,
    pub fastest_pole: f64,
    /// max Re λ of the continuous closed loop (rad/s).
    pub spectral_abscissa: f64,
    /// α of `[synthesis] min_decay_rate` (0: none) and ‖T_wz(s − α)‖∞ of the shifted loop
    /// (null without α): the decay-rate certificate, checked like γ.
    pub min_decay_rate: f64,
    pub shifted_hinf_norm: Option<f64>,
    pub removed: Vec<String>,
    pub trials: Vec<[f64; 2]>,
    pub timings: TimingsJson,
}

#[derive(Debug, Clone, Serialize)]
pub struct ClosedLoopJson {
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    pub b: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    pub c: Vec<Vec<f64>>,
    #[serde(rename = "D")]
    pub d: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, Serialize)]
pub struct TimingsJson {
    pub per_solve_ms: f64,
    pub search_ms: f64,
}

impl Design {
    /// γ of the chosen design.
    pub fn gamma(&self) -> f64 {
        self.chosen.gamma.unwrap_or(f64::NAN)
    }

    /// The stable JSON form.
    pub fn to_json(&self) -> DesignJson {
        use crate::linalg::rows;
        let gains = &self.gains;
        let cl =
            crate::analysis::verify::closed_loop(&self.linearization.model, design_gains(gains));
        let (a, b, c, d) = match &cl {
            Ok(s) => (rows(s.a()), rows(s.b()), rows(s.c()), rows(s.d())),
            Err(_) => Default::default(),
        };
        let eps = self.chosen.epsilon;
        let v = &self.verification;
        let mut gain_norms = BTreeMap::new();
        gain_norms.insert("K_r".to_string(), v.gain_norm_kr);
        gain_norms.insert("L".to_string(), v.gain_norm_l);
        DesignJson {
            gamma: self.gamma(),
            epsilon: eps,
            kappa: crate::synthesis::search::kappa_of(eps),
            status: self.chosen.status.name().into(),
            n_r: self.linearization.model.n_r(),
            n_rho: self.linearization.model.n_rho(),
            k_r: rows(&gains.k_r),
            k_rho: rows(&gains.k_rho),
            l: rows(&gains.l),
            solves: self.search.solves(),
            statuses: self
                .search
                .statuses_by_name()
                .into_iter()
                .map(|(k, n)| (k.to_string(), n))
                .collect(),
            closed_loop: ClosedLoopJson { a, b, c, d },
            poles: v.poles.iter().map(|p| [p.0, p.1]).collect(),
            hinf_norm: v.hinf_norm.unwrap_or(f64::NAN),
            peak_frequency: v.peak_frequency.unwrap_or(f64::NAN),
            l2_ratio_exp: v.l2_ratio_exp,
            rho_residual: v.rho_residual,
            gain_norms,
            fastest_pole: v.fastest_pole,
            spectral_abscissa: v.spectral_abscissa,
            min_decay_rate: v.min_decay_rate,
            shifted_hinf_norm: v.shifted_hinf_norm,
            removed: crate::linearize::findings::texts(&self.linearization.checks.removed),
            trials: self
                .search
                .trials
                .iter()
                .map(|t| [t.epsilon, t.gamma.unwrap_or(f64::NAN)])
                .collect(),
            timings: TimingsJson {
                per_solve_ms: self.search.per_solve_ms(),
                search_ms: self.search.search_ms,
            },
        }
    }
}
