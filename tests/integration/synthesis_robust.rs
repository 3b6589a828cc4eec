//! Issue 15, items 2 and 3: the decay-rate bound (`[synthesis] min_decay_rate`, the α-shift of
//! docs/method.md §5c) and the effort term D₁₂ u of z (`[output] effort`).

use nalgebra::{Complex, DMatrix};

use hinfgen::analysis::verify::{closed_loop, verify_with_decay, DesignGains};
use hinfgen::analysis::{hinf_norm, HinfOptions, LinearModel};
use hinfgen::design::{design, DesignError, DesignOptions};
use hinfgen::spec::Spec;
use hinfgen::synthesis::lmi::conic_data;
use hinfgen::synthesis::theorem1::assemble;
use hinfgen::synthesis::{solve, SolveOptions};

use super::linearize_robots::ones_spec;
use super::synthesis_robots::{check_design, load};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The shipped spec with extra keys at the top of its `[synthesis]` table.
fn with_synthesis(spec: &str, extra: &str) -> String {
    assert!(spec.contains("[synthesis]\n"));
    spec.replacen("[synthesis]\n", &format!("[synthesis]\n{extra}\n"), 1)
}

fn fixture(name: &str) -> String {
    std::fs::read_to_string(format!("{ROOT}/tests/fixtures/specs/{name}.toml")).unwrap()
}

