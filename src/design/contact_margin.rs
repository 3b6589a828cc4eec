//! The certified contact margin: how hard the design's push A·e^(−t) may be before the
//! sampled linear closed loop takes a foot out of what the floor can give
//! (docs/method.md §6b).
//!
//! Each ground contact's margins are linear in its force quantities s (see
//! [`crate::linearize::contact_forces`]): the normal force f_n; the friction cone
//! ‖f_t‖ ≤ μ f_n in an inner polygon of M faces, μ cos(π/M) f_n − (cos θ_k f_x + sin θ_k f_y)
//! (two faces, exact, when nothing moves f_y: a planar robot); and for a sole the centre of
//! pressure's distance to each of its four edges. In the sampled loop (state (r, x̂),
//! u = K x̂, ρ = 0, see [`crate::analysis::sampled`]) s deviates by
//! δs = G_x N r + G_u K x̂ + G_w w, linear in the push: a margin g = g₀ + aᵀδs under
//! w = A·e^(−t)·e_j is g₀ + A·h(t) with h the response to e^(−t). So every margin stays
//! positive exactly while A < min over margins of g₀ / max_t(−h(t)): exact for the linear
//! loop, and one run of it.
//!
//! Where a margin has no direct term in w (aᵀG_w = 0), the energy-to-peak bound holds
//! too: over all pushes of energy ∫‖w‖² dt ≤ E, sup |aᵀδs(t)| = √(E · c W cᵀ / T) with W
//! the sampled loop's controllability Gramian (inputs held over each sample of period T),
//! so every push of energy below g₀² T / (c W cᵀ) keeps that margin.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::SampledDesign;
use crate::analysis::lyapunov::lyap_discrete;
use crate::linearize::contact_forces::{margins, MarginKind, CONE_FACES};
use crate::linearize::Linearization;

/// How long the response to a push is followed (s): as long as a push experiment runs.
pub const HORIZON_S: f64 = 10.0;

/// The certified push amplitude of one disturbance channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CertifiedPush {
    /// The disturbance's name.
    pub disturbance: String,
    /// The largest A (in the disturbance's units) for which the linear loop keeps every
    /// contact inside its margins under A·e^(−t); `None` when no margin ever shrinks.
    pub amplitude: Option<f64>,
    /// The contact whose margin closes first at that amplitude.
    pub contact: Option<String>,
    /// Which of its margins.
    pub margin: Option<MarginKind>,
    /// When it closes (s after the push starts).
    pub t: Option<f64>,
    /// The largest push energy ∫w² dt (units²·s) for which every margin without a direct
    /// term in w holds against any push on this channel, and that margin's contact; `None`
    /// when every margin has a direct term (a push moves the forces at once).
    pub energy: Option<f64>,
    /// The contact limiting `energy`.
    pub energy_contact: Option<String>,
}

/// The certified contact margin of a design: one amplitude per disturbance channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactMargin {
    /// Per disturbance, in the order of w.
    pub pushes: Vec<CertifiedPush>,
    /// The horizon the response was followed for (s).
    pub horizon_s: f64,
}

/// The sampled closed loop (r, x̂) driven by w, with the margins' deviations as outputs:
/// (A, B, C, D) with C = aᵀ[G_x N, G_u K] and D = aᵀ G_w, one row per margin.
fn margin_loop(
    lin: &Linearization,
    sampled: &SampledDesign,
    margins: &[(usize, DVector<f64>)],
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (p, c) = (&sampled.plant, &sampled.controller);
    let (nr, n) = (p.phi.nrows(), c.phi.nrows());
    let nw = p.gamma_w.ncols();
    let a = crate::analysis::sampled::sampled_loop_a(p, c);
    // A push is a force: it does not enter the sensors (D₂ w is the design's noise
    // model), as in the push experiment.
    let mut b = DMatrix::zeros(nr + n, nw);
    b.view_mut((0, 0), (nr, nw)).copy_from(&p.gamma_w);
    let nb = &lin.null_basis;
    let mut cm = DMatrix::zeros(margins.len(), nr + n);
    let mut dm = DMatrix::zeros(margins.len(), nw);
    for (i, (contact, a)) in margins.iter().enumerate() {
        let f = &lin.contact_forces[*contact];
        let on_r = a.transpose() * &f.d_state * nb;
        let on_xhat = a.transpose() * &f.d_input * &c.k;
        cm.view_mut((i, 0), (1, nr)).copy_from(&on_r);
        cm.view_mut((i, nr), (1, n)).copy_from(&on_xhat);
        dm.row_mut(i).copy_from(&(a.transpose() * &f.d_push));
    }
    (a, b, cm, dm)
}

