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
//! 2. at those bounds, the largest feasible decay rate below [`ALPHA_CAP`] is probed
//!    (single solves, `design::decay_limit`) and the design is made at a round value
//!    just below it;
//! 3. a sampled loop above γ halves the bounds (at most [`HALVINGS`] times); a design
//!    that passes and whose decay rate the bounds limited doubles them (at most
//!    [`DOUBLINGS`] times), each kept when it is 10 % faster and passes too;
//! 4. a decay rate below [`ALPHA_FLOOR`] is reported as the limit: below it the gate's
//!    push does not die out within its run.
//!
//! Values the spec writes (`min_decay_rate`, `max_gain_kr`, `max_gain_l`) are never
//! changed; the others are searched.

use crate::design::{Design, DesignError, DesignOptions};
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
/// How many times the bounds are halved after a sampled excess.
pub const HALVINGS: usize = 3;
/// How many times the bounds are doubled while they limit the decay rate.
pub const DOUBLINGS: usize = 2;

/// The three knobs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Knobs {
    pub min_decay_rate: f64,
    pub max_gain_kr: Option<f64>,
    pub max_gain_l: Option<f64>,
}

/// One candidate tried and what became of it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Candidate {
    pub knobs: Knobs,
    /// `"holds"`, `"sampled_excess"`, `"infeasible"`, `"falls"`, `"error"`.
    pub verdict: String,
    /// γ of the design, when one was made.
    pub gamma: Option<f64>,
    /// What the verdict rests on, in words.
    pub detail: String,
}

/// What the tuner chose and why it stopped there.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tuning {
    pub chosen: Knobs,
    /// What stopped a faster design: `"decay_cap"`, `"gain_bounds"`, `"sample_rate"`,
    /// `"fixed"` (the spec writes every knob).
    pub limit: String,
    /// The limit in words.
    pub reason: String,
    pub candidates: Vec<Candidate>,
}

/// A value rounded down to two significant digits: a decay rate a user reads back.
fn round_down(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 0.0;
    }
    let p = 10f64.powf(x.log10().floor() - 1.0);
    // the division's rounding must not drop a value already on two digits
    ((x / p) * (1.0 + 1e-12)).floor() * p
}

/// The outcome of one design attempt at `knobs`.
pub(crate) enum Attempt {
    Designed(Box<Design>),
    SampledExcess { percent: f64 },
    Infeasible,
}

