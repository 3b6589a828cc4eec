//! Issue 16 item 3: `kind = "weld"` holds a link's pose. Its rotation rows are
//! e = ½ vee(R R₀ᵀ − R₀ Rᵀ) (docs/method.md §1b); here J is checked against central
//! differences of h, J̇v against differences of J·v along q ⊕ t v, the symbolic rows
//! against the numeric ones, and the degrees of freedom welds leave on published robots.

use std::path::{Path, PathBuf};

use hinfgen::dynamics::{ConstrainedPlant, RobotPlant};
use hinfgen::inputs;
use hinfgen::linearize::{linearize, LinearizeError, LinearizeOptions};
use hinfgen::spec::Spec;
use nalgebra::{DMatrix, DVector};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn weld(name: &str) -> PathBuf {
    root().join(format!("tests/fixtures/weld/{name}.toml"))
}

fn urdf(stem: &str) -> PathBuf {
    root().join(format!("tests/fixtures/urdf/{stem}.urdf"))
}

fn load(stem: &str, spec: &str) -> inputs::Inputs {
    inputs::load(&urdf(stem), Some(&weld(spec))).expect("the fixture loads")
}

/// The central-difference and the exact linearization of a fixture.
fn central_and_exact(
    stem: &str,
    spec: &str,
) -> (
    hinfgen::linearize::Linearization,
    hinfgen::linearize::Linearization,
) {
    let inp = load(stem, spec);
    let central = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).unwrap();
    let opts = LinearizeOptions {
        method: Some(hinfgen::spec::LinearizationMethod::Exact),
        ..LinearizeOptions::default()
    };
    let exact = linearize(&inp.urdf.model, &inp.spec, &opts).unwrap();
    (central, exact)
}

/// A posture away from q₀ (every coordinate moved) and a velocity, both deterministic.
fn away(plant: &RobotPlant, q0: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
    let nv = plant.nv();
    let dq = DVector::from_fn(nv, |i, _| 0.15 * ((i as f64 + 1.0) * 1.7).sin());
    let v = DVector::from_fn(nv, |i, _| 0.8 * ((i as f64 + 2.0) * 0.9).cos());
    (plant.integrate(q0, &dq), v)
}

/// max |J − ∂h/∂δq| and max |J̇v − d/dt(J v)| (central differences, step 1e-6), each
/// relative to max(1, the largest entry compared).
fn derivative_errors(plant: &RobotPlant, q: &DVector<f64>, v: &DVector<f64>) -> (f64, f64) {
    let nv = plant.nv();
    let step = 1e-6;
    let j = plant.constraint_jacobian(q);
    let mut fd = DMatrix::zeros(j.nrows(), nv);
    for k in 0..nv {
        let mut d = DVector::zeros(nv);
        d[k] = step;
        let plus = plant.constraint(&plant.integrate(q, &d));
        let minus = plant.constraint(&plant.integrate(q, &(-&d)));
        fd.set_column(k, &((plus - minus) / (2.0 * step)));
    }
    let ej = (&j - &fd).amax() / j.amax().max(1.0);
    let jdv = plant.constraint_jdot_v(q, v);
    let plus = plant.constraint_jacobian(&plant.integrate(q, &(v * step))) * v;
    let minus = plant.constraint_jacobian(&plant.integrate(q, &(v * -step))) * v;
    let fd_jdv = (plus - minus) / (2.0 * step);
    let ed = (&jdv - &fd_jdv).amax() / jdv.amax().max(1.0);
    (ej, ed)
}

#[test]
fn weld_rows_have_the_jacobian_and_jdot_v_of_their_residual() {
    for (stem, spec) in [
        ("ur5_robot", "ur5_weld_all"),
        ("bolt", "bolt_flat_feet"),
        ("solo12", "solo12_welded_feet"),
    ] {
        let inp = load(stem, spec);
        let q0 = DVector::from_vec(inp.spec.q0.clone());
        let plant = RobotPlant::new(&inp.urdf.model, &inp.spec, &q0).unwrap();
        assert!(plant.row_names.iter().any(|n| n.ends_with(".rx")), "{spec}");
        assert!(plant.constraint(&q0).amax() < 1e-15, "{spec}: h(q₀) ≠ 0");
        let (q, v) = away(&plant, &q0);
        // the rotation rows are not trivially zero there
        assert!(plant.constraint(&q).amax() > 1e-2, "{spec}");
        let (ej, ed) = derivative_errors(&plant, &q, &v);
        assert!(ej < 1e-7, "{spec}: J vs differences of h: {ej:e}");
        assert!(ed < 1e-6, "{spec}: J̇v vs differences of J v: {ed:e}");
    }
}

