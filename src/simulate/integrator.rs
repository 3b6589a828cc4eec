//! Fixed-step classical Runge–Kutta (RK4) on the configuration manifold.
//!
//! The state is (q, v): q ∈ ℝ^{n_q} on the model's configuration space, v ∈ ℝ^{n_v} in its
//! velocity coordinates. Stages move q with [`crate::dynamics::integrate`] (q ⊕ v·dt), so
//! for revolute and prismatic joints (a vector space) this is exactly the classical RK4;
//! for planar and floating joints it is the usual Lie-group RK4 with the increments
//! combined in the tangent space at q (the stage velocities are not transported, which
//! costs nothing at the step sizes of a controller sample).

use nalgebra::DVector;

use crate::dynamics::{self, ConstrainedPlant, DynamicsError, RobotPlant};

/// The times (as fractions of the step) at which w is evaluated for the four RK4 stages:
/// the classical (0, ½, ½, 1).
pub(crate) const CLASSICAL_STAGES: [f64; 4] = [0.0, 0.5, 0.5, 1.0];

/// One RK4 step of length `h` (s) from (q, v) at time `t` with the torque `tau` (n_u)
/// held and the disturbance evaluated into `wbuf` (n_w) as `w(t + st[i]·h)` for stage i
/// (use [`CLASSICAL_STAGES`]). `first`, when given, is the first stage's acceleration
/// at (q, v, tau, w(t + st₀·h)) already computed (bit for bit what this step would).
///
/// # Errors
/// When an acceleration or a step on the manifold cannot be evaluated (the run has
/// failed).
#[allow(clippy::too_many_arguments)]
pub(crate) fn rk4_step(
    plant: &RobotPlant<'_>,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
    w: &dyn Fn(f64, &mut [f64]),
    wbuf: &mut DVector<f64>,
    t: f64,
    h: f64,
    st: [f64; 4],
    first: Option<DVector<f64>>,
) -> Result<(DVector<f64>, DVector<f64>), DynamicsError> {
    let model = plant.model;
    let int = |q: &DVector<f64>, dq: &DVector<f64>, s: f64| dynamics::integrate(model, q, dq, s);
    let a1 = match first {
        Some(a) => a,
        None => {
            w(t + st[0] * h, wbuf.as_mut_slice());
            plant.acceleration(q, v, tau, wbuf)?
        }
    };
    let q2 = int(q, v, 0.5 * h)?;
    let v2 = v + &a1 * (0.5 * h);
    w(t + st[1] * h, wbuf.as_mut_slice());
    let a2 = plant.acceleration(&q2, &v2, tau, wbuf)?;
    let q3 = int(q, &v2, 0.5 * h)?;
    let v3 = v + &a2 * (0.5 * h);
    w(t + st[2] * h, wbuf.as_mut_slice());
    let a3 = plant.acceleration(&q3, &v3, tau, wbuf)?;
    let q4 = int(q, &v3, h)?;
    let v4 = v + &a3 * h;
    w(t + st[3] * h, wbuf.as_mut_slice());
    let a4 = plant.acceleration(&q4, &v4, tau, wbuf)?;
    let dq = (v + &v2 * 2.0 + &v3 * 2.0 + &v4) * (h / 6.0);
    let dv = (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0);
    Ok((int(q, &dq, 1.0)?, v + dv))
}
