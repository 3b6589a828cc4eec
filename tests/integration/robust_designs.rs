//! The shipped designs with the robustness options (issue 15 items 4 and 5): the targets
//! measured on the nonlinear plant as design.json stores them, the "without the options"
//! baseline recomputed from a spec that leaves them out, and REPORT.md's design-options
//! section (load estimates, decay rate, before/after table) against independent numbers.

use std::sync::OnceLock;

use hinfgen::analysis::settling_time_2pct;
use hinfgen::codegen::StoredDesign;
use hinfgen::design::Design;
use hinfgen::inputs::Inputs;
use nalgebra::{DMatrix, DVector};

use super::common::root;

fn committed(robot: &str) -> StoredDesign {
    let text = std::fs::read_to_string(root().join(format!("generated/{robot}/design.json")))
        .expect("committed design.json");
    serde_json::from_str(&text).expect("parses")
}

fn designed(urdf: &str, spec: Option<&str>) -> (Inputs, Design) {
    let spec = spec.map(|s| root().join(s));
    let i = hinfgen::inputs::load(&root().join(urdf), spec.as_deref()).expect("inputs load");
    let opts = hinfgen::design::DesignOptions::from_spec(&i.spec);
    let d = hinfgen::design::design(&i.urdf.model, &i.spec, &opts, |_, _| {}).expect("designs");
    (i, d)
}

/// The shipped quadruped, designed once per test binary.
fn quadruped() -> &'static (Inputs, Design) {
    static Q: OnceLock<(Inputs, Design)> = OnceLock::new();
    Q.get_or_init(|| designed("robots/quadruped.urdf", None))
}

/// ė = −a e reaches 2 % at ln(50)/a; the function gives the next sample.
#[test]
fn settling_time_of_an_exponential_is_ln_50_over_its_rate() {
    let a = DMatrix::from_element(1, 1, -2.0);
    let t = settling_time_2pct(
        &a,
        &DVector::from_element(1, 1.0),
        &DMatrix::identity(1, 1),
        0.01,
        10.0,
    )
    .unwrap()
    .unwrap();
    let exact = 50f64.ln() / 2.0;
    assert!(t >= exact && t - exact <= 0.01 + 1e-12, "{t} vs {exact}");
    // Not settled within the horizon, and nothing to settle.
    let slow = DMatrix::from_element(1, 1, -0.01);
    let one = DVector::from_element(1, 1.0);
    let id = DMatrix::identity(1, 1);
    assert_eq!(
        settling_time_2pct(&slow, &one, &id, 0.01, 5.0).unwrap(),
        None
    );
    assert_eq!(
        settling_time_2pct(&a, &DVector::zeros(1), &id, 0.01, 5.0).unwrap(),
        None
    );
    assert!(settling_time_2pct(&a, &one, &id, 0.0, 5.0).is_err());
}

/// The last time ‖P e(t)‖ > 2 % of its start by RK4 at step h, from e(0) = e0.
fn rk4_settling(a: &DMatrix<f64>, e0: &DVector<f64>, p: &DMatrix<f64>, h: f64, t_end: f64) -> f64 {
    let start = (p * e0).norm();
    let mut e = e0.clone();
    let mut last = 0.0;
    let steps = (t_end / h).round() as usize;
    for k in 1..=steps {
        let k1 = a * &e;
        let k2 = a * (&e + &k1 * (h / 2.0));
        let k3 = a * (&e + &k2 * (h / 2.0));
        let k4 = a * (&e + &k3 * h);
        e += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
        if (p * &e).norm() > 0.02 * start {
            last = k as f64 * h;
        }
    }
    last
}

/// A non-normal error (a transient growth before the decay) against RK4.
#[test]
fn settling_time_agrees_with_rk4_on_a_non_normal_system() {
    let a = DMatrix::from_row_slice(2, 2, &[-1.0, 10.0, 0.0, -3.0]);
    let e0 = DVector::from_row_slice(&[0.0, 1.0]);
    let p = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    let t = settling_time_2pct(&a, &e0, &p, 0.01, 20.0)
        .unwrap()
        .unwrap();
    let reference = rk4_settling(&a, &e0, &p, 1e-4, 20.0);
    assert!(
        (t - reference).abs() <= 0.01 + 1e-3,
        "{t} vs RK4 {reference}"
    );
}

