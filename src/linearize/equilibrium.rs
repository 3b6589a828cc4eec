//! The torque that holds the robot at rest at q₀ with the most margin at its ground contacts
//! (`[operating_point] u0 = "equilibrium"`, docs/method.md §3c).
//!
//! At (q₀, v₀, w = 0) the KKT solve is linear in u, so the drift d(u) = Nᵀφ(x₀, u, 0) and
//! every contact's wrench (f, m) are exactly affine in u. The torques that hold x₀ are
//! u = u_mn + Z ξ: u_mn the minimum-norm one ([`scheme::equilibrium_input`]), Z an orthonormal
//! basis of null(B) (the torques the constraints absorb: feet squeezing or spreading the
//! ground). Among them, within the URDF effort limits, the program takes the one whose
//! smallest contact margin t is largest, every margin in newtons:
//!
//! * friction: μ f_n − ‖f_t‖ ≥ t (a second-order cone);
//! * normal force: f_n ≥ t;
//! * a sole's centre of pressure r = (n × m)/f_n: f_n·(distance of r to each edge)/h ≥ t,
//!   h the distance from the sole's centre to its nearest edge (linear in the wrench, and
//!   f_n at the centre); so the smallest of the four is f_n·cop_margin/h, the margin
//!   [`GroundPoint::state`] reports, in newtons;
//! * a sole's torsion: μ f_n ∓ (m·n)/ρ̄ ≥ t. This is the torsion about the held point, not
//!   about the centre of pressure (τ = m·n − (r × f_t)·n is not linear in the wrench): the
//!   two agree when the chosen tangential force vanishes, and the check after the solve
//!   judges the exact one. A foot without a sole whose rows hold a moment along n gives
//!   no torsion at all: m·n = 0 is an equality.
//!
//! A second solve keeps t within 1e-6·m g of the best and takes the smallest ‖u‖ there, so
//! the choice is unique. Both are scaled by the robot's weight m g (margins) and by the
//! torque that moves a contact force by m g (ξ). Then the same two Newton steps as
//! [`scheme::equilibrium_input`] (B⁺ moves u only across null(B), never ξ) and an
//! independent check: the drift at the chosen u by [`scheme::drift`], and every contact
//! read by [`GroundPoint::state`] (through [`RobotPlant::acceleration_and_contacts`]) against
//! what the program predicted.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector, Vector3};
use serde::Serialize;

pub use super::error::MarginKind;
use super::error::{LinearizeError, NoStandingTorque, StandingSolve};
use super::scheme::{self, OperatingPoint, B_RANK_TOLERANCE};
use crate::dynamics::{ConstrainedPlant, ContactState, GroundPoint, RobotPlant};
use crate::spec::{CheckedSpec, InputPoint};

/// Relative drift (of the drift the torque cancels) below which a torque holds x₀.
const HOLDS: f64 = 1e-9;

/// How far below the best margin the second solve may go (relative to m g).
const SECOND_STAGE_SLACK: f64 = 1e-8;

/// How closely the contact states read after the solve must match the program's
/// prediction (relative to m g).
const CHECK_TOLERANCE: f64 = 1e-6;

/// One ground contact's standing forces at a torque, as [`GroundPoint::state`] reads them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StandingForces {
    /// f_n (N).
    pub normal: f64,
    /// ‖f_t‖/f_n (+∞ when f_n ≤ 0).
    pub friction_ratio: f64,
    /// Distance of the centre of pressure from the sole's nearest edge (m, positive inside;
    /// `None` for a point foot).
    pub cop_margin: Option<f64>,
}

impl StandingForces {
    fn of(s: &ContactState) -> StandingForces {
        StandingForces {
            normal: s.normal,
            friction_ratio: s.friction_ratio,
            cop_margin: s.cop_margin,
        }
    }
}

/// One ground contact under the minimum-norm torque and under the chosen one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactChoice {
    /// The constraint's name.
    pub name: String,
    /// μ.
    pub friction: f64,
    pub minimum_norm: StandingForces,
    pub chosen: StandingForces,
}

/// The standing forces before (minimum-norm torque) and after (the chosen one).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StandingChoice {
    /// The rule that gave the holding torque: `equilibrium` (the most margin) or
    /// `minimum_norm`.
    pub chosen: InputPoint,
    /// The smallest contact margin t at the chosen torque (N; see the module).
    pub margin_n: f64,
    /// The same at the minimum-norm torque (N).
    pub minimum_norm_margin_n: f64,
    /// The dimension of the family of holding torques (0: only one holds x₀).
    pub family_dimension: usize,
    /// Every ground contact, in spec order.
    pub contacts: Vec<ContactChoice>,
}

/// The torque that holds x₀, as the spec chooses it.
#[derive(Debug, Clone, PartialEq)]
pub struct Holding {
    /// The holding torque (N·m or N).
    pub u: DVector<f64>,
    /// The minimum-norm holding torque ([`scheme::equilibrium_input`]).
    pub minimum_norm: DVector<f64>,
    /// The standing forces under both (`None` without ground contacts).
    pub standing: Option<StandingChoice>,
}

/// Why no holding torque was chosen (the pipeline turns it into a [`LinearizeError`]
/// pointing at the spec's `u0`, [`Refusal::into_error`]).
#[derive(Debug, Clone)]
pub enum Refusal {
    /// The dynamics failed at x₀.
    Failed(LinearizeError),
    /// No torque within the effort limits holds x₀ with every contact on the floor.
    NoStanding(Box<Shortfall>),
    /// The program did not solve, or its answer did not pass the check.
    Solver(String),
}

impl From<LinearizeError> for Refusal {
    fn from(e: LinearizeError) -> Self {
        Refusal::Failed(e)
    }
}

impl From<crate::dynamics::DynamicsError> for Refusal {
    fn from(e: crate::dynamics::DynamicsError) -> Self {
        Refusal::Failed(e.into())
    }
}

/// No standing torque: what limits it and the lever.
#[derive(Debug, Clone, PartialEq)]
pub struct Shortfall {
    /// The best smallest margin (N; ≤ 0), NaN when the effort limits leave no holding
    /// torque at all.
    pub margin_n: f64,
    pub kind: MarginKind,
    /// The contact (or, for [`MarginKind::Effort`], the actuator) that limits it.
    pub at: String,
    /// What the best torque asks, in one sentence.
    pub reason: String,
    /// The lever.
    pub help: String,
}

