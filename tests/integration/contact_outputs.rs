//! The ground contacts' forces as linear outputs (`[output] contact`), the certified
//! contact margin of the sampled linear loop, and K_ρ's part in null(B): each against a
//! second computation (the nonlinear plant's own contact states, a loop written here, the
//! nonlinear push experiment).

use hinfgen::design::contact_margin::{contact_margin, HORIZON_S};
use hinfgen::design::{design, Design, DesignOptions};
use hinfgen::dynamics::{ConstrainedPlant, RobotPlant};
use hinfgen::inputs::Inputs;
use hinfgen::linearize::contact_forces::ContactForces;
use hinfgen::linearize::{linearize, LinearizeOptions};
use nalgebra::{DMatrix, DVector};

use super::common::root;

fn text(robot: &str) -> String {
    std::fs::read_to_string(root().join(format!("robots/{robot}.toml"))).unwrap()
}

fn load(robot: &str, spec_text: &str) -> Result<Inputs, String> {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join(format!("{robot}.toml"));
    std::fs::write(&spec, spec_text).unwrap();
    hinfgen::inputs::load(&root().join(format!("robots/{robot}.urdf")), Some(&spec))
        .map_err(|e| format!("{e:?}"))
}

/// The quadruped with `line` instead of its `[output]` table's `contact = 1` (an empty
/// `line`: no contact rows).
fn quadruped_with_output(line: &str) -> String {
    let t = text("quadruped");
    assert!(
        t.contains("[output]\ncontact = 1\n"),
        "the shipped spec weighs its contacts"
    );
    t.replacen("[output]\ncontact = 1\n", &format!("[output]\n{line}\n"), 1)
}

fn designed(i: &Inputs) -> Design {
    design(
        &i.urdf.model,
        &i.spec,
        &DesignOptions::from_spec(&i.spec),
        |_, _| {},
    )
    .unwrap_or_else(|e| panic!("{:?}", miette::Report::new(e)))
}

#[test]
fn contact_weights_that_name_nothing_on_the_floor_are_refused_at_their_line() {
    let e = load("quadruped", &quadruped_with_output("contact = -1")).unwrap_err();
    assert!(e.contains("`contact` must be a finite number ≥ 0"), "{e}");
    let e = load(
        "quadruped",
        &quadruped_with_output("contact = { back_fot = 1 }"),
    )
    .unwrap_err();
    assert!(e.contains("`back_fot` is not a ground contact"), "{e}");
    assert!(e.contains("back_foot"), "suggests the contact: {e}");
    // a bilateral constraint named: told how to make it a ground contact
    let t = quadruped_with_output("contact = { front_foot = 1 }").replacen(
        "link = \"front_foot\"\naxes = [\"x\", \"z\"]\ncontact = \"ground\"",
        "link = \"front_foot\"\naxes = [\"x\", \"z\"]",
        1,
    );
    let e = load("quadruped", &t).unwrap_err();
    assert!(e.contains("is a bilateral constraint"), "{e}");
    assert!(e.contains("in the [[constraint]] `front_foot`"), "{e}");
    // no ground contact at all
    let t = text("three_link").replacen("[output]\n", "[output]\ncontact = 1\n", 1);
    let e = load("three_link", &t).unwrap_err();
    assert!(e.contains("no [[constraint]] is one"), "{e}");
}

