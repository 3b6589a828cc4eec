//! Why no design came out ([`DesignError`]), each error with its numbers and its help:
//! the structural checks (ill posed), no accepted solve, an infeasible decay rate, a
//! barely controllable mode ([`weak_control_note`]), a sampled loop over its bound.

use std::ops::Range;

use crate::analysis::sampled::SampledError;
use crate::analysis::LinearModel;
use crate::linearize::{self, Linearization, LinearizeError};
use crate::spec::CheckedSpec;
use crate::synthesis::search::{kappa_grid_len, SearchOptions, SearchResult, MAX_GRID_SOLVES};

use super::decay_limit;
use super::options::DesignOptions;

crate::error_enum::error_enum! {
/// Why no design came out; every message carries the numbers and what to change.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum DesignError {
    transparent {
        Linearize(LinearizeError),
        Sampled(SampledError),
    }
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
    #[error("the f32 controller does not hold what the f64 one was verified for: {finding}")]
    #[diagnostic(
        code(hinfgen::codegen::f32_rounding),
        help(
            "keep [codegen] scalar = \"f64\" for this design, or lower [codegen] sample_rate_hz \
             ({rate_hz} Hz now): at a slower rate Φ is further from I and its f32 entries keep more \
             of the dynamics"
        )
    )]
    RoundingBreaks { finding: String, rate_hz: f64 },
}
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
    // With every joint of the mode motorised, more motors are not the fix: a posture at
    // which the held points cannot move along every held axis is.
    let motorised = lin.state_names[..lin.state_names.len() / 2]
        .iter()
        .filter_map(|q| q.strip_prefix("q."))
        .filter(|q| !q.starts_with(crate::model::ROOT_JOINT))
        .all(|q| lin.input_names.iter().any(|u| u == q));
    let fix = if lin.singular_postures.is_empty() || !motorised {
        "Change the actuation or the contacts (point feet held flat with kind = \"weld\", or a motor \
         on a joint that mode moves)"
            .to_string()
    } else {
        format!(
            "Every joint has its motor; the posture is singular: at q₀ the joints of {} cannot move \
             their held point along every held axis (a straight leg), so the forces along it are reached \
             by no torque. Bend the knees in [operating_point] q (the shipped robots/solo12.toml stands \
             with FL_HFE = 0.8, FL_KFE = -1.6)",
            lin.singular_postures.join(", ")
        )
    };
    Some(format!(
        "; the unstable mode at λ = {:.3} rad/s{} is barely controllable: σ_min[A_r − λI, B]/σ₁ = {:.3e} \
         (below {WEAK_CONTROL_MARGIN:e}): the motors hardly reach it, the LMI needs huge gains for it \
         and its solves are ill-conditioned. {fix}",
        lambda.re,
        motion.unwrap_or_default(),
        margin
    ))
}