impl Refusal {
    /// The error, labelled at the spec's `u0` (or its `[operating_point]`).
    pub fn into_error(self, spec: &CheckedSpec) -> LinearizeError {
        let s = &spec.spec;
        let at = s
            .operating_point
            .u0_span
            .clone()
            .or_else(|| s.key_span("operating_point"))
            .map(miette::SourceSpan::from);
        match self {
            Refusal::Failed(e) => e,
            Refusal::NoStanding(f) => {
                LinearizeError::NoStandingTorque(Box::new(NoStandingTorque {
                    margin_n: f.margin_n,
                    kind: f.kind,
                    limiting: f.at,
                    reason: f.reason,
                    help: f.help,
                    src: s.source.named_source(),
                    at,
                }))
            }
            Refusal::Solver(detail) => LinearizeError::StandingSolve(Box::new(StandingSolve {
                detail,
                src: s.source.named_source(),
                at,
            })),
        }
    }
}

/// The holding torque of `rule` at `op` (its `u` the start of the minimum-norm Newton steps;
/// zero in the pipeline): [`InputPoint::MinimumNorm`] (or `Zero`) gives the minimum-norm
/// torque, [`InputPoint::Equilibrium`] the one with the most contact margin (see the
/// module). Without ground contacts, without a family of holding torques, or when no
/// torque holds x₀ (the actuators cannot), both are the minimum-norm torque, bit for bit.
///
/// # Errors
/// A [`Refusal`]: the dynamics failed, no torque stands, or the program failed.
pub fn holding_torque(
    plant: &RobotPlant<'_>,
    op: &OperatingPoint,
    null_basis: &DMatrix<f64>,
    rule: InputPoint,
) -> Result<Holding, Refusal> {
    let u_mn = scheme::equilibrium_input(plant, op, null_basis)?;
    if plant.contacts.is_empty() {
        return Ok(Holding {
            u: u_mn.clone(),
            minimum_norm: u_mn,
            standing: None,
        });
    }
    let family = Family::at(plant, op, null_basis, &u_mn)?;
    let rows = MarginRows::of(&plant.contacts, &family.axes, 1.0);
    let states_mn = states(plant, op, &u_mn)?;
    let margin_mn = rows.margin(&family.w0);
    let summary = |chosen: InputPoint, margin_n: f64, states: &[ContactState]| StandingChoice {
        chosen,
        margin_n,
        minimum_norm_margin_n: margin_mn,
        family_dimension: family.z.ncols(),
        contacts: plant
            .contacts
            .iter()
            .zip(&states_mn)
            .zip(states)
            .map(|((c, a), b)| ContactChoice {
                name: c.name.clone(),
                friction: c.friction,
                minimum_norm: StandingForces::of(a),
                chosen: StandingForces::of(b),
            })
            .collect(),
    };
    let nothing_to_choose = family.z.ncols() == 0 || !family.holds() || family.moves_nothing();
    if rule != InputPoint::Equilibrium || nothing_to_choose {
        let chosen = if rule == InputPoint::Equilibrium {
            InputPoint::Equilibrium
        } else {
            InputPoint::MinimumNorm
        };
        let standing = summary(chosen, margin_mn, &states_mn);
        return Ok(Holding {
            u: u_mn.clone(),
            minimum_norm: u_mn,
            standing: Some(standing),
        });
    }
    let program = Program::new(plant, &family, &rows);
    let u = program.solve()?;
    let u = family.newton(plant, op, null_basis, u)?;
    let margin = rows.margin(&family.wrench(&u));
    let chosen_states = family.check(plant, op, null_basis, &rows, &u)?;
    Ok(Holding {
        standing: Some(summary(InputPoint::Equilibrium, margin, &chosen_states)),
        u,
        minimum_norm: u_mn,
    })
}

/// The ground contacts' states at (q₀, v₀, u, w = 0).
fn states(
    plant: &RobotPlant<'_>,
    op: &OperatingPoint,
    u: &DVector<f64>,
) -> Result<Vec<ContactState>, Refusal> {
    let w = DVector::zeros(plant.nw());
    Ok(plant.acceleration_and_contacts(&op.q, &op.v, u, &w)?.1)
}

/// The floor's axes of one contact at q₀: normal n and the sole's e_x, e_y.
#[derive(Debug, Clone, Copy)]
struct Axes {
    n: Vector3<f64>,
    ex: Vector3<f64>,
    ey: Vector3<f64>,
}

/// The drift, the stacked contact wrenches and the contacts' axes at one torque.
type Evaluation = (DVector<f64>, DVector<f64>, Vec<Axes>);

/// The affine maps at x₀: drift and stacked contact wrenches (f, m per contact, 6 each)
/// about the minimum-norm torque, and the family's basis.
struct Family {
    /// B = ∂d/∂u (n_r × n_u), exact up to rounding (d is affine in u).
    b: DMatrix<f64>,
    /// An orthonormal basis of null(B) (n_u × k).
    z: DMatrix<f64>,
    /// The stacked wrenches at u_mn (6 n_c) and ∂w/∂u (6 n_c × n_u).
    w0: DVector<f64>,
    w_u: DMatrix<f64>,
    u_mn: DVector<f64>,
    /// ‖d(u_mn)‖ and the drift the torque cancels, ‖d(0)‖ (its scale).
    drift_mn: f64,
    drift_scale: f64,
    axes: Vec<Axes>,
    /// m g (N), or the largest contact force when there is no gravity.
    weight: f64,
}

