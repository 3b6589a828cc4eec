//! Constant unknown loads as static states (issue 15 item 1, docs/method.md §3b): the spec
//! section, the model (the loads' response, the removal of absorbed and invisible load
//! combinations), offset-free regulation checked on the closed-loop matrices (DC gain from
//! a constant load to the regulated coordinates) and on the nonlinear plant.

use std::path::PathBuf;
use std::sync::OnceLock;

use hinfgen::codegen::StoredDesign;
use hinfgen::dynamics::RobotPlant;
use hinfgen::inputs::Inputs;
use hinfgen::linearize::{linearize, LinearizeOptions};
use hinfgen::simulate::{simulate, Baumgarte, Scenario, SimOptions};
use nalgebra::{DMatrix, DVector};

use super::common::root;

fn inputs(urdf: &str, spec: Option<&str>) -> Inputs {
    let spec: Option<PathBuf> = spec.map(|s| root().join(s));
    hinfgen::inputs::load(&root().join(urdf), spec.as_deref()).expect("inputs load")
}

fn spec_text(urdf: &str, text: &str) -> Result<hinfgen::spec::CheckedSpec, String> {
    let i = inputs(urdf, None);
    let spec = hinfgen::spec::Spec::from_toml("test.toml", text).map_err(|e| format!("{e:?}"))?;
    spec.check(&i.urdf.model).map_err(|e| format!("{e:?}"))
}

fn designed(urdf: &str, spec: Option<&str>) -> (Inputs, StoredDesign) {
    let i = inputs(urdf, spec);
    let opts = hinfgen::design::DesignOptions::from_spec(&i.spec);
    let d = hinfgen::design::design(&i.urdf.model, &i.spec, &opts, |_, _| {}).expect("designs");
    let s = hinfgen::codegen::store(&i, &d).expect("stores");
    (i, s)
}

/// Designs made once per test binary (each is a full ε search).
fn design_of(which: &str) -> &'static (Inputs, StoredDesign) {
    static ARM: OnceLock<(Inputs, StoredDesign)> = OnceLock::new();
    static ARM_LOADS: OnceLock<(Inputs, StoredDesign)> = OnceLock::new();
    static QUAD: OnceLock<(Inputs, StoredDesign)> = OnceLock::new();
    static QUAD_LOADS: OnceLock<(Inputs, StoredDesign)> = OnceLock::new();
    static ARM_FORCE: OnceLock<(Inputs, StoredDesign)> = OnceLock::new();
    match which {
        "arm_force" => ARM_FORCE.get_or_init(|| {
            designed(
                "robots/three_link.urdf",
                Some("tests/fixtures/specs/three_link_load_force.toml"),
            )
        }),
        "arm" => ARM.get_or_init(|| {
            designed(
                "robots/three_link.urdf",
                Some("tests/fixtures/specs/three_link_ones.toml"),
            )
        }),
        "arm_loads" => ARM_LOADS.get_or_init(|| {
            designed(
                "robots/three_link.urdf",
                Some("tests/fixtures/specs/three_link_loads.toml"),
            )
        }),
        "quad" => QUAD.get_or_init(|| {
            designed(
                "robots/quadruped.urdf",
                Some("tests/fixtures/specs/quadruped_ones.toml"),
            )
        }),
        _ => QUAD_LOADS.get_or_init(|| {
            designed(
                "robots/quadruped.urdf",
                Some("tests/fixtures/specs/quadruped_loads.toml"),
            )
        }),
    }
}

fn m(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let c = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(rows.len(), c, |i, j| rows[i][j])
}

