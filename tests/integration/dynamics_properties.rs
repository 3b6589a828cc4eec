//! Invariants of the dynamics stage on random kinematic trees (random parents, revolute
//! and prismatic joints with random axes and origins, sometimes a floating or planar
//! base, random masses and physically valid inertias).

use hinfgen::dynamics::{self, Workspace, DEFAULT_RANK_TOLERANCE};
use hinfgen::model::{JointKind, Model};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use proptest::prelude::*;

use crate::common::{random_model, Draw};

/// A random configuration (unit quaternions for floating joints).
fn random_q(model: &Model, d: &mut Draw) -> DVector<f64> {
    let mut q = DVector::from_fn(model.nq, |_, _| 2.0 * d.next());
    for j in &model.joints {
        if matches!(j.kind, JointKind::Floating) {
            let r = d.rotation();
            q[j.idx_q + 3] = r.i;
            q[j.idx_q + 4] = r.j;
            q[j.idx_q + 5] = r.k;
            q[j.idx_q + 6] = r.w;
        }
    }
    q
}

fn random_v(model: &Model, d: &mut Draw, scale: f64) -> DVector<f64> {
    DVector::from_fn(model.nv, |_, _| scale * d.next())
}

fn case() -> impl Strategy<Value = (Model, DVector<f64>, DVector<f64>, DVector<f64>, Vec<f64>)> {
    (1usize..=7, 0u8..4, prop::collection::vec(-1.0f64..1.0, 400)).prop_map(|(n, base, xs)| {
        let model = random_model(n, base, &xs[..300]);
        let mut d = Draw {
            xs: &xs[300..],
            at: 0,
        };
        let q = random_q(&model, &mut d);
        let v = random_v(&model, &mut d, 2.0);
        let a = random_v(&model, &mut d, 3.0);
        (model, q, v, a, xs[300..].to_vec())
    })
}

/// Number of velocity coordinates on the path from the root to `body`.
fn support_dofs(model: &Model, body: usize) -> usize {
    let mut n = 0;
    let mut joint = model.bodies[body].parent_joint;
    while let Some(j) = joint {
        n += model.joints[j].kind.nv();
        joint = model.bodies[model.joints[j].parent].parent_joint;
    }
    n
}

const G: Vector3<f64> = Vector3::new(0.3, -0.2, -9.81);

