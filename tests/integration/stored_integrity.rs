//! A stored design is never trusted blindly (issue 26): every reader checks each part of
//! design.json against the SHA-256 its `integrity` records, re-verifies the stored discrete
//! loop, and checks the design against the URDF and spec it is used with.
//!
//! The tampered files are made here, in a temporary folder, from the committed
//! generated/three_link_paper/design.json (the smallest), as a tester would edit it.

use std::path::{Path, PathBuf};
use std::process::Command;

use hinfgen::codegen::{self, StoredDesign};
use hinfgen::config::{Config, ConfigError};
use hinfgen::ArtifactError;
use miette::Diagnostic;

use super::common::root;

const PAPER: &str = "generated/three_link_paper/design.json";

fn committed(rel: &str) -> StoredDesign {
    StoredDesign::read(&root().join(rel)).expect("the committed design reads")
}

/// Runs the binary; stderr with miette's line wrapping undone (words joined by one
/// space, its frame characters dropped).
fn hinfgen(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr)
        .split_whitespace()
        .filter(|w| !matches!(*w, "│" | "×"))
        .collect::<Vec<_>>()
        .join(" ");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr,
    )
}

/// The paper arm's design as written now, with `edit` applied to its JSON text's values
/// (the digests left as they were), in `dir`.
fn edited(dir: &Path, file: &str, edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let text = committed(PAPER).to_json().expect("writes");
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    edit(&mut v);
    let path = dir.join(file);
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).expect("writes");
    path
}

/// The paper arm's design with `edit` applied to it and written by hinfgen: a tamperer
/// who also made the digests again.
fn resealed(dir: &Path, file: &str, edit: impl FnOnce(&mut StoredDesign)) -> PathBuf {
    let mut d = committed(PAPER);
    edit(&mut d);
    let path = dir.join(file);
    std::fs::write(&path, d.to_json().expect("writes")).expect("writes");
    path
}

fn scale(m: &mut [Vec<f64>], by: f64) {
    m.iter_mut().flatten().for_each(|x| *x *= by);
}

fn scale_json(m: &mut serde_json::Value, by: f64) {
    for row in m.as_array_mut().expect("rows") {
        for x in row.as_array_mut().expect("row") {
            *x = (x.as_f64().expect("number") * by).into();
        }
    }
}

fn generate(design: &Path, out: &Path) -> Result<hinfgen::config::Generated, ConfigError> {
    Config::from_design(design)
        .out_dir(out)
        .cargo_metadata(false)
        .generate()
}

fn code(e: &dyn Diagnostic) -> String {
    e.code().map(|c| c.to_string()).unwrap_or_default()
}

/// K × 1000 in the file (the digests as hinfgen wrote them): generate emits nothing and
/// names the file, the part and the fix; so does `simulate --design`.
#[test]
fn k_times_1000_is_refused_naming_the_part() {
    let tmp = tempfile::tempdir().unwrap();
    let file = edited(tmp.path(), "k1000.json", |v| {
        scale_json(&mut v["discrete"]["K"], 1000.0)
    });
    let out = tmp.path().join("out");
    let err = generate(&file, &out).expect_err("refused");
    let msg = err.to_string();
    eprintln!("generate: {msg}\n  help: {}", err.help().unwrap());
    assert!(
        matches!(err, ConfigError::Artifact(ArtifactError::Tampered { .. })),
        "{err:?}"
    );
    assert_eq!(code(&err), "hinfgen::artifact::tampered");
    assert!(msg.contains(&file.display().to_string()), "{msg}");
    assert!(msg.contains("discrete.K was changed"), "{msg}");
    assert!(!msg.contains("gains."), "only K was edited: {msg}");
    let help = err.help().expect("a help").to_string();
    assert!(help.contains("hinfgen three_link_paper.urdf"), "{help}");
    assert!(!out.exists(), "nothing written");

    let (status, _, stderr) = hinfgen(&[
        "simulate",
        "robots/three_link_paper.urdf",
        "--design",
        file.to_str().unwrap(),
        "--experiment",
        "offset",
    ]);
    eprintln!("simulate: {stderr}");
    assert_ne!(status, 0);
    for want in [
        "hinfgen::artifact::tampered",
        "discrete.K was changed",
        "k1000.json",
    ] {
        assert!(stderr.contains(want), "{want}: {stderr}");
    }
}

