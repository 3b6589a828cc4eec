//! What `[synthesis] tune = "auto"` chose, as data (the search itself is the main job's,
//! `job::tune`, since every candidate must pass the gate): stored in `design.json` under
//! `tuning` and shown in REPORT.md and by the CLI.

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
