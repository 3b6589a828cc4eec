//! The linearization of a robot at its operating point: manifold check (or projection),
//! decomposition, u₀, the projected matrices, sensors and outputs, structural checks.

use crate::lever::Lever;
use crate::model::JointKind;
use nalgebra::{DMatrix, DVector};

use super::decompose::{check_user_basis, decompose, Decomposition, StaticModel};
use super::error::{LinearizeError, LoadUnit, NothingToControl, OffManifold, OutputBlind};
use super::findings::{
    Checks, ContactShift, Direction, RemovedFamily, SensorFix, StaticDirection, UncontrollableMode,
    UndetectableMode,
};
use super::scheme::{self, Method, OperatingPoint};
use crate::analysis;
use crate::analysis::LinearModel;
use crate::dynamics::{self, ConstrainedPlant, RobotPlant, Workspace};
use crate::linalg::pinv;
use crate::model::Model;
use crate::spec::{ActiveOutput, Block, CheckedSpec, InputPoint, ResolvedMeasurement};

/// Result of linearizing a robot.
#[derive(Debug, Clone)]
pub struct Linearization {
    pub method: Method,
    pub static_model: StaticModel,
    /// Names of the state x = (δq, v) entries: `q.<coord>` then `v.<coord>`.
    pub state_names: Vec<String>,
    pub input_names: Vec<String>,
    pub disturbance_names: Vec<String>,
    pub sensor_names: Vec<String>,
    pub constraint_rows: Vec<String>,
    pub q0: DVector<f64>,
    pub v0: DVector<f64>,
    pub u0: DVector<f64>,
    /// The torque that holds the robot at x₀ (N·m or N, [`super::equilibrium`]): u₀ itself
    /// with the spec's u0 = "equilibrium" (the most contact margin) or "minimum_norm";
    /// with u0 = "zero", the holding torque "equilibrium" would choose, which the design
    /// does not supply (the gate names u_eq − u₀ when the robot falls).
    pub u_eq: DVector<f64>,
    /// The minimum-norm holding torque ([`scheme::equilibrium_input`]), whatever u₀ is.
    pub u_minimum_norm: DVector<f64>,
    /// The ground contacts' standing forces under the minimum-norm torque and under u_eq,
    /// with the smallest margin of each (`None` without ground contacts).
    pub standing: Option<super::equilibrium::StandingChoice>,
    /// Nᵀφ(x₀, u₀, 0), what the linear model drops.
    pub drift: DVector<f64>,
    pub decomposition: Decomposition,
    /// N actually used (the default or the user's, re-orthonormalized).
    pub null_basis: DMatrix<f64>,
    /// R actually used, after reduction: the physical part of each static state (zero
    /// columns for a static state that is purely a load).
    pub static_basis: DMatrix<f64>,
    /// Names of the constant loads the spec declares (`[loads]`, `[[load]]`), in order;
    /// empty by default.
    pub load_names: Vec<String>,
    /// Λ (n_d × n_ρ): the load part of each static state, in the units of the loads
    /// (N·m or N per unit of ρ); 0 × n_ρ without loads.
    pub load_basis: DMatrix<f64>,
    /// C in physical coordinates (n_y × 2n_v).
    pub c_physical: DMatrix<f64>,
    pub model: LinearModel,
    pub k_rho: DMatrix<f64>,
    /// ‖(I − BB⁺)A_ρ‖.
    pub k_rho_residual: f64,
    /// (‖h(q₀)‖, ‖J q̇₀‖) at the point used.
    pub manifold_residual: (f64, f64),
    /// How far `--project` moved q₀ (‖δq‖), if it did.
    pub projected_by: Option<f64>,
    pub checks: Checks,
    /// The model before the invisible equilibrium families were removed (when any were):
    /// what the paper's method works on, with its own checks (docs/method.md §7's diagnosis).
    pub unreduced: Option<Unreduced>,
    /// Each ground contact's force quantities at the operating point and their Jacobians
    /// (empty without ground contacts).
    pub contact_forces: Vec<super::contact_forces::ContactForces>,
    /// Names of the z rows `[output] contact` appended (after the effort rows), e.g.
    /// `FL.normal` or `FL.friction2`; empty without.
    pub contact_output_rows: Vec<String>,
    /// The constraints at a singular posture at q₀: their joints cannot move the held
    /// point along every held axis (a straight leg), as "`FL` (FL_HAA, FL_HFE, FL_KFE)".
    pub singular_postures: Vec<String>,
    pub warnings: Vec<String>,
}

/// The linear model before reduction.
#[derive(Debug, Clone)]
pub struct Unreduced {
    pub model: LinearModel,
    /// R before reduction.
    pub static_basis: DMatrix<f64>,
    pub k_rho: DMatrix<f64>,
    pub checks: Checks,
}

/// Options beyond the spec.
#[derive(Debug, Clone, Default)]
pub struct LinearizeOptions {
    /// Overrides the spec's method.
    pub method: Option<Method>,
    /// Overrides the spec's static model.
    pub static_model: Option<StaticModel>,
    /// Move q₀ onto the manifold first.
    pub project: bool,
}

/// Tolerance on ‖h(q₀)‖ and ‖J q̇₀‖ (m, or rad for joint rows).
pub(crate) const MANIFOLD_TOLERANCE: f64 = 1e-8;

/// Gauss–Newton on h with joint limits: q ← clamp(q ⊕ (−J⁺h)). Returns the new q and how
/// far it is from q₀, ‖q ⊖ q₀‖ (the distance actually moved: steps undone by a joint limit
/// or by a later step do not count).
pub(crate) fn project_onto_manifold<P: ConstrainedPlant>(
    plant: &P,
    model: &Model,
    q0: &DVector<f64>,
) -> Result<(DVector<f64>, f64), LinearizeError> {
    let mut q = q0.clone();
    for it in 0..50 {
        let h = plant.constraint(&q);
        if h.norm() < 1e-13 {
            let moved = crate::dynamics::difference(model, q0, &q)
                .map(|d| d.norm())
                .unwrap_or(f64::NAN);
            return Ok((q, moved));
        }
        if it == 49 || !h.iter().all(|x| x.is_finite()) {
            return Err(LinearizeError::Projection(h.norm(), it));
        }
        let j = plant.constraint_jacobian(&q);
        let step = -(pinv(&j) * h);
        q = plant.integrate(&q, &step);
        for joint in &model.joints {
            if joint.kind.nq() == 1 {
                let i = joint.idx_q;
                if let Some(lo) = joint.limits.lower {
                    q[i] = q[i].max(lo);
                }
                if let Some(hi) = joint.limits.upper {
                    q[i] = q[i].min(hi);
                }
            }
        }
    }
    Err(LinearizeError::Projection(f64::NAN, 50))
}

