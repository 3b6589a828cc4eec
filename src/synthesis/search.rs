//! The ε search (docs/method.md §6): Theorem 1 fixes ε, so γ*(ε) is minimized over ε.
//!
//! - `grid`: the paper's Remark 2, κ ∈ (0, 1) in steps (default 0.001), ε = κ/(1 − κ),
//!   restricted to the ε range; solved in parallel (rayon).
//! - `auto`: a coarse log-spaced bracket (9 points, solved from the low end one wave of
//!   threads at a time, and cut short once γ has clearly risen away from its best:
//!   [`risen_away`]) followed by a bisection on log ε around the best bracket point, two
//!   solves at a time, to a relative width of 2 % in ε or γ agreement of 1e-3 (see
//!   [`refine`]); none when the bracket has risen away from the range's low end itself. γ*(ε) is not guaranteed unimodal; the bracket
//!   makes the search robust to infeasible stretches, and the tests compare it with a
//!   dense grid.
//!
//! The evaluation closure decides what counts: it returns a γ only for a candidate the
//! caller accepts (a `Solved` status, or an `AlmostSolved` one that verification confirmed).

use std::collections::BTreeMap;
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use super::theorem1::{SolveOutcome, SolveStatus};

/// Which search: the spec's option itself (`auto`, `grid`).
pub use crate::spec::Search as SearchKind;

/// Search settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchOptions {
    pub kind: SearchKind,
    /// κ step of the grid.
    pub kappa_step: f64,
    /// ε range searched (inclusive).
    pub epsilon_range: (f64, f64),
    /// Points of the coarse log bracket of `auto`.
    pub bracket_points: usize,
}

impl Default for SearchOptions {
    fn default() -> Self {
        SearchOptions {
            kind: SearchKind::Auto,
            kappa_step: 0.001,
            epsilon_range: (1e-5, 1.0),
            bracket_points: 9,
        }
    }
}

/// One evaluated ε.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trial {
    pub epsilon: f64,
    pub status: SolveStatus,
    /// Accepted γ (None when no accepted candidate).
    pub gamma: Option<f64>,
    /// Interior point iterations of the solve.
    pub iterations: u32,
    pub solve_ms: f64,
}

/// What the search found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchResult {
    /// The accepted outcome with the smallest γ.
    pub best: Option<SolveOutcome>,
    /// Every accepted outcome, by increasing γ (the caller verifies them in this order).
    pub candidates: Vec<SolveOutcome>,
    /// Every ε tried, in the order tried.
    pub trials: Vec<Trial>,
    /// Count of statuses over all solves.
    pub statuses: BTreeMap<SolveStatus, usize>,
    pub search_ms: f64,
}

