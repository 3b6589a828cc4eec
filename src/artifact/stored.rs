//! `design.json`: everything the generated crate is made from, so that it can be regenerated
//! without solving any SDP ([`crate::Config::from_design`]).
//!
//! Matrices are row-major `Vec<Vec<f64>>`; floats are written by serde_json with
//! `float_roundtrip`, so reading the file back gives the very same bits.

use crate::inputs::input_hash;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use std::collections::BTreeMap;

use super::{integrity, ArtifactError};
use crate::analysis::sampled::SampledVerification;
use crate::design::Design;
use crate::inputs::Inputs;
use crate::linalg::rows;
use crate::model::{JointKind, Model};
use crate::spec::ResolvedMeasurement;

/// Version of the `design.json` layout: 4 records each part's SHA-256 under `integrity`.
/// A change of the layout bumps it: the digests are taken over the values as this hinfgen
/// serializes them, so a new key would read as a part added to an older file.
pub(crate) const FORMAT: u32 = 4;

/// The layout before `integrity`, still read: its readers warn and re-verify its loop
/// ([`StoredDesign::load`]).
pub(crate) const FORMAT_UNSEALED: u32 = 3;

/// The continuous linear model (docs/method.md §3), as stored.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct StoredModel {
    pub A_r: Vec<Vec<f64>>,
    pub A_rho: Vec<Vec<f64>>,
    pub B: Vec<Vec<f64>>,
    pub D1: Vec<Vec<f64>>,
    pub CE: Vec<Vec<f64>>,
    pub D2: Vec<Vec<f64>>,
    pub C1: Vec<Vec<f64>>,
    pub C2: Vec<Vec<f64>>,
    pub D3: Vec<Vec<f64>>,
    /// D₁₂ (n_z × n_u), the effort term of z; stored only when there is one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub D12: Option<Vec<Vec<f64>>>,
    /// N (2n_v × n_r) and R (2n_v × n_ρ): x ≈ N r + R ρ.
    pub N: Vec<Vec<f64>>,
    pub R: Vec<Vec<f64>>,
    /// C in physical coordinates x = (δq, v) (n_y × 2n_v).
    pub C_physical: Vec<Vec<f64>>,
    /// Names of the constant loads estimated as static states (`[loads]`, `[[load]]`) and
    /// Λ (n_d × n_ρ), the load part of each static state: d ≈ Λ ρ. Absent without loads.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub loads: Vec<String>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub Lambda: Vec<Vec<f64>>,
}

/// The gains of Theorem 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct StoredGains {
    pub K_r: Vec<Vec<f64>>,
    pub K_rho: Vec<Vec<f64>>,
    pub L: Vec<Vec<f64>>,
}

/// The implemented discrete controller and the discretized plant it was verified with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct StoredDiscrete {
    /// Φ, Γ, K of x̂[k+1] = Φ x̂[k] + Γ y[k], u[k] = K x̂[k].
    pub Phi: Vec<Vec<f64>>,
    pub Gamma: Vec<Vec<f64>>,
    pub K: Vec<Vec<f64>>,
    /// Φ_e, Γ_u of the same update with the applied (clamped) input:
    /// x̂[k+1] = Φ_e x̂[k] + Γ_u (τ[k] − u₀) + Γ y[k] (Φ = Φ_e + Γ_u K).
    pub Phi_e: Vec<Vec<f64>>,
    pub Gamma_u: Vec<Vec<f64>>,
    /// Plant (ρ = 0) by zero-order hold: r⁺ = Φ_p r + Γ_u u + Γ_w w, y = C_r r + D₂ w.
    pub plant_Phi: Vec<Vec<f64>>,
    pub plant_Gamma_u: Vec<Vec<f64>>,
    pub plant_Gamma_w: Vec<Vec<f64>>,
    pub plant_C: Vec<Vec<f64>>,
    pub plant_D2: Vec<Vec<f64>>,
}

