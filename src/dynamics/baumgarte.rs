//! Baumgarte stabilization of the constraint drift, the corrector a simulated plant adds to
//! its KKT solve (docs/method.md §1): the acceleration-level constraint J q̈ + J̇v = 0 becomes
//!
//! ```text
//! J(q) q̈ + J̇v = −2α J(q) v − β² h(q)
//! ```
//!
//! so that h and J v, which integration lets drift, decay like a critically damped
//! oscillator instead of growing. The linearization's plant has none (its h and J v are
//! exactly zero on the manifold, where the corrector term vanishes).

/// Baumgarte gains of the constraint stabilization J q̈ + J̇v = −2α J v − β² h.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Baumgarte {
    /// Velocity gain α (1/s).
    pub alpha: f64,
    /// Position gain β (1/s).
    pub beta: f64,
}

impl Default for Baumgarte {
    /// α = β = 50 /s (the gains of the reference trajectories).
    fn default() -> Self {
        Baumgarte {
            alpha: 50.0,
            beta: 50.0,
        }
    }
}
