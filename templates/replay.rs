//! Replays the sampled closed loop's response to w = e^(−t) from rest ({{ steps }} steps at
//! {{ rate_text }} Hz), computed by hinfgen {{ version }} with the same arithmetic as
//! `Controller::step`: the measurements `Y` go in, the torques `TAU` must come out to 1e-12.

use {{ crate_ident }}::{Controller, StepError, N, P, U};

const STEPS: usize = {{ steps }};

/// Physical measurements fed to the controller, one row per sample.
#[allow(clippy::approx_constant)]
static Y: [[f64; P]; STEPS] = {{ y_rows }};

/// Torques the controller must return, one row per sample.
#[allow(clippy::approx_constant)]
static TAU: [[f64; U]; STEPS] = {{ tau_rows }};

/// Absolute plus relative tolerance: the replay is bit-exact by construction; 1e-12 leaves
/// room only for a platform whose `f64` arithmetic is not IEEE round-to-nearest.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

#[test]
fn replays_the_reference_trajectory() {
    let mut c = Controller::new();
    for (k, (y, want)) in Y.iter().zip(TAU.iter()).enumerate() {
        let tau = c.step(y).expect("finite measurement");
        for (j, (got, want)) in tau.iter().zip(want.iter()).enumerate() {
            assert!(
                close(*got, *want),
                "step {k}, actuator {j}: got {got:e}, expected {want:e}"
            );
        }
    }
}

#[test]
fn non_finite_measurement_is_refused_without_touching_the_state() {
    let mut c = Controller::new();
    for row in Y.iter().take(STEPS.min(10)) {
        c.step(row).expect("finite");
    }
    let before = c.clone();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut y = Y[0];
        y[P - 1] = bad;
        assert_eq!(c.step(&y), Err(StepError::NonFinite { index: P - 1 }));
        assert_eq!(c, before);
    }
}

#[test]
fn reset_returns_to_the_operating_point() {
    let mut c = Controller::new();
    let first = c.step(&Y[0]).expect("finite");
    for row in Y.iter().skip(1).take(5) {
        c.step(row).expect("finite");
    }
    c.reset();
    assert_eq!(c.state(), &[0.0; N]);
    assert_eq!(c.step(&Y[0]).expect("finite"), first);
}
