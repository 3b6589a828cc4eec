//! The linearization stage on the paper's robots (issue 4's "done when").

use hinfgen::linearize::{linearize, Linearization, LinearizeError, LinearizeOptions, StaticModel};
use hinfgen::model::Model;
use hinfgen::spec::Spec;
use nalgebra::DMatrix;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn model(urdf: &str) -> Model {
    hinfgen::urdf::load_file(format!("{ROOT}/robots/{urdf}.urdf"))
        .unwrap()
        .model
}

fn run(
    urdf: &str,
    spec_text: &str,
    opts: &LinearizeOptions,
) -> Result<Linearization, LinearizeError> {
    let m = model(urdf);
    let spec = Spec::from_toml("test.toml", spec_text)
        .unwrap()
        .check(&m)
        .unwrap();
    linearize(&m, &spec, opts)
}

fn robot_spec(name: &str) -> String {
    std::fs::read_to_string(format!("{ROOT}/robots/{name}.toml")).unwrap()
}

/// The shipped spec as it was before issue 15 (the paper's output z = 1ᵀr + 1ᵀe, no loads,
/// no decay-rate bound): the numbers of docs/method.md §8 are for it.
pub(crate) fn ones_spec(name: &str) -> String {
    std::fs::read_to_string(format!("{ROOT}/tests/fixtures/specs/{name}_ones.toml")).unwrap()
}

fn assert_close(what: &str, got: &DMatrix<f64>, printed: &[f64], cols: usize, tol: f64) {
    let want = DMatrix::from_row_slice(printed.len() / cols, cols, printed);
    assert_eq!(got.shape(), want.shape(), "{what}");
    let err = (got - &want).abs().max();
    assert!(
        err <= tol,
        "{what}: max deviation {err:.2e} > {tol:.0e}\n{got:.5}"
    );
}

/// Whether `printed` is `x` rounded or truncated to two decimals: the paper (Section
/// 7.1) prints every matrix to two decimals and does both (0.97 and 1.28 are truncations
/// of 0.9777 and 1.2858, 0.41 and 0.54 roundings of 0.4095 and 0.5368).
fn two_decimals_of(x: f64, printed: f64) -> bool {
    let rounded = (x * 100.0).round() / 100.0;
    let truncated = (x * 100.0).trunc() / 100.0;
    (rounded - printed).abs() < 1e-9 || (truncated - printed).abs() < 1e-9
}

/// The digits the paper itself prints (its text lost the minus signs; docs/method.md §8 restores
/// them): every entry of Nᵀ, A_r, A_ρ, B, D₁ and K_ρ is reproduced, with the paper's
/// one-sided scheme and its N.
#[test]
fn three_link_paper_reproduces_the_papers_two_decimal_matrices() {
    let spec = std::fs::read_to_string(format!(
        "{ROOT}/tests/fixtures/specs/three_link_paper_full.toml"
    ))
    .unwrap();
    let lin = run("three_link_paper", &spec, &LinearizeOptions::default()).unwrap();
    let un = lin.unreduced.as_ref().expect("the full model reduces");
    let cases: [(&str, DMatrix<f64>, &[f64]); 6] = [
        (
            "Nᵀ",
            lin.null_basis.transpose(),
            &[
                -0.54, 0.61, 0.50, -0.17, 0.19, 0.16, //
                0.17, -0.19, -0.16, -0.54, 0.61, 0.50,
            ],
        ),
        ("A_r", lin.model.a_r.clone(), &[0.71, 0.97, 1.28, -0.07]),
        (
            "A_rho",
            un.model.a_rho.clone(),
            &[0.00, 8.56, 0.00, -0.41, 0.00, 27.39, 0.00, -1.31],
        ),
        ("B", lin.model.b.clone(), &[-0.11, -0.34]),
        ("D1", lin.model.d1.clone(), &[0.04, 0.13]),
        ("K_rho", un.k_rho.clone(), &[0.00, 79.32, 0.00, -3.79]),
    ];
    for (what, got, printed) in cases {
        assert_eq!(got.len(), printed.len(), "{what}");
        // Row-major, as printed.
        let got_rows: Vec<f64> = got.transpose().iter().copied().collect();
        for (i, (&x, &p)) in got_rows.iter().zip(printed).enumerate() {
            assert!(
                two_decimals_of(x, p),
                "{what}[{i}] = {x:.5} is neither rounded nor truncated to the printed {p}"
            );
        }
    }
}