/// max Re λ of the closed loop assembled here in (r, x̂) coordinates from the gains
/// (hinfgen's verification works in (r, e)), by nalgebra's eigenvalues.
fn abscissa_r_xhat(
    m: &LinearModel,
    k_r: &DMatrix<f64>,
    k_rho: &DMatrix<f64>,
    l: &DMatrix<f64>,
) -> f64 {
    let (nr, n, nu) = (m.n_r(), m.n(), m.n_u());
    let mut k = DMatrix::zeros(nu, n);
    k.view_mut((0, 0), (nu, nr)).copy_from(k_r);
    k.view_mut((0, nr), (nu, m.n_rho())).copy_from(k_rho);
    let mut bbar = DMatrix::zeros(n, nu);
    bbar.view_mut((0, 0), (nr, nu)).copy_from(&m.b);
    let mut a = DMatrix::zeros(nr + n, nr + n);
    a.view_mut((0, 0), (nr, nr)).copy_from(&m.a_r);
    a.view_mut((0, nr), (nr, n)).copy_from(&(&m.b * &k));
    a.view_mut((nr, 0), (n, nr))
        .copy_from(&(l * m.ce.columns(0, nr)));
    a.view_mut((nr, nr), (n, n))
        .copy_from(&(m.a_c() + &bbar * &k - l * &m.ce));
    a.complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

fn check_decay(robot: &str, alpha: f64) {
    let text = with_synthesis(&ones_spec(robot), &format!("min_decay_rate = {alpha}"));
    let (model, spec) = load(robot, &text);
    let opts = DesignOptions::from_spec(&spec);
    assert_eq!(opts.solve.decay_rate, alpha);
    let d = design(&model, &spec, &opts, |_, _| {}).unwrap();
    check_design(
        &d,
        spec.spec.synthesis.max_gain_kr,
        spec.spec.synthesis.max_gain_l,
    );
    let g = &d.gains;
    let abscissa = abscissa_r_xhat(&d.linearization.model, &g.k_r, &g.k_rho, &g.l);
    assert!(
        abscissa <= -alpha * (1.0 - 1e-6),
        "{robot}: slowest pole {abscissa} is not ≤ −{alpha}"
    );
    // The certificate: the α-shifted loop's norm is below γ, and bounds the unshifted one.
    let v = &d.verification;
    let shifted = v.shifted_hinf_norm.unwrap();
    assert!(shifted <= d.gamma() * (1.0 + 1e-6));
    assert!(v.hinf_norm.unwrap() <= shifted * (1.0 + 1e-9));
    // Sampled at the crate's rate: spectral radius ≤ e^(−αT).
    let s = &d.sampled.verification;
    let bound = (-alpha * s.dt).exp();
    assert!(
        s.spectral_radius <= bound * (1.0 + 1e-9),
        "{robot}: sampled radius {} > e^(−αT) = {bound}",
        s.spectral_radius
    );
}

#[test]
fn decay_rate_one_moves_every_three_link_pole_left_of_minus_one() {
    check_decay("three_link", 1.0);
}

#[test]
fn decay_rate_one_moves_every_quadruped_pole_left_of_minus_one() {
    check_decay("quadruped", 1.0);
}

/// α = 0 (written out) hands Clarabel the same bytes as no key at all, and gives the
/// shipped design's γ bit for bit.
#[test]
fn zero_decay_rate_is_the_unshifted_lmi_exactly() {
    let plain = ones_spec("three_link");
    let zero = with_synthesis(&plain, "min_decay_rate = 0");
    let (model, s0) = load("three_link", &plain);
    let (_, s1) = load("three_link", &zero);
    let (o0, o1) = (DesignOptions::from_spec(&s0), DesignOptions::from_spec(&s1));
    assert_eq!(o1.solve.decay_rate, 0.0);
    let lin = hinfgen::linearize::linearize(&model, &s0, &o0.linearize).unwrap();
    for eps in [1e-4, 3e-2] {
        let p0 = assemble(&lin.model, eps, &o0.solve);
        let p1 = assemble(&lin.model, eps, &o1.solve);
        let (c0, c1) = (
            conic_data(&p0.lmis, p0.nvars),
            conic_data(&p1.lmis, p1.nvars),
        );
        assert_eq!(c0.b, c1.b);
        assert_eq!(c0.a.nzval, c1.a.nzval);
        assert_eq!(c0.a.rowval, c1.a.rowval);
    }
    let d0 = design(&model, &s0, &o0, |_, _| {}).unwrap();
    let d1 = design(&model, &s1, &o1, |_, _| {}).unwrap();
    assert_eq!(d0.gamma().to_bits(), d1.gamma().to_bits());
    // The same γ as before the option existed (the shipped three-link spec of then), to
    // round-off: hinfgen-lapack's move from faer 0.24 to 0.21 (Clarabel's) changed the last
    // bits (0.004758264900005173 before, 2.4e-11 relative).
    let paper_style = 0.004758264899889394;
    assert_eq!(d1.gamma(), paper_style, "γ of three_link_ones.toml");
}

/// A decay rate the gain bounds cannot reach: a typed error naming the largest feasible
/// α, which then designs.
#[test]
fn infeasible_decay_rate_names_the_largest_feasible_one() {
    let text = with_synthesis(&ones_spec("three_link"), "min_decay_rate = 400");
    let (model, spec) = load("three_link", &text);
    let err = design(&model, &spec, &DesignOptions::from_spec(&spec), |_, _| {}).unwrap_err();
    let msg = err.to_string();
    let DesignError::DecayRateInfeasible(d) = &err else {
        panic!("unexpected error: {msg}");
    };
    let (alpha, largest_feasible, help) = (&d.alpha, &d.largest_feasible, &d.help);
    assert_eq!(*alpha, 400.0);
    let a = largest_feasible.expect("α = 0 is feasible");
    assert!(a > 0.0 && a < 400.0, "{a}");
    assert!(msg.contains("largest decay rate found feasible"), "{msg}");
    assert!(
        help.contains("gain bounds") || msg.contains("gain bounds"),
        "{msg} / {help}"
    );
    // The α named is reachable.
    let text = with_synthesis(&ones_spec("three_link"), &format!("min_decay_rate = {a}"));
    let (model, spec) = load("three_link", &text);
    let d = design(&model, &spec, &DesignOptions::from_spec(&spec), |_, _| {}).unwrap();
    assert!(d.verification.spectral_abscissa <= -a * (1.0 - 1e-6));
}

/// ṙ = A r + B u + D₁ w on two states, one input, y = r₁ + 0.1 w, z = [r₁; ρ_u u].
fn toy(effort: f64) -> LinearModel {
    LinearModel {
        a_r: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 2.0, -0.3]),
        a_rho: DMatrix::zeros(2, 0),
        b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        d1: DMatrix::from_row_slice(2, 1, &[0.2, 1.0]),
        ce: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
        d2: DMatrix::from_element(1, 1, 0.1),
        c1: DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]),
        c2: DMatrix::zeros(2, 2),
        d3: DMatrix::zeros(2, 1),
        d12: DMatrix::from_row_slice(2, 1, &[0.0, effort]),
        k_rho_null: None,
    }
}