impl Family {
    fn at(
        plant: &RobotPlant<'_>,
        op: &OperatingPoint,
        null_basis: &DMatrix<f64>,
        u_mn: &DVector<f64>,
    ) -> Result<Family, Refusal> {
        let nu = plant.nu();
        let nc = plant.contacts.len();
        let zero_x = DVector::zeros(2 * plant.nv());
        let w = DVector::zeros(plant.nw());
        let eval = |u: &DVector<f64>| -> Result<Evaluation, Refusal> {
            let d = null_basis.transpose() * scheme::phi(plant, op, &zero_x, u, &w)?;
            let cw = plant.contact_wrenches(&op.q, &op.v, u, &w)?;
            let mut stacked = DVector::zeros(6 * nc);
            let mut axes = Vec::with_capacity(nc);
            for (i, (c, g)) in cw.iter().zip(&plant.contacts).enumerate() {
                stacked.fixed_rows_mut::<3>(6 * i).copy_from(&c.force);
                stacked.fixed_rows_mut::<3>(6 * i + 3).copy_from(&c.moment);
                axes.push(Axes {
                    n: g.normal,
                    ex: c.ex,
                    ey: c.ey,
                });
            }
            Ok((d, stacked, axes))
        };
        let (d0, w0, axes) = eval(u_mn)?;
        // d and w are affine in u: a step of the torques' own size loses nothing to
        // curvature and least to rounding.
        let step = match u_mn.amax() {
            s if s > 0.0 && s.is_finite() => s,
            _ => 1.0,
        };
        let mut b = DMatrix::zeros(d0.len(), nu);
        let mut w_u = DMatrix::zeros(6 * nc, nu);
        for i in 0..nu {
            let mut u = u_mn.clone();
            u[i] += step;
            let (d, wr, _) = eval(&u)?;
            b.set_column(i, &((d - &d0) / step));
            w_u.set_column(i, &((wr - &w0) / step));
        }
        let z = null_space(&b, B_RANK_TOLERANCE);
        let g = plant.gravity.norm() * plant.model.total_mass();
        let weight = if g > 0.0 && g.is_finite() {
            g
        } else {
            (0..nc)
                .map(|i| w0.fixed_rows::<3>(6 * i).norm())
                .fold(0.0, f64::max)
                .max(1.0)
        };
        let drift_scale = (&d0 - &b * u_mn).norm().max(1e-300);
        Ok(Family {
            drift_mn: d0.norm(),
            b,
            z,
            w0,
            w_u,
            u_mn: u_mn.clone(),
            drift_scale,
            axes,
            weight,
        })
    }

    /// Whether the minimum-norm torque holds x₀ (else the actuators cannot, and there is no
    /// family to choose from).
    fn holds(&self) -> bool {
        self.drift_mn <= HOLDS * self.drift_scale
    }

    /// Whether no torque of the family changes any contact force (they are absorbed by
    /// bilateral constraints alone).
    fn moves_nothing(&self) -> bool {
        let m = &self.w_u * &self.z;
        m.amax() <= 1e-12 * self.weight / self.u_mn.amax().max(1.0)
    }

    /// The stacked wrenches at torque `u`.
    fn wrench(&self, u: &DVector<f64>) -> DVector<f64> {
        &self.w0 + &self.w_u * (u - &self.u_mn)
    }

    /// Two Newton steps on the drift: u ← u − B⁺ d(u). B⁺ d is in the row space of B,
    /// orthogonal to null(B), so the steps do not move ξ.
    fn newton(
        &self,
        plant: &RobotPlant<'_>,
        op: &OperatingPoint,
        null_basis: &DMatrix<f64>,
        u: DVector<f64>,
    ) -> Result<DVector<f64>, Refusal> {
        let b_pinv = crate::linalg::pinv_relative(&self.b, B_RANK_TOLERANCE);
        let mut at = op.clone();
        at.u = u;
        for _ in 0..2 {
            let d = scheme::drift(plant, &at, null_basis)?;
            at.u -= &b_pinv * d;
        }
        Ok(at.u)
    }

    /// The independent check of the chosen torque: it holds x₀ (drift by
    /// [`scheme::drift`]) and every contact, read by [`GroundPoint::state`], has the forces
    /// the program predicted and stands. Returns the states.
    fn check(
        &self,
        plant: &RobotPlant<'_>,
        op: &OperatingPoint,
        null_basis: &DMatrix<f64>,
        rows: &MarginRows,
        u: &DVector<f64>,
    ) -> Result<Vec<ContactState>, Refusal> {
        let mut at = op.clone();
        at.u = u.clone();
        let d = scheme::drift(plant, &at, null_basis)?.norm();
        if d.is_nan() || d > HOLDS * self.drift_scale {
            return Err(Refusal::Solver(format!(
                "the chosen torque does not hold x₀: ‖Nᵀφ(x₀, u, 0)‖ = {d:.3e} (of {:.3e} it cancels)",
                self.drift_scale
            )));
        }
        let st = states(plant, op, u)?;
        let w = self.wrench(u);
        let tol = CHECK_TOLERANCE * self.weight;
        for (i, (s, c)) in st.iter().zip(&plant.contacts).enumerate() {
            let a = &self.axes[i];
            let f = w.fixed_rows::<3>(6 * i).into_owned();
            let fnorm = a.n.dot(&f);
            let ft = (f - a.n * fnorm).norm();
            let mut bad = (s.normal - fnorm).abs() > tol || (s.tangential - ft).abs() > tol;
            if let (Some(sole), Some(m)) = (c.sole, s.cop_margin) {
                // the program's centre-of-pressure rows in newtons, against the state's
                let h = inradius(&sole);
                let predicted = rows.contact_min(i, MarginKind::CentreOfPressure, &w);
                bad |= (fnorm * m / h - predicted).abs() > tol;
            }
            if bad {
                return Err(Refusal::Solver(format!(
                    "the contact state of `{}` at the chosen torque (f_n {:.6} N, |f_t| {:.6} N) is not the \
                     program's (f_n {fnorm:.6} N, |f_t| {ft:.6} N)",
                    c.name, s.normal, s.tangential
                )));
            }
            if let Some(v) = s.violation {
                return Err(Refusal::Solver(format!(
                    "at the chosen torque `{}` would {} (margin by the program {:.3e} N)",
                    c.name,
                    match v {
                        crate::dynamics::ViolationKind::LiftOff => "lift off",
                        crate::dynamics::ViolationKind::Slip =>
                            "slip (the exact torsion about the centre of pressure)",
                        crate::dynamics::ViolationKind::Tip => "tip",
                    },
                    rows.margin(&w)
                )));
            }
        }
        Ok(st)
    }
}

