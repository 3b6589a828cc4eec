//! Writes `$OUT_DIR/quadruped_controller.rs` from the stored quadruped design; no SDP is
//! solved. Cargo reruns this only when the design file changes (hinfgen prints
//! `cargo:rerun-if-changed` for it) and the module is rewritten only when its bytes change.

fn main() -> Result<(), hinfgen::config::ConfigError> {
    hinfgen::Config::from_design("../../generated/quadruped/design.json").generate()?;
    Ok(())
}