/// Each edited part is named, and a removed record is not a way around the digests.
#[test]
fn every_edited_part_is_named_and_the_record_cannot_be_dropped() {
    let tmp = tempfile::tempdir().unwrap();
    let file = edited(tmp.path(), "two.json", |v| {
        v["q0"][0] = 0.1.into();
        v["sensor_names"][0] = "x".into();
    });
    let msg = StoredDesign::read(&file).expect_err("refused").to_string();
    assert!(
        msg.contains("q0 was changed") && msg.contains("sensor_names was changed"),
        "{msg}"
    );
    let file = edited(tmp.path(), "dropped.json", |v| {
        v.as_object_mut().unwrap().remove("integrity");
    });
    let err = StoredDesign::read(&file).expect_err("refused");
    assert!(matches!(err, ArtifactError::Tampered { .. }), "{err:?}");
    assert!(
        err.to_string().contains("`integrity` record was removed"),
        "{err}"
    );
}

/// A tamperer who made the digests again is caught by the re-verification of the
/// stored discrete loop, each time naming what broke.
#[test]
fn resealed_tampering_fails_the_reverification() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let stored = committed(PAPER).figures.sampled;
    // K × 1000: the loop is unstable.
    let file = resealed(tmp.path(), "k1000.json", |d| {
        scale(&mut d.discrete.K, 1000.0)
    });
    StoredDesign::read(&file).expect("the digests match: only the loop can tell");
    let err = generate(&file, &out).expect_err("refused");
    let msg = err.to_string();
    eprintln!("generate: {msg}");
    assert_eq!(code(&err), "hinfgen::artifact::reverify");
    assert!(
        msg.contains("the stored discrete loop has spectral radius")
            && msg.contains(&format!("(stored: {:.9})", stored.spectral_radius))
            && msg.contains("unstable"),
        "{msg}"
    );
    let (status, _, stderr) = hinfgen(&[
        "simulate",
        "robots/three_link_paper.urdf",
        "--design",
        file.to_str().unwrap(),
        "--experiment",
        "offset",
    ]);
    assert_ne!(status, 0);
    assert!(
        stderr.contains("hinfgen::artifact::reverify") && stderr.contains("spectral radius"),
        "{stderr}"
    );
    // K × 1000 in the gains and the discrete controller alike: the same.
    let file = resealed(tmp.path(), "both.json", |d| {
        scale(&mut d.discrete.K, 1000.0);
        scale(&mut d.gains.K_r, 1000.0);
        scale(&mut d.gains.K_rho, 1000.0);
    });
    let msg = generate(&file, &out).expect_err("refused").to_string();
    assert!(msg.contains("spectral radius"), "{msg}");
    // A lower γ claimed than the sampled loop meets.
    let file = resealed(tmp.path(), "gamma.json", |d| {
        d.figures.gamma *= 0.5;
        d.figures.sampled.continuous_gamma *= 0.5;
    });
    let msg = generate(&file, &out).expect_err("refused").to_string();
    assert!(msg.contains("exceeds the stored γ"), "{msg}");
    // The gains edited, the discrete controller left: it is no longer their sampling.
    let file = resealed(tmp.path(), "kr.json", |d| scale(&mut d.gains.K_r, 1.01));
    let msg = generate(&file, &out).expect_err("refused").to_string();
    assert!(
        msg.contains("is not the stored gains and model sampled at 1000 Hz"),
        "{msg}"
    );
    // The stored figure edited: the recomputed norm is not it.
    let file = resealed(tmp.path(), "norm.json", |d| {
        d.figures.sampled.hinf_norm *= 0.9
    });
    let msg = generate(&file, &out).expect_err("refused").to_string();
    assert!(msg.contains("has H∞ norm"), "{msg}");
    assert!(!out.exists(), "nothing written");
}

/// A format-3 file (no digests) reads with a warning, and its loop is still re-verified.
#[test]
fn a_format_3_file_warns_and_is_reverified() {
    let tmp = tempfile::tempdir().unwrap();
    let old = |v: &mut serde_json::Value| {
        v.as_object_mut().unwrap().remove("integrity");
        v["format"] = 3.into();
    };
    let file = edited(tmp.path(), "old.json", old);
    let g = generate(&file, &tmp.path().join("out")).expect("reads");
    assert!(
        g.warnings
            .iter()
            .any(|w| w.contains("format 3") && w.contains("no digests")),
        "{:?}",
        g.warnings
    );
    assert_eq!(
        std::fs::read_to_string(&g.path).unwrap(),
        codegen::module(&committed(PAPER)).unwrap()
    );
    let file = edited(tmp.path(), "old_k1000.json", |v| {
        old(v);
        scale_json(&mut v["discrete"]["K"], 1000.0);
    });
    let err = generate(&file, &tmp.path().join("out2")).expect_err("refused");
    assert!(err.to_string().contains("spectral radius"), "{err}");
}