/// An orthonormal basis of null(b): the right singular vectors whose singular value is at
/// most `rel`·σ_max (all of them for b = 0).
fn null_space(b: &DMatrix<f64>, rel: f64) -> DMatrix<f64> {
    let nu = b.ncols();
    let Some(svd) = crate::linalg::jacobi_svd(b) else {
        return DMatrix::zeros(nu, 0);
    };
    let cut = rel * svd.sigma.max();
    let cols: Vec<usize> = (0..nu).filter(|&k| svd.sigma[k] <= cut).collect();
    DMatrix::from_fn(nu, cols.len(), |i, j| svd.v[(i, cols[j])])
}

/// The distance from a sole's centre to its nearest edge (m).
fn inradius(s: &crate::spec::Sole) -> f64 {
    0.5 * (s.x[1] - s.x[0]).min(s.y[1] - s.y[0])
}

/// One margin row: value = coef · (f, m) of its contact (N), ≥ t.
#[derive(Debug, Clone, Copy)]
struct Row {
    contact: usize,
    kind: MarginKind,
    coef: [f64; 6],
}

/// Every contact's margins as functionals of its wrench: linear rows, one friction cone
/// (μ n·f − t ≥ ‖(e_x·f, e_y·f)‖), and the equalities of a sole-less foot's torsion.
struct MarginRows {
    rows: Vec<Row>,
    /// Per contact: (μ n, e_x, e_y) on f.
    cones: Vec<[Vector3<f64>; 3]>,
    /// (contact, n) on m: m·n = 0.
    zero: Vec<(usize, Vector3<f64>)>,
}

fn six(f: Vector3<f64>, m: Vector3<f64>) -> [f64; 6] {
    [f[0], f[1], f[2], m[0], m[1], m[2]]
}

impl MarginRows {
    /// The rows of `contacts` (with their floor axes at q₀), friction coefficients scaled
    /// by `friction_scale` (1: as the spec gives them).
    fn of(contacts: &[GroundPoint], axes: &[Axes], friction_scale: f64) -> MarginRows {
        let mut rows = Vec::new();
        let mut cones = Vec::new();
        let mut zero = Vec::new();
        let o = Vector3::zeros();
        for (i, (c, a)) in contacts.iter().zip(axes).enumerate() {
            let (n, mu) = (a.n, c.friction * friction_scale);
            cones.push([n * mu, a.ex, a.ey]);
            let mut push = |kind, f, m| {
                rows.push(Row {
                    contact: i,
                    kind,
                    coef: six(f, m),
                })
            };
            push(MarginKind::Normal, n, o);
            match c.sole {
                Some(s) => {
                    let h = inradius(&s);
                    // c·e = (n × m)·e = m·(e × n)
                    let (ax, ay) = (a.ex.cross(&n), a.ey.cross(&n));
                    let cop = MarginKind::CentreOfPressure;
                    push(cop, n * (s.x[1] / h), -ax / h);
                    push(cop, n * (-s.x[0] / h), ax / h);
                    push(cop, n * (s.y[1] / h), -ay / h);
                    push(cop, n * (-s.y[0] / h), ay / h);
                    let rho = c.torsion_radius;
                    if rho > 0.0 {
                        push(MarginKind::Torsion, n * mu, -n / rho);
                        push(MarginKind::Torsion, n * mu, n / rho);
                    }
                }
                None => {
                    if c.moment_rows.iter().any(Option::is_some) {
                        zero.push((i, n));
                    }
                }
            }
        }
        MarginRows { rows, cones, zero }
    }

    fn value(r: &Row, w: &DVector<f64>) -> f64 {
        (0..6).map(|k| r.coef[k] * w[6 * r.contact + k]).sum()
    }

    fn cone_value(&self, i: usize, w: &DVector<f64>) -> f64 {
        let f = w.fixed_rows::<3>(6 * i).into_owned();
        let [head, ex, ey] = &self.cones[i];
        head.dot(&f) - ex.dot(&f).hypot(ey.dot(&f))
    }

    /// Every margin at the stacked wrench `w`: (contact, kind, value in N), each contact's
    /// friction first.
    fn values(&self, w: &DVector<f64>) -> Vec<(usize, MarginKind, f64)> {
        let mut out = Vec::new();
        for i in 0..self.cones.len() {
            out.push((i, MarginKind::Friction, self.cone_value(i, w)));
            for r in self.rows.iter().filter(|r| r.contact == i) {
                out.push((i, r.kind, Self::value(r, w)));
            }
        }
        out
    }

    /// The smallest margin (N).
    fn margin(&self, w: &DVector<f64>) -> f64 {
        self.values(w)
            .iter()
            .map(|v| v.2)
            .fold(f64::INFINITY, f64::min)
    }

    /// The smallest margin of one kind at one contact (N; +∞ when it has none).
    fn contact_min(&self, i: usize, kind: MarginKind, w: &DVector<f64>) -> f64 {
        self.values(w)
            .iter()
            .filter(|v| v.0 == i && v.1 == kind)
            .map(|v| v.2)
            .fold(f64::INFINITY, f64::min)
    }
}

/// An affine expression of the solver's variables x = (ξ̂, t̂): g + G x.
#[derive(Debug, Clone)]
struct Affine {
    g: f64,
    coef: Vec<f64>,
}

/// The conic program in the scaled variables ξ = s_u ξ̂, t = m g · t̂.
struct Program<'a> {
    plant: &'a RobotPlant<'a>,
    family: &'a Family,
    rows: &'a MarginRows,
    contact_names: Vec<String>,
    actuator_names: Vec<String>,
    /// Torque per unit of ξ̂ (N·m).
    s_u: f64,
    /// (w(ξ̂) − w0)/(m g) = `w_xi` ξ̂ (6 n_c × k).
    w_xi: DMatrix<f64>,
    limits: Vec<f64>,
}

/// Which constraints a solve includes.
#[derive(Clone, Copy, PartialEq)]
enum Stage {
    /// max t̂.
    Best { effort: bool },
    /// min ‖u‖² with t̂ ≥ the given bound.
    Smallest { t_min: f64 },
    /// min s with |u_i| ≤ s·limit_i (when no holding torque is within the limits).
    EffortRatio,
}

