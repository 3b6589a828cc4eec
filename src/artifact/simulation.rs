//! The figures of the nonlinear closed loop (`hinfgen simulate`) as `design.json` stores
//! them under `simulation`, with the keys of `simulate --json`. The simulate stage fills
//! them; they live here because `design.json` is this stage's file (simulate imports
//! codegen, not the other way round).
//!
//! JSON has no NaN or infinity: serde_json writes them as `null`, so every number here
//! reads `null` back as NaN.

use std::collections::BTreeMap;

use serde::{Deserialize, Deserializer, Serialize};

use crate::dynamics::{ContactState, ViolationKind};

/// The `simulation` object of `design.json`: every key of `simulate --json` except
/// `timings` (wall-clock times would make the file differ between runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationFigures {
    pub roa: Option<Vec<RoaEntry>>,
    /// The coordinates the contacts hold to first order (no tangent direction of the
    /// constraint manifold at q₀ moves them), named like [`RoaEntry::coordinate`]: no
    /// posture offset along them exists, so they have no region of attraction (absent when
    /// there is none, or when the region of attraction was not run).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub roa_held_by_contacts: Vec<String>,
    pub push: Option<PushReport>,
    pub offset: Option<Vec<OffsetEntry>>,
    pub noise: Option<NoiseReport>,
    pub model_error: Option<ModelErrorReport>,
    pub linear_agreement: Option<LinearAgreement>,
    /// Every ground contact: its standing forces and their extremes over the push at the
    /// floor limit (empty when the spec has none: every constraint is bilateral and the
    /// figures above are those of the constraints as they are).
    #[serde(default)]
    pub contacts: Vec<ContactFigures>,
    /// max ‖h(q)‖₂ (m or rad) over every sample of every run that did not fail (when all
    /// failed: of those, up to the failure; null when nothing ran).
    #[serde(deserialize_with = "number")]
    pub constraint_residual_max: f64,
}

impl SimulationFigures {
    /// Nothing run yet.
    pub fn empty() -> SimulationFigures {
        SimulationFigures {
            roa: None,
            roa_held_by_contacts: Vec::new(),
            push: None,
            offset: None,
            noise: None,
            model_error: None,
            linear_agreement: None,
            contacts: Vec::new(),
            constraint_residual_max: 0.0,
        }
    }

    /// The region of attraction's narrowest entry (the smallest offset that converged).
    pub fn smallest_roa(&self) -> Option<&RoaEntry> {
        self.roa
            .as_ref()?
            .iter()
            .filter(|r| r.converges.is_finite())
            .min_by(|a, b| a.converges.total_cmp(&b.converges))
    }

    /// Whether some constraint is a foot on the ground: the limits are then those on the
    /// floor, and the bolted ones stand beside them.
    pub fn on_floor(&self) -> bool {
        !self.contacts.is_empty()
    }

    /// "A = 27.5 (fails at 28.125: `back_foot` slips at 0.28 s) on the floor; 185 (fails at
    /// 190) with the feet bolted", or only the first part without "on the floor" when no
    /// contact is on the ground. `unit` follows each number ("" or " N").
    pub fn push_limit_text(&self, unit: &str) -> Option<String> {
        use crate::present::num;
        let p = self.push.as_ref()?;
        let fails =
            |f: Option<f64>| f.map_or_else(|| "—".to_string(), |x| format!("{}{unit}", num(x)));
        let why = p
            .fails
            .and_then(|f| p.runs.iter().find(|r| r.amplitude == f))
            .and_then(|r| r.contact_violation.as_ref())
            .map(|v| format!(": {}", v.describe()))
            .unwrap_or_default();
        let floor = format!(
            "A = {}{unit} (fails at {}{why})",
            num(p.limit),
            fails(p.fails)
        );
        Some(if self.on_floor() {
            format!(
                "{floor} on the floor; {}{unit} (fails at {}) with the feet bolted",
                num(p.bolted_limit),
                fails(p.bolted_fails)
            )
        } else {
            floor
        })
    }

    /// The summary tables' row for [`SimulationFigures::smallest_roa`] (REPORT.md and the
    /// crate's README).
    pub(crate) fn smallest_roa_row(&self) -> Option<String> {
        use crate::present::{num, num_or_dash};
        self.smallest_roa().map(|r| {
            format!(
                "| smallest region of attraction | {} {}{} (fails at {}) |",
                r.coordinate,
                r.sign_symbol(),
                num(r.converges),
                num_or_dash(r.fails)
            )
        })
    }

