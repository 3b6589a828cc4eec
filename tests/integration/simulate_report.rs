//! The simulation's figures reach the user: the main job runs the default experiment set
//! after the gate and puts its figures into design.json (`simulation`, the keys of
//! `simulate --json`), REPORT.md (section "Nonlinear closed loop", push.svg, roa.svg) and
//! the crate's README; `--no-simulate` leaves them out and says how to run them. Also the
//! `simulate` flags `--model-links` and `--noise`, and its progress lines. On the
//! three-link arm, whose default set takes seconds.

use std::path::{Path, PathBuf};
use std::process::Command;

use hinfgen::codegen::{SimulationFigures, StoredDesign};

use super::common::root;

fn hinfgen(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("runs")
}

fn ok(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The main job on the three-link arm into a fresh folder.
fn main_job(extra: &[&str]) -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("crate");
    let mut args = vec!["robots/three_link.urdf", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    ok(&hinfgen(&args));
    (tmp, out)
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The rows of the first Markdown table after `heading` inside the simulation section.
fn table(report: &str, heading: &str) -> Vec<Vec<String>> {
    let sec = &report[report
        .find(hinfgen::report::SIMULATION_HEADING)
        .expect("section")..];
    let start = sec.find(heading).unwrap_or_else(|| panic!("{heading}"));
    sec[start..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

/// A printed number equals `x` to the 6 significant digits of `present::num`.
fn same(cell: &str, x: f64) {
    if cell == "—" {
        panic!("`—` for {x}");
    }
    let v: f64 = cell
        .parse()
        .unwrap_or_else(|_| panic!("`{cell}` is a number"));
    assert!(
        (v - x).abs() <= 5e-6 * x.abs().max(1e-300),
        "printed {cell}, the figure is {x}"
    );
}

fn opt_same(cell: &str, x: Option<f64>) {
    match x {
        Some(x) => same(cell, x),
        None => assert_eq!(cell, "—"),
    }
}

#[test]
fn the_main_job_stores_the_figures_and_the_report_prints_them() {
    let (_tmp, out) = main_job(&[]);
    let stored = StoredDesign::read(&out.join("design.json")).expect("design.json reads");
    let f = stored.simulation.clone().expect("simulation stored");

    // design.json round-trips: written again, it is the same text, and its `simulation`
    // is what `simulate --design` on it computes now (the same keys, timings aside).
    assert_eq!(stored.to_json().unwrap(), read(&out.join("design.json")));
    let json = ok(&hinfgen(&[
        "simulate",
        "robots/three_link.urdf",
        "--design",
        out.join("design.json").to_str().unwrap(),
        "--json",
    ]));
    let mut now: serde_json::Value = serde_json::from_str(&json).expect("JSON");
    now.as_object_mut().unwrap().remove("timings");
    let file: serde_json::Value = serde_json::from_str(&read(&out.join("design.json"))).unwrap();
    assert_eq!(
        file["simulation"], now,
        "design.json's figures = simulate --json"
    );
    let back: SimulationFigures = serde_json::from_value(now).expect("reads as figures");
    assert_eq!(back, f);
    let mut keys: Vec<String> = file["simulation"]
        .as_object()
        .unwrap()
        .keys()
        .cloned()
        .collect();
    keys.sort();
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
            "roa"
        ]
    );

    // REPORT.md: every number of the section is the stored figure's.
    let report = read(&out.join("REPORT.md"));
    let roa = f.roa.as_ref().expect("roa");
    let rows = table(&report, "### Region of attraction");
    assert_eq!(rows.len(), roa.len());
    for (row, e) in rows.iter().zip(roa) {
        assert_eq!(row[0], e.coordinate);
        assert_eq!(row[1], if e.sign > 0 { "+" } else { "−" });
        same(&row[2], e.converges);
        opt_same(&row[3], e.fails);
        assert!(e.fails.is_none_or(|x| x > e.converges), "a bracket: {e:?}");
    }
    let push = f.push.as_ref().expect("push");
    let rows = table(&report, "### Pushes");
    assert_eq!(rows.len(), push.runs.len());
    for (row, r) in rows.iter().zip(&push.runs) {
        same(&row[1], r.amplitude);
        assert_eq!(row[2], if r.recovered { "yes" } else { "no" });
        let bolted = r
            .bolted_recovered
            .map_or("—", |b| if b { "yes" } else { "no" });
        assert_eq!(row[3], bolted);
        same(&row[5], r.peak);
        same(&row[6], r.peak_torque);
        same(&row[7], r.settle_s);
    }
    // The limit is the largest amplitude tried that recovered, the bracket the smallest
    // that failed: an invariant of the runs themselves.
    let best = push
        .runs
        .iter()
        .filter(|r| r.recovered)
        .map(|r| r.amplitude)
        .fold(0.0, f64::max);
    assert_eq!(push.limit, best);
    let summary = table(&report, "| figure | value |");
    let cell = |key: &str| -> String {
        summary
            .iter()
            .find(|r| r[0].starts_with(key))
            .unwrap_or_else(|| panic!("{key}"))[1]
            .clone()
    };
    let limit = cell("push limit");
    let after = limit.strip_prefix("A = ").expect("A = …");
    same(after.split_whitespace().next().unwrap(), push.limit);
    let m = f.model_error.as_ref().expect("model error");
    let held = cell("mass and inertia error held");
    let nums: Vec<&str> = held
        .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
        .filter(|s| !s.is_empty() && s.chars().any(|c| c.is_ascii_digit()))
        .collect();
    same(nums[0], 100.0 * m.limit_down);
    same(nums[1], 100.0 * m.limit_up);
    same(&cell("max constraint residual"), f.constraint_residual_max);
    let rows = table(&report, "### Model error");
    assert_eq!(rows.len(), m.runs.len());
    for (row, r) in rows.iter().zip(&m.runs) {
        same(&row[0], r.scale);
        same(&row[4], r.offset);
    }
    let a = f.linear_agreement.as_ref().expect("agreement");
    assert!(a.within_2_percent, "{a:?}");
    let n = f.noise.as_ref().expect("noise");
    let rows = table(&report, "### Sensor noise");
    same(&rows[0][0], n.sigma);
    same(&rows[0][2], n.rms_deviation_max);

    // The plots: three pushes, each with the nonlinear run and the linear prediction.
    let svg = read(&out.join("push.svg"));
    let hex = |c: (u8, u8, u8)| format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2);
    for c in [hinfgen::report::NONLINEAR, hinfgen::report::LINEAR] {
        let stroke = format!(
            "<polyline fill=\"none\" opacity=\"1\" stroke=\"{}\"",
            hex(c)
        );
        assert_eq!(svg.matches(&stroke).count(), 3, "one {stroke} per push");
    }
    for a in hinfgen::simulate::trace_amplitudes(push) {
        assert!(
            svg.contains(&format!("A = {} ", hinfgen::present::num(a))),
            "panel of A = {a}"
        );
    }
    let roa_svg = read(&out.join("roa.svg"));
    let fill = format!("fill=\"{}\"", hex(hinfgen::report::ROA_CONVERGES));
    assert_eq!(
        roa_svg.matches(&fill).count(),
        roa.len() + 1,
        "a bar per direction and the legend's: {fill}"
    );
    assert!(report.contains("(push.svg)") && report.contains("(roa.svg)"));

    // The crate's README states them.
    let readme = read(&out.join("README.md"));
    assert!(readme.contains("## On the nonlinear robot"), "{readme}");
    assert!(
        readme.contains(&format!(
            "A = {} (fails at",
            hinfgen::present::num(push.limit)
        )),
        "{readme}"
    );
}

#[test]
fn no_simulate_leaves_them_out_and_says_how_to_run_them() {
    let (_tmp, out) = main_job(&["--no-simulate"]);
    let text = read(&out.join("design.json"));
    assert!(!text.contains("\"simulation\""), "no simulation key");
    let stored = StoredDesign::from_json("design.json", &text).expect("reads");
    assert!(stored.simulation.is_none());
    let report = read(&out.join("REPORT.md"));
    let sec = &report[report
        .find(hinfgen::report::SIMULATION_HEADING)
        .expect("section")..];
    assert!(
        sec.contains("Not run") && sec.contains("`hinfgen simulate three_link.urdf"),
        "{sec}"
    );
    assert!(!out.join("push.svg").exists() && !out.join("roa.svg").exists());
    let readme = read(&out.join("README.md"));
    assert!(readme.contains("Not simulated") && readme.contains("hinfgen simulate"));
    // The shipped format-3 file without `simulation` still reads.
    let old = StoredDesign::read(&root().join("tests/fixtures/nonlinear/quadruped.design.json"))
        .expect("format 3 reads");
    assert!(old.simulation.is_none());
}

#[test]
fn model_links_and_noise_are_checked_with_a_suggestion() {
    let out = hinfgen(&[
        "simulate",
        "robots/three_link.urdf",
        "--experiment",
        "model",
        "--model-links",
        "link1,lnk2",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("`lnk2` is not a link") && err.contains("did you mean `link2`?"),
        "{err}"
    );
    for bad in ["-1", "NaN", "inf"] {
        let out = hinfgen(&[
            "simulate",
            "robots/three_link.urdf",
            "--experiment",
            "noise",
            &format!("--noise={bad}"),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "--noise {bad}");
        assert!(
            err.contains("--noise") && !err.contains("panicked"),
            "{err}"
        );
    }
}

#[test]
fn noise_sigma_reaches_the_experiment_and_progress_goes_to_stderr() {
    let out = hinfgen(&[
        "simulate",
        "robots/three_link.urdf",
        "--experiment",
        "noise",
        "--noise",
        "0.002",
    ]);
    let text = ok(&out);
    assert!(text.contains("sensor noise σ = 0.002"), "{text}");
    // Not a terminal: plain lines, the last one at the end.
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("simulate: 1/1 tasks"), "{err}");
    let json = ok(&hinfgen(&[
        "simulate",
        "robots/three_link.urdf",
        "--experiment",
        "noise",
        "--noise",
        "0.002",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["noise"]["sigma"], 0.002);
}

/// Scaling listed links changes those links' bodies only: a link fixed to the world
/// (its mass never enters the dynamics) gives a bit-identical run, a moving one does not.
#[test]
fn a_listed_link_model_error_changes_only_that_link() {
    use hinfgen::dynamics::RobotPlant;
    use hinfgen::simulate::{scaled_model, simulate, Scenario, SimOptions};
    let inputs = hinfgen::inputs::load(&root().join("robots/three_link.urdf"), None).unwrap();
    let model = &inputs.urdf.model;
    let d = StoredDesign::read(&root().join("generated/three_link/design.json")).unwrap();
    let scaled = scaled_model(model, 1.5, &["link2".to_string()]).unwrap();
    let body = model.frames[model.frame_index("link2").unwrap()].body;
    for (i, (a, b)) in model.bodies.iter().zip(&scaled.bodies).enumerate() {
        if i == body {
            assert_eq!(b.mass, 1.5 * a.mass);
            assert_eq!(b.inertia, 1.5 * a.inertia);
        } else {
            assert_eq!((a.mass, a.inertia), (b.mass, b.inertia), "body {i}");
        }
    }
    let q0 = nalgebra::DVector::from_column_slice(&d.q0);
    let on = |plant: &RobotPlant| {
        let mut s = Scenario::at_rest(q0.clone(), model.nv, d.disturbance_names.len(), 1.0);
        s.push = vec![20.0; d.disturbance_names.len()];
        s.record_every = 1;
        simulate(&d, plant, &s, &SimOptions::default()).unwrap()
    };
    let run = |m: &hinfgen::model::Model| {
        let plant = RobotPlant::new(m, &inputs.spec, &q0)
            .unwrap()
            .with_baumgarte(Default::default());
        on(&plant)
    };
    let base = run(model);
    let moved = run(&scaled);
    assert_ne!(moved.q, base.q, "a moving link: a different run");
    // The robot's plant moved onto the scaled model (what the model-error experiment runs)
    // is the plant built on it, bit for bit.
    let robot = RobotPlant::new(model, &inputs.spec, &q0)
        .unwrap()
        .with_baumgarte(Default::default());
    assert_eq!(on(&robot.on_model(&scaled).unwrap()), moved);
    let mut longer = model.clone();
    longer.joints[0].origin.translation.vector.x += 0.1;
    assert!(robot.on_model(&longer).is_err(), "another tree is refused");
    // The world-fixed root given a mass (the URDF's base_link has none), then scaled.
    let mut heavy_root = model.clone();
    let root = model.frames[model.frame_index("base_link").unwrap()].body;
    assert!(heavy_root.bodies[root].parent_joint.is_none());
    heavy_root.bodies[root].mass = 5.0;
    heavy_root.bodies[root].inertia = nalgebra::Matrix3::identity();
    let unscaled = run(&heavy_root);
    assert_eq!(unscaled, base, "the root's mass never enters the dynamics");
    let fixed = run(&scaled_model(&heavy_root, 3.0, &["base_link".to_string()]).unwrap());
    assert_eq!(fixed, base, "the world-fixed link scaled: bit-identical");
}