#[test]
fn the_loads_section_parses_and_resolves() {
    let base =
        std::fs::read_to_string(root().join("tests/fixtures/specs/quadruped_ones.toml")).unwrap();
    let s = spec_text(
        "robots/quadruped.urdf",
        &format!(
            "{base}\n[loads]\nestimate = \"actuated\"\n\n[[load]]\ncoordinate = \"base_z\"\n\n\
             [[load]]\nname = \"payload\"\nlink = \"body\"\npoint = \"com\"\ndirection = [0, 0, -1]\n"
        ),
    )
    .expect("valid");
    let names: Vec<&str> = s.loads.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "back_hip",
            "back_knee",
            "front_hip",
            "front_knee",
            "base_z",
            "payload"
        ]
    );
    // The default is no load at all.
    let plain = spec_text("robots/quadruped.urdf", &base).unwrap();
    assert!(plain.loads.is_empty() && plain.spec.loads.is_empty());
    // A clash with an `estimate` load, a load with neither coordinate nor link, an unknown
    // coordinate: each an error naming it.
    let e = spec_text(
        "robots/quadruped.urdf",
        &format!(
            "{base}\n[loads]\nestimate = \"actuated\"\n\n[[load]]\ncoordinate = \"back_hip\"\n"
        ),
    )
    .unwrap_err();
    assert!(e.contains("already estimated"), "{e}");
    let e = spec_text(
        "robots/quadruped.urdf",
        &format!("{base}\n[[load]]\nname = \"x\"\n"),
    )
    .unwrap_err();
    assert!(e.contains("needs a `coordinate` or a `link`"), "{e}");
    let e = spec_text(
        "robots/quadruped.urdf",
        &format!("{base}\n[[load]]\ncoordinate = \"back_hipp\"\n"),
    )
    .unwrap_err();
    assert!(e.contains("back_hip"), "{e}");
    let e = spec_text(
        "robots/quadruped.urdf",
        &format!("{base}\n[loads]\nestimate = \"actuators\"\n"),
    )
    .unwrap_err();
    assert!(e.contains("actuators"), "{e}");
}

#[test]
fn quadruped_loads_are_static_states_without_the_squeeze() {
    let i = inputs(
        "robots/quadruped.urdf",
        Some("tests/fixtures/specs/quadruped_loads.toml"),
    );
    let lin = linearize(&i.urdf.model, &i.spec, &LinearizeOptions::default()).unwrap();
    let plain = inputs(
        "robots/quadruped.urdf",
        Some("tests/fixtures/specs/quadruped_ones.toml"),
    );
    let base = linearize(&plain.urdf.model, &plain.spec, &LinearizeOptions::default()).unwrap();
    // B has rank 3: the null space of B, computed here on its own, is the squeeze of the
    // ground between the feet, the one load combination that moves nothing.
    let svd = base.model.b.clone().svd(false, true);
    let v_t = svd.v_t.unwrap();
    let k = (0..4)
        .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
        .unwrap();
    assert!(svd.singular_values[k] < 1e-8 * svd.singular_values.max());
    let squeeze = v_t.row(k).transpose();
    // Three of the four loads are estimated, all orthogonal to the squeeze.
    assert_eq!(lin.load_names.len(), 4);
    assert_eq!(lin.model.n_rho(), base.model.n_rho() + 3);
    assert_eq!(lin.load_basis.shape(), (4, lin.model.n_rho()));
    assert!((lin.load_basis.transpose() * &squeeze).amax() < 1e-6);
    let w = lin.warnings.join("\n");
    assert!(w.contains("load.back_hip") && w.contains("absorb"), "{w}");
    // The active model is unchanged; each static state is a constraint offset R' (inside
    // the plain model's span of R) plus loads Λ, and a load on an actuated coordinate acts
    // as its torque: A_ρ = A_ρ,plain R_plainᵀ R' + B Λ, so K_ρ = −B⁺A_ρ cancels it.
    assert_eq!(lin.model.a_r, base.model.a_r);
    let r_plain = &base.static_basis;
    let inside = r_plain * (r_plain.transpose() * &lin.static_basis);
    assert!((&inside - &lin.static_basis).amax() < 1e-7);
    let expected = &base.model.a_rho * (r_plain.transpose() * &lin.static_basis)
        + &base.model.b * &lin.load_basis;
    let scale = lin.model.a_rho.amax();
    assert!(
        (&lin.model.a_rho - &expected).amax() < 1e-7 * scale,
        "{}",
        (&lin.model.a_rho - &expected).amax()
    );
    assert!(
        lin.k_rho_residual < 1e-6 * scale.max(1.0),
        "{}",
        lin.k_rho_residual
    );
    assert!(lin.checks.detectable && lin.checks.stabilizable);
    // The loads appear in the JSON only with loads.
    assert!(lin.to_json().get("loads").is_some());
    assert!(base.to_json().get("loads").is_none());
}