    /// The sentence naming [`SimulationFigures::roa_held_by_contacts`] (None when empty).
    pub(crate) fn held_by_contacts_sentence(&self) -> Option<String> {
        let held = &self.roa_held_by_contacts;
        if held.is_empty() {
            return None;
        }
        let names: Vec<String> = held.iter().map(|c| format!("`{c}`")).collect();
        let (it, verb) = if held.len() == 1 {
            ("it", "is")
        } else {
            ("them", "are")
        };
        Some(format!(
            "{} {verb} held by the contacts: no tangent direction of the constraint manifold at \
             q₀ moves {it}, so no posture offset along {it} exists to first order and {it} \
             {verb} not offset.",
            names.join(", "),
        ))
    }

    /// Whether some run reached an effort limit, and how many runs were recorded with
    /// the flag (push, offset, noise and model-error runs; the region of attraction and
    /// the agreement keep no per-run flag).
    pub(crate) fn limit_hits(&self) -> (usize, usize) {
        let mut flags = Vec::new();
        if let Some(p) = &self.push {
            flags.extend(p.runs.iter().map(|r| r.limit_hit));
        }
        if let Some(o) = &self.offset {
            flags.extend(o.iter().map(|r| r.limit_hit));
        }
        if let Some(n) = &self.noise {
            flags.push(n.limit_hit);
        }
        if let Some(m) = &self.model_error {
            flags.extend(m.runs.iter().map(|r| r.limit_hit));
        }
        (flags.iter().filter(|f| **f).count(), flags.len())
    }
}

/// The first instant a run asked a ground contact for a force the floor cannot give.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactViolation {
    /// The constraint's name.
    pub contact: String,
    /// When (s).
    #[serde(deserialize_with = "number")]
    pub t: f64,
    /// Lift-off, slip or tip.
    pub kind: ViolationKind,
}

impl ContactViolation {
    /// "`back_foot` slips at 0.28 s".
    pub fn describe(&self) -> String {
        let verb = match self.kind {
            ViolationKind::LiftOff => "lifts off",
            ViolationKind::Slip => "slips",
            ViolationKind::Tip => "tips",
        };
        format!(
            "`{}` {verb} at {} s",
            self.contact,
            crate::present::num(self.t)
        )
    }
}

/// The extremes of one ground contact over a run (or at rest): the smallest normal force
/// (N), the largest friction ratio |f_t|/f_n, the smallest centre-of-pressure margin (m,
/// `None` for a point foot).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactExtremes {
    #[serde(deserialize_with = "number")]
    pub min_normal: f64,
    #[serde(deserialize_with = "number")]
    pub max_friction_ratio: f64,
    #[serde(default)]
    pub min_cop_margin: Option<f64>,
}

impl ContactExtremes {
    /// Nothing seen yet.
    pub fn new(cop: bool) -> ContactExtremes {
        ContactExtremes {
            min_normal: f64::INFINITY,
            max_friction_ratio: 0.0,
            min_cop_margin: cop.then_some(f64::INFINITY),
        }
    }

    /// Takes one instant's state in.
    pub fn add(&mut self, s: &ContactState) {
        self.min_normal = self.min_normal.min(s.normal);
        self.max_friction_ratio = self.max_friction_ratio.max(s.friction_ratio);
        if let (Some(m), Some(c)) = (&mut self.min_cop_margin, s.cop_margin) {
            *m = m.min(c);
        }
    }
}

/// The forces of a ground contact standing at the operating point (q₀, u₀, at rest).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RestContact {
    /// f_n (N).
    #[serde(deserialize_with = "number")]
    pub normal: f64,
    /// |f_t|/f_n.
    #[serde(deserialize_with = "number")]
    pub friction_ratio: f64,
    /// Centre-of-pressure margin (m; `None` for a point foot).
    #[serde(default)]
    pub cop_margin: Option<f64>,
}

impl ContactFigures {
    /// "f_n 76.5 N, |f_t|/f_n 0.018 of μ = 0.8" (and the centre-of-pressure margin).
    pub(crate) fn rest_text(&self) -> String {
        use crate::present::num;
        let cop = self.rest.cop_margin.map_or_else(String::new, |m| {
            format!(", centre of pressure {} mm inside the sole", num(1e3 * m))
        });
        format!(
            "f_n {} N, abs f_t / f_n {} of μ = {}{cop}",
            num(self.rest.normal),
            num(self.rest.friction_ratio),
            num(self.friction)
        )
    }
}

