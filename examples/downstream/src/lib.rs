//! Uses the generated quadruped controller as a module.
#![no_std]
#![forbid(unsafe_code)]

/// The controller hinfgen generated into `OUT_DIR`.
pub mod controller {
    include!(concat!(env!("OUT_DIR"), "/quadruped_controller.rs"));
}

use controller::{Controller, StepError, P, U, Y_OP};

/// Runs `steps` samples with the measurement `y_op + offset` held constant and returns the
/// last torque.
///
/// # Errors
/// When a measurement is not finite.
pub fn hold(offset: &[f64; P], steps: usize) -> Result<[f64; U], StepError> {
    let mut c = Controller::new();
    let mut y = Y_OP;
    for (yi, o) in y.iter_mut().zip(offset) {
        *yi += o;
    }
    let mut tau = controller::U0;
    for _ in 0..steps {
        tau = c.step(&y)?;
    }
    Ok(tau)
}
