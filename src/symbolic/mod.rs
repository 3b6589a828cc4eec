//! Stage `symbolic`: the rigid-body dynamics as an expression graph.
//!
//! - [`graph`]: a hash-consed DAG over `f64` (constants, symbols, `+ − × ÷`, negation,
//!   sin, cos, sqrt) with constant folding and exact simplification; sharing is by
//!   construction, so common subexpressions are eliminated as the graph is built.
//!   Forward-mode ([`Graph::jacobian`]) and reverse-mode ([`Graph::gradient`])
//!   differentiation produce new expressions in the same graph.
//! - [`tape`]: outputs compiled to a linear instruction list over a register array.
//! - [`emit`]: straight-line, allocation-free, `no_std` Rust source.
//! - [`model`]: the model's kinematics and dynamics over symbols q, v (and optionally
//!   q̈, λ): frame points, constraint rows h(q), J(q), J̇v, the mass matrix H(q) (CRBA) and
//!   the bias c(q, v) (RNEA), for every joint kind of [`crate::model::JointKind`]
//!   (revolute, prismatic, planar, floating), so fixed, planar and floating bases.
//!
//! The symbolic quantities follow the numeric [`crate::dynamics`] conventions exactly
//! (world axes, local velocity coordinates for planar/floating joints, damping kept
//! apart from the Pinocchio-named quantities), and agree with them to round-off.

pub mod emit;
pub mod graph;
pub mod model;
pub mod tape;

pub use graph::{Expr, Graph, Node, OpCounts};
pub use model::SymbolicModel;
pub use tape::Tape;

/// Failures of the symbolic stage. Never a panic on user input.
#[derive(Debug, Clone, PartialEq, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum SymbolicError {
    /// An expression index outside its graph (an `Expr` from another graph).
    #[error("expression {0} does not belong to this graph")]
    #[diagnostic(code(hinfgen::symbolic::foreign_expr))]
    ForeignExpr(usize),
    /// A differentiation or tape input that is not a symbol.
    #[error("expression {0} is not a symbol")]
    #[diagnostic(code(hinfgen::symbolic::not_a_symbol))]
    NotASymbol(usize),
    /// An output depends on a symbol that is not an input of the tape or function.
    #[error("an output depends on symbol `{0}`, which is not an input")]
    #[diagnostic(code(hinfgen::symbolic::unbound_symbol))]
    UnboundSymbol(String),
    /// Wrong number of inputs or outputs.
    #[error("expected {expected} values, got {got}")]
    #[diagnostic(code(hinfgen::symbolic::inputs))]
    Inputs {
        /// The size required.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A register array not made by [`Tape::scratch`] for this tape.
    #[error("the register array has the wrong size for this tape (use Tape::scratch)")]
    #[diagnostic(code(hinfgen::symbolic::scratch))]
    Scratch,
    /// The model is inconsistent or a row refers to something missing.
    #[error("invalid model or constraint row: {0}")]
    #[diagnostic(code(hinfgen::symbolic::model))]
    Model(String),
    /// The model fails the dynamics stage's own validation.
    #[error("invalid model")]
    #[diagnostic(code(hinfgen::symbolic::invalid_model))]
    InvalidModel(#[from] crate::dynamics::DynamicsError),
    /// An emitted function name or argument is not a Rust identifier, or shapes disagree.
    #[error("cannot emit: {0}")]
    #[diagnostic(code(hinfgen::symbolic::emit))]
    Emit(String),
}
