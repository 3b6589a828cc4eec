//! Stage `simulate`: does the controller hold the real robot? The generated controller's
//! law ([`crate::artifact::reference::ReferenceController`], bit for bit the crate's
//! `Controller::step`) in closed loop with the nonlinear constrained plant of the URDF.
//!
//! * [`plant`]: the plant of a stored design, the robot's own
//!   [`RobotPlant`](crate::dynamics::RobotPlant) (KKT solve, Baumgarte stabilization,
//!   disturbances through J_dᵀ, joint damping, effort limits), and mass-scaled models;
//! * [`integrator`]: fixed-step RK4 on the configuration manifold;
//! * [`controller`]: the controller in the loop and the sensors y = C_physical x + D₂ w + noise;
//! * [`run`]: one closed-loop run, sample by sample with a zero-order hold;
//! * [`experiments`]: region of attraction, push recovery, contact offsets, sensor noise,
//!   model error, agreement with the linear sampled model;
//! * [`mod@gate`]: does the plant stay at x₀ (and if not, why);
//! * [`traces`]: push trajectories with the linear prediction, for the report's plot;
//! * [`output`]: the serializable report and its text table.
//!
//! Units: SI (m, kg, s, rad, N, N·m); q and v in the model's coordinates
//! ([`crate::model::Model::configuration_names`], [`crate::model::Model::coordinate_names`]);
//! deviations are ‖q ⊖ q₀‖∞ over all coordinates (rad for angles, m for translations).

pub mod certify;
pub mod controller;
pub mod experiments;
pub mod gate;
pub mod integrator;
pub mod output;
pub mod plant;
pub mod run;
pub(crate) mod traces;

pub use crate::dynamics::Baumgarte;
pub use experiments::{run_experiments, Experiment, ExperimentOptions};
pub use gate::{gate, GateOptions, GateResult, GateVerdict, RestPoint};
pub use output::SimulationReport;
pub use plant::{scaled_model, simulation_plant};
pub use run::{
    simulate, simulate_certified, DisturbanceTiming, EarlyStop, Run, RunFailure, Scenario,
    SimOptions,
};
pub use traces::{push_traces, trace_amplitudes, PushTrace};

use crate::artifact::StoredDesign;
use crate::dynamics::DynamicsError;
use crate::inputs::Inputs;
use crate::lever::Lever;
use crate::linearize::LinearizeError;

crate::error_enum::error_enum! {
/// Why a simulation could not be set up. (A run that fails — the robot falls, the
/// dynamics become singular — is a result, not an error.)
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum SimError {
    transparent {
        /// The design file is unreadable or not a design.
        Artifact(crate::artifact::ArtifactError),
        /// The drift or the equilibrium input at the operating point could not be evaluated
        /// (the gate of a stored design, [`RestPoint::evaluate`]).
        Linearize(LinearizeError),
    }
    /// The plant could not be built at q₀ (the dynamics' error, with its code and help,
    /// is the source).
    #[error("cannot build the plant")]
    #[diagnostic(code(hinfgen::simulate::plant))]
    Plant(
        #[source]
        #[diagnostic_source]
        DynamicsError,
    ),
    /// The dynamics failed at a state (inside a run this ends the run instead).
    #[error("the dynamics failed")]
    #[diagnostic(code(hinfgen::simulate::dynamics))]
    Dynamics(
        #[from]
        #[diagnostic_source]
        DynamicsError,
    ),
    /// The design was not made for this robot and spec.
    #[error("the design does not fit this robot: {0}")]
    #[diagnostic(
        code(hinfgen::simulate::mismatch),
        help("give {} the design made from this URDF and spec (generated/<robot>/design.json), or none", Lever::Design)
    )]
    Mismatch(String),
    /// A link to scale in the model-error experiment that the URDF does not have.
    #[error("{}: `{name}` is not a link of {urdf}", Lever::ModelLinks)]
    #[diagnostic(code(hinfgen::simulate::unknown_link))]
    UnknownLink {
        name: String,
        urdf: String,
        #[help]
        help: String,
    },
    /// An option out of range.
    #[error("invalid simulation option: {0}")]
    #[diagnostic(code(hinfgen::simulate::options))]
    Options(String),
}
}

/// Checks that `design` was made for `inputs` (dimensions and names of u, y, w, q₀).
///
/// # Errors
/// [`SimError::Mismatch`] naming the first difference.
pub fn check_design(inputs: &Inputs, design: &StoredDesign) -> Result<(), SimError> {
    let model = &inputs.urdf.model;
    let spec = &inputs.spec;
    let mm = |m: String| Err(SimError::Mismatch(m));
    if design.q0.len() != model.nq || design.v0.len() != model.nv {
        return mm(format!(
            "q0/v0 have {}/{} entries, the robot nq = {}, nv = {}",
            design.q0.len(),
            design.v0.len(),
            model.nq,
            model.nv
        ));
    }
    if design.input_names.len() != spec.actuated.len() {
        return mm(format!(
            "{} inputs, the spec actuates {}",
            design.input_names.len(),
            spec.actuated.len()
        ));
    }
    if design.sensor_names.len() != spec.sensors.len() {
        return mm(format!(
            "{} sensors, the spec has {}",
            design.sensor_names.len(),
            spec.sensors.len()
        ));
    }
    if design.disturbance_names.len() != spec.disturbances.len() {
        return mm(format!(
            "{} disturbances, the spec has {}",
            design.disturbance_names.len(),
            spec.disturbances.len()
        ));
    }
    if let Some(nl) = design.nonlinear.as_ref() {
        if nl.nc != spec.constraint_rows() + model.mimics.len() {
            return mm(format!(
                "{} constraint rows, the spec and URDF give {}",
                nl.nc,
                spec.constraint_rows() + model.mimics.len()
            ));
        }
    }
    design.check().map_err(SimError::Mismatch)
}