/// Issue 15's targets for the quadruped, set for its feet bolted to the ground, as the
/// committed design.json records them from `hinfgen simulate`'s default experiments (the
/// main job that wrote it ran them): mass errors of ±20 % held, 100 N pushes recovered, a
/// pitch region of attraction of 0.35 rad either way (all bolted), and the crate's 1 kHz
/// loop within 1 % of the continuous ‖T_wz‖∞. On the floor the same design holds ±20 %
/// masses too, but its back foot slips under pushes above 27.5 N.
#[test]
fn the_shipped_quadruped_meets_its_robustness_targets() {
    let d = committed("quadruped");
    let sim = d.simulation.as_ref().expect("simulated");
    let m = sim.model_error.as_ref().unwrap();
    assert!(
        m.bolted_limit_down >= 0.2 && m.bolted_limit_up >= 0.2,
        "{m:?}"
    );
    assert!(
        m.limit_down >= 0.2 && m.limit_up >= 0.2,
        "on the floor: {m:?}"
    );
    let p = sim.push.as_ref().unwrap();
    assert!(p.bolted_limit >= 100.0);
    assert!(
        p.limit >= 25.0 && p.limit < p.bolted_limit,
        "on the floor: {}",
        p.limit
    );
    for e in sim.roa.as_ref().unwrap() {
        if e.coordinate == "base_pitch" {
            assert!(e.bolted_converges >= 0.35, "{e:?}");
        }
    }
    let f = &d.figures;
    let rel = (f.sampled.hinf_norm - f.hinf_norm).abs() / f.hinf_norm;
    assert!(
        rel <= 0.01,
        "sampled {} vs {}",
        f.sampled.hinf_norm,
        f.hinf_norm
    );
    assert!(f.spectral_abscissa <= -1.0, "min_decay_rate = 1");
    // And it is better than the same spec without the options, on both figures.
    let b = d.baseline.as_ref().expect("baseline");
    assert_eq!(b.without, ["loads", "min_decay_rate"]);
    let (bp, bm) = (b.push.as_ref().unwrap(), b.model_error.as_ref().unwrap());
    assert!(bp.limit < sim.push.as_ref().unwrap().limit);
    assert!(bm.limit_down < m.limit_down && bm.limit_up < m.limit_up);
}

/// The three-link arm: ±20 % masses and 200 N pushes, at 1 kHz within 1 %.
#[test]
fn the_shipped_three_link_meets_its_robustness_targets() {
    let d = committed("three_link");
    let sim = d.simulation.as_ref().expect("simulated");
    let m = sim.model_error.as_ref().unwrap();
    assert!(m.limit_down >= 0.2 && m.limit_up >= 0.2, "{m:?}");
    assert!(sim.push.as_ref().unwrap().limit >= 200.0);
    let f = &d.figures;
    assert!((f.sampled.hinf_norm - f.hinf_norm).abs() / f.hinf_norm <= 0.01);
    assert!(f.sampled.hinf_norm <= f.gamma);
}

/// The baseline is what its name says: γ of a design of the quadruped's spec written out
/// without `[loads]` and `min_decay_rate` (tests/fixtures/specs/quadruped_physical.toml)
/// is the one design.json's `baseline` holds, and so is its slowest pole.
#[test]
fn the_baseline_is_the_spec_without_loads_and_decay_rate() {
    let stored = committed("quadruped");
    let b = stored.baseline.as_ref().unwrap();
    // the shipped spec written out without [loads] and min_decay_rate
    let shipped = std::fs::read_to_string(root().join("robots/quadruped.toml")).unwrap();
    let cut = shipped
        .find("\n[loads]")
        .expect("the shipped spec estimates loads");
    let without: String = shipped[..cut]
        .lines()
        .filter(|l| !l.starts_with("min_decay_rate"))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(!without.contains("estimate = ") && shipped.contains("\nmin_decay_rate"));
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("quadruped.toml");
    std::fs::write(&spec, without).unwrap();
    let (_, plain) = designed("robots/quadruped.urdf", Some(spec.to_str().unwrap()));
    let g = b.gamma.unwrap();
    assert!(
        (plain.gamma() - g).abs() <= 1e-9 * g,
        "{} vs {g}",
        plain.gamma()
    );
    let a = b.spectral_abscissa.unwrap();
    let fresh = plain.verification.spectral_abscissa;
    assert!((fresh - a).abs() <= 1e-9 * a.abs(), "{fresh} vs {a}");
}