/// The design's figures of merit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredFigures {
    /// γ the SDP certified (continuous time).
    pub gamma: f64,
    /// ε of the chosen solve and the solver status.
    pub epsilon: f64,
    pub status: String,
    /// ‖T_wz‖∞ of the continuous loop, computed independently.
    pub hinf_norm: f64,
    /// Continuous closed-loop poles (re, im) and max Re λ.
    pub poles: Vec<(f64, f64)>,
    pub spectral_abscissa: f64,
    /// The sampled-data re-verification.
    pub sampled: SampledVerification,
    /// The largest pushes the sampled linear loop keeps every foot on the floor under
    /// (ground contacts only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_margin: Option<crate::design::contact_margin::ContactMargin>,
    /// The sampled loop with the step's matrices rounded to f32: what an f32 crate closes
    /// (absent in files written before it was stored).
    #[serde(rename = "f32", default, skip_serializing_if = "Option::is_none")]
    pub rounded_f32: Option<crate::analysis::rounded::RoundedVerification>,
}

/// One state (q, v) and what the numeric dynamics stage gives there: the reference values
/// the generated `tests/model.rs` checks the emitted `model` functions against.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct ModelCheck {
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    /// h(q) (n_c), J(q) (n_c × n_v), J̇v (n_c).
    pub h: Vec<f64>,
    pub J: Vec<Vec<f64>>,
    pub jdot_v: Vec<f64>,
    /// H(q) (n_v × n_v) and c(q, v) = C v + g + d·v (n_v).
    pub H: Vec<Vec<f64>>,
    pub bias: Vec<f64>,
}

/// The generated crate's `model` module: the source emitted from the symbolic graph
/// ([`crate::symbolic::emit::model_module`]) and numeric reference values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredNonlinear {
    pub nq: usize,
    pub nv: usize,
    pub nc: usize,
    /// Gravity (world axes, m/s²) inside the bias.
    pub gravity: [f64; 3],
    /// The module body (items only), as emitted.
    pub source: String,
    /// q = q₀ and two perturbed configurations, each with a nonzero v.
    pub checks: Vec<ModelCheck>,
}

/// `operating_point` of `design.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredOperatingPoint {
    pub standing: StoredStanding,
}

/// `operating_point.standing`: the standing forces of every ground contact under the
/// minimum-norm holding torque and under the chosen one ([`crate::linearize::StandingChoice`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredStanding {
    /// The rule that gave the holding torque: `equilibrium` (the most contact margin) or
    /// `minimum_norm`.
    pub chosen: crate::spec::InputPoint,
    /// The smallest contact margin at the chosen torque and at the minimum-norm one (N).
    #[serde(deserialize_with = "super::simulation::number")]
    pub margin_n: f64,
    #[serde(deserialize_with = "super::simulation::number")]
    pub minimum_norm_margin_n: f64,
    /// The dimension of the family of holding torques (0: only one holds q₀).
    pub family_dimension: usize,
    pub contacts: Vec<StoredStandingContact>,
}

/// One ground contact of `operating_point.standing.contacts[]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredStandingContact {
    /// The constraint's name.
    pub name: String,
    /// μ.
    #[serde(deserialize_with = "super::simulation::number")]
    pub friction: f64,
    /// f_n (N), |f_t|/f_n and the centre-of-pressure margin (m) under each torque.
    pub minimum_norm: super::simulation::RestContact,
    pub chosen: super::simulation::RestContact,
}

impl From<&crate::linearize::StandingChoice> for StoredStanding {
    fn from(s: &crate::linearize::StandingChoice) -> Self {
        let rest = |f: &crate::linearize::StandingForces| super::simulation::RestContact {
            normal: f.normal,
            friction_ratio: f.friction_ratio,
            cop_margin: f.cop_margin,
        };
        StoredStanding {
            chosen: s.chosen,
            margin_n: s.margin_n,
            minimum_norm_margin_n: s.minimum_norm_margin_n,
            family_dimension: s.family_dimension,
            contacts: s
                .contacts
                .iter()
                .map(|c| StoredStandingContact {
                    name: c.name.clone(),
                    friction: c.friction,
                    minimum_norm: rest(&c.minimum_norm),
                    chosen: rest(&c.chosen),
                })
                .collect(),
        }
    }
}