/// The tuner: `attempt` designs (and gates) one candidate, `largest` probes the largest
/// feasible decay rate at the bounds of a candidate.
pub(crate) fn tune(
    inputs: &Inputs,
    base: &DesignOptions,
    mut attempt: impl FnMut(&Knobs) -> Result<(Attempt, Option<String>), crate::job::JobError>,
    mut largest: impl FnMut(&Knobs) -> Option<f64>,
) -> Result<(Design, Tuning), crate::job::JobError> {
    let s = &inputs.spec.spec.synthesis;
    let scale = base.sample_rate_hz / crate::spec::DEFAULT_SAMPLE_RATE_HZ;
    let fixed_alpha = s.min_decay_rate_given.then_some(s.min_decay_rate);
    let start = Knobs {
        min_decay_rate: fixed_alpha.unwrap_or(0.0),
        max_gain_kr: s.max_gain_kr.or(Some(BASE_KR * scale)),
        max_gain_l: s.max_gain_l.or(Some(BASE_L * scale)),
    };
    let bounds_free = s.max_gain_kr.is_none() || s.max_gain_l.is_none();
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
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut best: Option<(Design, Knobs)> = None;
    let mut limit = ("fixed", String::new());
    let mut run = |knobs: Knobs,
                   candidates: &mut Vec<Candidate>|
     -> Result<Option<(Design, bool)>, crate::job::JobError> {
        // bool: whether the bounds, not the cap, limit the decay rate
        let mut k = knobs;
        let mut bounded = false;
        if fixed_alpha.is_none() {
            // 95 % of the probe's limit: the probe found it at one ε, the design's
            // search must find an ε there too
            let a = largest(&k).unwrap_or(0.0);
            bounded = a < 0.95 * ALPHA_CAP;
            k.min_decay_rate = round_down(0.95 * a).min(ALPHA_CAP);
            if k.min_decay_rate < ALPHA_FLOOR {
                candidates.push(Candidate {
                    knobs: k,
                    verdict: "infeasible".into(),
                    gamma: None,
                    detail: format!(
                        "the largest feasible decay rate at these bounds is {a:.3} rad/s, below {ALPHA_FLOOR}"
                    ),
                });
                return Ok(None);
            }
        }
        let (a, falls) = attempt(&k)?;
        match a {
            Attempt::Designed(d) => {
                let gamma = d.gamma();
                match falls {
                    None => {
                        candidates.push(Candidate {
                            knobs: k,
                            verdict: "holds".into(),
                            gamma: Some(gamma),
                            detail: "designed, verified and the gate holds".into(),
                        });
                        Ok(Some((*d, bounded)))
                    }
                    Some(why) => {
                        candidates.push(Candidate {
                            knobs: k,
                            verdict: "falls".into(),
                            gamma: Some(gamma),
                            detail: why,
                        });
                        Ok(None)
                    }
                }
            }
            Attempt::SampledExcess { percent } => {
                candidates.push(Candidate {
                    knobs: k,
                    verdict: "sampled_excess".into(),
                    gamma: None,
                    detail: format!("the sampled loop is {percent:.2} % above γ"),
                });
                Ok(None)
            }
            Attempt::Infeasible => {
                candidates.push(Candidate {
                    knobs: k,
                    verdict: "infeasible".into(),
                    gamma: None,
                    detail: "no ε gave a design at this decay rate and these bounds".into(),
                });
                Ok(None)
            }
        }
    };

    // the start, then halvings after a sampled excess
    let mut knobs = start;
    for i in 0..=HALVINGS {
        match run(knobs, &mut candidates)? {
            Some((d, bounded)) => {
                let chosen = candidates.last().map_or(knobs, |c| c.knobs);
                limit = if fixed_alpha.is_some() {
                    ("fixed", "the spec writes min_decay_rate".into())
                } else if !bounded {
                    (
                        "decay_cap",
                        format!("the decay rate reached the cap of {ALPHA_CAP} rad/s"),
                    )
                } else if i > 0 {
                    (
                        "sample_rate",
                        "larger gain bounds broke the certified bound sampled at the crate's rate"
                            .into(),
                    )
                } else {
                    ("gain_bounds", "the gain bounds limit the decay rate".into())
                };
                best = Some((d, chosen));
                break;
            }
            None => {
                let last = candidates.last().map(|c| c.verdict.clone());
                if !bounds_free || last.as_deref() != Some("sampled_excess") {
                    break;
                }
                knobs = scaled(&knobs, 0.5);
            }
        }
    }
    // a passing design limited by its bounds: twice the bounds, kept when faster and
    // good, at most DOUBLINGS times
    for _ in 0..DOUBLINGS {
        let Some((_, chosen)) = &best else { break };
        if !(bounds_free && limit.0 == "gain_bounds") {
            break;
        }
        let up = scaled(chosen, 2.0);
        let before = chosen.min_decay_rate;
        match run(up, &mut candidates)? {
            Some((d, bounded)) => {
                let k = candidates.last().map_or(up, |c| c.knobs);
                if k.min_decay_rate <= before * 1.1 {
                    limit = (
                        "gain_bounds",
                        format!(
                            "twice these bounds gave α = {} rad/s, not 10 % faster",
                            k.min_decay_rate
                        ),
                    );
                    break;
                }
                best = Some((d, k));
                if !bounded {
                    limit = (
                        "decay_cap",
                        format!("the decay rate reached the cap of {ALPHA_CAP} rad/s"),
                    );
                }
            }
            None => {
                let v = candidates.last().map(|c| c.verdict.clone());
                limit = if v.as_deref() == Some("sampled_excess") {
                    (
                        "sample_rate",
                        "twice these gain bounds breaks the certified bound sampled at the crate's rate"
                            .into(),
                    )
                } else {
                    (
                        "gain_bounds",
                        format!(
                            "twice these bounds did not give a design that holds ({})",
                            v.unwrap_or_default()
                        ),
                    )
                };
                break;
            }
        }
    }
    match best {
        Some((d, chosen)) => Ok((
            d,
            Tuning {
                chosen,
                limit: limit.0.to_string(),
                reason: limit.1,
                candidates,
            },
        )),
        None => Err(crate::job::JobError::Untuned(NoTuning {
            rate_hz: base.sample_rate_hz,
            tried: candidates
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
                .join("; "),
        })),
    }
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

/// Classifies a design result for the tuner: a sampled excess and an infeasible decay
/// rate are candidates' verdicts, anything else is the job's error.
pub(crate) fn classify(r: Result<Design, DesignError>) -> Result<Attempt, DesignError> {
    match r {
        Ok(d) => Ok(Attempt::Designed(Box::new(d))),
        Err(DesignError::SampledBoundExceeded { norm, gamma, .. }) => Ok(Attempt::SampledExcess {
            percent: 100.0 * (norm / gamma - 1.0),
        }),
        Err(DesignError::DecayRateInfeasible(_)) => Ok(Attempt::Infeasible),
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
    use super::round_down;

    #[test]
    fn decay_rates_round_down_to_1_2_5() {
        for (x, r) in [
            (7.96, 7.9),
            (4.99, 4.9),
            (2.0, 2.0),
            (1.0, 1.0),
            (0.961, 0.96),
            (12.3, 12.0),
        ] {
            assert!((round_down(x) - r).abs() < 1e-12, "{x}: {}", round_down(x));
        }
        assert_eq!(round_down(0.0), 0.0);
        assert_eq!(round_down(f64::NAN), 0.0);
    }
}
