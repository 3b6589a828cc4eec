//! Stopping a run once its verdict is known: the sampled linear closed loop certifies the
//! rest.
//!
//! With ξ = (r, x̂) (the plant's active state and the controller's), the sampled loop under
//! a push w = A e^(−t) is ξ⁺ = Φ ξ + e^(−t) g + e, where e is what the nonlinear plant
//! adds. Its linear part has the exact forced response e^(−t) Y, Y = (e^(−T) I − Φ)⁻¹ g,
//! so ζ = ξ − e^(−t) Y obeys ζ⁺ = Φ ζ + e. P = Σ (Φ/μ)ᵀᵏ (Φ/μ)ᵏ with μ between the
//! loop's spectral radius and 1 gives ‖Φ ζ‖_P ≤ λ ‖ζ‖_P, λ = μ (1 − 1/λ_max(P))^½.
//! Along a run the remainder is measured at every sample: its quadratic coefficient
//! c = ‖e‖_P / ‖ξ‖_P² over the last [`WINDOW`] samples, and κ, the contact forces' distance
//! from their linear prediction per ‖ξ‖_P². Every [`CHECK_EVERY`] samples the rest of the
//! run is bounded sample by sample: B_{j+1} = λ B_j + c (B_j + y_j)² from B = ‖ζ‖_P, with
//! y_j = e^(−t_j) ‖Y‖_P, and every figure a run reports (the deviation, the torques, each
//! contact's forces) as the same linear map of ζ (times B_j) and of Y (times e^(−t_j)).
//! When none of these bounds can change a figure the run has recorded (its peak, its 2 %
//! settling band, its torque peak, the effort limits, a foot on the floor) and the whole
//! run's contact extremes are known to within [`EXTREMES_TOLERANCE`], the run stops: its
//! figures are the full run's, the contact extremes on their safe side.
//!
//! A model-error run (masses scaled) rests at its own fixed point, not at ξ = 0: its
//! certificate ([`Certificate::at_rest`]) linearizes one sample of that run's own loop at
//! the fixed point (found by chord iterations, [`sampled_map`]), ξ being the distance from
//! it in (q ⊖ q₀, v, x̂). Its runs ([`crate::simulate::EarlyStop::AtRest`]) stop when the
//! rest cannot fall, raise the torque peak, reach an effort limit or first leave the floor,
//! and the last sample is certified within an offset and a speed; their contact extremes
//! are not a figure, so those are not waited for. A region-of-attraction run
//! ([`crate::simulate::EarlyStop::EndsWithin`]) keeps only its verdict: it stops when the
//! rest cannot fall, reach an effort limit or first leave the floor and its last sample is
//! certified within 2 % of its start, without waiting for a peak or an extreme.
//!
//! The bound is only as good as the measured remainder, so each linear bound is widened
//! by [`WIDEN`] and c and κ by [`C_SAFETY`]; a test compares early-stopped runs with
//! full-length ones on every shipped robot (`tests/integration/early_stop.rs`, and the
//! whole experiment sets in `benches/early_stop.rs`).

use nalgebra::{DMatrix, DVector, Vector3};

use crate::artifact::checked::dm;
use crate::artifact::StoredDesign;
use crate::dynamics::{self, RobotPlant};

mod at_rest;
mod sampled_map;

/// The safety factor on the measured quadratic coefficient of the remainder.
const C_SAFETY: f64 = 4.0;
/// The factor every linear bound is widened by (the maps' own quadratic remainder).
const WIDEN: f64 = 1.25;
/// The smallest ‖ξ‖_P a remainder is measured at: below it e is round-off.
const MEASURE_FLOOR: f64 = 1e-9;
/// A remainder below this (relative to ‖ξ‖_P) is round-off, not curvature.
const ROUND_OFF: f64 = 1e-12;
/// How far (relative) a certified stop may move a contact extreme a run reports: a foot
/// loaded by a push comes back to its rest force from above, so its least force is the
/// last sample's, which only the full run gives exactly; the stop waits until the bound
/// on what is left is below this.
const EXTREMES_TOLERANCE: f64 = 1e-4;
/// Samples the remainder's coefficient is taken over (the most recent).
const WINDOW: usize = 500;
/// Samples between two checks of the rest of a run (each bounds it sample by sample).
const CHECK_EVERY: usize = 50;
/// Samples of a check whose linear part is propagated exactly ([`Monitor::bound_rest`]):
/// on the quadruped 800 certified its regions of attraction as early as 2000 at less cost.
const EXACT_STEPS: usize = 800;
/// Samples measured before a run may stop (the remainder must have been seen).
const WARM_UP: usize = WINDOW;