/// About world z, ur5's first joint turns the whole arm: turning it by θ turns the tool by
/// θ about world z, so the `rz` row is sin θ and `rx`, `ry` stay 0 (an independent value of
/// ½ vee(M − Mᵀ) for M = R_z(θ)).
#[test]
fn a_rotation_about_world_z_reads_sin_theta_in_the_rz_row() {
    let inp = load("ur5_robot", "ur5_weld_all");
    let model = &inp.urdf.model;
    let q0 = DVector::from_vec(inp.spec.q0.clone());
    let plant = RobotPlant::new(model, &inp.spec, &q0).unwrap();
    let pan = model.joints[model.joint_index("shoulder_pan_joint").unwrap()].idx_q;
    let names: Vec<&str> = plant.row_names.iter().map(String::as_str).collect();
    assert_eq!(
        names,
        ["tool.x", "tool.y", "tool.z", "tool.rx", "tool.ry", "tool.rz"]
    );
    for theta in [0.3_f64, -1.1, 2.5] {
        let mut q = q0.clone();
        q[pan] += theta;
        let h = plant.constraint(&q);
        assert!(h[3].abs() < 1e-15 && h[4].abs() < 1e-15, "{h}");
        assert!(
            (h[5] - theta.sin()).abs() < 1e-14,
            "{} vs {}",
            h[5],
            theta.sin()
        );
    }
}

#[test]
fn a_weld_of_the_whole_pose_makes_a_six_joint_arm_rigid() {
    let inp = load("ur5_robot", "ur5_weld_all");
    let err =
        linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).expect_err("n_r = 0");
    let LinearizeError::NothingToControl(n) = &err else {
        panic!("{err:?}");
    };
    assert_eq!((n.nv, n.rows, n.rank), (6, 6, 6));
}

#[test]
fn a_weld_of_position_and_yaw_leaves_two_degrees_of_freedom() {
    let inp = load("ur5_robot", "ur5_weld_xyzrz");
    let lin = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).unwrap();
    // 6 joints − 4 independent rows = 2 degrees of freedom: (δq, v) of each.
    assert_eq!(lin.null_basis.ncols(), 4);
}

/// Four welded feet on 3-joint legs (HAA about x, HFE and KFE about y). In the sagittal
/// plane each leg is a 2-link chain whose foot is held in x, z and pitch: it removes one of
/// the base's three planar freedoms, and a left and a right leg remove the same one, so the
/// front pair and the hind pair leave one: a four-bar (base pitch, all knees together).
/// Rank 17 of 24 rows, n_r = 2 (its δq and v).
#[test]
fn solo12_with_welded_feet_keeps_the_measured_freedom() {
    let inp = load("solo12", "solo12_welded_feet");
    let lin = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default());
    match lin {
        Ok(l) => assert_eq!(l.null_basis.ncols(), 2),
        Err(e) => panic!("{e:?}"),
    }
}

#[test]
fn bolt_with_flat_feet_linearizes_with_three_degrees_of_freedom() {
    let inp = load("bolt", "bolt_flat_feet");
    let lin = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).unwrap();
    assert_eq!(lin.null_basis.ncols(), 6);
}

/// The exact linearization (symbolic rows) and central differences (numeric rows) agree
/// on a welded robot, so the symbolic h, J and J̇v of a weld match the numeric ones.
#[test]
fn symbolic_and_numeric_weld_rows_give_the_same_linearization() {
    let (central, exact) = central_and_exact("ur5_robot", "ur5_weld_xyzrz");
    let (a, b) = (&central.model.a_r, &exact.model.a_r);
    let err = (a - b).amax() / b.amax().max(1.0);
    assert!(err < 1e-6, "A_r central vs exact: {err:e}");
}

