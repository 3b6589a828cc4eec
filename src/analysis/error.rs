//! Error type shared by every routine of the `analysis` stage.

use thiserror::Error;

/// Why an analysis routine refused its input or could not finish.
///
/// Every public routine of [`crate::analysis`] returns `Result<_, AnalysisError>` instead of
/// panicking; the messages are written for the end user of the model compiler.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum AnalysisError {
    /// Two matrices that must fit together do not.
    #[error("dimension mismatch in {context}: expected {expected}, got {got}")]
    Dimension {
        /// Which matrix or product is wrong (e.g. "B rows vs A").
        context: String,
        /// The shape that was required.
        expected: String,
        /// The shape that was supplied.
        got: String,
    },
    /// A matrix that must be square is not.
    #[error("{what} must be square, got {rows}x{cols}")]
    NotSquare {
        /// Name of the matrix.
        what: String,
        /// Number of rows supplied.
        rows: usize,
        /// Number of columns supplied.
        cols: usize,
    },
    /// An entry is NaN or infinite.
    #[error("{what} contains a non-finite entry (NaN or infinity)")]
    NonFinite {
        /// Name of the matrix.
        what: String,
    },
    /// A parameter (tolerance, time step, frequency, …) is outside its valid range.
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// Name of the parameter.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The continuous system is not Hurwitz stable, so its H∞ norm (or L2 response) is infinite.
    #[error(
        "system is not stable (spectral abscissa {abscissa:.3e} ≥ −{margin:.1e}): the H∞ norm / L2 gain is infinite"
    )]
    UnstableContinuous {
        /// max Re λ(A).
        abscissa: f64,
        /// The stability margin that was required.
        margin: f64,
    },
    /// The discrete system is not Schur stable, so its H∞ norm is infinite.
    #[error(
        "discrete system is not Schur stable (spectral radius {radius:.6} ≥ 1 − {margin:.1e}): the H∞ norm is infinite"
    )]
    UnstableDiscrete {
        /// max |λ(A)|.
        radius: f64,
        /// The stability margin that was required.
        margin: f64,
    },
    /// A linear system that must be solved is (numerically) singular.
    #[error("singular linear system in {context}")]
    Singular {
        /// Where the singular solve happened.
        context: String,
    },
    /// An iterative algorithm did not converge.
    #[error("{algorithm} did not converge after {iterations} iterations{detail}")]
    NoConvergence {
        /// Which algorithm.
        algorithm: String,
        /// How many iterations were run.
        iterations: usize,
        /// Extra information (for instance the bracket reached so far), may be empty.
        detail: String,
    },
}

/// Short alias used throughout the stage.
pub type Result<T> = std::result::Result<T, AnalysisError>;

pub(crate) fn dim_err(context: &str, expected: String, got: String) -> AnalysisError {
    AnalysisError::Dimension {
        context: context.to_string(),
        expected,
        got,
    }
}

pub(crate) fn check_square(what: &str, m: &nalgebra::DMatrix<f64>) -> Result<()> {
    if m.nrows() != m.ncols() {
        return Err(AnalysisError::NotSquare {
            what: what.to_string(),
            rows: m.nrows(),
            cols: m.ncols(),
        });
    }
    Ok(())
}

pub(crate) fn check_finite(what: &str, m: &nalgebra::DMatrix<f64>) -> Result<()> {
    if m.iter().any(|x| !x.is_finite()) {
        return Err(AnalysisError::NonFinite {
            what: what.to_string(),
        });
    }
    Ok(())
}

/// B has as many rows as A (n).
pub(crate) fn check_b_rows(a: &nalgebra::DMatrix<f64>, b: &nalgebra::DMatrix<f64>) -> Result<()> {
    check_count("B rows vs A", "rows", a.nrows(), b.nrows())
}

/// C has as many columns as A has rows (n).
pub(crate) fn check_c_columns(
    a: &nalgebra::DMatrix<f64>,
    c: &nalgebra::DMatrix<f64>,
) -> Result<()> {
    check_count("C columns vs A", "columns", a.nrows(), c.ncols())
}

/// `got` `unit` (rows, columns) where `want` are required.
fn check_count(context: &str, unit: &str, want: usize, got: usize) -> Result<()> {
    if got != want {
        return Err(dim_err(
            context,
            format!("{want} {unit}"),
            format!("{got} {unit}"),
        ));
    }
    Ok(())
}

/// A sample period is finite and > 0.
pub(crate) fn check_period(dt: f64) -> Result<()> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(AnalysisError::InvalidParameter {
            name: "dt".into(),
            reason: format!("sample period must be finite and > 0, got {dt}"),
        });
    }
    Ok(())
}
