//! Issue 25: `u0 = "equilibrium"` takes, among the torques that hold q₀ within the effort
//! limits, the one with the most margin at every ground contact; `u0 = "minimum_norm"` keeps
//! the minimum-norm one. Checked on solo12 (four point feet) and the planar quadruped (two),
//! each against readings the program does not make: the drift, the contact states of
//! `GroundPoint::state`, and random torques of the same family.

use hinfgen::dynamics::{ConstrainedPlant, ContactState, RobotPlant};
use hinfgen::inputs::Inputs;
use hinfgen::linearize::scheme::{self, OperatingPoint};
use hinfgen::linearize::{linearize, Linearization, LinearizeError, LinearizeOptions};
use hinfgen::spec::InputPoint;
use nalgebra::{DMatrix, DVector};

use super::common::root;

fn text(robot: &str) -> String {
    std::fs::read_to_string(root().join(format!("robots/{robot}.toml"))).unwrap()
}

/// The robot with its shipped spec edited by `edit` (and its URDF by `edit_urdf`).
fn inputs_with(
    robot: &str,
    edit: impl Fn(String) -> String,
    edit_urdf: impl Fn(String) -> String,
) -> Inputs {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join(format!("{robot}.toml"));
    std::fs::write(&spec, edit(text(robot))).unwrap();
    let urdf = dir.path().join(format!("{robot}.urdf"));
    let urdf_text = std::fs::read_to_string(root().join(format!("robots/{robot}.urdf"))).unwrap();
    std::fs::write(&urdf, edit_urdf(urdf_text)).unwrap();
    hinfgen::inputs::load(&urdf, Some(&spec)).unwrap_or_else(|e| panic!("{robot}: {e:?}"))
}

fn with_u0(robot: &str, u0: &str) -> Inputs {
    inputs_with(
        robot,
        |t| t.replace("u0 = \"equilibrium\"", &format!("u0 = \"{u0}\"")),
        |t| t,
    )
}

fn lin(inputs: &Inputs) -> Linearization {
    linearize(
        &inputs.urdf.model,
        &inputs.spec,
        &LinearizeOptions::default(),
    )
    .expect("linearizes")
}

/// The contact states at (q₀, 0, u, 0), read by `GroundPoint::state`.
fn states(inputs: &Inputs, q0: &DVector<f64>, u: &DVector<f64>) -> Vec<ContactState> {
    let plant = RobotPlant::new(&inputs.urdf.model, &inputs.spec, q0).unwrap();
    let v = DVector::zeros(plant.model.nv);
    let w = DVector::zeros(plant.nw());
    plant.acceleration_and_contacts(q0, &v, u, &w).unwrap().1
}

/// The smallest margin of point feet (N) from their states: min(f_n, μ f_n − |f_t|).
fn point_margin(inputs: &Inputs, q0: &DVector<f64>, u: &DVector<f64>) -> f64 {
    let plant = RobotPlant::new(&inputs.urdf.model, &inputs.spec, q0).unwrap();
    states(inputs, q0, u)
        .iter()
        .zip(&plant.contacts)
        .map(|(s, c)| s.normal.min(c.friction * s.normal - s.tangential))
        .fold(f64::INFINITY, f64::min)
}

fn drift(inputs: &Inputs, l: &Linearization, u: &DVector<f64>) -> f64 {
    let plant = RobotPlant::new(&inputs.urdf.model, &inputs.spec, &l.q0).unwrap();
    let op = OperatingPoint {
        q: l.q0.clone(),
        v: l.v0.clone(),
        u: u.clone(),
    };
    scheme::drift(&plant, &op, &l.null_basis).unwrap().norm()
}

fn weight(inputs: &Inputs) -> f64 {
    inputs.urdf.model.total_mass() * 9.81
}