#[test]
fn a_load_no_sensor_sees_is_named_with_the_sensor_that_would() {
    // The arm without its q1 encoder: a constant torque on joint 1 and a contact offset
    // then give the same measurements, so the load cannot be estimated.
    let text = std::fs::read_to_string(root().join("tests/fixtures/specs/three_link_loads.toml"))
        .unwrap()
        .replace(
            "name = \"q1\"\nrow = { \"q.joint1\" = 1.0 }\nnoise = 0.01\n",
            "",
        )
        .replacen("[[sensor]]\n\n", "", 1);
    let s = spec_text("robots/three_link.urdf", &text).expect("valid");
    assert_eq!(s.sensors.len(), 3, "{text}");
    let i = inputs(
        "robots/three_link.urdf",
        Some("tests/fixtures/specs/three_link_ones.toml"),
    );
    let lin = linearize(&i.urdf.model, &s, &LinearizeOptions::default()).unwrap();
    let w = lin.warnings.join("\n");
    assert!(w.contains("load.joint1") && w.contains("invisible"), "{w}");
    assert!(w.contains("q.joint1"), "{w}");
    // With q1 back, it is estimated and no warning names it.
    let full = inputs(
        "robots/three_link.urdf",
        Some("tests/fixtures/specs/three_link_loads.toml"),
    );
    let lin = linearize(&full.urdf.model, &full.spec, &LinearizeOptions::default()).unwrap();
    assert!(
        !lin.warnings.join("\n").contains("load."),
        "{:?}",
        lin.warnings
    );
    assert_eq!(lin.load_basis.shape(), (1, lin.model.n_rho()));
}

/// The steady state of the continuous closed loop under a constant torque d on every
/// actuated coordinate (the plant gains B d, the observer knows nothing of it), from the
/// design's matrices alone: the deviation of the actuated coordinates, −[N_q 0] A⁻¹ [B; 0] d.
fn dc_offset(robot: &str, d: &StoredDesign) -> f64 {
    let (a_r, a_rho, b, ce) = (
        m(&d.model.A_r),
        m(&d.model.A_rho),
        m(&d.model.B),
        m(&d.model.CE),
    );
    let (k, l) = (
        hinfgen::linearize::loads::append_columns(&m(&d.gains.K_r), &m(&d.gains.K_rho)),
        m(&d.gains.L),
    );
    let (nr, n) = (a_r.nrows(), ce.ncols());
    let mut a_c = DMatrix::zeros(n, n);
    a_c.view_mut((0, 0), (nr, nr)).copy_from(&a_r);
    a_c.view_mut((0, nr), (nr, n - nr)).copy_from(&a_rho);
    let mut b_bar = DMatrix::zeros(n, b.ncols());
    b_bar.view_mut((0, 0), b.shape()).copy_from(&b);
    let mut a = DMatrix::zeros(nr + n, nr + n);
    a.view_mut((0, 0), (nr, nr)).copy_from(&a_r);
    a.view_mut((0, nr), (nr, n)).copy_from(&(&b * &k));
    a.view_mut((nr, 0), (n, nr))
        .copy_from(&(&l * ce.columns(0, nr)));
    a.view_mut((nr, nr), (n, n))
        .copy_from(&(&a_c + &b_bar * &k - &l * &ce));
    let mut input = DMatrix::zeros(nr + n, b.ncols());
    input.view_mut((0, 0), b.shape()).copy_from(&b);
    let x = a
        .lu()
        .solve(&(-input))
        .expect("closed loop is invertible (Hurwitz)");
    let nmat = m(&d.model.N);
    let nv = nmat.nrows() / 2;
    let model = &design_inputs(robot).urdf.model;
    let names = model.coordinate_names();
    let act: Vec<usize> = d
        .input_names
        .iter()
        .map(|a| names.iter().position(|c| c == a).unwrap())
        .collect();
    // Deviation of each actuated coordinate per N·m of load on every motor.
    let dq = nmat.rows(0, nv) * x.rows(0, nr) * DVector::from_element(b.ncols(), 1.0);
    act.iter().map(|&i| dq[i].abs()).fold(0.0, f64::max)
}

