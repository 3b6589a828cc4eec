//! The gate of the main job: does the plant stay at x₀ under the controller?
//!
//! Two runs of the nonlinear closed loop: from rest at x₀ with w = 0 for 5 s, and one small
//! push (w = A·e^(−t) on every channel, a force only). When the plant does not stay, the
//! result names the physical reason: the drift Nᵀφ(x₀, u₀, 0) of the constrained dynamics
//! at the operating point (nonzero exactly when u₀ is not a holding torque, e.g. the
//! paper's u0 = "zero") and the torque that is missing, u_eq − u₀, with u_eq the holding
//! torque the design would have chosen (`u0 = "equilibrium"`'s, [`crate::linearize::equilibrium`]).
//!
//! Before either run counts, the ground contacts are judged standing at (q₀, u₀): a foot
//! the standing forces would lift, slide or tip refuses the design whatever the runs do
//! (they run on pins, which hold it).

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::experiments::{Context, ExperimentOptions};
use super::run::RunFailure;
use super::SimError;
use crate::artifact::StoredDesign;
use crate::dynamics::{RobotPlant, ViolationKind};
use crate::linearize::equilibrium;
use crate::linearize::scheme::{self, OperatingPoint};
use crate::linearize::Linearization;

/// Options of the gate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GateOptions {
    /// Time at rest (s; default 5).
    pub rest_duration: f64,
    /// ‖q ⊖ q₀‖∞ (rad or m) the plant may reach at rest and still "stay" (default 1e-3).
    pub tolerance: f64,
    /// Push amplitude (the spec's units, every channel; default 1) and time (s; 10).
    pub push_amplitude: f64,
    pub push_duration: f64,
}

impl Default for GateOptions {
    fn default() -> Self {
        GateOptions {
            rest_duration: 5.0,
            tolerance: 1e-3,
            push_amplitude: 1.0,
            push_duration: 10.0,
        }
    }
}

/// Why the plant left x₀.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FallReason {
    /// x₀ is not an equilibrium with u₀: the constrained dynamics accelerate there.
    Drift {
        /// ‖Nᵀφ(x₀, u₀, 0)‖ and its entries (the active-state accelerations).
        drift_norm: f64,
        drift: Vec<f64>,
        /// (actuator, u_eq − u₀ in N·m or N): the holding torque never supplied.
        missing_torque: Vec<(String, f64)>,
        /// Whether u₀ is zero (the spec's u0 = "zero").
        u0_zero: bool,
    },
    /// x₀ is an equilibrium, but the nonlinear loop leaves it (unstable in the large, or
    /// the linear model misses something).
    Unstable,
}

/// The verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum GateVerdict {
    /// Stays at x₀ at rest and recovers from the push.
    Holds,
    /// Leaves x₀ at rest: when it passed the tolerance (s; or fell, with the fall's time).
    LeavesRest { at_s: f64, reason: FallReason },
    /// Stays at rest but does not recover from the small push.
    PushNotRecovered { reason: FallReason },
    /// Standing still at x₀ under u₀ already asks a ground contact for a force the floor
    /// cannot give (the feet are judged before anything runs: a bolted plant would hold).
    FootLeavesFloor { contact: StandingContact },
}

/// One ground contact standing at (q₀, u₀): what the floor is asked for.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StandingContact {
    /// The constraint's name.
    pub name: String,
    /// μ.
    pub friction: f64,
    /// f_n (N), |f_t|/f_n, the centre-of-pressure margin (m; `None` for a point foot).
    pub normal: f64,
    pub friction_ratio: f64,
    pub cop_margin: Option<f64>,
    /// What fails, if anything.
    pub violation: Option<ViolationKind>,
}

impl StandingContact {
    /// The physical reason, in one sentence.
    pub fn describe(&self) -> String {
        match self.violation {
            Some(ViolationKind::LiftOff) => format!(
                "standing at q₀, `{}` would have to pull on the floor with {:.4} N",
                self.name, -self.normal
            ),
            Some(ViolationKind::Slip) => format!(
                "standing at q₀, `{}` needs friction |f_t|/f_n = {:.3} where μ = {}",
                self.name, self.friction_ratio, self.friction
            ),
            Some(ViolationKind::Tip) => format!(
                "standing at q₀, the centre of pressure of `{}` is {:.1} mm outside its sole",
                self.name,
                -1e3 * self.cop_margin.unwrap_or(f64::NAN)
            ),
            None => format!(
                "`{}` stands with f_n = {:.4} N, |f_t|/f_n = {:.3} (μ = {})",
                self.name, self.normal, self.friction_ratio, self.friction
            ),
        }
    }

