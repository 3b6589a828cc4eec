//! Frequency response and singular values of continuous and discrete systems.

use nalgebra::{Complex, DMatrix};

use super::error::{AnalysisError, Result};
use super::linalg::{singular_values_c, solve_c, to_complex, CMatrix};
use super::system::{DiscreteStateSpace, StateSpace};

/// G(s) = C (sI − A)⁻¹ B + D at a complex point `s` (shared by both time domains).
fn eval_at(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    s: Complex<f64>,
) -> Result<CMatrix> {
    let n = a.nrows();
    let mut m = to_complex(a).map(|z| -z);
    for i in 0..n {
        m[(i, i)] += s;
    }
    let x = solve_c(
        &m,
        &to_complex(b),
        "frequency response (sI − A is singular: pole on the evaluation point)",
    )?;
    Ok(to_complex(c) * x + to_complex(d))
}

fn check_omega(omega: f64) -> Result<()> {
    if omega.is_nan() {
        return Err(AnalysisError::InvalidParameter {
            name: "omega".into(),
            reason: "frequency is NaN".into(),
        });
    }
    Ok(())
}

impl StateSpace {
    /// Frequency response G(jω) = C (jωI − A)⁻¹ B + D (p×m complex), by one complex LU solve.
    ///
    /// `omega` in rad/s; ±∞ gives D. Works for unstable A too (it is just the transfer matrix).
    ///
    /// # Errors
    /// [`AnalysisError::Singular`] if jω is (numerically) an eigenvalue of A;
    /// [`AnalysisError::InvalidParameter`] for NaN.
    pub(crate) fn frequency_response(&self, omega: f64) -> Result<DMatrix<Complex<f64>>> {
        check_omega(omega)?;
        if omega.is_infinite() {
            return Ok(to_complex(self.d()));
        }
        eval_at(
            self.a(),
            self.b(),
            self.c(),
            self.d(),
            Complex::new(0.0, omega),
        )
    }

    /// All singular values of G(jω), descending (min(p, m) of them).
    ///
    /// # Errors
    /// As [`StateSpace::frequency_response`], plus SVD non-convergence.
    pub(crate) fn singular_values_at(&self, omega: f64) -> Result<Vec<f64>> {
        singular_values_c(&self.frequency_response(omega)?)
    }

    /// σ_max(G(jω)), the largest singular value (0 if there are no inputs or outputs).
    ///
    /// # Errors
    /// As [`StateSpace::singular_values_at`].
    pub fn sigma_max_at(&self, omega: f64) -> Result<f64> {
        Ok(self
            .singular_values_at(omega)?
            .first()
            .copied()
            .unwrap_or(0.0))
    }

    /// Singular values of G(jω) for each ω in `omegas` (each inner vector descending), for
    /// singular-value (sigma) plots.
    ///
    /// # Errors
    /// The first error met at any frequency.
    pub fn singular_value_sweep(&self, omegas: &[f64]) -> Result<Vec<Vec<f64>>> {
        omegas.iter().map(|&w| self.singular_values_at(w)).collect()
    }
}

impl DiscreteStateSpace {
    /// Frequency response G(e^{jθ}) at the normalized frequency θ (rad/sample).
    ///
    /// # Errors
    /// [`AnalysisError::Singular`] if e^{jθ} is an eigenvalue of A; invalid parameter for a
    /// non-finite θ.
    pub(crate) fn frequency_response_theta(&self, theta: f64) -> Result<DMatrix<Complex<f64>>> {
        if !theta.is_finite() {
            return Err(AnalysisError::InvalidParameter {
                name: "theta".into(),
                reason: format!("normalized frequency must be finite, got {theta}"),
            });
        }
        eval_at(
            self.a(),
            self.b(),
            self.c(),
            self.d(),
            Complex::new(theta.cos(), theta.sin()),
        )
    }

    /// σ_max(G(e^{jθ})) on the unit circle, θ in rad/sample.
    ///
    /// # Errors
    /// As [`DiscreteStateSpace::frequency_response_theta`].
    pub fn sigma_max_at_theta(&self, theta: f64) -> Result<f64> {
        Ok(singular_values_c(&self.frequency_response_theta(theta)?)?
            .first()
            .copied()
            .unwrap_or(0.0))
    }

    /// σ_max(G(e^{jω·dt})) for a physical frequency ω in rad/s.
    ///
    /// # Errors
    /// As [`DiscreteStateSpace::frequency_response_theta`].
    pub fn sigma_max_at(&self, omega: f64) -> Result<f64> {
        self.sigma_max_at_theta(omega * self.dt())
    }

    /// Singular values of G(e^{jω·dt}) for each ω (rad/s) in `omegas`, each descending.
    ///
    /// # Errors
    /// The first error met at any frequency.
    pub fn singular_value_sweep(&self, omegas: &[f64]) -> Result<Vec<Vec<f64>>> {
        omegas
            .iter()
            .map(|&w| singular_values_c(&self.frequency_response_theta(w * self.dt())?))
            .collect()
    }
}
