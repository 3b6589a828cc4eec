//! The structured solver (`Solver::Structured`, src/synthesis/sdp/) against Clarabel on
//! every shipped robot at its shipped ε (generated/<robot>/design.json), with the spec's
//! options: γ within 0.1 %, and its gains pass the analysis stage's verification.

use std::path::Path;

use hinfgen::analysis::verify::verify_with_decay;
use hinfgen::design::{design_gains, DesignOptions};
use hinfgen::synthesis::{solve, SolveOptions, Solver};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn compare(robot: &str) {
    let inputs = hinfgen::inputs::load(
        Path::new(&format!("{ROOT}/robots/{robot}.urdf")),
        Some(Path::new(&format!("{ROOT}/robots/{robot}.toml"))),
    )
    .unwrap();
    let opts = DesignOptions::from_spec(&inputs.spec);
    let lin =
        hinfgen::linearize::linearize(&inputs.urdf.model, &inputs.spec, &opts.linearize).unwrap();
    let stored: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{ROOT}/generated/{robot}/design.json")).unwrap(),
    )
    .unwrap();
    let eps = stored["figures"]["epsilon"].as_f64().unwrap();
    let lm = &lin.model;
    let with = |solver: Solver| {
        let o = SolveOptions {
            solver,
            ..opts.solve.clone()
        };
        solve(lm, eps, &o)
    };
    let (clarabel, structured) = (with(Solver::Clarabel), with(Solver::Structured));
    let (g0, g1) = (clarabel.gamma.unwrap(), structured.gamma.unwrap());
    assert!(
        (g1 - g0).abs() <= 1e-3 * g0,
        "{robot}: structured γ {g1} vs Clarabel {g0}"
    );
    let gains = structured.gains.as_ref().unwrap();
    let v = verify_with_decay(lm, design_gains(gains), g1, opts.solve.decay_rate);
    assert!(v.passed, "{robot}: the structured gains do not verify");
    eprintln!(
        "{robot}: γ {g1} vs {g0}, {} iterations ({:?} fell back from) vs {}",
        structured.iterations, structured.fell_back_from, clarabel.iterations
    );
}

#[test]
fn structured_matches_clarabel_on_three_link() {
    compare("three_link");
}

#[test]
fn structured_matches_clarabel_on_three_link_paper() {
    compare("three_link_paper");
}

#[test]
fn structured_matches_clarabel_on_quadruped() {
    compare("quadruped");
}

#[test]
fn structured_matches_clarabel_on_bolt() {
    compare("bolt");
}

/// About 9 s (Clarabel's solve is 7 of them).
#[test]
#[ignore]
fn structured_matches_clarabel_on_solo12() {
    compare("solo12");
}
