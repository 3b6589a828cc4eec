//! Sensor noise: white noise of σ per sample on every sensor, from rest at q₀.

use nalgebra::DVector;

use super::{Context, NoiseReport};
use crate::dynamics;
use crate::simulate::SimError;

/// White sensor noise from rest at q₀.
pub fn noise(ctx: &Context<'_>) -> Result<NoiseReport, SimError> {
    let o = ctx.opts;
    let plant = ctx.plant();
    let mut s = ctx.scenario(ctx.q0.clone(), o.noise_duration);
    s.noise_sigma = o.noise_sigma;
    s.seed = o.noise_seed;
    s.record_every = 1;
    let r = ctx.run(&plant, &s)?;
    let nv = ctx.model.nv;
    let n = r.q.len().max(1) as f64;
    let mut rms = vec![0.0; nv];
    for q in &r.q {
        let d = dynamics::difference(ctx.model, &ctx.q0, &DVector::from_column_slice(q))
            .unwrap_or_else(|_| DVector::from_element(nv, f64::NAN));
        for (a, b) in rms.iter_mut().zip(d.iter()) {
            *a += b * b;
        }
    }
    let rms: Vec<f64> = rms.iter().map(|s| (s / n).sqrt()).collect();
    let nu = ctx.design.u0.len();
    let mut ripple = vec![0.0; nu];
    for i in 0..nu {
        let mean = r.u.iter().map(|u| u[i]).sum::<f64>() / n;
        ripple[i] = (r.u.iter().map(|u| (u[i] - mean).powi(2)).sum::<f64>() / n).sqrt();
    }
    Ok(NoiseReport {
        sigma: o.noise_sigma,
        seed: o.noise_seed,
        rms_deviation_max: rms.iter().copied().fold(0.0, f64::max),
        rms_deviation: rms,
        torque_ripple: ripple,
        limit_hit: r.limit_hit,
        fell: r.failure.is_some(),
        contact_violation: r.contact_violation.clone(),
    })
}