    /// What moves the standing forces back onto the floor.
    pub fn fix(&self) -> &'static str {
        match self.violation {
            Some(ViolationKind::LiftOff) => {
                "put the centre of mass over the feet (change [operating_point] q so the feet surround it), or make this constraint `contact = \"bilateral\"` if it really can pull"
            }
            Some(ViolationKind::Slip) => {
                "raise `friction` if the floor gives it, or stand with the legs less splayed (change [operating_point] q) so the feet push more nearly straight down"
            }
            Some(ViolationKind::Tip) => {
                "give the sole its real size (`sole`), or move the load over the foot (change [operating_point] q)"
            }
            None => "",
        }
    }

    /// Whether the floor gives the force with little to spare: friction used beyond
    /// 80 % of μ, or a centre of pressure within 10 % of the sole's half-size of its edge.
    pub fn thin(&self, sole_half: Option<f64>) -> bool {
        self.violation.is_none()
            && (self.friction_ratio > 0.8 * self.friction
                || matches!((self.cop_margin, sole_half), (Some(m), Some(h)) if m < 0.1 * h))
    }
}

/// The gate's figures and verdict.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GateResult {
    pub verdict: GateVerdict,
    /// Peak ‖q ⊖ q₀‖∞ at rest (rad or m) and the run's failure, if any.
    pub rest_peak: f64,
    pub rest_failure: Option<RunFailure>,
    /// Peak and final ‖q ⊖ q₀‖∞ of the push run (rad or m), and its length (s).
    pub push_peak: f64,
    pub push_final: f64,
    pub push_duration: f64,
    /// The design's slowest continuous closed-loop pole, max Re λ (rad/s).
    pub slowest_pole: f64,
    /// ‖Nᵀφ(x₀, u₀, 0)‖ (always computed).
    pub drift_norm: f64,
    /// max ‖h‖ over both runs (m or rad).
    pub constraint_residual_max: f64,
    /// Every ground contact standing at (q₀, u₀), in spec order.
    pub standing: Vec<StandingContact>,
    /// The ground contacts the floor holds with little to spare at rest (one sentence
    /// each): the main job's warnings.
    pub thin_margins: Vec<String>,
}

impl GateResult {
    /// Whether the plant stays at x₀ and recovers from the push.
    pub fn holds(&self) -> bool {
        matches!(self.verdict, GateVerdict::Holds)
    }

    /// One line for the main job's output.
    pub fn describe(&self) -> String {
        match &self.verdict {
            GateVerdict::Holds => format!(
                "holds: at rest ‖q − q₀‖∞ ≤ {:.1e}, push peak {:.2e} back to {:.1e}{}",
                self.rest_peak,
                self.push_peak,
                self.push_final,
                self.standing_summary()
            ),
            GateVerdict::LeavesRest { at_s, reason } => {
                format!(
                    "leaves x₀ at rest after {at_s:.3} s: {}",
                    describe_reason(reason)
                )
            }
            GateVerdict::PushNotRecovered { reason } => format!(
                "does not recover from a small push: the rule is ‖q ⊖ q₀‖∞ back to ≤ {} % of its peak \
                 by the end of the {} s run, and it ends at {:.2e}, {:.1} % of its peak {:.2e}; {}",
                100.0 * PUSH_RECOVERY,
                self.push_duration,
                self.push_final,
                100.0 * self.push_final / self.push_peak,
                self.push_peak,
                match reason {
                    FallReason::Unstable => format!(
                        "x₀ is an equilibrium, but the loop comes back too slowly (its slowest pole is at \
                         Re λ = {:.3e} rad/s)",
                        self.slowest_pole
                    ),
                    r => describe_reason(r),
                }
            ),
            GateVerdict::FootLeavesFloor { contact } => contact.describe(),
        }
    }
}

