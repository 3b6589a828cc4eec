//! Linear agreement: a small push on every channel, the nonlinear loop against the sampled
//! linear loop ([`crate::artifact::reference::simulate`]).

use std::sync::atomic::Ordering;

use nalgebra::DVector;

use super::{Context, LinearAgreement};
use crate::dynamics;
use crate::simulate::run::{simulate, DisturbanceTiming};
use crate::simulate::SimError;

/// The relative peak and L2 differences of two equally long series of vectors.
fn differences(a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, f64, f64, f64) {
    let inf = |v: &Vec<f64>| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let pa = a.iter().map(inf).fold(0.0, f64::max);
    let pb = b.iter().map(inf).fold(0.0, f64::max);
    let (mut num, mut den) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        for (p, q) in x.iter().zip(y) {
            num += (p - q) * (p - q);
            den += q * q;
        }
    }
    (pa, pb, (pa - pb).abs() / pb, (num / den).sqrt())
}

/// A small push on every channel, nonlinear against the sampled linear loop (w held over
/// each sample and D₂ w in the sensors, as that model has them).
pub fn linear_agreement(ctx: &Context<'_>) -> Result<LinearAgreement, SimError> {
    let o = ctx.opts;
    let d = ctx.design;
    let nv = ctx.model.nv;
    let plant = ctx.plant();
    let mut s = ctx.scenario(ctx.q0.clone(), o.agreement_duration);
    s.push = vec![o.agreement_amplitude; d.disturbance_names.len()];
    s.record_every = 1;
    let mut sim = o.sim;
    sim.disturbance_timing = DisturbanceTiming::Held;
    let r = simulate(d, &plant, &s, &sim)?;
    ctx.done.fetch_add(1, Ordering::Relaxed);
    ctx.samples.fetch_add(r.deviation.len(), Ordering::Relaxed);
    let steps = r.samples;
    let lin = crate::artifact::reference::simulate(d, o.agreement_amplitude, steps);
    let n = &d.model.N;
    let nr = d.discrete.plant_Phi.len();
    // δq of the linear loop at sample k: the q-rows of N r_k, r_0 = 0, r_k = lin.r[k − 1].
    let mut dq_lin = vec![vec![0.0; nv]];
    for rk in lin.r.iter().take(steps) {
        dq_lin.push(
            (0..nv)
                .map(|i| (0..nr).map(|j| n[i][j] * rk[j]).sum())
                .collect(),
        );
    }
    let dq_nl: Vec<Vec<f64>> =
        r.q.iter()
            .map(|q| {
                dynamics::difference(ctx.model, &ctx.q0, &DVector::from_column_slice(q))
                    .map(|d| d.as_slice().to_vec())
                    .unwrap_or_else(|_| vec![f64::NAN; nv])
            })
            .collect();
    let len = dq_nl.len().min(dq_lin.len());
    let (pn, pl, pd, l2) = differences(&dq_nl[..len], &dq_lin[..len]);
    let du = |t: &Vec<f64>| -> Vec<f64> { t.iter().zip(&d.u0).map(|(a, b)| a - b).collect() };
    let tu_nl: Vec<Vec<f64>> = r.u.iter().map(du).collect();
    let tu_lin: Vec<Vec<f64>> = lin.tau.iter().map(du).collect();
    let lt = tu_nl.len().min(tu_lin.len());
    let (_, _, tpd, tl2) = differences(&tu_nl[..lt], &tu_lin[..lt]);
    let failed = r.failure.is_some();
    Ok(LinearAgreement {
        amplitude: o.agreement_amplitude,
        peak_nonlinear: pn,
        peak_linear: pl,
        peak_difference: pd,
        l2_difference: l2,
        torque_peak_difference: tpd,
        torque_l2_difference: tl2,
        within_2_percent: !failed && pd <= 0.02 && l2 <= 0.02 && tpd <= 0.02 && tl2 <= 0.02,
        failed,
    })
}