/// One point contact's forces as linear maps of ξ and w at the operating point.
#[derive(Debug, Clone)]
struct ContactMap {
    f0: Vector3<f64>,
    normal: Vector3<f64>,
    friction: f64,
    /// ∂f/∂ξ (3 × n_ξ) and ∂f/∂w (3 × n_w).
    f_xi: DMatrix<f64>,
    f_w: DMatrix<f64>,
    /// ‖nᵀ F_ξ‖ in the P⁻¹ norm, and the largest P-ball gain of the tangential part.
    gain_n: f64,
    gain_t: f64,
}

/// What a design and its plant need to certify runs: built once per job (once per scaled
/// plant for the model-error runs, [`Certificate::at_rest`]).
#[derive(Debug, Clone)]
pub struct Certificate {
    nr: usize,
    /// The point the loop is linearized at, in ξ's coordinates (0 for the design's plant).
    center: DVector<f64>,
    /// Closed loop Φ (n_ξ × n_ξ), and the disturbance input of the plant rows (n_r × n_w)
    /// and of the controller rows through D₂ (n_c × n_w).
    phi: DMatrix<f64>,
    gamma_w: DMatrix<f64>,
    gamma_d2: DMatrix<f64>,
    /// r from x = (δq, v): the r rows of [N R]⁺.
    to_r: DMatrix<f64>,
    p: DMatrix<f64>,
    lambda: f64,
    /// δq = dev ξ (n_v × n_ξ), and max over its rows of the P⁻¹ norm; ‖δq‖∞ at the center.
    dev: DMatrix<f64>,
    dev_gain: f64,
    dev_center: f64,
    /// v = speed ξ, its largest row's P⁻¹ norm, ‖v‖∞ at the center.
    speed: DMatrix<f64>,
    speed_gain: f64,
    speed_center: f64,
    /// τ − τ_c = K (x̂ − x̂_c) as a map of ξ, and per input the P⁻¹ norm of its row.
    torque: DMatrix<f64>,
    torque_gain: Vec<f64>,
    /// The torque at the center τ_c (u₀ for the design's plant), and τ_c − u₀.
    u0: Vec<f64>,
    feedback_center: Vec<f64>,
    limits: Vec<f64>,
    contacts: Vec<ContactMap>,
    /// Every figure's map of ξ stacked: dev, speed, torque, then each contact's F_ξ.
    stack: DMatrix<f64>,
    dt: f64,
}

/// ‖c‖ in the P⁻¹ norm of each row of `m`.
fn dual_norms(m: &DMatrix<f64>, p_inv: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows())
        .map(|i| {
            let r = m.row(i);
            (r * p_inv * r.transpose())[(0, 0)].max(0.0).sqrt()
        })
        .collect()
}

/// The largest gain of `m` from the P-ball: sqrt(λ_max(M P⁻¹ Mᵀ)).
fn dual_gain(m: &DMatrix<f64>, p_inv: &DMatrix<f64>) -> f64 {
    let g = m * p_inv * m.transpose();
    let g = (&g + g.transpose()) * 0.5;
    g.symmetric_eigenvalues().max().max(0.0).sqrt()
}

/// P = Σ (Φ/μ)ᵀᵏ (Φ/μ)ᵏ, the solution of (Φ/μ)ᵀ P (Φ/μ) − P + I = 0 (the analysis
/// stage's Stein solver); `None` when it fails or is not positive definite.
fn shifted_lyapunov(phi: &DMatrix<f64>, mu: f64) -> Option<DMatrix<f64>> {
    let n = phi.nrows();
    let p = crate::analysis::lyap_discrete(&(phi / mu), &DMatrix::identity(n, n)).ok()?;
    let p = (&p + p.transpose()) * 0.5;
    (p.iter().all(|x| x.is_finite()) && p.symmetric_eigenvalues().min() >= 1.0 - 1e-9).then_some(p)
}

