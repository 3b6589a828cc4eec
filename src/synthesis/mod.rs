//! Stage `synthesis`: Theorem 1's LMI on Clarabel, the ε search, gain recovery.

pub mod lmi;
pub mod sdp;
pub mod search;
pub mod theorem1;

pub use theorem1::{solve, DirectSolver, Gains, SolveOptions, SolveOutcome, SolveStatus, Solver};