/// Builds the matrix of a `Block` (n_z × cols).
fn block(b: &Block, rows: usize, cols: usize, what: &str) -> Result<DMatrix<f64>, LinearizeError> {
    Ok(match b {
        Block::Ones => DMatrix::from_element(rows, cols, 1.0),
        Block::Zero => DMatrix::zeros(rows, cols),
        Block::Matrix(m) => {
            if m.len() != rows || m.iter().any(|r| r.len() != cols) {
                return Err(LinearizeError::Output(format!(
                    "{what} must be {rows}×{cols} here, got {}×{}",
                    m.len(),
                    m.first().map_or(0, Vec::len)
                )));
            }
            DMatrix::from_fn(rows, cols, |i, j| m[i][j])
        }
    })
}

/// Linearizes the robot described by `model` + `spec`.
pub fn linearize(
    model: &Model,
    spec: &CheckedSpec,
    opts: &LinearizeOptions,
) -> Result<Linearization, LinearizeError> {
    let lin = &spec.spec.linearization;
    let method = opts.method.unwrap_or(lin.method);
    let static_model = opts.static_model.unwrap_or(lin.static_states);
    let nv = model.nv;
    let mut q0 = DVector::from_vec(spec.q0.clone());
    let v0 = DVector::from_vec(spec.v0.clone());
    let mut warnings = Vec::new();
    let g = nalgebra::Vector3::from(spec.spec.gravity).norm();
    if g > crate::spec::IMPLAUSIBLE_GRAVITY {
        warnings.push(format!(
            "gravity has magnitude {g:.3e} m/s² (Earth's is 9.81; spec units are SI): check `gravity`"
        ));
    }

    let plant = RobotPlant::new(model, spec, &q0)?;
    let mut projected_by = None;
    let residual = |q: &DVector<f64>| {
        let h = plant.constraint(q);
        let jv = plant.constraint_jacobian(q) * &v0;
        (h, jv)
    };
    let (h, jv) = residual(&q0);
    if h.norm() > MANIFOLD_TOLERANCE || jv.norm() > MANIFOLD_TOLERANCE {
        if opts.project && jv.norm() <= MANIFOLD_TOLERANCE {
            let (q, moved) = project_onto_manifold(&plant, model, &q0)?;
            q0 = q;
            projected_by = Some(moved);
        } else {
            let (i, _) = h
                .iter()
                .chain(jv.iter())
                .enumerate()
                .fold(
                    (0, 0.0),
                    |b, (i, x)| if x.abs() > b.1 { (i, x.abs()) } else { b },
                );
            let m = plant.row_names.len();
            let (row, worst) = if i < m {
                (i, format!("h[{}] = {:.3e}", plant.row_names[i], h[i]))
            } else {
                (
                    i - m,
                    format!("(J q̇)[{}] = {:.3e}", plant.row_names[i - m], jv[i - m]),
                )
            };
            let help = if i >= m {
                format!(
                    "the operating velocity v₀ moves the held points: give [operating_point] a `v` with J v₀ = 0 \
                     (none, for a robot at rest); {} moves q₀ only",
                    Lever::Project
                )
            } else if opts.project {
                "the projection could not be used (J q̇₀ ≠ 0)".to_string()
            } else {
                format!(
                    "fix q₀ in [operating_point] so the constraint holds there, or use {} to move q₀ onto \
                     the manifold (Gauss–Newton, joint limits kept; the projected q₀ is printed)",
                    Lever::Project
                )
            };
            // The constraint a row belongs to: rows are `<constraint>.<axis>` or `<constraint>`.
            let row_name = &plant.row_names[row];
            let at = spec
                .spec
                .constraints
                .iter()
                .find(|c| row_of(row_name, c.name.as_str()))
                .map(|c| miette::SourceSpan::from(c.span.clone()));
            return Err(LinearizeError::OffManifold(Box::new(OffManifold {
                h: h.norm(),
                jv: jv.norm(),
                tol: MANIFOLD_TOLERANCE,
                worst,
                help,
                src: spec.spec.source.named_source(),
                at,
            })));
        }
    }
    let (h, jv) = residual(&q0);

    // J and J_v = ∂(J v₀)/∂q (central differences; exactly zero at v₀ = 0).
    let j = plant.constraint_jacobian(&q0);
    let mut j_v = DMatrix::zeros(j.nrows(), nv);
    if v0.norm() > 0.0 {
        let step = 1e-6;
        for k in 0..nv {
            let mut d = DVector::zeros(nv);
            d[k] = step;
            let plus = plant.constraint_jacobian(&plant.integrate(&q0, &d)) * &v0;
            let minus = plant.constraint_jacobian(&plant.integrate(&q0, &(-&d))) * &v0;
            j_v.set_column(k, &((plus - minus) / (2.0 * step)));
        }
    }
    let decomposition = decompose(&j, &j_v, static_model, lin.rank_tolerance);
    if decomposition.null_basis.ncols() == 0 {
        let floating = model.joints.iter().any(|jt| {
            matches!(
                jt.kind,
                crate::model::JointKind::Floating | crate::model::JointKind::Planar { .. }
            )
        });
        let help = if floating {
            "hold fewer axes (`axes` of the [[constraint]] entries) or lock fewer joints, so that some motion remains"
                .to_string()
        } else {
            format!(
                "the URDF has no floating joint, so its root link `{0}` is welded to the world, as written; a legged \
                 robot needs a floating base: write `base = \"floating\"` in the spec (a free-flyer root joint \
                 `root_joint` between the world and `{0}`, as Pinocchio adds), otherwise hold fewer axes or lock \
                 fewer joints",
                model
                    .bodies
                    .iter()
                    .find(|b| b.parent_joint.is_none())
                    .map_or("?", |b| b.name.as_str())
            )
        };
        let (holders, labels, idle) =
            responsible_constraints(model, spec, &j, &plant.row_names, floating);
        // a constraint that holds nothing is not the cause, but it is not needed either
        let help = match idle.as_slice() {
            [] => help,
            names => format!(
                "{help} ({} holds nothing and can go: the URDF fixes that link already)",
                names.join(", ")
            ),
        };
        return Err(LinearizeError::NothingToControl(Box::new(
            NothingToControl {
                robot: model.name.clone(),
                nv,
                rows: j.nrows(),
                rank: decomposition.rank_j,
                holders,
                help,
                src: spec.spec.source.named_source(),
                labels,
            },
        )));
    }
    degenerate_constraint_warnings(&j, &plant.row_names, decomposition.rank_j, &mut warnings);
    let user = |rows: &Vec<Vec<f64>>| -> Result<DMatrix<f64>, LinearizeError> {
        let c = rows.first().map_or(0, Vec::len);
        if rows.iter().any(|x| x.len() != c) {
            return Err(LinearizeError::Basis("rows of different lengths".into()));
        }
        Ok(DMatrix::from_fn(rows.len(), c, |i, k| rows[i][k]))
    };
    // Printed bases carry few digits: accept them at that precision, then restore them
    // exactly onto their subspace.
    const USER_BASIS_TOLERANCE: f64 = 5e-4;
    let n_default = &decomposition.null_basis;
    let null_basis = match &lin.basis {
        Some(rows) => {
            let p = n_default * n_default.transpose();
            check_user_basis(&p, &user(rows)?, n_default.ncols(), USER_BASIS_TOLERANCE)
                .map_err(LinearizeError::Basis)?
        }
        None => n_default.clone(),
    };
    let r_default = &decomposition.static_basis;
    let static_basis = match &lin.static_basis {
        Some(rows) => {
            let p = r_default * r_default.transpose();
            check_user_basis(&p, &user(rows)?, r_default.ncols(), USER_BASIS_TOLERANCE)
                .map_err(|e| LinearizeError::Basis(format!("(static_basis) {e}")))?
        }
        None => r_default.clone(),
    };

    let mut op = OperatingPoint {
        q: q0.clone(),
        v: v0.clone(),
        u: DVector::zeros(plant.nu()),
    };
    // The holding torque: the spec's rule; with u0 = "zero", the one "equilibrium" would
    // choose (the gate names what is missing), the minimum-norm one when none stands.
    let rule = spec.spec.operating_point.u0;
    let choose = match rule {
        InputPoint::Zero => InputPoint::Equilibrium,
        r => r,
    };
    let holding = match super::equilibrium::holding_torque(&plant, &op, &null_basis, choose) {
        Ok(h) => h,
        Err(super::equilibrium::Refusal::Failed(e)) => return Err(e),
        Err(refusal) if rule != InputPoint::Zero => return Err(refusal.into_error(spec)),
        Err(_) => {
            super::equilibrium::holding_torque(&plant, &op, &null_basis, InputPoint::MinimumNorm)
                .map_err(|r| r.into_error(spec))?
        }
    };
    let u_eq = holding.u.clone();
    if rule != InputPoint::Zero {
        op.u = u_eq.clone();
    }
    let drift = scheme::drift(&plant, &op, &null_basis)?;
    if drift.norm() > 1e-6 {
        warnings.push(format!(
            "the operating point is not an equilibrium: ‖Nᵀφ(x₀, u₀, 0)‖ = {:.3e} is dropped by the linear model{}",
            drift.norm(),
            if spec.spec.operating_point.u0 == InputPoint::Zero {
                " (u0 = \"zero\"; \"equilibrium\" computes the holding torque)"
            } else {
                " (the actuators cannot hold this posture)"
            }
        ));
    }
    let projected = match method {
        Method::Exact => super::exact::project_robot(&plant, &op, &null_basis, &static_basis)?,
        _ => scheme::project(&plant, &op, &null_basis, &static_basis, method)?,
    };

    // The loads' response Nᵀ∂φ/∂d, taken exactly as D₁ is (same scheme, same steps).
    let n_d = spec.loads.len();
    let unit = spec.spec.loads.unit;
    if n_d > 0 {
        check_load_unit(model, spec, &q0, &u_eq)?;
    }
    let a_d = if n_d == 0 {
        DMatrix::zeros(null_basis.ncols(), 0)
    } else {
        let loads = RobotPlant::for_loads(model, spec, &q0)?;
        match method {
            Method::Exact => {
                super::exact::project_robot(&loads, &op, &null_basis, &static_basis)?.d1
            }
            _ => scheme::project(&loads, &op, &null_basis, &static_basis, method)?.d1,
        }
    } * unit;

    // Sensors C (n_y × 2nv) in physical coordinates.
    let mut ws = Workspace::new(model)?;
    ws.forward_kinematics_velocity(model, &q0, &v0)?;
    let ny = spec.sensors.len();
    let mut c_physical = DMatrix::zeros(ny, 2 * nv);
    let mut d2 = DMatrix::zeros(ny, plant.nw());
    for (i, s) in spec.sensors.iter().enumerate() {
        match &s.measurement {
            ResolvedMeasurement::Linear(terms) => {
                for t in terms {
                    c_physical[(i, t.state_index(nv))] += t.coefficient;
                }
            }
            ResolvedMeasurement::Orientation { frame, axis } => {
                let ja = ws.frame_jacobian_angular(model, *frame)?;
                for k in 0..nv {
                    c_physical[(i, k)] = ja[(axis.index(), k)];
                }
            }
            ResolvedMeasurement::AngularRate { frame, axis } => {
                let ja = ws.frame_jacobian_angular(model, *frame)?;
                for k in 0..nv {
                    c_physical[(i, nv + k)] = ja[(axis.index(), k)];
                }
                // ∂(J_ω v₀)/∂q when the operating point moves.
                if v0.norm() > 0.0 {
                    let step = 1e-6;
                    for k in 0..nv {
                        let mut d = DVector::zeros(nv);
                        d[k] = step;
                        let f = |q: &DVector<f64>| -> Result<f64, LinearizeError> {
                            let ja = dynamics::frame_jacobian_angular(model, q, *frame)?;
                            Ok((ja * &v0)[axis.index()])
                        };
                        let plus = f(&plant.integrate(&q0, &d))?;
                        let minus = f(&plant.integrate(&q0, &(-&d)))?;
                        c_physical[(i, k)] = (plus - minus) / (2.0 * step);
                    }
                }
            }
        }
        for (k, v) in s.noise.iter().enumerate().take(plant.nw()) {
            d2[(i, k)] = *v;
        }
    }

    let n_r = null_basis.ncols();
    // The static states are the constraint offsets R followed by the loads: ρ = (ρ_R, d).
    let static_ext = super::loads::extend_static(&static_basis, n_d, unit);
    let n_rho = static_ext.ncols();
    let n = n_r + n_rho;
    let e = super::loads::extended_e(&null_basis, &static_ext);

    let out = &spec.spec.output;
    let nz = out.rows();
    let c1 = match &out.c1 {
        ActiveOutput::Block(b) => block(b, nz, n_r, "C1")?,
        ActiveOutput::Weights(_) => {
            let rows = spec.output_weights.as_ref().map_or(&[][..], |w| &w[..]);
            let mut wm = DMatrix::zeros(rows.len(), 2 * nv);
            for (i, r) in rows.iter().enumerate() {
                for t in r {
                    wm[(i, t.state_index(nv))] += t.coefficient;
                }
            }
            wm * &null_basis
        }
    };
    let c2 = block(&out.c2, nz, n, "C2")?;
    let d3 = block(&out.d3, nz, plant.nw(), "D3")?;
    let (c1, c2, d3, d12) = effort_rows(c1, c2, d3, &spec.output_effort);
    // The ground contacts' forces at (q₀, v₀, u₀): the contact rows of z, and what the
    // certified contact margin is measured on.
    let contact_forces = super::contact_forces::contact_forces(&plant, &q0, &v0, &op.u)?;
    let (contact_output_rows, c1, c2, d3, d12) = if spec.output_contact.iter().any(|&w| w != 0.0) {
        let super::contact_forces::ContactRows {
            names,
            on_state: g_x,
            on_input: g_u,
            on_push: g_w,
            warnings: row_warnings,
        } = super::contact_forces::contact_rows(&contact_forces, &spec.output_contact);
        warnings.extend(row_warnings);
        let (nz, k) = (c1.nrows(), names.len());
        let grow = |m: DMatrix<f64>, rows: DMatrix<f64>| {
            let mut m = m.resize_vertically(nz + k, 0.0);
            m.view_mut((nz, 0), (k, rows.ncols())).copy_from(&rows);
            m
        };
        let c2_cols = c2.ncols();
        (
            names,
            grow(c1, g_x * &null_basis),
            grow(c2, DMatrix::zeros(k, c2_cols)),
            grow(d3, g_w),
            grow(d12, g_u),
        )
    } else {
        (Vec::new(), c1, c2, d3, d12)
    };
    let linear = LinearModel {
        a_r: projected.a_r,
        a_rho: super::loads::append_columns(&projected.a_rho, &a_d),
        b: projected.b,
        d1: projected.d1,
        ce: &c_physical * e.rows(0, 2 * nv),
        d2,
        c1,
        c2,
        d3,
        d12,
        k_rho_null: None,
    };
    blind_output(&linear, model, spec, &null_basis)?;
    degenerate_signal_warnings(&linear, &c_physical, spec, &mut warnings);
    // Remove the equilibrium families the sensors cannot see (see `reduce`).
    let mut removed = Vec::new();
    let mut unreduced = None;
    let load_names: Vec<String> = spec.loads.iter().map(|l| l.name.clone()).collect();
    let names_ext = super::loads::extended_names(&state_names(model), &load_names);
    let (linear, static_ext) = match super::reduce::reduce(&linear) {
        Some((reduced, red)) => {
            let e_full = e.clone();
            unreduced = Some(Unreduced {
                checks: structural_checks(
                    &linear,
                    &e_full,
                    &names_ext,
                    &j,
                    &plant.row_names,
                    method,
                ),
                model: linear.clone(),
                static_basis: static_ext.rows(0, 2 * nv).into_owned(),
                k_rho: linear.k_rho(),
            });
            let phys = &e_full * &red.family;
            for x in canonical_directions(&phys) {
                if n_d > 0 {
                    let classified =
                        super::loads::classify(&linear, &e_full, &names_ext, &x, &c_physical);
                    if let Some((load, why)) = classified {
                        warnings.push(why.warning(&load));
                    }
                }
                removed.push(RemovedFamily {
                    direction: Direction::new(&x, &names_ext),
                    shift: ContactShift::new(
                        &j,
                        &super::loads::physical_part(&x, 2 * nv),
                        &plant.row_names,
                    ),
                    residuals: red.residuals,
                });
            }
            let r = &static_ext * &red.kept;
            (reduced, r)
        }
        None => (linear, static_ext),
    };
    // K_ρ's free part in null(B), chosen for the feet (see `internal_forces`).
    let mut linear = linear;
    linear.k_rho_null = super::internal_forces::null_space_k_rho(&linear, &contact_forces, &op.u);
    let e = super::loads::extended_e(&null_basis, &static_ext);
    let static_basis = static_ext.rows(0, 2 * nv).into_owned();
    let load_basis = static_ext.rows(2 * nv, n_d).into_owned();
    let k_rho = linear.k_rho();
    let k_rho_residual = linear.k_rho_residual();
    if k_rho_residual > linear.rho_cancellation_bound() {
        warnings.push(format!(
            "K_ρ cannot cancel the static states: ‖(I − BB⁺)A_ρ‖ = {k_rho_residual:.3e}"
        ));
    }
    let state_names = state_names(model);
    let mut checks = structural_checks(&linear, &e, &names_ext, &j, &plant.row_names, method);
    checks.removed = removed;
    Ok(Linearization {
        method,
        static_model,
        state_names,
        input_names: spec
            .actuated
            .iter()
            .map(|&i| model.coordinate_names()[i].clone())
            .collect(),
        disturbance_names: spec
            .spec
            .disturbances
            .iter()
            .map(|d| d.name.as_str().to_string())
            .collect(),
        sensor_names: spec
            .spec
            .sensors
            .iter()
            .map(|s| s.name.as_str().to_string())
            .collect(),
        constraint_rows: plant.row_names.clone(),
        q0,
        v0,
        u0: op.u,
        u_eq,
        u_minimum_norm: holding.minimum_norm,
        standing: holding.standing,
        drift,
        decomposition,
        null_basis,
        static_basis,
        load_names,
        load_basis,
        c_physical,
        model: linear,
        k_rho,
        k_rho_residual,
        manifold_residual: (h.norm(), jv.norm()),
        projected_by,
        checks,
        unreduced,
        contact_forces,
        contact_output_rows,
        singular_postures: singular_postures(model, spec, &j, &plant.row_names),
        warnings,
    })
}