/// docs/method.md §8's printed matrices with the paper's N (printed, restored onto null(G)) and
/// its R (LAPACK's order and signs). Observed agreement: N exact to its printed digits,
/// A_r within 3.1e-4, B and D₁ within 5e-5, A_ρ within 5e-4 (1.6e-4 relative), K_ρ to
/// its printed digits. The last digit of A_r differs by up to 3 units; central and
/// one-sided differences agree with each other to 3e-5 there. These four-digit values
/// are docs/method.md's, not the paper's (which prints two decimals, matched exactly by the test
/// above); the authors' published code (SRD) was read and computes the model used here
/// (same inertia, damping, gravity, q₀, pseudoinverse KKT, steps), and an independent
/// Python implementation of it gives our digits, so the source of the 4th digit is
/// unknown.
#[test]
fn three_link_paper_reproduces_the_printed_matrices() {
    let spec = std::fs::read_to_string(format!(
        "{ROOT}/tests/fixtures/specs/three_link_paper_full.toml"
    ))
    .unwrap();
    let lin = run("three_link_paper", &spec, &LinearizeOptions::default()).unwrap();
    assert_close(
        "Nᵀ",
        &lin.null_basis.transpose(),
        &[
            -0.5368, 0.6062, 0.5053, -0.1678, 0.1895, 0.1580, //
            0.1678, -0.1895, -0.1580, -0.5368, 0.6062, 0.5053,
        ],
        6,
        5e-5,
    );
    assert_close(
        "A_r",
        &lin.model.a_r,
        &[0.7144, 0.9777, 1.2855, -0.0714],
        2,
        3.5e-4,
    );
    assert_close("B", &lin.model.b, &[-0.1079, -0.3453], 1, 6e-5);
    assert_close("D1", &lin.model.d1, &[0.0415, 0.1329], 1, 6e-5);
    let un = lin
        .unreduced
        .as_ref()
        .expect("the full model reduces one direction");
    assert_close(
        "A_rho",
        &un.model.a_rho,
        &[0.0, 8.5626, 0.0, -0.4096, 0.0, 27.3915, 0.0, -1.3103],
        4,
        6e-4,
    );
    assert_close("K_rho", &un.k_rho, &[0.0, 79.32, 0.0, -3.79], 4, 6e-3);
}

/// The paper's sensors (q₁, q₂, q₃, q̇₁ + q̇₂) with its velocity-level static states:
/// docs/method.md §7's diagnosis on the model as the paper writes it, and a detectable model
/// once the invisible direction is removed.
#[test]
fn three_link_paper_full_static_states_are_diagnosed_then_reduced() {
    let lin = run(
        "three_link_paper",
        &robot_spec("three_link_paper"),
        &LinearizeOptions {
            static_model: Some(StaticModel::Full),
            ..Default::default()
        },
    )
    .unwrap();
    let un = lin.unreduced.as_ref().unwrap();
    assert_eq!(un.model.n_rho(), 4);
    assert!(!un.checks.detectable);
    assert_eq!(un.checks.undetectable_modes.len(), 1);
    let mode = &un.checks.undetectable_modes[0];
    // The data: the normal velocity of joint 3, with the contacts moving (not moved).
    assert!(mode.direction.terms.iter().any(|(n, _)| n == "v.joint3"));
    assert!(mode.shift.moving.is_some() && mode.shift.moved.is_none());
    let text = mode.to_string();
    assert!(
        text.contains("v.joint3") && text.contains("contacts moving"),
        "{text}"
    );
    assert_eq!(un.checks.unobservable_static_directions.len(), 1);
    assert!(lin.checks.detectable && lin.checks.stabilizable);
    assert_eq!(lin.model.n_rho(), 3);
    assert_eq!(lin.checks.removed.len(), 1);
}

#[test]
fn three_link_paper_position_static_states_are_detectable_as_is() {
    let lin = run(
        "three_link_paper",
        &robot_spec("three_link_paper"),
        &LinearizeOptions::default(),
    )
    .unwrap();
    assert_eq!((lin.model.n_r(), lin.model.n_rho()), (2, 2));
    assert!(lin.unreduced.is_none());
    assert!(lin.checks.detectable && lin.checks.stabilizable);
}