#[test]
fn solo12_stands_without_pushing_its_feet_sideways() {
    let inputs = with_u0("solo12", "equilibrium");
    let l = lin(&inputs);
    let s = l.standing.as_ref().expect("ground contacts");
    eprintln!("solo12: {s:#?}\nu0 = {}\nu_mn = {}", l.u0, l.u_minimum_norm);
    assert_eq!(s.chosen, InputPoint::Equilibrium);
    assert_eq!(s.family_dimension, 6);
    assert_eq!(l.u0, l.u_eq);
    // it holds q₀
    let d = drift(&inputs, &l, &l.u0);
    assert!(d < 1e-9, "drift {d}");
    // the weight on the feet, pushed straight down
    let st = states(&inputs, &l.q0, &l.u0);
    let total: f64 = st.iter().map(|s| s.normal).sum();
    let w = weight(&inputs);
    assert!((total - w).abs() < 1e-6 * w, "{total} vs {w}");
    for (c, s) in s.contacts.iter().zip(&st) {
        assert!(c.minimum_norm.friction_ratio > 0.3, "{c:?}");
        assert!(c.chosen.friction_ratio < 1e-3, "{c:?}");
        assert_eq!(c.chosen.normal, s.normal);
    }
    // the margin: μ f_n − |f_t| of the most loaded-least foot, as the states give it
    let m = point_margin(&inputs, &l.q0, &l.u0);
    assert!((m - s.margin_n).abs() < 1e-6 * w, "{m} vs {}", s.margin_n);
    assert!(s.margin_n > s.minimum_norm_margin_n);
}

/// An orthonormal basis of null(B) of the linear model (B's own rank cut, 1e-7 relative).
fn family(l: &Linearization) -> DMatrix<f64> {
    let b = &l.model.b;
    let svd = hinfgen::linalg::jacobi_svd(b).unwrap();
    let cut = 1e-7 * svd.sigma.max();
    let cols: Vec<usize> = (0..b.ncols()).filter(|&k| svd.sigma[k] <= cut).collect();
    DMatrix::from_fn(b.ncols(), cols.len(), |i, j| svd.v[(i, cols[j])])
}

/// Deterministic numbers in [−1, 1).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

/// No torque of the family near the chosen one stands with more margin, by the contact
/// states alone (the program's matrices play no part).
#[test]
fn no_holding_torque_beside_solo12_s_has_more_margin() {
    let inputs = with_u0("solo12", "equilibrium");
    let l = lin(&inputs);
    let z = family(&l);
    assert_eq!(z.ncols(), 6);
    let w = weight(&inputs);
    let best = point_margin(&inputs, &l.q0, &l.u0);
    let mut seed = 25;
    let mut seen = 0;
    for scale in [1e-3, 1e-2, 1e-1] {
        for _ in 0..40 {
            let eta = DVector::from_fn(z.ncols(), |_, _| lcg(&mut seed));
            let u = &l.u0 + &z * eta.normalize() * scale;
            // still holds q₀ (the family is exact: d is affine in u)
            assert!(drift(&inputs, &l, &u) < 1e-6, "{}", drift(&inputs, &l, &u));
            let m = point_margin(&inputs, &l.q0, &u);
            assert!(m <= best + 2e-6 * w, "{m} > {best} at scale {scale}");
            seen += 1;
        }
    }
    assert_eq!(seen, 120);
    // and the minimum-norm torque has less
    assert!(point_margin(&inputs, &l.q0, &l.u_minimum_norm) < best - 0.1 * w / 4.0);
}

