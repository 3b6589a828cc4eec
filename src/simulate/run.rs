//! One closed-loop run: the sampled controller on the nonlinear plant.
//!
//! At each sample instant t_k = k·T (T = 1/sample rate): the sensors are read at the state
//! x(t_k) (with w(t_k)), the controller returns τ_k, the actuators clamp it at the URDF
//! effort limits, and τ_k is held over [t_k, t_k + T] (zero-order hold) while RK4 integrates
//! the plant in `substeps` equal steps.

use nalgebra::DVector;
use serde::Serialize;

use super::certify::{Certificate, Monitor, Recorded};
use super::controller::{LoopController, Sensors};
use super::integrator::{rk4_step, CLASSICAL_STAGES};
use super::SimError;
use crate::artifact::simulation::{ContactExtremes, ContactViolation};
use crate::artifact::StoredDesign;
use crate::dynamics::{self, Baumgarte, ConstrainedPlant, DynamicsError, RobotPlant};

/// How the plant is integrated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SimOptions {
    /// RK4 steps per controller sample (≥ 1; default 1).
    pub substeps: usize,
    /// Constraint stabilization gains (default α = β = 50 /s): the corrector the
    /// experiments give the robot's plant ([`super::experiments::Context::new`]);
    /// [`simulate`] runs the plant it is given as it is.
    pub baumgarte: Baumgarte,
    /// Put (q, v) back on the constraint manifold after every sample (Gauss–Newton and a
    /// velocity projection) besides Baumgarte stabilization (default off).
    pub project: bool,
    /// When w(t) is evaluated inside a sample (default: at every RK4 stage time).
    pub disturbance_timing: DisturbanceTiming,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            substeps: 1,
            baumgarte: Baumgarte::default(),
            project: false,
            disturbance_timing: DisturbanceTiming::Stages,
        }
    }
}

/// When the disturbance w(t) is evaluated during a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DisturbanceTiming {
    /// At each RK4 stage time t, t + h/2, t + h/2, t + h (the classical method: the impulse
    /// of w is integrated to O(h⁴)).
    Stages,
    /// Held at w(t_k) over the whole sample, as the sampled linear model has it.
    Held,
    /// At t, t, t, t + h for the four stages: the convention of the Pinocchio reference
    /// trajectories (`tests/fixtures/nonlinear/`), kept only to reproduce them. It
    /// integrates the impulse of a varying w with an O(h) error (for w = A·e^(−t) the
    /// force of each step is A·e^(−t)(1 − h/6) instead of (1 − h/2)).
    ReferenceStages,
}

/// What one run does.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Initial configuration (n_q) and velocity (n_v).
    pub q: DVector<f64>,
    pub v: DVector<f64>,
    /// Simulated time (s), rounded to whole samples.
    pub duration: f64,
    /// Push amplitude per disturbance channel (n_w, the spec's units): w(t) = A·e^(−t).
    pub push: Vec<f64>,
    /// Whether D₂ w enters the sensors (the design's measurement model; off for a push
    /// that is a force only).
    pub feedthrough: bool,
    /// White sensor noise σ per sample (sensor units) and its seed.
    pub noise_sigma: f64,
    pub seed: u64,
    /// Record (t, q, v, τ) every this many samples (0: never).
    pub record_every: usize,
    /// The run stops as fallen when ‖q ⊖ q₀‖∞ exceeds this (rad or m).
    pub abort_deviation: f64,
    /// The run stops early as converged once ‖q ⊖ q₀‖∞ and ‖v‖∞ are both at most this
    /// (rad or m, and per s; 0: never).
    pub converged_below: f64,
    /// Stop at the first contact violation instead of simulating on as if the feet were
    /// bolted (default off: one run then gives both verdicts).
    pub stop_at_violation: bool,
    /// Stop once the sampled linear loop certifies that the rest of the run changes none
    /// of its figures ([`super::certify`]; needs a certificate, see
    /// [`simulate_certified`]); `None`: run to the end.
    pub early_stop: Option<EarlyStop>,
}