/// The linear contact forces against the nonlinear plant's own contact states: at u₀ + δu
/// exactly (the solve is linear in u), and along a direction of the manifold's tangent
/// space to second order.
#[test]
fn the_linear_contact_forces_match_the_plant_s_contact_states() {
    let i = load("quadruped", &text("quadruped")).unwrap();
    let (model, spec) = (&i.urdf.model, &i.spec);
    let lin = linearize(model, spec, &LinearizeOptions::default()).unwrap();
    assert_eq!(lin.contact_forces.len(), 2);
    let plant = RobotPlant::new(model, spec, &lin.q0).unwrap();
    // the feet carry the weight
    let mass: f64 = model.bodies.iter().map(|b| b.mass).sum();
    let total: f64 = lin.contact_forces.iter().map(ContactForces::normal).sum();
    assert!(
        (total - mass * 9.81).abs() < 1e-6 * total,
        "{total} vs {}",
        mass * 9.81
    );
    let nw = plant.nw();
    let normal_at = |q: &DVector<f64>, v: &DVector<f64>, u: &DVector<f64>| -> Vec<f64> {
        let (_, states) = plant
            .acceleration_and_contacts(q, v, u, &DVector::zeros(nw))
            .unwrap();
        states.iter().map(|s| s.normal).collect()
    };
    let du = DVector::from_fn(lin.u0.len(), |k, _| 0.7 - 0.3 * k as f64);
    let got = normal_at(&lin.q0, &lin.v0, &(&lin.u0 + &du));
    for (c, g) in lin.contact_forces.iter().zip(&got) {
        let predicted = c.normal() + (&c.d_input * &du)[ContactForces::NORMAL];
        assert!(
            (predicted - g).abs() < 1e-9 * c.normal(),
            "{predicted} vs {g}"
        );
    }
    // along the first active direction, as a velocity (the forces are affine in v only
    // through damping and J̇v, so to first order)
    let nv = model.nv;
    let dir = lin.null_basis.column(0).into_owned();
    let h = 1e-4;
    let v = dir.rows(nv, nv).into_owned() * h;
    let q = plant.integrate(&lin.q0, &(dir.rows(0, nv).into_owned() * h));
    let got = normal_at(&q, &(&lin.v0 + &v), &lin.u0);
    for (c, g) in lin.contact_forces.iter().zip(&got) {
        let predicted = c.normal() + (&c.d_state * &dir)[ContactForces::NORMAL] * h;
        let first_order = ((&c.d_state * &dir)[ContactForces::NORMAL] * h).abs();
        assert!(
            (predicted - g).abs() < 1e-3 * first_order.max(1e-9),
            "{predicted} vs {g} (first-order change {first_order})"
        );
    }
}

/// `[output] contact` appends the named margin rows; each reads the margin's deviation
/// over its standing value.
#[test]
fn contact_rows_are_the_margins_over_their_standing_values() {
    let plain = load("quadruped", &quadruped_with_output("")).unwrap();
    let weighted = load("quadruped", &quadruped_with_output("contact = 2")).unwrap();
    let a = linearize(&plain.urdf.model, &plain.spec, &LinearizeOptions::default()).unwrap();
    let b = linearize(
        &weighted.urdf.model,
        &weighted.spec,
        &LinearizeOptions::default(),
    )
    .unwrap();
    // planar: the normal force and the two faces ±f_x ≤ μ f_n per foot
    assert_eq!(
        b.contact_output_rows,
        [
            "back_foot.normal",
            "back_foot.friction1",
            "back_foot.friction2",
            "front_foot.normal",
            "front_foot.friction1",
            "front_foot.friction2"
        ]
    );
    let nz = a.model.n_z();
    assert_eq!(b.model.n_z(), nz + 6);
    // the back foot's normal row: 2·(∂f_n/∂u)/f_n₀
    let c = &b.contact_forces[0];
    let expect = c.d_input.row(ContactForces::NORMAL) * (2.0 / c.normal());
    let got = b.model.d12.row(nz);
    assert!(
        (got - &expect).amax() < 1e-12 * expect.amax(),
        "{got} vs {expect}"
    );
    // its first friction face: 2·(μ ∂f_n − ∂f_x)/(μ f_n₀ − f_x₀)
    let g0 = c.friction * c.normal() - c.standing[0];
    let expect = (c.d_input.row(2) * c.friction - c.d_input.row(0)) * (2.0 / g0);
    let got = b.model.d12.row(nz + 1);
    assert!(
        (got - &expect).amax() < 1e-12 * expect.amax(),
        "{got} vs {expect}"
    );
}