#[test]
fn the_quadruped_stands_on_its_feet_without_squeezing_the_ground() {
    let inputs = with_u0("quadruped", "equilibrium");
    let l = lin(&inputs);
    let s = l.standing.as_ref().expect("ground contacts");
    eprintln!("quadruped: {s:#?}");
    assert_eq!(s.family_dimension, 1);
    assert!(drift(&inputs, &l, &l.u0) < 1e-9);
    let st = states(&inputs, &l.q0, &l.u0);
    let w = weight(&inputs);
    let total: f64 = st.iter().map(|s| s.normal).sum();
    assert!((total - w).abs() < 1e-6 * w);
    // the minimum-norm torque pushes the back foot at 0.018 of its normal force
    assert!((s.contacts[0].minimum_norm.friction_ratio - 0.0178).abs() < 5e-4);
    for c in &s.contacts {
        assert!(c.chosen.friction_ratio < 1e-4, "{c:?}");
        // the two feet share the weight as statics says: the family cannot move it
        assert!((c.chosen.normal - c.minimum_norm.normal).abs() < 1e-6 * w);
    }
    let m = point_margin(&inputs, &l.q0, &l.u0);
    assert!((m - s.margin_n).abs() < 1e-6 * w);
    // one direction: both ways along it lose margin
    let z = family(&l);
    for sign in [1.0, -1.0] {
        let u = &l.u0 + z.column(0) * (sign * 0.05);
        assert!(point_margin(&inputs, &l.q0, &u) < m);
    }
}

/// `u0 = "minimum_norm"` is the minimum-norm torque of before, bit for bit, and so is
/// "equilibrium" where nothing stands on the ground.
#[test]
fn minimum_norm_is_the_old_torque_bit_for_bit() {
    for robot in ["solo12", "quadruped"] {
        let inputs = with_u0(robot, "minimum_norm");
        let l = lin(&inputs);
        let plant = RobotPlant::new(&inputs.urdf.model, &inputs.spec, &l.q0).unwrap();
        let op = OperatingPoint {
            q: l.q0.clone(),
            v: l.v0.clone(),
            u: DVector::zeros(plant.nu()),
        };
        let old = scheme::equilibrium_input(&plant, &op, &l.null_basis).unwrap();
        assert_eq!(l.u0, old, "{robot}");
        assert_eq!(l.u_minimum_norm, old, "{robot}");
        let s = l.standing.as_ref().unwrap();
        assert_eq!(s.chosen, InputPoint::MinimumNorm);
        assert_eq!(s.margin_n, s.minimum_norm_margin_n);
        let chosen = lin(&with_u0(robot, "equilibrium"));
        assert_eq!(chosen.u_minimum_norm, old, "{robot}");
    }
    // the arms: no ground contact, so "equilibrium" is the torque their design.json holds
    for robot in ["three_link", "three_link_paper"] {
        let inputs = with_u0(robot, "equilibrium");
        let l = lin(&inputs);
        assert!(l.standing.is_none());
        assert_eq!(l.u0, l.u_minimum_norm);
        assert_eq!(l.u0, lin(&with_u0(robot, "minimum_norm")).u0, "{robot}");
        let d = hinfgen::codegen::StoredDesign::read(
            &root().join(format!("generated/{robot}/design.json")),
        )
        .unwrap();
        assert_eq!(l.u0.as_slice(), &d.u0[..], "{robot}");
    }
}

/// Bilateral pins (the profiling fixture's solo12 holds its feet without `contact =
/// "ground"`): a family of holding torques, but no floor to judge them by.
#[test]
fn without_ground_contacts_equilibrium_is_the_minimum_norm_torque() {
    let inputs = hinfgen::inputs::load(
        &root().join("robots/solo12.urdf"),
        Some(&root().join("tests/fixtures/specs/solo12_floating.toml")),
    )
    .unwrap();
    assert_eq!(inputs.spec.spec.operating_point.u0, InputPoint::Equilibrium);
    let l = lin(&inputs);
    assert!(l.standing.is_none());
    assert_eq!(family(&l).ncols(), 6);
    assert_eq!(l.u0, l.u_minimum_norm);
    let edited = hinfgen::inputs::load(&root().join("robots/solo12.urdf"), {
        let dir = tempfile::tempdir().unwrap().keep();
        let p = dir.join("solo12_floating.toml");
        let t = std::fs::read_to_string(root().join("tests/fixtures/specs/solo12_floating.toml"))
            .unwrap()
            .replace("u0 = \"equilibrium\"", "u0 = \"minimum_norm\"");
        std::fs::write(&p, t).unwrap();
        Some(&p.clone())
    })
    .unwrap();
    assert_eq!(l.u0, lin(&edited).u0);
}

