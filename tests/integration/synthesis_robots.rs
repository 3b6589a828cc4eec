//! Synthesis and verification on the shipped robots (issues 5 and 6).

use hinfgen::design::{design, design_gains, DesignError, DesignOptions};
use hinfgen::linalg::spectral_norm;
use hinfgen::linearize::StaticModel;
use hinfgen::model::Model;
use hinfgen::spec::{CheckedSpec, Spec};
use hinfgen::synthesis::search::{log_points, SearchKind};
use hinfgen::synthesis::solve;

use super::linearize_robots::ones_spec;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

pub(crate) fn load(urdf: &str, spec_text: &str) -> (Model, CheckedSpec) {
    let model = hinfgen::urdf::load_file(format!("{ROOT}/robots/{urdf}.urdf"))
        .unwrap()
        .model;
    let spec = Spec::from_toml("test.toml", spec_text)
        .unwrap()
        .check(&model)
        .unwrap();
    (model, spec)
}

pub(crate) fn robot_spec(name: &str) -> String {
    std::fs::read_to_string(format!("{ROOT}/robots/{name}.toml")).unwrap()
}

/// Every accepted design: the closed loop is Hurwitz, its independently computed H∞
/// norm is below γ, the e^{−t} response ratio is below the norm, and the gain bounds hold.
/// The figures a design prints, recomputed by other means: nalgebra's SVD for the gain and
/// residual norms (hinfgen uses its own Jacobi SVD), and the closed loop built here in
/// (r, x̂) coordinates (hinfgen builds eq. 32 in (r, e)) for the poles and the H∞ peak.
pub(crate) fn check_figures_independently(d: &hinfgen::design::Design) {
    use nalgebra::{Complex, DMatrix};
    let v = &d.verification;
    let m = &d.linearization.model;
    let g = &d.gains;
    let smax = |a: &DMatrix<f64>| a.clone().svd(false, false).singular_values.max();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-300);
    assert!(rel(v.gain_norm_kr, smax(&g.k_r)) < 1e-10, "‖K_r‖");
    assert!(rel(v.gain_norm_l, smax(&g.l)) < 1e-10, "‖L‖");
    let resid = smax(&(&m.a_rho + &m.b * &g.k_rho));
    assert!(
        (v.rho_residual - resid).abs() <= 1e-10 * (1.0 + smax(&m.a_rho)),
        "ρ residual"
    );

    // ṙ = A_r r + B K x̂ + D₁ w;  x̂̇ = (A_c + B̄K − L C E) x̂ + L C_r r + L D₂ w;
    // z = (C₁ + C₂,r) r + (D₁₂ K − C₂) x̂ + D₃ w.
    let (nr, n) = (m.n_r(), m.n());
    let mut k = DMatrix::zeros(m.n_u(), n);
    k.view_mut((0, 0), (m.n_u(), nr)).copy_from(&g.k_r);
    k.view_mut((0, nr), (m.n_u(), m.n_rho()))
        .copy_from(&g.k_rho);
    let mut bbar = DMatrix::zeros(n, m.n_u());
    bbar.view_mut((0, 0), (nr, m.n_u())).copy_from(&m.b);
    let cr = m.ce.columns(0, nr).into_owned();
    let mut a = DMatrix::zeros(nr + n, nr + n);
    a.view_mut((0, 0), (nr, nr)).copy_from(&m.a_r);
    a.view_mut((0, nr), (nr, n)).copy_from(&(&m.b * &k));
    a.view_mut((nr, 0), (n, nr)).copy_from(&(&g.l * &cr));
    a.view_mut((nr, nr), (n, n))
        .copy_from(&(m.a_c() + &bbar * &k - &g.l * &m.ce));
    let mut b = DMatrix::zeros(nr + n, m.n_w());
    b.view_mut((0, 0), (nr, m.n_w())).copy_from(&m.d1);
    b.view_mut((nr, 0), (n, m.n_w())).copy_from(&(&g.l * &m.d2));
    let mut c = DMatrix::zeros(m.n_z(), nr + n);
    c.view_mut((0, 0), (m.n_z(), nr))
        .copy_from(&(&m.c1 + m.c2.columns(0, nr)));
    c.view_mut((0, nr), (m.n_z(), n))
        .copy_from(&(&m.d12 * &k - &m.c2));
    let eig = a.clone().complex_eigenvalues();
    let fastest = eig.iter().map(|l| l.norm()).fold(0.0f64, f64::max);
    let abscissa = eig.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
    assert!(
        rel(v.fastest_pole, fastest) < 1e-6,
        "fastest pole {} vs {fastest}",
        v.fastest_pole
    );
    assert!(
        (v.spectral_abscissa - abscissa).abs() < 1e-6 * fastest,
        "max Re λ {} vs {abscissa}",
        v.spectral_abscissa
    );
    // σ_max(C (jωI − A)⁻¹ B + D) at the reported peak is the norm, and no grid point exceeds it.
    let sigma = |w: f64| {
        let ac = a.map(|x| Complex::new(-x, 0.0))
            + DMatrix::from_diagonal_element(nr + n, nr + n, Complex::new(0.0, w));
        let x = ac
            .lu()
            .solve(&b.map(|x| Complex::new(x, 0.0)))
            .expect("jω is no pole");
        let gjw = c.map(|x| Complex::new(x, 0.0)) * x + m.d3.map(|x| Complex::new(x, 0.0));
        gjw.svd(false, false).singular_values.max()
    };
    let norm = v.hinf_norm.unwrap();
    let peak = v.peak_frequency.unwrap();
    assert!(
        rel(sigma(peak), norm) < 1e-6,
        "σ at the peak {} vs ‖T‖∞ {norm}",
        sigma(peak)
    );
    for i in 0..200 {
        let w = 10f64.powf(-3.0 + 6.0 * i as f64 / 199.0);
        assert!(
            sigma(w) <= norm * (1.0 + 1e-8),
            "σ({w}) = {} > ‖T‖∞ {norm}",
            sigma(w)
        );
    }
}