impl Certificate {
    /// The certificate of `design` on `plant` (the experiments' plant, with its
    /// corrector); `None` when it cannot certify: the sampled loop is not stable, a
    /// contact has a sole (its tipping margin is not bounded here), or the linear maps
    /// fail to evaluate.
    pub fn new(design: &StoredDesign, plant: &RobotPlant<'_>) -> Option<Certificate> {
        if plant.contacts.iter().any(|c| c.sole.is_some()) {
            return None;
        }
        // the loop the verification re-verifies (artifact::checked), with w as its input
        let (cl, k) = design.sampled_loop().ok()?;
        let nr = design.discrete.plant_Phi.len();
        let n = cl.a().nrows();
        let nc = n.checked_sub(nr)?;
        if nr == 0 {
            return None;
        }
        let nv = design.v0.len();
        let m = &design.model;
        let nmat = dm("model.N", &m.N, 2 * nv, nr).ok()?;
        let rmat = dm("model.R", &m.R, 2 * nv, m.R.first().map_or(0, Vec::len)).ok();
        let nrho = rmat.as_ref().map_or(0, DMatrix::ncols);
        let mut nr_full = DMatrix::zeros(2 * nv, nr + nrho);
        nr_full.view_mut((0, 0), (2 * nv, nr)).copy_from(&nmat);
        if let Some(r) = &rmat {
            nr_full.view_mut((0, nr), (2 * nv, nrho)).copy_from(r);
        }
        let to_r = crate::linalg::pinv(&nr_full).rows(0, nr).into_owned();
        Certificate::from_loop(
            design,
            plant,
            Loop {
                phi: cl.a().clone(),
                rho: design.figures.sampled.spectral_radius,
                gamma_w: cl.b().rows(0, nr).into_owned(),
                gamma_d2: cl.b().rows(nr, nc).into_owned(),
                to_r,
                nmat,
                k,
                center: DVector::zeros(n),
                q: DVector::from_column_slice(&design.q0),
                v: DVector::zeros(nv),
                u: design.u0.clone(),
            },
        )
    }

    /// The certificate of a sampled loop `l` (Φ, its inputs, the coordinates) of `design`
    /// on `plant`.
    fn from_loop(design: &StoredDesign, plant: &RobotPlant<'_>, l: Loop) -> Option<Certificate> {
        let (nr, n) = (l.nmat.ncols(), l.phi.nrows());
        let nc = n.checked_sub(nr)?;
        let nw = design.disturbance_names.len();
        // μ halfway between the spectral radius and 1: P's norm contracts by nearly μ per
        // sample (with μ = 1, by 1 − 1/λ_max(P), which a non-normal loop makes ~1 − 1e-6)
        if !(l.rho.is_finite() && l.rho < 1.0) {
            return None;
        }
        let mu = 0.5 * (1.0 + l.rho);
        let p = shifted_lyapunov(&l.phi, mu)?;
        let pmax = p.symmetric_eigenvalues().max();
        let lambda = mu * (1.0 - 1.0 / pmax).max(0.0).sqrt();
        let p_inv = p.clone().cholesky()?.inverse();
        let nv = design.v0.len();
        let rows = |from: usize| {
            let mut m = DMatrix::zeros(nv, n);
            m.view_mut((0, 0), (nv, nr))
                .copy_from(&l.nmat.rows(from, nv));
            m
        };
        let (dev, speed) = (rows(0), rows(nv));
        let gain = |m: &DMatrix<f64>| dual_norms(m, &p_inv).into_iter().fold(0.0, f64::max);
        let (dev_gain, speed_gain) = (gain(&dev), gain(&speed));
        let mut torque = DMatrix::zeros(l.k.nrows(), n);
        torque.view_mut((0, nr), (l.k.nrows(), nc)).copy_from(&l.k);
        let torque_gain = dual_norms(&torque, &p_inv);
        let limits: Vec<f64> = design
            .torque_bounds()
            .iter()
            .map(|(lo, hi)| lo.abs().min(hi.abs()))
            .collect();
        let contacts = contact_maps(plant, &l, nw, &p_inv)?;
        let maps: Vec<&DMatrix<f64>> = [&dev, &speed, &torque]
            .into_iter()
            .chain(contacts.iter().map(|c| &c.f_xi))
            .collect();
        let mut stack = DMatrix::zeros(maps.iter().map(|m| m.nrows()).sum(), n);
        let mut row = 0;
        for m in maps {
            stack.view_mut((row, 0), (m.nrows(), n)).copy_from(m);
            row += m.nrows();
        }
        Some(Certificate {
            stack,
            nr,
            dev_center: (&dev * &l.center).amax(),
            speed_center: (&speed * &l.center).amax(),
            feedback_center: l.u.iter().zip(&design.u0).map(|(u, u0)| u - u0).collect(),
            center: l.center,
            phi: l.phi,
            gamma_w: l.gamma_w,
            gamma_d2: l.gamma_d2,
            to_r: l.to_r,
            p,
            lambda,
            dev,
            dev_gain,
            speed,
            speed_gain,
            torque,
            torque_gain,
            u0: l.u,
            limits,
            contacts,
            dt: 1.0 / design.sample_rate_hz,
        })
    }

    /// ξ = (r, x̂) at (δq, v) with the controller state `x_hat`.
    fn xi(&self, dq: &DVector<f64>, v: &DVector<f64>, x_hat: &[f64]) -> DVector<f64> {
        let nv = dq.len();
        let x = DVector::from_fn(2 * nv, |i, _| if i < nv { dq[i] } else { v[i - nv] });
        let r = &self.to_r * x;
        DVector::from_fn(self.nr + x_hat.len(), |i, _| {
            let xi = if i < self.nr {
                r[i]
            } else {
                x_hat[i - self.nr]
            };
            xi - self.center[i]
        })
    }