/// The error of a stance no torque holds: its code, the contact and the lever, at the
/// spec's `u0` line.
fn refused(inputs: &Inputs, expect_at: &str, help: &str) -> String {
    let err = linearize(
        &inputs.urdf.model,
        &inputs.spec,
        &LinearizeOptions::default(),
    )
    .expect_err("no torque stands");
    let LinearizeError::NoStandingTorque(e) = &err else {
        panic!("{err:?}")
    };
    use miette::Diagnostic;
    assert_eq!(
        err.code().unwrap().to_string(),
        "hinfgen::linearize::no_standing_torque"
    );
    let h = err.help().unwrap().to_string();
    eprintln!("{err}\n  help: {h}");
    assert_eq!(e.limiting, expect_at);
    assert!(h.contains(help), "help: {h}");
    let label = err.labels().unwrap().next().expect("a label");
    let text = inputs.spec.spec.source.text();
    let line = text[..label.offset()].lines().count();
    let at = text.lines().nth(line.max(1) - 1).unwrap();
    assert!(at.contains("u0 = \"equilibrium\""), "labelled {at:?}");
    err.to_string()
}

#[test]
fn a_stance_that_needs_more_friction_than_the_floor_gives_is_refused() {
    // gravity tilted forward on a level floor: the feet must hold 0.2 m g along it,
    // with μ = 0.1
    let inputs = inputs_with(
        "quadruped",
        |t| {
            t.replace("gravity = [0, 0, -9.81]", "gravity = [-2, 0, -9.81]")
                .replace("friction = 0.8", "friction = 0.1")
                .replace(
                    "contact = \"ground\"",
                    "contact = \"ground\"\nnormal = [0, 0, 1]",
                )
        },
        |t| t,
    );
    // the friction that lets a torque stand is the tilt's 2/9.81 (both feet then push
    // along the same line); the torque with the most margin at μ = 0.1 leaves both feet
    // at the same (negative) margin, the first is named
    let msg = refused(&inputs, "back_foot", "raise `friction` to at least 0.2039");
    assert!(msg.contains("where μ = 0.1"), "{msg}");
    // the same stance on the minimum-norm torque linearizes (the gate judges it)
    let ok = inputs_with(
        "quadruped",
        |t| {
            t.replace("gravity = [0, 0, -9.81]", "gravity = [-2, 0, -9.81]")
                .replace("friction = 0.8", "friction = 0.1")
                .replace("u0 = \"equilibrium\"", "u0 = \"minimum_norm\"")
                .replace(
                    "contact = \"ground\"",
                    "contact = \"ground\"\nnormal = [0, 0, 1]",
                )
        },
        |t| t,
    );
    lin(&ok);
}