/// The content of `design.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredDesign {
    pub format: u32,
    /// The hinfgen that wrote it.
    pub hinfgen_version: String,
    /// The robot (URDF file stem) and the generated crate's name.
    pub robot: String,
    pub crate_name: String,
    /// File names (no directories, so the crate does not depend on where it was made).
    pub urdf_file: String,
    pub spec_file: String,
    /// SHA-256 of the inputs (see [`input_hash`]).
    pub input_hash: String,
    pub sample_rate_hz: f64,
    /// Whether the torque is clamped at the effort limits.
    pub saturate: bool,
    /// The crate's scalar type (`[codegen] scalar`): written only when it is f32, so an f64
    /// design's file (and every file written before it) reads as f64.
    #[serde(default, skip_serializing_if = "is_f64")]
    pub scalar: crate::spec::Scalar,
    /// Names in the order of y, u (actuated coordinates), x̂ = (r, ρ) and w.
    pub sensor_names: Vec<String>,
    pub input_names: Vec<String>,
    pub state_names: Vec<String>,
    pub disturbance_names: Vec<String>,
    /// Physical operating point: q₀ (n_q), v₀ (n_v), the measurement there y_op, torque u₀.
    pub q0: Vec<f64>,
    pub v0: Vec<f64>,
    pub y_op: Vec<f64>,
    pub u0: Vec<f64>,
    /// URDF effort limit of each actuated coordinate (N·m or N), `None` when absent.
    pub effort_limits: Vec<Option<f64>>,
    /// What u₀ asks of the ground contacts, against the minimum-norm torque (absent
    /// without ground contacts, and in files written before it was stored).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operating_point: Option<StoredOperatingPoint>,
    pub figures: StoredFigures,
    pub gains: StoredGains,
    pub model: StoredModel,
    pub discrete: StoredDiscrete,
    /// The nonlinear `model` module and its reference values: emitted from the symbolic
    /// dynamics only for a design that becomes a crate (`codegen::with_model`); absent
    /// in an artifact made only to be simulated (the baseline).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nonlinear: Option<StoredNonlinear>,
    /// The figures of the nonlinear closed loop (`hinfgen simulate`'s default set), when
    /// the main job ran it; absent in files written without it (`--no-simulate`, or
    /// format 3 files written before simulation was stored), which read as `None`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub simulation: Option<super::SimulationFigures>,
    /// The spec without its robustness options, designed and pushed for comparison
    /// (absent when the spec uses none of them, or the experiments did not run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baseline: Option<super::Baseline>,
    /// What `[synthesis] tune = "auto"` chose and tried (absent when the spec's values
    /// were used as written).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tuning: Option<crate::design::tuning::Tuning>,
}

fn is_f64(s: &crate::spec::Scalar) -> bool {
    *s == crate::spec::Scalar::F64
}

