//! Replays the sampled closed loop's response to w = e^(−t) from rest ({{ steps }} steps at
//! {{ rate_text }} Hz), computed by hinfgen {{ version }} with the same arithmetic as
//! `Controller::step` ({{ real }}): the measurements `Y` go in, the torques `TAU` must come out
//! to {{ close_text }}.
{%- if f32 %}
//! The same torques must stay within `TOL` of the f64 controller's in the f64 loop
//! (`TAU_F64`): a bound hinfgen derived from the rounding of every constant and operation,
//! sample by sample (hinfgen's `codegen::rounding`), not a chosen tolerance.
{%- endif %}

use {{ crate_ident }}::{Controller, StepError, N, P, U};

const STEPS: usize = {{ steps }};

/// Physical measurements fed to the controller, one row per sample.
#[allow(clippy::approx_constant)]
static Y: [[{{ real }}; P]; STEPS] = {{ y_rows }};

/// Torques the controller must return, one row per sample.
#[allow(clippy::approx_constant)]
static TAU: [[{{ real }}; U]; STEPS] = {{ tau_rows }};

/// Absolute plus relative tolerance: the replay is bit-exact by construction; {{ close_text }}
/// leaves room only for a platform whose `{{ real }}` arithmetic is not IEEE round-to-nearest.
fn close(a: {{ real }}, b: {{ real }}) -> bool {
    (a - b).abs() <= {{ close_tol }} * (1.0 + b.abs())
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
    for bad in [{{ real }}::NAN, {{ real }}::INFINITY, {{ real }}::NEG_INFINITY] {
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
{%- if f32 %}

/// Samples the rounding bound covers (all, unless a torque came within its bound of an
/// effort limit, where the loop stops being linear).
const CHECKED: usize = {{ checked }};

/// The f64 controller's torques in the f64 closed loop, one row per sample.
#[allow(clippy::approx_constant)]
static TAU_F64: [[f64; U]; STEPS] = {{ tau_f64_rows }};

/// The bound on |τ_f32 − τ_f64| per sample and actuator, derived from the rounding.
#[allow(clippy::approx_constant)]
static TOL: [[f64; U]; STEPS] = {{ tol_rows }};

#[test]
fn stays_within_the_rounding_bound_of_the_f64_loop() {
    let mut c = Controller::new();
    for (k, y) in Y.iter().enumerate().take(CHECKED) {
        let tau = c.step(y).expect("finite measurement");
        for (j, got) in tau.iter().enumerate() {
            let off = (f64::from(*got) - TAU_F64[k][j]).abs();
            assert!(
                off <= TOL[k][j],
                "step {k}, actuator {j}: |τ_f32 − τ_f64| = {off:e} above the bound {:e}",
                TOL[k][j]
            );
        }
    }
}
{%- endif %}
