//! `[synthesis] tune = "auto"`: the design stage resolves the trade-off between the
//! decay rate, the gain bounds and the sample rate itself.
//!
//! A faster decay needs larger gains; larger gains make the closed loop fast against the
//! sample rate, and the sampled loop then breaks the certified bound. The user left in
//! that loop turns three knobs by hand; this module turns them, within the sample rate
//! the spec gives, and every candidate it keeps is a full design verified as any other
//! (continuous and sampled) whose controller holds the nonlinear robot (the gate):
//!
//! 1. gain bounds start at [`BASE_KR`] / [`BASE_L`] (scaled with the sample rate: a
//!    loop twice as fast is as slow, in samples, at twice the rate);
//! 2. the first design is made at α = [`ALPHA_START`]; until one holds, a sampled loop
//!    above γ halves the bounds, an infeasible α halves it (not below [`ALPHA_FLOOR`]:
//!    below it the gate's push does not die out within its run) or else doubles the
//!    bounds, and a controller that lets the robot fall doubles α;
//! 3. then faster: α doubled while a design holds (with the bounds doubled when α alone
//!    is infeasible), up to [`ALPHA_CAP`]; what stopped it is reported as the limit
//!    (`decay_cap`, `gain_bounds`, `sample_rate`, `gate`, or `gamma`: a faster
//!    candidate whose γ is more than [`GAMMA_GROWTH`] times the first one's is not
//!    taken).
//!
//! Values the spec writes (`min_decay_rate`, `max_gain_kr`, `max_gain_l`) are never
//! changed; the others are searched.

use crate::design::{Design, DesignError, DesignOptions, SampledError};
use crate::inputs::Inputs;

/// K_r's bound at 1 kHz to start from: the shipped solo12's, whose sampled loop at 1 kHz
/// meets its bound with every pole at Re λ ≤ −1 rad/s.
pub const BASE_KR: f64 = 100.0;
/// L's bound at 1 kHz to start from (the shipped solo12's).
pub const BASE_L: f64 = 200.0;
/// The fastest decay rate sought (rad/s): a 125 ms time constant is quick enough for a
/// standing robot, and a faster one costs gains (noise, effort) for little.
pub const ALPHA_CAP: f64 = 8.0;
/// The slowest acceptable decay rate (rad/s): the gate's push run lasts 10 s and must end
/// below 2 % of its peak, which e^(−αt) does only for α ≥ ln 50 / 10 ≈ 0.4.
pub const ALPHA_FLOOR: f64 = 0.5;
/// How many times the bounds are halved after a sampled excess (the first search's
/// length is bounded by twice this).
pub const HALVINGS: usize = 3;
/// The first decay rate tried (rad/s): the shipped solo12's and bolt's.
pub const ALPHA_START: f64 = 1.0;
/// How much larger γ a faster candidate may have than the first design that holds: a
/// decay rate bought with a much weaker disturbance bound is not an improvement.
pub const GAMMA_GROWTH: f64 = 4.0;

pub use crate::design::tuning::{Candidate, Knobs, Tuning};

/// The outcome of one design attempt at `knobs`.
pub(crate) enum Attempt {
    Designed(Box<Design>),
    SampledExcess {
        percent: f64,
    },
    /// The sampled loop is unstable at the rate (a sampled excess without bound).
    SampledUnstable {
        radius: f64,
    },
    Infeasible,
    /// Every ε's candidate failed independent verification (its reason).
    Unverified {
        reason: String,
    },
}