impl SearchResult {
    /// (status name, count), in the alphabetical order of the names: the order every
    /// presenter prints (CLI, report, JSON).
    pub fn statuses_by_name(&self) -> Vec<(&'static str, usize)> {
        let mut out: Vec<(&'static str, usize)> =
            self.statuses.iter().map(|(k, n)| (k.name(), *n)).collect();
        out.sort();
        out
    }

    pub fn solves(&self) -> usize {
        self.trials.len()
    }
    /// Interior point iterations over all solves: the search's cost independent of the
    /// machine's load.
    pub fn iterations(&self) -> u64 {
        self.trials.iter().map(|t| u64::from(t.iterations)).sum()
    }
    /// Mean time of one solve (ms).
    pub fn per_solve_ms(&self) -> f64 {
        if self.trials.is_empty() {
            return 0.0;
        }
        self.trials.iter().map(|t| t.solve_ms).sum::<f64>() / self.trials.len() as f64
    }
}

/// The ε values of the paper's κ grid inside the range.
/// κ = ε/(1 + ε), the paper's grid variable (Remark 2) for a given ε.
pub fn kappa_of(epsilon: f64) -> f64 {
    epsilon / (1.0 + epsilon)
}

/// ε = κ/(1 − κ), the inverse of [`kappa_of`].
pub(crate) fn epsilon_of(kappa: f64) -> f64 {
    kappa / (1.0 - kappa)
}

/// The largest grid a design may run (solves): a grid beyond it is refused up front,
/// with its size, instead of running for hours or exhausting memory.
pub(crate) const MAX_GRID_SOLVES: usize = 20_000;

/// How many solves [`kappa_grid`] would give, counted without building it.
pub(crate) fn kappa_grid_len(step: f64, range: (f64, f64)) -> usize {
    let valid = step > 0.0 && step < 1.0 && range.0 <= range.1;
    if !valid {
        return 0;
    }
    // κ = k·step covers [κ(ε_lo), κ(ε_hi)] (κ < 1).
    let k_lo = (kappa_of(range.0.max(0.0)) / step).ceil().max(1.0);
    let k_hi = (kappa_of(range.1) / step)
        .floor()
        .min((1.0 / step).ceil() - 1.0);
    if k_hi < k_lo {
        0
    } else {
        let n = k_hi - k_lo + 1.0;
        if n >= usize::MAX as f64 {
            usize::MAX
        } else {
            n as usize
        }
    }
}

/// The paper's grid: κ = step, 2·step, … < 1, as ε = κ/(1 − κ) within `range`.
pub(crate) fn kappa_grid(step: f64, range: (f64, f64)) -> Vec<f64> {
    let mut out = Vec::new();
    if !(step > 0.0 && step < 1.0) {
        return out;
    }
    let mut k = 1usize;
    loop {
        let kappa = k as f64 * step;
        if kappa >= 1.0 {
            break;
        }
        let eps = epsilon_of(kappa);
        if eps > range.1 {
            break;
        }
        if eps >= range.0 {
            out.push(eps);
        }
        k += 1;
    }
    out
}

/// `count` log-spaced points over the range (both ends included).
pub fn log_points(range: (f64, f64), count: usize) -> Vec<f64> {
    let (a, b) = (range.0.ln(), range.1.ln());
    if count < 2 {
        return vec![range.0];
    }
    (0..count)
        .map(|i| (a + (b - a) * i as f64 / (count - 1) as f64).exp())
        .collect()
}

struct Recorder {
    trials: Vec<Trial>,
    best: Option<SolveOutcome>,
    candidates: Vec<SolveOutcome>,
}

impl Recorder {
    fn record(&mut self, outcome: SolveOutcome, accepted: Option<f64>) {
        self.trials.push(Trial {
            epsilon: outcome.epsilon,
            status: outcome.status,
            gamma: accepted,
            iterations: outcome.iterations,
            solve_ms: outcome.solve_ms,
        });
        if let Some(g) = accepted {
            let mut c = outcome.clone();
            c.gamma = Some(g);
            self.candidates.push(c);
            let better = match &self.best {
                Some(b) => g < b.gamma.unwrap_or(f64::INFINITY),
                None => true,
            };
            if better {
                let mut o = outcome;
                o.gamma = Some(g);
                self.best = Some(o);
            }
        }
    }
}

/// Runs the search. `evaluate(ε)` solves at ε and returns the outcome with the γ it
/// accepts (None to reject a candidate). `progress` is called after each solve with
/// (done, total-or-0-if-unknown).
pub fn search<F, P>(opts: &SearchOptions, evaluate: F, progress: P) -> SearchResult
where
    F: Fn(f64) -> (SolveOutcome, Option<f64>) + Sync,
    P: Fn(usize, usize) + Sync,
{
    let start = Instant::now();
    let mut rec = Recorder {
        trials: Vec::new(),
        best: None,
        candidates: Vec::new(),
    };
    let done = std::sync::atomic::AtomicUsize::new(0);
    let run_parallel = |eps: &[f64], total: usize| -> Vec<(SolveOutcome, Option<f64>)> {
        eps.par_iter()
            .map(|&e| {
                let r = evaluate(e);
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress(d, total);
                r
            })
            .collect()
    };
    match opts.kind {
        SearchKind::Grid => {
            let eps = kappa_grid(opts.kappa_step, opts.epsilon_range);
            for (o, g) in run_parallel(&eps, eps.len()) {
                rec.record(o, g);
            }
        }
        SearchKind::Auto => {
            let all = log_points(opts.epsilon_range, opts.bracket_points.max(3));
            // From the low end in waves of one point per thread, stopping at the first
            // point where γ has clearly risen away from its best ([`risen_away`]); the
            // points a wave solved beyond it are dropped, so the trials are the same on any
            // number of cores.
            let wave = rayon::current_num_threads().max(2);
            let mut results: Vec<(SolveOutcome, Option<f64>)> = Vec::new();
            let mut stop = None;
            while results.len() < all.len() && stop.is_none() {
                let from = results.len();
                let to = (from + wave).min(all.len());
                results.extend(run_parallel(&all[from..to], 0));
                let gammas: Vec<Option<f64>> = results.iter().map(|r| r.1).collect();
                stop = (from..to).find(|&k| risen_away(&gammas[..=k]));
            }
            if let Some(k) = stop {
                results.truncate(k + 1);
            }
            let eps = &all[..results.len()];
            let gammas: Vec<Option<f64>> = results.iter().map(|r| r.1).collect();
            for (o, g) in results {
                rec.record(o, g);
            }
            let best_i = best_accepted(&gammas);
            // Risen away from the range's low end itself: γ climbs at least 3× over three
            // or more bracket points from ε_min, each above the one before, so the minimum
            // over the range is the end, which a round between it and its neighbour (4.2×
            // in ε) would only confirm (it did on every shipped robot: solo12 0.294073 at
            // 1e-5, then 0.294523 and 0.296582 inside, 0.300091 at the neighbour).
            let end_is_best = best_i == Some(0) && stop.is_some();
            if let (Some(i), false) = (best_i, end_is_best) {
                // The bracket's best and its neighbours (log ε, γ or +∞ if rejected).
                let mut known: Vec<(f64, f64)> = (i.saturating_sub(1)..=(i + 1).min(eps.len() - 1))
                    .map(|k| (eps[k].ln(), gammas[k].unwrap_or(f64::INFINITY)))
                    .collect();
                refine(&mut rec, &mut known, &run_parallel);
            }
        }
    }
    let mut statuses = BTreeMap::new();
    for t in &rec.trials {
        *statuses.entry(t.status).or_insert(0) += 1;
    }
    rec.candidates.sort_by(|a, b| {
        a.gamma
            .unwrap_or(f64::INFINITY)
            .total_cmp(&b.gamma.unwrap_or(f64::INFINITY))
    });
    SearchResult {
        best: rec.best,
        candidates: rec.candidates,
        trials: rec.trials,
        statuses,
        search_ms: start.elapsed().as_secs_f64() * 1e3,
    }
}

/// How far above its best the bracket's γ must have climbed before the rest of the
/// bracket is skipped ([`risen_away`]). 3: solo12's design without its loads and decay
/// rate rises 0.2936 … 0.2936, 0.3002, 0.9702 (3.3×) over six points, then its solver
/// fails at the seventh; with 4 the bracket ran whole (11 solves for the same best ε, 6
/// now). No shipped robot's γ(ε) dips after a 3× rise.
pub(crate) const RISEN_AWAY: f64 = 3.0;

/// Whether the bracket's points so far (`gammas`, by increasing ε; `None` rejected) say the
/// rest cannot hold the minimum: from the best point on, at least two more, every one
/// accepted and each above the one before, the last [`RISEN_AWAY`] times the best. The
/// refinement already trusts such a rise at an end of the range ([`refine`]); the shipped
/// robots' γ(ε) rises like this from ε = 1e-5 (solo12 0.294, 0.300, 0.340, 1.197), and
/// bolt's, which falls first and has rejected points at both ends, never stops early.
fn risen_away(gammas: &[Option<f64>]) -> bool {
    let Some(best) = best_accepted(gammas) else {
        return false;
    };
    let after: Option<Vec<f64>> = gammas[best..].iter().copied().collect();
    let Some(after) = after else { return false };
    after.len() >= 3
        && after.windows(2).all(|w| w[1] > w[0])
        && after[after.len() - 1] >= RISEN_AWAY * after[0]
}

/// Refines the bracket's best over log ε, two solves at a time (one per core): each round
/// solves the midpoints between the best point and its two neighbours (at a bracket end,
/// the thirds towards its one neighbour), so the bracket around the best halves per round
/// (golden section, one solve at a time, shrinks it by 0.618 per solve). A rejected point
/// counts as +∞, so the bracket moves away from it. Stops at a 2 % wide bracket in ε
/// (0.02 in log ε) or when both neighbours' γ agree with the best to 1e-3: near its
/// minimum γ(ε) is flat, so the bracket's best is then within a small fraction of a
/// percent of the minimum (the tests compare with a dense grid). The first round always
/// runs.
fn refine<R>(rec: &mut Recorder, known: &mut Vec<(f64, f64)>, run_parallel: &R)
where
    R: Fn(&[f64], usize) -> Vec<(SolveOutcome, Option<f64>)>,
{
    for round in 0..40 {
        let b = sort_and_best(known);
        let (x, g) = known[b];
        let left = b.checked_sub(1).map(|k| known[k]);
        let right = known.get(b + 1).copied();
        let width = right.map_or(x, |r| r.0) - left.map_or(x, |l| l.0);
        let flat = |p: Option<(f64, f64)>| p.is_none_or(|p| (p.1 - g).abs() <= 1e-3 * g);
        // At least one round: the bracket's points are too far apart to call γ flat.
        if width < 0.02 || (round > 0 && g.is_finite() && flat(left) && flat(right)) {
            return;
        }
        // At an end of the range, after a round: γ rising away from the end over the three
        // points nearest it says the minimum is the end itself (the shipped robots' γ(ε)
        // is increasing, docs/method.md §6), which refining towards the interior cannot beat.
        let at_end = left.is_none() || right.is_none();
        let rising = match (b, known.len()) {
            (0, len) if len >= 3 => known[1].1 < known[2].1,
            (k, len) if k + 1 == len && len >= 3 => known[k - 1].1 < known[k - 2].1,
            _ => false,
        };
        if round > 0 && at_end && g.is_finite() && rising {
            return;
        }
        let next = match (left, right) {
            (Some(l), Some(r)) => vec![(l.0 + x) / 2.0, (x + r.0) / 2.0],
            (None, Some(r)) => vec![x + (r.0 - x) / 3.0, x + 2.0 * (r.0 - x) / 3.0],
            (Some(l), None) => vec![l.0 + (x - l.0) / 3.0, l.0 + 2.0 * (x - l.0) / 3.0],
            (None, None) => return,
        };
        let eps: Vec<f64> = next.iter().map(|v| v.exp()).collect();
        for (k, (o, gamma)) in run_parallel(&eps, 0).into_iter().enumerate() {
            rec.record(o, gamma);
            known.push((next[k], gamma.unwrap_or(f64::INFINITY)));
        }
        // Only the best's neighbourhood matters from here on.
        let b = sort_and_best(known);
        // At an end, two points beyond it are kept (for the rising test above).
        let keep = if b == 0 {
            0..3.min(known.len())
        } else if b + 1 == known.len() {
            b.saturating_sub(2)..known.len()
        } else {
            b - 1..b + 2
        };
        *known = known[keep].to_vec();
    }
}

/// The index of the smallest accepted γ (the first of equals), `None` when none is.
fn best_accepted(gammas: &[Option<f64>]) -> Option<usize> {
    (0..gammas.len())
        .filter_map(|i| gammas[i].map(|g| (i, g)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// Sorts the (log ε, γ) points by log ε and returns the index of the lowest γ (the first
/// of equals; 0 for none).
fn sort_and_best(known: &mut [(f64, f64)]) -> usize {
    known.sort_by(|a, b| a.0.total_cmp(&b.0));
    (0..known.len())
        .min_by(|&i, &j| known[i].1.total_cmp(&known[j].1))
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fake(eps: f64) -> (SolveOutcome, Option<f64>) {
        // γ(ε) with a minimum at ε = 0.02 and infeasibility above ε = 0.5
        let feasible = eps <= 0.5;
        let g = 0.1 + (eps.ln() - 0.02f64.ln()).powi(2);
        let o = SolveOutcome {
            epsilon: eps,
            status: if feasible {
                SolveStatus::Solved
            } else {
                SolveStatus::PrimalInfeasible
            },
            gamma: feasible.then_some(g),
            gains: None,
            iterations: 10,
            solve_ms: 1.0,
            lmi_size: 4,
            fell_back_from: None,
        };
        (o, feasible.then_some(g))
    }

    #[test]
    fn the_grid_size_is_known_without_building_the_grid() {
        for (step, range) in [
            (0.001, (0.0, 0.5)),
            (0.001, (1e-5, 1.0)),
            (0.01, (0.02, 0.3)),
            (0.003, (0.1, 1e9)),
            (0.25, (0.0, 1e9)),
        ] {
            let n = kappa_grid(step, range).len();
            let m = kappa_grid_len(step, range);
            // Rounding of k·step at the ends may move one point.
            assert!(n.abs_diff(m) <= 1, "{step} {range:?}: {n} vs {m}");
        }
        assert!(kappa_grid_len(1e-9, (1e-5, 1.0)) > 400_000_000);
        assert_eq!(kappa_grid_len(0.0, (0.0, 1.0)), 0);
    }

    #[test]
    fn kappa_grid_is_the_papers() {
        let g = kappa_grid(0.001, (0.0, 0.5));
        assert!((g[0] - 0.001 / 0.999).abs() < 1e-15);
        assert!(*g.last().unwrap() <= 0.5);
        assert_eq!(g.len(), 333);
    }

    #[test]
    fn auto_finds_the_grid_minimum_with_fewer_solves() {
        let grid = search(
            &SearchOptions {
                kind: SearchKind::Grid,
                ..Default::default()
            },
            fake,
            |_, _| {},
        );
        let auto = search(&SearchOptions::default(), fake, |_, _| {});
        let (g, a) = (
            grid.best.as_ref().unwrap().gamma.unwrap(),
            auto.best.as_ref().unwrap().gamma.unwrap(),
        );
        assert!(a <= g * 1.01, "auto {a} grid {g}");
        assert!(
            auto.solves() * 10 <= grid.solves(),
            "{} vs {}",
            auto.solves(),
            grid.solves()
        );
        assert!(grid.statuses[&SolveStatus::PrimalInfeasible] > 0);
    }

    fn rising(eps: f64) -> (SolveOutcome, Option<f64>) {
        // γ(ε) increasing over the whole range, like the shipped robots' with gain bounds.
        let g = 0.005 * (1.0 + eps.sqrt());
        let (mut o, _) = fake(0.02);
        o.epsilon = eps;
        o.status = SolveStatus::Solved;
        o.gamma = Some(g);
        (o, Some(g))
    }

    #[test]
    fn a_minimum_at_the_end_of_the_range_costs_one_round() {
        let auto = search(&SearchOptions::default(), rising, |_, _| {});
        let best = auto.best.as_ref().unwrap();
        assert!((best.epsilon - 1e-5).abs() < 1e-15);
        // the bracket (9, never 3× above its best: all of it) and one round of two
        assert_eq!(auto.solves(), 11);
    }

    fn steep(eps: f64) -> (SolveOutcome, Option<f64>) {
        // γ(ε) rising steeply from the low end (×3.6 over four points; the quadruped's
        // rises ×7.7 over three)
        let g = 0.05 * (eps / 1e-5).powf(0.3);
        let (mut o, _) = rising(eps);
        o.gamma = Some(g);
        (o, Some(g))
    }

    #[test]
    fn a_bracket_risen_away_from_the_low_end_stops_there() {
        let auto = search(&SearchOptions::default(), steep, |_, _| {});
        // 1e-5, 4.2e-5, 1.8e-4 (×2.4), 7.5e-4 (×3.6 ≥ 3): stop, the low end itself best,
        // so no refinement
        assert_eq!(auto.solves(), 4, "{:?}", auto.trials);
        let best = auto.best.as_ref().unwrap();
        assert!((best.epsilon - 1e-5).abs() < 1e-15);
        // the full bracket finds the same best and the same refinement
        let full: Vec<f64> = log_points((1e-5, 1.0), 9);
        let g: Vec<Option<f64>> = full.iter().map(|&e| steep(e).1).collect();
        assert!(!risen_away(&g[..3]) && risen_away(&g[..4]));
    }

    /// Risen away from an interior best (the bracket's second point): the bracket stops,
    /// and the refinement still runs around that best.
    #[test]
    fn a_bracket_risen_away_from_an_interior_best_is_refined() {
        let valley = |eps: f64| {
            let x = eps / 4.21697e-5;
            let g = 0.05 * (x.powf(0.8) + x.powf(-0.8));
            let (mut o, _) = rising(eps);
            o.gamma = Some(g);
            (o, Some(g))
        };
        let auto = search(&SearchOptions::default(), valley, |_, _| {});
        // 4 bracket points (stopped at 7.5e-4, ×5 its best), then at least one round of two
        assert!(auto.solves() >= 6, "{:?}", auto.trials);
        assert!(auto.trials[4].epsilon < 1.8e-4, "{:?}", auto.trials);
        let best = auto.best.as_ref().unwrap();
        assert!(
            (best.epsilon / 4.21697e-5 - 1.0).abs() < 0.05,
            "{}",
            best.epsilon
        );
    }

    #[test]
    fn a_dip_or_a_rejected_point_after_the_best_keeps_the_bracket_going() {
        // falling then rising (bolt's shape): the best moves, the rise is counted from it
        assert!(!risen_away(&[
            Some(50.0),
            Some(12.0),
            Some(2.9),
            Some(10.8)
        ]));
        assert!(risen_away(&[
            Some(50.0),
            Some(12.0),
            Some(2.9),
            Some(10.8),
            Some(12.0)
        ]));
        // a rejected point beyond the best: not a rise
        assert!(!risen_away(&[Some(1.0), None, Some(5.0), Some(9.0)]));
        // not yet 3× the best
        assert!(!risen_away(&[Some(1.0), Some(1.5), Some(2.9)]));
        assert!(!risen_away(&[None, None, None]));
    }

    #[test]
    fn refinement_solves_two_points_per_round() {
        let auto = search(&SearchOptions::default(), fake, |_, _| {});
        // 8 bracket points (the ninth, ε = 1, is skipped: at ε = 0.237 γ is 23× its best
        // of ε = 0.0133), then pairs.
        let bracket = log_points((1e-5, 1.0), 9);
        let tried = |e: f64| auto.trials.iter().any(|t| t.epsilon == e);
        assert!(bracket[..8].iter().all(|&e| tried(e)) && !tried(bracket[8]));
        assert_eq!((auto.solves() - 8) % 2, 0);
        let g = auto.best.as_ref().unwrap().gamma.unwrap();
        assert!(g <= 0.1 * 1.001, "{g}");
    }
}
