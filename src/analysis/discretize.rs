//! Zero-order-hold discretization.

use nalgebra::DMatrix;

use super::error::{check_b_rows, check_finite, check_period, check_square, Result};
use super::expm::expm;
use super::system::{DiscreteStateSpace, StateSpace};

/// Zero-order hold of (A, B) with period `dt`: returns (Φ, Γ) = (e^{A·dt}, ∫₀^dt e^{Aτ}dτ·B),
/// read off as the blocks of expm([[A, B], [0, 0]]·dt), which is exact up to the accuracy of
/// [`expm`] (no inverse of A is needed, so singular A is fine).
///
/// # Errors
/// Shape errors, non-finite entries, `dt` not finite or ≤ 0, expm failure.
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, dt: f64) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    check_square("A", a)?;
    check_finite("A", a)?;
    check_finite("B", b)?;
    check_b_rows(a, b)?;
    let n = a.nrows();
    check_period(dt)?;
    let m = b.ncols();
    let mut big = DMatrix::<f64>::zeros(n + m, n + m);
    big.view_mut((0, 0), (n, n)).copy_from(&(a * dt));
    big.view_mut((0, n), (n, m)).copy_from(&(b * dt));
    let e = expm(&big)?;
    Ok((
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    ))
}

/// Zero-order-hold discretization of a full system: (Φ, Γ, C, D) with period `dt`.
///
/// # Errors
/// As [`zoh`].
pub fn c2d_zoh(sys: &StateSpace, dt: f64) -> Result<DiscreteStateSpace> {
    let (phi, gamma) = zoh(sys.a(), sys.b(), dt)?;
    DiscreteStateSpace::new(phi, gamma, sys.c().clone(), sys.d().clone(), dt)
}

impl StateSpace {
    /// [`c2d_zoh`] as a method.
    ///
    /// # Errors
    /// As [`zoh`].
    pub fn discretize_zoh(&self, dt: f64) -> Result<DiscreteStateSpace> {
        c2d_zoh(self, dt)
    }
}