pub(crate) fn check_design(d: &hinfgen::design::Design, kr: Option<f64>, kl: Option<f64>) {
    let v = &d.verification;
    assert!(v.passed, "{:?}", v.failure);
    assert!(v.spectral_abscissa < 0.0);
    let norm = v.hinf_norm.unwrap();
    assert!(
        norm <= d.gamma() * (1.0 + 1e-6),
        "‖T‖∞ = {norm} > γ = {}",
        d.gamma()
    );
    let ratio = v.l2_ratio_exp.unwrap();
    assert!(
        ratio <= norm * (1.0 + 1e-6),
        "L2 ratio {ratio} > ‖T‖∞ {norm}"
    );
    check_figures_independently(d);
    if let Some(k) = kr {
        let g = spectral_norm(&d.gains.k_r);
        assert!(g <= k * (1.0 + 1e-6), "‖K_r‖ = {g} > {k}");
    }
    if let Some(k) = kl {
        assert!(spectral_norm(&d.gains.l) <= k * (1.0 + 1e-6));
    }
}

#[test]
fn three_link_paper_sensors_position_static_states_give_a_verified_gamma() {
    let (m, s) = load("three_link_paper", &robot_spec("three_link_paper"));
    let d = design(&m, &s, &DesignOptions::from_spec(&s), |_, _| {}).unwrap();
    check_design(&d, Some(200.0), Some(50.0));
    assert_eq!(d.linearization.model.n_rho(), 2);
}

#[test]
fn three_link_paper_full_static_states_unreduced_is_the_method7_diagnosis() {
    let (m, s) = load("three_link_paper", &robot_spec("three_link_paper"));
    let mut opts = DesignOptions::from_spec(&s);
    opts.linearize.static_model = Some(StaticModel::Full);
    let d = design(&m, &s, &opts, |_, _| {}).unwrap();
    // As the paper writes it, the velocity static state the sensors miss makes the
    // problem undetectable (no γ exists for any ε) ...
    let un = d.linearization.unreduced.as_ref().unwrap();
    assert!(!un.checks.detectable);
    // ... and with that direction removed the reduced problem is well posed.
    check_design(&d, Some(200.0), Some(50.0));
    assert_eq!(d.linearization.model.n_rho(), 3);
}

