//! Exact linearization (implicit differentiation of the KKT system with derivatives from
//! the symbolic graph) against central differences, on every robot in `robots/`.

use std::path::Path;

use hinfgen::dynamics;
use hinfgen::dynamics::RobotPlant;
use hinfgen::linearize::exact::ExactModel;
use hinfgen::linearize::{linearize, ConstrainedPlant, LinearizeOptions, Method};
use nalgebra::{DMatrix, DVector};

const ROBOTS: [&str; 3] = ["three_link_paper", "three_link", "quadruped"];

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    if a.shape() != b.shape() {
        return f64::INFINITY;
    }
    if a.is_empty() {
        return 0.0;
    }
    (a - b).amax() / b.amax().max(1.0)
}

/// A_ρ Sᵀ with S = [R; Λ] the static directions (physical rows, then load rows): the
/// same for any orthonormal choice of the basis inside their span.
fn static_map(l: &hinfgen::linearize::Linearization) -> DMatrix<f64> {
    let (r, lam) = (&l.static_basis, &l.load_basis);
    let mut s = DMatrix::zeros(r.nrows() + lam.nrows(), r.ncols());
    s.view_mut((0, 0), r.shape()).copy_from(r);
    s.view_mut((r.nrows(), 0), lam.shape()).copy_from(lam);
    &l.model.a_rho * s.transpose()
}

fn robot(name: &str) -> hinfgen::inputs::Inputs {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
    hinfgen::inputs::load(&dir.join(format!("{name}.urdf")), None).unwrap()
}

#[test]
fn exact_matches_central_on_every_robot() {
    for name in ROBOTS {
        let inp = robot(name);
        let model = &inp.urdf.model;
        let run = |m: Method| {
            let opts = LinearizeOptions {
                method: Some(m),
                ..LinearizeOptions::default()
            };
            linearize(model, &inp.spec, &opts).unwrap()
        };
        let (e, c) = (run(Method::Exact), run(Method::Central));
        assert_eq!(e.method, Method::Exact);
        let errs = [
            ("A_r", rel(&e.model.a_r, &c.model.a_r)),
            // A_ρ in the basis-free form A_ρ [R; Λ]ᵀ: with loads the reduction may pick
            // another orthonormal basis of the same static subspace for each method.
            ("A_rho", rel(&static_map(&e), &static_map(&c))),
            ("B", rel(&e.model.b, &c.model.b)),
            ("D1", rel(&e.model.d1, &c.model.d1)),
        ];
        println!("{name}: {errs:?}");
        for (what, err) in errs {
            assert!(err < 1e-6, "{name} {what}: {err:e}");
        }
    }
}

/// ∂ψ/∂(δq, v, u, w) by central differences of the plant's own ψ.
fn central(
    plant: &RobotPlant,
    q: &DVector<f64>,
    v: &DVector<f64>,
    u: &DVector<f64>,
) -> [DMatrix<f64>; 4] {
    let (nv, nu, nw) = (plant.nv(), plant.nu(), plant.nw());
    let w0 = DVector::zeros(nw);
    let h = 1e-5;
    let psi = |dq: &DVector<f64>, dv: &DVector<f64>, du: &DVector<f64>, dw: &DVector<f64>| {
        plant
            .acceleration(&plant.integrate(q, dq), &(v + dv), &(u + du), &(&w0 + dw))
            .unwrap()
    };
    let col = |which: usize, k: usize| {
        let n = [nv, nv, nu, nw][which];
        let mut e = DVector::zeros(n);
        e[k] = h;
        let z = |m: usize| DVector::zeros(m);
        let args = |s: f64| {
            let mut a = [z(nv), z(nv), z(nu), z(nw)];
            a[which] = &e * s;
            a
        };
        let [a, b, c, d] = args(1.0);
        let p = psi(&a, &b, &c, &d);
        let [a, b, c, d] = args(-1.0);
        let m = psi(&a, &b, &c, &d);
        (p - m) / (2.0 * h)
    };
    let mat = |which: usize, n: usize| {
        let mut out = DMatrix::zeros(nv, n);
        for k in 0..n {
            out.set_column(k, &col(which, k));
        }
        out
    };
    [mat(0, nv), mat(1, nv), mat(2, nu), mat(3, nw)]
}