/// The deviation band a certified stop must keep every later sample within: the one the
/// run's verdict and settling time are judged on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EarlyStop {
    /// This fraction of the peak deviation so far (a push: recovered within 2 % of it).
    PeakFraction(f64),
    /// Never falling (the scenario's abort deviation) and ending within this ‖q ⊖ q₀‖∞
    /// (rad or m; a displaced start: back within 2 % of it). Only that verdict and whether
    /// and where a foot first left the floor are kept: the run's peaks and contact extremes
    /// are not a figure of it.
    EndsWithin(f64),
    /// Never falling (the scenario's abort deviation) and ending with ‖q ⊖ q₀‖∞ below
    /// `offset` and ‖v‖∞ below `speed` (a model-error run: at rest within its allowance).
    /// The contact extremes are not kept (the stop reports the safe side of their certified
    /// range), only whether and where a foot first left the floor.
    AtRest { offset: f64, speed: f64 },
}

impl Scenario {
    /// From rest at `q` for `duration` s: no push, no noise, nothing recorded, aborting
    /// beyond 1 rad (or m) from q₀.
    pub fn at_rest(q: DVector<f64>, nv: usize, nw: usize, duration: f64) -> Scenario {
        Scenario {
            q,
            v: DVector::zeros(nv),
            duration,
            push: vec![0.0; nw],
            feedthrough: true,
            noise_sigma: 0.0,
            seed: 0,
            record_every: 0,
            abort_deviation: 1.0,
            converged_below: 0.0,
            stop_at_violation: false,
            early_stop: None,
        }
    }
}

/// A recorded closed-loop run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Run {
    /// Sample period T (s) and number of samples simulated.
    pub dt: f64,
    pub samples: usize,
    /// Recorded instants (s) and the state and applied torque there.
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub v: Vec<Vec<f64>>,
    pub u: Vec<Vec<f64>>,
    /// ‖q ⊖ q₀‖∞ (rad or m) at every sample instant t_k, k = 0..=samples.
    pub deviation: Vec<f64>,
    /// The last state and torque.
    pub final_q: Vec<f64>,
    pub final_v: Vec<f64>,
    pub final_u: Vec<f64>,
    /// max_k ‖q ⊖ q₀‖∞ (rad or m) and max_k |τ_k,i| (N·m or N, the torque applied).
    pub peak_deviation: f64,
    pub peak_torque: f64,
    /// max_k |τ_k,i − u₀,i|: the peak of the feedback part.
    pub peak_feedback: f64,
    /// max_k ‖h(q_k)‖₂ (m or rad): the constraint drift.
    pub residual_max: f64,
    /// Whether the commanded torque reached an effort limit at some sample.
    pub limit_hit: bool,
    /// Whether the run stopped early as converged (see [`Scenario::converged_below`] and
    /// [`Scenario::early_stop`]).
    pub converged_early: bool,
    /// When the sampled linear loop certified the rest of the run (s), which then stopped.
    pub certified_at: Option<f64>,
    /// Per ground contact of the plant ([`RobotPlant::contacts`]), its extremes at the
    /// sample instants (the wrench right after each new torque).
    pub contacts: Vec<ContactExtremes>,
    /// The first sample at which a ground contact was asked for what the floor cannot give.
    pub contact_violation: Option<ContactViolation>,
    /// At each recorded instant ([`Run::t`]), per ground contact: (f_n in N, abs f_t / f_n).
    pub contact_trace: Vec<Vec<(f64, f64)>>,
    /// Why the run stopped early (dynamics failure, non-finite state, or a fall beyond
    /// the abort deviation), with the time (s).
    pub failure: Option<(f64, RunFailure)>,
}

