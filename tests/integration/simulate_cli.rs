//! `hinfgen simulate` on the command line: the JSON keys, `--design` with the reference
//! design (tests/fixtures/nonlinear/quadruped.design.json, format 3 as shipped), and errors
//! as diagnostics, never a panic.

use std::process::Command;

use super::common::root;

fn hinfgen(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("runs")
}

#[test]
fn json_has_exactly_the_stable_keys() {
    let out = hinfgen(&[
        "simulate",
        "robots/quadruped.urdf",
        "--design",
        "tests/fixtures/nonlinear/quadruped.design.json",
        "--experiment",
        "offset",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let mut keys: Vec<&str> = v
        .as_object()
        .expect("object")
        .keys()
        .map(|k| k.as_str())
        .collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "constraint_residual_max",
            "contacts",
            "linear_agreement",
            "model_error",
            "noise",
            "offset",
            "push",
            "roa",
            "timings"
        ]
    );
    assert!(v["roa"].is_null() && v["push"].is_null() && v["model_error"].is_null());
    let offsets = v["offset"].as_array().expect("offset runs");
    assert_eq!(offsets.len(), 4, "back_foot.x/z, front_foot.x/z");
    for o in offsets {
        assert_eq!(o["settled"], true, "{o}");
        assert!(o["steady_deviation"].as_f64().expect("number") < 0.02);
    }
    assert!(v["constraint_residual_max"].as_f64().expect("number") <= 1e-8);
}

#[test]
fn bad_options_and_files_are_diagnostics() {
    for args in [
        &[
            "simulate",
            "robots/quadruped.urdf",
            "--design",
            "no/such/design.json",
        ][..],
        &["simulate", "robots/quadruped.urdf", "--substeps", "0"][..],
        &[
            "simulate",
            "robots/quadruped.urdf",
            "--design",
            "generated/three_link/design.json",
        ][..],
        &[
            "simulate",
            "robots/quadruped.urdf",
            "--experiment",
            "nonsense",
        ][..],
    ] {
        let out = hinfgen(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!err.trim().is_empty(), "{args:?}: no message");
    }
}

/// Without `--design`, the committed generated/<robot>/design.json is used only when it
/// was made from the same URDF and spec (its input hash); for another spec the design is
/// made now instead of simulating the committed one silently.
#[test]
fn the_committed_design_is_used_only_for_its_own_inputs() {
    let own = hinfgen(&[
        "simulate",
        "robots/three_link.urdf",
        "--experiment",
        "offset",
    ]);
    let text = String::from_utf8_lossy(&own.stdout);
    assert_eq!(own.status.code(), Some(0), "{text}");
    assert!(text.contains("generated/three_link/design.json"), "{text}");
    let other = hinfgen(&[
        "simulate",
        "robots/three_link.urdf",
        "--spec",
        "tests/fixtures/specs/three_link_load_force.toml",
        "--experiment",
        "offset",
    ]);
    let text = String::from_utf8_lossy(&other.stdout);
    assert_eq!(
        other.status.code(),
        Some(0),
        "{text}{}",
        String::from_utf8_lossy(&other.stderr)
    );
    assert!(text.contains("designed now"), "{text}");
    assert!(!text.contains("generated/three_link/design.json"), "{text}");
}

/// The region of attraction measures the coordinates the spec's `[output] weights` name
/// (the quadruped's all but base_x) and `--all` every actuated and base coordinate; a z
/// given on r (`C1 = "ones"`) weighs them all.
#[test]
fn the_region_of_attraction_measures_what_z_weighs_unless_all() {
    let rows = |args: &[&str]| -> Vec<serde_json::Value> {
        let mut a = vec!["simulate", "--experiment", "roa", "--json"];
        a.extend_from_slice(args);
        let out = hinfgen(&a);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        v["roa"].as_array().expect("roa rows").clone()
    };
    let name =
        |r: &serde_json::Value| format!("{}{}", r["coordinate"].as_str().unwrap(), r["sign"]);
    let default = rows(&["robots/quadruped.urdf"]);
    let names: Vec<String> = default.iter().map(name).collect();
    // six weighed coordinates and the two slowest modes, both signs
    assert_eq!(names.len(), 16, "{names:?}");
    assert_eq!(
        names[12..],
        [
            "slow_mode_11",
            "slow_mode_1-1",
            "slow_mode_21",
            "slow_mode_2-1"
        ]
    );
    slow_modes_are_eigenvectors(&default[12..]);
    assert!(!names.iter().any(|n| n.starts_with("base_x")), "{names:?}");
    let all = rows(&["robots/quadruped.urdf", "--all"]);
    let all_names: Vec<String> = all.iter().map(name).collect();
    assert_eq!(&all_names[..2], ["base_x1", "base_x-1"]);
    // the same rows, figure for figure, as the full table's: the set only drops rows
    assert_eq!(all[2..], default[..]);
    let inputs =
        hinfgen::inputs::load(&root().join("robots/three_link_paper.urdf"), None).expect("loads");
    assert_eq!(
        hinfgen::simulate::experiments::weighed_coordinates(&inputs.spec.spec, &inputs.urdf.model),
        None
    );
    let inputs = hinfgen::inputs::load(&root().join("robots/solo12.urdf"), None).expect("loads");
    let names = inputs.urdf.model.tangent_names();
    let weighed =
        hinfgen::simulate::experiments::weighed_coordinates(&inputs.spec.spec, &inputs.urdf.model)
            .expect("weights");
    let weighed: Vec<&str> = weighed.iter().map(|&i| names[i].as_str()).collect();
    assert_eq!(weighed, ["root_joint.z", "root_joint.wx", "root_joint.wy"]);
}

