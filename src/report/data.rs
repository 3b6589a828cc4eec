//! The numbers behind the plots, computed from a design by the analysis stage alone.

use nalgebra::DVector;

use super::ReportError;
use crate::analysis::{exp_input_trajectory, verify::closed_loop, StateSpace};
use crate::design::{design_gains, Design};
use crate::synthesis::search::Trial;

/// Samples of the time response (including t = 0).
pub const RESPONSE_SAMPLES: usize = 601;
/// Log-spaced frequencies of the σ sweep (the peak frequency is added when it is finite).
pub const SIGMA_SAMPLES: usize = 401;
/// The slow-pole panel appears when two consecutive pole magnitudes differ by this factor.
pub const ZOOM_FACTOR: f64 = 10.0;

/// z(t) for w(t) = e^{−t}·1 from rest.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    pub times: Vec<f64>,
    /// One series per output z_i, each as long as `times`.
    pub z: Vec<Vec<f64>>,
    /// w(t) = e^{−t}.
    pub w: Vec<f64>,
}

/// Singular values of T_wz(jω).
#[derive(Debug, Clone, PartialEq)]
pub struct Sigma {
    pub omegas: Vec<f64>,
    /// σ_i(ω), i = 1 … min(n_z, n_w), each as long as `omegas`.
    pub sigmas: Vec<Vec<f64>>,
}

/// Everything the plots draw.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotData {
    pub response: Response,
    pub sigma: Sigma,
    pub poles: Vec<(f64, f64)>,
    /// The slow-pole panel (bound on |λ|, its poles), see [`zoom`].
    pub zoom: Option<(f64, Vec<(f64, f64)>)>,
    pub discrete_poles: Option<Vec<(f64, f64)>>,
    pub trials: Vec<Trial>,
    pub chosen_epsilon: f64,
    pub gamma: f64,
    pub hinf_norm: f64,
    pub peak_frequency: f64,
    pub n_z: usize,
}

fn analysis_err(what: &str) -> impl Fn(crate::analysis::AnalysisError) -> ReportError + '_ {
    move |source| ReportError::Analysis {
        what: what.to_string(),
        source,
    }
}

/// The closed loop w → z of the design.
pub(crate) fn closed_loop_of(design: &Design) -> Result<StateSpace, ReportError> {
    closed_loop(&design.linearization.model, design_gains(&design.gains))
        .map_err(analysis_err("closed loop"))
}

/// Horizon of the response: six time constants of the slowest closed-loop pole (and of
/// w), at most a minute, rounded up to whole seconds.
pub fn horizon(spectral_abscissa: f64) -> f64 {
    let slow = if spectral_abscissa.is_finite() && spectral_abscissa < 0.0 {
        -spectral_abscissa
    } else {
        1.0
    };
    (6.0 / slow.min(1.0)).clamp(6.0, 60.0).ceil()
}

/// z(t) for w = e^{−t} on every disturbance channel.
pub fn response(sys: &StateSpace, t_end: f64) -> Result<Response, ReportError> {
    let n = RESPONSE_SAMPLES - 1;
    let times: Vec<f64> = (0..=n).map(|k| k as f64 * t_end / n as f64).collect();
    let v = DVector::from_element(sys.n_inputs(), 1.0);
    let out = exp_input_trajectory(sys, &v, 1.0, &times).map_err(analysis_err("time response"))?;
    let z = (0..sys.n_outputs())
        .map(|i| out.iter().map(|zk| zk[i]).collect())
        .collect();
    let w = times.iter().map(|t| (-t).exp()).collect();
    Ok(Response { times, z, w })
}

/// Frequency grid: a decade below the slowest pole to a decade above the fastest.
pub fn frequency_grid(poles: &[(f64, f64)], peak: f64) -> Vec<f64> {
    let mags: Vec<f64> = poles
        .iter()
        .map(|p| p.0.hypot(p.1))
        .filter(|m| m.is_finite() && *m > 0.0)
        .collect();
    let slow = mags.iter().copied().fold(f64::INFINITY, f64::min);
    let fast = mags.iter().copied().fold(0.0, f64::max);
    let (slow, fast) = if slow.is_finite() && fast > 0.0 {
        (slow, fast)
    } else {
        (1.0, 1.0)
    };
    let lo = slow.log10().floor() - 1.0;
    let hi = fast.log10().ceil() + 1.0;
    let n = SIGMA_SAMPLES - 1;
    let mut omegas: Vec<f64> = (0..=n)
        .map(|k| 10f64.powf(lo + (hi - lo) * k as f64 / n as f64))
        .collect();
    if peak.is_finite() && peak > omegas[0] && peak < omegas[n] {
        let at = omegas.partition_point(|w| *w < peak);
        if omegas[at] != peak {
            omegas.insert(at, peak);
        }
    }
    omegas
}