/// K_ρ cancels a load on the actuated coordinates exactly: a load state's column of A_ρ
/// is B times its load part Λ, so B times its column of K_ρ is −BΛ; what K_ρ adds to −Λ is
/// a torque in null(B) (the feet squeezing the ground, chosen for the contact margins,
/// docs/method.md §5e), which moves nothing.
#[test]
fn k_rho_cancels_each_estimated_load_exactly() {
    let (_, d) = quadruped();
    let lin = &d.linearization;
    let k_rho = &d.gains.k_rho;
    let lambda = &lin.load_basis;
    let mut load_states = 0;
    for j in 0..lambda.ncols() {
        let col = lambda.column(j);
        if col.amax() <= 1e-9 {
            continue;
        }
        load_states += 1;
        let b = &lin.model.b;
        let err = (b * (k_rho.column(j) + col)).amax() / (b * col).amax();
        assert!(err < 1e-6, "ρ{}: B (K_ρ + Λ) = {err:e}", j + 1);
    }
    assert_eq!(
        load_states, 3,
        "four motor loads minus the absorbed squeeze"
    );
}

/// The report's load-estimate settling times against RK4 on ė = (A_c − L C E) e.
#[test]
fn load_estimate_settling_times_agree_with_rk4() {
    let (_, d) = quadruped();
    let estimates = hinfgen::report::options::load_estimates(d);
    assert_eq!(estimates.len(), 3);
    let m = &d.linearization.model;
    let (nr, n) = (m.n_r(), m.n());
    let a_obs = m.a_c() - &d.gains.l * &m.ce;
    let lambda = &d.linearization.load_basis;
    let mut p = DMatrix::zeros(lambda.nrows(), n);
    p.view_mut((0, nr), lambda.shape()).copy_from(lambda);
    for e in &estimates {
        let j: usize = e.state.trim_start_matches('ρ').parse::<usize>().unwrap() - 1;
        let mut e0 = DVector::zeros(n);
        e0[nr + j] = 1.0;
        let reference = rk4_settling(&a_obs, &e0, &p, 1e-4, 60.0);
        let t = e.settling_s.expect("settles");
        assert!(
            (t - reference).abs() <= 0.011,
            "{}: {t} vs RK4 {reference}",
            e.state
        );
        // α = 1 bounds every observer pole too, so nothing is slower than the slowest mode
        // allows from a unit start (a loose sanity bound: 4/α + transient).
        assert!(t < 10.0, "{t}");
    }
}