/// The measurement at the operating point, y_op, in physical units: the generated controller
/// feeds y − y_op to the observer.
///
/// * `q.<coord>` terms: coefficient · q₀ of that coordinate (for a floating joint's rotation
///   coordinates, which have no scalar angle, 0: they are measured relative to the operating
///   posture);
/// * `v.<coord>` terms: coefficient · v₀;
/// * orientation sensors: 0 (relative to the operating posture);
/// * angular-rate sensors: the frame's angular velocity J_ω(q₀)·v₀ about the axis.
///
/// # Errors
/// When the kinematics fail at q₀.
pub(crate) fn measurement_at_operating_point(
    model: &Model,
    spec: &crate::spec::CheckedSpec,
    q0: &DVector<f64>,
    v0: &DVector<f64>,
) -> Result<Vec<f64>, ArtifactError> {
    let q_of_v = |v: usize| -> f64 {
        for j in &model.joints {
            if v >= j.idx_v && v < j.idx_v + j.kind.nv() {
                let k = v - j.idx_v;
                return match j.kind {
                    JointKind::Floating if k >= 3 => 0.0,
                    _ => q0[j.idx_q + k],
                };
            }
        }
        0.0
    };
    let mut y = Vec::with_capacity(spec.sensors.len());
    for s in &spec.sensors {
        let value = match &s.measurement {
            ResolvedMeasurement::Linear(terms) => terms
                .iter()
                .map(|t| {
                    t.coefficient
                        * match t.part {
                            crate::spec::StatePart::Position => q_of_v(t.index),
                            crate::spec::StatePart::Velocity => v0[t.index],
                        }
                })
                .sum(),
            ResolvedMeasurement::Orientation { .. } => 0.0,
            ResolvedMeasurement::AngularRate { frame, axis } => {
                let ja = crate::dynamics::frame_jacobian_angular(model, q0, *frame)?;
                (ja * v0)[axis.index()]
            }
        };
        y.push(clean(value));
    }
    Ok(y)
}

/// −0.0 → 0.0 (so that no negative zero reaches a file).
pub(crate) fn clean(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x
    }
}

pub(crate) fn mat(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    rows(m)
        .into_iter()
        .map(|r| r.into_iter().map(clean).collect())
        .collect()
}

/// A valid crate name from a robot name: lowercase, `[a-z0-9_]`, `_controller` appended.
pub(crate) fn default_crate_name(robot: &str) -> String {
    let mut s: String = robot
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert_str(0, "robot_");
    }
    s.push_str("_controller");
    s
}

/// The robot's name for output folders: the URDF's file stem (`generated/<robot>/`), or
/// the model's name when the path has none.
pub(crate) fn robot_name(inputs: &Inputs) -> String {
    std::path::Path::new(inputs.urdf.name())
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| inputs.urdf.model.name.clone())
}