/// Dependent rows (bolt's two flat feet both hold a roll: 10 rows of rank 9): the central
/// differences and the exact linearization give the same A_r. Before the rows' dependence
/// was fixed at q₀, the KKT's rank cut flipped a step away from q₀ and central differences
/// put ±1e-4 where the exact eigenvalues are ±4.99 rad/s.
#[test]
fn dependent_weld_rows_give_the_exact_linearization_with_central_differences() {
    let (central, exact) = central_and_exact("bolt", "bolt_flat_feet");
    assert_eq!(central.model.a_r.nrows(), 6);
    let sorted = |a: &DMatrix<f64>| {
        let mut e: Vec<f64> = a.complex_eigenvalues().iter().map(|c| c.re).collect();
        e.sort_by(f64::total_cmp);
        e
    };
    let (ec, ee) = (sorted(&central.model.a_r), sorted(&exact.model.a_r));
    for (c, e) in ec.iter().zip(&ee) {
        assert!(
            (c - e).abs() <= 1e-5 * e.abs().max(1.0),
            "central {ec:?} vs exact {ee:?}"
        );
    }
    // the three open-loop pendulum pairs, none of them near zero
    assert!(ee.iter().all(|e| e.abs() > 1.0), "{ee:?}");
}

/// The simulator's plant linearized in all 2 n_v coordinates (central differences of its
/// acceleration, Baumgarte stabilization on): the tangent modes are A_r's and the
/// constraint-drift modes Baumgarte's −α, −β; no spurious unstable mode comes from the
/// dependent rows (it was +27.8 rad/s on bolt with flat feet, and the closed loop blew up
/// after any push at 1 kHz).
#[test]
fn the_simulated_plant_with_dependent_rows_has_only_the_model_modes() {
    use hinfgen::dynamics::Baumgarte;
    let inp = load("bolt", "bolt_flat_feet");
    let model = &inp.urdf.model;
    let lin = linearize(model, &inp.spec, &LinearizeOptions::default()).unwrap();
    let q0 = DVector::from_vec(inp.spec.q0.clone());
    let nv = model.nv;
    let u0 = lin.u0.clone();
    let plant = RobotPlant::new(model, &inp.spec, &q0)
        .unwrap()
        .with_baumgarte(Baumgarte::default());
    let w = DVector::zeros(plant.nw());
    let acc = |dq: &DVector<f64>, v: &DVector<f64>| {
        let q = hinfgen::dynamics::integrate(model, &q0, dq, 1.0).unwrap();
        plant.acceleration(&q, v, &u0, &w).unwrap()
    };
    let (s, zero) = (1e-6, DVector::zeros(nv));
    let mut jac = DMatrix::zeros(2 * nv, 2 * nv);
    for k in 0..nv {
        let mut d = DVector::zeros(nv);
        d[k] = s;
        let dq = (acc(&d, &zero) - acc(&-&d, &zero)) / (2.0 * s);
        let dv = (acc(&zero, &d) - acc(&zero, &-&d)) / (2.0 * s);
        jac.view_mut((nv, k), (nv, 1)).copy_from(&dq);
        jac.view_mut((nv, nv + k), (nv, 1)).copy_from(&dv);
        jac[(k, nv + k)] = 1.0;
    }
    let fastest_model = lin
        .model
        .a_r
        .complex_eigenvalues()
        .iter()
        .map(|c| c.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let worst = jac
        .complex_eigenvalues()
        .iter()
        .map(|c| c.re)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (worst - fastest_model).abs() < 1e-3 * fastest_model,
        "plant max Re λ {worst} vs the model's {fastest_model}"
    );
}

#[test]
fn rotation_axes_in_a_pin_point_to_weld_and_bad_names_are_suggested() {
    let base = "actuated = [\"joint1\"]\n[[sensor]]\nname = \"s\"\nrow = { \"q.joint1\" = 1.0 }\n\
                [[disturbance]]\nname = \"w\"\nkind = \"joint\"\njoint = \"joint1\"\n\
                [[constraint]]\nname = \"c\"\nlink = \"link1\"\n";
    let err = Spec::from_toml(
        "t.toml",
        &format!("{base}kind = \"pin\"\naxes = [\"x\", \"rz\"]\n"),
    )
    .expect_err("rz in a pin");
    let text = format!("{err:?}");
    assert!(
        text.contains("rotation axis") && text.contains("kind = \\\"weld\\\""),
        "{text}"
    );
    let err = Spec::from_toml(
        "t.toml",
        &format!("{base}kind = \"weld\"\naxes = [\"x\", \"rzz\"]\n"),
    )
    .expect_err("rzz");
    let text = format!("{err:?}");
    assert!(
        text.contains("unknown value `rzz`") && text.contains("did you mean `rz`?"),
        "{text}"
    );
    let ok = Spec::from_toml("t.toml", &format!("{base}kind = \"weld\"\n")).expect("defaults");
    match &ok.constraints[0].kind {
        hinfgen::spec::ConstraintKind::Weld { axes, .. } => assert_eq!(axes.len(), 6),
        k => panic!("{k:?}"),
    }
}

