//! The controller in the loop and the sensors that feed it.
//!
//! The law is [`crate::artifact::reference::ReferenceController`]: the generated crate's
//! `Controller::step`, bit for bit (the simulator does not re-implement it). The sensors
//! are the design's physical measurement model
//!
//! ```text
//! y = y_op + C_physical [q ⊖ q₀; v − v₀] + D₂ w + σ n,   n ~ N(0, I) white, per sample
//! ```
//!
//! with C_physical (n_y × 2n_v) and D₂ (n_y × n_w) from `design.json` (for `q.`/`v.`
//! sensor rows this is exactly the row's value; orientation and angular-rate sensors are
//! measured by their linearization about q₀).

use nalgebra::DVector;

use super::SimError;
use crate::artifact::reference::ScalarController;
use crate::artifact::StoredDesign;
use crate::dynamics::{self, DynamicsError};
use crate::model::Model;

/// A small seeded generator of standard normal numbers: xorshift64* and Box–Muller.
#[derive(Debug, Clone)]
pub struct Gaussian {
    state: u64,
    spare: Option<f64>,
}

impl Gaussian {
    /// A generator from `seed` (any value; 0 is mapped to a fixed nonzero state).
    pub fn new(seed: u64) -> Gaussian {
        // SplitMix64 of the seed, so that nearby seeds give unrelated streams.
        let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        Gaussian {
            state: if z == 0 { 0x2545_F491_4F6C_DD1D } else { z },
            spare: None,
        }
    }

    /// A uniform number in (0, 1).
    pub(crate) fn uniform(&mut self) -> f64 {
        let mut x = self.state;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.state = x;
        let r = x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11; // 53 bits
        (r as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// A standard normal number.
    pub fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// The design's sensors: y from the plant's state.
#[derive(Debug, Clone)]
pub struct Sensors<'d> {
    design: &'d StoredDesign,
    q0: DVector<f64>,
    v0: DVector<f64>,
    /// Whether D₂ w enters the measurement (the design's model; off for a push that is a
    /// force only).
    pub feedthrough: bool,
    /// White noise σ per sample, in each sensor's own units (0: none).
    pub sigma: f64,
    rng: Gaussian,
}

impl<'d> Sensors<'d> {
    /// The sensors of `design` for `model`.
    ///
    /// # Errors
    /// [`SimError::Mismatch`] when the design's dimensions are not the model's.
    pub fn new(design: &'d StoredDesign, model: &Model) -> Result<Sensors<'d>, SimError> {
        let (ny, nv) = (design.sensor_names.len(), model.nv);
        let c = &design.model.C_physical;
        if design.q0.len() != model.nq || design.v0.len() != nv {
            return Err(SimError::Mismatch(format!(
                "the design's q0/v0 have {}/{} entries, the robot has nq = {}, nv = {}",
                design.q0.len(),
                design.v0.len(),
                model.nq,
                nv
            )));
        }
        if c.len() != ny || c.iter().any(|r| r.len() != 2 * nv) {
            return Err(SimError::Mismatch(format!(
                "C_physical is not {ny}×{} (n_y × 2n_v)",
                2 * nv
            )));
        }
        let nw = design.disturbance_names.len();
        if design.model.D2.len() != ny || design.model.D2.iter().any(|r| r.len() != nw) {
            return Err(SimError::Mismatch(format!("D2 is not {ny}×{nw}")));
        }
        Ok(Sensors {
            design,
            q0: DVector::from_column_slice(&design.q0),
            v0: DVector::from_column_slice(&design.v0),
            feedthrough: true,
            sigma: 0.0,
            rng: Gaussian::new(0),
        })
    }

    /// Noise of σ per sample from `seed`.
    pub(crate) fn with_noise(mut self, sigma: f64, seed: u64) -> Self {
        self.sigma = sigma;
        self.rng = Gaussian::new(seed);
        self
    }

    /// The measurement at (q, v) with disturbance `w`, written into `y` (n_y).
    ///
    /// # Errors
    /// When q has the wrong size or a bad quaternion.
    pub fn measure(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
        v: &DVector<f64>,
        w: &[f64],
        y: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let dq = dynamics::difference(model, &self.q0, q)?;
        let nv = model.nv;
        let d = self.design;
        for (i, yi) in y.iter_mut().enumerate() {
            let row = &d.model.C_physical[i];
            let mut s = 0.0;
            for k in 0..nv {
                s += row[k] * dq[k] + row[nv + k] * (v[k] - self.v0[k]);
            }
            if self.feedthrough {
                for (d2, wk) in d.model.D2[i].iter().zip(w) {
                    s += d2 * wk;
                }
            }
            if self.sigma > 0.0 {
                s += self.sigma * self.rng.normal();
            }
            *yi = d.y_op[i] + s;
        }
        Ok(())
    }
}

/// The controller in the loop: the generated crate's law, from the stored design, in the
/// scalar type the design names (`[codegen] scalar`).
pub struct LoopController {
    inner: ScalarController,
}

impl LoopController {
    /// A controller at rest (x̂ = 0).
    pub fn new(design: &StoredDesign) -> LoopController {
        LoopController {
            inner: ScalarController::new(design),
        }
    }

    /// One sample: the torque (n_u, N·m or N, clamped at the design's bounds when it
    /// saturates) from the current estimate, then the estimate updated with `y`.
    pub fn step(&mut self, y: &[f64]) -> Vec<f64> {
        self.inner.step(y)
    }

    /// The observer state x̂ = (r̂, ρ̂).
    pub fn state(&self) -> std::borrow::Cow<'_, [f64]> {
        self.inner.state()
    }
}