/// One ground contact of `simulation.contacts[]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactFigures {
    /// The constraint's name.
    pub name: String,
    /// `point` (a pin) or `sole` (a weld with a sole).
    pub kind: String,
    /// μ.
    #[serde(deserialize_with = "number")]
    pub friction: f64,
    /// Standing at the operating point.
    pub rest: RestContact,
    /// Over the push at the floor limit (`None` when no push recovered on the floor).
    pub at_push_limit: Option<ContactExtremes>,
}

fn nan() -> f64 {
    f64::NAN
}

/// A number, `null` read as NaN.
pub(super) fn number<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A list of numbers, each `null` read as NaN.
fn numbers<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v = Vec::<Option<f64>>::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// Region of attraction along one coordinate and sign: the largest offset that converged
/// and the smallest that failed (`None`: none failed up to the largest tried).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoaEntry {
    /// The coordinate's name (`back_hip`, `base_pitch`, …).
    pub coordinate: String,
    /// +1 or −1.
    pub sign: i32,
    /// Largest offset (rad or m) that converged to within 2 % of its start, with every
    /// ground contact on the floor throughout.
    #[serde(deserialize_with = "number")]
    pub converges: f64,
    /// Smallest offset that did not (or had no posture on the constraint manifold).
    pub fails: Option<f64>,
    /// The same two with the feet bolted (the contact forces not judged).
    #[serde(default = "nan", deserialize_with = "number")]
    pub bolted_converges: f64,
    #[serde(default)]
    pub bolted_fails: Option<f64>,
    /// On a row along a slow closed-loop mode (`slow_mode_1`, …) instead of one coordinate:
    /// the mode and its posture direction; the offsets are then those of
    /// [`RoaMode::largest`], the direction's largest entry.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<RoaMode>,
}

/// A slow mode of the state-feedback loop A_r + B K_r that the region of attraction probes
/// (docs/method.md §9c): the posture offset a·δq from rest, δq = N_q v for its eigenvector v
/// (the real direction of a complex pair's longest phase), scaled to a largest entry of +1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoaMode {
    /// λ (rad/s) as [Re, Im], Im ≥ 0 (a complex pair is one mode).
    pub eigenvalue: [f64; 2],
    /// δq by coordinate name (entries below 1e-9 left out).
    pub direction: BTreeMap<String, f64>,
    /// The coordinate whose entry is +1: the row's offsets are its offsets, in its unit.
    pub largest: String,
}

impl RoaMode {
    /// "λ = −1.911 ± 2.305i rad/s, along base_z 1, base_pitch −0.312, …" (the direction's
    /// four largest entries).
    pub fn describe(&self) -> String {
        use crate::present::num;
        let [re, im] = self.eigenvalue;
        let lambda = if im > 0.0 {
            format!("{} ± {}i", num(re), num(im))
        } else {
            num(re)
        };
        let mut terms: Vec<(&String, f64)> = self.direction.iter().map(|(k, v)| (k, *v)).collect();
        terms.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()).then(a.0.cmp(b.0)));
        let shown: Vec<String> = terms
            .iter()
            .take(4)
            .map(|(k, v)| format!("{k} {}", num(*v)))
            .collect();
        let more = if terms.len() > 4 { ", …" } else { "" };
        format!(
            "λ = {lambda} rad/s (A_r + B K_r), along {}{more}",
            shown.join(", ")
        )
    }
}

impl RoaEntry {
    /// The coordinate whose unit the row's offsets are in.
    pub fn unit_coordinate(&self) -> &str {
        self.mode.as_ref().map_or(&self.coordinate, |m| &m.largest)
    }

    /// "+" or "−" for [`RoaEntry::sign`].
    pub fn sign_symbol(&self) -> &'static str {
        if self.sign > 0 {
            "+"
        } else {
            "−"
        }
    }
}

