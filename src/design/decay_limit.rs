//! When `[synthesis] min_decay_rate = α` leaves Theorem 1 infeasible: the largest α that
//! is feasible (decades below α, then bisection of log α, each step probing the coarse ε
//! bracket), and whether the gain bounds are what limits it (the asked α re-probed without
//! them).

use crate::analysis::verify::verify_with_decay;
use crate::analysis::LinearModel;
use crate::synthesis::search::log_points;
use crate::synthesis::{solve, SolveOptions, SolveStatus};

/// Decades below the asked α tried before giving up (α/10 … α/10¹²): an asked α far above
/// the limit (1e6 where 1 is feasible) is stepped down in a few probes, not halved past.
pub(crate) const DECADES: i32 = 12;
/// Bisection steps of log α in the first feasible decade: the largest feasible α is found
/// to a factor 10^(1/2⁶) ≈ 1.04.
const BISECTION_STEPS: usize = 6;

/// What the probe found.
#[derive(Debug, Clone, PartialEq)]
pub struct DecayLimit {
    /// The largest α found feasible (Solved and verified), with the ε where; None when
    /// not even α = 0 is.
    pub largest: Option<(f64, f64)>,
    /// With gain bounds in the spec: whether the asked α is feasible without them.
    pub feasible_without_bounds: Option<bool>,
}

/// Whether some ε of `eps` gives a verified design with decay rate α; the ε found first
/// is moved to the front, so the next probe tries it first.
fn feasible(m: &LinearModel, opts: &SolveOptions, alpha: f64, eps: &mut [f64]) -> bool {
    let o = SolveOptions {
        decay_rate: alpha,
        ..opts.clone()
    };
    for i in 0..eps.len() {
        let out = solve(m, eps[i], &o);
        let ok = match (&out.gains, out.gamma) {
            (Some(g), Some(gamma)) if out.status == SolveStatus::Solved => {
                let gains = super::design_gains(g);
                verify_with_decay(m, gains, gamma, alpha).passed
            }
            _ => false,
        };
        if ok {
            eps[..=i].rotate_right(1);
            return true;
        }
    }
    false
}

/// Probes the largest feasible α below `alpha` over the ε range (`points` log-spaced ε).
pub(crate) fn decay_limit(
    m: &LinearModel,
    opts: &SolveOptions,
    alpha: f64,
    epsilon_range: (f64, f64),
    points: usize,
) -> DecayLimit {
    let mut eps = log_points(epsilon_range, points.max(1));
    let largest = if feasible(m, opts, 0.0, &mut eps) {
        // Step down by decades until feasible, then bisect log α between that and the
        // decade above (infeasible); 0 only when no decade down to α/10¹² is feasible.
        let (mut lo, mut hi) = (0.0, alpha);
        let mut lo_eps = eps[0];
        for k in 1..=DECADES {
            let a = alpha * 10f64.powi(-k);
            if feasible(m, opts, a, &mut eps) {
                (lo, lo_eps) = (a, eps[0]);
                break;
            }
            hi = a;
        }
        if lo > 0.0 {
            for _ in 0..BISECTION_STEPS {
                let mid = (lo * hi).sqrt();
                if feasible(m, opts, mid, &mut eps) {
                    (lo, lo_eps) = (mid, eps[0]);
                } else {
                    hi = mid;
                }
            }
        }
        Some((lo, lo_eps))
    } else {
        None
    };
    let feasible_without_bounds =
        (opts.max_gain_kr.is_some() || opts.max_gain_l.is_some()).then(|| {
            let unbounded = SolveOptions {
                max_gain_kr: None,
                max_gain_l: None,
                ..opts.clone()
            };
            feasible(m, &unbounded, alpha, &mut eps)
        });
    DecayLimit {
        largest,
        feasible_without_bounds,
    }
}
