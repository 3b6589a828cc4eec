//! The stable JSON of a design (`hinfgen synthesize --json`).

use std::collections::BTreeMap;

use serde::Serialize;

use super::{design_gains, Design};

/// JSON of a design (`hinfgen synthesize --json`); keys are stable.
#[derive(Debug, Clone, Serialize)]
pub struct DesignJson {
    pub gamma: f64,
    pub epsilon: f64,
    pub kappa: f64,
    pub status: String,
    pub n_r: usize,
    pub n_rho: usize,
    #[serde(rename = "K_r")]
    pub k_r: Vec<Vec<f64>>,
    #[serde(rename = "K_rho")]
    pub k_rho: Vec<Vec<f64>>,
    #[serde(rename = "L")]
    pub l: Vec<Vec<f64>>,
    pub solves: usize,
    pub statuses: BTreeMap<String, usize>,
    pub closed_loop: ClosedLoopJson,
    pub poles: Vec<[f64; 2]>,
    pub hinf_norm: f64,
    pub peak_frequency: f64,
    pub l2_ratio_exp: Option<f64>,
    pub rho_residual: f64,
    pub gain_norms: BTreeMap<String, f64>,
    pub fastest_pole: f64,
    /// max Re λ of the continuous closed loop (rad/s).
    pub spectral_abscissa: f64,
    /// α of `[synthesis] min_decay_rate` (0: none) and ‖T_wz(s − α)‖∞ of the shifted loop
    /// (null without α): the decay-rate certificate, checked like γ.
    pub min_decay_rate: f64,
    pub shifted_hinf_norm: Option<f64>,
    pub removed: Vec<String>,
    pub trials: Vec<[f64; 2]>,
    pub timings: TimingsJson,
    /// The certified contact margin (ground contacts only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_margin: Option<super::contact_margin::ContactMargin>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ClosedLoopJson {
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    pub b: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    pub c: Vec<Vec<f64>>,
    #[serde(rename = "D")]
    pub d: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, Serialize)]
pub struct TimingsJson {
    pub per_solve_ms: f64,
    pub search_ms: f64,
}

impl Design {
    /// The stable JSON form.
    pub fn to_json(&self) -> DesignJson {
        use crate::linalg::rows;
        let gains = &self.gains;
        let cl =
            crate::analysis::verify::closed_loop(&self.linearization.model, design_gains(gains));
        let (a, b, c, d) = match &cl {
            Ok(s) => (rows(s.a()), rows(s.b()), rows(s.c()), rows(s.d())),
            Err(_) => Default::default(),
        };
        let eps = self.chosen.epsilon;
        let v = &self.verification;
        let mut gain_norms = BTreeMap::new();
        gain_norms.insert("K_r".to_string(), v.gain_norm_kr);
        gain_norms.insert("L".to_string(), v.gain_norm_l);
        DesignJson {
            gamma: self.gamma(),
            epsilon: eps,
            kappa: crate::synthesis::search::kappa_of(eps),
            status: self.chosen.status.name().into(),
            n_r: self.linearization.model.n_r(),
            n_rho: self.linearization.model.n_rho(),
            k_r: rows(&gains.k_r),
            k_rho: rows(&gains.k_rho),
            l: rows(&gains.l),
            solves: self.search.solves(),
            statuses: self
                .search
                .statuses_by_name()
                .into_iter()
                .map(|(k, n)| (k.to_string(), n))
                .collect(),
            closed_loop: ClosedLoopJson { a, b, c, d },
            poles: v.poles.iter().map(|p| [p.0, p.1]).collect(),
            hinf_norm: v.hinf_norm.unwrap_or(f64::NAN),
            peak_frequency: v.peak_frequency.unwrap_or(f64::NAN),
            l2_ratio_exp: v.l2_ratio_exp,
            rho_residual: v.rho_residual,
            gain_norms,
            fastest_pole: v.fastest_pole,
            spectral_abscissa: v.spectral_abscissa,
            min_decay_rate: v.min_decay_rate,
            shifted_hinf_norm: v.shifted_hinf_norm,
            removed: crate::linearize::findings::texts(&self.linearization.checks.removed),
            trials: self
                .search
                .trials
                .iter()
                .map(|t| [t.epsilon, t.gamma.unwrap_or(f64::NAN)])
                .collect(),
            timings: TimingsJson {
                per_solve_ms: self.search.per_solve_ms(),
                search_ms: self.search.search_ms,
            },
            contact_margin: self.contact_margin.clone(),
        }
    }
}
