//! Continuous- and discrete-time state-space models with checked dimensions.

use nalgebra::DMatrix;

use super::error::{
    check_b_rows, check_c_columns, check_finite, check_period, check_square, dim_err, Result,
};

/// Checks the shapes of (A, B, C, D) and that every entry is finite.
fn check_abcd(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
) -> Result<()> {
    check_square("A", a)?;
    check_b_rows(a, b)?;
    check_c_columns(a, c)?;
    if d.nrows() != c.nrows() || d.ncols() != b.ncols() {
        return Err(dim_err(
            "D vs (C rows, B columns)",
            format!("{}x{}", c.nrows(), b.ncols()),
            format!("{}x{}", d.nrows(), d.ncols()),
        ));
    }
    check_finite("A", a)?;
    check_finite("B", b)?;
    check_finite("C", c)?;
    check_finite("D", d)?;
    Ok(())
}

/// The accessors of a system's matrices (A documented as `$a_doc`) and its dimensions.
macro_rules! abcd_accessors {
    ($a_doc:literal) => {
        #[doc = $a_doc]
        pub fn a(&self) -> &DMatrix<f64> {
            &self.a
        }
        /// Input matrix B (n×m).
        pub fn b(&self) -> &DMatrix<f64> {
            &self.b
        }
        /// Output matrix C (p×n).
        pub fn c(&self) -> &DMatrix<f64> {
            &self.c
        }
        /// Feed-through D (p×m).
        pub fn d(&self) -> &DMatrix<f64> {
            &self.d
        }
        /// Number of states n.
        pub fn n_states(&self) -> usize {
            self.a.nrows()
        }
        /// Number of inputs m.
        pub fn n_inputs(&self) -> usize {
            self.b.ncols()
        }
        /// Number of outputs p.
        pub fn n_outputs(&self) -> usize {
            self.c.nrows()
        }
    };
}

/// A continuous-time LTI system ẋ = A x + B u, y = C x + D u.
///
/// Invariant (checked by [`StateSpace::new`]): A is n×n, B is n×m, C is p×n, D is p×m, and all
/// entries are finite. n = 0 (a static gain) is allowed.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
}

impl StateSpace {
    /// Builds a system, checking dimensions and finiteness.
    ///
    /// # Errors
    /// [`AnalysisError::NotSquare`], [`AnalysisError::Dimension`] or [`AnalysisError::NonFinite`].
    pub fn new(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>, d: DMatrix<f64>) -> Result<Self> {
        check_abcd(&a, &b, &c, &d)?;
        Ok(Self { a, b, c, d })
    }

    /// Builds a strictly proper system (D = 0 of the right size).
    ///
    /// # Errors
    /// As [`StateSpace::new`].
    pub fn strictly_proper(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>) -> Result<Self> {
        let d = DMatrix::zeros(c.nrows(), b.ncols());
        Self::new(a, b, c, d)
    }

    abcd_accessors!("State matrix A (n×n).");
}

/// A discrete-time LTI system x⁺ = A x + B u, y = C x + D u with sample period `dt` seconds.
///
/// Invariant (checked by [`DiscreteStateSpace::new`]): the same shapes as [`StateSpace`], all
/// entries finite, and `dt` finite and > 0.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteStateSpace {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    dt: f64,
}

impl DiscreteStateSpace {
    /// Builds a discrete system, checking dimensions, finiteness and `dt > 0`.
    ///
    /// # Errors
    /// As [`StateSpace::new`], plus [`AnalysisError::InvalidParameter`] for a bad `dt`.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        dt: f64,
    ) -> Result<Self> {
        check_abcd(&a, &b, &c, &d)?;
        check_period(dt)?;
        Ok(Self { a, b, c, d, dt })
    }

    abcd_accessors!("State-transition matrix A (n×n).");
    /// Sample period in seconds (> 0).
    pub fn dt(&self) -> f64 {
        self.dt
    }
}