fn close(a: &DVector<f64>, b: &DVector<f64>, tol: f64) -> bool {
    (a - b).amax() <= tol * b.amax().max(1.0)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn mass_matrix_is_symmetric_positive_definite((model, q, _v, _a, _xs) in case()) {
        let h = dynamics::mass_matrix(&model, &q).unwrap();
        prop_assert_eq!(&h, &h.transpose());
        let eig = h.clone().symmetric_eigenvalues();
        prop_assert!(eig.min() > 0.0, "eigenvalues {}", eig);
        prop_assert!(nalgebra::Cholesky::new(h).is_some());
    }

    /// One workspace reuses its kinematics and world inertias at the same q for the same
    /// model: every result is bit for bit a fresh workspace's, whatever came before, and a
    /// mass-scaled copy of the model (same shape, same kinematics) is not served the
    /// original's inertias.
    #[test]
    fn a_reused_workspace_gives_a_fresh_ones_numbers((model, q, v, _a, xs) in case()) {
        let mut d = Draw { xs: &xs, at: 7 };
        let q2 = random_q(&model, &mut d);
        let fresh = |m: &Model, q: &DVector<f64>| {
            let mut ws = Workspace::new(m).unwrap();
            let h = ws.mass_matrix(m, q).unwrap().clone();
            let nle = ws.nonlinear_effects(m, q, &v, &G).unwrap().clone();
            (h, nle)
        };
        let mut ws = Workspace::new(&model).unwrap();
        for q in [&q, &q2, &q, &q] {
            let nle = ws.nonlinear_effects(&model, q, &v, &G).unwrap().clone();
            let h = ws.mass_matrix(&model, q).unwrap().clone();
            prop_assert_eq!((h, nle), fresh(&model, q));
        }
        // the same model value (same address, same kinematics) with its masses changed
        let mut m = model.clone();
        let mut ws = Workspace::new(&m).unwrap();
        ws.mass_matrix(&m, &q).unwrap();
        for b in &mut m.bodies {
            b.mass *= 1.5;
            b.inertia *= 1.5;
        }
        let h = ws.mass_matrix(&m, &q).unwrap().clone();
        prop_assert_eq!(h, fresh(&m, &q).0);
    }

    #[test]
    fn rnea_inverts_forward_dynamics((model, q, v, a, _xs) in case()) {
        let mut ws = Workspace::new(&model).unwrap();
        let tau = &a * 5.0;
        let qdd = ws.forward_dynamics(&model, &q, &v, &tau, &G).unwrap();
        let back = ws.inverse_dynamics(&model, &q, &v, &qdd, &G).unwrap().clone();
        let h = ws.mass_matrix(&model, &q).unwrap();
        let scale = 1.0 + h.norm() * qdd.norm() + tau.norm();
        prop_assert!((&back - &tau).norm() <= 1e-9 * scale, "{} vs {}", back, tau);
    }

    #[test]
    fn crba_and_bias_reproduce_rnea((model, q, v, a, _xs) in case()) {
        let mut ws = Workspace::new(&model).unwrap();
        let h = ws.mass_matrix(&model, &q).unwrap().clone();
        let nle = ws.nonlinear_effects(&model, &q, &v, &G).unwrap().clone();
        let tau = ws.inverse_dynamics(&model, &q, &v, &a, &G).unwrap().clone();
        prop_assert!(close(&(&h * &a + &nle), &tau, 1e-10), "{} vs {}", &h * &a + &nle, tau);
        // g(q) is RNEA at rest, and C(q, 0) = 0.
        let g = ws.gravity_torque(&model, &q, &G).unwrap().clone();
        let rest = ws.nonlinear_effects(&model, &q, &DVector::zeros(model.nv), &G).unwrap().clone();
        prop_assert!(close(&g, &rest, 1e-12));
    }

    #[test]
    fn coriolis_power_matches_mass_matrix_rate((model, q, v, _a, _xs) in case()) {
        // Along q(t) = q ⊕ v t (constant v, so v̇ = 0): dT/dt = ½ vᵀ Ḣ v = vᵀ C(q, v) v.
        let mut ws = Workspace::new(&model).unwrap();
        let zero_g = Vector3::zeros();
        let cv = ws.nonlinear_effects(&model, &q, &v, &zero_g).unwrap().clone();
        let hstep = 1e-5;
        let qp = dynamics::integrate(&model, &q, &v, hstep).unwrap();
        let qm = dynamics::integrate(&model, &q, &v, -hstep).unwrap();
        let hp = ws.mass_matrix(&model, &qp).unwrap().clone();
        let hm = ws.mass_matrix(&model, &qm).unwrap().clone();
        let hdot = (hp - hm) / (2.0 * hstep);
        let lhs = v.dot(&cv);
        let rhs = 0.5 * v.dot(&(&hdot * &v));
        prop_assert!((lhs - rhs).abs() < 1e-6 * (1.0 + lhs.abs()), "vᵀCv {lhs} vs ½vᵀḢv {rhs}");
    }

    #[test]
    fn jacobians_match_finite_differences((model, q, v, _a, xs) in case()) {
        let mut d = Draw { xs: &xs, at: 7 };
        let mut ws = Workspace::new(&model).unwrap();
        let hstep = 1e-6;
        for f in 0..model.frames.len() {
            let point = d.vec3(0.3);
            ws.forward_kinematics(&model, &q).unwrap();
            let jl = ws.frame_jacobian_linear(&model, f, &point).unwrap();
            let ja = ws.frame_jacobian_angular(&model, f).unwrap();
            for k in 0..model.nv {
                let mut e = DVector::zeros(model.nv);
                e[k] = hstep;
                let qp = dynamics::integrate(&model, &q, &e, 1.0).unwrap();
                let qm = dynamics::integrate(&model, &q, &e, -1.0).unwrap();
                ws.forward_kinematics(&model, &qp).unwrap();
                let (pp, rp) = (ws.frame_point(&model, f, &point).unwrap(), ws.frame_placement(&model, f).unwrap().rotation);
                ws.forward_kinematics(&model, &qm).unwrap();
                let (pm, rm) = (ws.frame_point(&model, f, &point).unwrap(), ws.frame_placement(&model, f).unwrap().rotation);
                let lin = (pp - pm) / (2.0 * hstep);
                let ang = (rp * rm.inverse()).scaled_axis() / (2.0 * hstep);
                prop_assert!((lin - jl.column(k)).norm() < 1e-6 * (1.0 + lin.norm()), "frame {f} dof {k}: fd {lin} vs J {}", jl.column(k));
                prop_assert!((ang - ja.column(k)).norm() < 1e-6 * (1.0 + ang.norm()), "frame {f} dof {k}: fd {ang} vs Jω {}", ja.column(k));
            }
            // J̇v: second derivative of the point along q(t) = q ⊕ v t (constant v).
            let ht = 1e-4;
            let pos = |ws: &mut Workspace, t: f64| {
                let qt = dynamics::integrate(&model, &q, &v, t).unwrap();
                ws.forward_kinematics(&model, &qt).unwrap();
                ws.frame_point(&model, f, &point).unwrap()
            };
            let acc = (pos(&mut ws, ht) - 2.0 * pos(&mut ws, 0.0) + pos(&mut ws, -ht)) / (ht * ht);
            ws.forward_kinematics_velocity(&model, &q, &v).unwrap();
            let jdv = ws.frame_jdot_v_linear(&model, f, &point).unwrap();
            prop_assert!((acc - jdv).norm() < 1e-5 * (1.0 + acc.norm()), "frame {f}: fd {acc} vs J̇v {jdv}");
            // The point velocity of the velocity stage is J v.
            let pv = ws.frame_point_velocity(&model, f, &point).unwrap();
            prop_assert!((pv - &jl * &v).norm() < 1e-12 * (1.0 + pv.norm()));
        }
    }

    #[test]
    fn constrained_accelerations_satisfy_the_constraints((model, q, v, a, xs) in case()) {
        let mut d = Draw { xs: &xs, at: 11 };
        let mut ws = Workspace::new(&model).unwrap();
        let h = ws.mass_matrix(&model, &q).unwrap().clone();
        let nle = ws.nonlinear_effects(&model, &q, &v, &G).unwrap().clone();
        let rhs = &a * 4.0 - nle + dynamics::joint_damping_torque(&model, &v).unwrap();
        // A point on the last frame held fixed along min(3, dofs moving it) world axes
        // (consistent: no more rows than dofs), plus one of those rows duplicated (redundant).
        let f = model.frames.len() - 1;
        let point = d.vec3(0.2);
        ws.forward_kinematics_velocity(&model, &q, &v).unwrap();
        let jl = ws.frame_jacobian_linear(&model, f, &point).unwrap();
        let jdv = ws.frame_jdot_v_linear(&model, f, &point).unwrap();
        let k = support_dofs(&model, model.frames[f].body).min(3);
        let m = k + 1;
        let mut j = DMatrix::zeros(m, model.nv);
        let mut c = DVector::zeros(m);
        for r in 0..k {
            j.row_mut(r).copy_from(&jl.row(r));
            c[r] = jdv[r];
        }
        let dup = ((d.unit() * k as f64) as usize).min(k - 1);
        j.row_mut(k).copy_from(&jl.row(dup));
        c[k] = jdv[dup];
        let sol = dynamics::constrained_forward_dynamics(&h, &rhs, &j, &c, DEFAULT_RANK_TOLERANCE).unwrap();
        let scale = 1.0 + j.norm() * sol.qdd.norm() + c.norm();
        let res = &j * &sol.qdd + &c;
        prop_assert!(res.norm() <= 1e-9 * scale, "J q̈ + J̇v = {} (rank {})", res, sol.rank);
        prop_assert!((sol.residual - res.norm()).abs() <= 1e-12 * scale);
        let newton = &h * &sol.qdd - &rhs - j.transpose() * &sol.lambda;
        prop_assert!(newton.norm() <= 1e-9 * (1.0 + rhs.norm() + (j.transpose() * &sol.lambda).norm() + h.norm() * sol.qdd.norm()));
        // The rank is J's rank, not its row count; the duplicate adds nothing.
        let sv = hinfgen::linalg::jacobi_svd(&j).unwrap().sigma;
        let rank_j = sv.iter().filter(|&&s| s > 1e-10 * sv.max()).count();
        prop_assert_eq!(sol.rank, rank_j);
        let single = dynamics::constrained_forward_dynamics(&h, &rhs, &j.rows(0, k).into_owned(), &c.rows(0, k).into_owned(), DEFAULT_RANK_TOLERANCE).unwrap();
        prop_assert_eq!(single.rank, sol.rank);
        prop_assert!(close(&sol.qdd, &single.qdd, 1e-7), "{} vs {}", sol.qdd, single.qdd);

        // A random full-row-rank constraint set plus a copy of its first row.
        let mr = model.nv.saturating_sub(1).clamp(1, 3).min(model.nv);
        let mut jr = DMatrix::from_fn(mr + 1, model.nv, |_, _| d.next());
        let row0 = jr.row(0).into_owned();
        jr.row_mut(mr).copy_from(&row0);
        let mut cr = DVector::from_fn(mr + 1, |_, _| d.next());
        cr[mr] = cr[0];
        let sol = dynamics::constrained_forward_dynamics(&h, &rhs, &jr, &cr, DEFAULT_RANK_TOLERANCE).unwrap();
        let res = &jr * &sol.qdd + &cr;
        prop_assert!(res.norm() <= 1e-9 * (1.0 + jr.norm() * sol.qdd.norm() + cr.norm()), "{} rank {}", res, sol.rank);
        prop_assert!(sol.rank <= mr);
    }

    #[test]
    fn integrate_and_difference_are_inverse((model, q, v, _a, _xs) in case()) {
        // Small enough steps that no planar angle difference exceeds π.
        let v = &v * 0.5;
        let q1 = dynamics::integrate(&model, &q, &v, 1.0).unwrap();
        let back = dynamics::difference(&model, &q, &q1).unwrap();
        prop_assert!(close(&back, &v, 1e-9), "{} vs {}", back, v);
        let again = dynamics::integrate(&model, &q, &back, 1.0).unwrap();
        prop_assert!(close(&again, &q1, 1e-9));
        // q̇ from v is the time derivative of q ⊕ v t at t = 0.
        let hstep = 1e-6;
        let fd = (dynamics::integrate(&model, &q, &v, hstep).unwrap() - dynamics::integrate(&model, &q, &v, -hstep).unwrap()) / (2.0 * hstep);
        let qdot = dynamics::qdot_from_v(&model, &q, &v).unwrap();
        prop_assert!(close(&fd, &qdot, 1e-6), "{} vs {}", fd, qdot);
        // Floating-joint rotations stay unit.
        for (i, j) in model.joints.iter().enumerate() {
            if matches!(j.kind, JointKind::Floating) {
                let r = dynamics::configuration::floating_rotation_matrix(&model, i, &q1).unwrap();
                prop_assert!((r.matrix() * r.matrix().transpose() - Matrix3::identity()).norm() < 1e-12);
                let n: f64 = (3..7).map(|k| q1[j.idx_q + k].powi(2)).sum();
                prop_assert!((n - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn generalized_force_is_jacobian_transpose((model, q, _v, _a, xs) in case()) {
        let mut d = Draw { xs: &xs, at: 3 };
        let f = model.frames.len() - 1;
        let point = d.vec3(0.2);
        let force = d.vec3(10.0);
        let gf = dynamics::point_force_generalized(&model, &q, f, &point, &force).unwrap();
        // Virtual work: for any v, v·(Jᵀ f) = (J v)·f.
        let jl = dynamics::frame_jacobian_linear(&model, &q, f, &point).unwrap();
        let v = random_v(&model, &mut d, 1.0);
        prop_assert!((gf.dot(&v) - (&jl * &v).dot(&force)).abs() < 1e-10 * (1.0 + gf.norm() * v.norm()));
    }
}

#[test]
fn damping_and_coordinate_force() {
    let xs: Vec<f64> = (0..300)
        .map(|i| ((i * 37 % 101) as f64 / 50.5) - 1.0)
        .collect();
    let model = random_model(4, 0, &xs);
    let v = DVector::from_fn(model.nv, |i, _| i as f64 + 1.0);
    let tf = dynamics::joint_damping_torque(&model, &v).unwrap();
    for j in &model.joints {
        assert_eq!(tf[j.idx_v], -j.damping * v[j.idx_v]);
    }
    let e = dynamics::coordinate_force(&model, 2, 3.5).unwrap();
    assert_eq!(e.sum(), 3.5);
    assert_eq!(e[2], 3.5);
    assert!(dynamics::coordinate_force(&model, model.nv, 1.0).is_err());
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let xs: Vec<f64> = (0..300)
        .map(|i| ((i * 53 % 97) as f64 / 48.5) - 1.0)
        .collect();
    let model = random_model(3, 2, &xs);
    let mut ws = Workspace::new(&model).unwrap();
    // wrong lengths
    assert!(ws
        .mass_matrix(&model, &DVector::zeros(model.nq + 1))
        .is_err());
    assert!(ws
        .nonlinear_effects(&model, &model.neutral(), &DVector::zeros(1), &G)
        .is_err());
    // zero quaternion
    let q = DVector::zeros(model.nq);
    assert!(matches!(
        ws.mass_matrix(&model, &q),
        Err(dynamics::DynamicsError::BadQuaternion { .. })
    ));
    // frame out of range, J̇v before the velocity stage
    ws.forward_kinematics(&model, &model.neutral()).unwrap();
    assert!(ws.frame_placement(&model, 999).is_err());
    assert!(ws
        .frame_jdot_v_linear(&model, 0, &Vector3::zeros())
        .is_err());
    // a workspace for another model
    let other = random_model(5, 0, &xs);
    assert!(ws.mass_matrix(&other, &other.neutral()).is_err());
    // an inconsistent hand-built model
    let mut broken = model.clone();
    broken.joints[1].parent = 7;
    assert!(Workspace::new(&broken).is_err());
    // a massless chain: H singular, forward dynamics fails cleanly, snapshot reports null
    let mut massless = model.clone();
    for b in &mut massless.bodies {
        b.mass = 0.0;
        b.inertia = Matrix3::zeros();
    }
    let z = DVector::zeros(model.nv);
    // The error names the first coordinate that moves no mass.
    match dynamics::forward_dynamics(&massless, &model.neutral(), &z, &z, &G) {
        Err(dynamics::DynamicsError::MasslessJoint { joint, .. }) => {
            assert_eq!(joint, model.joints[0].name)
        }
        other => panic!("{other:?}"),
    }
    let snap = dynamics::snapshot(&massless, &model.neutral(), &z, &z, &z, &G).unwrap();
    assert!(snap.forward_dynamics.is_none());
    // constrained solve: non-finite input and wrong sizes
    let h = DMatrix::<f64>::identity(2, 2);
    let j = DMatrix::from_row_slice(1, 2, &[f64::NAN, 0.0]);
    assert!(dynamics::constrained_forward_dynamics(
        &h,
        &DVector::zeros(2),
        &j,
        &DVector::zeros(1),
        1e-10
    )
    .is_err());
    assert!(dynamics::constrained_forward_dynamics(
        &h,
        &DVector::zeros(3),
        &h,
        &DVector::zeros(2),
        1e-10
    )
    .is_err());
    // No constraints: the unconstrained solution.
    let sol = dynamics::constrained_forward_dynamics(
        &(h.clone() * 2.0),
        &DVector::from_vec(vec![2.0, 4.0]),
        &DMatrix::zeros(0, 2),
        &DVector::zeros(0),
        1e-10,
    )
    .unwrap();
    assert_eq!(sol.rank, 0);
    assert!((sol.qdd - DVector::from_vec(vec![1.0, 2.0])).norm() < 1e-15);
}