impl<'a> Program<'a> {
    fn new(plant: &'a RobotPlant<'a>, family: &'a Family, rows: &'a MarginRows) -> Program<'a> {
        let wz = &family.w_u * &family.z;
        let nc = plant.contacts.len();
        // the largest contact force a unit ξ moves (N per N·m)
        let per_unit = (0..wz.ncols())
            .map(|j| {
                (0..nc)
                    .map(|i| wz.fixed_view::<3, 1>(6 * i, j).norm_squared())
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(0.0, f64::max);
        let s_u = family.weight / per_unit;
        Program {
            plant,
            family,
            rows,
            contact_names: plant.contacts.iter().map(|c| c.name.clone()).collect(),
            actuator_names: plant
                .actuated
                .iter()
                .map(|&v| plant.model.coordinate_names()[v].clone())
                .collect(),
            s_u,
            w_xi: wz * (s_u / family.weight),
            limits: plant.effort_limits.clone(),
        }
    }

    fn k(&self) -> usize {
        self.family.z.ncols()
    }

    /// The torque at ξ̂.
    fn torque(&self, xi: &[f64]) -> DVector<f64> {
        &self.family.u_mn + &self.family.z * DVector::from_column_slice(xi) * self.s_u
    }

    /// coef·w(ξ̂)/(m g) − t_coef·t̂ over x = (ξ̂, t̂).
    fn row(&self, contact: usize, coef: &[f64; 6], t_coef: f64) -> Affine {
        let k = self.k();
        let w0 = &self.family.w0;
        let g = (0..6).map(|c| coef[c] * w0[6 * contact + c]).sum::<f64>() / self.family.weight;
        let mut v = vec![0.0; k + 1];
        for (j, x) in v.iter_mut().take(k).enumerate() {
            *x = (0..6)
                .map(|c| coef[c] * self.w_xi[(6 * contact + c, j)])
                .sum();
        }
        v[k] = -t_coef;
        Affine { g, coef: v }
    }

    /// The effort rows (L ∓ u_i)/L ≥ 0 of the finite limits, or with `ratio` the rows
    /// s ∓ u_i/L ≥ 0 (s in the place of t̂).
    fn effort_rows(&self, ratio: bool) -> Vec<Affine> {
        let k = self.k();
        let mut out = Vec::new();
        for (i, &l) in self.limits.iter().enumerate() {
            if !(l.is_finite() && l > 0.0) {
                continue;
            }
            for sign in [1.0, -1.0] {
                let mut v = vec![0.0; k + 1];
                for (j, x) in v.iter_mut().take(k).enumerate() {
                    *x = -sign * self.s_u * self.family.z[(i, j)] / l;
                }
                let g = if ratio {
                    v[k] = 1.0;
                    -sign * self.family.u_mn[i] / l
                } else {
                    1.0 - sign * self.family.u_mn[i] / l
                };
                out.push(Affine { g, coef: v });
            }
        }
        out
    }

    /// Solves one stage: the status and x = (ξ̂, t̂).
    fn run(&self, stage: Stage) -> Result<(SolverStatus, Vec<f64>), String> {
        let k = self.k();
        let n = k + 1;
        let rows = self.rows;
        let mut zero = Vec::new();
        for &(i, nrm) in &rows.zero {
            zero.push(self.row(i, &six(Vector3::zeros(), nrm), 0.0));
        }
        let mut nonneg = Vec::new();
        let mut socs: Vec<[Affine; 3]> = Vec::new();
        let margins = stage != Stage::EffortRatio;
        if margins {
            for r in &rows.rows {
                nonneg.push(self.row(r.contact, &r.coef, 1.0));
            }
            for (i, [head, ex, ey]) in rows.cones.iter().enumerate() {
                let o = Vector3::zeros();
                socs.push([
                    self.row(i, &six(*head, o), 1.0),
                    self.row(i, &six(*ex, o), 0.0),
                    self.row(i, &six(*ey, o), 0.0),
                ]);
            }
            // t̂ ≤ 1: the margin counted up to the robot's weight (feet wedged between
            // floors of different normals could squeeze without bound)
            let mut cap = vec![0.0; n];
            cap[k] = -1.0;
            nonneg.push(Affine { g: 1.0, coef: cap });
        }
        match stage {
            Stage::Best { effort } => {
                if effort {
                    nonneg.extend(self.effort_rows(false));
                }
            }
            Stage::Smallest { t_min } => {
                nonneg.extend(self.effort_rows(false));
                let mut v = vec![0.0; n];
                v[k] = 1.0;
                nonneg.push(Affine { g: -t_min, coef: v });
            }
            Stage::EffortRatio => nonneg.extend(self.effort_rows(true)),
        }
        // objective
        let mut q = vec![0.0; n];
        let mut p_diag = vec![0.0; n];
        match stage {
            Stage::Best { .. } => q[k] = -1.0,
            Stage::EffortRatio => q[k] = 1.0,
            Stage::Smallest { .. } => {
                // ½‖u/s_u‖² = ½‖ξ̂‖² + (Zᵀu_mn/s_u)·ξ̂ + const (Z orthonormal)
                let zu = self.family.z.transpose() * &self.family.u_mn / self.s_u;
                for j in 0..k {
                    p_diag[j] = 1.0;
                    q[j] = zu[j];
                }
            }
        }
        let mut cones = Vec::new();
        let mut all: Vec<&Affine> = Vec::new();
        if !zero.is_empty() {
            cones.push(SupportedConeT::ZeroConeT(zero.len()));
            all.extend(&zero);
        }
        if !nonneg.is_empty() {
            cones.push(SupportedConeT::NonnegativeConeT(nonneg.len()));
            all.extend(&nonneg);
        }
        for s in &socs {
            cones.push(SupportedConeT::SecondOrderConeT(3));
            all.extend(s.iter());
        }
        // A x + s = b, s ∈ K with s = g + G x: A = −G, b = g.
        let m = all.len();
        let b: Vec<f64> = all.iter().map(|a| a.g).collect();
        let dense = DMatrix::from_fn(m, n, |i, j| -all[i].coef[j]);
        if b.iter()
            .chain(dense.iter())
            .chain(&q)
            .any(|x| !x.is_finite())
        {
            return Err("the program's data is not finite".into());
        }
        let a = csc(&dense);
        let p = csc(&DMatrix::from_diagonal(&DVector::from_vec(p_diag)));
        let settings = DefaultSettingsBuilder::default()
            .verbose(std::env::var("HINFGEN_VERBOSE").is_ok())
            .max_iter(200)
            .tol_gap_abs(1e-10)
            .tol_gap_rel(1e-10)
            .tol_feas(1e-10)
            .max_threads(1)
            .build()
            .map_err(|e| format!("settings: {e:?}"))?;
        let mut solver =
            DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| format!("{e:?}"))?;
        solver.solve();
        Ok((solver.solution.status, solver.solution.x.clone()))
    }

