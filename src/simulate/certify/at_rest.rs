//! The certificate of a run at rest on a plant the design was not made for (masses and
//! inertias scaled): the loop settles at its own fixed point χ* = (q* ⊖ q₀, v*, x̂*), the
//! load estimates x̂* holding the weight the model got wrong, so the design's Φ about
//! ξ = 0 does not contract to it. Here Φ is the Jacobian of one sample of that plant's
//! loop at χ* ([`SampledMap`]), in the coordinates ξ = χ − χ* (n_r = 2 n_v: the
//! constraint directions, held by the corrector, are among its stable modes).

use nalgebra::DMatrix;

use super::sampled_map::SampledMap;
use super::{Certificate, Loop};
use crate::artifact::StoredDesign;
use crate::dynamics::RobotPlant;
use crate::simulate::run::SimOptions;

impl Certificate {
    /// The certificate of runs at rest (w = 0) of `design` on `plant` integrated as
    /// `opts` says, for a stop that needs the run to end within `max_offset` (rad or m) of
    /// q₀; `None` when the loop has no fixed point it converges to (spectral radius ≥ 1),
    /// its fixed point is further than `max_offset` from q₀ (no run could stop: the
    /// certificate would cost its Jacobian and Lyapunov solve for nothing), a contact has
    /// a sole, or the maps fail to evaluate.
    pub fn at_rest(
        design: &StoredDesign,
        plant: &RobotPlant<'_>,
        opts: &SimOptions,
        max_offset: f64,
    ) -> Option<Certificate> {
        if plant.contacts.iter().any(|c| c.sole.is_some()) {
            return None;
        }
        let map = SampledMap::new(design, plant, opts);
        let center = map.fixed_point()?;
        if center.rows(0, plant.model.nv).amax() > max_offset {
            return None;
        }
        let phi = map.jacobian(&center)?;
        let rho = crate::analysis::spectral_radius(&phi).ok()?;
        let nx = 2 * plant.model.nv;
        let nc = map.dim() - nx;
        let nw = design.disturbance_names.len();
        let (_, k) = design.sampled_loop().ok()?;
        // the torque at χ*, as the controller commands it there
        let x_star: Vec<f64> = center.rows(nx, nc).iter().copied().collect();
        let mut u: Vec<f64> = (0..k.nrows())
            .map(|i| design.u0[i] + (0..nc).map(|j| k[(i, j)] * x_star[j]).sum::<f64>())
            .zip(design.torque_bounds())
            .map(|(t, (lo, hi))| t.clamp(lo, hi))
            .collect();
        plant.clamp(&mut u);
        let (q, v) = map.state(&center)?;
        let eye = DMatrix::identity(nx, nx);
        Certificate::from_loop(
            design,
            plant,
            Loop {
                phi,
                rho,
                gamma_w: DMatrix::zeros(nx, nw),
                gamma_d2: DMatrix::zeros(nc, nw),
                to_r: eye.clone(),
                nmat: eye,
                k,
                center,
                q,
                v,
                u,
            },
        )
    }
}
