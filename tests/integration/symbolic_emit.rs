//! The emitted `model` module really compiles in a `#![no_std]` crate without
//! dependencies and its values match the numeric dynamics to 1e-10 at random states, for
//! every robot in `robots/` (with its spec's constraint rows), solo12 (with hand-made
//! rows of every kind) and solo12 on a floating base (18 DoF, four feet held), built in
//! the debug profile (full debug info: a function of thousands of `let`s crashed rustc
//! there, issue 13), with at most `MAX_STATEMENTS` `let`s in any emitted function. Also
//! keeps the checked-in benchmark module fresh.

use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use hinfgen::dynamics;
use hinfgen::dynamics::{RobotPlant, Row};
use hinfgen::model::Model;
use hinfgen::symbolic::emit::{model_module, MAX_STATEMENTS};
use nalgebra::{DVector, Vector3};

const TOL: f64 = 1e-10;
const STATES: usize = 4;

struct Case {
    name: String,
    model: Model,
    rows: Vec<Row>,
    gravity: Vector3<f64>,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for name in ["three_link_paper", "three_link", "quadruped"] {
        let inp = hinfgen::inputs::load(&root().join(format!("robots/{name}.urdf")), None).unwrap();
        let q0 = DVector::from_vec(inp.spec.q0.clone());
        let plant = RobotPlant::new(&inp.urdf.model, &inp.spec, &q0).unwrap();
        out.push(Case {
            name: name.to_string(),
            rows: plant.rows.clone(),
            gravity: plant.gravity,
            model: inp.urdf.model.clone(),
        });
    }
    let model = solo12();
    let f = model.frames.len() - 1;
    let rows = vec![
        Row::Point {
            frame: f,
            point: Vector3::new(0.0, 0.01, -0.02),
            axis: 2,
            target: 0.1,
        },
        Row::Relative {
            frame: f,
            point: Vector3::zeros(),
            other: 3,
            other_point: Vector3::new(0.02, 0.0, 0.0),
            axis: 0,
            target: -0.2,
        },
        Row::Coordinate {
            v_index: 4,
            q_index: 4,
            target: 0.3,
        },
        Row::Mimic {
            q_joint: 2,
            v_joint: 2,
            q_source: 1,
            v_source: 1,
            multiplier: -2.0,
            offset: 0.1,
        },
        Row::Orientation {
            frame: f,
            axis: 1,
            reference: *nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 0.5).matrix(),
            target: 0.05,
        },
    ];
    out.push(Case {
        name: "solo12".into(),
        model,
        rows,
        gravity: Vector3::new(0.0, 0.0, -9.81),
    });
    // 18 DoF: solo12 on a floating base with its four feet held (12 rows). Its mass
    // matrix alone was one function of 3 572 `let`s, which crashed rustc in a debug build
    // (issue 13); emitted in parts it builds in the debug profile this test uses.
    let model = solo12_floating();
    let mut rows = Vec::new();
    for foot in ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"] {
        let frame = model.frame_index(foot).unwrap();
        for axis in 0..3 {
            rows.push(Row::Point {
                frame,
                point: Vector3::new(0.0, 0.0, -0.01),
                axis,
                target: 0.0,
            });
        }
    }
    for axis in 0..3 {
        rows.push(Row::Orientation {
            frame: model.frame_index("FL_FOOT").unwrap(),
            axis,
            reference: *nalgebra::Rotation3::from_euler_angles(-0.1, 0.4, 0.2).matrix(),
            target: 0.0,
        });
    }
    out.push(Case {
        name: "solo12_floating".into(),
        model,
        rows,
        gravity: Vector3::new(0.0, 0.0, -9.81),
    });
    out
}