impl GateResult {
    /// The setting that fixes a slow recovery from the push: the decay rate its run needs
    /// (`None` for the other verdicts, and when x₀ is not an equilibrium: the holding
    /// torque is the fix then).
    pub fn fix(&self) -> Option<String> {
        let GateVerdict::PushNotRecovered {
            reason: FallReason::Unstable,
        } = &self.verdict
        else {
            return None;
        };
        // A pole at Re λ = −α leaves e^(−αT) of the push after T: ≤ 2 % needs α ≥ ln 50 / T.
        let needed = (1.0 / PUSH_RECOVERY).ln() / self.push_duration;
        let suggest = round_up_1(needed);
        Some(format!(
            "a loop whose slowest pole is at Re λ = −α keeps e^(−α·{T} s) of the push at the end of the run; ≤ {pct} % needs α ≥ ln({inv})/{T} s = {needed:.3} rad/s: set [synthesis] min_decay_rate = {suggest} (or more)",
            T = self.push_duration,
            pct = 100.0 * PUSH_RECOVERY,
            inv = 1.0 / PUSH_RECOVERY,
        ))
    }

    /// "; standing on the floor: least f_n 6.13 N (`FL`), most friction used 0.327 of
    /// μ = 0.8 (`FR`)" (empty without ground contacts).
    fn standing_summary(&self) -> String {
        let least = self
            .standing
            .iter()
            .min_by(|a, b| a.normal.total_cmp(&b.normal));
        let most = self.standing.iter().max_by(|a, b| {
            (a.friction_ratio / a.friction).total_cmp(&(b.friction_ratio / b.friction))
        });
        match (least, most) {
            (Some(l), Some(m)) => format!(
                "; standing on the floor: least f_n {:.4} N (`{}`), most friction used abs f_t/f_n = {:.3} of μ = {} (`{}`)",
                l.normal, l.name, m.friction_ratio, m.friction, m.name
            ),
            _ => String::new(),
        }
    }
}

/// What is left of the push at the end of its run, relative to its peak, for the gate to
/// call it recovered.
pub const PUSH_RECOVERY: f64 = 0.02;

/// `x` rounded up to one significant digit (a decay rate suggested must meet the need).
fn round_up_1(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let p = 10f64.powf(x.log10().floor());
    let y = (x / p).ceil() * p;
    format!("{y:.0e}").parse().unwrap_or(y)
}

fn describe_reason(r: &FallReason) -> String {
    match r {
        FallReason::Drift {
            drift_norm,
            missing_torque,
            u0_zero,
            ..
        } => {
            let t: Vec<String> = missing_torque
                .iter()
                .map(|(n, t)| format!("{n} {t:+.4}"))
                .collect();
            format!(
                "x₀ is not an equilibrium with u₀{} (drift ‖Nᵀφ(x₀, u₀, 0)‖ = {drift_norm:.3e}); the holding torque missing is {}",
                if *u0_zero { " = 0 (u0 = \"zero\")" } else { "" },
                t.join(", ")
            )
        }
        FallReason::Unstable => {
            "x₀ is an equilibrium but the nonlinear closed loop leaves it".to_string()
        }
    }
}

/// Where the gate judges the plant: the drift Nᵀφ(x₀, u₀, 0) of the constrained dynamics at
/// the operating point and the holding torque u_eq there, as the design's linearization
/// computed them ([`RestPoint::of`]); the gate recomputes neither.
#[derive(Debug, Clone, PartialEq)]
pub struct RestPoint {
    /// Nᵀφ(x₀, u₀, 0) (n_r): zero exactly when u₀ holds the robot at x₀.
    pub drift: DVector<f64>,
    /// The holding torque (n_u, N·m or N): [`Linearization::u_eq`].
    pub u_eq: DVector<f64>,
}

impl RestPoint {
    /// The drift and u_eq the linearization holds ([`Linearization::drift`],
    /// [`Linearization::u_eq`]).
    pub fn of(lin: &Linearization) -> RestPoint {
        RestPoint {
            drift: lin.drift.clone(),
            u_eq: lin.u_eq.clone(),
        }
    }

    /// For a stored design alone (`hinfgen simulate` reads `design.json`, which holds
    /// neither): the drift and u_eq evaluated once on the job's `plant` at the design's
    /// operating point with its N, as the linearization evaluates them (no corrector, no
    /// load): u_eq is the design's u₀ refined, or for a design with u₀ = 0 the torque
    /// `u0 = "equilibrium"` would have chosen ([`equilibrium::rest_torque`]).
    ///
    /// # Errors
    /// [`SimError::Mismatch`] when N is not 2n_v rows; [`SimError::Linearize`] when the
    /// dynamics fail at x₀.
    pub fn evaluate(plant: &RobotPlant<'_>, design: &StoredDesign) -> Result<RestPoint, SimError> {
        let nv = plant.model.nv;
        let n = &design.model.N;
        let cols = n.first().map_or(0, Vec::len);
        if n.len() != 2 * nv {
            return Err(SimError::Mismatch(format!(
                "N has {} rows, expected 2n_v = {}",
                n.len(),
                2 * nv
            )));
        }
        let nb = DMatrix::from_fn(n.len(), cols, |i, j| n[i][j]);
        let op = OperatingPoint {
            q: DVector::from_column_slice(&design.q0),
            v: DVector::from_column_slice(&design.v0),
            u: DVector::from_column_slice(&design.u0),
        };
        let mut robot = plant.clone();
        robot.baumgarte = None;
        robot.load.fill(0.0);
        Ok(RestPoint {
            drift: scheme::drift(&robot, &op, &nb)?,
            u_eq: equilibrium::rest_torque(&robot, &op, &nb)?,
        })
    }
}