/// The slow-mode rows' directions checked against the committed quadruped design with
/// nalgebra alone: each λ is one of the two eigenvalues of A_r + B K_r nearest the imaginary
/// axis (nalgebra's own eigenvalues), and for a real λ the posture direction δq, with the
/// velocity λ δq, is the tangent state x = N r of an eigenvector: (A − λI) N⁺x = 0.
fn slow_modes_are_eigenvectors(rows: &[serde_json::Value]) {
    let design: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("generated/quadruped/design.json")).expect("design"),
    )
    .expect("JSON");
    let mat = |v: &serde_json::Value| {
        let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("a matrix");
        nalgebra::DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
    };
    let a =
        mat(&design["model"]["A_r"]) + mat(&design["model"]["B"]) * mat(&design["gains"]["K_r"]);
    let n = mat(&design["model"]["N"]);
    let inputs = hinfgen::inputs::load(&root().join("robots/quadruped.urdf"), None).expect("loads");
    let names = inputs.urdf.model.tangent_names();
    let mut lambdas: Vec<nalgebra::Complex<f64>> =
        a.complex_eigenvalues().iter().copied().collect();
    lambdas.retain(|l| l.im >= 0.0);
    lambdas.sort_by(|x, y| y.re.total_cmp(&x.re));
    let nv = n.nrows() / 2;
    for (k, row) in rows.iter().step_by(2).enumerate() {
        let mode = &row["mode"];
        let lambda = [
            mode["eigenvalue"][0].as_f64().unwrap(),
            mode["eigenvalue"][1].as_f64().unwrap(),
        ];
        assert!(
            (lambda[0] - lambdas[k].re).abs() <= 1e-8 * lambdas[k].norm()
                && (lambda[1] - lambdas[k].im).abs() <= 1e-8 * lambdas[k].norm(),
            "mode {k}: {lambda:?} vs {}",
            lambdas[k]
        );
        let direction = mode["direction"].as_object().expect("a direction");
        let largest = mode["largest"].as_str().unwrap();
        assert_eq!(direction[largest].as_f64(), Some(1.0));
        if lambda[1] != 0.0 {
            continue;
        }
        let mut x = nalgebra::DVector::zeros(2 * nv);
        for (c, v) in direction {
            let i = names.iter().position(|t| t == c).expect("a tangent name");
            x[i] = v.as_f64().unwrap();
            x[nv + i] = lambda[0] * x[i];
        }
        let r = n.clone().pseudo_inverse(1e-12).expect("pinv") * &x;
        // x lies in N's range (a tangent state) and r is an eigenvector
        assert!(
            (&n * &r - &x).norm() <= 1e-6 * x.norm(),
            "mode {k}: not tangent"
        );
        let residual = (&a * &r - &r * lambda[0]).norm();
        assert!(
            residual <= 1e-6 * a.norm() * r.norm(),
            "mode {k}: residual {residual}"
        );
    }
}

/// `--scalar f32` runs the controller as an f32 crate would (the design's figures.f32 says
/// its rounded loop holds): the text says so, and the three-link arm's push limit is the
/// f64 controller's. A design.json from before the f32 re-verification gets a warning.
#[test]
fn the_f32_controller_runs_on_the_nonlinear_plant() {
    let run = |scalar: &str| {
        let out = hinfgen(&[
            "simulate",
            "robots/three_link.urdf",
            "--experiment",
            "push",
            "--scalar",
            scalar,
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).expect("utf-8")
    };
    let (f64_text, f32_text) = (run("f64"), run("f32"));
    assert!(f32_text
        .lines()
        .next()
        .expect("a title")
        .contains("the controller in f32"));
    assert!(!f64_text.contains("in f32"));
    let limit = |t: &str| {
        t.lines()
            .find(|l| l.starts_with("push w = A·e^(−t): recovers up to"))
            .expect("the push limit line")
            .to_string()
    };
    assert_eq!(limit(&f64_text), limit(&f32_text));
    let old = hinfgen(&[
        "simulate",
        "robots/quadruped.urdf",
        "--design",
        "tests/fixtures/nonlinear/quadruped.design.json",
        "--experiment",
        "offset",
        "--scalar",
        "f32",
    ]);
    assert!(old.status.success());
    assert!(
        String::from_utf8_lossy(&old.stderr).contains("predates the f32 re-verification"),
        "{}",
        String::from_utf8_lossy(&old.stderr)
    );
    let bad = hinfgen(&["simulate", "robots/three_link.urdf", "--scalar", "f16"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("f16"));
}