/// The certified push amplitude against a sampled loop written here from the stored
/// matrices: just below it every friction face and normal force of every foot stays
/// positive, just above one of them does not.
#[test]
fn the_certified_push_is_where_an_independent_linear_loop_first_closes_a_margin() {
    let i = load("quadruped", &text("quadruped")).unwrap();
    let d = designed(&i);
    let cm = d.contact_margin.clone().expect("ground contacts");
    let a = cm.pushes[0].amplitude.expect("a push closes a margin");
    assert_eq!(cm.pushes[0].contact.as_deref(), Some("back_foot"));
    let (p, c) = (&d.sampled.plant, &d.sampled.controller);
    let lin = &d.linearization;
    // the smallest margin (N) over the run, μ f_n − |f_x| and f_n per foot
    let worst = |amp: f64| -> f64 {
        let mut r = DVector::zeros(p.phi.nrows());
        let mut xh = DVector::zeros(c.phi.nrows());
        let mut worst = f64::INFINITY;
        let steps = (HORIZON_S / p.dt).round() as usize;
        for k in 0..=steps {
            let w = amp * (-(k as f64) * p.dt).exp();
            let u = &c.k * &xh;
            let y = &p.c * &r; // a push does not enter the sensors
            let x_phys = &lin.null_basis * &r;
            for f in &lin.contact_forces {
                let s = &f.standing + &f.d_state * &x_phys + &f.d_input * &u + &f.d_push * w;
                let fnorm = s[ContactForces::NORMAL];
                worst = worst.min(fnorm).min(f.friction * fnorm - s[0].abs());
            }
            let w_vec = DVector::from_element(1, w);
            r = &p.phi * &r + &p.gamma_u * &u + &p.gamma_w * &w_vec;
            xh = &c.phi * &xh + &c.gamma * y;
        }
        worst
    };
    assert!(worst(a * 0.999) > 0.0, "{}", worst(a * 0.999));
    assert!(worst(a * 1.001) < 0.0, "{}", worst(a * 1.001));
    // recomputed from the design: the same figure
    let again = contact_margin(lin, &d.sampled, HORIZON_S).unwrap();
    assert_eq!(again, cm);
}

/// K_ρ's null(B) part changes nothing the active states feel, and it keeps the feet
/// nearer their standing forces against a heavier robot than the paper's −B⁺A_ρ.
#[test]
fn the_null_space_load_cancellation_moves_nothing_and_spares_the_feet() {
    let i = load("quadruped", &text("quadruped")).unwrap();
    let lin = linearize(&i.urdf.model, &i.spec, &LinearizeOptions::default()).unwrap();
    let m = &lin.model;
    let z = m.k_rho_null.as_ref().expect("two feet: B has a null space");
    assert!(z.amax() > 0.0);
    // B Z Ξ = 0: the cancellation is the paper's
    assert!(
        (&m.b * z).amax() < 1e-8 * m.b.amax() * z.amax(),
        "{}",
        &m.b * z
    );
    assert!(lin.k_rho_residual < 1e-8);
    // the heavier robot: the missing torque 0.1 u₀, the load the observer sees, the torque
    // each K_ρ answers with; the contact forces' error from the ideal 0.1 u₀
    let du = &lin.u0 * 0.1;
    let rho = hinfgen::linalg::pinv(&m.a_rho) * (-(&m.b * &du));
    let k_paper = -hinfgen::linalg::pinv(&m.b) * &m.a_rho;
    let error = |k: &DMatrix<f64>| -> f64 {
        let u = k * &rho - &du;
        lin.contact_forces
            .iter()
            .map(|c| {
                let s = &c.d_input * &u;
                // tangential force over the friction margin
                s[0].abs() / c.friction_margin()
            })
            .fold(0.0, f64::max)
    };
    let (paper, ours) = (error(&k_paper), error(&m.k_rho()));
    assert!(ours < 0.5 * paper, "paper {paper}, with null(B) {ours}");
}
