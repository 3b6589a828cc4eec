//! What steers a design: the linearization, solve and search options, the crate's rate,
//! and whether a sampled loop may exceed the certified bound.

use crate::linearize::LinearizeOptions;
use crate::spec::CheckedSpec;
use crate::synthesis::search::SearchOptions;
use crate::synthesis::SolveOptions;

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
    /// Whether a failure is explained with probes of what would have worked (the
    /// largest feasible decay rate, the sample rate that holds γ; default on).
    /// `tune = "auto"` turns it off: its candidates' failures are verdicts, and it probes
    /// by designing; so does the main job's baseline, which records only the verdict.
    pub diagnose_failures: bool,
    /// The crate's scalar type: with f32, a loop that rounding breaks is an error (with f64
    /// the rounded loop is only reported).
    pub scalar: crate::spec::Scalar,
}

impl Default for DesignOptions {
    fn default() -> Self {
        DesignOptions {
            linearize: LinearizeOptions::default(),
            solve: SolveOptions::default(),
            search: SearchOptions::default(),
            sample_rate_hz: crate::spec::DEFAULT_SAMPLE_RATE_HZ,
            allow_sampled_excess: false,
            diagnose_failures: true,
            scalar: crate::spec::Scalar::F64,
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
        solve.solver = s.solver;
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
            diagnose_failures: true,
            scalar: spec.spec.codegen.scalar,
        }
    }
}
