//! The emitted `model` module against the numeric dynamics of hinfgen {{ version }} (CRBA,
//! RNEA, joint friction and the constraint kinematics) at {{ states }} states, evaluated at
//! generation time: every function must reproduce them to 1e-10 relative.

use {{ crate_ident }}::model::{self, NC, NQ, NV};

const STATES: usize = {{ states }};

/// Configurations q: q₀ and two perturbed ones.
#[allow(clippy::approx_constant)]
static Q: [[f64; NQ]; STATES] = {{ q }};

/// Velocities v.
#[allow(clippy::approx_constant)]
static V: [[f64; NV]; STATES] = {{ v }};

/// h(q).
#[allow(clippy::approx_constant)]
static H: [[f64; NC]; STATES] = {{ h }};

/// J(q), row-major.
#[allow(clippy::approx_constant)]
static J: [[[f64; NV]; NC]; STATES] = {{ j }};

/// J̇(q, v)·v.
#[allow(clippy::approx_constant)]
static JDOT_V: [[f64; NC]; STATES] = {{ jdot_v }};

/// The mass matrix H(q).
#[allow(clippy::approx_constant)]
static MASS: [[[f64; NV]; NV]; STATES] = {{ mass }};

/// The bias c(q, v) = C v + g + d·v.
#[allow(clippy::approx_constant)]
static BIAS: [[f64; NV]; STATES] = {{ bias }};

/// `got` equals `want` to 1e-10 relative to the largest entry of `want` (at least 1).
fn check(what: &str, k: usize, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= 1e-10 * scale,
            "{what} at state {k}, entry {i}: {g} but hinfgen computed {w}"
        );
    }
}

fn flat<const R: usize, const C: usize>(m: &[[f64; C]; R]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

#[test]
fn dimensions_and_gravity() {
    assert_eq!((NQ, NV, NC), ({{ nq }}, {{ nv }}, {{ nc }}));
    assert_eq!(model::GRAVITY, {{ gravity }});
}

#[test]
fn constraint_residual_matches() {
    for (k, (q, want)) in Q.iter().zip(&H).enumerate() {
        check("constraint_residual", k, &model::constraint_residual(q), want);
    }
}

#[test]
fn constraint_jacobian_matches() {
    for (k, (q, want)) in Q.iter().zip(&J).enumerate() {
        let got = model::constraint_jacobian(q);
        check("constraint_jacobian", k, &flat(&got), &flat(want));
    }
}

#[test]
fn constraint_jdot_v_matches() {
    for (k, ((q, v), want)) in Q.iter().zip(&V).zip(&JDOT_V).enumerate() {
        check("constraint_jdot_v", k, &model::constraint_jdot_v(q, v), want);
    }
}

#[test]
fn mass_matrix_matches() {
    for (k, (q, want)) in Q.iter().zip(&MASS).enumerate() {
        let got = model::mass_matrix(q);
        check("mass_matrix", k, &flat(&got), &flat(want));
    }
}

#[test]
fn bias_matches() {
    for (k, ((q, v), want)) in Q.iter().zip(&V).zip(&BIAS).enumerate() {
        check("bias", k, &model::bias(q, v), want);
    }
}