    fn p_norm(&self, x: &DVector<f64>) -> f64 {
        x.dot(&(&self.p * x)).max(0.0).sqrt()
    }

    /// g with e^(−t) g the disturbance's part of ξ⁺ for the sample starting at t under
    /// w = A e^(−t): the plant rows see w's mean over the sample, A e^(−t)(1 − e^(−T))/T
    /// (the plant integrates w, the model holds it), and through D₂ the controller rows
    /// see w(t) when the sensors do.
    fn disturbance(&self, push: &[f64], feedthrough: bool) -> DVector<f64> {
        let mean = (1.0 - (-self.dt).exp()) / self.dt;
        let a = DVector::from_column_slice(push);
        let top = &self.gamma_w * &a * mean;
        let bottom = if feedthrough {
            &self.gamma_d2 * &a
        } else {
            DVector::zeros(self.gamma_d2.nrows())
        };
        DVector::from_fn(top.len() + bottom.len(), |i, _| {
            if i < top.len() {
                top[i]
            } else {
                bottom[i - top.len()]
            }
        })
    }
}

/// A sampled closed loop ξ⁺ = Φ ξ + Γ w in the coordinates ξ = (r, x̂) − center, with
/// r = to_r (q ⊖ q₀, v) and (q ⊖ q₀, v) = N r to first order, linearized at the state
/// (q, v) where the controller commands u.
struct Loop {
    phi: DMatrix<f64>,
    rho: f64,
    gamma_w: DMatrix<f64>,
    gamma_d2: DMatrix<f64>,
    to_r: DMatrix<f64>,
    nmat: DMatrix<f64>,
    /// τ = u + K (x̂ − x̂_c).
    k: DMatrix<f64>,
    center: DVector<f64>,
    q: DVector<f64>,
    v: DVector<f64>,
    u: Vec<f64>,
}

/// Per point contact, its force at the loop's linearization point and the linear maps
/// from ξ (by central differences of the plant along each column of N and each input)
/// and from w.
fn contact_maps(
    plant: &RobotPlant<'_>,
    l: &Loop,
    nw: usize,
    p_inv: &DMatrix<f64>,
) -> Option<Vec<ContactMap>> {
    if plant.contacts.is_empty() {
        return Some(Vec::new());
    }
    let (nmat, k) = (&l.nmat, &l.k);
    let (nr, nc) = (nmat.ncols(), k.ncols());
    let model = plant.model;
    let nv = model.nv;
    let (q0, v0) = (&l.q, &l.v);
    let u0 = DVector::from_column_slice(&l.u);
    let w0 = DVector::zeros(nw);
    let forces = |q: &DVector<f64>, v: &DVector<f64>, u: &DVector<f64>, w: &DVector<f64>| {
        plant
            .contact_wrenches(q, v, u, w)
            .ok()
            .map(|cs| cs.iter().map(|c| c.force).collect::<Vec<_>>())
    };
    let f0 = forces(q0, v0, &u0, &w0)?;
    let nk = plant.contacts.len();
    let h = 1e-6;
    // one column of ∂f/∂(·) by central differences of `at(±h)`
    let column =
        |out: &mut DMatrix<f64>, j: usize, at: &dyn Fn(f64) -> Option<Vec<Vector3<f64>>>| {
            let (plus, minus) = (at(h)?, at(-h)?);
            for (c, (a, b)) in plus.iter().zip(&minus).enumerate() {
                out.view_mut((3 * c, j), (3, 1))
                    .copy_from(&((a - b) / (2.0 * h)));
            }
            Some(())
        };
    let mut f_r = DMatrix::zeros(3 * nk, nr);
    for j in 0..nr {
        let dq = DVector::from_fn(nv, |i, _| nmat[(i, j)]);
        let dv = DVector::from_fn(nv, |i, _| nmat[(nv + i, j)]);
        column(&mut f_r, j, &|s| {
            let q = dynamics::integrate(model, q0, &dq, s).ok()?;
            forces(&q, &(v0 + &dv * s), &u0, &w0)
        })?;
    }
    let mut f_u = DMatrix::zeros(3 * nk, u0.len());
    for i in 0..u0.len() {
        column(&mut f_u, i, &|s| {
            let mut u = u0.clone();
            u[i] += s;
            forces(q0, v0, &u, &w0)
        })?;
    }
    let mut f_w = DMatrix::zeros(3 * nk, nw);
    for i in 0..nw {
        column(&mut f_w, i, &|s| {
            let mut w = w0.clone();
            w[i] += s;
            forces(q0, v0, &u0, &w)
        })?;
    }
    // F_ξ = [F_r, F_u K]
    let mut f_xi = DMatrix::zeros(3 * nk, nr + nc);
    f_xi.view_mut((0, 0), (3 * nk, nr)).copy_from(&f_r);
    f_xi.view_mut((0, nr), (3 * nk, nc)).copy_from(&(&f_u * k));
    if !f_xi.iter().chain(f_w.iter()).all(|x| x.is_finite()) {
        return None;
    }
    Some(
        plant
            .contacts
            .iter()
            .enumerate()
            .map(|(c, g)| {
                let n = g.normal;
                let block = f_xi.rows(3 * c, 3).into_owned();
                let proj = nalgebra::Matrix3::identity() - n * n.transpose();
                let normal_row = DMatrix::from_fn(1, nr + nc, |_, j| {
                    (0..3).map(|l| n[l] * block[(l, j)]).sum()
                });
                let tangential = DMatrix::from_fn(3, nr + nc, |i, j| {
                    (0..3).map(|l| proj[(i, l)] * block[(l, j)]).sum()
                });
                ContactMap {
                    f0: f0[c],
                    normal: n,
                    friction: g.friction,
                    gain_n: dual_norms(&normal_row, p_inv)[0],
                    gain_t: dual_gain(&tangential, p_inv),
                    f_xi: block,
                    f_w: f_w.rows(3 * c, 3).into_owned(),
                }
            })
            .collect(),
    )
}

