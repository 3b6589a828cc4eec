//! The design pipeline: linearize → structural checks → ε search on Theorem 1 →
//! independent verification. Only a verified candidate becomes a [`Design`].
//!
//! - `options`: [`DesignOptions`], what steers a design;
//! - `acceptance`: when a solve is a candidate, which candidate is taken
//!   ([`Rejected`] the others) and its re-verification sampled at the crate's rate;
//! - `error`: [`DesignError`], each with its numbers and help, and [`weak_control_note`];
//! - `decay_limit`: the largest feasible `min_decay_rate` when the asked one is not;
//! - `json`: the stable JSON of a design ([`DesignJson`]).

use crate::analysis::sampled::{DiscreteController, DiscretePlant, SampledVerification};
use crate::analysis::verify::{DesignGains, Verification};
use crate::linearize::{self, Linearization};
use crate::model::Model;
use crate::spec::CheckedSpec;
use crate::synthesis::search::{search, SearchResult};
use crate::synthesis::{solve, SolveOutcome};

mod acceptance;
pub mod contact_margin;
mod decay_limit;
mod error;
mod json;
mod options;
pub mod tuning;

/// What [`DesignError::Sampled`] holds, for callers that tell its cases apart (the tuner).
pub use crate::analysis::sampled::SampledError;
pub use acceptance::{Rejected, Rejection, REPRODUCIBILITY_STEP, REPRODUCIBILITY_TOLERANCE};
pub use error::{
    weak_control_note, DecayRateInfeasible, DesignError, IllPosed, NoSolution, WEAK_CONTROL_MARGIN,
};
pub use json::{ClosedLoopJson, DesignJson, TimingsJson};
pub use options::DesignOptions;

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
    /// The largest pushes the sampled linear loop keeps every foot on the floor under
    /// ([`contact_margin::contact_margin`]); `None` without ground contacts.
    pub contact_margin: Option<contact_margin::ContactMargin>,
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
    /// The same loop with the step's matrices rounded to f32 (an f32 crate's loop).
    pub rounded: crate::analysis::rounded::RoundedVerification,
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
        return Err(error::ill_posed(spec, &lin));
    }
    if let Some(e) = error::grid_too_large(&opts.search) {
        return Err(e);
    }
    let m = &lin.model;
    let evaluate = |eps: f64| -> (SolveOutcome, Option<f64>) {
        let out = solve(m, eps, &opts.solve);
        let accepted = acceptance::accepted_gamma(m, &out, &opts.solve);
        (out, accepted)
    };
    let result = search(&opts.search, evaluate, progress);
    let (chosen, rejected) = acceptance::choose(m, &result, &opts.solve);
    if let Some(c) = chosen {
        let sampled = acceptance::sampled_design(
            m,
            design_gains(c.gains),
            c.gamma,
            opts,
            clamps(model, spec),
        )?;
        let contact_margin =
            contact_margin::contact_margin(&lin, &sampled, contact_margin::HORIZON_S);
        return Ok(Design {
            contact_margin,
            gains: c.gains.clone(),
            chosen: c.outcome.clone(),
            verification: c.verification,
            sampled,
            search: result.clone(),
            linearization: lin,
            rejected,
        });
    }
    if let Some(r) = rejected.first() {
        return Err(error::verification_failed(r.epsilon, &r.reason, &lin));
    }
    if opts.solve.decay_rate > 0.0 {
        return Err(if opts.diagnose_failures {
            error::decay_rate_infeasible(m, opts, &result)
        } else {
            error::decay_rate_infeasible_plain(opts, &result)
        });
    }
    Err(error::no_solution(spec, &lin, opts, &result))
}

/// Whether the crate clamps its torque: `[codegen] saturate` and some actuated coordinate
/// with an effort limit (as the stored design's `saturates`).
fn clamps(model: &Model, spec: &CheckedSpec) -> bool {
    spec.spec.codegen.saturate
        && spec
            .actuated
            .iter()
            .any(|&v| model.effort_limit(v).is_some())
}

/// The gains of a solve in the form the analysis stage takes.
pub fn design_gains(g: &crate::synthesis::Gains) -> DesignGains<'_> {
    DesignGains {
        k_r: &g.k_r,
        k_rho: &g.k_rho,
        l: &g.l,
    }
}

impl Design {
    /// γ of the chosen design.
    pub fn gamma(&self) -> f64 {
        self.chosen.gamma.unwrap_or(f64::NAN)
    }
}