/// One push.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushRun {
    /// The disturbance channel's name.
    pub disturbance: String,
    /// A of w = A·e^(−t) (the spec's units: N for a force).
    #[serde(deserialize_with = "number")]
    pub amplitude: f64,
    /// Whether ‖q ⊖ q₀‖∞ ended within 2 % of its peak, without a fall and with every
    /// ground contact on the floor throughout.
    pub recovered: bool,
    /// Whether it recovered with the feet bolted (the contact forces not judged; null when
    /// the run stopped at its contact violation: only the floor's bisection asked for it).
    #[serde(default)]
    pub bolted_recovered: Option<bool>,
    /// The first contact violation (null: none).
    #[serde(default)]
    pub contact_violation: Option<ContactViolation>,
    /// Each ground contact's extremes over the run (not stored: `contacts[]` keeps those
    /// of the push at the limit).
    #[serde(skip)]
    pub contacts: Vec<ContactExtremes>,
    /// Peak ‖q ⊖ q₀‖∞ (rad or m).
    #[serde(deserialize_with = "number")]
    pub peak: f64,
    /// Peak |τ| applied (N·m or N).
    #[serde(deserialize_with = "number")]
    pub peak_torque: f64,
    /// 2 % settling time (s).
    #[serde(deserialize_with = "number")]
    pub settle_s: f64,
    /// Whether an effort limit was reached.
    pub limit_hit: bool,
}

/// Push recovery: the largest amplitude that recovered (the smallest over the channels)
/// with the feet on the floor, the same with them bolted, and every amplitude tried.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushReport {
    #[serde(deserialize_with = "number")]
    pub limit: f64,
    /// The smallest amplitude that failed (`None`: none up to the largest tried).
    pub fails: Option<f64>,
    /// The two with the feet bolted (equal to the above when no contact is on the ground).
    #[serde(default = "nan", deserialize_with = "number")]
    pub bolted_limit: f64,
    #[serde(default)]
    pub bolted_fails: Option<f64>,
    pub runs: Vec<PushRun>,
}

/// The steady state with one constraint row's target moved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OffsetEntry {
    /// The row (`back_foot.x`, …) and the offset (m, or rad for a joint row).
    pub row: String,
    #[serde(deserialize_with = "number")]
    pub offset: f64,
    /// Whether the run ended at rest (‖v‖∞ ≤ 1e-3) without a fall, its feet on the floor.
    pub settled: bool,
    /// The first contact violation (null: none).
    #[serde(default)]
    pub contact_violation: Option<ContactViolation>,
    /// q ⊖ q₀ at the end (n_v, rad or m) and its ∞-norm.
    #[serde(deserialize_with = "numbers")]
    pub steady_posture: Vec<f64>,
    #[serde(deserialize_with = "number")]
    pub steady_deviation: f64,
    /// The torque at the end (n_u) and its change from u₀ (N·m or N).
    #[serde(deserialize_with = "numbers")]
    pub steady_torque: Vec<f64>,
    #[serde(deserialize_with = "numbers")]
    pub torque_change: Vec<f64>,
    pub limit_hit: bool,
}

/// Response to white sensor noise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseReport {
    #[serde(deserialize_with = "number")]
    pub sigma: f64,
    pub seed: u64,
    /// RMS of q ⊖ q₀ per coordinate (rad or m) and their maximum.
    #[serde(deserialize_with = "numbers")]
    pub rms_deviation: Vec<f64>,
    #[serde(deserialize_with = "number")]
    pub rms_deviation_max: f64,
    /// Standard deviation of τ per actuator (N·m or N): the torque ripple.
    #[serde(deserialize_with = "numbers")]
    pub torque_ripple: Vec<f64>,
    pub limit_hit: bool,
    pub fell: bool,
    /// The first contact violation (null: none).
    #[serde(default)]
    pub contact_violation: Option<ContactViolation>,
}

/// One model-error run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelRun {
    /// The mass and inertia scale 1 + error.
    #[serde(deserialize_with = "number")]
    pub scale: f64,
    /// Whether the robot ended at rest within the allowed steady offset, its feet on the
    /// floor throughout.
    pub held: bool,
    /// Whether it held with the feet bolted (null: stopped at its contact violation).
    #[serde(default)]
    pub bolted_held: Option<bool>,
    /// The first contact violation (null: none).
    #[serde(default)]
    pub contact_violation: Option<ContactViolation>,
    /// ‖q ⊖ q₀‖∞ at the end (rad or m); 0 when at most 1e-6
    /// (`simulate::experiments::OFFSET_RESOLUTION`: below it the last digits are how far
    /// the slowest mode has decayed, which a run stopped once certified at rest does not
    /// simulate).
    #[serde(deserialize_with = "number")]
    pub offset: f64,
    #[serde(deserialize_with = "number")]
    pub peak_torque: f64,
    pub limit_hit: bool,
}