    /// Both stages: the chosen torque, or why there is none.
    fn solve(&self) -> Result<DVector<f64>, Refusal> {
        let k = self.k();
        let (status, x) = self
            .run(Stage::Best { effort: true })
            .map_err(|e| Refusal::Solver(format!("the margin program: {e}")))?;
        match status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Err(self.beyond_the_limits());
            }
            s => {
                return Err(Refusal::Solver(format!(
                    "the margin program stopped with status {s:?}"
                )))
            }
        }
        let best = self.margin_at(&x[..k]);
        if best.is_nan() || best <= 0.0 {
            return Err(self.short(&x[..k], best));
        }
        let t_min = best / self.family.weight
            - SECOND_STAGE_SLACK * (best / self.family.weight).abs().max(1.0);
        let (status, x2) = self
            .run(Stage::Smallest { t_min })
            .map_err(|e| Refusal::Solver(format!("the smallest-torque program: {e}")))?;
        match status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(self.torque(&x2[..k])),
            s => Err(Refusal::Solver(format!(
                "the smallest-torque program stopped with status {s:?} (the best margin was {best:.6} N)"
            ))),
        }
    }

    /// The smallest margin (N) at ξ̂.
    fn margin_at(&self, xi: &[f64]) -> f64 {
        self.rows.margin(&self.family.wrench(&self.torque(xi)))
    }

    /// No holding torque is within the effort limits: the one nearest them.
    fn beyond_the_limits(&self) -> Refusal {
        let k = self.k();
        let nearest = match self.run(Stage::EffortRatio) {
            Ok((SolverStatus::Solved | SolverStatus::AlmostSolved, x)) => self.torque(&x[..k]),
            _ => self.family.u_mn.clone(),
        };
        if let Some((i, ratio, ties)) = self.worst_effort(&nearest) {
            if ratio > 1.0 {
                let name = &self.actuator_names[i];
                let others = match ties {
                    0 => String::new(),
                    1 => " (and one other actuator as far)".to_string(),
                    t => format!(" (and {t} other actuators as far)"),
                };
                return Refusal::NoStanding(Box::new(Shortfall {
                    margin_n: f64::NAN,
                    kind: MarginKind::Effort,
                    at: name.clone(),
                    reason: format!(
                        "every torque that holds q₀ exceeds the URDF effort limits: the nearest asks `{name}` for {} N·m (or N), {}× its limit {}{others}",
                        num(nearest[i]),
                        num(ratio),
                        num(self.limits[i])
                    ),
                    help: effort_help(name),
                }));
            }
        }
        // not the limits: a sole-less foot whose rows hold a moment along the normal
        let at = self
            .rows
            .zero
            .first()
            .map_or_else(String::new, |(i, _)| self.contact_names[*i].clone());
        Refusal::NoStanding(Box::new(Shortfall {
            margin_n: f64::NAN,
            kind: MarginKind::Torsion,
            at: at.clone(),
            reason: format!(
                "no torque that holds q₀ leaves the torsion of `{at}` (a foot without a sole, which gives none) at zero"
            ),
            help: format!(
                "give `{at}` its `sole`, or leave its rotation about the normal out of `axes`"
            ),
        }))
    }

    /// The actuator furthest beyond (or nearest) its limit at `u`: the first of those
    /// within 1e-6 of the largest |u_i|/limit_i, that ratio, and how many others tie.
    fn worst_effort(&self, u: &DVector<f64>) -> Option<(usize, f64, usize)> {
        let ratios: Vec<(usize, f64)> = self
            .limits
            .iter()
            .enumerate()
            .filter(|(_, l)| l.is_finite() && **l > 0.0)
            .map(|(i, l)| (i, u[i].abs() / l))
            .collect();
        let max = ratios.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max);
        let tied: Vec<usize> = ratios
            .iter()
            .filter(|r| r.1 >= max * (1.0 - 1e-6))
            .map(|r| r.0)
            .collect();
        tied.first().map(|&i| (i, max, tied.len() - 1))
    }

    /// This program with every friction coefficient scaled by `scale`.
    fn scaled_friction<'b>(&self, rows: &'b MarginRows) -> Program<'b>
    where
        'a: 'b,
    {
        Program {
            plant: self.plant,
            family: self.family,
            rows,
            contact_names: self.contact_names.clone(),
            actuator_names: self.actuator_names.clone(),
            s_u: self.s_u,
            w_xi: self.w_xi.clone(),
            limits: self.limits.clone(),
        }
    }

    /// The smallest factor on every friction coefficient that lets a torque stand (by
    /// bisection on the margin program, to 0.1 %), if one up to 1000 does.
    fn friction_needed(&self) -> Option<f64> {
        let k = self.k();
        let stands = |scale: f64| -> bool {
            let rows = MarginRows::of(&self.plant.contacts, &self.family.axes, scale);
            let p = self.scaled_friction(&rows);
            match p.run(Stage::Best { effort: true }) {
                Ok((SolverStatus::Solved | SolverStatus::AlmostSolved, x)) => {
                    p.margin_at(&x[..k]) > 0.0
                }
                _ => false,
            }
        };
        let (mut lo, mut hi) = (1.0, 2.0);
        while !stands(hi) {
            (lo, hi) = (hi, 2.0 * hi);
            if hi > 1e3 {
                return None;
            }
        }
        while hi - lo > 1e-3 * lo {
            let mid = 0.5 * (lo + hi);
            if stands(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(hi)
    }

    /// The best margin `best` ≤ 0 at ξ̂: what limits it and the lever.
    fn short(&self, xi: &[f64], best: f64) -> Refusal {
        let k = self.k();
        let u = self.torque(xi);
        let weight = self.family.weight;
        // without the effort limits, would a torque stand? then they are the lever
        let has_limits = self.limits.iter().any(|l| l.is_finite() && *l > 0.0);
        if has_limits {
            if let Ok((SolverStatus::Solved | SolverStatus::AlmostSolved, x)) =
                self.run(Stage::Best { effort: false })
            {
                let free = self.margin_at(&x[..k]);
                if free > CHECK_TOLERANCE * weight {
                    if let Some((i, ratio, _)) = self.worst_effort(&u) {
                        let name = &self.actuator_names[i];
                        return Refusal::NoStanding(Box::new(Shortfall {
                            margin_n: best,
                            kind: MarginKind::Effort,
                            at: name.clone(),
                            reason: format!(
                                "within the URDF effort limits the best torque leaves a contact margin of {} N, without them it would be {} N: `{name}` is at {} % of its limit {}",
                                num(best),
                                num(free),
                                num(100.0 * ratio),
                                num(self.limits[i])
                            ),
                            help: effort_help(name),
                        }));
                    }
                }
            }
        }
        // the first way the floor fails at the best torque, in the order the contact
        // states judge it: a foot that pulls, then a centre of pressure off its sole, then
        // a slip, then a twist
        let w = self.family.wrench(&u);
        let nc = self.contact_names.len();
        let normal = |i: usize| self.family.axes[i].n.dot(&w.fixed_rows::<3>(6 * i));
        // the first contact within rounding of the smallest (the best torque often puts
        // several at the same margin)
        let worst = |kind: MarginKind, value: &dyn Fn(usize) -> f64| {
            let values: Vec<f64> = (0..nc).map(value).collect();
            let min = values.iter().copied().fold(f64::INFINITY, f64::min);
            (min <= CHECK_TOLERANCE * weight)
                .then(|| {
                    values
                        .iter()
                        .position(|v| *v <= min + CHECK_TOLERANCE * weight)
                })
                .flatten()
                .map(|i| (i, kind, values[i]))
        };
        let found = worst(MarginKind::Normal, &normal)
            .or_else(|| {
                worst(MarginKind::CentreOfPressure, &|i| {
                    self.rows.contact_min(i, MarginKind::CentreOfPressure, &w)
                })
            })
            .or_else(|| worst(MarginKind::Friction, &|i| self.rows.cone_value(i, &w)))
            .or_else(|| {
                worst(MarginKind::Torsion, &|i| {
                    self.rows.contact_min(i, MarginKind::Torsion, &w)
                })
            });
        let (ci, kind, _) = found.unwrap_or((0, MarginKind::Friction, best));
        let name = &self.contact_names[ci];
        let a = &self.family.axes[ci];
        let f = w.fixed_rows::<3>(6 * ci).into_owned();
        let fnorm = a.n.dot(&f);
        let mu = self.plant.contacts[ci].friction;
        let (reason, help) = match kind {
            MarginKind::Friction => {
                let raise = match self.friction_needed() {
                    Some(s) => {
                        let mus: Vec<f64> = self.plant.contacts.iter().map(|c| c.friction).collect();
                        if mus.iter().all(|m| *m == mus[0]) {
                            format!("raise `friction` to at least {}", num(s * mus[0]))
                        } else {
                            format!("raise every contact's `friction` by a factor of at least {}", num(s))
                        }
                    }
                    None => "raise `friction`".to_string(),
                };
                (
                    format!(
                        "even the torque with the most margin asks `{name}` for |f_t|/f_n = {} where μ = {} (margin {} N)",
                        num((f - a.n * fnorm).norm() / fnorm),
                        num(mu),
                        num(best)
                    ),
                    format!(
                        "{raise}, or move q₀ so the feet push more nearly straight down (change [operating_point] q)"
                    ),
                )
            }
            MarginKind::Normal => (
                format!(
                    "even the torque with the most margin leaves `{name}` with a normal force of {} N: it would pull on the floor",
                    num(fnorm)
                ),
                format!(
                    "move q₀ so the centre of mass is over the feet (change [operating_point] q), or make `{name}` `contact = \"bilateral\"` if it really can pull"
                ),
            ),
            MarginKind::CentreOfPressure => (
                format!(
                    "even the torque with the most margin puts the centre of pressure of `{name}` {} mm outside its sole (margin {} N)",
                    num(-1e3 * self.rows.contact_min(ci, kind, &w) * self.plant.contacts[ci].sole.map_or(f64::NAN, |s| inradius(&s)) / fnorm),
                    num(best)
                ),
                "move q₀ so the centre of mass is over the feet (change [operating_point] q), or give the sole its real size (`sole`)".to_string(),
            ),
            MarginKind::Torsion | MarginKind::Effort => (
                format!(
                    "even the torque with the most margin twists `{name}` beyond what friction holds on its sole (margin {} N)",
                    num(best)
                ),
                "raise `friction`, or give the sole its real size (`sole`)".to_string(),
            ),
        };
        Refusal::NoStanding(Box::new(Shortfall {
            margin_n: best,
            kind,
            at: name.clone(),
            reason,
            help,
        }))
    }
}

/// `x` to four significant digits, trailing zeros dropped (`0.229`, `76.52`, `-9.171`).
fn num(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 12) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The lever of an effort limit.
fn effort_help(name: &str) -> String {
    format!(
        "raise the effort limit of `{name}` in the URDF (<limit effort=\"…\">), or move q₀ so holding it takes less torque (change [operating_point] q)"
    )
}

/// A dense matrix as Clarabel's compressed columns (exact zeros left out).
fn csc(m: &DMatrix<f64>) -> CscMatrix<f64> {
    let (rows, cols) = m.shape();
    let mut colptr = Vec::with_capacity(cols + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..cols {
        for i in 0..rows {
            let x = m[(i, j)];
            if x != 0.0 {
                rowval.push(i);
                nzval.push(x);
            }
        }
        colptr.push(nzval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

/// The holding torque of a state the stored design alone gives (the gate of `hinfgen
/// simulate`): with u₀ = 0 (a `u0 = "zero"` design), the torque `u0 = "equilibrium"` would
/// have chosen (the minimum-norm one when none stands); otherwise the design's own u₀,
/// refined by the minimum-norm Newton steps (which leave its ξ alone).
///
/// # Errors
/// When the dynamics fail at x₀.
pub fn rest_torque(
    plant: &RobotPlant<'_>,
    op: &OperatingPoint,
    null_basis: &DMatrix<f64>,
) -> Result<DVector<f64>, LinearizeError> {
    if op.u.iter().all(|u| *u == 0.0) {
        match holding_torque(plant, op, null_basis, InputPoint::Equilibrium) {
            Ok(h) => return Ok(h.u),
            Err(Refusal::Failed(e)) => return Err(e),
            Err(_) => {}
        }
    }
    scheme::equilibrium_input(plant, op, null_basis)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::Sole;
    use nalgebra::Matrix3;

    fn foot(sole: Option<Sole>) -> GroundPoint {
        crate::dynamics::contact::test_point(sole)
    }

    fn flat() -> Axes {
        Axes {
            n: Vector3::z(),
            ex: Vector3::x(),
            ey: Vector3::y(),
        }
    }

    /// The program's margins of a sole, linear in the wrench, are what the contact state
    /// reports: f_n·cop_margin/h for the centre of pressure, μ f_n − |f_t| for friction
    /// (torsion about the held point equals the state's when f_t = 0).
    #[test]
    fn the_margin_rows_read_what_the_contact_state_reads() {
        let sole = Sole {
            x: [-0.05, 0.07],
            y: [-0.02, 0.03],
        };
        let g = foot(Some(sole));
        let rows = MarginRows::of(std::slice::from_ref(&g), &[flat()], 1.0);
        let h = inradius(&sole);
        assert_eq!(h, 0.025);
        for lambda in [
            [0.0, 0.0, 10.0, 0.1, 0.3, 0.0],
            [1.0, -2.0, 20.0, -0.2, 0.1, 0.05],
            [0.0, 0.0, 8.0, 0.0, -0.3, -0.01],
        ] {
            let st = g.state(&lambda, &Matrix3::identity());
            let w = DVector::from_column_slice(&lambda);
            let cop = rows.contact_min(0, MarginKind::CentreOfPressure, &w);
            assert!(
                (cop - st.normal * st.cop_margin.unwrap() / h).abs() < 1e-12,
                "{cop} {st:?}"
            );
            let fr = rows.cone_value(0, &w);
            assert!((fr - (0.5 * st.normal - st.tangential)).abs() < 1e-12);
            assert_eq!(rows.contact_min(0, MarginKind::Normal, &w), st.normal);
            if lambda[0] == 0.0 && lambda[1] == 0.0 {
                let t = rows.contact_min(0, MarginKind::Torsion, &w);
                let exact = 0.5 * st.normal - st.torsion.abs() / g.torsion_radius;
                assert!((t - exact).abs() < 1e-12, "{t} {exact}");
            }
        }
        // the centre of pressure r = n × m / f_n = (−m_y, m_x)/f_n at the sole's centre
        // (0.01, 0.005): the margin is f_n
        let w = DVector::from_column_slice(&[0.0, 0.0, 10.0, 0.05, -0.1, 0.0]);
        assert!((rows.contact_min(0, MarginKind::CentreOfPressure, &w) - 10.0).abs() < 1e-12);
    }

    /// A point foot has a friction cone and a normal row only; a sole-less foot holding a
    /// moment gives no torsion (an equality).
    #[test]
    fn point_feet_and_sole_less_welds() {
        let mut g = foot(None);
        g.moment_rows = [None; 3];
        let rows = MarginRows::of(std::slice::from_ref(&g), &[flat()], 2.0);
        assert_eq!(rows.rows.len(), 1);
        assert!(rows.zero.is_empty());
        let w = DVector::from_column_slice(&[3.0, 4.0, 20.0, 0.0, 0.0, 0.0]);
        // μ scaled by 2: 1.0·20 − 5
        assert_eq!(rows.margin(&w), 15.0);
        let welded = foot(None);
        let rows = MarginRows::of(std::slice::from_ref(&welded), &[flat()], 1.0);
        assert_eq!(rows.zero.len(), 1);
    }

    #[test]
    fn null_space_is_orthonormal_and_annihilated() {
        // rank 2 in ℝ⁴, the third row a combination and a 1e-9 perturbation below the cut
        let b = DMatrix::from_row_slice(
            3,
            4,
            &[
                1.0,
                2.0,
                0.0,
                1.0,
                0.0,
                1.0,
                1.0,
                0.0,
                1.0,
                3.0,
                1.0,
                1.0 + 1e-9,
            ],
        );
        let z = null_space(&b, 1e-7);
        assert_eq!(z.ncols(), 2);
        assert!((z.transpose() * &z - DMatrix::identity(2, 2)).amax() < 1e-12);
        assert!((&b * &z).amax() < 1e-8);
        assert_eq!(null_space(&DMatrix::zeros(2, 3), 1e-7).ncols(), 3);
        assert_eq!(null_space(&DMatrix::identity(3, 3), 1e-7).ncols(), 0);
    }

    #[test]
    fn dense_to_compressed_columns() {
        let m = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 2.0, 0.0, 3.0, 4.0]);
        let c = csc(&m);
        assert_eq!((c.m, c.n), (2, 3));
        assert_eq!(c.colptr, vec![0, 1, 2, 4]);
        assert_eq!(c.rowval, vec![0, 1, 0, 1]);
        assert_eq!(c.nzval, vec![1.0, 3.0, 2.0, 4.0]);
    }

    #[test]
    fn margin_kinds_are_their_serde_names() {
        crate::names::assert_serde_names!(
            MarginKind,
            [
                "friction",
                "normal",
                "centre_of_pressure",
                "torsion",
                "effort"
            ]
        );
    }

    #[test]
    fn numbers_in_messages() {
        assert_eq!(num(0.20387), "0.2039");
        assert_eq!(num(76.518), "76.52");
        assert_eq!(num(-9.17104), "-9.171");
        assert_eq!(num(2.0), "2");
        assert_eq!(num(1000.0), "1000");
        assert_eq!(num(f64::NAN), "NaN");
    }
}