/// The command line: a non-zero exit with the code, the foot and the lever; and
/// `hinfgen linearize` prints the standing forces of a stance that holds.
#[test]
fn the_cli_refuses_it_and_prints_the_standing_forces() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("quadruped.toml");
    std::fs::write(
        &spec,
        text("quadruped")
            .replace("gravity = [0, 0, -9.81]", "gravity = [-2, 0, -9.81]")
            .replace("friction = 0.8", "friction = 0.1")
            .replace(
                "contact = \"ground\"",
                "contact = \"ground\"\nnormal = [0, 0, 1]",
            ),
    )
    .unwrap();
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_hinfgen"))
            .args(args)
            .current_dir(root())
            .output()
            .unwrap();
        (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let (code, _, err) = run(&[
        "linearize",
        "robots/quadruped.urdf",
        "--spec",
        spec.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    for part in [
        "hinfgen::linearize::no_standing_torque",
        "`back_foot`",
        "raise `friction` to at least 0.2039",
        "u0 = \"equilibrium\"",
    ] {
        assert!(err.contains(part), "{part}: {err}");
    }
    let (code, out, err) = run(&["linearize", "robots/quadruped.urdf"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("standing (u₀: equilibrium): smallest contact margin 61.21"),
        "{out}"
    );
    assert!(out.contains("back_foot: f_n 76.518 N"), "{out}");
}

#[test]
fn a_foot_that_would_have_to_pull_is_refused() {
    // the weight's line behind the back foot: the front one would pull whatever the torque
    let inputs = inputs_with(
        "quadruped",
        |t| {
            t.replace("gravity = [0, 0, -9.81]", "gravity = [-9, 0, -9.81]")
                .replace("friction = 0.8", "friction = 10.0")
                .replace(
                    "contact = \"ground\"",
                    "contact = \"ground\"\nnormal = [0, 0, 1]",
                )
        },
        |t| t,
    );
    refused(&inputs, "front_foot", "centre of mass is over the feet");
}

#[test]
fn effort_limits_too_small_to_hold_the_stance_are_refused() {
    let inputs = inputs_with(
        "solo12",
        |t| t,
        |t| t.replace("effort=\"1000\"", "effort=\"0.2\""),
    );
    // every holding torque asks a hip or knee for about 0.42 N·m
    let msg = refused(&inputs, "FL_HFE", "effort limit of `FL_HFE`");
    assert!(msg.contains("exceeds the URDF effort limits"), "{msg}");
}

/// With u0 = "zero" the holding torque the design lacks (the gate's missing torque) is
/// the one "equilibrium" would choose, and a stored design alone gives it again.
#[test]
fn the_missing_torque_of_u0_zero_is_the_chosen_one() {
    let inputs = with_u0("quadruped", "zero");
    let l = lin(&inputs);
    assert!(l.u0.iter().all(|u| *u == 0.0));
    let chosen = lin(&with_u0("quadruped", "equilibrium"));
    assert_eq!(l.u_eq, chosen.u0);
    let plant = RobotPlant::new(&inputs.urdf.model, &inputs.spec, &l.q0).unwrap();
    let op = OperatingPoint {
        q: l.q0.clone(),
        v: l.v0.clone(),
        u: l.u0.clone(),
    };
    let again = hinfgen::linearize::equilibrium::rest_torque(&plant, &op, &l.null_basis).unwrap();
    assert_eq!(again, l.u_eq);
}

/// Bolt's soles: the chosen torque keeps the centres of pressure where they were and
/// takes the sideways force off both feet; a sole moved off the standing centre of
/// pressure is refused with the foot and the lever.
#[test]
fn bolt_stands_on_its_soles_without_pushing_them_sideways() {
    let inputs = with_u0("bolt", "equilibrium");
    let l = lin(&inputs);
    let s = l.standing.as_ref().expect("ground contacts");
    assert_eq!(s.family_dimension, 3);
    assert!(drift(&inputs, &l, &l.u0) < 1e-9);
    let w = weight(&inputs);
    let st = states(&inputs, &l.q0, &l.u0);
    for (c, x) in s.contacts.iter().zip(&st) {
        assert!(c.minimum_norm.friction_ratio > 0.1, "{c:?}");
        assert!(c.chosen.friction_ratio < 1e-4, "{c:?}");
        assert!(c.chosen.cop_margin.unwrap() >= c.minimum_norm.cop_margin.unwrap() - 1e-9);
        assert_eq!(x.violation, None);
        // friction limits it: μ f_n at the least loaded foot
        assert!(s.margin_n <= 0.8 * x.normal + 1e-6 * w);
    }
    let least = st.iter().map(|x| x.normal).fold(f64::INFINITY, f64::min);
    assert!(
        (s.margin_n - 0.8 * least).abs() < 1e-5 * w,
        "{}",
        s.margin_n
    );
    let tips = inputs_with(
        "bolt",
        |t| t.replacen("x = [-0.0077, 0.0077]", "x = [0.02, 0.03]", 1),
        |t| t,
    );
    let msg = refused(&tips, "FL_FOOT", "give the sole its real size");
    assert!(msg.contains("outside its sole"), "{msg}");
}

/// design.json holds the before and after under `operating_point.standing`, and REPORT.md
/// shows them in its operating-point section; a robot without ground contacts has neither.
#[test]
fn design_json_and_the_report_show_the_standing_forces_before_and_after() {
    use hinfgen::report::{self, ReportOptions};
    let inputs = with_u0("quadruped", "equilibrium");
    let opts = hinfgen::design::DesignOptions::from_spec(&inputs.spec);
    let d = hinfgen::design::design(&inputs.urdf.model, &inputs.spec, &opts, |_, _| {})
        .expect("designs");
    let stored = hinfgen::codegen::store(&inputs, &d).expect("stored");
    let json: serde_json::Value = serde_json::from_str(&stored.to_json().unwrap()).unwrap();
    let s = &json["operating_point"]["standing"];
    assert_eq!(s["chosen"], "equilibrium");
    assert_eq!(s["family_dimension"], 1);
    let margin = s["margin_n"].as_f64().unwrap();
    assert!(margin > s["minimum_norm_margin_n"].as_f64().unwrap());
    let contacts = s["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 2);
    for c in contacts {
        for key in ["name", "friction", "minimum_norm", "chosen"] {
            assert!(c.get(key).is_some(), "contacts[].{key}");
        }
        for key in ["normal", "friction_ratio", "cop_margin"] {
            assert!(c["minimum_norm"].get(key).is_some(), "minimum_norm.{key}");
            assert!(c["chosen"].get(key).is_some(), "chosen.{key}");
        }
    }
    // and it reads back
    let back = hinfgen::codegen::StoredDesign::from_json("design.json", &stored.to_json().unwrap())
        .unwrap();
    assert_eq!(back, stored);
    let md = &report::render(
        &d,
        &inputs,
        &ReportOptions {
            timings: false,
            ..Default::default()
        },
    )
    .unwrap()
    .files[0]
        .1;
    let at = md.find("#### Standing forces").expect("the table");
    let table: Vec<&str> = md[at..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .collect();
    assert_eq!(table.len(), 4, "{table:?}");
    assert!(
        table[2].starts_with("| back_foot | 0.8 | 76.518 | 76.518 | 0.0177646 |"),
        "{}",
        table[2]
    );
    assert!(md[at..].contains("minimum-norm torque"));
    // the arm: no ground contact, no key, no table
    let arm = with_u0("three_link", "equilibrium");
    let opts = hinfgen::design::DesignOptions::from_spec(&arm.spec);
    let d = hinfgen::design::design(&arm.urdf.model, &arm.spec, &opts, |_, _| {}).unwrap();
    let stored = hinfgen::codegen::store(&arm, &d).unwrap();
    assert!(stored.operating_point.is_none());
    assert!(!stored.to_json().unwrap().contains("\"operating_point\""));
}

/// The three words of `u0`, and a misspelt one.
#[test]
fn u0_takes_three_words() {
    for (word, value) in [
        ("zero", InputPoint::Zero),
        ("equilibrium", InputPoint::Equilibrium),
        ("minimum_norm", InputPoint::MinimumNorm),
    ] {
        let t = text("quadruped").replace("u0 = \"equilibrium\"", &format!("u0 = \"{word}\""));
        let s = hinfgen::spec::Spec::from_toml("q.toml", &t).unwrap();
        assert_eq!(s.operating_point.u0, value);
        assert_eq!(value.name(), word);
        let at = s.operating_point.u0_span.clone().unwrap();
        assert_eq!(&t[at], format!("\"{word}\""));
    }
    let t = text("quadruped").replace("u0 = \"equilibrium\"", "u0 = \"minimum-norm\"");
    let errs = hinfgen::spec::Spec::from_toml("q.toml", &t).unwrap_err();
    let e = errs.iter().next().unwrap();
    eprintln!("{e}: {:?} / {:?}", e.help_text(), errs);
    assert!(
        e.message().contains("unknown value `minimum-norm`"),
        "{}",
        e.message()
    );
    let shown = format!("{errs:?}");
    assert!(
        shown.contains("`zero`, `equilibrium`, `minimum_norm`"),
        "{shown}"
    );
    assert!(e.help_text().unwrap_or_default().contains("minimum_norm"));
}