/// The constraints whose own joints (the columns of their rows outside the free-flyer
/// root) lose rank at q₀: a straight leg cannot move its foot along itself, so the feet's
/// forces along the leg are reached by no torque (σ_min/σ_max below 1e-6 of those rows).
fn singular_postures(
    model: &Model,
    spec: &CheckedSpec,
    j: &DMatrix<f64>,
    row_names: &[String],
) -> Vec<String> {
    let names = model.tangent_names();
    let joint_cols: Vec<usize> = (0..model.nv)
        .filter(|&k| !names[k].starts_with(crate::model::ROOT_JOINT))
        .collect();
    let mut out = Vec::new();
    for c in &spec.spec.constraints {
        let n = c.name.as_str();
        let rows: Vec<usize> = (0..row_names.len())
            .filter(|&i| row_of(&row_names[i], n))
            .collect();
        let sub = j.select_rows(rows.iter()).select_columns(joint_cols.iter());
        let scale = sub.amax();
        let cols: Vec<usize> = (0..sub.ncols())
            .filter(|&k| sub.column(k).amax() > 1e-9 * scale)
            .collect();
        if rows.is_empty() || scale == 0.0 || cols.len() < rows.len() {
            continue;
        }
        let Some(svd) = crate::linalg::jacobi_svd(&sub.select_columns(cols.iter())) else {
            continue;
        };
        let (hi, lo) = (svd.sigma.max(), svd.sigma.min());
        if svd.sigma.len() >= rows.len() && lo <= 1e-6 * hi {
            let joints: Vec<&str> = cols
                .iter()
                .map(|&k| names[joint_cols[k]].as_str())
                .collect();
            out.push(format!("`{n}` ({})", joints.join(", ")));
        }
    }
    out
}