/// Why a run stopped early: a result of the run, not an error (serialized as its text).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunFailure {
    /// q or v is no longer finite.
    #[error("the state is not finite")]
    NotFinite,
    /// ‖q ⊖ q₀‖∞ (rad or m) passed the scenario's abort deviation.
    #[error("fell: ‖q ⊖ q₀‖∞ = {deviation:.3} beyond {limit}")]
    Fell { deviation: f64, limit: f64 },
    /// The dynamics (an acceleration, a step on the manifold, the sensors) failed.
    #[error("the dynamics failed: {0}")]
    Dynamics(DynamicsError),
    /// The per-sample projection onto the manifold ([`SimOptions::project`]) did not
    /// converge.
    #[error("projection onto the manifold failed")]
    Projection,
}

impl Serialize for RunFailure {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl Run {
    /// The 2 % settling time (s): the last instant where the deviation exceeds 2 % of its
    /// peak (0 when it never does; the whole run when it failed).
    pub(crate) fn settling_time(&self) -> f64 {
        if self.failure.is_some() {
            return self.samples as f64 * self.dt;
        }
        let band = 0.02 * self.peak_deviation;
        match self.deviation.iter().rposition(|&d| d > band) {
            Some(k) => ((k + 1).min(self.samples)) as f64 * self.dt,
            None => 0.0,
        }
    }