/// The paper arm's design used on the three-link arm: other bytes, the same names and
/// dimensions, so a warning (it runs); a spec that renames a sensor is an error naming it.
#[test]
fn a_design_of_other_inputs_warns_and_other_names_are_an_error() {
    let (status, _, stderr) = hinfgen(&[
        "simulate",
        "robots/three_link.urdf",
        "--design",
        PAPER,
        "--experiment",
        "offset",
    ]);
    eprintln!("simulate: {stderr}");
    assert_eq!(status, 0, "{stderr}");
    assert!(
        stderr.contains("warning:")
            && stderr.contains("was made from other inputs than robots/three_link.urdf"),
        "{stderr}"
    );
    let tmp = tempfile::tempdir().unwrap();
    let g = Config::from_design(root().join(PAPER))
        .out_dir(tmp.path())
        .cargo_metadata(false)
        .compile(root().join("robots/three_link.urdf"))
        .expect("regenerates");
    assert!(
        g.warnings
            .iter()
            .any(|w| w.contains("made from other inputs")),
        "{:?}",
        g.warnings
    );
    // The same spec with sensor q3 renamed.
    let spec = std::fs::read_to_string(root().join("robots/three_link_paper.toml")).unwrap();
    assert!(spec.contains("name = \"q3\""));
    let renamed = tmp.path().join("renamed.toml");
    std::fs::write(
        &renamed,
        spec.replace("name = \"q3\"", "name = \"q3_encoder\""),
    )
    .unwrap();
    let err = Config::from_design(root().join(PAPER))
        .spec(&renamed)
        .out_dir(tmp.path().join("out"))
        .cargo_metadata(false)
        .compile(root().join("robots/three_link_paper.urdf"))
        .expect_err("other names");
    let msg = err.to_string();
    eprintln!("compile: {msg}");
    assert_eq!(code(&err), "hinfgen::artifact::other_inputs");
    assert!(
        msg.contains("sensors: the design's are [q1, q2, q3, v1_plus_v2]")
            && msg.contains("#3 is `q3` against `q3_encoder`"),
        "{msg}"
    );
    let (status, _, stderr) = hinfgen(&[
        "simulate",
        "robots/three_link_paper.urdf",
        "--spec",
        renamed.to_str().unwrap(),
        "--design",
        PAPER,
        "--experiment",
        "offset",
    ]);
    assert_ne!(status, 0);
    assert!(
        stderr.contains("hinfgen::artifact::other_inputs") && stderr.contains("q3_encoder"),
        "{stderr}"
    );
    // Other dimensions: the arm's design on the quadruped.
    let (status, _, stderr) = hinfgen(&[
        "simulate",
        "robots/quadruped.urdf",
        "--design",
        PAPER,
        "--experiment",
        "offset",
    ]);
    assert_ne!(status, 0);
    assert!(stderr.contains("n_q = 3"), "{stderr}");
}

/// Untampered, every committed design is sealed, re-verifies without a finding, and
/// written again is the same text; the module generated from it is the one rendered.
#[test]
fn committed_designs_are_sealed_and_reverify() {
    for robot in [
        "three_link",
        "three_link_paper",
        "quadruped",
        "bolt",
        "solo12",
    ] {
        let rel = format!("generated/{robot}/design.json");
        let path = root().join(&rel);
        let (d, warnings) = StoredDesign::load(&path).unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert!(d.is_sealed(), "{rel}: regenerate it");
        assert!(warnings.is_empty(), "{rel}: {warnings:?}");
        assert_eq!(
            d.to_json().unwrap(),
            std::fs::read_to_string(&path).unwrap(),
            "{rel}"
        );
    }
    let tmp = tempfile::tempdir().unwrap();
    let g = generate(&root().join(PAPER), tmp.path()).expect("generates");
    assert_eq!(
        std::fs::read_to_string(&g.path).unwrap(),
        codegen::module(&committed(PAPER)).unwrap()
    );
}