/// Assembles `design.json` from a verified design (sampled at the crate's rate by the
/// design stage).
///
/// # Errors
/// When the model's operating-point checks cannot be computed, or the spec's sample rate
/// is not the one the design was verified at.
pub fn assemble(inputs: &Inputs, design: &Design) -> Result<StoredDesign, ArtifactError> {
    // The texts the design was made from, as read once by `inputs::load` (re-reading the
    // spec here could hash a file edited since).
    let spec_bytes = inputs.spec.spec.source.text().as_bytes();
    let file_name = |p: &str| -> String {
        std::path::Path::new(p)
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| p.to_string())
    };
    let urdf_file = file_name(inputs.urdf.name());
    let robot = robot_name(inputs);
    let cg = &inputs.spec.spec.codegen;
    let crate_name = cg
        .crate_name
        .clone()
        .unwrap_or_else(|| default_crate_name(&robot));
    let lin = &design.linearization;
    let m = &lin.model;
    let gamma = design.gamma();
    if design.sampled.verification.sample_rate_hz != cg.sample_rate_hz {
        return Err(ArtifactError::Invalid(format!(
            "the design was verified sampled at {} Hz, the spec asks for {} Hz: re-run the design",
            design.sampled.verification.sample_rate_hz, cg.sample_rate_hz
        )));
    }
    // Sampled at the crate's rate and re-verified by the design stage.
    let sampled_v = design.sampled.verification.clone();
    let (ctrl, plant) = (&design.sampled.controller, &design.sampled.plant);
    let model = &inputs.urdf.model;
    let y_op = measurement_at_operating_point(model, &inputs.spec, &lin.q0, &lin.v0)?;
    let effort_limits = inputs
        .spec
        .actuated
        .iter()
        .map(|&v| model.effort_limit(v))
        .collect();
    let mut state_names = crate::present::numbered("r", m.n_r());
    state_names.extend(crate::present::numbered("rho", m.n_rho()));
    let v = &design.verification;
    Ok(StoredDesign {
        format: FORMAT,
        hinfgen_version: env!("CARGO_PKG_VERSION").to_string(),
        robot,
        crate_name,
        spec_file: file_name(&inputs.spec_path.display().to_string()),
        urdf_file,
        input_hash: input_hash(inputs.urdf.text().as_bytes(), spec_bytes),
        sample_rate_hz: cg.sample_rate_hz,
        saturate: cg.saturate,
        scalar: cg.scalar,
        sensor_names: lin.sensor_names.clone(),
        input_names: lin.input_names.clone(),
        state_names,
        disturbance_names: lin.disturbance_names.clone(),
        q0: lin.q0.iter().copied().map(clean).collect(),
        v0: lin.v0.iter().copied().map(clean).collect(),
        y_op,
        u0: lin.u0.iter().copied().map(clean).collect(),
        effort_limits,
        operating_point: lin
            .standing
            .as_ref()
            .map(|s| StoredOperatingPoint { standing: s.into() }),
        figures: StoredFigures {
            gamma,
            epsilon: design.chosen.epsilon,
            status: design.chosen.status.name().to_string(),
            hinf_norm: v.hinf_norm.unwrap_or(f64::INFINITY),
            poles: v.poles.clone(),
            spectral_abscissa: v.spectral_abscissa,
            sampled: sampled_v,
            contact_margin: design.contact_margin.clone(),
            rounded_f32: Some(design.sampled.rounded.clone()),
        },
        gains: StoredGains {
            K_r: mat(&design.gains.k_r),
            K_rho: mat(&design.gains.k_rho),
            L: mat(&design.gains.l),
        },
        model: StoredModel {
            A_r: mat(&m.a_r),
            A_rho: mat(&m.a_rho),
            B: mat(&m.b),
            D1: mat(&m.d1),
            CE: mat(&m.ce),
            D2: mat(&m.d2),
            C1: mat(&m.c1),
            C2: mat(&m.c2),
            D3: mat(&m.d3),
            D12: m.has_effort().then(|| mat(&m.d12)),
            N: mat(&lin.null_basis),
            R: mat(&lin.static_basis),
            C_physical: mat(&lin.c_physical),
            loads: lin.load_names.clone(),
            Lambda: if lin.load_names.is_empty() {
                Vec::new()
            } else {
                mat(&lin.load_basis)
            },
        },
        discrete: StoredDiscrete {
            Phi: mat(&ctrl.phi),
            Gamma: mat(&ctrl.gamma),
            K: mat(&ctrl.k),
            Phi_e: mat(&ctrl.phi_e),
            Gamma_u: mat(&ctrl.gamma_u),
            plant_Phi: mat(&plant.phi),
            plant_Gamma_u: mat(&plant.gamma_u),
            plant_Gamma_w: mat(&plant.gamma_w),
            plant_C: mat(&plant.c),
            plant_D2: mat(&plant.d2),
        },
        nonlinear: None,
        simulation: None,
        baseline: None,
        tuning: None,
    })
}

