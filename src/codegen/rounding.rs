//! How far an f32 crate's torques may be from the f64 loop's: a bound derived from the
//! rounding, sample by sample, for the replayed response (`tests/replay.rs` of an f32 crate).
//!
//! Both loops are the sampled loop of the replay: the plant by zero-order hold (f64 on the
//! host), the controller in f32 or f64. At each sample the f32 step differs from the exact
//! step of the f64 matrices, on the same inputs, by a torque error a_k and a state-update
//! error b_k, each bounded componentwise by the standard model of floating-point arithmetic
//! (each operation exact times 1 + δ, |δ| ≤ u): the constants' rounding (u |M| |x|), the
//! dot products (a left fold of n products: γ_n Σ |M̃| |x|, γ_n = n u / (1 − n u)), the
//! sums, and the measurement's rounding to f32 before y − y_op. The bounds are evaluated on
//! the f32 loop's own values, so they hold for this trajectory, not for a worst case.
//!
//! With ξ = (r, x̂) the difference e of the two loops obeys e⁺ = A e + G (a, b), A the sampled
//! loop, G = [Γ_u,plant 0; Γ_u,ctrl I] (the clamping step feeds the applied torque back;
//! without it the middle block is 0), and the torques differ by [0 K] e + a. So
//!
//! ```text
//! |τ̃_k − τ_k| ≤ ᾱ_k + Σ_{j<k} |[0 K] A^(k−1−j) G| (ᾱ_j, β̄_j)
//! ```
//!
//! componentwise, to first order in u. The f64 loop's own rounding is covered by taking
//! u = 2⁻²⁴ + 2⁻⁵³ throughout; the neglected second-order terms are ~u of the bound, and the
//! bound is rounded up by [`SECOND_ORDER`] for them. A torque clamped at an effort limit makes
//! the loop nonlinear: the bound is stated only up to the first sample where either loop's
//! torque comes within its bound of a limit.

use nalgebra::DMatrix;

use super::CodegenError;
use crate::analysis::rounded::F32_UNIT_ROUNDOFF;
use crate::artifact::checked::dm;
use crate::artifact::reference::{simulate_in, Simulation};
use crate::artifact::stored::StoredDesign;
use crate::spec::Scalar;

/// The relative round-up of the first-order bound for its neglected O(u²) terms.
pub const SECOND_ORDER: f64 = 1e-3;

/// The f64 loop's torques, the bound on the f32 loop's distance from them, and how many
/// samples it holds for (all of them unless a torque nears an effort limit).
#[derive(Debug, Clone, PartialEq)]
pub struct RoundingBound {
    pub tau_f64: Vec<Vec<f64>>,
    pub tolerance: Vec<Vec<f64>>,
    pub samples: usize,
}

/// γ_n = n u / (1 − n u).
fn gamma_n(n: usize, u: f64) -> f64 {
    let nu = n as f64 * u;
    nu / (1.0 - nu)
}

/// Σ |a_i| |b_i|.
fn abs_dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x * y).abs()).sum()
}

/// Σ |round_f32(a_i)| |b_i|.
fn abs_dot_f32(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (f64::from(*x as f32) * y).abs())
        .sum()
}

/// The perturbation bounds (ᾱ, β̄) of one f32 step at state `x` with measurement `y`,
/// torque out `tau` (the f32 step's own values).
fn step_bounds(d: &StoredDesign, u: f64, x: &[f64], y: &[f64], tau: &[f64]) -> Vec<f64> {
    let dd = &d.discrete;
    let n = x.len();
    let clamps = d.saturates();
    // y − y_op as the step computes it, and its error: y and y_op rounded, then the difference.
    let dy: Vec<f64> = y
        .iter()
        .zip(&d.y_op)
        .map(|(a, b)| f64::from((*a as f32) - (*b as f32)))
        .collect();
    let eta_y: Vec<f64> = y
        .iter()
        .zip(&d.y_op)
        .zip(&dy)
        .map(|((a, b), c)| u * (a.abs() + b.abs() + c.abs()))
        .collect();
    let mut out = Vec::with_capacity(tau.len() + n);
    for ((row, u0), t) in dd.K.iter().zip(&d.u0).zip(tau) {
        out.push(
            gamma_n(n, u) * abs_dot_f32(row, x) + u * abs_dot(row, x) + u * t.abs() + u * u0.abs(),
        );
    }
    let du: Vec<f64> = tau.iter().zip(&d.u0).map(|(t, u0)| t - u0).collect();
    let eta_du: Vec<f64> = du
        .iter()
        .zip(&d.u0)
        .map(|(a, b)| u * (a.abs() + b.abs()))
        .collect();
    let (nu, ny) = (tau.len(), y.len());
    for i in 0..n {
        let g = &dd.Gamma[i];
        let measured =
            gamma_n(ny, u) * abs_dot_f32(g, &dy) + u * abs_dot(g, &dy) + abs_dot_f32(g, &eta_y);
        let b = if clamps {
            let (pe, gu) = (&dd.Phi_e[i], &dd.Gamma_u[i]);
            let s = abs_dot_f32(pe, x) + abs_dot_f32(gu, &du) + abs_dot_f32(g, &dy);
            gamma_n(n, u) * abs_dot_f32(pe, x)
                + u * abs_dot(pe, x)
                + gamma_n(nu, u) * abs_dot_f32(gu, &du)
                + u * abs_dot(gu, &du)
                + abs_dot_f32(gu, &eta_du)
                + measured
                + gamma_n(2, u) * s
        } else {
            let p = &dd.Phi[i];
            let s = abs_dot_f32(p, x) + abs_dot_f32(g, &dy);
            gamma_n(n, u) * abs_dot_f32(p, x) + u * abs_dot(p, x) + measured + u * s
        };
        out.push(b);
    }
    out
}