#[test]
fn quadruped_dimensions_equilibrium_and_checks() {
    let full = run(
        "quadruped",
        &ones_spec("quadruped"),
        &LinearizeOptions {
            static_model: Some(StaticModel::Full),
            ..Default::default()
        },
    )
    .unwrap();
    let un = full.unreduced.as_ref().unwrap();
    assert_eq!((full.model.n_r(), un.model.n_rho()), (6, 8));
    assert!(!un.checks.detectable);

    let lin = run(
        "quadruped",
        &ones_spec("quadruped"),
        &LinearizeOptions::default(),
    )
    .unwrap();
    assert_eq!(lin.model.n_r(), 6);
    assert_eq!(lin.unreduced.as_ref().unwrap().model.n_rho(), 4);
    // docs/method.md §8: minimum-norm equilibrium torques and the eigenvalues of A_r.
    let u0 = [-3.649, -10.359, -2.237, -13.185];
    for (g, w) in lin.u0.iter().zip(u0) {
        assert!((g - w).abs() < 5e-4, "u0 {g} vs {w}");
    }
    assert!(lin.drift.norm() < 1e-9, "drift {}", lin.drift.norm());
    let mut eig: Vec<f64> = lin
        .model
        .a_r
        .complex_eigenvalues()
        .iter()
        .map(|c| c.re)
        .collect();
    eig.sort_by(f64::total_cmp);
    for (g, w) in eig.iter().zip([-8.75, -6.53, -4.37, 4.37, 6.53, 8.75]) {
        assert!((g - w).abs() < 5e-3, "eig {g} vs {w}");
    }
    // The whole robot moved with its feet (x and z) is invisible and inert: removed.
    assert_eq!(lin.checks.removed.len(), 2);
    assert!(
        lin.checks.removed[0]
            .to_string()
            .starts_with("1.00·q.base_x"),
        "{}",
        lin.checks.removed[0]
    );
    assert!(
        lin.checks.removed[1]
            .to_string()
            .starts_with("1.00·q.base_z"),
        "{}",
        lin.checks.removed[1]
    );
    assert!(lin.checks.detectable && lin.checks.stabilizable);
    assert_eq!(lin.checks.reduced_n_rho, 2);
}