impl StoredDesign {
    /// Pretty JSON, with a trailing newline, in the current format and sealed: `integrity`
    /// (last) records the SHA-256 of each part as written.
    ///
    /// # Errors
    /// When the design cannot be serialized.
    pub fn to_json(&self) -> Result<String, ArtifactError> {
        #[derive(Serialize)]
        struct Sealed<'a> {
            #[serde(flatten)]
            design: &'a StoredDesign,
            integrity: BTreeMap<String, String>,
        }
        let invalid = |e: serde_json::Error| ArtifactError::Invalid(format!("design.json: {e}"));
        let mut design = self.clone();
        design.format = FORMAT;
        let integrity = integrity::digests(&serde_json::to_value(&design).map_err(invalid)?);
        let mut s = serde_json::to_string_pretty(&Sealed {
            design: &design,
            integrity,
        })
        .map_err(invalid)?;
        s.push('\n');
        Ok(s)
    }

    /// Reads and checks a `design.json` file (see [`StoredDesign::from_json`]).
    ///
    /// # Errors
    /// I/O and format errors naming the file.
    pub fn read(path: &std::path::Path) -> Result<StoredDesign, ArtifactError> {
        let text = std::fs::read_to_string(path).map_err(|e| ArtifactError::Io {
            path: path.display().to_string(),
            source: e,
        })?;
        StoredDesign::from_json(&path.display().to_string(), &text)
    }

    /// Parses and checks a stored design: its format, each part against the SHA-256 its
    /// `integrity` records (a format-3 file has none and is taken as it is: see
    /// [`StoredDesign::load`]), the shapes of its matrices.
    ///
    /// # Errors
    /// Parse errors (with line and column), a format this hinfgen does not read,
    /// [`ArtifactError::Tampered`] naming the parts that changed, inconsistent dimensions.
    pub fn from_json(name: &str, text: &str) -> Result<StoredDesign, ArtifactError> {
        #[derive(Deserialize)]
        struct Seal {
            #[serde(default)]
            integrity: Option<BTreeMap<String, String>>,
        }
        let parse_error = |e: serde_json::Error| {
            ArtifactError::Invalid(format!("{name}:{}:{}: {e}", e.line(), e.column()))
        };
        let d: StoredDesign = serde_json::from_str(text).map_err(parse_error)?;
        if d.format != FORMAT && d.format != FORMAT_UNSEALED {
            return Err(ArtifactError::Invalid(format!(
                "{name}: format {} is not the supported {FORMAT} (or {FORMAT_UNSEALED}); regenerate it with this hinfgen",
                d.format
            )));
        }
        let seal: Seal = serde_json::from_str(text).map_err(parse_error)?;
        let tampered = |changes: String| ArtifactError::Tampered {
            path: name.to_string(),
            changes,
            urdf: d.urdf_file.clone(),
        };
        match (seal.integrity, d.format) {
            (Some(recorded), _) => {
                let value = serde_json::to_value(&d)
                    .map_err(|e| ArtifactError::Invalid(format!("{name}: {e}")))?;
                let changes = integrity::changes(&recorded, &integrity::digests(&value));
                if !changes.is_empty() {
                    return Err(tampered(changes.join(", ")));
                }
            }
            (None, FORMAT) => {
                return Err(tampered(format!(
                    "its `{}` record was removed (format {FORMAT} always has one)",
                    integrity::KEY
                )))
            }
            (None, _) => {}
        }
        d.check()
            .map_err(|m| ArtifactError::Invalid(format!("{name}: {m}")))?;
        Ok(d)
    }

    /// Whether the file this was read from recorded its parts' digests (format 4 on).
    pub fn is_sealed(&self) -> bool {
        self.format >= FORMAT
    }

    /// Dimensions (n, n_y, n_u) of the discrete controller.
    pub(crate) fn dims(&self) -> (usize, usize, usize) {
        (
            self.discrete.Phi.len(),
            self.sensor_names.len(),
            self.input_names.len(),
        )
    }

    /// Whether the controller clamps its torque (some effort limit is finite); the
    /// generated update then feeds back the torque as applied.
    pub(crate) fn saturates(&self) -> bool {
        self.torque_bounds()
            .iter()
            .any(|b| b.0.is_finite() || b.1.is_finite())
    }

    /// Checks that every matrix has the shape the names imply and every number is finite.
    ///
    /// # Errors
    /// A message naming the first problem.
    pub fn check(&self) -> Result<(), String> {
        let (n, p, u) = self.dims();
        let nr = self.discrete.plant_Phi.len();
        let nw = self.disturbance_names.len();
        let shape = |name: &str, m: &Vec<Vec<f64>>, r: usize, c: usize| -> Result<(), String> {
            if m.len() != r || m.iter().any(|row| row.len() != c) {
                return Err(format!("{name} is not {r}×{c}"));
            }
            if m.iter().flatten().any(|x| !x.is_finite()) {
                return Err(format!("{name} has a non-finite entry"));
            }
            Ok(())
        };
        let d = &self.discrete;
        shape("Phi", &d.Phi, n, n)?;
        shape("Gamma", &d.Gamma, n, p)?;
        shape("Phi_e", &d.Phi_e, n, n)?;
        shape("Gamma_u", &d.Gamma_u, n, u)?;
        shape("K", &d.K, u, n)?;
        shape("plant_Phi", &d.plant_Phi, nr, nr)?;
        shape("plant_Gamma_u", &d.plant_Gamma_u, nr, u)?;
        shape("plant_Gamma_w", &d.plant_Gamma_w, nr, nw)?;
        shape("plant_C", &d.plant_C, p, nr)?;
        shape("plant_D2", &d.plant_D2, p, nw)?;
        let vecs = [
            ("y_op", &self.y_op, p),
            ("u0", &self.u0, u),
            ("state_names", &vec![0.0; self.state_names.len()], n),
        ];
        for (name, v, len) in vecs {
            if v.len() != len {
                return Err(format!("{name} has {} entries, expected {len}", v.len()));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return Err(format!("{name} has a non-finite entry"));
            }
        }
        if self.effort_limits.len() != u {
            return Err(format!(
                "effort_limits has {} entries, expected {u}",
                self.effort_limits.len()
            ));
        }
        if !(self.sample_rate_hz.is_finite() && self.sample_rate_hz > 0.0) {
            return Err(format!(
                "sample_rate_hz = {} is not positive",
                self.sample_rate_hz
            ));
        }
        if !is_crate_name(&self.crate_name) {
            return Err(format!("`{}` is not a valid crate name", self.crate_name));
        }
        let Some(nl) = &self.nonlinear else {
            return Ok(());
        };
        if nl.nq != self.q0.len() || nl.nv != self.v0.len() {
            return Err(format!(
                "nonlinear: nq = {}, nv = {} do not match q0, v0 ({}, {})",
                nl.nq,
                nl.nv,
                self.q0.len(),
                self.v0.len()
            ));
        }
        if nl.checks.is_empty() {
            return Err("nonlinear: no reference states".into());
        }
        for (k, c) in nl.checks.iter().enumerate() {
            shape(&format!("nonlinear.checks[{k}].J"), &c.J, nl.nc, nl.nv)?;
            shape(&format!("nonlinear.checks[{k}].H"), &c.H, nl.nv, nl.nv)?;
            for (name, v, len) in [
                ("q", &c.q, nl.nq),
                ("v", &c.v, nl.nv),
                ("h", &c.h, nl.nc),
                ("jdot_v", &c.jdot_v, nl.nc),
                ("bias", &c.bias, nl.nv),
            ] {
                if v.len() != len || v.iter().any(|x| !x.is_finite()) {
                    return Err(format!(
                        "nonlinear.checks[{k}].{name} is not {len} finite numbers"
                    ));
                }
            }
        }
        Ok(())
    }

    /// The torque bounds the generated code clamps at (±limit, ±∞ when absent or off).
    pub(crate) fn torque_bounds(&self) -> Vec<(f64, f64)> {
        self.u0
            .iter()
            .zip(&self.effort_limits)
            .map(|(_, l)| match (self.saturate, l) {
                (true, Some(e)) => (-e, *e),
                _ => (f64::NEG_INFINITY, f64::INFINITY),
            })
            .collect()
    }
}

fn is_crate_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-')
        && s.starts_with(|c: char| c.is_ascii_lowercase())
}