/// ‖T_wz‖∞ with D₁₂ from hinfgen's (r, e) loop and Hamiltonian bisection, against a dense
/// frequency sweep of the loop assembled here from the plant and the controller
/// (x̂̇ = A x̂ + B u + L(y − C x̂), u = K x̂, z = C₁ r + D₁₂ u) in (r, x̂).
#[test]
fn effort_term_norm_matches_a_frequency_sweep() {
    let m = toy(0.5);
    let k_r = DMatrix::from_row_slice(1, 2, &[-6.0, -3.0]);
    let k_rho = DMatrix::zeros(1, 0);
    let l = DMatrix::from_row_slice(2, 1, &[5.0, 9.0]);
    let g = DesignGains {
        k_r: &k_r,
        k_rho: &k_rho,
        l: &l,
    };
    let h = hinf_norm(&closed_loop(&m, g).unwrap(), &HinfOptions::default())
        .unwrap()
        .norm;
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0, 1.0, 0.0, 0.0, //
            2.0, -0.3, -6.0, -3.0, //
            5.0, 0.0, -5.0, 1.0, //
            9.0, 0.0, -13.0, -3.3,
        ],
    );
    // x̂-rows: A + B K − L C = [[−5, 1], [2 − 6 − 9, −0.3 − 3]]; r-columns L C.
    let b = DMatrix::from_row_slice(4, 1, &[0.2, 1.0, 0.5, 0.9]);
    let c = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -3.0, -1.5]);
    let sigma = |w: f64| {
        let s = DMatrix::from_diagonal_element(4, 4, Complex::new(0.0, w))
            - a.map(|x| Complex::new(x, 0.0));
        let x = s.lu().solve(&b.map(|x| Complex::new(x, 0.0))).unwrap();
        (c.map(|x| Complex::new(x, 0.0)) * x)
            .svd(false, false)
            .singular_values
            .max()
    };
    let sweep = (0..20001)
        .map(|i| sigma(10f64.powf(-3.0 + 6.0 * i as f64 / 20000.0)))
        .fold(0.0, f64::max);
    assert!(sweep <= h * (1.0 + 1e-9), "sweep {sweep} above {h}");
    assert!(h <= sweep * (1.0 + 1e-4), "sweep {sweep} well below {h}");
    // Without the effort row the norm is smaller: D₁₂ K is in the output map.
    let h0 = hinf_norm(&closed_loop(&toy(0.0), g).unwrap(), &HinfOptions::default())
        .unwrap()
        .norm;
    assert!(h0 < h * (1.0 - 1e-3), "{h0} vs {h}");
}

/// Theorem 1 with D₁₂ on the toy: a verified γ that does not decrease with the weight.
#[test]
fn gamma_grows_with_the_effort_weight_on_a_toy() {
    let opts = SolveOptions {
        max_gain_kr: Some(50.0),
        max_gain_l: Some(50.0),
        ..Default::default()
    };
    let mut last = 0.0;
    for w in [0.0, 0.01, 0.1, 1.0] {
        let m = toy(w);
        let out = solve(&m, 0.05, &opts);
        let gamma = out.gamma.expect("solved");
        let g = out.gains.unwrap();
        let gains = DesignGains {
            k_r: &g.k_r,
            k_rho: &g.k_rho,
            l: &g.l,
        };
        let v = verify_with_decay(&m, gains, gamma, 0.0);
        assert!(v.passed, "effort {w}: {:?}", v.failure);
        assert!(gamma >= last * (1.0 - 1e-6), "γ({w}) = {gamma} < {last}");
        last = gamma;
    }
}

