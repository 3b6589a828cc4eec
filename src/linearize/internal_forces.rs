//! The load cancellation that keeps the feet on the floor: K_ρ's part in null(B).
//!
//! K_ρ cancels the static states' effect on the active states: B K_ρ = −A_ρ. With several
//! feet on the ground B has a null space (torques that move nothing: the feet squeezing or
//! spreading the ground between them), so K_ρ = −B⁺A_ρ + Z Ξ cancels the same for any Ξ,
//! Z an orthonormal basis of null(B). The paper's Ξ = 0 is the minimum-norm torque, and
//! what it does to the contact forces is chance: on the planar quadruped a steady push
//! is resisted almost entirely by the foot that the push unloads.
//!
//! Since B Z = 0, Ξ changes nothing in the closed loop's states (the plant and the
//! observer both see u through B̄ = [B; 0]): only what the torque does to the contact
//! forces. So Ξ is chosen before synthesis, as data of the LMI, by least squares over
//! the steady states the static states are there for:
//!
//! * each disturbance channel held constant: the static states settle at ρ̂ with
//!   A_ρ ρ̂ = D₁ w (the observer explains the push as a load), the active states at 0, and
//!   the contact quantities at δs = G_w w + G_u K_ρ ρ̂;
//! * the robot 10 % heavier: the torque missing is δu = 0.1 u₀, seen as A_ρ ρ̂ = −B δu,
//!   and the contact quantities are off the heavier robot's ideal ones by G_u (K_ρ ρ̂ − δu).
//!
//! Each residual is measured in the contacts' margins over their standing values
//! ([`super::contact_forces::margins`]), so "small" means "far from lifting, slipping or
//! tipping". With P = M G_u Z, R = [ρ̂₁ …] and C = [M δs₁(Ξ = 0) …], min ‖P Ξ R + C‖_F is
//! Ξ = −P⁺ C R⁺.

use nalgebra::{DMatrix, DVector};

use super::contact_forces::{margins, ContactForces, CONE_FACES};
use super::scheme::B_RANK_TOLERANCE;
use crate::analysis::LinearModel;
use crate::linalg::{jacobi_svd, pinv, pinv_relative};

/// Relative cut of the least-squares pseudoinverses (see [`null_space_k_rho`]).
const CUT: f64 = 1e-2;

/// The mass error the steady-state criterion weighs: 10 % heavier.
pub const MASS_ERROR: f64 = 0.1;

/// An orthonormal basis of null(B) (n_u × k), singular values ≤ [`B_RANK_TOLERANCE`]·σ_max
/// counting as zero; `None` when B has full column rank.
fn null_space(b: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let svd = jacobi_svd(b)?;
    let smax = svd.sigma.max();
    let cols: Vec<usize> = (0..svd.sigma.len())
        .filter(|&k| svd.sigma[k] <= B_RANK_TOLERANCE * smax)
        .collect();
    if cols.is_empty() {
        return None;
    }
    Some(DMatrix::from_fn(b.ncols(), cols.len(), |i, j| {
        svd.v[(i, cols[j])]
    }))
}

/// Ξ's contribution Z Ξ to K_ρ (n_u × n_ρ), or `None` when there is nothing to choose: no
/// ground contact, no static state, B of full column rank, or nothing the contact forces
/// feel.
pub fn null_space_k_rho(
    model: &LinearModel,
    contacts: &[ContactForces],
    u0: &DVector<f64>,
) -> Option<DMatrix<f64>> {
    if contacts.is_empty() || model.n_rho() == 0 {
        return None;
    }
    let z = null_space(&model.b)?;
    // M: every margin over its standing value, on the stacked quantities s.
    let ms = margins(contacts, CONE_FACES);
    let offsets: Vec<usize> = contacts
        .iter()
        .scan(0, |at, c| {
            let o = *at;
            *at += c.standing.len();
            Some(o)
        })
        .collect();
    let ns: usize = contacts.iter().map(|c| c.standing.len()).sum();
    let mut m = DMatrix::zeros(ms.len(), ns);
    for (i, g) in ms.iter().enumerate() {
        if g.standing.is_nan() || g.standing <= 0.0 {
            return None;
        }
        let o = offsets[g.contact];
        for (k, a) in g.a.iter().enumerate() {
            m[(i, o + k)] = a / g.standing;
        }
    }
    let stack = |pick: fn(&ContactForces) -> &DMatrix<f64>| {
        let cols = pick(&contacts[0]).ncols();
        let mut g = DMatrix::zeros(ns, cols);
        for (c, &o) in contacts.iter().zip(&offsets) {
            g.view_mut((o, 0), (c.standing.len(), cols))
                .copy_from(pick(c));
        }
        g
    };
    let (g_u, g_w) = (stack(|c| &c.d_input), stack(|c| &c.d_push));
    let p = &m * &g_u * &z;
    if p.amax() == 0.0 {
        return None;
    }
    let k0 = -pinv(&model.b) * &model.a_rho;
    let a_rho_pinv = pinv_relative(&model.a_rho, B_RANK_TOLERANCE);
    // The heavier robot.
    let du = u0 * MASS_ERROR;
    let rho_m = &a_rho_pinv * (-(&model.b * &du));
    let mut rhos = vec![rho_m.clone()];
    let mut cs = vec![&m * (&g_u * (&k0 * &rho_m - &du))];
    // Each push, scaled so that its ρ̂ is as large as the mass error's: the two count alike.
    for j in 0..model.n_w() {
        let rho = &a_rho_pinv * model.d1.column(j);
        let scale = if rho.norm() > 0.0 && rho_m.norm() > 0.0 {
            rho_m.norm() / rho.norm()
        } else {
            1.0
        };
        let w = scale;
        let rho = rho * scale;
        let ds = g_w.column(j) * w + &g_u * (&k0 * &rho);
        cs.push(&m * ds);
        rhos.push(rho);
    }
    let r = DMatrix::from_columns(&rhos);
    let c = DMatrix::from_columns(&cs);
    // Scenarios whose ρ̂ nearly coincide (a push the observer explains as the mass error's
    // load) and torque directions the margins barely feel would each be inverted into a
    // huge Ξ: both pseudoinverses drop what is below a hundredth of their largest
    // singular value (bolt: ‖Z Ξ‖ 1.4e4 without, γ 29.7 instead of 1.48).
    let xi = -pinv_relative(&p, CUT) * c * pinv_relative(&r, CUT);
    let out = &z * xi;
    out.iter().all(|x| x.is_finite()).then_some(out)
}