/// The bound for the replay of `steps` samples (see the module).
///
/// # Errors
/// When a stored matrix does not have its shape.
pub fn rounding_bound(d: &StoredDesign, steps: usize) -> Result<RoundingBound, CodegenError> {
    let u = F32_UNIT_ROUNDOFF + f64::EPSILON / 2.0;
    let ones = vec![1.0; d.disturbance_names.len()];
    let f32_loop: Simulation = simulate_in(d, &ones, steps, true, Scalar::F32);
    let f64_loop: Simulation = simulate_in(d, &ones, steps, true, Scalar::F64);
    let dd = &d.discrete;
    let (nr, n, nu) = (dd.plant_Phi.len(), dd.Phi.len(), d.u0.len());
    let nxi = nr + n;
    let m = |name: &str, v: &[Vec<f64>], rows: usize, cols: usize| {
        dm(name, v, rows, cols).map_err(CodegenError::Invalid)
    };
    // The sampled loop A (the stored design's own, as its re-verification forms it) and the
    // perturbation input G.
    let (cl, k) = d.sampled_loop().map_err(CodegenError::Invalid)?;
    let a = cl.a();
    let plant_gu = m("plant_Gamma_u", &dd.plant_Gamma_u, nr, nu)?;
    let mut g = DMatrix::zeros(nxi, nu + n);
    g.view_mut((0, 0), (nr, nu)).copy_from(&plant_gu);
    if d.saturates() {
        g.view_mut((nr, 0), (n, nu))
            .copy_from(&m("Gamma_u", &dd.Gamma_u, n, nu)?);
    }
    g.view_mut((nr, nu), (n, n)).fill_diagonal(1.0);
    let mut kx = DMatrix::zeros(nu, nxi);
    kx.view_mut((0, nr), (nu, n)).copy_from(&k);
    // |[0 K] A^m G| for m = 0..steps−1.
    let mut w = g;
    let mut impulse: Vec<DMatrix<f64>> = Vec::with_capacity(steps);
    for _ in 0..steps {
        impulse.push((&kx * &w).abs());
        w = a * &w;
    }
    let mut state = vec![0.0; n];
    let mut c: Vec<Vec<f64>> = Vec::with_capacity(steps);
    let mut tolerance: Vec<Vec<f64>> = Vec::with_capacity(steps);
    let bounds = d.torque_bounds();
    let mut samples = steps;
    for kk in 0..steps {
        let ck = step_bounds(d, u, &state, &f32_loop.y[kk], &f32_loop.tau[kk]);
        let mut tol: Vec<f64> = ck[..nu].to_vec();
        for (j, cj) in c.iter().enumerate() {
            let h = &impulse[kk - 1 - j];
            for (i, t) in tol.iter_mut().enumerate() {
                *t += (0..nu + n).map(|l| h[(i, l)] * cj[l]).sum::<f64>();
            }
        }
        for t in &mut tol {
            *t *= 1.0 + SECOND_ORDER;
        }
        let near_limit = bounds.iter().enumerate().any(|(i, (lo, hi))| {
            [f32_loop.tau[kk][i], f64_loop.tau[kk][i]]
                .iter()
                .any(|t| t - tol[i] <= *lo || t + tol[i] >= *hi)
        });
        if near_limit && samples == steps {
            samples = kk;
        }
        tolerance.push(tol);
        c.push(ck);
        state.clone_from(&f32_loop.x_hat[kk]);
    }
    Ok(RoundingBound {
        tau_f64: f64_loop.tau,
        tolerance,
        samples,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_n_is_the_fold_bound() {
        let u = F32_UNIT_ROUNDOFF;
        assert!((gamma_n(1, u) - u / (1.0 - u)).abs() < 1e-22);
        assert!(gamma_n(10, u) > 10.0 * u);
        assert_eq!(gamma_n(0, u), 0.0);
    }
}