#[test]
fn three_link_paper_with_a_qdot3_sensor_gives_a_verified_gamma() {
    let spec = robot_spec("three_link_paper").replace(
        "[[disturbance]]",
        "[[sensor]]\nname = \"v3\"\nrow = { \"v.joint3\" = 1.0 }\nnoise = 0.01\n\n[[disturbance]]",
    );
    let (m, s) = load("three_link_paper", &spec);
    assert_eq!(s.sensors.len(), 5);
    let mut opts = DesignOptions::from_spec(&s);
    opts.linearize.static_model = Some(StaticModel::Full);
    let d = design(&m, &s, &opts, |_, _| {}).unwrap();
    assert!(
        d.linearization.unreduced.is_none(),
        "q̇₃ makes every static state visible"
    );
    check_design(&d, Some(200.0), Some(50.0));
}

#[test]
fn quadruped_encoders_and_imu_give_a_verified_gamma() {
    let (m, s) = load("quadruped", &ones_spec("quadruped"));
    let d = design(&m, &s, &DesignOptions::from_spec(&s), |_, _| {}).unwrap();
    check_design(&d, Some(100.0), Some(50.0));
    assert_eq!(d.linearization.checks.removed.len(), 2);
    // implementable at 1 kHz: the fastest pole far below the sample rate
    assert!(d.verification.fastest_pole < 2.0 * std::f64::consts::PI * 1000.0 / 10.0);
}

#[test]
fn an_undetectable_design_is_a_diagnosis_never_a_gamma() {
    // One sensor along the constraint normal (a row of J: constant on the manifold):
    // the unstable motion of the arm is invisible.
    let base = robot_spec("three_link_paper");
    let (m, s) = load("three_link_paper", &base);
    let lin = hinfgen::linearize::linearize(&m, &s, &Default::default()).unwrap();
    let normal = lin.static_basis.column(0);
    let row = format!(
        "row = {{ \"q.joint1\" = {:?}, \"q.joint2\" = {:?}, \"q.joint3\" = {:?} }}",
        normal[0], normal[1], normal[2]
    );
    let parts: Vec<&str> = base.split("[[sensor]]").collect();
    let tail = parts
        .last()
        .unwrap()
        .split_once("[[disturbance]]")
        .unwrap()
        .1;
    let spec = format!(
        "{}[[sensor]]\nname = \"normal\"\n{row}\nnoise = 0.01\n\n[[disturbance]]{tail}",
        parts[0]
    );
    let (m, s) = load("three_link_paper", &spec);
    assert_eq!(s.sensors.len(), 1);
    match design(&m, &s, &DesignOptions::from_spec(&s), |_, _| {}) {
        Err(DesignError::IllPosed(e)) => {
            let (findings, help) = (&e.findings, &e.help);
            let e = &*e;
            // The label points at the (only) sensor, after which one must be added.
            let at = miette::Diagnostic::labels(e)
                .and_then(|mut l| l.next())
                .expect("a label")
                .offset();
            assert!(
                spec[at..].starts_with("[[sensor]]\nname = \"normal\""),
                "{}",
                &spec[at..]
            );
            // static_states is "position" already: the help must not suggest it.
            assert!(!help.contains("static_states"), "{help}");
            assert!(findings.contains("not detectable"), "{findings}");
            assert!(findings.contains("a sensor on"), "{findings}");
            assert!(help.contains("[[sensor]]"), "{help}");
            // The sensor it names does make the problem detectable.
            let named = findings
                .split("a sensor on ")
                .nth(1)
                .and_then(|t| t.trim_start_matches("any one of ").split([',', ' ']).next())
                .expect("a named coordinate")
                .to_string();
            assert!(
                named.starts_with("q.") || named.starts_with("v."),
                "{named}"
            );
            let with = spec.replace(
                "[[disturbance]]",
                &format!("[[sensor]]\nname = \"fix\"\nrow = {{ \"{named}\" = 1.0 }}\nnoise = 0.01\n\n[[disturbance]]"),
            );
            let (m2, s2) = load("three_link_paper", &with);
            let lin = hinfgen::linearize::linearize(&m2, &s2, &Default::default()).unwrap();
            assert!(
                lin.checks.detectable,
                "adding {named} leaves it undetectable"
            );
        }
        Err(e) => panic!("unexpected error {e}"),
        Ok(d) => panic!("a γ = {} for an undetectable problem", d.gamma()),
    }
}

