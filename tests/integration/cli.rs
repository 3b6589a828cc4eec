//! The binary as users run it: exit codes, positioned errors, stable JSON keys, and the
//! numbers it prints checked against independent sources (Pinocchio's reference file,
//! the closed loop recomputed from the printed matrices).

use std::process::Command;

use hinfgen::analysis::{hinf_norm, HinfOptions, StateSpace};
use nalgebra::DMatrix;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn hinfgen(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .args(args)
        .current_dir(ROOT)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn mat(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("a matrix");
    let (r, c) = (rows.len(), rows.first().map_or(0, Vec::len));
    DMatrix::from_fn(r, c, |i, j| rows[i][j])
}

#[test]
fn bad_urdf_exits_non_zero_with_file_and_line() {
    let (code, _, err) = hinfgen(&["check", "tests/fixtures/bad_urdf/cycle.urdf"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("tests/fixtures/bad_urdf/cycle.urdf:14:3"),
        "{err}"
    );
}

/// Issue 13: `check` on XML nested 20 000 deep overflowed the stack (exit 134); it is
/// now an ordinary error (exit 1) at the element past the nesting limit.
#[test]
fn deeply_nested_urdf_is_an_error_not_a_crash() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("deep.urdf");
    let depth = 20_000;
    let text = format!(
        "<robot name=\"r\">\n<link name=\"a\">{}{}</link>\n</robot>\n",
        "<g>".repeat(depth),
        "</g>".repeat(depth)
    );
    std::fs::write(&path, text).unwrap();
    let (code, _, err) = hinfgen(&["check", path.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    // `<link name="a">` (15 characters) is level 2: the 255th `<g>` is level 257
    let at = format!("deep.urdf:2:{}", 15 + 254 * 3 + 1);
    let head: String = err.chars().take(2000).collect();
    assert!(err.contains(&at), "{head}");
    assert!(err.contains("hinfgen::urdf::too_deep"), "{head}");
}

#[test]
fn missing_spec_is_an_error_naming_the_path() {
    let (code, _, err) = hinfgen(&[
        "check",
        "tests/fixtures/urdf/solo12.urdf",
        "--spec",
        "tests/fixtures/urdf/no_such_spec.toml",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("no_such_spec.toml"), "{err}");
    // The main job needs a spec: without one it says where it looked.
    let (code, _, err) = hinfgen(&["linearize", "tests/fixtures/urdf/solo12.urdf"]);
    assert_ne!(code, 0);
    assert!(err.contains("solo12.toml"), "{err}");
}

#[test]
fn check_prints_the_model_summary() {
    let (code, out, err) = hinfgen(&["check", "robots/quadruped.urdf"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("7 degrees of freedom, total mass 18 kg"),
        "{out}"
    );
    assert!(out.contains("4 constraint rows"), "{out}");
    assert!(out.contains("rank 4"), "{out}");
}

/// `dynamics --json` at a reference state of Pinocchio's file gives its numbers.
#[test]
fn dynamics_json_matches_pinocchio() {
    let text = std::fs::read_to_string(format!(
        "{ROOT}/tests/fixtures/pinocchio/three_link.pinocchio.json"
    ))
    .unwrap();
    let reference: serde_json::Value = serde_json::from_str(&text).unwrap();
    let sample = &reference["samples"][0];
    let names: Vec<String> = serde_json::from_value(reference["coordinates"].clone()).unwrap();
    let mut state = serde_json::Map::new();
    for key in ["q", "v", "tau", "a"] {
        let mut m = serde_json::Map::new();
        for (i, n) in names.iter().enumerate() {
            m.insert(n.clone(), sample[key][i].clone());
        }
        state.insert(key.into(), serde_json::Value::Object(m));
    }
    let dir = std::env::temp_dir().join(format!("hinfgen-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.json");
    std::fs::write(&path, serde_json::Value::Object(state).to_string()).unwrap();
    let (code, out, err) = hinfgen(&[
        "dynamics",
        "tests/fixtures/urdf/three_link.urdf",
        "--at",
        path.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let got: serde_json::Value = serde_json::from_str(&out).unwrap();
    let ours: Vec<String> = serde_json::from_value(got["coordinates"].clone()).unwrap();
    assert_eq!(ours, names, "three_link has Pinocchio's order");
    for key in [
        "nonlinear_effects",
        "gravity_torque",
        "forward_dynamics",
        "inverse_dynamics",
    ] {
        for i in 0..names.len() {
            let (a, b) = (
                got[key][i].as_f64().unwrap(),
                sample[key][i].as_f64().unwrap(),
            );
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1.0),
                "{key}[{i}]: {a} vs {b}"
            );
        }
    }
    assert!(got["joint_damping_torque"].is_array());
}

/// `synthesize --json` has the documented keys, and the bound it prints holds for the
/// closed loop rebuilt from the printed matrices (not from the design in memory).
#[test]
fn synthesize_json_keys_and_bound() {
    let (code, out, err) = hinfgen(&["synthesize", "robots/three_link_paper.urdf", "--json"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "gamma",
        "epsilon",
        "kappa",
        "K_r",
        "K_rho",
        "L",
        "solves",
        "statuses",
        "closed_loop",
        "poles",
        "hinf_norm",
        "l2_ratio_exp",
        "timings",
    ] {
        assert!(!j[key].is_null(), "{key}");
    }
    for key in ["A", "B", "C", "D"] {
        assert!(j["closed_loop"][key].is_array(), "closed_loop.{key}");
    }
    for key in ["per_solve_ms", "search_ms"] {
        assert!(j["timings"][key].is_number(), "timings.{key}");
    }
    let cl = &j["closed_loop"];
    let sys = StateSpace::new(mat(&cl["A"]), mat(&cl["B"]), mat(&cl["C"]), mat(&cl["D"])).unwrap();
    let norm = hinf_norm(&sys, &HinfOptions::default()).unwrap().norm;
    let gamma = j["gamma"].as_f64().unwrap();
    let printed = j["hinf_norm"].as_f64().unwrap();
    assert!(
        (norm - printed).abs() <= 1e-6 * printed,
        "{norm} vs {printed}"
    );
    assert!(norm <= gamma, "‖T‖∞ = {norm} > γ = {gamma}");
    let eps = j["epsilon"].as_f64().unwrap();
    assert!((j["kappa"].as_f64().unwrap() - eps / (1.0 + eps)).abs() < 1e-15);
}

/// `synthesize --json` carries the decay-rate certificate of a spec with `min_decay_rate`
/// (the shipped three-link arm, α = 1): the slowest pole of the printed closed loop,
/// recomputed here with nalgebra's eigenvalues, is the printed one and lies left of −α, and
/// the α-shifted loop's norm, recomputed from the printed matrices, is the printed one, ≤ γ.
#[test]
fn synthesize_json_has_the_decay_rate_certificate() {
    let (code, out, err) = hinfgen(&["synthesize", "robots/three_link.urdf", "--json"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let alpha = j["min_decay_rate"].as_f64().unwrap();
    assert_eq!(alpha, 1.0);
    let cl = &j["closed_loop"];
    let a = mat(&cl["A"]);
    let abscissa = a
        .complex_eigenvalues()
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let printed = j["spectral_abscissa"].as_f64().unwrap();
    assert!(
        (abscissa - printed).abs() <= 1e-8 * printed.abs(),
        "{abscissa} vs {printed}"
    );
    assert!(printed <= -alpha, "{printed}");
    let n = a.nrows();
    let shifted = &a + nalgebra::DMatrix::<f64>::identity(n, n) * alpha;
    let sys = StateSpace::new(shifted, mat(&cl["B"]), mat(&cl["C"]), mat(&cl["D"])).unwrap();
    let norm = hinf_norm(&sys, &HinfOptions::default()).unwrap().norm;
    let printed = j["shifted_hinf_norm"].as_f64().unwrap();
    assert!(
        (norm - printed).abs() <= 1e-6 * printed,
        "{norm} vs {printed}"
    );
    assert!(norm <= j["gamma"].as_f64().unwrap());
    // Without the option the keys say so.
    let (_, out, _) = hinfgen(&["synthesize", "robots/three_link_paper.urdf", "--json"]);
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["min_decay_rate"].as_f64(), Some(0.0));
    assert!(j["shifted_hinf_norm"].is_null());
}

/// Issue 13: `--out` on a folder holding the very inputs being read, and on a plain file,
/// is refused before any solve, non-zero, naming the path; nothing there changes.
#[test]
fn the_main_job_never_writes_over_a_folder_or_file_it_did_not_generate() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path();
    for f in ["three_link.urdf", "three_link.toml"] {
        std::fs::copy(format!("{ROOT}/robots/{f}"), dir.join(f)).expect("copy");
    }
    let snapshot = |d: &std::path::Path| -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(d)
            .expect("readable")
            .map(|e| {
                let p = e.expect("entry").path();
                let bytes = std::fs::read(&p).unwrap_or_default();
                (p.file_name().unwrap().to_string_lossy().into_owned(), bytes)
            })
            .collect();
        v.sort();
        v
    };
    let before = snapshot(dir);
    let urdf = dir.join("three_link.urdf");
    let d = dir.display().to_string();
    let (code, _, err) = hinfgen(&[urdf.to_str().unwrap(), "--out", &d]);
    assert_ne!(code, 0, "{err}");
    assert!(
        err.contains("not a folder hinfgen generated") && err.contains(&d),
        "{err}"
    );
    assert!(
        err.contains("three_link.urdf"),
        "names what it found: {err}"
    );
    assert_eq!(snapshot(dir), before);

    let file = dir.join("three_link.toml");
    let (code, _, err) = hinfgen(&[urdf.to_str().unwrap(), "--out", file.to_str().unwrap()]);
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("is not a folder"), "{err}");
    assert_eq!(
        snapshot(dir),
        before,
        "the file is neither moved nor changed"
    );

    // Into a new folder it works, and the folder can be regenerated in place; a file the
    // user put there survives.
    let out = dir.join("crate");
    let o = out.display().to_string();
    // (--no-simulate: the experiments are not what this tests; simulate_report.rs runs them.)
    let (code, _, err) = hinfgen(&[urdf.to_str().unwrap(), "--out", &o, "--no-simulate"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.join(hinfgen::output::MANIFEST).is_file());
    std::fs::write(out.join("NOTES.md"), "mine").expect("write");
    let (code, stdout, err) = hinfgen(&[urdf.to_str().unwrap(), "--out", &o, "--no-simulate"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("unchanged"), "{stdout}");
    assert_eq!(
        std::fs::read_to_string(out.join("NOTES.md")).unwrap(),
        "mine"
    );
}

/// miette's message as one line: its wrapping (at 80 columns, hyphens kept) undone.
fn flat(err: &str) -> String {
    let mut out = String::new();
    for line in err.lines() {
        let l = line.trim_start_matches([' ', '│', '×']).trim_end();
        if !(out.is_empty() || out.ends_with('-')) {
            out.push(' ');
        }
        out.push_str(l);
    }
    out
}

/// Issue 26: a generated file the user edited is never reverted by the next run: the
/// run stops before the design, naming the files and the flag; with the flag the new
/// output replaces them. A `src/` that is a link to the user's folder is never written
/// through, and a user's folder holding a copy of a design.json is not taken for a
/// generated one.
#[test]
fn the_main_job_never_reverts_an_edit_nor_writes_through_a_link() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path();
    let urdf = format!("{ROOT}/robots/three_link.urdf");
    let out = dir.join("crate");
    let o = out.display().to_string();
    let (code, _, err) = hinfgen(&[&urdf, "--out", &o, "--no-simulate"]);
    assert_eq!(code, 0, "{err}");
    let generated_lib = std::fs::read_to_string(out.join("src/lib.rs")).expect("lib.rs");

    // an edit of two generated files
    let my_lib = format!("{generated_lib}\n// my tuning note\n");
    std::fs::write(out.join("src/lib.rs"), &my_lib).expect("edit");
    std::fs::write(out.join("README.md"), "my readme").expect("edit");
    let manifest = std::fs::read_to_string(out.join(hinfgen::output::MANIFEST)).expect("m");
    let (code, stdout, err) = hinfgen(&[&urdf, "--out", &o, "--no-simulate"]);
    let err = flat(&err);
    assert_ne!(code, 0, "{stdout}");
    assert!(
        err.contains("src/lib.rs") && err.contains("README.md") && err.contains("were edited"),
        "{err}"
    );
    assert!(err.contains("--overwrite-edits"), "names the flag: {err}");
    assert!(
        !stdout.contains("verified"),
        "refused before the design: {stdout}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("src/lib.rs")).unwrap(),
        my_lib
    );
    assert_eq!(
        std::fs::read_to_string(out.join("README.md")).unwrap(),
        "my readme"
    );
    assert_eq!(
        std::fs::read_to_string(out.join(hinfgen::output::MANIFEST)).unwrap(),
        manifest
    );
    let (code, stdout, err) = hinfgen(&[&urdf, "--out", &o, "--no-simulate", "--overwrite-edits"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("wrote"), "{stdout}");
    assert_eq!(
        std::fs::read_to_string(out.join("src/lib.rs")).unwrap(),
        generated_lib
    );

    // src/ replaced by a link to the user's own sources
    let mine = dir.join("my_src");
    std::fs::create_dir(&mine).expect("mkdir");
    std::fs::write(mine.join("lib.rs"), "// my own crate").expect("write");
    std::fs::remove_dir_all(out.join("src")).expect("rm");
    std::os::unix::fs::symlink(&mine, out.join("src")).expect("link");
    for extra in [None, Some("--overwrite-edits")] {
        let mut args = vec![urdf.as_str(), "--out", &o, "--no-simulate"];
        args.extend(extra);
        let (code, _, err) = hinfgen(&args);
        assert_ne!(code, 0, "{err}");
        assert!(
            err.contains("symbolic link") && err.contains("src"),
            "{err}"
        );
        assert_eq!(
            std::fs::read_to_string(mine.join("lib.rs")).unwrap(),
            "// my own crate"
        );
    }

    // a user's folder with a copy of a design.json
    let user = dir.join("user");
    std::fs::create_dir_all(user.join("src")).expect("mkdir");
    std::fs::copy(out.join("design.json"), user.join("design.json")).expect("copy");
    for (f, text) in [
        ("README.md", "mine"),
        ("Cargo.toml", "[package]"),
        ("src/lib.rs", "// mine"),
    ] {
        std::fs::write(user.join(f), text).expect("write");
    }
    let u = user.display().to_string();
    let (code, _, err) = hinfgen(&[&urdf, "--out", &u, "--no-simulate", "--overwrite-edits"]);
    assert_ne!(code, 0, "{err}");
    assert!(err.contains("not a folder hinfgen generated"), "{err}");
    for (f, text) in [
        ("README.md", "mine"),
        ("Cargo.toml", "[package]"),
        ("src/lib.rs", "// mine"),
    ] {
        assert_eq!(std::fs::read_to_string(user.join(f)).unwrap(), text, "{f}");
    }
}

/// A re-run into the same folder takes the previous run's baseline when what it depends on
/// is unchanged (here the decay-rate bound it is designed without is dropped, and a comment
/// added), and the record is the one the first run computed but for the options it names;
/// another weight designs it again.
#[test]
fn a_rerun_reuses_the_baseline_only_from_the_same_inputs() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path();
    std::fs::copy(
        format!("{ROOT}/robots/three_link.urdf"),
        dir.join("three_link.urdf"),
    )
    .expect("copy");
    let spec = std::fs::read_to_string(format!("{ROOT}/robots/three_link.toml")).expect("spec");
    let urdf = dir.join("three_link.urdf").display().to_string();
    let out = dir.join("out");
    let o = out.display().to_string();
    let baseline = || -> serde_json::Value {
        let text = std::fs::read_to_string(out.join("design.json")).expect("design.json");
        serde_json::from_str::<serde_json::Value>(&text).expect("json")["baseline"].clone()
    };
    let run = |text: &str| {
        std::fs::write(dir.join("three_link.toml"), text).expect("spec written");
        let (code, stdout, err) = hinfgen(&[&urdf, "--out", &o]);
        assert_eq!(code, 0, "{stdout}\n{err}");
        stdout
    };
    let first = run(&spec);
    assert!(!first.contains("the previous run's"), "{first}");
    let b1 = baseline();
    assert_eq!(b1["key"].as_str().map(str::len), Some(64), "{b1}");
    assert!(b1["push"]["limit"].as_f64().is_some(), "{b1}");

    // the decay-rate bound dropped: the design without the options is the same one, and
    // the record says which option this spec uses
    let second = run(&format!(
        "# a re-run\n{}",
        spec.replace("min_decay_rate = 1.0", "")
    ));
    assert!(
        second.contains("without loads (the previous run's"),
        "{second}"
    );
    let mut b2 = baseline();
    assert_eq!(b2["without"], serde_json::json!(["loads"]));
    b2["without"] = b1["without"].clone();
    assert_eq!(b2, b1);

    let third = run(&spec.replace("\"q.joint1\" = 100", "\"q.joint1\" = 80"));
    assert!(!third.contains("the previous run's"), "{third}");
    assert_ne!(baseline()["key"], b1["key"]);
}