/// The floating base's position directions read `q.root_joint.x`, not the velocity name,
/// and a sensor row may use that name (the same δq entry as the older `q.root_joint.vx`).
#[test]
fn floating_base_position_directions_have_position_names() {
    let inp = load("bolt", "bolt_flat_feet");
    let lin = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).unwrap();
    let nv = inp.urdf.model.nv;
    assert_eq!(
        &lin.state_names[..6],
        [
            "q.root_joint.x",
            "q.root_joint.y",
            "q.root_joint.z",
            "q.root_joint.wx",
            "q.root_joint.wy",
            "q.root_joint.wz"
        ]
    );
    assert_eq!(lin.state_names[nv], "v.root_joint.vx");
    let text = std::fs::read_to_string(weld("bolt_flat_feet")).unwrap();
    let rows = |name: &str| {
        let t = format!("{text}\n[[sensor]]\nname = \"height\"\nrow = {{ \"{name}\" = 1.0 }}\n");
        let spec = Spec::from_toml("t.toml", &t).unwrap();
        let c = spec.check(&inp.urdf.model).unwrap();
        format!("{:?}", c.sensors.last().unwrap())
    };
    assert_eq!(rows("q.root_joint.z"), rows("q.root_joint.vz"));
    assert!(rows("q.root_joint.z").contains("index: 2"));
}

/// Issue 16 item 6 on bolt on two point feet: every removed invisible family is within the
/// reduction's tolerance (it was 0.8 relative in ‖C E X‖ when A_c's scale, 1e10 here,
/// drowned C E's), and no diagnosis names a coordinate a spec sensor already measures.
#[test]
fn bolt_on_point_feet_removes_only_invisible_directions_and_asks_for_no_sensor_it_has() {
    let inp = load("bolt", "bolt_point_feet");
    let lin = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).unwrap();
    let tol = hinfgen::linearize::reduce::REDUCTION_TOLERANCE;
    assert!(!lin.checks.removed.is_empty());
    for r in &lin.checks.removed {
        assert!(r.residuals.0 <= tol && r.residuals.1 <= tol, "{r}");
    }
    // the encoders' coordinates (q.<joint>) and the IMU's (q/v.root_joint.w*) are measured
    let measured: Vec<String> = inp
        .spec
        .spec
        .sensors
        .iter()
        .filter_map(|s| match &s.measurement {
            hinfgen::spec::Measurement::Linear(t) if t.len() == 1 => {
                Some(format!("q.{}", t[0].coordinate))
            }
            _ => None,
        })
        .collect();
    assert_eq!(measured.len(), 6);
    let text: Vec<String> = lin
        .checks
        .undetectable_modes
        .iter()
        .map(|m| m.to_string())
        .collect();
    for t in &text {
        if let Some(i) = t.find("would see it") {
            let asked = &t[t[..i].rfind("a sensor on").unwrap()..i];
            for m in &measured {
                assert!(
                    !asked.contains(&format!("{m},")) && !asked.contains(&format!("{m} ")),
                    "{t}"
                );
            }
            assert!(
                !asked.contains("root_joint.w"),
                "the IMU measures these: {t}"
            );
        }
    }
}

/// The equilibrium torque ignores the torque combination the two pinned feet absorb (B's
/// difference-noise singular value): bolt (1.25 kg, legs of about 0.2 m) needs well under
/// 1.25·9.81·0.4 ≈ 5 N·m per joint to stand, and at the fixture's pitch it stands still.
#[test]
fn bolt_on_point_feet_stands_with_a_physical_equilibrium_torque() {
    let inp = load("bolt", "bolt_point_feet");
    let lin = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).unwrap();
    assert!(lin.u0.amax() < 5.0, "u₀ = {}", lin.u0);
    assert!(lin.drift.norm() < 1e-2, "drift {}", lin.drift.norm());
    assert!(lin.checks.stabilizable && lin.checks.detectable);
}