/// solo12 with a `world` link and a floating joint to its base (nq 19, nv 18).
fn solo12_floating() -> Model {
    let text = std::fs::read_to_string(root().join("tests/fixtures/urdf/solo12.urdf")).unwrap();
    let at = text.find("<link name=\"base_link\"").unwrap();
    let text = format!(
        "{}<link name=\"world\"/>\n<joint name=\"base\" type=\"floating\">\
         <parent link=\"world\"/><child link=\"base_link\"/></joint>\n{}",
        &text[..at],
        &text[at..]
    );
    let model = Model::from_urdf(&urdf_rs::read_from_string(&text).unwrap()).unwrap();
    assert_eq!((model.nq, model.nv), (19, 18));
    model
}

/// The number of `let`s in each function of an emitted module, by name.
fn lets_per_function(src: &str) -> Vec<(String, usize)> {
    let mut out: Vec<(String, usize)> = Vec::new();
    for line in src.lines() {
        let head = line
            .strip_prefix("pub fn ")
            .or_else(|| line.strip_prefix("fn "));
        if let Some(rest) = head {
            out.push((rest.split('(').next().unwrap().to_string(), 0));
        } else if line.trim_start().starts_with("let ") {
            if let Some(last) = out.last_mut() {
                last.1 += 1;
            }
        }
    }
    out
}

fn solo12() -> Model {
    let text = std::fs::read_to_string(root().join("tests/fixtures/urdf/solo12.urdf")).unwrap();
    Model::from_urdf(&urdf_rs::read_from_string(&text).unwrap()).unwrap()
}

fn state(model: &Model, k: usize) -> (Vec<f64>, Vec<f64>) {
    let f = |i: usize, s: f64| (((i * 5 + k * 11 + 1) as f64) * 0.61).sin() * s;
    let mut q: Vec<f64> = (0..model.nq).map(|i| f(i, 2.5)).collect();
    // a floating joint's quaternion is a unit one
    for j in &model.joints {
        if matches!(j.kind, hinfgen::model::JointKind::Floating) {
            let quat = &mut q[j.idx_q + 3..j.idx_q + 7];
            let n = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
            quat.iter_mut().for_each(|x| *x /= n);
        }
    }
    (q, (0..model.nv).map(|i| f(i + 9, 2.0)).collect())
}

/// What the emitted functions must return, flattened in emission order.
fn reference(c: &Case, q: &[f64], v: &[f64]) -> Vec<(String, Vec<f64>)> {
    let m = &c.model;
    let (q, v) = (DVector::from_column_slice(q), DVector::from_column_slice(v));
    // A plant over the same rows, for its numeric h, J and J̇v.
    let h: Vec<f64> = numeric_rows(c, &q, &v).0;
    let (_, j, jdv) = numeric_rows(c, &q, &v);
    let mm = dynamics::mass_matrix(m, &q).unwrap();
    let bias = dynamics::nonlinear_effects(m, &q, &v, &c.gravity).unwrap()
        - dynamics::joint_damping_torque(m, &v).unwrap();
    vec![
        ("constraint_residual".into(), h),
        ("constraint_jacobian".into(), j),
        ("constraint_jdot_v".into(), jdv),
        (
            "mass_matrix".into(),
            mm.transpose().iter().copied().collect(),
        ),
        ("bias".into(), bias.iter().copied().collect()),
    ]
}