/// REPORT.md's design-options section shows design.json's numbers.
#[test]
fn the_report_tables_the_options_and_the_baseline() {
    let report = std::fs::read_to_string(root().join("generated/quadruped/REPORT.md")).unwrap();
    let stored = committed("quadruped");
    let b = stored.baseline.as_ref().unwrap();
    let sim = stored.simulation.as_ref().unwrap();
    let num = hinfgen::present::num;
    let section = report
        .split(hinfgen::report::options::HEADING)
        .nth(1)
        .expect("the section")
        .split("\n## ")
        .next()
        .unwrap();
    assert!(section.contains("### Load estimates"), "{section}");
    let push_row = format!(
        "| push A·e^(−t) recovered up to A | {} | {} |",
        num(b.push.as_ref().unwrap().limit),
        num(sim.push.as_ref().unwrap().limit)
    );
    assert!(section.contains(&push_row), "{push_row}\n{section}");
    let (m0, m1) = (
        b.model_error.as_ref().unwrap(),
        sim.model_error.as_ref().unwrap(),
    );
    let mass_row = format!(
        "| mass and inertia error held | −{} % to +{} % | −{} % to +{} % |",
        num(100.0 * m0.limit_down),
        num(100.0 * m0.limit_up),
        num(100.0 * m1.limit_down),
        num(100.0 * m1.limit_up)
    );
    assert!(section.contains(&mass_row), "{mass_row}");
    assert!(section.contains(&format!(
        "reached {} rad/s",
        num(-stored.figures.spectral_abscissa)
    )));
    // The paper's spec uses no option: the section says so and has no table.
    let paper =
        std::fs::read_to_string(root().join("generated/three_link_paper/REPORT.md")).unwrap();
    let s = paper
        .split(hinfgen::report::options::HEADING)
        .nth(1)
        .unwrap();
    assert!(s.trim_start().starts_with("None of the robustness options"));
}

/// A floating base's region of attraction is named by position offsets: solo12's base
/// height is `root_joint.z` (in m), never the velocity name `root_joint.vz`.
#[test]
fn floating_base_offsets_are_named_as_positions() {
    let d = committed("solo12");
    let roa = d.simulation.as_ref().unwrap().roa.as_ref().unwrap();
    let names: Vec<&str> = roa.iter().map(|e| e.coordinate.as_str()).collect();
    // the default set: the base height, roll and pitch that solo12's z weighs
    for n in ["root_joint.z", "root_joint.wx", "root_joint.wy"] {
        assert!(names.contains(&n), "{n} in {names:?}");
    }
    assert!(!names.iter().any(|n| n.contains(".v")), "{names:?}");
    let report = std::fs::read_to_string(root().join("generated/solo12/REPORT.md")).unwrap();
    let row = report
        .lines()
        .find(|l| l.starts_with("| root_joint.z | + |"))
        .expect("a root_joint.z row in the region-of-attraction table");
    assert!(row.ends_with("| m |"), "{row}");
    assert!(!report.contains("| root_joint.vz |"));
}

/// The two other numbers of the design-options section: the sampled decay rate (from the
/// sampled verification's spectral radius) against the largest |z| of the stored discrete
/// poles, and the PBH margin at λ = 0 against nalgebra's SVD of [A_c; C E].
#[test]
fn the_sampled_decay_rate_and_the_pbh_margin_are_what_they_say() {
    let stored = committed("quadruped");
    let s = &stored.figures.sampled;
    let radius = s
        .poles
        .iter()
        .map(|(re, im)| re.hypot(*im))
        .fold(0.0, f64::max);
    let rate = -radius.ln() / s.dt;
    let report = std::fs::read_to_string(root().join("generated/quadruped/REPORT.md")).unwrap();
    let row = format!(
        "| sampled decay rate | {} rad/s",
        hinfgen::present::num(rate)
    );
    assert!(report.contains(&row), "{row}");
    assert!(rate >= 1.0, "α = 1 holds sampled: {rate}");

    let (_, d) = quadruped();
    let m = &d.linearization.model;
    let (n, ny) = (m.n(), m.n_y());
    let mut stacked = DMatrix::zeros(n + ny, n);
    stacked.view_mut((0, 0), (n, n)).copy_from(&m.a_c());
    stacked.view_mut((n, 0), (ny, n)).copy_from(&m.ce);
    let sv = stacked.svd(false, false).singular_values;
    let ratio = sv.min() / sv.max();
    let pbh = d
        .linearization
        .checks
        .detectability
        .as_ref()
        .unwrap()
        .tested
        .iter()
        .filter(|(l, _)| l.norm() <= 1e-6)
        .map(|(_, s)| *s)
        .fold(f64::INFINITY, f64::min);
    assert!((pbh - ratio).abs() <= 1e-6 * ratio, "{pbh} vs {ratio}");
    let text = format!("(PBH at λ = 0, σ_min/σ₁): {}.", hinfgen::present::num(pbh));
    assert!(report.contains(&text), "{text}");
}
