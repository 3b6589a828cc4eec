use downstream::controller::{Controller, StepError, P, SAMPLE_RATE_HZ, U0, Y_OP};

#[test]
fn at_the_operating_point_the_torque_is_u0() {
    let tau = downstream::hold(&[0.0; P], 100).expect("finite");
    assert_eq!(tau, U0);
}

#[test]
fn a_measured_offset_moves_the_torque_and_stays_finite() {
    let mut offset = [0.0; P];
    offset[0] = 0.01;
    let tau = downstream::hold(&offset, 10).expect("finite");
    assert!(tau.iter().all(|t| t.is_finite()));
    assert_ne!(tau, U0);
    assert_eq!(SAMPLE_RATE_HZ, 1000.0);
}

#[test]
fn non_finite_measurements_are_refused() {
    let mut c = Controller::new();
    let mut y = Y_OP;
    y[1] = f64::NAN;
    assert_eq!(c.step(&y), Err(StepError::NonFinite { index: 1 }));
    assert_eq!(c.state(), Controller::new().state());
}
