//! A stored design as its readers take it (`Config::from_design`, `hinfgen simulate
//! --design`): sealed ([`StoredDesign::from_json`]), its discrete loop re-verified, and
//! checked against the URDF and spec it is used with.
//!
//! The digests catch an edit; the re-verification catches one whose digests were made
//! again (or a format-3 file, which has none): the loop of the stored matrices must be the
//! stored gains sampled at the stored rate, Schur stable, with the stored spectral radius
//! and H∞ norm.

use nalgebra::DMatrix;

use super::{ArtifactError, StoredDesign};
use crate::analysis::sampled::{
    discretize_controller, discretize_plant, sampled_closed_loop, DiscreteController,
    DiscretePlant, SAMPLED_STABILITY_MARGIN,
};
use crate::analysis::verify::DesignGains;
use crate::analysis::{hinf_norm_discrete, spectral_radius, HinfOptions, LinearModel};
use crate::inputs::{input_hash, Inputs};

/// Relative tolerance of the recomputed spectral radius and H∞ norm against the stored
/// ones: the same computation on the same numbers, so only another machine's rounding
/// (far below this) separates them.
pub(crate) const REVERIFY_REL_TOL: f64 = 1e-6;

/// Relative tolerance of the stored discrete matrices against the stored gains sampled
/// again (an exact copy up to the rounding of the matrix exponential).
pub(crate) const RESAMPLE_REL_TOL: f64 = 1e-9;

impl StoredDesign {
    /// Reads a `design.json` the way every reader does: [`StoredDesign::read`] (the
    /// digests), then [`StoredDesign::verify_loop`]. The warnings: a format-3 file has no
    /// digests, so only its loop is vouched for.
    ///
    /// # Errors
    /// As [`StoredDesign::read`] and [`StoredDesign::verify_loop`].
    pub fn load(path: &std::path::Path) -> Result<(StoredDesign, Vec<String>), ArtifactError> {
        let d = StoredDesign::read(path)?;
        let name = path.display().to_string();
        d.verify_loop(&name)?;
        let mut warnings = Vec::new();
        if !d.is_sealed() {
            warnings.push(format!(
                "{name} is format {} and records no digests of its parts: its discrete loop \
                 re-verifies, the rest is taken as it is; regenerate it with `hinfgen {}`",
                d.format, d.urdf_file
            ));
        }
        Ok((d, warnings))
    }

    /// Re-verifies the stored discrete loop (`name` is the file, for the message): the
    /// stored controller and plant are the stored gains and model sampled at
    /// `sample_rate_hz`, the loop of the stored matrices is Schur stable with the stored
    /// spectral radius and sampled H∞ norm, and a norm above the stored γ is one the
    /// design says it has.
    ///
    /// # Errors
    /// [`ArtifactError::Reverify`] naming what broke, with the numbers.
    pub fn verify_loop(&self, name: &str) -> Result<(), ArtifactError> {
        let broke = |what: String| ArtifactError::Reverify {
            path: name.to_string(),
            what,
            urdf: self.urdf_file.clone(),
        };
        let (model, ctrl, plant, k_r, k_rho, l) = self.matrices().map_err(broke)?;
        let s = &self.figures.sampled;
        let cl = sampled_closed_loop(&model, &plant, &ctrl)
            .map_err(|e| broke(format!("the stored discrete loop cannot be formed: {e}")))?;
        let radius = spectral_radius(cl.a())
            .map_err(|e| broke(format!("the stored discrete loop's eigenvalues: {e}")))?;
        if radius > 1.0 - SAMPLED_STABILITY_MARGIN
            || rel(radius, s.spectral_radius) > REVERIFY_REL_TOL
        {
            return Err(broke(format!(
                "the stored discrete loop has spectral radius {radius:.9} (stored: {:.9}){}",
                s.spectral_radius,
                if radius >= 1.0 {
                    ": it is unstable"
                } else {
                    ""
                }
            )));
        }
        let norm = hinf_norm_discrete(&cl, &HinfOptions::default())
            .map_err(|e| broke(format!("the stored discrete loop's H∞ norm: {e}")))?
            .norm;
        if rel(norm, s.hinf_norm) > REVERIFY_REL_TOL {
            return Err(broke(format!(
                "the stored discrete loop has H∞ norm {norm:.9e} (stored: {:.9e})",
                s.hinf_norm
            )));
        }
        let gamma = self.figures.gamma;
        if rel(s.continuous_gamma, gamma) > REVERIFY_REL_TOL {
            return Err(broke(format!(
                "figures.gamma = {gamma:.9e} is not the γ the sampled loop was verified against \
                 ({:.9e})",
                s.continuous_gamma
            )));
        }
        if norm > gamma && s.warnings.is_empty() {
            return Err(broke(format!(
                "the stored discrete loop's H∞ norm {norm:.9e} exceeds the stored γ = {gamma:.9e} \
                 and the design records no such excess"
            )));
        }
        // The matrices the crate runs are the certified gains sampled at the crate's rate.
        let g = DesignGains {
            k_r: &k_r,
            k_rho: &k_rho,
            l: &l,
        };
        let resampled = discretize_controller(&model, g, ctrl.dt)
            .map_err(|e| broke(format!("the stored gains cannot be sampled again: {e}")))?;
        let plant_now = discretize_plant(&model, plant.dt)
            .map_err(|e| broke(format!("the stored model cannot be sampled again: {e}")))?;
        let pairs = [
            ("discrete.Phi", &ctrl.phi, &resampled.phi),
            ("discrete.Gamma", &ctrl.gamma, &resampled.gamma),
            ("discrete.K", &ctrl.k, &resampled.k),
            ("discrete.Phi_e", &ctrl.phi_e, &resampled.phi_e),
            ("discrete.Gamma_u", &ctrl.gamma_u, &resampled.gamma_u),
            ("discrete.plant_Phi", &plant.phi, &plant_now.phi),
            ("discrete.plant_Gamma_u", &plant.gamma_u, &plant_now.gamma_u),
            ("discrete.plant_Gamma_w", &plant.gamma_w, &plant_now.gamma_w),
            ("discrete.plant_C", &plant.c, &plant_now.c),
            ("discrete.plant_D2", &plant.d2, &plant_now.d2),
        ];
        for (part, stored, now) in pairs {
            let diff = (stored - now).abs().max();
            if diff > RESAMPLE_REL_TOL * now.abs().max().max(1.0) {
                return Err(broke(format!(
                    "{part} is not the stored gains and model sampled at {} Hz \
                     (they differ by up to {diff:.3e})",
                    self.sample_rate_hz
                )));
            }
        }
        Ok(())
    }