/// For n_r = 0: each `[[constraint]]` with what its rows hold (their rank among the n_v
/// degrees of freedom), as one sentence and as a label on its table. A constraint whose rows
/// are zero holds nothing: its link is already fixed to the world (a fixed base's root).
fn responsible_constraints(
    model: &Model,
    spec: &CheckedSpec,
    j: &DMatrix<f64>,
    row_names: &[String],
    floating: bool,
) -> (String, Vec<miette::LabeledSpan>, Vec<String>) {
    let scale = j.amax().max(1.0);
    let mut said = Vec::new();
    let mut idle = Vec::new();
    let mut labels = Vec::new();
    for c in &spec.spec.constraints {
        let n = c.name.as_str();
        let rows: Vec<usize> = (0..row_names.len())
            .filter(|&i| row_of(&row_names[i], n))
            .collect();
        if rows.is_empty() {
            continue;
        }
        let sub = j.select_rows(rows.iter());
        let rank = super::decompose::constraint_rank(&sub, Some(1e-9 * scale));
        let text = if rank == 0 {
            idle.push(format!("`{n}`"));
            let why = if floating {
                "its link does not move relative to the world"
            } else {
                "its link is already fixed to the world (the URDF's root, no floating joint)"
            };
            format!(
                "`{n}` holds nothing new: {why}, so its {} rows are zero",
                rows.len()
            )
        } else if rank == model.nv {
            format!(
                "`{n}` alone holds every degree of freedom ({rank} of {}): it fixes its link, and with it {}",
                model.nv,
                if floating { "the whole robot" } else { "every joint between that link and the fixed root" }
            )
        } else {
            format!("`{n}` holds {rank} of the {} degrees of freedom", model.nv)
        };
        labels.push(miette::LabeledSpan::new_with_span(
            Some(text.clone()),
            c.span.clone(),
        ));
        said.push(text);
    }
    let holders = if said.is_empty() {
        String::new()
    } else {
        format!(": {}", said.join("; "))
    };
    (holders, labels, idle)
}

