//! Finite-difference linearization of φ(x, u, w) = (v, ψ) projected on the active states
//! (docs/method.md §3): A_r = Nᵀ ∂φ/∂x N, A_ρ = Nᵀ ∂φ/∂x R, B = Nᵀ ∂φ/∂u, D₁ = Nᵀ ∂φ/∂w.
//!
//! States are moved in tangent coordinates: x₀ ⊕ δ = (q₀ ⊕ δq, v₀ + δv).

use nalgebra::{DMatrix, DVector};

use super::error::LinearizeError;
use crate::dynamics::ConstrainedPlant;

/// How derivatives are taken: the spec's option itself (`paper`, `central`, `exact`).
pub use crate::spec::LinearizationMethod as Method;

/// The point the system is linearized about.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    pub q: DVector<f64>,
    pub v: DVector<f64>,
    pub u: DVector<f64>,
}

/// Evaluates φ at x₀ ⊕ δ.
pub fn phi<P: ConstrainedPlant + ?Sized>(
    plant: &P,
    op: &OperatingPoint,
    delta: &DVector<f64>,
    u: &DVector<f64>,
    w: &DVector<f64>,
) -> Result<DVector<f64>, LinearizeError> {
    let nv = plant.nv();
    let dq = delta.rows(0, nv).into_owned();
    let q = plant.integrate(&op.q, &dq);
    let v = &op.v + delta.rows(nv, nv);
    let acc = plant.acceleration(&q, &v, u, w)?;
    let mut out = DVector::zeros(2 * nv);
    out.rows_mut(0, nv).copy_from(&v);
    out.rows_mut(nv, nv).copy_from(&acc);
    Ok(out)
}

/// Steps per argument for a method: (states, u, w).
fn steps(method: Method) -> (f64, f64, f64) {
    match method {
        Method::Paper => (1e-4, 1e-5, 1e-4),
        _ => (6e-6, 6e-6, 6e-6),
    }
}

/// Derivative of φ along each column of `dirs` in one argument (state, u or w).
#[derive(Clone, Copy)]
enum Arg {
    State,
    Input,
    Disturbance,
}

fn directional<P: ConstrainedPlant + ?Sized>(
    plant: &P,
    op: &OperatingPoint,
    arg: Arg,
    dirs: &DMatrix<f64>,
    method: Method,
) -> Result<DMatrix<f64>, LinearizeError> {
    let nv = plant.nv();
    let (hs, hu, hw) = steps(method);
    let zero_x = DVector::zeros(2 * nv);
    let w0 = DVector::zeros(plant.nw());
    let eval = |d: &DVector<f64>| -> Result<DVector<f64>, LinearizeError> {
        match arg {
            Arg::State => phi(plant, op, d, &op.u, &w0),
            Arg::Input => phi(plant, op, &zero_x, &(&op.u + d), &w0),
            Arg::Disturbance => phi(plant, op, &zero_x, &op.u, &(&w0 + d)),
        }
    };
    let h = match arg {
        Arg::State => hs,
        Arg::Input => hu,
        Arg::Disturbance => hw,
    };
    let base = match method {
        Method::Paper => Some(eval(&DVector::zeros(dirs.nrows()))?),
        _ => None,
    };
    let mut out = DMatrix::zeros(2 * nv, dirs.ncols());
    for k in 0..dirs.ncols() {
        let d = dirs.column(k).into_owned();
        let col = match &base {
            Some(f0) => (eval(&(&d * h))? - f0) / h,
            None => (eval(&(&d * h))? - eval(&(&d * -h))?) / (2.0 * h),
        };
        out.set_column(k, &col);
    }
    Ok(out)
}

/// A_r, A_ρ, B, D₁ at the operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct Projected {
    pub a_r: DMatrix<f64>,
    pub a_rho: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub d1: DMatrix<f64>,
}

/// Linearizes with the given bases (N: 2nv × n_r, R: 2nv × n_ρ).
pub fn project<P: ConstrainedPlant + ?Sized>(
    plant: &P,
    op: &OperatingPoint,
    null_basis: &DMatrix<f64>,
    static_basis: &DMatrix<f64>,
    method: Method,
) -> Result<Projected, LinearizeError> {
    if method == Method::Exact {
        // Exact derivatives rebuild the robot's dynamics symbolically: a robot plant goes
        // through `exact::project_robot` (the pipeline does); a hand-made plant has none.
        return Err(LinearizeError::ExactNeedsRobot);
    }
    let nt = null_basis.transpose();
    let a_r = &nt * directional(plant, op, Arg::State, null_basis, method)?;
    let a_rho = &nt * directional(plant, op, Arg::State, static_basis, method)?;
    let b = &nt
        * directional(
            plant,
            op,
            Arg::Input,
            &DMatrix::identity(plant.nu(), plant.nu()),
            method,
        )?;
    let d1 = &nt
        * directional(
            plant,
            op,
            Arg::Disturbance,
            &DMatrix::identity(plant.nw(), plant.nw()),
            method,
        )?;
    Ok(Projected { a_r, a_rho, b, d1 })
}

/// Drift Nᵀ φ(x₀, u, 0): zero exactly when u is an equilibrium input on the manifold.
pub fn drift<P: ConstrainedPlant + ?Sized>(
    plant: &P,
    op: &OperatingPoint,
    null_basis: &DMatrix<f64>,
) -> Result<DVector<f64>, LinearizeError> {
    let f = phi(
        plant,
        op,
        &DVector::zeros(2 * plant.nv()),
        &op.u,
        &DVector::zeros(plant.nw()),
    )?;
    Ok(null_basis.transpose() * f)
}

/// Relative rank tolerance of B in the equilibrium torque: above central differences'
/// error, far below any physical actuation ratio.
pub(crate) const B_RANK_TOLERANCE: f64 = 1e-7;

/// The least-squares equilibrium input: ψ is affine in u, so u₀ = u − B⁺·drift(u) makes
/// the drift as small as the actuators allow (minimum-norm change where B is rank
/// deficient, e.g. legs that can squeeze the ground between them).
pub fn equilibrium_input<P: ConstrainedPlant + ?Sized>(
    plant: &P,
    op: &OperatingPoint,
    null_basis: &DMatrix<f64>,
) -> Result<DVector<f64>, LinearizeError> {
    let nu = plant.nu();
    let b = null_basis.transpose()
        * directional(
            plant,
            op,
            Arg::Input,
            &DMatrix::identity(nu, nu),
            Method::Central,
        )?;
    // B is a central difference (error ≈ 1e-9 relative): a torque combination the
    // constraints absorb (two feet squeezing the ground) shows up as σ ≈ 1e-9·σ_max, and
    // inverting it would put ~1e9 N·m into u₀ (bolt on two point feet did).
    let b_pinv = crate::linalg::pinv_relative(&b, B_RANK_TOLERANCE);
    // Two Newton steps: the first lands within rounding, the second removes it.
    let mut at = op.clone();
    for _ in 0..2 {
        let d = drift(plant, &at, null_basis)?;
        at.u -= &b_pinv * d;
    }
    Ok(at.u)
}