fn design_inputs(which: &str) -> &'static Inputs {
    &design_of(which).0
}

#[test]
fn the_dc_gain_from_a_constant_load_vanishes_with_loads() {
    for (plain, loaded) in [("arm", "arm_loads"), ("quad", "quad_loads")] {
        let without = dc_offset(plain, &design_of(plain).1);
        let with = dc_offset(loaded, &design_of(loaded).1);
        eprintln!("{plain}: steady |δq| per N·m without loads {without:.3e}, with {with:.3e}");
        assert!(without > 1e-3, "{plain}: {without}");
        assert!(with < 1e-6 * without.max(1.0), "{loaded}: {with}");
    }
}

/// Runs the nonlinear plant with a constant torque `load` (N·m) added at every actuated
/// joint for `t` seconds; returns the final max |q − q₀| over the actuated coordinates.
fn nonlinear_offset(which: &str, load: f64, t: f64) -> f64 {
    let (i, d) = design_of(which);
    let model = &i.urdf.model;
    let q0 = DVector::from_column_slice(&d.q0);
    let mut plant = RobotPlant::new(model, &i.spec, &q0)
        .unwrap()
        .with_baumgarte(Baumgarte::default());
    for &v in &i.spec.actuated {
        plant.load[v] = load;
    }
    let s = Scenario::at_rest(q0.clone(), model.nv, d.disturbance_names.len(), t);
    let r = simulate(d, &plant, &s, &SimOptions::default()).unwrap();
    assert!(r.failure.is_none(), "{which}: {:?}", r.failure);
    let dq =
        hinfgen::dynamics::difference(model, &q0, &DVector::from_column_slice(&r.final_q)).unwrap();
    i.spec
        .actuated
        .iter()
        .map(|&v| dq[v].abs())
        .fold(0.0, f64::max)
}

#[test]
fn arm_returns_to_its_set_point_under_a_constant_motor_load() {
    // The nonlinear plant gets 2 N·m on joint 1, the design estimates a force at link 2
    // (any load is matched on this one-dimensional manifold). The load pole is at about
    // −0.1 rad/s (the γ-optimal observer has no reason to be faster; docs/method.md §3b),
    // so after 60 s the offset is a few e-folds below the one without the load state.
    let (with, without) = (
        nonlinear_offset("arm_force", 2.0, 60.0),
        nonlinear_offset("arm", 2.0, 60.0),
    );
    eprintln!(
        "arm, 2 N·m on joint1 for 60 s: |δq| with the load state {with:.3e}, without {without:.3e}"
    );
    assert!(without > 1e-3, "{without}");
    assert!(with < 0.02 * without, "{with} vs {without}");
}

/// A `[[load]]` on a coordinate that also gives a `link` is told so once, as a load (it
/// was also told "`link` does not apply to a `joint` disturbance", a section it never wrote).
#[test]
fn a_load_key_of_the_other_kind_is_reported_once_as_a_load() {
    let text = std::fs::read_to_string(root().join("robots/quadruped.toml")).unwrap()
        + "\n[[load]]\nname = \"extra\"\ncoordinate = \"back_hip\"\nlink = \"body\"\n";
    let err = hinfgen::spec::Spec::from_toml("edited.toml", &text).expect_err("refused");
    let messages: Vec<String> = err.iter().map(|e| e.message().to_string()).collect();
    assert_eq!(messages.len(), 1, "{messages:?}");
    assert!(
        messages[0].contains("a load on a `coordinate`"),
        "{messages:?}"
    );
    assert!(!messages[0].contains("disturbance"), "{messages:?}");
}