    /// The stored sampled loop in (r, x̂) with w as its input (the one
    /// [`StoredDesign::verify_loop`] re-verifies: Φ = [Φ_p, Γ_u K; Γ C_r, Φ_c], the input
    /// [Γ_w; Γ D₂]) and the controller's K (n_u × n).
    ///
    /// # Errors
    /// A stored matrix of the wrong shape or not finite, named.
    pub(crate) fn sampled_loop(
        &self,
    ) -> Result<(crate::analysis::DiscreteStateSpace, DMatrix<f64>), String> {
        let (model, ctrl, plant, ..) = self.matrices()?;
        let cl = sampled_closed_loop(&model, &plant, &ctrl).map_err(|e| e.to_string())?;
        Ok((cl, ctrl.k))
    }

    /// The stored model, the discrete controller and plant, and K_r, K_ρ, L as matrices.
    #[allow(clippy::type_complexity)]
    fn matrices(
        &self,
    ) -> Result<
        (
            LinearModel,
            DiscreteController,
            DiscretePlant,
            DMatrix<f64>,
            DMatrix<f64>,
            DMatrix<f64>,
        ),
        String,
    > {
        let (n, ny, nu) = self.dims();
        let nr = self.discrete.plant_Phi.len();
        let nw = self.disturbance_names.len();
        let nz = self.model.C1.len();
        let nrho = n
            .checked_sub(nr)
            .ok_or("discrete.Phi is smaller than discrete.plant_Phi")?;
        let m = &self.model;
        let d = &self.discrete;
        let dt = 1.0 / self.sample_rate_hz;
        let model = LinearModel {
            a_r: dm("model.A_r", &m.A_r, nr, nr)?,
            a_rho: dm("model.A_rho", &m.A_rho, nr, nrho)?,
            b: dm("model.B", &m.B, nr, nu)?,
            d1: dm("model.D1", &m.D1, nr, nw)?,
            ce: dm("model.CE", &m.CE, ny, n)?,
            d2: dm("model.D2", &m.D2, ny, nw)?,
            c1: dm("model.C1", &m.C1, nz, nr)?,
            c2: dm("model.C2", &m.C2, nz, n)?,
            d3: dm("model.D3", &m.D3, nz, nw)?,
            d12: match &m.D12 {
                Some(v) => dm("model.D12", v, nz, nu)?,
                None => DMatrix::zeros(nz, nu),
            },
            k_rho_null: None,
        };
        let ctrl = DiscreteController {
            dt,
            phi: dm("discrete.Phi", &d.Phi, n, n)?,
            gamma: dm("discrete.Gamma", &d.Gamma, n, ny)?,
            k: dm("discrete.K", &d.K, nu, n)?,
            phi_e: dm("discrete.Phi_e", &d.Phi_e, n, n)?,
            gamma_u: dm("discrete.Gamma_u", &d.Gamma_u, n, nu)?,
        };
        let plant = DiscretePlant {
            dt,
            phi: dm("discrete.plant_Phi", &d.plant_Phi, nr, nr)?,
            gamma_u: dm("discrete.plant_Gamma_u", &d.plant_Gamma_u, nr, nu)?,
            gamma_w: dm("discrete.plant_Gamma_w", &d.plant_Gamma_w, nr, nw)?,
            c: dm("discrete.plant_C", &d.plant_C, ny, nr)?,
            d2: dm("discrete.plant_D2", &d.plant_D2, ny, nw)?,
        };
        let g = &self.gains;
        Ok((
            model,
            ctrl,
            plant,
            dm("gains.K_r", &g.K_r, nu, nr)?,
            dm("gains.K_rho", &g.K_rho, nu, nrho)?,
            dm("gains.L", &g.L, n, ny)?,
        ))
    }