/// Model error: the largest relative mass/inertia error held up (scale 1 + e) and down
/// (scale 1 − e), and every run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelErrorReport {
    /// Held on the floor.
    #[serde(deserialize_with = "number")]
    pub limit_up: f64,
    #[serde(deserialize_with = "number")]
    pub limit_down: f64,
    /// Held with the feet bolted.
    #[serde(default = "nan", deserialize_with = "number")]
    pub bolted_limit_up: f64,
    #[serde(default = "nan", deserialize_with = "number")]
    pub bolted_limit_down: f64,
    pub links: Vec<String>,
    pub runs: Vec<ModelRun>,
}

impl ModelErrorReport {
    /// "−a % to +b %", and with `on_floor` "… on the floor; −c % to +d % with the feet
    /// bolted".
    pub fn held_text(&self, on_floor: bool) -> String {
        let pc = |x: f64| crate::present::num(100.0 * x);
        let floor = format!("−{} % to +{} %", pc(self.limit_down), pc(self.limit_up));
        if on_floor {
            format!(
                "{floor} on the floor; −{} % to +{} % with the feet bolted",
                pc(self.bolted_limit_down),
                pc(self.bolted_limit_up)
            )
        } else {
            floor
        }
    }

    /// The table row "| mass and inertia error held (links) | −a % to +b % … |" that the
    /// crate README and REPORT.md both print.
    pub(crate) fn held_row(&self, on_floor: bool) -> String {
        format!(
            "| mass and inertia error held ({}) | {} |",
            self.links_text(),
            self.held_text(on_floor)
        )
    }

    /// The links scaled, "a, b", or "all links" when the experiment scaled every one
    /// (the summary line and the table row both name them so).
    pub(crate) fn links_text(&self) -> String {
        if self.links.is_empty() {
            "all links".to_string()
        } else {
            self.links.join(", ")
        }
    }
}

/// The nonlinear loop against the sampled linear loop for a small push.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearAgreement {
    #[serde(deserialize_with = "number")]
    pub amplitude: f64,
    /// Peak ‖δq‖∞ of each (rad or m).
    #[serde(deserialize_with = "number")]
    pub peak_nonlinear: f64,
    #[serde(deserialize_with = "number")]
    pub peak_linear: f64,
    /// |peak_nl − peak_lin| / peak_lin.
    #[serde(deserialize_with = "number")]
    pub peak_difference: f64,
    /// ‖δq_nl − δq_lin‖₂ / ‖δq_lin‖₂ over the run (all coordinates and samples).
    #[serde(deserialize_with = "number")]
    pub l2_difference: f64,
    /// The same two for τ − u₀.
    #[serde(deserialize_with = "number")]
    pub torque_peak_difference: f64,
    #[serde(deserialize_with = "number")]
    pub torque_l2_difference: f64,
    /// Whether all four are within 2 %.
    pub within_2_percent: bool,
    /// Whether the nonlinear run fell or failed.
    pub failed: bool,
}