/// The certified contact margin of a design whose linearization has ground contacts, over
/// `horizon_s` seconds of the sampled loop; `None` without ground contacts or without a
/// disturbance.
pub fn contact_margin(
    lin: &Linearization,
    sampled: &SampledDesign,
    horizon_s: f64,
) -> Option<ContactMargin> {
    if lin.contact_forces.is_empty() || sampled.plant.gamma_w.ncols() == 0 {
        return None;
    }
    let ms = margins(&lin.contact_forces, CONE_FACES);
    let rows: Vec<(usize, DVector<f64>)> = ms.iter().map(|m| (m.contact, m.a.clone())).collect();
    let (a, b, c, d) = margin_loop(lin, sampled, &rows);
    let dt = sampled.plant.dt;
    let steps = (horizon_s / dt).ceil() as usize;
    let pushes = (0..b.ncols())
        .map(|j| {
            let bj = b.column(j).into_owned();
            let dj = d.column(j).into_owned();
            // worst −h(t)/g₀ over the run, per margin; the amplitude is its reciprocal
            let mut worst = (0.0f64, None::<usize>, 0.0f64);
            let mut x = DVector::zeros(a.nrows());
            for k in 0..=steps {
                let t = k as f64 * dt;
                let w = (-t).exp();
                let h = &c * &x + &dj * w;
                for (i, m) in ms.iter().enumerate() {
                    // a margin already used up standing: no push at all is certified
                    let ratio = if m.standing > 0.0 {
                        -h[i] / m.standing
                    } else {
                        f64::INFINITY
                    };
                    if ratio > worst.0 {
                        worst = (ratio, Some(i), t);
                    }
                }
                x = &a * &x + &bj * w;
            }
            // W_j = A W_j Aᵀ + b_j b_jᵀ: the Gramian of this channel, held over each sample
            let (energy, energy_contact) = match lyap_discrete(&a, &(&bj * bj.transpose())) {
                Ok(wg) => {
                    let direct = |i: usize| d[(i, j)].abs() > 1e-12 * c.row(i).amax().max(1.0);
                    let mut best: Option<(f64, usize)> = None;
                    for (i, m) in ms.iter().enumerate().filter(|(i, _)| !direct(*i)) {
                        let ci = c.row(i);
                        let cwc = (ci * &wg * ci.transpose())[(0, 0)];
                        if cwc > 0.0 {
                            let e = m.standing * m.standing * dt / cwc;
                            if best.is_none_or(|(b, _)| e < b) {
                                best = Some((e, i));
                            }
                        }
                    }
                    match best {
                        Some((e, i)) => (
                            Some(e),
                            Some(lin.contact_forces[ms[i].contact].name.clone()),
                        ),
                        None => (None, None),
                    }
                }
                Err(_) => (None, None),
            };
            let (amplitude, contact, margin, t) = match worst.1 {
                Some(i) if worst.0 > 0.0 => (
                    Some(if worst.0.is_finite() {
                        1.0 / worst.0
                    } else {
                        0.0
                    }),
                    Some(lin.contact_forces[ms[i].contact].name.clone()),
                    Some(ms[i].kind),
                    Some(worst.2),
                ),
                _ => (None, None, None, None),
            };
            CertifiedPush {
                disturbance: lin.disturbance_names.get(j).cloned().unwrap_or_default(),
                amplitude,
                contact,
                margin,
                t,
                energy,
                energy_contact,
            }
        })
        .collect();
    Some(ContactMargin { pushes, horizon_s })
}

/// Each contact's force quantities s(t) = s₀ + δs(t) in the sampled linear loop under the
/// push `amplitude`·e^(−t) on disturbance channel `channel`, at every sample up to
/// `horizon_s`: (t, per contact s). What the certified margin is computed from, for tests
/// and plots.
pub fn linear_contact_response(
    lin: &Linearization,
    sampled: &SampledDesign,
    channel: usize,
    amplitude: f64,
    horizon_s: f64,
) -> Vec<(f64, Vec<DVector<f64>>)> {
    let mut rows = Vec::new();
    for (i, f) in lin.contact_forces.iter().enumerate() {
        for j in 0..f.standing.len() {
            let mut a = DVector::zeros(f.standing.len());
            a[j] = 1.0;
            rows.push((i, a));
        }
    }
    let (a, b, c, d) = margin_loop(lin, sampled, &rows);
    let dt = sampled.plant.dt;
    let (bj, dj) = (
        b.column(channel).into_owned(),
        d.column(channel).into_owned(),
    );
    let mut x = DVector::zeros(a.nrows());
    let mut out = Vec::new();
    for k in 0..=(horizon_s / dt).ceil() as usize {
        let t = k as f64 * dt;
        let w = amplitude * (-t).exp();
        let ds = &c * &x + &dj * w;
        let mut at = 0;
        let per = lin
            .contact_forces
            .iter()
            .map(|f| {
                let k = f.standing.len();
                let v = &f.standing + ds.rows(at, k);
                at += k;
                v
            })
            .collect();
        out.push((t, per));
        x = &a * &x + &bj * w;
    }
    out
}