#[test]
fn off_manifold_operating_point_fails_then_projects() {
    let spec = robot_spec("three_link_paper").replace(
        "axes = [\"y\", \"z\"]",
        "axes = [\"y\", \"z\"]\ntarget = [0.0, -0.25, 0.8]",
    );
    let err = run("three_link_paper", &spec, &LinearizeOptions::default()).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, LinearizeError::OffManifold(_)), "{text}");
    assert!(text.contains("tip.y") || text.contains("tip.z"), "{text}");
    let lin = run(
        "three_link_paper",
        &spec,
        &LinearizeOptions {
            project: true,
            ..Default::default()
        },
    )
    .unwrap();
    let moved = lin.projected_by.unwrap();
    assert!(moved > 1e-3, "moved {moved}");
    // The reported distance is the one between the spec's q₀ and the projected one (all
    // revolute joints here, so a plain difference of angles).
    let start = [
        std::f64::consts::PI / 4.0,
        -2.0 * std::f64::consts::PI / 3.0,
        0.7 * std::f64::consts::PI,
    ];
    let dist = (0..3)
        .map(|i| (lin.q0[i] - start[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(
        (moved - dist).abs() < 1e-12,
        "moved {moved} vs ‖q − q₀‖ {dist}"
    );
    assert!(
        lin.manifold_residual.0 < 1e-12,
        "{:?}",
        lin.manifold_residual
    );
}

#[test]
fn redundant_constraint_rows_are_handled_by_rank() {
    let spec = ones_spec("quadruped").replace(
        "[[constraint]]\nname = \"front_foot\"",
        "[[constraint]]\nname = \"back_foot_again\"\nkind = \"pin\"\nlink = \"back_foot\"\naxes = [\"x\"]\n\n[[constraint]]\nname = \"front_foot\"",
    );
    let lin = run("quadruped", &spec, &LinearizeOptions::default()).unwrap();
    assert_eq!(lin.constraint_rows.len(), 5);
    assert_eq!(lin.decomposition.rank_j, 4);
    assert_eq!(lin.model.n_r(), 6);
    let plain = run(
        "quadruped",
        &ones_spec("quadruped"),
        &LinearizeOptions::default(),
    )
    .unwrap();
    assert!((&lin.model.a_r - &plain.model.a_r).abs().max() < 1e-7);
}

/// Eigenvalues of A_r do not depend on the basis chosen inside null(G).
#[test]
fn eigenvalues_of_a_r_are_basis_invariant() {
    let spec = ones_spec("three_link");
    let a = run("three_link", &spec, &LinearizeOptions::default()).unwrap();
    // Rotate N by 0.7 rad inside its span and hand it back as a user basis.
    let (c, s) = (0.7f64.cos(), 0.7f64.sin());
    let rot = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]);
    let n2 = &a.null_basis * rot;
    let rows: Vec<String> = (0..n2.nrows())
        .map(|i| format!("[{:?}, {:?}]", n2[(i, 0)], n2[(i, 1)]))
        .collect();
    let spec2 = spec.replace(
        "[linearization]",
        &format!("[linearization]\nbasis = [{}]", rows.join(", ")),
    );
    let b = run("three_link", &spec2, &LinearizeOptions::default()).unwrap();
    let mut ea: Vec<f64> = a
        .model
        .a_r
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .collect();
    let mut eb: Vec<f64> = b
        .model
        .a_r
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .collect();
    ea.sort_by(f64::total_cmp);
    eb.sort_by(f64::total_cmp);
    for (x, y) in ea.iter().zip(&eb) {
        assert!((x - y).abs() < 1e-7 * x.abs().max(1.0), "{ea:?} vs {eb:?}");
    }
    assert!(
        (&a.model.a_r - &b.model.a_r).abs().max() > 1e-3,
        "the basis really changed"
    );
}

#[test]
fn a_wrong_user_basis_is_rejected_with_the_reason() {
    let spec = ones_spec("three_link").replace(
        "[linearization]",
        "[linearization]\nbasis = [[1, 0], [0, 1], [0, 0], [0, 0], [0, 0], [0, 0]]",
    );
    let err = run("three_link", &spec, &LinearizeOptions::default()).unwrap_err();
    assert!(matches!(err, LinearizeError::Basis(_)));
    assert!(err.to_string().contains("leaves its subspace"), "{err}");
}

#[test]
fn json_has_the_documented_keys() {
    let lin = run(
        "quadruped",
        &ones_spec("quadruped"),
        &LinearizeOptions::default(),
    )
    .unwrap();
    let j = lin.to_json();
    for key in [
        "n_r", "n_rho", "N", "R", "A_r", "A_rho", "B", "D1", "C", "D2", "C1", "C2", "D3", "K_rho",
        "u0", "drift", "rank",
    ] {
        assert!(!j[key].is_null(), "{key}");
    }
    for key in [
        "stabilizable",
        "detectable",
        "unobservable_static_directions",
        "reduced_n_rho",
    ] {
        assert!(!j["checks"][key].is_null(), "checks.{key}");
    }
    assert_eq!(j["n_r"], 6);
    assert_eq!(j["rank"], 4);
}

/// rank G, measured on G's own SVD, is 2 rank J on every shipped robot (holonomic
/// constraints: J_v null(J) ⊆ range(J)), and the bases have the dimensions it implies.
#[test]
fn rank_of_g_is_twice_rank_of_j() {
    for name in ["three_link_paper", "three_link", "quadruped"] {
        let lin = run(name, &robot_spec(name), &LinearizeOptions::default()).unwrap();
        let d = &lin.decomposition;
        let sv = d.g.clone().svd(false, false).singular_values;
        let tol = 1e-9 * sv.max();
        let rank = sv.iter().filter(|&&s| s > tol).count();
        assert_eq!(d.rank_g, rank, "{name}: rank G");
        assert_eq!(d.rank_g, 2 * d.rank_j, "{name}");
        assert_eq!(
            d.null_basis.ncols(),
            d.g.ncols() - d.rank_g,
            "{name}: dim null(G)"
        );
    }
}