/// h, J (row-major), J̇v by the numeric stage for the case's rows.
fn numeric_rows(c: &Case, q: &DVector<f64>, v: &DVector<f64>) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let m = &c.model;
    let mut ws = dynamics::Workspace::new(m).unwrap();
    ws.forward_kinematics_velocity(m, q, v).unwrap();
    let (mut h, mut j, mut jdv) = (Vec::new(), Vec::new(), Vec::new());
    for row in &c.rows {
        let mut jr = vec![0.0; m.nv];
        match row {
            Row::Point {
                frame,
                point,
                axis,
                target,
            } => {
                h.push(ws.frame_point(m, *frame, point).unwrap()[*axis] - target);
                let jl = ws.frame_jacobian_linear(m, *frame, point).unwrap();
                for (k, x) in jr.iter_mut().enumerate() {
                    *x = jl[(*axis, k)];
                }
                jdv.push(ws.frame_jdot_v_linear(m, *frame, point).unwrap()[*axis]);
            }
            Row::Relative {
                frame,
                point,
                other,
                other_point,
                axis,
                target,
            } => {
                let a = ws.frame_point(m, *frame, point).unwrap();
                let b = ws.frame_point(m, *other, other_point).unwrap();
                h.push(a[*axis] - b[*axis] - target);
                let ja = ws.frame_jacobian_linear(m, *frame, point).unwrap();
                let jb = ws.frame_jacobian_linear(m, *other, other_point).unwrap();
                for (k, x) in jr.iter_mut().enumerate() {
                    *x = ja[(*axis, k)] - jb[(*axis, k)];
                }
                let da = ws.frame_jdot_v_linear(m, *frame, point).unwrap();
                let db = ws.frame_jdot_v_linear(m, *other, other_point).unwrap();
                jdv.push(da[*axis] - db[*axis]);
            }
            Row::Orientation {
                frame,
                axis,
                reference,
                target,
            } => {
                let m_rel = ws.frame_rotation(m, *frame).unwrap() * reference.transpose();
                h.push(dynamics::orientation_residual(&m_rel)[*axis] - target);
                let a = dynamics::orientation_rate_map(&m_rel);
                let jw = ws.frame_jacobian_angular(m, *frame).unwrap();
                let row = a.row(*axis) * &jw;
                for (k, x) in jr.iter_mut().enumerate() {
                    *x = row[k];
                }
                let w = &jw * v;
                let adot = dynamics::orientation_rate_map(&(w.cross_matrix() * m_rel));
                let alpha = ws.frame_jdot_v_angular(m, *frame).unwrap();
                jdv.push((adot * w + a * alpha)[*axis]);
            }
            Row::Coordinate {
                v_index,
                q_index,
                target,
            } => {
                h.push(q[*q_index] - target);
                jr[*v_index] = 1.0;
                jdv.push(0.0);
            }
            Row::Mimic {
                q_joint,
                v_joint,
                q_source,
                v_source,
                multiplier,
                offset,
            } => {
                h.push(q[*q_joint] - multiplier * q[*q_source] - offset);
                jr[*v_joint] += 1.0;
                jr[*v_source] -= multiplier;
                jdv.push(0.0);
            }
        }
        j.extend(jr);
    }
    (h, j, jdv)
}