/// The tuner: `attempt` designs (and gates) one candidate; see the module.
pub(crate) fn tune(
    inputs: &Inputs,
    base: &DesignOptions,
    mut attempt: impl FnMut(&Knobs) -> Result<(Attempt, Option<String>), crate::job::JobError>,
) -> Result<(Design, Tuning), crate::job::JobError> {
    let s = &inputs.spec.spec.synthesis;
    let scale = base.sample_rate_hz / crate::spec::DEFAULT_SAMPLE_RATE_HZ;
    let alpha_free = !s.min_decay_rate_given;
    let bounds_free = s.max_gain_kr.is_none() || s.max_gain_l.is_none();
    let mut knobs = Knobs {
        min_decay_rate: if alpha_free {
            ALPHA_START
        } else {
            s.min_decay_rate
        },
        max_gain_kr: s.max_gain_kr.or(Some(BASE_KR * scale)),
        max_gain_l: s.max_gain_l.or(Some(BASE_L * scale)),
    };
    let scaled = |k: &Knobs, f: f64| Knobs {
        min_decay_rate: k.min_decay_rate,
        max_gain_kr: if s.max_gain_kr.is_none() {
            k.max_gain_kr.map(|x| x * f)
        } else {
            k.max_gain_kr
        },
        max_gain_l: if s.max_gain_l.is_none() {
            k.max_gain_l.map(|x| x * f)
        } else {
            k.max_gain_l
        },
    };
    let with_alpha = |k: &Knobs, a: f64| Knobs {
        min_decay_rate: a,
        ..*k
    };
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut run = |k: Knobs,
                   candidates: &mut Vec<Candidate>|
     -> Result<Option<Design>, crate::job::JobError> {
        let (a, falls) = attempt(&k)?;
        let (verdict, gamma, detail, design) = match a {
            Attempt::Designed(d) => match falls {
                None => (
                    "holds",
                    Some(d.gamma()),
                    "designed, verified and the gate holds".to_string(),
                    Some(*d),
                ),
                Some(why) => ("falls", Some(d.gamma()), why, None),
            },
            Attempt::SampledExcess { percent } => (
                "sampled_excess",
                None,
                format!("the sampled loop is {percent:.2} % above γ"),
                None,
            ),
            Attempt::SampledUnstable { radius } => (
                "sampled_excess",
                None,
                format!("the sampled loop is unstable: spectral radius {radius:.4}"),
                None,
            ),
            Attempt::Infeasible => (
                "infeasible",
                None,
                "no ε gave a design at this decay rate and these bounds".to_string(),
                None,
            ),
            // no verified design at these knobs: the ladder moves on as for an infeasible
            // one (a slower α, or wider bounds), the detail says why
            Attempt::Unverified { reason } => (
                "infeasible",
                None,
                format!("no ε gave a verified design: {reason}"),
                None,
            ),
        };
        candidates.push(Candidate {
            knobs: k,
            verdict: verdict.into(),
            gamma,
            detail,
        });
        Ok(design)
    };
    let last = |c: &[Candidate]| c.last().map(|c| c.verdict.clone()).unwrap_or_default();

    // 1. a first design that holds: slower after an infeasible decay rate, smaller bounds
    //    after a sampled excess, faster after a fall
    let mut best: Option<(Design, Knobs)> = None;
    for _ in 0..2 * HALVINGS + 2 {
        if let Some(d) = run(knobs, &mut candidates)? {
            best = Some((d, knobs));
            break;
        }
        let next = match last(&candidates).as_str() {
            "sampled_excess" if bounds_free => scaled(&knobs, 0.5),
            "infeasible" if alpha_free && knobs.min_decay_rate / 2.0 >= ALPHA_FLOOR => {
                with_alpha(&knobs, knobs.min_decay_rate / 2.0)
            }
            "infeasible" if bounds_free => scaled(&knobs, 2.0),
            "falls" if alpha_free && 2.0 * knobs.min_decay_rate <= ALPHA_CAP => {
                with_alpha(&knobs, 2.0 * knobs.min_decay_rate)
            }
            _ => break,
        };
        if candidates.iter().any(|c| c.knobs == next) {
            break;
        }
        knobs = next;
    }
    let Some((mut design, mut chosen)) = best else {
        return Err(crate::job::JobError::Untuned(NoTuning {
            rate_hz: base.sample_rate_hz,
            tried: tried_text(&candidates),
        }));
    };
    // 2. faster while a design holds: twice the decay rate, with twice the bounds when
    //    the decay rate alone is infeasible
    let mut limit: (&str, String) = if alpha_free {
        (
            "decay_cap",
            format!("the decay rate reached the cap of {ALPHA_CAP} rad/s"),
        )
    } else {
        ("fixed", "the spec writes min_decay_rate".into())
    };
    let gamma_limit = GAMMA_GROWTH * design.gamma();
    let weaker = |d: &Design, k: &Knobs| {
        (
            "gamma",
            format!(
                "α = {} rad/s holds with γ = {:.3e}, more than {GAMMA_GROWTH}× the first design's",
                k.min_decay_rate,
                d.gamma()
            ),
        )
    };
    while alpha_free && chosen.min_decay_rate * 2.0 <= ALPHA_CAP {
        let faster = with_alpha(&chosen, chosen.min_decay_rate * 2.0);
        if let Some(d) = run(faster, &mut candidates)? {
            if d.gamma() > gamma_limit {
                limit = weaker(&d, &faster);
                break;
            }
            (design, chosen) = (d, faster);
            continue;
        }
        let why = last(&candidates);
        if why == "infeasible" && bounds_free {
            let wider = scaled(&faster, 2.0);
            if let Some(d) = run(wider, &mut candidates)? {
                if d.gamma() > gamma_limit {
                    limit = weaker(&d, &wider);
                    break;
                }
                (design, chosen) = (d, wider);
                continue;
            }
            limit = match last(&candidates).as_str() {
                "sampled_excess" => (
                    "sample_rate",
                    format!(
                        "α = {} rad/s needs gain bounds whose loop breaks the certified bound sampled at {} Hz",
                        faster.min_decay_rate, base.sample_rate_hz
                    ),
                ),
                v => (
                    "gain_bounds",
                    format!(
                        "α = {} rad/s was {v} even with twice the gain bounds",
                        faster.min_decay_rate
                    ),
                ),
            };
        } else {
            limit = match why.as_str() {
                "sampled_excess" => (
                    "sample_rate",
                    format!(
                        "α = {} rad/s breaks the certified bound sampled at {} Hz",
                        faster.min_decay_rate, base.sample_rate_hz
                    ),
                ),
                "infeasible" => (
                    "gain_bounds",
                    format!(
                        "α = {} rad/s is infeasible at the gain bounds the spec writes",
                        faster.min_decay_rate
                    ),
                ),
                v => (
                    "gate",
                    format!("at α = {} rad/s the controller {v}", faster.min_decay_rate),
                ),
            };
        }
        break;
    }
    Ok((
        design,
        Tuning {
            chosen,
            limit: limit.0.to_string(),
            reason: limit.1,
            candidates,
        },
    ))
}