/// How far `[loads] unit` may be from the torque scale of the robot (either way): a
/// load state's column of A_ρ is `unit` times a load's response, which competes with the
/// motors' columns of B (per N·m) and with the holding torques; three decades either side
/// keep it within the rank tolerance of the checks (the shipped specs are within 15×).
pub(crate) const LOAD_UNIT_DECADES: f64 = 3.0;

/// A load unit far off the robot's torque scale makes the load's column vanish (the load
/// looks like an equilibrium nobody sees and is removed) or swamp the rest (the checks
/// find everything else negligible and call the model undetectable).
fn check_load_unit(
    model: &Model,
    spec: &CheckedSpec,
    q0: &DVector<f64>,
    u_eq: &DVector<f64>,
) -> Result<(), LinearizeError> {
    let unit = spec.spec.loads.unit;
    let names = model.coordinate_names();
    // the torque scale: the largest holding torque at q₀ or gravity's stiffness (whichever
    // is larger: a balanced posture, an upright pendulum, holds nothing yet its gravity
    // column of A is m·g·l), else the largest effort limit of a motor
    let holding = spec
        .actuated
        .iter()
        .zip(u_eq.iter())
        .map(|(&i, u)| {
            (
                u.abs(),
                format!("the largest holding torque at q₀, `{}`", names[i]),
            )
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .into_iter()
        .chain(gravity_stiffness(model, spec, q0))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .filter(|(t, _)| *t > 0.0 && t.is_finite());
    let effort = || {
        spec.actuated
            .iter()
            .filter_map(|&i| {
                Some((
                    model.effort_limit(i)?,
                    format!("the effort limit of `{}`", names[i]),
                ))
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))
    };
    let Some((scale, what)) = holding.or_else(effort) else {
        return Ok(());
    };
    let k = 10f64.powf(LOAD_UNIT_DECADES);
    let (lo, hi) = (scale / k, scale * k);
    if (lo..=hi).contains(&unit) {
        return Ok(());
    }
    let ratio = unit / scale;
    let effect = if unit < lo {
        "vanishes next to the motors' (the checks take the load for an equilibrium no sensor \
         sees and drop it, or the solver loses it in round-off)"
    } else {
        "swamps the rest of the model (the checks then find the sensors negligible and call the \
         model undetectable)"
    };
    let round = 10f64.powf(scale.log10().round());
    Err(LinearizeError::LoadUnit(Box::new(LoadUnit {
        unit,
        reason: format!(
            "one unit of a load's static state is {unit:e} N·m (or N){}, {ratio:.1e} times the torque \
             scale {scale:.4} N·m ({what}); beyond 10^±{LOAD_UNIT_DECADES} of it the load's column of A_ρ {effect}",
            if spec.spec.loads.unit_span.is_none() { " (unwritten: the default)" } else { "" }
        ),
        help: format!(
            "set [loads] unit between {lo:.3e} and {hi:.3e} (10^±{LOAD_UNIT_DECADES} × {scale:.4} N·m), \
             about the size of the load expected, e.g. unit = {round}"
        ),
        src: spec.spec.source.named_source(),
        at: spec
            .spec
            .loads
            .unit_span
            .clone()
            .map(miette::SourceSpan::from),
    })))
}

/// The largest diagonal entry of gravity's stiffness ∂g/∂q over the motors of one-axis
/// joints, times one radian (or metre): the torque gravity adds per unit of motion, which
/// is what a load's column of A competes with where nothing is held. Central differences
/// (gravity is smooth); `None` when no motor drives a one-axis joint.
fn gravity_stiffness(
    model: &Model,
    spec: &CheckedSpec,
    q0: &DVector<f64>,
) -> Option<(f64, String)> {
    let gravity = nalgebra::Vector3::from(spec.spec.gravity);
    let mut ws = Workspace::new(model).ok()?;
    let h = 1e-6;
    // (stiffness, coordinate) of the stiffest motor; the message is written once, for it
    let mut best: Option<(f64, usize)> = None;
    for &i in &spec.actuated {
        let Some(joint) = model.joints.iter().find(|j| {
            j.idx_v == i
                && matches!(
                    j.kind,
                    JointKind::Revolute { .. } | JointKind::Prismatic { .. }
                )
        }) else {
            continue;
        };
        let mut at = |d: f64| {
            let mut q = q0.clone();
            q[joint.idx_q] += d;
            ws.gravity_torque(model, &q, &gravity).ok().map(|g| g[i])
        };
        let (Some(plus), Some(minus)) = (at(h), at(-h)) else {
            continue;
        };
        let k = ((plus - minus) / (2.0 * h)).abs();
        if k.is_finite() && best.is_none_or(|b| k > b.0) {
            best = Some((k, i));
        }
    }
    let names = model.coordinate_names();
    best.map(|(k, i)| {
        (
            k,
            format!("gravity's stiffness at q₀ on `{}`, per rad or m", names[i]),
        )
    })
}

/// z must see the active state: with C₁ = 0 (including the contact rows) the bound γ is
/// one on the effort or the estimation error alone and says nothing of where the robot is
/// (z ≡ 0 even gives γ → 0, which the solver cannot reproduce).
fn blind_output(
    linear: &LinearModel,
    model: &Model,
    spec: &CheckedSpec,
    null_basis: &DMatrix<f64>,
) -> Result<(), LinearizeError> {
    let out = &spec.spec.output;
    // Relative to the weights written, so weights on coordinates the constraints hold
    // (projected to round-off) count as none.
    let written = match &out.c1 {
        ActiveOutput::Weights(w) => w
            .iter()
            .flatten()
            .map(|t| t.coefficient.abs())
            .fold(0.0, f64::max),
        ActiveOutput::Block(Block::Matrix(m)) => {
            m.iter().flatten().map(|x| x.abs()).fold(0.0, f64::max)
        }
        ActiveOutput::Block(_) => 1.0,
    };
    if linear.c1.amax() > 1e-9 * written.max(1.0) {
        return Ok(());
    }
    let cause = match &out.c1 {
        ActiveOutput::Block(Block::Zero) => "C1 = \"zero\"".to_string(),
        ActiveOutput::Weights(_) if written == 0.0 => "every weight is 0".to_string(),
        ActiveOutput::Weights(_) => {
            "its weights are on coordinates the constraints hold still".to_string()
        }
        _ => "C₁ N = 0".to_string(),
    };
    let rest = match (linear.d12.amax() > 0.0, linear.c2.amax() > 0.0) {
        (true, true) => "only the effort and estimation-error rows are left",
        (true, false) => "only the effort rows are left",
        (false, true) => "only the estimation-error rows (C2) are left",
        (false, false) => "z is identically zero",
    };
    // the example weight: on a coordinate written, or a motor's, or the one moving most
    let names = state_names(model);
    let moves = |i: usize| null_basis.row(i).amax() > 1e-9;
    let written_moving = spec
        .output_weights
        .iter()
        .flatten()
        .flatten()
        .map(|t| t.state_index(model.nv))
        .find(|&i| moves(i));
    let example = written_moving
        .or_else(|| spec.actuated.iter().copied().find(|&i| moves(i)))
        .or_else(|| {
            (0..model.nv).max_by(|&a, &b| {
                null_basis
                    .row(a)
                    .amax()
                    .total_cmp(&null_basis.row(b).amax())
            })
        })
        .map_or("q.<joint>", |i| names[i].as_str());
    Err(LinearizeError::OutputBlind(Box::new(OutputBlind {
        cause: format!("{cause}: {rest}"),
        help: format!(
            "give [output] a non-zero weight on a coordinate that moves, e.g. `weights = [{{ \"{example}\" = 100 }}]`"
        ),
        src: spec.spec.source.named_source(),
        at: spec
            .spec
            .key_span("output")
            .or_else(|| (!out.span.is_empty()).then(|| out.span.clone()))
            .map(miette::SourceSpan::from),
    })))
}

/// Constraint rows that hold nothing (a link already fixed to the world) and rows that
/// repeat others (rank J below the row count), named.
fn degenerate_constraint_warnings(
    j: &DMatrix<f64>,
    rows: &[String],
    rank: usize,
    warnings: &mut Vec<String>,
) {
    let scale = j.amax().max(1.0);
    let empty: Vec<&str> = (0..j.nrows())
        .filter(|&i| j.row(i).amax() <= 1e-12 * scale)
        .filter_map(|i| rows.get(i).map(String::as_str))
        .collect();
    if !empty.is_empty() {
        warnings.push(format!(
            "constraint row(s) {} hold nothing: their Jacobian is zero at q₀ (a link fixed to the world \
             already, e.g. a pin on the root link); remove them from the spec",
            empty.join(", ")
        ));
    }
    if rank + empty.len() < j.nrows() {
        warnings.push(format!(
            "the {} constraint rows ({}) have rank {rank}: {} of them repeat others (redundant constraints; \
             the KKT solve tolerates them, but the spec says more than the mechanism does)",
            j.nrows(),
            rows.join(", "),
            j.nrows() - rank - empty.len()
        ));
    }
}

/// Disturbances the constraints absorb (their column of D₁ vanishes), sensors that
/// measure nothing, and sensors that repeat another, named.
fn degenerate_signal_warnings(
    m: &LinearModel,
    c_physical: &DMatrix<f64>,
    spec: &CheckedSpec,
    warnings: &mut Vec<String>,
) {
    let scale = m.a_r.amax().max(m.b.amax()).max(1.0);
    for (k, d) in spec.spec.disturbances.iter().enumerate() {
        if k < m.d1.ncols() && m.d1.column(k).amax() <= 1e-9 * scale {
            warnings.push(format!(
                "disturbance `{}` does not reach the active states (‖D₁ e_{}‖ = {:.1e}): the constraints \
                 absorb it (a force on a held link?), so the bound says nothing about it",
                d.name.as_str(),
                k + 1,
                m.d1.column(k).norm()
            ));
        }
    }
    let names: Vec<&str> = spec.spec.sensors.iter().map(|s| s.name.as_str()).collect();
    for i in 0..c_physical.nrows() {
        let ri = c_physical.row(i);
        let ni = ri.norm();
        if ni <= 1e-12 {
            warnings.push(format!(
                "sensor `{}` measures nothing at the operating point (its row of C is zero)",
                names.get(i).copied().unwrap_or("?")
            ));
            continue;
        }
        for k in 0..i {
            let rk = c_physical.row(k);
            let nk = rk.norm();
            if nk > 1e-12 && (ri.dot(&rk).abs() - ni * nk).abs() <= 1e-12 * ni * nk {
                warnings.push(format!(
                    "sensor `{}` measures the same direction as sensor `{}` (parallel rows of C): it adds \
                     no information beyond its noise",
                    names.get(i).copied().unwrap_or("?"),
                    names.get(k).copied().unwrap_or("?")
                ));
                break;
            }
        }
    }
}

/// `q.<direction>` for every tangent direction ([`Model::tangent_names`]), then
/// `v.<coord>` for every velocity coordinate.
pub fn state_names(model: &Model) -> Vec<String> {
    let t = model.tangent_names();
    let c = model.coordinate_names();
    t.iter()
        .map(|n| format!("q.{n}"))
        .chain(c.iter().map(|n| format!("v.{n}")))
        .collect()
}

/// An orthonormal basis of the column space of `d` (orthonormal columns), made canonical
/// by pivoted Gram–Schmidt on its projector so that it depends only on the subspace: a
/// 2-D family reads "q.base_x" and "q.base_z", not two arbitrary mixtures.
pub(crate) fn canonical_directions(d: &DMatrix<f64>) -> Vec<DVector<f64>> {
    let q = super::decompose::orthonormalize(d);
    let k = q.ncols();
    let basis = super::decompose::pivoted_basis(&(&q * q.transpose()), k);
    (0..basis.ncols())
        .map(|c| basis.column(c).into_owned())
        .collect()
}

/// The relative rank tolerance of the PBH tests: the derivatives' own error level, so a
/// direction the exact model cannot see is not declared visible because of difference
/// noise (the paper's one-sided steps leave O(1e-4) where exact derivatives are zero).
pub fn pbh_rank_tolerance(method: Method) -> f64 {
    match method {
        Method::Paper => 1e-5,
        Method::Central => 1e-8,
        Method::Exact => 1e-10,
    }
}

/// PBH tests: eigenvalues with Re λ ≥ −1e-9·max(1, ‖A‖₁) are tested, with the relative
/// rank tolerance of [`pbh_rank_tolerance`]. Undetectable
/// directions are named physically, with the sensors that would see them.
pub(crate) fn structural_checks(
    m: &LinearModel,
    e: &DMatrix<f64>,
    names: &[String],
    j: &DMatrix<f64>,
    rows: &[String],
    method: Method,
) -> Checks {
    let opts = analysis::PbhOptions {
        rank_tol: pbh_rank_tolerance(method),
        ..Default::default()
    };
    let stab = analysis::stabilizability(&m.a_r, &m.b, &opts);
    let det = analysis::detectability(&m.a_c(), &m.ce, &opts);
    let mut uncontrollable = Vec::new();
    if let Ok(r) = &stab {
        for d in &r.defects {
            uncontrollable.push(UncontrollableMode {
                eigenvalue: d.eigenvalue,
            });
        }
    }
    let mut undetectable = Vec::new();
    let mut static_dirs = Vec::new();
    let n_r = m.n_r();
    if let Ok(r) = &det {
        for d in &r.defects {
            let phys = e * &d.directions;
            for x in canonical_directions(&phys) {
                let direction = Direction::new(&x, names);
                let v = e.transpose() * &x;
                let active_part = v.rows(0, n_r).norm();
                let shift =
                    ContactShift::new(j, &super::loads::physical_part(&x, 2 * j.ncols()), rows);
                if active_part < 1e-6 * v.norm() {
                    static_dirs.push(StaticDirection {
                        direction: direction.clone(),
                        shift: shift.clone(),
                    });
                }
                undetectable.push(UndetectableMode {
                    eigenvalue: d.eigenvalue,
                    direction,
                    shift,
                    fix: fixing_sensors(m, e, names, &x, d.eigenvalue, &opts, 2 * j.ncols()),
                });
            }
        }
    }
    Checks {
        stabilizable: stab.as_ref().map(|r| r.is_ok()).unwrap_or(false),
        detectable: det.as_ref().map(|r| r.is_ok()).unwrap_or(false),
        unobservable_static_directions: static_dirs,
        reduced_n_rho: m.n_rho(),
        uncontrollable_modes: uncontrollable,
        undetectable_modes: undetectable,
        removed: Vec::new(),
        stabilizability: stab.ok(),
        detectability: det.ok(),
        rank_tolerance: opts.rank_tol,
    }
}

/// Which single-coordinate sensor (a row measuring one q or v coordinate) would make the
/// undetectable mode λ, along the physical direction `x`, visible: each candidate is
/// appended to C E and the PBH test at λ is re-run, so the named sensors are checked, not
/// guessed. Ordered by the size of that coordinate in `x`; at most four are named.
fn fixing_sensors(
    m: &LinearModel,
    e: &DMatrix<f64>,
    names: &[String],
    x: &nalgebra::DVector<f64>,
    lambda: nalgebra::Complex<f64>,
    opts: &analysis::PbhOptions,
    n_phys: usize,
) -> SensorFix {
    let a_c = m.a_c();
    let still_hidden = |ce: &DMatrix<f64>| match analysis::detectability(&a_c, ce, opts) {
        Ok(r) => r
            .defects
            .iter()
            .any(|d| (d.eigenvalue - lambda).norm() <= 1e-6 * (1.0 + lambda.norm())),
        Err(_) => true,
    };
    // Only physical coordinates can carry a sensor (rows past `n_phys` = 2n_v are loads).
    let mut order: Vec<usize> = (0..n_phys.min(e.nrows())).collect();
    order.sort_by(|&i, &j| x[j].abs().total_cmp(&x[i].abs()).then(i.cmp(&j)));
    // A coordinate the sensors already measure (its row in the span of C E's rows) is
    // never suggested: adding it again cannot change what they see, whatever the PBH
    // test's rounding says at a badly scaled eigenvalue.
    let ce_pinv = crate::linalg::pinv(&m.ce);
    let measured = |i: usize| {
        let row = e.row(i).into_owned();
        let back = &row * &ce_pinv * &m.ce;
        (&row - back).norm() <= 1e-8 * row.norm()
    };
    let fixes: Vec<String> = order
        .into_iter()
        .filter(|&i| x[i].abs() > 1e-9)
        .filter(|&i| !measured(i))
        .filter(|&i| {
            let mut ce = m.ce.clone().insert_row(m.ce.nrows(), 0.0);
            let last = ce.nrows() - 1;
            ce.row_mut(last).copy_from(&e.row(i));
            !still_hidden(&ce)
        })
        .filter_map(|i| names.get(i).cloned())
        .take(4)
        .collect();
    if fixes.is_empty() {
        SensorFix::NoSingle {
            largest: names.get(x.iamax()).cloned().unwrap_or_default(),
        }
    } else {
        SensorFix::AnyOf(fixes)
    }
}

impl Linearization {
    /// The JSON users' scripts read (`hinfgen linearize --json`); keys are stable.
    /// Matrices are row-major arrays; `C` is in physical coordinates x = (δq, v), `CE` on
    /// the decomposed state (r, ρ).
    pub fn to_json(&self) -> serde_json::Value {
        use super::findings::texts;
        use crate::linalg::rows;
        let m = &self.model;
        let unreduced = self.unreduced.as_ref().map(|u| {
            serde_json::json!({
                "n_rho": u.model.n_rho(),
                "R": rows(&u.static_basis),
                "A_rho": rows(&u.model.a_rho),
                "CE": rows(&u.model.ce),
                "C2": rows(&u.model.c2),
                "K_rho": rows(&u.k_rho),
                "stabilizable": u.checks.stabilizable,
                "detectable": u.checks.detectable,
                "unobservable_static_directions": texts(&u.checks.unobservable_static_directions),
                "undetectable_modes": texts(&u.checks.undetectable_modes),
            })
        });
        let mut out = serde_json::json!({
            "method": self.method.name(),
            "static_states": self.static_model.name(),
            "n_r": m.n_r(),
            "n_rho": m.n_rho(),
            "state_names": self.state_names,
            "inputs": self.input_names,
            "sensors": self.sensor_names,
            "disturbances": self.disturbance_names,
            "constraint_rows": self.constraint_rows,
            "q0": self.q0.as_slice(),
            "v0": self.v0.as_slice(),
            "N": rows(&self.null_basis),
            "R": rows(&self.static_basis),
            "A_r": rows(&m.a_r),
            "A_rho": rows(&m.a_rho),
            "B": rows(&m.b),
            "D1": rows(&m.d1),
            "C": rows(&self.c_physical),
            "CE": rows(&m.ce),
            "D2": rows(&m.d2),
            "C1": rows(&m.c1),
            "C2": rows(&m.c2),
            "D3": rows(&m.d3),
            "K_rho": rows(&self.k_rho),
            "K_rho_residual": self.k_rho_residual,
            "u0": self.u0.as_slice(),
            "drift": self.drift.as_slice(),
            "rank": self.decomposition.rank_j,
            "rank_G": self.decomposition.rank_g,
            "singular_values": self.decomposition.singular_values,
            "manifold_residual": { "h": self.manifold_residual.0, "Jv": self.manifold_residual.1 },
            "projected_by": self.projected_by,
            "warnings": self.warnings,
            "checks": {
                "stabilizable": self.checks.stabilizable,
                "detectable": self.checks.detectable,
                "unobservable_static_directions": texts(&self.checks.unobservable_static_directions),
                "reduced_n_rho": self.checks.reduced_n_rho,
                "uncontrollable_modes": texts(&self.checks.uncontrollable_modes),
                "undetectable_modes": texts(&self.checks.undetectable_modes),
                "removed": texts(&self.checks.removed),
            },
        });
        out["unreduced"] = unreduced.unwrap_or(serde_json::Value::Null);
        // Only with an effort term, so that the default JSON is unchanged.
        if m.has_effort() {
            out["D12"] = serde_json::json!(rows(&m.d12));
        }
        if !self.load_names.is_empty() {
            out["loads"] = serde_json::json!({
                "names": self.load_names,
                "Lambda": rows(&self.load_basis),
            });
        }
        out
    }
}

/// Appends one row ρ_k·u_k to z per actuator with a non-zero `[output] effort` weight
/// (docs/method.md §5c): zero in C₁, C₂, D₃; D₁₂ is zero on the state rows. Without
/// weights, D₁₂ is the n_z × n_u zero matrix and the other blocks are returned unchanged.
fn effort_rows(
    c1: DMatrix<f64>,
    c2: DMatrix<f64>,
    d3: DMatrix<f64>,
    effort: &[f64],
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let nu = effort.len();
    let weighted: Vec<usize> = (0..nu).filter(|&k| effort[k] != 0.0).collect();
    let (nz, ne) = (c1.nrows(), weighted.len());
    let grow = |m: DMatrix<f64>| m.resize_vertically(nz + ne, 0.0);
    let mut d12 = DMatrix::zeros(nz + ne, nu);
    for (i, &k) in weighted.iter().enumerate() {
        d12[(nz + i, k)] = effort[k];
    }
    (grow(c1), grow(c2), grow(d3), d12)
}

/// Whether constraint row `row` (named `<constraint>.<axis>` or `<constraint>`) belongs to
/// the constraint named `constraint`.
fn row_of(row: &str, constraint: &str) -> bool {
    row == constraint
        || row
            .strip_prefix(constraint)
            .is_some_and(|r| r.starts_with('.'))
}