fn arr(x: &[f64]) -> String {
    format!(
        "[{}]",
        x.iter()
            .map(|v| format!("{v:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

#[test]
fn emitted_model_compiles_no_std_and_matches() {
    let cases = cases();
    let dir = root().join("target/symbolic-emit-check");
    std::fs::create_dir_all(dir.join("src/bin")).unwrap();
    std::fs::write(
        dir.join("Cargo.toml"),
        "[package]\nname = \"emit_check\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\n\
         [workspace]\n\n[dependencies]\n",
    )
    .unwrap();
    let mut lib = String::from("#![no_std]\n#![forbid(unsafe_code)]\n#![deny(warnings)]\n");
    let mut main = String::from("fn main() {\n");
    for c in &cases {
        let src = model_module(&c.model, &c.rows, &c.gravity).unwrap();
        for (f, lets) in lets_per_function(&src) {
            assert!(lets <= MAX_STATEMENTS, "{}: `{f}` has {lets} lets", c.name);
        }
        std::fs::write(dir.join(format!("src/{}.rs", c.name)), &src).unwrap();
        writeln!(lib, "pub mod {};", c.name).unwrap();
        for k in 0..STATES {
            let (q, v) = state(&c.model, k);
            let n = &c.name;
            writeln!(
                main,
                "    {{ let q = {q}; let v = {v};\n      \
                 let _ = &v;\n      \
                 println!(\"{n} {k} constraint_residual {{:?}}\", emit_check::{n}::constraint_residual(&q));\n      \
                 println!(\"{n} {k} constraint_jacobian {{:?}}\", emit_check::{n}::constraint_jacobian(&q));\n      \
                 println!(\"{n} {k} constraint_jdot_v {{:?}}\", emit_check::{n}::constraint_jdot_v(&q, &v));\n      \
                 println!(\"{n} {k} mass_matrix {{:?}}\", emit_check::{n}::mass_matrix(&q));\n      \
                 println!(\"{n} {k} bias {{:?}}\", emit_check::{n}::bias(&q, &v)); }}",
                q = arr(&q),
                v = arr(&v),
            )
            .unwrap();
        }
    }
    main.push_str("}\n");
    std::fs::write(dir.join("src/lib.rs"), lib).unwrap();
    std::fs::write(dir.join("src/bin/check.rs"), main).unwrap();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "run",
            "--offline",
            "--quiet",
            "--bin",
            "check",
            "--manifest-path",
        ])
        .arg(dir.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env_remove("RUSTFLAGS")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "emitted crate failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut worst: f64 = 0.0;
    let mut lines = 0;
    for line in text.lines() {
        let mut it = line.splitn(4, ' ');
        let (name, k, what, vals) = (
            it.next().unwrap(),
            it.next().unwrap().parse::<usize>().unwrap(),
            it.next().unwrap(),
            it.next().unwrap(),
        );
        let got: Vec<f64> = vals
            .split(['[', ']', ',', ' '])
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().unwrap())
            .collect();
        let c = cases.iter().find(|c| c.name == name).unwrap();
        let (q, v) = state(&c.model, k);
        let want = reference(c, &q, &v)
            .into_iter()
            .find(|(n, _)| n == what)
            .unwrap()
            .1;
        assert_eq!(got.len(), want.len(), "{name} {what}");
        for (g, w) in got.iter().zip(&want) {
            let e = (g - w).abs() / w.abs().max(1.0);
            assert!(e <= TOL, "{name} state {k} {what}: {g} vs {w}");
            worst = worst.max(e);
        }
        lines += 1;
    }
    assert_eq!(lines, cases.len() * STATES * 5);
    println!("emitted model modules: {lines} results, worst scaled error {worst:.2e}");
}

#[test]
fn benchmark_module_is_fresh() {
    let path = root().join("benches/generated/solo12_model.rs");
    let fresh = model_module(&solo12(), &[], &Vector3::new(0.0, 0.0, -9.81)).unwrap();
    let stored = std::fs::read_to_string(&path).unwrap_or_default();
    if stored != fresh {
        if std::env::var_os("HINFGEN_BLESS").is_some() {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, &fresh).unwrap();
        } else {
            panic!(
                "{} is stale; regenerate with HINFGEN_BLESS=1 cargo test --test symbolic_emit",
                Path::new("benches/generated/solo12_model.rs").display()
            );
        }
    }
}

/// Functions up to MAX_STATEMENTS operations are emitted whole, larger ones in parts of at
/// most that many: the robots' shipped modules (at most 284 operations a function) stay
/// one function each, solo12's floating mass matrix is split.
#[test]
fn large_functions_are_split_small_ones_are_not() {
    let cases = cases();
    for c in &cases {
        let src = model_module(&c.model, &c.rows, &c.gravity).unwrap();
        let fns = lets_per_function(&src);
        let parts = fns.iter().filter(|(n, _)| n.contains("_part")).count();
        match c.name.as_str() {
            "three_link" | "three_link_paper" | "quadruped" => assert_eq!(parts, 0, "{}", c.name),
            _ => assert!(parts > 0, "{}", c.name),
        }
        let mm = fns.iter().find(|(n, _)| n == "mass_matrix").unwrap();
        if c.name == "solo12_floating" {
            // the public function only calls its parts
            assert_eq!(mm.1, 1, "{fns:?}"); // `let mut s`
            assert!(
                fns.iter()
                    .filter(|(n, _)| n.starts_with("mass_matrix_part"))
                    .count()
                    >= 8
            );
        }
    }
}

#[test]
fn emission_is_deterministic() {
    let m = solo12();
    let g = Vector3::new(0.0, 0.0, -9.81);
    assert_eq!(
        model_module(&m, &[], &g).unwrap(),
        model_module(&m, &[], &g).unwrap()
    );
}