/// The README's section on the nonlinear robot: a short table of the stored figures, or
/// the statement that they were not computed and the command (for `urdf_file` and
/// `spec_file`) that computes them.
pub(crate) fn readme_section(
    figures: Option<&SimulationFigures>,
    certified: Option<&crate::design::contact_margin::ContactMargin>,
    urdf_file: &str,
    spec_file: &str,
) -> String {
    use crate::present::num;
    let mut s = String::from("## On the nonlinear robot\n\n");
    let certified_rows = |s: &mut String| {
        if let Some(cm) = certified {
            for r in certified_rows(cm, |_| String::new()) {
                s.push_str(&r);
                s.push('\n');
            }
        }
    };
    let Some(f) = figures else {
        s.push_str(&format!(
            "Not simulated: this crate was generated with `--no-simulate`, so its controller was \
             only checked on the nonlinear plant at rest and after one small push. `hinfgen \
             simulate {} --spec {} --design design.json` (with their paths) runs the experiments \
             (region of attraction, pushes, contact offsets, sensor noise, model error).",
            urdf_file, spec_file
        ));
        return s;
    };
    s.push_str(
        "This controller's own step in closed loop with hinfgen's nonlinear constrained plant \
         (`hinfgen simulate`, the default experiments; deviations in rad, or m for \
         translations). A foot on the ground counts as held only while the floor can give \
         the force it is asked for (it pushes, within its friction cone and its sole): the \
         limits are those on the floor, the bolted ones beside them. `REPORT.md` tables \
         every run.\n\n| figure | value |\n| --- | --- |\n",
    );
    if let (Some(p), Some(text)) = (&f.push, f.push_limit_text("")) {
        let name = p.runs.first().map_or("", |r| r.disturbance.as_str());
        s.push_str(&format!(
            "| push w = A·e^(−t) on `{name}` recovered up to | {text} |\n"
        ));
    }
    certified_rows(&mut s);
    if let Some(m) = &f.model_error {
        s.push_str(&m.held_row(f.on_floor()));
        s.push('\n');
    }
    for c in &f.contacts {
        s.push_str(&format!(
            "| `{}` standing at q₀ | {} |\n",
            c.name,
            c.rest_text()
        ));
    }
    if let Some(row) = f.smallest_roa_row() {
        s.push_str(&row);
        s.push('\n');
    }
    if let Some(a) = &f.linear_agreement {
        s.push_str(&format!(
            "| small push vs the sampled linear loop | peak {} %, L2 {} % |\n",
            num(100.0 * a.peak_difference),
            num(100.0 * a.l2_difference)
        ));
    }
    let (hits, runs) = f.limit_hits();
    s.push_str(&format!(
        "| effort limit reached | in {hits} of {runs} runs |\n| max constraint residual ‖h‖ | {} |",
        num(f.constraint_residual_max)
    ));
    s
}

/// The same spec designed without the options that shape the loop's robustness (constant
/// loads and `min_decay_rate`), and the two experiments they are for: what the report's
/// "before/after" table compares this design with. `design.json` stores it under
/// `baseline` when the spec uses one of the options and the experiments ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    /// The options left out, by spec key (`loads`, `min_decay_rate`).
    pub without: Vec<String>,
    /// γ of the design without them (`None`: no design; `error` says why).
    #[serde(default)]
    pub gamma: Option<f64>,
    /// Its slowest continuous closed-loop pole, max Re λ (rad/s).
    #[serde(default)]
    pub spectral_abscissa: Option<f64>,
    /// Why there is no design without them, in one line.
    #[serde(default)]
    pub error: Option<String>,
    #[serde(default)]
    pub push: Option<PushReport>,
    #[serde(default)]
    pub model_error: Option<ModelErrorReport>,
    /// SHA-256 of everything the record depends on: this build of hinfgen, the URDF, the
    /// spec's content without the options left out (comments and layout do not count), and
    /// the design and experiment options. A later main job into the same folder with the
    /// same key takes this record instead of designing and simulating it again.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub key: Option<String>,
}

/// The certified contact margin as rows of a `| figure | value |` table (REPORT.md, the
/// crate's README): one per disturbance channel, `unit_of` its unit.
pub(crate) fn certified_rows(
    cm: &crate::design::contact_margin::ContactMargin,
    unit_of: impl Fn(&str) -> String,
) -> Vec<String> {
    use crate::present::num;
    cm.pushes
        .iter()
        .map(|p| {
            let unit = unit_of(&p.disturbance);
            let unit = if unit.is_empty() { unit } else { format!(" {unit}") };
            let text = match (p.amplitude, &p.contact, p.margin, p.t) {
                (Some(a), Some(c), Some(k), Some(t)) => format!(
                    "pushes up to A = {}{unit} keep every foot on the floor (linear model); beyond, `{c}` reaches its {} \
                     margin first, at t = {} s",
                    num(a),
                    k.name(),
                    num(t)
                ),
                _ => "no push moves a foot toward its limits (linear model)".to_string(),
            };
            let energy = match (p.energy, &p.energy_contact) {
                (Some(e), Some(c)) => format!(
                    "; any push of energy ∫w² dt ≤ {}{} keeps every margin a push does not move at once (first: `{c}`)",
                    num(e),
                    if unit.is_empty() { String::new() } else { format!("{unit}²·s") }
                ),
                _ => String::new(),
            };
            format!("| certified contact margin, `{}` | {text}{energy} |", p.disturbance)
        })
        .collect()
}
