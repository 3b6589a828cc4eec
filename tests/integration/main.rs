//! The integration tests, one crate: each file is a module (one link of the library
//! and its dependencies instead of one per file).

mod analysis_hinf;
mod analysis_linalg;
mod analysis_pbh;
mod analysis_response;
mod architecture;
mod cli;
mod codegen_generated;
mod codegen_pipeline;
mod config_build_script;
mod contact_outputs;
mod contacts;
mod degenerate;
mod hostile_messages;

mod common;
mod dynamics_floating;
mod dynamics_pinocchio;
mod dynamics_properties;
mod equilibrium;
mod linearize_robots;
mod loads;
mod model_build;
mod published_robots;
mod report_robots;
mod robust_designs;
mod simulate_cli;
mod simulate_reference;
mod simulate_replica;
mod simulate_report;
mod simulate_robots;
mod spec_errors;
mod spec_parse;
mod spec_robots;
mod stored_integrity;
mod symbolic_dynamics;
mod symbolic_emit;
mod symbolic_linearize;
mod synthesis_reference;
mod synthesis_robots;
mod synthesis_robust;
mod synthesis_scale;
mod tune;
mod urdf_errors;
mod urdf_load;
mod weld;