/// A moving point on the manifold: v in null(J), a non-zero u; optionally a duplicated
/// (redundant) constraint row.
fn check_moving_point(name: &str, redundant: bool) -> f64 {
    let inp = robot(name);
    let model = &inp.urdf.model;
    let q0 = DVector::from_vec(inp.spec.q0.clone());
    let mut plant = RobotPlant::new(model, &inp.spec, &q0).unwrap();
    if redundant {
        let r = plant.rows[0].clone();
        plant.rows.push(r);
        plant.row_names.push("duplicate".into());
    }
    let j = plant.constraint_jacobian(&q0);
    let svd = (j.transpose() * &j).svd(false, true);
    let vt = svd.v_t.unwrap();
    let rank = svd.singular_values.iter().filter(|s| **s > 1e-9).count();
    assert_eq!(rank, j.nrows() - usize::from(redundant));
    // null(J) = last rows of Vᵀ
    let mut v = DVector::zeros(model.nv);
    for (k, r) in (rank..model.nv).enumerate() {
        v += vt.row(r).transpose() * (0.7 - 0.3 * k as f64);
    }
    assert!((&j * &v).norm() < 1e-10);
    let u = DVector::from_fn(plant.nu(), |i, _| 1.5 - 0.8 * i as f64);
    let exact = ExactModel::new(&plant).unwrap();
    let d = exact
        .psi_jacobians(&q0, &v, &u, &DVector::zeros(plant.nw()))
        .unwrap();
    let c = central(&plant, &q0, &v, &u);
    let errs = [
        rel(&d.dq, &c[0]),
        rel(&d.dv, &c[1]),
        rel(&d.du, &c[2]),
        rel(&d.dw, &c[3]),
    ];
    println!(
        "{name} (moving{}): {errs:?}",
        if redundant { ", redundant row" } else { "" }
    );
    let acc = plant
        .acceleration(&q0, &v, &u, &DVector::zeros(plant.nw()))
        .unwrap();
    assert!((&acc - &d.qdd).amax() < 1e-12);
    errs.into_iter().fold(0.0, f64::max)
}

#[test]
fn psi_jacobians_match_central_differences_at_a_moving_point() {
    for name in ROBOTS {
        let worst = check_moving_point(name, false);
        assert!(worst < 1e-6, "{name}: {worst:e}");
    }
}

#[test]
fn redundant_constraint_rows() {
    for name in ["three_link", "quadruped"] {
        let worst = check_moving_point(name, true);
        assert!(worst < 1e-6, "{name}: {worst:e}");
    }
}

#[test]
fn exact_refuses_a_plant_without_a_model() {
    struct Toy;
    impl ConstrainedPlant for Toy {
        fn nv(&self) -> usize {
            1
        }
        fn nu(&self) -> usize {
            1
        }
        fn nw(&self) -> usize {
            0
        }
        fn nc(&self) -> usize {
            0
        }
        fn integrate(&self, q: &DVector<f64>, dq: &DVector<f64>) -> DVector<f64> {
            q + dq
        }
        fn constraint(&self, _q: &DVector<f64>) -> DVector<f64> {
            DVector::zeros(0)
        }
        fn constraint_jacobian(&self, _q: &DVector<f64>) -> DMatrix<f64> {
            DMatrix::zeros(0, 1)
        }
        fn constraint_jdot_v(&self, _q: &DVector<f64>, _v: &DVector<f64>) -> DVector<f64> {
            DVector::zeros(0)
        }
        fn acceleration(
            &self,
            _q: &DVector<f64>,
            _v: &DVector<f64>,
            u: &DVector<f64>,
            _w: &DVector<f64>,
        ) -> Result<DVector<f64>, hinfgen::dynamics::DynamicsError> {
            Ok(u.clone())
        }
    }
    let op = hinfgen::linearize::OperatingPoint {
        q: DVector::zeros(1),
        v: DVector::zeros(1),
        u: DVector::zeros(1),
    };
    let n = DMatrix::identity(2, 2);
    let r = DMatrix::zeros(2, 0);
    let e = hinfgen::linearize::scheme::project(&Toy, &op, &n, &r, Method::Exact);
    assert!(e.unwrap_err().to_string().contains("central"));
    let _ = dynamics::DEFAULT_RANK_TOLERANCE;
}