fn tried_text(candidates: &[Candidate]) -> String {
    candidates
        .iter()
        .map(|c| {
            format!(
                "α {} rad/s, K_r ≤ {}, L ≤ {}: {} ({})",
                c.knobs.min_decay_rate,
                c.knobs.max_gain_kr.map_or("∞".into(), |x| x.to_string()),
                c.knobs.max_gain_l.map_or("∞".into(), |x| x.to_string()),
                c.verdict,
                c.detail
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// `tune = "auto"` found no candidate that holds.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[error("`tune = \"auto\"` found no decay rate and gain bounds that hold at {rate_hz} Hz: {tried}")]
#[diagnostic(
    code(hinfgen::job::untuned),
    help("raise [codegen] sample_rate_hz (a faster loop then stays within the certified bound), or write min_decay_rate, max_gain_kr and max_gain_l yourself")
)]
pub struct NoTuning {
    pub rate_hz: f64,
    pub tried: String,
}

/// Classifies a design result for the tuner: a sampled excess, a sampled loop unstable at
/// the rate, an infeasible decay rate and candidates that all failed verification are
/// candidates' verdicts, anything else is the job's error.
pub(crate) fn classify(r: Result<Design, DesignError>) -> Result<Attempt, DesignError> {
    match r {
        Ok(d) => Ok(Attempt::Designed(Box::new(d))),
        Err(DesignError::SampledBoundExceeded { norm, gamma, .. }) => Ok(Attempt::SampledExcess {
            percent: 100.0 * (norm / gamma - 1.0),
        }),
        Err(DesignError::DecayRateInfeasible(_)) => Ok(Attempt::Infeasible),
        // gains too fast for the rate: smaller bounds slow the loop, as for an excess
        Err(DesignError::Sampled(SampledError::TooSlow { radius, .. })) => {
            Ok(Attempt::SampledUnstable { radius })
        }
        Err(DesignError::VerificationFailed { reason, .. }) => Ok(Attempt::Unverified { reason }),
        Err(e) => Err(e),
    }
}

/// The design options of a candidate.
pub(crate) fn with_knobs(base: &DesignOptions, k: &Knobs) -> DesignOptions {
    let mut o = base.clone();
    o.solve.decay_rate = k.min_decay_rate;
    o.solve.max_gain_kr = k.max_gain_kr;
    o.solve.max_gain_l = k.max_gain_l;
    o
}

/// The spec as if the user had written the chosen knobs (what the report, the artifact
/// and the baseline read).
pub(crate) fn resolved(inputs: &Inputs, k: &Knobs) -> Inputs {
    let mut i = inputs.clone();
    let s = &mut i.spec.spec.synthesis;
    s.min_decay_rate = k.min_decay_rate;
    s.min_decay_rate_given = true;
    s.max_gain_kr = k.max_gain_kr;
    s.max_gain_l = k.max_gain_l;
    i
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sampled loop unstable at the rate is a candidate's verdict (the tuner halves the
    /// bounds, as for an excess: ur3 from its init spec was unstable at 1 kHz with
    /// K_r ≤ 100 and K_r ≤ 50, and held at 25), never the job's error; other sampled
    /// errors stay errors.
    #[test]
    fn an_unstable_sampled_loop_is_a_verdict() {
        let too_slow = DesignError::Sampled(SampledError::TooSlow {
            rate_hz: 1000.0,
            radius: 3.1,
            needed: "2000 Hz".into(),
            needed_hz: Some(2000.0),
            fastest_pole: 3.6e3,
            rule_hz: 5.7e3,
        });
        assert!(matches!(
            classify(Err(too_slow)),
            Ok(Attempt::SampledUnstable { radius }) if radius == 3.1
        ));
        let other = DesignError::Sampled(SampledError::DecayTooSlow {
            rate_hz: 1000.0,
            radius: 0.9999,
            bound: 0.999,
            alpha: 1.0,
            rate: 0.1,
        });
        assert!(classify(Err(other)).is_err());
        let unverified = DesignError::VerificationFailed {
            reason: "γ is not reproducible".into(),
            physical: String::new(),
        };
        assert!(matches!(
            classify(Err(unverified)),
            Ok(Attempt::Unverified { reason }) if reason == "γ is not reproducible"
        ));
    }
}