/// What a run has recorded so far, which a certified stop must leave unchanged.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Recorded<'a> {
    /// The deviation every later sample must stay within (the 2 % band of the verdict).
    pub band: f64,
    pub peak_torque: f64,
    pub peak_feedback: f64,
    pub limit_hit: bool,
    /// Per contact: (least f_n, largest |f_t|/f_n) seen.
    pub contacts: &'a [(f64, f64)],
    /// Whether those extremes are a figure of the run, to be known within
    /// [`EXTREMES_TOLERANCE`] (else a stop returns the safe side of their certified range).
    pub extremes: bool,
    /// Whether the floor must hold for the rest (not once a violation is recorded and the
    /// extremes are not a figure: the first violation is the one reported).
    pub floor: bool,
    /// (‖q ⊖ q₀‖∞, ‖v‖∞) the run's last sample must be certified within, if any.
    pub at_end: Option<(f64, f64)>,
    /// Whether a check propagates the linear part exactly ([`EXACT_STEPS`]); off for an end
    /// certified to a resolution only the ball's decay reaches (a model-error run's 1e-6),
    /// where the ball's end bound is the cheap test made first.
    pub exact: bool,
}

/// The certification state of one run.
#[derive(Debug, Clone)]
pub(crate) struct Monitor<'c> {
    cert: &'c Certificate,
    /// The push's forced response Y (ξ = ζ + e^(−t) Y), and its parts in what is bounded:
    /// ‖Y‖_P, ‖dev Y‖∞, |torque Y| per input, per contact (F_ξ Y + F_w A).
    y: DVector<f64>,
    y_p: f64,
    y_dev: f64,
    y_speed: f64,
    y_torque: Vec<f64>,
    y_force: Vec<Vector3<f64>>,
    /// dev Y, speed Y and torque Y themselves (signed), for the exact phase.
    dev_y: DVector<f64>,
    speed_y: DVector<f64>,
    torque_y: DVector<f64>,
    push: Vec<f64>,
    /// ζ_k and ‖ξ_k‖_P, awaiting ζ_{k+1}; ξ_k, awaiting sample k's contact forces.
    last: Option<(DVector<f64>, f64)>,
    xi_now: Option<(DVector<f64>, f64, f64)>,
    /// ‖e‖_P / ‖ξ‖_P² over the last [`WINDOW`] samples: the loop's remainder, at the
    /// states the run is in now (its first samples also carry the push's onset).
    recent: std::collections::VecDeque<f64>,
    /// max |f − (f₀ + F_ξ ξ + F_w w)| / ‖ξ‖_P² measured over the contacts: the force
    /// map's own remainder.
    kappa: f64,
    measured: usize,
    /// Samples since the last check, and the largest ‖ξ‖_P measured.
    since_check: usize,
    largest: f64,
    /// The run's end (s): a force tending to its rest value reaches its extreme there.
    end: f64,
}