/// σ_i(T_wz(jω)) over the grid.
pub fn sigma(sys: &StateSpace, omegas: &[f64]) -> Result<Sigma, ReportError> {
    let k = sys.n_outputs().min(sys.n_inputs());
    let mut sigmas = vec![Vec::with_capacity(omegas.len()); k];
    for &w in omegas {
        let s = sys
            .singular_values_at(w)
            .map_err(analysis_err("singular values"))?;
        for (i, series) in sigmas.iter_mut().enumerate() {
            series.push(s.get(i).copied().unwrap_or(0.0));
        }
    }
    Ok(Sigma {
        omegas: omegas.to_vec(),
        sigmas,
    })
}

/// The slow-pole panel: (bound on |λ|, poles within it). The poles' magnitudes are sorted
/// and split at the widest ratio between neighbours; the panel exists when that ratio is
/// at least [`ZOOM_FACTOR`] and shows the poles below the split.
pub(crate) fn zoom(poles: &[(f64, f64)]) -> Option<(f64, Vec<(f64, f64)>)> {
    let mut mags: Vec<f64> = poles
        .iter()
        .map(|p| p.0.hypot(p.1))
        .filter(|m| m.is_finite())
        .collect();
    mags.sort_by(f64::total_cmp);
    let (bound, ratio) = mags
        .windows(2)
        .filter(|w| w[0] > 0.0)
        .map(|w| (w[0], w[1] / w[0]))
        .fold(
            (f64::NAN, 0.0),
            |best, x| if x.1 > best.1 { x } else { best },
        );
    if ratio < ZOOM_FACTOR {
        return None;
    }
    let inside = poles
        .iter()
        .filter(|p| p.0.hypot(p.1) <= bound)
        .copied()
        .collect();
    Some((bound, inside))
}

/// Computes every plot's data.
pub(crate) fn plot_data(design: &Design) -> Result<PlotData, ReportError> {
    let sys = closed_loop_of(design)?;
    let v = &design.verification;
    let response = response(&sys, horizon(v.spectral_abscissa))?;
    let peak = v.peak_frequency.unwrap_or(f64::NAN);
    let sigma = sigma(&sys, &frequency_grid(&v.poles, peak))?;
    Ok(PlotData {
        response,
        sigma,
        poles: v.poles.clone(),
        zoom: zoom(&v.poles),
        discrete_poles: Some(design.sampled.verification.poles.clone()),
        trials: design.search.trials.clone(),
        chosen_epsilon: design.chosen.epsilon,
        gamma: design.gamma(),
        hinf_norm: v.hinf_norm.unwrap_or(f64::NAN),
        peak_frequency: peak,
        n_z: sys.n_outputs(),
    })
}

/// One push of the nonlinear loop with the sampled linear prediction (the simulate
/// stage's own type: the report only draws it).
pub use crate::simulate::PushTrace;

/// What the section "Nonlinear closed loop" and its plots show, as plain data: the
/// figures stored in `design.json`, the unit of each coordinate and disturbance, and
/// the push trajectories.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationData {
    pub figures: crate::artifact::SimulationFigures,
    /// (coordinate name, "rad" or "m"), in the model's order.
    pub coordinate_units: Vec<(String, String)>,
    /// (disturbance name, unit of w), in w's order.
    pub disturbance_units: Vec<(String, String)>,
    pub traces: Vec<PushTrace>,
    /// The same spec designed without its robustness options (`design.json`'s `baseline`).
    pub baseline: Option<crate::artifact::Baseline>,
}

impl SimulationData {
    /// The unit of a coordinate ("rad" when unknown).
    pub(crate) fn coordinate_unit(&self, name: &str) -> &str {
        self.coordinate_units
            .iter()
            .find(|(n, _)| n == name)
            .map_or("rad", |(_, u)| u.as_str())
    }

    /// The unit of a disturbance's w ("" when unknown).
    pub(crate) fn disturbance_unit(&self, name: &str) -> &str {
        self.disturbance_units
            .iter()
            .find(|(n, _)| n == name)
            .map_or("", |(_, u)| u.as_str())
    }
}