#[test]
fn no_accepted_solve_is_reported_with_the_statuses() {
    // Only the back hip's encoder: structurally detectable, but no ε gives a design
    // within the gain bounds.
    let spec = ones_spec("quadruped");
    let parts: Vec<&str> = spec.split("[[sensor]]").collect();
    let tail = parts
        .last()
        .unwrap()
        .split_once("[[disturbance]]")
        .unwrap()
        .1;
    let kept = format!("{}[[sensor]]{}[[disturbance]]{tail}", parts[0], parts[1]);
    let (m, s) = load("quadruped", &kept);
    assert_eq!(s.sensors.len(), 1);
    match design(&m, &s, &DesignOptions::from_spec(&s), |_, _| {}) {
        Err(DesignError::NoSolution(e)) => {
            let (solves, statuses) = (e.solves, &e.statuses);
            let e = &*e;
            // The label points at the [synthesis] table whose bounds to relax.
            let at = miette::Diagnostic::labels(e)
                .and_then(|mut l| l.next())
                .expect("a label")
                .offset();
            assert!(kept[at..].starts_with("synthesis]"), "{}", &kept[at..]);
            assert!(solves >= 9);
            assert!(statuses.contains("Infeasible"), "{statuses}");
        }
        Err(e) => panic!("unexpected error {e}"),
        Ok(d) => panic!("a γ = {} was accepted", d.gamma()),
    }
}

/// γ must not jump when ε moves by a relative 1e-8 (issue 6).
fn reproducible(urdf: &str) {
    let (m, s) = load(urdf, &robot_spec(urdf));
    let opts = DesignOptions::from_spec(&s);
    let d = design(&m, &s, &opts, |_, _| {}).unwrap();
    let eps = d.chosen.epsilon;
    let lm = &d.linearization.model;
    let a = solve(lm, eps, &opts.solve);
    let b = solve(lm, eps * (1.0 + 1e-8), &opts.solve);
    let (ga, gb) = (a.gamma.unwrap(), b.gamma.unwrap());
    assert!(
        (ga - gb).abs() <= 1e-3 * ga,
        "{urdf}: γ({eps}) = {ga}, γ(ε(1+1e-8)) = {gb}"
    );
    let v = hinfgen::analysis::verify::verify(lm, design_gains(b.gains.as_ref().unwrap()), gb);
    assert!(v.passed, "{:?}", v.failure);
}

#[test]
fn gamma_is_reproducible_three_link_paper() {
    reproducible("three_link_paper");
}

#[test]
fn gamma_is_reproducible_quadruped() {
    reproducible("quadruped");
}

/// `auto` finds a dense log grid's best γ (300 points over [1e-5, 1]) within 1 % with at
/// least 10× fewer solves (issue 6), on the three-link arm (the quadruped's version is in
/// benches/synthesis.rs: 300 quadruped solves take too long for the test suite).
#[test]
fn auto_search_matches_a_dense_log_grid_three_link_paper() {
    let (m, s) = load("three_link_paper", &robot_spec("three_link_paper"));
    let opts = DesignOptions::from_spec(&s);
    let d = design(&m, &s, &opts, |_, _| {}).unwrap();
    let lm = &d.linearization.model;
    let grid = log_points((1e-5, 1.0), 300);
    let best = grid
        .iter()
        .filter_map(|&e| solve(lm, e, &opts.solve).gamma)
        .fold(f64::INFINITY, f64::min);
    assert!(
        d.gamma() <= best * 1.01,
        "auto γ = {} vs grid {best}",
        d.gamma()
    );
    assert!(
        d.search.solves() * 10 <= grid.len(),
        "{} solves",
        d.search.solves()
    );
    assert_eq!(opts.search.kind, SearchKind::Auto);
}
