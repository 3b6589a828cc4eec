//! The generated `Controller::step`, re-implemented here with the very same floating-point
//! operations in the very same order, and the closed-loop trajectory the generated crate's
//! tests replay.
//!
//! Every sum is a left fold from `0.0` over the row in index order, exactly as the template
//! writes it; since the generated constants are the shortest round-trip literals of these
//! `f64`s and Rust never contracts `a * b + c` into a fused multiply-add, the generated code
//! reproduces these numbers bit for bit.

use std::fmt::Debug;
use std::ops::{Add, Mul, Sub};

use super::stored::StoredDesign;
use crate::spec::Scalar;

/// The arithmetic of a generated step: f64, or f32 for `[codegen] scalar = "f32"`.
pub trait Real:
    Copy + PartialOrd + Debug + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self>
{
    const ZERO: Self;
    /// The nearest value (the generated constant's literal is the shortest that reads as it).
    fn of(x: f64) -> Self;
    fn to_f64(self) -> f64;
    fn clamp_to(self, lo: Self, hi: Self) -> Self;
}

impl Real for f64 {
    const ZERO: f64 = 0.0;
    fn of(x: f64) -> f64 {
        x
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn clamp_to(self, lo: f64, hi: f64) -> f64 {
        self.clamp(lo, hi)
    }
}

impl Real for f32 {
    const ZERO: f32 = 0.0;
    fn of(x: f64) -> f32 {
        x as f32
    }
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    fn clamp_to(self, lo: f32, hi: f32) -> f32 {
        self.clamp(lo, hi)
    }
}

/// Dot product as the generated code computes it: `fold(0.0, |acc, (a, b)| acc + a * b)`.
pub fn dot<S: Real>(a: &[S], b: &[S]) -> S {
    a.iter().zip(b).fold(S::ZERO, |acc, (x, y)| acc + *x * *y)
}

fn of_rows<S: Real>(m: &[Vec<f64>]) -> Vec<Vec<S>> {
    m.iter().map(|r| of_vec(r)).collect()
}

fn of_vec<S: Real>(v: &[f64]) -> Vec<S> {
    v.iter().map(|x| S::of(*x)).collect()
}

/// The controller state and constants (as the crate stores them, in `S`), for stepping on
/// the host.
#[derive(Debug, Clone)]
pub struct ReferenceController<S: Real = f64> {
    k: Vec<Vec<S>>,
    phi: Vec<Vec<S>>,
    gamma: Vec<Vec<S>>,
    phi_e: Vec<Vec<S>>,
    gamma_u: Vec<Vec<S>>,
    y_op: Vec<S>,
    u0: Vec<S>,
    bounds: Vec<(S, S)>,
    /// Whether the torque is clamped (then the update is fed the torque as applied).
    clamps: bool,
    /// x̂ (r̂, ρ̂).
    pub x: Vec<S>,
}

impl<S: Real> ReferenceController<S> {
    pub fn new(d: &StoredDesign) -> Self {
        let dd = &d.discrete;
        ReferenceController {
            k: of_rows(&dd.K),
            phi: of_rows(&dd.Phi),
            gamma: of_rows(&dd.Gamma),
            phi_e: of_rows(&dd.Phi_e),
            gamma_u: of_rows(&dd.Gamma_u),
            y_op: of_vec(&d.y_op),
            u0: of_vec(&d.u0),
            bounds: d
                .torque_bounds()
                .iter()
                .map(|(lo, hi)| (S::of(*lo), S::of(*hi)))
                .collect(),
            clamps: d.saturates(),
            x: vec![S::ZERO; dd.Phi.len()],
        }
    }

    /// One sample: torque from the current state, then the state update with `y` (physical,
    /// in `S` as the crate's caller passes it).
    pub fn step(&mut self, y: &[S]) -> Vec<S> {
        let dy: Vec<S> = y.iter().zip(&self.y_op).map(|(a, b)| *a - *b).collect();
        let tau: Vec<S> = self
            .k
            .iter()
            .zip(&self.u0)
            .zip(&self.bounds)
            .map(|((row, u0), (lo, hi))| (*u0 + dot(row, &self.x)).clamp_to(*lo, *hi))
            .collect();
        let next: Vec<S> = if self.clamps {
            // The update with the torque as applied: τ − u₀ through Γ_u.
            let du: Vec<S> = tau.iter().zip(&self.u0).map(|(t, u0)| *t - *u0).collect();
            self.phi_e
                .iter()
                .zip(self.gamma_u.iter().zip(&self.gamma))
                .map(|(p, (gu, g))| dot(p, &self.x) + dot(gu, &du) + dot(g, &dy))
                .collect()
        } else {
            self.phi
                .iter()
                .zip(&self.gamma)
                .map(|(p, g)| dot(p, &self.x) + dot(g, &dy))
                .collect()
        };
        self.x = next;
        tau
    }
}

/// The crate's controller in the scalar type its design names, stepped in f64 units: the
/// measurement is rounded to the scalar as the crate's caller would pass it.
#[derive(Debug, Clone)]
pub enum ScalarController {
    F64(ReferenceController<f64>),
    F32(ReferenceController<f32>),
}

impl ScalarController {
    /// The controller of `d` in `d.scalar`.
    pub fn new(d: &StoredDesign) -> Self {
        Self::with_scalar(d, d.scalar)
    }

    /// The controller of `d` in `scalar`.
    pub fn with_scalar(d: &StoredDesign, scalar: Scalar) -> Self {
        match scalar {
            Scalar::F64 => ScalarController::F64(ReferenceController::new(d)),
            Scalar::F32 => ScalarController::F32(ReferenceController::new(d)),
        }
    }

    /// One sample (see [`ReferenceController::step`]).
    pub fn step(&mut self, y: &[f64]) -> Vec<f64> {
        match self {
            ScalarController::F64(c) => c.step(y),
            ScalarController::F32(c) => {
                let y32: Vec<f32> = y.iter().map(|v| *v as f32).collect();
                c.step(&y32).iter().map(|t| f64::from(*t)).collect()
            }
        }
    }

    /// x̂ in f64 (borrowed when it is f64).
    pub fn state(&self) -> std::borrow::Cow<'_, [f64]> {
        match self {
            ScalarController::F64(c) => std::borrow::Cow::Borrowed(&c.x),
            ScalarController::F32(c) => c.x.iter().map(|v| f64::from(*v)).collect(),
        }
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
    simulate_in(d, amplitudes, steps, feedthrough, d.scalar)
}

/// [`simulate_with`] with the controller in `scalar` (whatever the design names).
pub(crate) fn simulate_in(
    d: &StoredDesign,
    amplitudes: &[f64],
    steps: usize,
    feedthrough: bool,
    scalar: Scalar,
) -> Simulation {
    let dd = &d.discrete;
    let nr = dd.plant_Phi.len();
    let dt = 1.0 / d.sample_rate_hz;
    let mut ctrl = ScalarController::with_scalar(d, scalar);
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
        out.x_hat.push(ctrl.state().into_owned());
    }
    out
}