impl<'c> Monitor<'c> {
    /// The monitor of a run under the push w = `push` e^(−t); `None` when the push's forced
    /// response cannot be computed.
    pub(crate) fn new(
        cert: &'c Certificate,
        push: &[f64],
        feedthrough: bool,
        end: f64,
    ) -> Option<Monitor<'c>> {
        let n = cert.phi.nrows();
        let g = cert.disturbance(push, feedthrough);
        let m = DMatrix::identity(n, n) * (-cert.dt).exp() - &cert.phi;
        let y = m.lu().solve(&g)?;
        let a = DVector::from_column_slice(push);
        let y_force = cert
            .contacts
            .iter()
            .map(|c| {
                let f = &c.f_xi * &y + &c.f_w * &a;
                Vector3::new(f[0], f[1], f[2])
            })
            .collect();
        Some(Monitor {
            cert,
            y_p: cert.p_norm(&y),
            y_dev: (&cert.dev * &y).amax(),
            y_speed: (&cert.speed * &y).amax(),
            y_torque: (&cert.torque * &y).iter().map(|x| x.abs()).collect(),
            y_force,
            dev_y: &cert.dev * &y,
            speed_y: &cert.speed * &y,
            torque_y: &cert.torque * &y,
            y,
            push: push.to_vec(),
            last: None,
            xi_now: None,
            recent: std::collections::VecDeque::with_capacity(WINDOW),
            kappa: 0.0,
            measured: 0,
            since_check: 0,
            largest: 0.0,
            end,
        })
    }

    /// Takes in the contact forces of the sample last observed (its first RK4 stage, under
    /// the torque the controller returned): their distance from the linear map's
    /// prediction measures the force map's remainder.
    pub(crate) fn forces(&mut self, forces: &[Vector3<f64>]) {
        let Some((xi, s, t)) = self.xi_now.take() else {
            return;
        };
        if s < MEASURE_FLOOR {
            return;
        }
        let w = DVector::from_iterator(self.push.len(), self.push.iter().map(|a| a * (-t).exp()));
        for (m, f) in self.cert.contacts.iter().zip(forces) {
            let p = &m.f_xi * &xi + &m.f_w * &w;
            let pred = m.f0 + Vector3::new(p[0], p[1], p[2]);
            self.kappa = self.kappa.max((f - pred).norm() / (s * s));
        }
    }

    /// Takes sample k's state in (at time `t`: δq, v, and x̂ before the controller's step);
    /// when the rest of the run is certified to leave `recorded`'s deviation and torque
    /// figures unchanged and every contact on the floor, returns each contact's extremes
    /// over the whole run: those seen, widened to the certified bounds of the rest (a
    /// foot's force tends to its rest value, which a foot loaded by the push approaches
    /// from above: only the full run would give that last digit).
    pub(crate) fn observe(
        &mut self,
        t: f64,
        dq: &DVector<f64>,
        v: &DVector<f64>,
        x_hat: &[f64],
        recorded: &Recorded<'_>,
    ) -> Option<Vec<(f64, f64)>> {
        let cert = self.cert;
        let xi = cert.xi(dq, v, x_hat);
        let decay = (-t).exp();
        let zeta = &xi - &self.y * decay;
        if let Some((prev, s_prev)) = self.last.take() {
            if s_prev >= MEASURE_FLOOR {
                let e = &zeta - &cert.phi * &prev;
                let excess = (cert.p_norm(&e) - ROUND_OFF * s_prev).max(0.0);
                if self.recent.len() == WINDOW {
                    self.recent.pop_front();
                }
                self.recent.push_back(excess / (s_prev * s_prev));
                self.measured += 1;
            }
        }
        let s_xi = cert.p_norm(&xi);
        self.largest = self.largest.max(s_xi);
        let s = cert.p_norm(&zeta);
        self.last = Some((zeta, s_xi));
        self.xi_now = Some((xi, s_xi, t));
        self.since_check += 1;
        if self.measured < WARM_UP || !s.is_finite() || self.since_check < CHECK_EVERY {
            return None;
        }
        self.since_check = 0;
        self.bound_rest(t, s, recorded)
    }

    /// The certificate of the rest of a run from sample time `t`, where ζ is the state last
    /// observed and ‖ζ‖_P = `s`. ζ_j = Φʲ ζ + ρ_j: for up to [`EXACT_STEPS`] samples the
    /// linear part Φʲ ζ is propagated exactly and each figure takes its own value there,
    /// the remainder ρ_j bounded in the P-norm by R_{j+1} = λ R_j + c (B_j + y_j)², R₀ = 0,
    /// B_j = ‖Φʲ ζ‖_P + R_j, y_j the forced part e^(−t_j) ‖Y‖_P; from then on the whole
    /// ζ_j is in the ball B_{j+1} = λ B_j + c (B_j + y_j)² (each figure from its P⁻¹-norm
    /// gain). The exact phase only tightens the ball's bound (|ℓ Φʲ ζ| ≤ ‖ℓ‖_P⁻¹ λʲ s),
    /// and spares the wait for the ball to shrink below a direction the state is not in. A
    /// model-error run, whose end must be certified within 1e-6, uses the ball throughout:
    /// its ball bound at the end is cheap to test first.
    fn bound_rest(&self, t: f64, s: f64, recorded: &Recorded<'_>) -> Option<Vec<(f64, f64)>> {
        let cert = self.cert;
        let c = C_SAFETY * self.recent.iter().copied().fold(0.0, f64::max);
        let kappa = C_SAFETY * self.kappa;
        let step = (-cert.dt).exp();
        let steps = ((self.end - t) / cert.dt).round().max(0.0) as usize;
        let nk = cert.contacts.len();
        let (nv, nu) = (cert.dev.nrows(), cert.torque.nrows());
        // per contact: least f_n and largest |f_t| / f_n over the rest
        // (lower, upper) bounds of each
        let mut least_rest = vec![(f64::INFINITY, f64::INFINITY); nk];
        let mut most_rest = vec![(0.0_f64, 0.0_f64); nk];
        let mut peak_torque = 0.0_f64;
        let mut peak_feedback = 0.0_f64;
        let mut exact = if recorded.exact {
            EXACT_STEPS.min(steps + 1)
        } else {
            0
        };
        if let (true, Some((offset, speed))) = (exact == 0, recorded.at_end) {
            // B_j ≥ λʲ B₀: an end the bound cannot reach skips the walk through the rest
            let floor = s * cert.lambda.powi(steps.min(i32::MAX as usize) as i32);
            let end = (-self.end).exp();
            if cert.dev_center + WIDEN * (cert.dev_gain * floor + end * self.y_dev) > offset
                || cert.speed_center + WIDEN * (cert.speed_gain * floor + end * self.y_speed)
                    > speed
            {
                return None;
            }
        }
        // the exact phase's state z_j = Φʲ ζ, its image under every figure's map, and R_j;
        // in the ball phase `r` is the whole bound B_j (all of it, without a ζ to propagate)
        let mut z = match (&self.last, exact > 0) {
            (Some((zeta, _)), true) => zeta.clone(),
            _ => {
                exact = 0;
                DVector::zeros(cert.phi.nrows())
            }
        };
        let mut z_next = z.clone();
        let mut pz = z.clone();
        let mut lin = DVector::zeros(cert.stack.nrows());
        let mut r = if exact > 0 { 0.0 } else { s };
        let mut ej = (-t).exp();
        for j in 0..=steps {
            let zp = if j < exact {
                lin.gemv(1.0, &cert.stack, &z, 0.0);
                pz.gemv(1.0, &cert.p, &z, 0.0);
                z.dot(&pz).max(0.0).sqrt()
            } else {
                if j == exact && exact > 0 {
                    // from here the whole ζ_j in the ball: B_j = ‖z_j‖_P + R_j
                    pz.gemv(1.0, &cert.p, &z, 0.0);
                    r += z.dot(&pz).max(0.0).sqrt();
                    lin.fill(0.0);
                    exact = 0;
                }
                0.0
            };
            let bj = zp + r;
            let yj = ej * self.y_p;
            if !(bj.is_finite() && bj + yj <= self.largest) {
                // beyond the states the remainder was measured at
                return None;
            }
            let ball = exact == 0;
            // ‖ℓ(z_j + e^(−t_j) Y)‖∞ over the rows of a figure's map, and its ball part
            let amax = |rows: std::ops::Range<usize>, y: &DVector<f64>, y_amax: f64| {
                if ball {
                    ej * y_amax
                } else {
                    rows.zip(y.iter())
                        .fold(0.0_f64, |m, (i, yi)| m.max((lin[i] + ej * yi).abs()))
                }
            };
            let dev = cert.dev_center
                + WIDEN * (amax(0..nv, &self.dev_y, self.y_dev) + cert.dev_gain * r);
            if dev > recorded.band {
                return None;
            }
            if let (true, Some((offset, speed))) = (j == steps, recorded.at_end) {
                let v = cert.speed_center
                    + WIDEN * (amax(nv..2 * nv, &self.speed_y, self.y_speed) + cert.speed_gain * r);
                if dev > offset || v > speed {
                    return None;
                }
            }
            for (i, g) in cert.torque_gain.iter().enumerate() {
                let part = if ball {
                    ej * self.y_torque[i]
                } else {
                    (lin[2 * nv + i] + ej * self.torque_y[i]).abs()
                };
                let b = WIDEN * (g * r + part);
                peak_feedback = peak_feedback.max(cert.feedback_center[i].abs() + b);
                peak_torque = peak_torque.max(cert.u0[i].abs() + b);
                if !recorded.limit_hit && cert.u0[i].abs() + b >= cert.limits[i] {
                    return None;
                }
            }
            let remainder = kappa * (bj + yj).powi(2);
            // no contact is judged once neither its violation nor its extremes can change
            let judged = if recorded.floor || recorded.extremes {
                nk
            } else {
                0
            };
            for (k, (m, yf)) in cert
                .contacts
                .iter()
                .zip(&self.y_force)
                .enumerate()
                .take(judged)
            {
                let o = 2 * nv + nu + 3 * k;
                let fl = Vector3::new(lin[o], lin[o + 1], lin[o + 2]);
                let f = m.f0 + yf * ej + fl;
                let f_n = m.normal.dot(&f);
                let f_t = (f - m.normal * f_n).norm();
                // the exact part widened as the ball's is
                let ln = m.normal.dot(&fl);
                let (wn, wt) = (
                    (WIDEN - 1.0) * ln.abs(),
                    (WIDEN - 1.0) * (fl - m.normal * ln).norm(),
                );
                let low = f_n - wn - WIDEN * m.gain_n * r - remainder;
                let high_t = f_t + wt + WIDEN * m.gain_t * r + remainder;
                // the floor holds: it pushes, never pulls, within friction
                if low <= 0.0 || high_t > m.friction * low {
                    return None;
                }
                let high = f_n + wn + WIDEN * m.gain_n * r + remainder;
                let low_t = (f_t - wt - WIDEN * m.gain_t * r - remainder).max(0.0);
                let (l, h) = least_rest[k];
                least_rest[k] = (l.min(low), h.min(high));
                let (l, h) = most_rest[k];
                most_rest[k] = (l.max(low_t / high), h.max(high_t / low));
            }
            r = cert.lambda * r + c * (bj + yj).powi(2);
            if j < exact {
                z_next.gemv(1.0, &cert.phi, &z, 0.0);
                std::mem::swap(&mut z, &mut z_next);
            }
            ej *= step;
        }
        if peak_torque > recorded.peak_torque || peak_feedback > recorded.peak_feedback {
            return None;
        }
        // the extremes of the whole run are known to within EXTREMES_TOLERANCE: report
        // the side of the interval that is safe (the least force, the most friction)
        let mut bounds = Vec::with_capacity(nk);
        for (k, &(least, most)) in recorded.contacts.iter().enumerate() {
            let least_all = (least.min(least_rest[k].0), least.min(least_rest[k].1));
            let most_all = (most.max(most_rest[k].0), most.max(most_rest[k].1));
            if recorded.extremes
                && (least_all.1 - least_all.0 > EXTREMES_TOLERANCE * least.abs()
                    || most_all.1 - most_all.0 > EXTREMES_TOLERANCE * most.abs().max(1e-3))
            {
                return None;
            }
            let (least_all, most_all) = (least_all.0, most_all.1);
            bounds.push((least_all, most_all));
        }
        Some(bounds)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stable, strongly non-normal Φ (a slow pole coupled to a fast one): P solves
    /// Φᵀ P Φ − P = −I, and with Φ/μ the P-norm contracts by the λ the
    /// certificate uses, checked on many directions.
    #[test]
    fn the_shifted_lyapunov_matrix_contracts_by_lambda() {
        let phi = DMatrix::from_row_slice(3, 3, &[0.998, 50.0, 0.0, 0.0, 0.9, 3.0, 0.0, 0.0, 0.5]);
        let p = shifted_lyapunov(&phi, 1.0).expect("stable");
        let residual = phi.transpose() * &p * &phi - &p + DMatrix::identity(3, 3);
        assert!(residual.amax() <= 1e-9 * p.amax(), "{residual}");
        let mu = 0.5 * (1.0 + 0.998);
        let pm = shifted_lyapunov(&phi, mu).expect("stable");
        let lambda = mu * (1.0 - 1.0 / pm.symmetric_eigenvalues().max()).sqrt();
        assert!((0.998..1.0).contains(&lambda), "{lambda}");
        let norm = |x: &DVector<f64>| x.dot(&(&pm * x)).sqrt();
        for k in 0..200 {
            let a = k as f64 * 0.37;
            let x = DVector::from_vec(vec![a.sin(), (1.3 * a).cos(), (0.7 * a).sin() + 0.1]);
            assert!(norm(&(&phi * &x)) <= lambda * norm(&x) * (1.0 + 1e-12));
        }
        // the unshifted P's contraction is uselessly close to 1 here
        let lambda1 = (1.0 - 1.0 / p.symmetric_eigenvalues().max()).sqrt();
        assert!(
            1.0 - lambda1 < 0.1 * (1.0 - lambda),
            "{lambda1} vs {lambda}"
        );
        // an unstable Φ has no P
        assert!(shifted_lyapunov(&DMatrix::from_row_slice(1, 1, &[1.01]), 1.0).is_none());
    }
}
