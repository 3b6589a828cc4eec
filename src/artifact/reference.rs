//! The generated `Controller::step`, re-implemented here with the very same floating-point
//! operations in the very same order, and the closed-loop trajectory the generated crate's
//! tests replay.
//!
//! Every sum is a left fold from `0.0` over the row in index order, exactly as the template
//! writes it; since the generated constants are the shortest round-trip literals of these
//! `f64`s and Rust never contracts `a * b + c` into a fused multiply-add, the generated code
//! reproduces these numbers bit for bit.

use super::stored::StoredDesign;

/// Dot product as the generated code computes it: `fold(0.0, |acc, (a, b)| acc + a * b)`.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |acc, (x, y)| acc + x * y)
}

/// The controller state and constants, for stepping on the host.
#[derive(Debug, Clone)]
pub struct ReferenceController<'a> {
    d: &'a StoredDesign,
    bounds: Vec<(f64, f64)>,
    /// Whether the torque is clamped (then the update is fed the torque as applied).
    clamps: bool,
    /// x̂ (r̂, ρ̂).
    pub x: Vec<f64>,
}

impl<'a> ReferenceController<'a> {
    pub fn new(d: &'a StoredDesign) -> Self {
        ReferenceController {
            d,
            bounds: d.torque_bounds(),
            clamps: d.saturates(),
            x: vec![0.0; d.discrete.Phi.len()],
        }
    }

    /// One sample: torque from the current state, then the state update with `y` (physical).
    pub fn step(&mut self, y: &[f64]) -> Vec<f64> {
        let dd = &self.d.discrete;
        let dy: Vec<f64> = y.iter().zip(&self.d.y_op).map(|(a, b)| a - b).collect();
        let tau: Vec<f64> =
            dd.K.iter()
                .zip(&self.d.u0)
                .zip(&self.bounds)
                .map(|((row, u0), (lo, hi))| (u0 + dot(row, &self.x)).clamp(*lo, *hi))
                .collect();
        let next: Vec<f64> = if self.clamps {
            // The update with the torque as applied: τ − u₀ through Γ_u.
            let du: Vec<f64> = tau.iter().zip(&self.d.u0).map(|(t, u0)| t - u0).collect();
            dd.Phi_e
                .iter()
                .zip(dd.Gamma_u.iter().zip(&dd.Gamma))
                .map(|(p, (gu, g))| dot(p, &self.x) + dot(gu, &du) + dot(g, &dy))
                .collect()
        } else {
            dd.Phi
                .iter()
                .zip(&dd.Gamma)
                .map(|(p, g)| dot(p, &self.x) + dot(g, &dy))
                .collect()
        };
        self.x = next;
        tau
    }
}

/// A replayed trajectory: the physical measurements fed in and the torques expected out.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pub y: Vec<Vec<f64>>,
    pub tau: Vec<Vec<f64>>,
}

/// The sampled loop's response to w[k] = e^{−kT} (every disturbance channel), from rest:
/// the plant (ρ = 0) by zero-order hold is driven by the torque the controller returns
/// minus u₀, and its measurement plus y_op is what the controller is fed.
pub fn trajectory(d: &StoredDesign, steps: usize) -> Trajectory {
    let s = simulate(d, 1.0, steps);
    Trajectory { y: s.y, tau: s.tau }
}

/// Every signal of a simulated sampled loop, sample by sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Physical measurements fed to the controller and torques it returned.
    pub y: Vec<Vec<f64>>,
    pub tau: Vec<Vec<f64>>,
    /// The plant's r and the controller's x̂ after each sample.
    pub r: Vec<Vec<f64>>,
    pub x_hat: Vec<Vec<f64>>,
}

/// The loop of [`trajectory`] driven by w[k] = amplitude·e^{−kT}.
pub fn simulate(d: &StoredDesign, amplitude: f64, steps: usize) -> Simulation {
    let nw = d.disturbance_names.len();
    simulate_with(d, &vec![amplitude; nw], steps, true)
}

/// The loop of [`trajectory`] driven by w[k] = amplitudes·e^{−kT} (one amplitude per
/// channel); without `feedthrough` the sensors leave out D₂ w (a push that is a force
/// only, as `hinfgen simulate`'s push experiment has it).
pub(crate) fn simulate_with(
    d: &StoredDesign,
    amplitudes: &[f64],
    steps: usize,
    feedthrough: bool,
) -> Simulation {
    let dd = &d.discrete;
    let nr = dd.plant_Phi.len();
    let dt = 1.0 / d.sample_rate_hz;
    let mut ctrl = ReferenceController::new(d);
    let mut r = vec![0.0; nr];
    let mut out = Simulation {
        y: Vec::with_capacity(steps),
        tau: Vec::with_capacity(steps),
        r: Vec::with_capacity(steps),
        x_hat: Vec::with_capacity(steps),
    };
    for k in 0..steps {
        let e = (-(k as f64) * dt).exp();
        let w: Vec<f64> = amplitudes.iter().map(|a| a * e).collect();
        let y: Vec<f64> = dd
            .plant_C
            .iter()
            .zip(&dd.plant_D2)
            .zip(&d.y_op)
            .map(|((c, d2), yo)| {
                if feedthrough {
                    yo + (dot(c, &r) + dot(d2, &w))
                } else {
                    yo + dot(c, &r)
                }
            })
            .collect();
        let tau = ctrl.step(&y);
        let u: Vec<f64> = tau.iter().zip(&d.u0).map(|(t, u0)| t - u0).collect();
        r = dd
            .plant_Phi
            .iter()
            .zip(dd.plant_Gamma_u.iter().zip(&dd.plant_Gamma_w))
            .map(|(p, (gu, gw))| dot(p, &r) + dot(gu, &u) + dot(gw, &w))
            .collect();
        out.y.push(y);
        out.tau.push(tau);
        out.r.push(r.clone());
        out.x_hat.push(ctrl.x.clone());
    }
    out
}
