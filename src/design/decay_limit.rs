//! When `[synthesis] min_decay_rate = α` leaves Theorem 1 infeasible: the largest α that
//! is feasible (halvings of α, then bisection, each step probing the coarse ε bracket), and whether the
//! gain bounds are what limits it (the asked α re-probed without them).

use crate::analysis::verify::verify_with_decay;
use crate::analysis::LinearModel;
use crate::synthesis::search::log_points;
use crate::synthesis::{solve, SolveOptions, SolveStatus};

/// Halvings of the asked α tried before giving up (α/2 … α/2¹²).
const HALVINGS: usize = 12;
/// Bisection steps after the first feasible halving: the largest feasible α is found to
/// 1/2⁵ of that halving's value.
const BISECTION_STEPS: usize = 5;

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
        // Halve α until feasible (the limit may be orders of magnitude below the asked α),
        // then bisect between that and its double.
        let (mut lo, mut hi) = (0.0, alpha);
        let mut lo_eps = eps[0];
        for _ in 0..HALVINGS {
            let a = 0.5 * hi;
            if feasible(m, opts, a, &mut eps) {
                (lo, lo_eps) = (a, eps[0]);
                break;
            }
            hi = a;
        }
        if lo > 0.0 {
            for _ in 0..BISECTION_STEPS {
                let mid = 0.5 * (lo + hi);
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
