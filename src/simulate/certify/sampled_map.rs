//! One sample of a run at rest (w = 0, no noise) as a map of χ = (q ⊖ q₀, v, x̂), its fixed
//! point and its Jacobian there: the loop a mass-scaled plant settles in, which is not
//! ξ = 0 (the load estimates take up the weight the model got wrong).

use nalgebra::{DMatrix, DVector};

use crate::artifact::reference::ReferenceController;
use crate::artifact::StoredDesign;
use crate::dynamics::{self, RobotPlant};
use crate::simulate::controller::Sensors;
use crate::simulate::integrator::{rk4_step, CLASSICAL_STAGES};
use crate::simulate::run::SimOptions;

/// Chord iterations (with the Jacobian at the nominal rest) before giving up.
const ITERATIONS: usize = 30;
/// |χ⁺ − χ|∞ below this (relative to 1 + |χ|∞) is a fixed point.
const TOLERANCE: f64 = 1e-12;
/// The central differences' step, relative to 1 + |χ_j|.
const STEP: f64 = 1e-6;

/// The sampled loop of `design`'s controller on `plant`, at rest.
pub(super) struct SampledMap<'a, 'm> {
    design: &'a StoredDesign,
    plant: &'a RobotPlant<'m>,
    opts: &'a SimOptions,
    q0: DVector<f64>,
}

impl<'a, 'm> SampledMap<'a, 'm> {
    pub(super) fn new(
        design: &'a StoredDesign,
        plant: &'a RobotPlant<'m>,
        opts: &'a SimOptions,
    ) -> Self {
        SampledMap {
            design,
            plant,
            opts,
            q0: DVector::from_column_slice(&design.q0),
        }
    }

    /// χ's size: 2 n_v + n_x̂.
    pub(super) fn dim(&self) -> usize {
        2 * self.plant.model.nv + self.design.discrete.Phi.len()
    }

    /// (q, v) of χ.
    pub(super) fn state(&self, chi: &DVector<f64>) -> Option<(DVector<f64>, DVector<f64>)> {
        let nv = self.plant.model.nv;
        let dq = chi.rows(0, nv).into_owned();
        let q = dynamics::integrate(self.plant.model, &self.q0, &dq, 1.0).ok()?;
        Some((q, chi.rows(nv, nv).into_owned()))
    }

    /// χ one sample later, as [`crate::simulate::simulate`] steps it (sensors, the
    /// controller, the plant's clamp, RK4 in `substeps`, the projection when asked);
    /// `None` when the dynamics fail.
    pub(super) fn step(&self, chi: &DVector<f64>) -> Option<DVector<f64>> {
        let (model, d) = (self.plant.model, self.design);
        let nv = model.nv;
        let (mut q, mut v) = self.state(chi)?;
        let nw = d.disturbance_names.len();
        let mut y = vec![0.0; d.sensor_names.len()];
        Sensors::new(d, model)
            .ok()?
            .measure(model, &q, &v, &vec![0.0; nw], &mut y)
            .ok()?;
        // f64 whatever the design's scalar: central differences of an f32 step would be
        // rounding noise; what the f32 step adds is in the remainder the monitor measures.
        let mut ctrl = ReferenceController::<f64>::new(d);
        ctrl.x = chi
            .rows(2 * nv, chi.len() - 2 * nv)
            .iter()
            .copied()
            .collect();
        let mut tau = ctrl.step(&y);
        self.plant.clamp(&mut tau);
        let tau = DVector::from_vec(tau);
        let substeps = self.opts.substeps.max(1);
        let h = 1.0 / d.sample_rate_hz / substeps as f64;
        let zero = |_: f64, out: &mut [f64]| out.fill(0.0);
        let mut w = DVector::zeros(nw);
        for s in 0..substeps {
            let t = s as f64 * h;
            (q, v) = rk4_step(
                self.plant,
                &q,
                &v,
                &tau,
                &zero,
                &mut w,
                t,
                h,
                CLASSICAL_STAGES,
                None,
            )
            .ok()?;
        }
        if self.opts.project {
            (q, v) = self.plant.project(&q, &v)?;
        }
        let dq = dynamics::difference(model, &self.q0, &q).ok()?;
        let mut out = DVector::zeros(chi.len());
        out.rows_mut(0, nv).copy_from(&dq);
        out.rows_mut(nv, nv).copy_from(&v);
        out.rows_mut(2 * nv, chi.len() - 2 * nv)
            .copy_from_slice(&ctrl.x);
        out.iter().all(|x| x.is_finite()).then_some(out)
    }

    /// ∂χ⁺/∂χ at `chi` by central differences.
    pub(super) fn jacobian(&self, chi: &DVector<f64>) -> Option<DMatrix<f64>> {
        let n = chi.len();
        let mut j = DMatrix::zeros(n, n);
        for c in 0..n {
            let h = STEP * (1.0 + chi[c].abs());
            let mut plus = chi.clone();
            plus[c] += h;
            let mut minus = chi.clone();
            minus[c] -= h;
            let d = (self.step(&plus)? - self.step(&minus)?) / (2.0 * h);
            j.set_column(c, &d);
        }
        Some(j)
    }

    /// The fixed point χ* of [`SampledMap::step`] from the nominal rest χ = 0 (chord
    /// iterations with the Jacobian there: the loop is nearly linear in the load it
    /// settles under); `None` when they do not converge.
    pub(super) fn fixed_point(&self) -> Option<DVector<f64>> {
        let n = self.dim();
        let mut chi = DVector::zeros(n);
        let j0 = self.jacobian(&chi)?;
        let lu = (j0 - DMatrix::identity(n, n)).lu();
        for _ in 0..ITERATIONS {
            let g = self.step(&chi)? - &chi;
            if g.amax() <= TOLERANCE * (1.0 + chi.amax()) {
                return Some(chi);
            }
            chi -= lu.solve(&g)?;
        }
        None
    }
}