    /// ‖q ⊖ q₀‖∞ at the end (rad or m).
    pub(crate) fn final_deviation(&self) -> f64 {
        self.deviation.last().copied().unwrap_or(f64::NAN)
    }
}

/// Runs `scenario` on `plant` (as it is: its corrector, load and effort limits) with a
/// fresh controller of `design`.
///
/// # Errors
/// [`SimError::Mismatch`] when the design does not fit the plant. A failure of the
/// dynamics during the run is not an error: it ends the run and is in
/// [`Run::failure`].
pub fn simulate(
    design: &StoredDesign,
    plant: &RobotPlant<'_>,
    scenario: &Scenario,
    opts: &SimOptions,
) -> Result<Run, SimError> {
    simulate_certified(design, plant, scenario, opts, None)
}

/// [`simulate`], stopping as [`Scenario::early_stop`] says once `certificate` (of this
/// design on this plant) certifies the rest; without one, or with noise, it runs to the
/// end.
///
/// # Errors
/// As [`simulate`].
pub fn simulate_certified(
    design: &StoredDesign,
    plant: &RobotPlant<'_>,
    scenario: &Scenario,
    opts: &SimOptions,
    certificate: Option<&Certificate>,
) -> Result<Run, SimError> {
    let model = plant.model;
    let (nu, nw) = (design.input_names.len(), design.disturbance_names.len());
    if nu != plant.effort_limits.len() || nw != plant.nw() || scenario.push.len() != nw {
        return Err(SimError::Mismatch(format!(
            "the design has {nu} inputs and {nw} disturbances, the plant {} and {} (push: {})",
            plant.effort_limits.len(),
            plant.nw(),
            scenario.push.len()
        )));
    }
    if scenario.q.len() != model.nq || scenario.v.len() != model.nv {
        return Err(SimError::Mismatch("initial state of the wrong size".into()));
    }
    let substeps = opts.substeps.max(1);
    let dt = 1.0 / design.sample_rate_hz;
    let samples = (scenario.duration / dt).round().max(0.0) as usize;
    let mut sensors = Sensors::new(design, model)?.with_noise(scenario.noise_sigma, scenario.seed);
    sensors.feedthrough = scenario.feedthrough;
    let mut ctrl = LoopController::new(design);
    let q0 = DVector::from_column_slice(&design.q0);
    let push = scenario.push.clone();
    let wfun = move |t: f64, out: &mut [f64]| {
        let e = (-t).exp();
        for (o, a) in out.iter_mut().zip(&push) {
            *o = a * e;
        }
    };
    let timing = opts.disturbance_timing;
    let (mut q, mut v) = (scenario.q.clone(), scenario.v.clone());
    let mut y = vec![0.0; design.sensor_names.len()];
    let mut w = DVector::zeros(nw);
    let mut wk = vec![0.0; nw];
    let mut run = Run {
        dt,
        samples,
        t: Vec::new(),
        q: Vec::new(),
        v: Vec::new(),
        u: Vec::new(),
        deviation: Vec::with_capacity(samples + 1),
        final_q: Vec::new(),
        final_v: Vec::new(),
        final_u: Vec::new(),
        peak_deviation: 0.0,
        peak_torque: 0.0,
        peak_feedback: 0.0,
        residual_max: 0.0,
        limit_hit: false,
        converged_early: false,
        certified_at: None,
        contacts: plant
            .contacts
            .iter()
            .map(|c| ContactExtremes::new(c.sole.is_some()))
            .collect(),
        contact_violation: None,
        contact_trace: Vec::new(),
        failure: None,
    };
    let mut now: Vec<(f64, f64)> = Vec::new();
    let mut tau = design.u0.clone();
    let mut monitor = match (certificate, scenario.early_stop) {
        (Some(c), Some(rule)) if scenario.noise_sigma == 0.0 && scenario.record_every == 0 => {
            Monitor::new(c, &scenario.push, scenario.feedthrough, samples as f64 * dt)
                .map(|m| (m, rule))
        }
        _ => None,
    };
    let mut seen: Vec<(f64, f64)> = Vec::new();
    let mut forces = Vec::new();
    for k in 0..=samples {
        let t = k as f64 * dt;
        let (dev, dq) = match dynamics::difference(model, &q0, &q) {
            Ok(d) if d.iter().all(|x| x.is_finite()) && v.iter().all(|x| x.is_finite()) => {
                (d.amax(), d)
            }
            _ => {
                run.failure = Some((t, RunFailure::NotFinite));
                break;
            }
        };
        run.deviation.push(dev);
        run.peak_deviation = run.peak_deviation.max(dev);
        run.residual_max = run.residual_max.max(plant.residual(&q));
        if dev > scenario.abort_deviation {
            run.failure = Some((
                t,
                RunFailure::Fell {
                    deviation: dev,
                    limit: scenario.abort_deviation,
                },
            ));
            break;
        }
        if scenario.converged_below > 0.0
            && dev <= scenario.converged_below
            && v.amax() <= scenario.converged_below
        {
            run.converged_early = true;
            break;
        }
        if let Some((m, rule)) = monitor.as_mut() {
            seen.clear();
            seen.extend(
                run.contacts
                    .iter()
                    .map(|e| (e.min_normal, e.max_friction_ratio)),
            );
            let (band, at_end) = match *rule {
                EarlyStop::PeakFraction(f) => (f * run.peak_deviation, None),
                EarlyStop::EndsWithin(b) => (scenario.abort_deviation, Some((b, f64::INFINITY))),
                EarlyStop::AtRest { offset, speed } => {
                    (scenario.abort_deviation, Some((offset, speed)))
                }
            };
            // a verdict-only run keeps no peak: the rest may raise it
            let peaks = !matches!(rule, EarlyStop::EndsWithin(_));
            let recorded = Recorded {
                band,
                peak_torque: if peaks {
                    run.peak_torque
                } else {
                    f64::INFINITY
                },
                peak_feedback: if peaks {
                    run.peak_feedback
                } else {
                    f64::INFINITY
                },
                limit_hit: run.limit_hit,
                contacts: &seen,
                extremes: at_end.is_none(),
                floor: run.contact_violation.is_none(),
                at_end,
                exact: !matches!(rule, EarlyStop::AtRest { .. }),
            };
            if let Some(bounds) = m.observe(t, &dq, &v, &ctrl.state(), &recorded) {
                for (e, (least, most)) in run.contacts.iter_mut().zip(bounds) {
                    e.min_normal = least;
                    e.max_friction_ratio = most;
                }
                run.converged_early = true;
                run.certified_at = Some(t);
                break;
            }
        }
        wfun(t, &mut wk);
        if let Err(e) = sensors.measure(model, &q, &v, &wk, &mut y) {
            run.failure = Some((t, RunFailure::Dynamics(e)));
            break;
        }
        tau = ctrl.step(&y);
        run.limit_hit |= plant.clamp(&mut tau);
        for (i, t) in tau.iter().enumerate() {
            run.peak_torque = run.peak_torque.max(t.abs());
            run.peak_feedback = run.peak_feedback.max((t - design.u0[i]).abs());
        }
        // The first RK4 stage's solve at (q, v, τ_k, w(t_k)) gives the contact forces too.
        let mut first_stage = None;
        if !plant.contacts.is_empty() {
            let tau_now = DVector::from_column_slice(&tau);
            let w_now = DVector::from_column_slice(&wk);
            match plant.acceleration_and_contacts(&q, &v, &tau_now, &w_now) {
                Ok((a1, states)) => {
                    first_stage = Some(a1);
                    now = states
                        .iter()
                        .map(|s| (s.normal, s.friction_ratio))
                        .collect();
                    if let Some((m, _)) = monitor.as_mut() {
                        forces.clear();
                        forces.extend(states.iter().map(|s| s.force));
                        m.forces(&forces);
                    }
                    for (i, (e, st)) in run.contacts.iter_mut().zip(&states).enumerate() {
                        e.add(st);
                        if let (None, Some(kind)) = (&run.contact_violation, st.violation) {
                            run.contact_violation = Some(ContactViolation {
                                contact: plant.contacts[i].name.clone(),
                                t,
                                kind,
                            });
                        }
                    }
                }
                Err(e) => {
                    run.failure = Some((t, RunFailure::Dynamics(e)));
                    break;
                }
            }
            if scenario.stop_at_violation && run.contact_violation.is_some() {
                break;
            }
        }
        if scenario.record_every > 0 && k % scenario.record_every == 0 {
            run.t.push(t);
            run.q.push(q.as_slice().to_vec());
            run.v.push(v.as_slice().to_vec());
            run.u.push(tau.clone());
            if !plant.contacts.is_empty() {
                run.contact_trace.push(now.clone());
            }
        }
        if k == samples {
            break;
        }
        let h = dt / substeps as f64;
        let tau_held = DVector::from_column_slice(&tau);
        let mut failed = None;
        for s in 0..substeps {
            let ts = t + s as f64 * h;
            // Held: w(t_k) at every stage.
            let held = |_t: f64, out: &mut [f64]| wfun(t, out);
            let f: &dyn Fn(f64, &mut [f64]) = match timing {
                DisturbanceTiming::Held => &held,
                DisturbanceTiming::Stages | DisturbanceTiming::ReferenceStages => &wfun,
            };
            let stages = match timing {
                DisturbanceTiming::Held | DisturbanceTiming::Stages => CLASSICAL_STAGES,
                DisturbanceTiming::ReferenceStages => [0.0, 0.0, 0.0, 1.0],
            };
            let step = rk4_step(
                plant,
                &q,
                &v,
                &tau_held,
                f,
                &mut w,
                ts,
                h,
                stages,
                if s == 0 { first_stage.take() } else { None },
            );
            match step {
                Ok((qn, vn)) => {
                    q = qn;
                    v = vn;
                }
                Err(e) => {
                    failed = Some(e);
                    break;
                }
            }
        }
        if let Some(e) = failed {
            run.failure = Some((t, RunFailure::Dynamics(e)));
            break;
        }
        if opts.project {
            match plant.project(&q, &v) {
                Some((qp, vp)) => {
                    q = qp;
                    v = vp;
                }
                None => {
                    run.failure = Some((t + dt, RunFailure::Projection));
                    break;
                }
            }
        }
    }
    run.final_q = q.as_slice().to_vec();
    run.final_v = v.as_slice().to_vec();
    run.final_u = tau;
    Ok(run)
}
