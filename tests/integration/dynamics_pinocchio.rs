//! Every quantity of the dynamics stage against Pinocchio 4.1 reference values
//! (`tests/fixtures/pinocchio/*.json`, generated from the URDFs of the same stem).
//!
//! Tolerance, per entry: |ours − pinocchio| ≤ 1e-9 · max(1, |pinocchio|).
//! Pinocchio's coordinate order (the file's `coordinates`) is mapped to hinfgen's by name.

use hinfgen::dynamics::{self, Workspace};
use hinfgen::model::Model;
use nalgebra::{DVector, Vector3};
use serde_json::Value;

const TOL: f64 = 1e-9;

fn fixture_dir(kind: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(kind)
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

/// Compares and records the worst scaled error.
struct Checker {
    robot: String,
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
            self.failures.push(format!(
                "{}: {what}: ours {ours:e} vs pinocchio {reference:e} (scaled err {err:e})",
                self.robot
            ));
        }
    }
}

fn check_robot(stem: &str) -> (f64, usize) {
    let reference: Value = serde_json::from_str(
        &std::fs::read_to_string(fixture_dir("pinocchio").join(format!("{stem}.pinocchio.json")))
            .unwrap(),
    )
    .unwrap();
    let urdf = std::fs::read_to_string(fixture_dir("urdf").join(format!("{stem}.urdf"))).unwrap();
    let model = Model::from_urdf(&urdf_rs::read_from_string(&urdf).unwrap()).unwrap();
    let g = vec_of(&reference["gravity"]);
    let gravity = Vector3::new(g[0], g[1], g[2]);

    // perm[p] = hinfgen velocity index of Pinocchio coordinate p; qperm likewise for q.
    let names = model.coordinate_names();
    let coords: Vec<String> = reference["coordinates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap().to_string())
        .collect();
    assert_eq!(coords.len(), model.nv, "{stem}: nv");
    let perm: Vec<usize> = coords
        .iter()
        .map(|c| {
            names
                .iter()
                .position(|n| n == c)
                .unwrap_or_else(|| panic!("{stem}: coordinate {c}"))
        })
        .collect();
    let qperm: Vec<usize> = coords
        .iter()
        .map(|c| {
            let j = &model.joints[model
                .joint_index(c)
                .expect("fixtures have 1-DoF joints only")];
            assert_eq!(j.kind.nq(), 1, "{stem}: fixtures have 1-DoF joints only");
            j.idx_q
        })
        .collect();
    assert_eq!(model.nq, model.nv);

    let to_ours = |x: &[f64], p: &[usize]| {
        let mut out = DVector::zeros(x.len());
        for (i, &k) in p.iter().enumerate() {
            out[k] = x[i];
        }
        out
    };

    let mut c = Checker {
        robot: stem.to_string(),
        worst: 0.0,
        worst_at: String::new(),
        compared: 0,
        failures: Vec::new(),
    };
    let mut ws = Workspace::new(&model).unwrap();
    let samples = reference["samples"].as_array().unwrap();
    assert_eq!(samples.len(), 4, "{stem}: 4 samples");
    for (s, sample) in samples.iter().enumerate() {
        let q = to_ours(&vec_of(&sample["q"]), &qperm);
        let v = to_ours(&vec_of(&sample["v"]), &perm);
        let tau = to_ours(&vec_of(&sample["tau"]), &perm);
        let a = to_ours(&vec_of(&sample["a"]), &perm);

        let vector_key = |c: &mut Checker, key: &str, ours: &DVector<f64>| {
            let r = vec_of(&sample[key]);
            assert_eq!(r.len(), model.nv);
            for (i, &k) in perm.iter().enumerate() {
                c.entry(&format!("sample {s} {key}[{}]", coords[i]), ours[k], r[i]);
            }
        };

        let h = ws.mass_matrix(&model, &q).unwrap().clone();
        let rh = mat_of(&sample["mass_matrix"]);
        for (i, &ki) in perm.iter().enumerate() {
            for (j, &kj) in perm.iter().enumerate() {
                c.entry(
                    &format!("sample {s} mass_matrix[{},{}]", coords[i], coords[j]),
                    h[(ki, kj)],
                    rh[i][j],
                );
            }
        }
        let nle = ws
            .nonlinear_effects(&model, &q, &v, &gravity)
            .unwrap()
            .clone();
        vector_key(&mut c, "nonlinear_effects", &nle);
        let gt = ws.gravity_torque(&model, &q, &gravity).unwrap().clone();
        vector_key(&mut c, "gravity_torque", &gt);
        let id = ws
            .inverse_dynamics(&model, &q, &v, &a, &gravity)
            .unwrap()
            .clone();
        vector_key(&mut c, "inverse_dynamics", &id);
        let fd = ws.forward_dynamics(&model, &q, &v, &tau, &gravity).unwrap();
        vector_key(&mut c, "forward_dynamics", &fd);

        // The snapshot must agree with the workspace API and carry the same keys.
        let snap = dynamics::snapshot(&model, &q, &v, &tau, &a, &gravity).unwrap();
        assert_eq!(snap.forward_dynamics.as_deref(), Some(fd.as_slice()));
        assert_eq!(snap.inverse_dynamics, id.as_slice());
        assert_eq!(snap.coordinates, names);

        ws.forward_kinematics_velocity(&model, &q, &v).unwrap();
        let frames = sample["frames"].as_object().unwrap();
        assert_eq!(frames.len(), snap.frames.len(), "{stem}: frame count");
        for (name, rf) in frames {
            let f = dynamics::frame_id(&model, name).unwrap();
            let zero = Vector3::zeros();
            let m = ws.frame_placement(&model, f).unwrap();
            let pos = vec_of(&rf["position"]);
            for (k, &p) in pos.iter().enumerate() {
                c.entry(
                    &format!("sample {s} {name}.position[{k}]"),
                    m.translation.vector[k],
                    p,
                );
            }
            let rot = ws.frame_rotation(&model, f).unwrap();
            let rr = mat_of(&rf["rotation"]);
            for i in 0..3 {
                for j in 0..3 {
                    c.entry(
                        &format!("sample {s} {name}.rotation[{i},{j}]"),
                        rot[(i, j)],
                        rr[i][j],
                    );
                }
            }
            let jac = ws.frame_jacobian_linear(&model, f, &zero).unwrap();
            let rj = mat_of(&rf["jacobian_linear"]);
            for i in 0..3 {
                for (j, &kj) in perm.iter().enumerate() {
                    c.entry(
                        &format!("sample {s} {name}.jacobian_linear[{i},{}]", coords[j]),
                        jac[(i, kj)],
                        rj[i][j],
                    );
                }
            }
            let jd = ws.frame_jdot_v_linear(&model, f, &zero).unwrap();
            let rjd = vec_of(&rf["jdot_v_linear"]);
            for k in 0..3 {
                c.entry(
                    &format!("sample {s} {name}.jdot_v_linear[{k}]"),
                    jd[k],
                    rjd[k],
                );
            }
            let sf = &snap.frames[name];
            assert_eq!(
                sf.position,
                [
                    m.translation.vector.x,
                    m.translation.vector.y,
                    m.translation.vector.z
                ]
            );
            assert_eq!(sf.jdot_v_linear, [jd.x, jd.y, jd.z]);
        }
    }
    eprintln!(
        "{stem}: {} entries, worst scaled error {:.3e} at {}",
        c.compared, c.worst, c.worst_at
    );
    assert!(
        c.failures.is_empty(),
        "{} mismatches:\n{}",
        c.failures.len(),
        c.failures
            .iter()
            .take(20)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
    (c.worst, c.compared)
}

#[test]
fn every_fixture_has_a_test() {
    let mut stems: Vec<String> = std::fs::read_dir(fixture_dir("pinocchio"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter_map(|n| n.strip_suffix(".pinocchio.json").map(str::to_string))
        .collect();
    stems.sort();
    assert_eq!(stems, ROBOTS, "a new fixture needs its test below");
}

const ROBOTS: [&str; 7] = [
    "double_pendulum",
    "flat_quadruped",
    "solo12",
    "talos_left_arm",
    "three_link",
    "three_link_paper",
    "ur5_robot",
];

#[test]
fn all_fixtures_match_pinocchio() {
    let mut worst: f64 = 0.0;
    let mut total = 0;
    for stem in ROBOTS {
        let (w, n) = check_robot(stem);
        worst = worst.max(w);
        total += n;
    }
    eprintln!("all robots: {total} entries, worst scaled error {worst:.3e}");
}

#[test]
fn snapshot_serializes_with_reference_keys() {
    let urdf = std::fs::read_to_string(fixture_dir("urdf").join("double_pendulum.urdf")).unwrap();
    let model = Model::from_urdf(&urdf_rs::read_from_string(&urdf).unwrap()).unwrap();
    let q = DVector::from_vec(vec![0.3, -0.4]);
    let v = DVector::from_vec(vec![0.1, 0.2]);
    let snap = dynamics::snapshot(&model, &q, &v, &v, &v, &dynamics::STANDARD_GRAVITY).unwrap();
    let json = serde_json::to_value(&snap).unwrap();
    let mut keys: Vec<&str> = json
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "a",
            "coordinates",
            "forward_dynamics",
            "frames",
            "gravity",
            "gravity_torque",
            "inverse_dynamics",
            "joint_damping_torque",
            "mass_matrix",
            "nonlinear_effects",
            "q",
            "tau",
            "v"
        ]
    );
    let frame = json["frames"].as_object().unwrap().values().next().unwrap();
    let mut fkeys: Vec<&str> = frame
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    fkeys.sort();
    assert_eq!(
        fkeys,
        ["jacobian_linear", "jdot_v_linear", "position", "rotation"]
    );
}