    /// Checks that this design (read from `name`) was made for `inputs`: the same bytes
    /// (its input hash) give no finding; other bytes with the same names and dimensions
    /// (q, v, torques, sensors, disturbances, constraint rows) give a warning.
    ///
    /// # Errors
    /// [`ArtifactError::OtherInputs`] naming the first name or dimension that differs.
    pub fn check_inputs(&self, name: &str, inputs: &Inputs) -> Result<Vec<String>, ArtifactError> {
        let urdf = inputs.urdf.name().to_string();
        let given = format!("{urdf} + {}", inputs.spec_path.display());
        let here = input_hash(
            inputs.urdf.text().as_bytes(),
            inputs.spec.spec.source.text().as_bytes(),
        );
        if here == self.input_hash {
            return Ok(Vec::new());
        }
        let model = &inputs.urdf.model;
        let spec = &inputs.spec;
        let coordinates = model.coordinate_names();
        let torques: Vec<String> = spec
            .actuated
            .iter()
            .map(|&i| coordinates[i].clone())
            .collect();
        let sensors: Vec<String> = spec
            .spec
            .sensors
            .iter()
            .map(|s| s.name.as_str().to_string())
            .collect();
        let disturbances: Vec<String> = spec
            .spec
            .disturbances
            .iter()
            .map(|d| d.name.as_str().to_string())
            .collect();
        let mut what = None;
        if (self.q0.len(), self.v0.len()) != (model.nq, model.nv) {
            what = Some(format!(
                "the design has n_q = {}, n_v = {}, the URDF n_q = {}, n_v = {}",
                self.q0.len(),
                self.v0.len(),
                model.nq,
                model.nv
            ));
        }
        for (kind, stored, now) in [
            (
                "torques (actuated coordinates)",
                &self.input_names,
                &torques,
            ),
            ("sensors", &self.sensor_names, &sensors),
            ("disturbances", &self.disturbance_names, &disturbances),
        ] {
            if what.is_none() {
                what = names_differ(kind, stored, now);
            }
        }
        if let (None, Some(nl)) = (&what, &self.nonlinear) {
            let rows = spec.constraint_rows() + model.mimics.len();
            if nl.nc != rows {
                what = Some(format!(
                    "the design has {} constraint rows, the URDF and spec give {rows}",
                    nl.nc
                ));
            }
        }
        if let Some(what) = what {
            return Err(ArtifactError::OtherInputs {
                path: name.to_string(),
                inputs: given,
                what,
                urdf,
            });
        }
        Ok(vec![format!(
            "{name} was made from other inputs than {given} (its input hash differs; the \
             names and dimensions agree, so it runs, but it is not these inputs' design); \
             regenerate it with `hinfgen {urdf}`"
        )])
    }
}

/// "sensors: the design's are a, b, c, the spec's a, b, d (the 3rd differs)".
fn names_differ(kind: &str, stored: &[String], now: &[String]) -> Option<String> {
    if stored == now {
        return None;
    }
    let at = stored
        .iter()
        .zip(now)
        .position(|(a, b)| a != b)
        .map_or_else(
            || format!("{} against {}", stored.len(), now.len()),
            |i| format!("#{} is `{}` against `{}`", i + 1, stored[i], now[i]),
        );
    Some(format!(
        "{kind}: the design's are [{}], these inputs' [{}] ({at})",
        stored.join(", "),
        now.join(", ")
    ))
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// A row-major stored matrix `name` as a matrix of `rows` × `cols`, checked (shape,
/// finite entries).
pub(crate) fn dm(
    name: &str,
    v: &[Vec<f64>],
    rows: usize,
    cols: usize,
) -> Result<DMatrix<f64>, String> {
    if v.len() != rows || v.iter().any(|r| r.len() != cols) {
        return Err(format!("{name} is not {rows}×{cols}"));
    }
    if v.iter().flatten().any(|x| !x.is_finite()) {
        return Err(format!("{name} has a non-finite entry"));
    }
    Ok(DMatrix::from_fn(rows, cols, |i, j| v[i][j]))
}