/// The simulator holds a weld: ur5 with its tool welded in x, y, z, rz falls under gravity
/// with no torque through its two free degrees of freedom, and the weld rows, rotation
/// included, stay within 1e-6 (Baumgarte on the same h, J and J̇v); without Baumgarte
/// the explicit steps let them drift at least three times further.
#[test]
fn the_simulator_keeps_a_weld_while_the_arm_moves() {
    use hinfgen::dynamics::Baumgarte;
    let inp = load("ur5_robot", "ur5_weld_xyzrz");
    let model = &inp.urdf.model;
    let q0 = DVector::from_vec(inp.spec.q0.clone());
    let run = |baumgarte: Baumgarte| {
        let plant = RobotPlant::new(model, &inp.spec, &q0)
            .unwrap()
            .with_baumgarte(baumgarte);
        let (mut q, mut v) = (q0.clone(), DVector::zeros(model.nv));
        let (u, w) = (DVector::zeros(6), DVector::zeros(1));
        let dt = 2e-5;
        let mut worst: f64 = 0.0;
        for _ in 0..15_000 {
            let a = plant.acceleration(&q, &v, &u, &w).unwrap();
            v += a * dt;
            q = hinfgen::dynamics::integrate(model, &q, &(&v * dt), 1.0).unwrap();
            worst = worst.max(plant.residual(&q));
        }
        (q, worst)
    };
    let (q, held) = run(Baumgarte::default());
    let (_, free) = run(Baumgarte {
        alpha: 0.0,
        beta: 0.0,
    });
    assert!(
        (&q - &q0).amax() > 1e-2,
        "the arm moved: {}",
        (&q - &q0).amax()
    );
    assert!(held < 1e-6, "max ‖h‖ = {held:e}");
    assert!(
        free > 3.0 * held,
        "without Baumgarte {free:e}, with {held:e}"
    );
}

/// The manifold projection of the plant: from a state 0.15 rad away from a weld (ur5,
/// tool welded in x, y, z, rz), Gauss–Newton lands on h = 0 and the velocity loses exactly
/// its component in J's row space (J v = 0 after, v − v' in the row space of J); with a
/// coordinate held, that coordinate does not move.
#[test]
fn the_projection_puts_a_state_back_on_a_weld() {
    let inp = load("ur5_robot", "ur5_weld_xyzrz");
    let q0 = DVector::from_vec(inp.spec.q0.clone());
    let plant = RobotPlant::new(&inp.urdf.model, &inp.spec, &q0).unwrap();
    let (q, v) = away(&plant, &q0);
    assert!(plant.residual(&q) > 1e-2);
    let (qp, vp) = plant.project(&q, &v).expect("converges");
    assert!(
        plant.residual(&qp) <= 1e-12,
        "‖h‖ = {:e}",
        plant.residual(&qp)
    );
    let j = plant.constraint_jacobian(&qp);
    assert!((&j * &vp).amax() <= 1e-12 * v.amax(), "J v = {}", &j * &vp);
    // v − v' = Jᵀ y for some y: it has no component in J's null space.
    let dv = &v - &vp;
    let y = hinfgen::linalg::pinv(&j.transpose()) * &dv;
    assert!((j.transpose() * y - &dv).amax() <= 1e-12 * dv.amax().max(1.0));
    assert!(dv.amax() > 1e-3, "v had a component to lose");
    let held = plant
        .project_position(&q, Some(0))
        .expect("converges with q0 held");
    assert_eq!(held[0], q[0], "the held coordinate does not move");
    assert!(plant.residual(&held) <= 1e-12);
}