/// On the quadruped with physical weights: γ at a fixed ε grows with the effort weight,
/// and the full design with effort verifies, continuous and sampled at 1 kHz.
#[test]
fn quadruped_physical_output_with_effort_verifies_and_gamma_is_monotone() {
    let text = fixture("quadruped_physical");
    let (model, spec) = load("quadruped", &text);
    let opts = DesignOptions::from_spec(&spec);
    let lin = hinfgen::linearize::linearize(&model, &spec, &opts.linearize).unwrap();
    let m = &lin.model;
    assert!(m.has_effort());
    let (nz, nu) = (m.n_z(), m.n_u());
    assert_eq!(
        nz,
        6 + nu,
        "three state rows, three joint rows, one effort row per motor"
    );
    let mut last = 0.0;
    for scale in [0.0, 0.5, 1.0, 4.0] {
        let mut mm = m.clone();
        mm.d12 *= scale;
        let gamma = solve(&mm, 1e-3, &opts.solve).gamma.expect("solved");
        assert!(
            gamma >= last * (1.0 - 1e-6),
            "γ(×{scale}) = {gamma} < {last}"
        );
        last = gamma;
    }
    let d = design(&model, &spec, &opts, |_, _| {}).unwrap();
    check_design(
        &d,
        spec.spec.synthesis.max_gain_kr,
        spec.spec.synthesis.max_gain_l,
    );
    let s = &d.sampled.verification;
    assert!(
        (s.hinf_norm / d.verification.hinf_norm.unwrap() - 1.0).abs() < 0.01,
        "sampled {} vs continuous {}",
        s.hinf_norm,
        d.verification.hinf_norm.unwrap()
    );
}

/// `weights` on one coordinate: z reads that coordinate of x = N r and nothing else.
#[test]
fn weight_on_one_coordinate_reads_only_that_coordinate() {
    let text = ones_spec("three_link").replace(
        "[output]\nC1 = \"ones\"\nC2 = \"ones\"",
        "[output]\nweights = [{ \"q.joint2\" = 3.0 }]\nC2 = \"zero\"",
    );
    let (model, spec) = load("three_link", &text);
    let lin = hinfgen::linearize::linearize(&model, &spec, &Default::default()).unwrap();
    let m = &lin.model;
    assert_eq!(m.n_z(), 1);
    assert!(!m.has_effort());
    assert!(m.c2.iter().all(|&x| x == 0.0));
    let j = lin
        .state_names
        .iter()
        .position(|s| s == "q.joint2")
        .unwrap();
    for (i, r) in [[1.0, 0.0], [0.0, 1.0], [0.3, -0.7]].iter().enumerate() {
        let r = DMatrix::from_column_slice(2, 1, r);
        let x = &lin.null_basis * &r;
        let z = (&m.c1 * &r)[(0, 0)];
        assert!(
            (z - 3.0 * x[(j, 0)]).abs() < 1e-12,
            "case {i}: {z} vs {}",
            x[(j, 0)]
        );
    }
}

#[test]
fn effort_names_must_be_actuated_coordinates() {
    let model = hinfgen::urdf::load_file(format!("{ROOT}/robots/quadruped.urdf"))
        .unwrap()
        .model;
    let text = ones_spec("quadruped").replace(
        "C2 = \"ones\"\n",
        "C2 = \"ones\"\neffort = { back_hip = 0.1, frnt_knee = 0.1, base_pitch = 1 }\n",
    );
    let err = Spec::from_toml("q.toml", &text)
        .unwrap()
        .check(&model)
        .unwrap_err();
    let msg = format!("{err:?}");
    assert!(
        msg.contains("`frnt_knee` is not an actuated coordinate"),
        "{msg}"
    );
    assert!(msg.contains("did you mean `front_knee`?"), "{msg}");
    assert!(
        msg.contains("`base_pitch` is a coordinate but not actuated"),
        "{msg}"
    );
    let neg = ones_spec("quadruped").replace("C2 = \"ones\"\n", "C2 = \"ones\"\neffort = -1\n");
    let err = Spec::from_toml("q.toml", &neg).unwrap_err();
    assert!(format!("{err:?}").contains("must be a finite number ≥ 0"));
}

/// `effort = 0` is no term at all: the linear model is the default's.
#[test]
fn zero_effort_leaves_the_model_unchanged() {
    let plain = ones_spec("three_link");
    let zero = plain.replace("D3 = \"zero\"\n", "D3 = \"zero\"\neffort = 0\n");
    assert_ne!(plain, zero);
    let (model, s0) = load("three_link", &plain);
    let (_, s1) = load("three_link", &zero);
    let l0 = hinfgen::linearize::linearize(&model, &s0, &Default::default()).unwrap();
    let l1 = hinfgen::linearize::linearize(&model, &s1, &Default::default()).unwrap();
    assert_eq!(l0.model, l1.model);
    assert_eq!(
        serde_json::to_string(&l0.to_json()).unwrap(),
        serde_json::to_string(&l1.to_json()).unwrap()
    );
}