/// The gate: see the module. `plant` is the job's (the robot's, [`super::simulation_plant`]:
/// the runs give it the experiments' default corrector), `rest` the design's drift and
/// u_eq.
///
/// # Errors
/// [`SimError`] when the design does not fit the plant (a fall is a verdict, not an
/// error).
pub fn gate(
    plant: &RobotPlant<'_>,
    design: &StoredDesign,
    rest: &RestPoint,
    opts: &GateOptions,
) -> Result<GateResult, SimError> {
    let eo = ExperimentOptions::default();
    let ctx = Context::new(plant, design, &eo);
    let plant = ctx.plant();
    let q0 = DVector::from_column_slice(&design.q0);
    let nw = design.disturbance_names.len();
    let mut s = super::Scenario::at_rest(q0, ctx.model.nv, nw, opts.rest_duration);
    let at_rest = ctx.run(&plant, &s)?;
    s.duration = opts.push_duration;
    s.push = vec![opts.push_amplitude; nw];
    s.feedthrough = false;
    let push = ctx.run(&plant, &s)?;
    let drift = &rest.drift;
    let missing = &rest.u_eq - DVector::from_column_slice(&design.u0);
    let drift_norm = drift.norm();
    let reason = if drift_norm > 1e-6 {
        FallReason::Drift {
            drift_norm,
            drift: drift.as_slice().to_vec(),
            missing_torque: design
                .input_names
                .iter()
                .cloned()
                .zip(missing.iter().copied())
                .collect(),
            u0_zero: design.u0.iter().all(|u| *u == 0.0),
        }
    } else {
        FallReason::Unstable
    };
    let left = at_rest
        .deviation
        .iter()
        .position(|&d| d > opts.tolerance)
        .map(|k| k as f64 * at_rest.dt)
        .or(at_rest.failure.as_ref().map(|f| f.0));
    let push_ok =
        push.failure.is_none() && push.final_deviation() <= PUSH_RECOVERY * push.peak_deviation;
    let states = super::experiments::standing_forces(&plant, design)?;
    let standing: Vec<StandingContact> = plant
        .contacts
        .iter()
        .zip(&states)
        .map(|(c, st)| StandingContact {
            name: c.name.clone(),
            friction: c.friction,
            normal: st.normal,
            friction_ratio: st.friction_ratio,
            cop_margin: st.cop_margin,
            violation: st.violation,
        })
        .collect();
    let thin_margins = plant
        .contacts
        .iter()
        .zip(&standing)
        .filter(|(c, s)| {
            let half = c.sole.map(|s| 0.5 * (s.x[1] - s.x[0]).min(s.y[1] - s.y[0]));
            s.thin(half)
        })
        .map(|(_, s)| {
            format!(
                "the floor holds the robot at rest with little to spare: {}",
                s.describe()
            )
        })
        .collect();
    let verdict = match (standing.iter().find(|s| s.violation.is_some()), left) {
        (Some(c), _) => GateVerdict::FootLeavesFloor { contact: c.clone() },
        (None, Some(at_s)) => GateVerdict::LeavesRest { at_s, reason },
        (None, None) if !push_ok => GateVerdict::PushNotRecovered { reason },
        (None, None) => GateVerdict::Holds,
    };
    Ok(GateResult {
        verdict,
        rest_peak: at_rest.peak_deviation,
        rest_failure: at_rest.failure.map(|f| f.1),
        push_peak: push.peak_deviation,
        push_final: push.final_deviation(),
        push_duration: opts.push_duration,
        slowest_pole: design.figures.spectral_abscissa,
        drift_norm,
        constraint_residual_max: ctx.residual_max(),
        standing,
        thin_margins,
    })
}