/// The ill-posed error: what the checks found, pointed at the spec's part to change.
pub(super) fn ill_posed(spec: &CheckedSpec, lin: &Linearization) -> DesignError {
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
    // A failed check adds its finding, and its fix and where to point at only with a
    // plausible gravity (else fixing gravity comes first, and is pointed at already).
    let plausible = g <= crate::spec::IMPLAUSIBLE_GRAVITY;
    let mut failed = |finding: String, fix: String, point: Option<Range<usize>>, why: &str| {
        findings.push(finding);
        if plausible {
            help.push(fix);
            if at.is_none() {
                at = point;
                label = why.into();
            }
        }
    };
    if !c.stabilizable {
        failed(
            format!(
                "(A_r, B) is not stabilizable: {}",
                crate::linearize::findings::texts(&c.uncontrollable_modes).join("; ")
            ),
            "actuate more joints (`actuated` in the spec)".to_string(),
            span_of(s.actuated.iter().map(|n| n.span.clone())),
            "add the joint that moves the named direction",
        );
    }
    if !c.detectable {
        failed(
            format!(
                "(A_c, C E) is not detectable: {}",
                crate::linearize::findings::texts(&c.undetectable_modes).join("; ")
            ),
            match lin.static_model {
                linearize::StaticModel::Position => {
                    "add a [[sensor]] that sees the named direction".to_string()
                }
                _ => "add a [[sensor]] that sees the named direction, or use static_states = \"position\" \
                      (velocity static states are often invisible)"
                    .to_string(),
            },
            s.sensors.last().map(|x| x.span.clone()),
            "add a sensor after this one",
        );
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
fn span_of(spans: impl Iterator<Item = Range<usize>>) -> Option<Range<usize>> {
    spans.reduce(|a, b| a.start.min(b.start)..a.end.max(b.end))
}

/// The error for an infeasible `min_decay_rate`, with the largest α that is feasible and
/// whether the gain bounds limit it.
pub(super) fn decay_rate_infeasible(
    m: &LinearModel,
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
    // the α named is rounded down, so that it stays feasible
    let named = probe.largest.map(|(a, _)| floor_significant(a, 3));
    let mut limit = match probe.largest {
        Some((a, eps)) if a > 0.0 => format!(
            "the largest decay rate found feasible is α = {} rad/s (at ε = {eps:.3e}; decades down from \
             {alpha}, then bisection of log α to a factor 1.04)",
            named.unwrap_or(a)
        ),
        Some(_) => format!(
            "only α = 0 is feasible: no decade from {alpha}/10 down to {:e} is",
            alpha * 10f64.powi(-decay_limit::DECADES)
        ),
        None => "not even α = 0 is feasible on the probed ε".to_string(),
    };
    let lower = match named {
        Some(a) if a > 0.0 => format!("set min_decay_rate = {a} (the largest α found feasible)"),
        Some(_) => "remove min_decay_rate (only α = 0 is feasible)".to_string(),
        None => "remove min_decay_rate".to_string(),
    };
    let help = match probe.feasible_without_bounds {
        Some(true) => {
            limit.push_str(&format!(
                "; without the gain bounds ({bounds}) α = {alpha} is feasible, so the bounds limit it"
            ));
            format!("{lower}, or raise the gain bounds ({bounds}): faster poles need larger gains, which the \
                 crate's rate of {} Hz must then still hold (two limits meet there: the design is \
                 re-verified sampled, and a sampled norm above γ asks for slower gains again)",
                opts.sample_rate_hz)
        }
        Some(false) => {
            limit.push_str(&format!(
                "; without the gain bounds ({bounds}) no probed ε solves α = {alpha} either, so they are not the only limit"
            ));
            format!("{lower}, or widen [synthesis] epsilon")
        }
        None => format!("{lower}, or widen [synthesis] epsilon"),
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

/// [`decay_rate_infeasible`] without its probe (no largest feasible α named).
pub(super) fn decay_rate_infeasible_plain(
    opts: &DesignOptions,
    result: &SearchResult,
) -> DesignError {
    let (lo, hi) = opts.search.epsilon_range;
    DesignError::DecayRateInfeasible(Box::new(DecayRateInfeasible {
        alpha: opts.solve.decay_rate,
        lo,
        hi,
        solves: result.solves(),
        statuses: statuses_text(result),
        largest_feasible: None,
        limit: "not probed further".into(),
        help: "lower min_decay_rate or raise the gain bounds".into(),
    }))
}

/// `x` rounded down to `digits` significant digits (a feasible α named must stay so).
fn floor_significant(x: f64, digits: i32) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.log10().floor() as i32);
    let y = (x * scale).floor() / scale;
    // the division may land a hair above x's digits; parse the printed digits back
    format!("{y:.*e}", (digits - 1) as usize)
        .parse()
        .unwrap_or(y)
}

/// Every candidate failed independent verification; `reason` is the first one's (at
/// `epsilon`).
pub(super) fn verification_failed(
    epsilon: f64,
    reason: &dyn std::fmt::Display,
    lin: &Linearization,
) -> DesignError {
    DesignError::VerificationFailed {
        reason: format!("at ε = {epsilon:.4e}: {reason}"),
        physical: weak_control_note(lin).unwrap_or_default(),
    }
}

/// No ε gave an accepted solve, pointed at the spec's `[synthesis]`.
pub(super) fn no_solution(
    spec: &CheckedSpec,
    lin: &Linearization,
    opts: &DesignOptions,
    result: &SearchResult,
) -> DesignError {
    DesignError::NoSolution(Box::new(NoSolution {
        lo: opts.search.epsilon_range.0,
        hi: opts.search.epsilon_range.1,
        solves: result.solves(),
        statuses: statuses_text(result),
        help: match weak_control_note(lin) {
            Some(note) => format!(
                "the structural checks passed, but{}",
                note.strip_prefix(';').unwrap_or(&note)
            ),
            None => "the structural checks passed, so widen [synthesis] epsilon, relax max_gain_kr / max_gain_l, \
                     or try search = \"grid\" to see γ(ε)"
                .into(),
        },
        src: spec.spec.source.named_source(),
        at: spec
            .spec
            .key_span("synthesis")
            .map(miette::SourceSpan::from),
    }))
}

/// A `search = "grid"` whose κ step would take more solves than a design may run.
pub(super) fn grid_too_large(search: &SearchOptions) -> Option<DesignError> {
    if search.kind != crate::spec::Search::Grid {
        return None;
    }
    let (step, range) = (search.kappa_step, search.epsilon_range);
    let solves = kappa_grid_len(step, range);
    (solves > MAX_GRID_SOLVES).then(|| DesignError::GridTooLarge {
        solves,
        step,
        lo: range.0,
        hi: range.1,
        max: MAX_GRID_SOLVES,
        paper: kappa_grid_len(0.001, range),
    })
}