/// The shipped bolt (robots/bolt.*, flat feet on its pads) holds the nonlinear robot: its
/// committed controller, replayed here on a plant built from the robot's own files,
/// recovers with the feet bolted from a push at the bolted limit design.json reports and
/// holds a 5 % heavier and a 5 % lighter robot; on the floor, at its (much smaller) floor
/// limit, with no contact violation, and one step above it the pads tip or slip.
#[test]
fn the_shipped_bolt_stands_on_its_flat_feet() {
    use hinfgen::simulate::experiments::{model_one, push_one, Context};
    use hinfgen::simulate::ExperimentOptions;
    let stored =
        hinfgen::codegen::StoredDesign::read(&root().join("generated/bolt/design.json")).unwrap();
    let inp = inputs::load(
        &root().join("robots/bolt.urdf"),
        Some(&root().join("robots/bolt.toml")),
    )
    .unwrap();
    let sim = stored.simulation.as_ref().expect("simulated");
    let p = sim.push.as_ref().unwrap();
    assert!(
        p.bolted_limit >= 5.0,
        "bolted push limit {} N",
        p.bolted_limit
    );
    assert!(
        p.limit > 0.0 && p.limit < p.bolted_limit,
        "{} vs {}",
        p.limit,
        p.bolted_limit
    );
    let m = sim.model_error.as_ref().unwrap();
    assert!(
        m.bolted_limit_down >= 0.05 && m.bolted_limit_up >= 0.05,
        "{m:?}"
    );
    assert!(stored.figures.spectral_abscissa <= -1.0);
    assert!(sim.constraint_residual_max <= 1e-4);
    let opts = ExperimentOptions::default();
    let robot = hinfgen::simulate::simulation_plant(&inp.urdf.model, &inp.spec, &stored).unwrap();
    let ctx = Context::new(&robot, &stored, &opts);
    let run = push_one(&ctx, &ctx.plant(), 0, p.bolted_limit, false).unwrap();
    assert!(
        run.bolted_recovered == Some(true) && run.peak > 0.01,
        "push {}: {run:?}",
        p.bolted_limit
    );
    assert!(!run.recovered && run.contact_violation.is_some(), "{run:?}");
    let run = push_one(&ctx, &ctx.plant(), 0, p.limit, false).unwrap();
    assert!(run.recovered && run.contact_violation.is_none(), "{run:?}");
    let fails = p.fails.expect("a floor push that fails");
    let run = push_one(&ctx, &ctx.plant(), 0, fails, true).unwrap();
    assert!(!run.recovered && run.contact_violation.is_some(), "{run:?}");
    for scale in [0.95, 1.05] {
        let run = model_one(&ctx, scale, false).unwrap();
        assert_eq!(run.bolted_held, Some(true), "mass ×{scale}: {run:?}");
    }
}

/// bolt on two point feet: the design's failure names the physical reason, a barely
/// controllable unstable mode, with a margin that is σ_min/σ₁ of [A_r − λI, B] (checked here
/// with nalgebra's SVD over every unstable eigenvalue); the shipped robots have none.
#[test]
fn a_barely_controllable_mode_is_named_with_its_margin() {
    let inp = load("bolt", "bolt_point_feet");
    let lin = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).unwrap();
    let note = hinfgen::design::weak_control_note(&lin).expect("bolt on point feet");
    let (a, b) = (&lin.model.a_r, &lin.model.b);
    let n = a.nrows();
    let mut weakest = f64::INFINITY;
    for l in a.complex_eigenvalues().iter().filter(|l| l.re > 0.0) {
        let mut m = DMatrix::zeros(n, n + b.ncols());
        m.view_mut((0, 0), (n, n))
            .copy_from(&(a - DMatrix::identity(n, n) * l.re));
        m.view_mut((0, n), (n, b.ncols())).copy_from(b);
        let s = m.singular_values();
        weakest = weakest.min(s.min() / s.max());
    }
    assert!(weakest < hinfgen::design::WEAK_CONTROL_MARGIN);
    let printed = format!("{weakest:.3e}");
    assert!(note.contains(&printed), "{printed} in {note}");
    assert!(
        note.contains("q.FL_HAA") && note.contains("barely controllable"),
        "{note}"
    );
    for (urdf, spec) in [
        ("robots/bolt.urdf", "robots/bolt.toml"),
        ("robots/solo12.urdf", "robots/solo12.toml"),
        ("robots/quadruped.urdf", "robots/quadruped.toml"),
        ("robots/three_link.urdf", "robots/three_link.toml"),
    ] {
        let inp = inputs::load(&root().join(urdf), Some(&root().join(spec))).unwrap();
        let lin = linearize(&inp.urdf.model, &inp.spec, &LinearizeOptions::default()).unwrap();
        assert_eq!(hinfgen::design::weak_control_note(&lin), None, "{spec}");
    }
}
