//! Floating-base dynamics (`base = "floating"`: a free-flyer root joint `root_joint`
//! added in front of the URDF) against Pinocchio 4.1's
//! `buildModelFromUrdf(urdf, JointModelFreeFlyer())` (`tests/fixtures/pinocchio_floating/`).
//!
//! Tolerance, per entry: |ours − pinocchio| ≤ 1e-9 · max(1, |pinocchio|). Joints are
//! matched by name; each joint's block of q (x y z qx qy qz qw for the root) and of v
//! (vx vy vz wx wy wz in the base frame's own axes) is in the same order on both sides.

use hinfgen::dynamics::{self, Workspace};
use hinfgen::model::{Base, Model, ROOT_JOINT};
use hinfgen::urdf;
use nalgebra::{DVector, Vector3};
use serde_json::Value;

const TOL: f64 = 1e-9;

fn fixture(path: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(path)
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn mat_of(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("array").iter().map(vec_of).collect()
}

/// The floating-base model of a fixture URDF, as `hinfgen` loads it for `base = "floating"`.
pub fn floating_model(stem: &str) -> Model {
    urdf::load_file(fixture(&format!("urdf/{stem}.urdf")))
        .unwrap()
        .with_base(Base::Floating)
        .unwrap()
        .model
}

struct Checker {
    worst: f64,
    worst_at: String,
    compared: usize,
    failures: Vec<String>,
}

impl Checker {
    fn entry(&mut self, what: &str, ours: f64, reference: f64) {
        let err = (ours - reference).abs() / reference.abs().max(1.0);
        self.compared += 1;
        if err > self.worst || err.is_nan() {
            self.worst = err;
            self.worst_at = what.to_string();
        }
        if err.is_nan() || err > TOL {
            self.failures
                .push(format!("{what}: ours {ours:e} vs pinocchio {reference:e}"));
        }
    }
}

/// (worst scaled error, entries compared) for one robot; panics on a mismatch.
fn check_robot(stem: &str) -> (f64, usize) {
    let reference: Value = serde_json::from_str(
        &std::fs::read_to_string(fixture(&format!(
            "pinocchio_floating/{stem}.floating.pinocchio.json"
        )))
        .unwrap(),
    )
    .unwrap();
    let model = floating_model(stem);
    assert_eq!(reference["root_joint"], ROOT_JOINT);
    assert_eq!(
        reference["nq"].as_u64().unwrap() as usize,
        model.nq,
        "{stem}: nq"
    );
    assert_eq!(
        reference["nv"].as_u64().unwrap() as usize,
        model.nv,
        "{stem}: nv"
    );
    let g = vec_of(&reference["gravity"]);
    let gravity = Vector3::new(g[0], g[1], g[2]);
    // qperm[i] / vperm[i]: our index of Pinocchio's q / v entry i.
    let (mut qperm, mut vperm, mut vnames) = (Vec::new(), Vec::new(), Vec::new());
    let names = model.coordinate_names();
    for c in reference["coordinates"].as_array().unwrap() {
        let c = c.as_str().unwrap();
        let j = &model.joints[model
            .joint_index(c)
            .unwrap_or_else(|| panic!("{stem}: joint {c}"))];
        qperm.extend(j.idx_q..j.idx_q + j.kind.nq());
        vperm.extend(j.idx_v..j.idx_v + j.kind.nv());
        vnames.extend(names[j.idx_v..j.idx_v + j.kind.nv()].iter().cloned());
    }
    assert_eq!((qperm.len(), vperm.len()), (model.nq, model.nv));
    assert_eq!(
        &vnames[..6],
        &[
            "root_joint.vx",
            "root_joint.vy",
            "root_joint.vz",
            "root_joint.wx",
            "root_joint.wy",
            "root_joint.wz"
        ]
    );
    let to_ours = |x: &[f64], p: &[usize]| {
        let mut out = DVector::zeros(x.len());
        for (i, &k) in p.iter().enumerate() {
            out[k] = x[i];
        }
        out
    };
    let mut c = Checker {
        worst: 0.0,
        worst_at: String::new(),
        compared: 0,
        failures: Vec::new(),
    };
    let mut ws = Workspace::new(&model).unwrap();
    let samples = reference["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 4);
    for (s, sample) in samples.iter().enumerate() {
        let q = to_ours(&vec_of(&sample["q"]), &qperm);
        let v = to_ours(&vec_of(&sample["v"]), &vperm);
        let tau = to_ours(&vec_of(&sample["tau"]), &vperm);
        let a = to_ours(&vec_of(&sample["a"]), &vperm);
        let vector = |c: &mut Checker, key: &str, ours: &DVector<f64>| {
            for (i, (&k, r)) in vperm.iter().zip(vec_of(&sample[key])).enumerate() {
                c.entry(
                    &format!("{stem} sample {s} {key}[{}]", vnames[i]),
                    ours[k],
                    r,
                );
            }
        };
        let h = ws.mass_matrix(&model, &q).unwrap().clone();
        for (i, row) in mat_of(&sample["mass_matrix"]).iter().enumerate() {
            for (j, &r) in row.iter().enumerate() {
                let what = format!("{stem} sample {s} M[{},{}]", vnames[i], vnames[j]);
                c.entry(&what, h[(vperm[i], vperm[j])], r);
            }
        }
        let nle = ws
            .nonlinear_effects(&model, &q, &v, &gravity)
            .unwrap()
            .clone();
        vector(&mut c, "nonlinear_effects", &nle);
        let gt = ws.gravity_torque(&model, &q, &gravity).unwrap().clone();
        vector(&mut c, "gravity_torque", &gt);
        let id = ws
            .inverse_dynamics(&model, &q, &v, &a, &gravity)
            .unwrap()
            .clone();
        vector(&mut c, "inverse_dynamics", &id);
        let fd = ws.forward_dynamics(&model, &q, &v, &tau, &gravity).unwrap();
        vector(&mut c, "forward_dynamics", &fd);

        ws.forward_kinematics_velocity(&model, &q, &v).unwrap();
        let frames = sample["frames"].as_object().unwrap();
        // Every URDF link is a frame on both sides (Pinocchio's `universe` and joint
        // frames are not in the file).
        assert_eq!(frames.len(), model.frames.len(), "{stem}: frames");
        for (name, rf) in frames {
            let f = dynamics::frame_id(&model, name).unwrap();
            let at = |what: &str| format!("{stem} sample {s} {name}.{what}");
            let m = ws.frame_placement(&model, f).unwrap();
            for (k, p) in vec_of(&rf["position"]).into_iter().enumerate() {
                c.entry(&at(&format!("position[{k}]")), m.translation.vector[k], p);
            }
            let rot = ws.frame_rotation(&model, f).unwrap();
            for (i, row) in mat_of(&rf["rotation"]).iter().enumerate() {
                for (j, &r) in row.iter().enumerate() {
                    c.entry(&at(&format!("rotation[{i},{j}]")), rot[(i, j)], r);
                }
            }
            let jl = ws
                .frame_jacobian_linear(&model, f, &Vector3::zeros())
                .unwrap();
            let ja = ws.frame_jacobian_angular(&model, f).unwrap();
            for (key, jac) in [("jacobian_linear", &jl), ("jacobian_angular", &ja)] {
                for (i, row) in mat_of(&rf[key]).iter().enumerate() {
                    for (j, &r) in row.iter().enumerate() {
                        c.entry(
                            &at(&format!("{key}[{i},{}]", vnames[j])),
                            jac[(i, vperm[j])],
                            r,
                        );
                    }
                }
            }
            let dl = ws
                .frame_jdot_v_linear(&model, f, &Vector3::zeros())
                .unwrap();
            let da = ws.frame_jdot_v_angular(&model, f).unwrap();
            for (key, d) in [("jdot_v_linear", dl), ("jdot_v_angular", da)] {
                for (k, r) in vec_of(&rf[key]).into_iter().enumerate() {
                    c.entry(&at(&format!("{key}[{k}]")), d[k], r);
                }
            }
        }
    }
    eprintln!(
        "{stem} (floating): {} entries, worst scaled error {:.3e} at {}",
        c.compared, c.worst, c.worst_at
    );
    assert!(
        c.failures.is_empty(),
        "{} mismatches:\n{}",
        c.failures.len(),
        c.failures[..c.failures.len().min(20)].join("\n")
    );
    (c.worst, c.compared)
}

const ROBOTS: [&str; 3] = ["a1", "bolt", "solo12"];

#[test]
fn every_floating_fixture_has_a_test() {
    let mut stems: Vec<String> = std::fs::read_dir(fixture("pinocchio_floating"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter_map(|n| {
            n.strip_suffix(".floating.pinocchio.json")
                .map(str::to_string)
        })
        .collect();
    stems.sort();
    assert_eq!(stems, ROBOTS, "a new fixture needs its robot in ROBOTS");
}

#[test]
fn floating_base_matches_pinocchio_free_flyer() {
    for stem in ROBOTS {
        let (worst, n) = check_robot(stem);
        assert!(n > 4_000, "{stem}: only {n} entries compared");
        assert!(worst <= TOL);
    }
}

#[test]
fn root_joint_names_and_layout() {
    let model = floating_model("solo12");
    let fixed = urdf::load_file(fixture("urdf/solo12.urdf")).unwrap().model;
    assert_eq!((model.nq, model.nv), (fixed.nq + 7, fixed.nv + 6));
    assert_eq!(
        &model.configuration_names()[..7],
        [
            "root_joint.x",
            "root_joint.y",
            "root_joint.z",
            "root_joint.qx",
            "root_joint.qy",
            "root_joint.qz",
            "root_joint.qw"
        ]
    );
    // The base link carries its own mass on the free flyer; the world body none.
    assert_eq!(model.bodies[0].mass, 0.0);
    assert_eq!(model.bodies[1].name, "base_link");
    assert!((model.total_mass() - fixed.total_mass()).abs() < 1e-12);
    assert_eq!(model.frames.len(), fixed.frames.len());
}

#[test]
fn a_urdf_with_its_own_floating_joint_refuses_a_second() {
    let text = std::fs::read_to_string(fixture("urdf/solo12.urdf")).unwrap();
    let at = text.find("<link name=\"base_link\"").unwrap();
    let text = format!(
        "{}<link name=\"world\"/>\n<joint name=\"base\" type=\"floating\">\
         <parent link=\"world\"/><child link=\"base_link\"/></joint>\n{}",
        &text[..at],
        &text[at..]
    );
    let loaded = urdf::load_str("solo12_world.urdf", &text).unwrap();
    let err = loaded.with_base(Base::Floating).unwrap_err();
    let shown = format!("{:?}", miette::Report::new(err));
    assert!(
        shown.contains("already has a floating joint `base`"),
        "{shown}"
    );
    assert!(shown.contains("solo12_world.urdf:"), "{shown}");
    assert!(shown.contains("remove `base = \"floating\"`"), "{shown}");
}
