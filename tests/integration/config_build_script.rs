//! `Config::compile` runs the main job's gate: a real build script (the crate in
//! tests/fixtures/falling_build) that designs the paper arm at u0 = "zero" fails the build
//! with the verdict the CLI gives for the same inputs, and writes no module.

use std::path::Path;
use std::process::Command;

use super::common::root;

/// The first line of the CLI's refusal and of the build script's, without their prefixes.
fn verdict(text: &str, prefix: &str) -> Option<String> {
    text.lines()
        .find_map(|l| l.trim_start().strip_prefix(prefix))
        .filter(|l| l.contains("does not hold the nonlinear robot"))
        .map(|l| l.split(" (").next().unwrap_or(l).trim().to_string())
}

#[test]
fn a_build_script_is_refused_a_falling_controller_with_the_clis_verdict() {
    let spec = root().join("tests/fixtures/specs/three_link_paper_u0_zero.toml");
    let tmp = tempfile::tempdir().expect("tempdir");

    let cli = Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .current_dir(root())
        .args(["robots/three_link_paper.urdf", "--no-simulate", "--spec"])
        .arg(&spec)
        .arg("--out")
        .arg(tmp.path().join("cli"))
        .output()
        .expect("the CLI runs");
    let cli_err = String::from_utf8_lossy(&cli.stderr);
    assert_ne!(cli.status.code(), Some(0), "{cli_err}");
    let cli_verdict = verdict(&cli_err, "error: ").expect(&cli_err);
    assert!(cli_err.contains("--allow-falling"), "{cli_err}");

    // A copy of the fixture crate, pointing at this hinfgen.
    let fixture = root().join("tests/fixtures/falling_build");
    let krate = tmp.path().join("falling_build");
    std::fs::create_dir_all(krate.join("src")).expect("mkdir");
    let manifest = std::fs::read_to_string(fixture.join("Cargo.toml"))
        .expect("reads")
        .replace("HINFGEN_PATH", &root().display().to_string())
        .replace("HINFGEN_PROFILES", &profiles());
    std::fs::write(krate.join("Cargo.toml"), manifest).expect("writes");
    for f in ["build.rs", "src/lib.rs"] {
        std::fs::copy(fixture.join(f), krate.join(f)).expect("copies");
    }
    // The versions, profiles and target folder this hinfgen is tested with: the build
    // reuses the suite's compiled dependencies.
    std::fs::copy(root().join("Cargo.lock"), krate.join("Cargo.lock")).expect("lock");
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map_or_else(|| root().join("target"), std::path::PathBuf::from);
    let out = Command::new(env!("CARGO"))
        .current_dir(&krate)
        .arg("build")
        .env("CARGO_TARGET_DIR", &target)
        .env("HINFGEN_ROOT", root())
        .env_remove("RUSTFLAGS")
        .output()
        .expect("cargo runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!out.status.success(), "the build must fail:\n{text}");
    let build_verdict = verdict(&text, "cargo:warning=hinfgen: ")
        .or_else(|| verdict(&text, "warning: falling_build@0.1.0: hinfgen: "))
        .unwrap_or_else(|| panic!("no verdict in the build output:\n{text}"));
    assert_eq!(build_verdict, cli_verdict);
    // The lever in the library's words, not the CLI's flag.
    assert!(text.contains("allow_falling(true)"), "{text}");
    assert!(!text.contains("--allow-falling"), "{text}");
    // No module was written.
    let written = walk(&target.join("debug/build"))
        .into_iter()
        .any(|p| p.ends_with("three_link_paper_controller.rs"));
    assert!(!written, "a module was written");
}

/// hinfgen's `[profile.*]` tables, as its Cargo.toml states them (the opt-levels the suite's
/// dependencies were compiled with), less the test profile, which a build never uses.
fn profiles() -> String {
    let manifest = std::fs::read_to_string(root().join("Cargo.toml")).expect("Cargo.toml");
    let mut out = String::new();
    let mut keep = false;
    for line in manifest.lines() {
        if line.starts_with('[') {
            keep = line.starts_with("[profile.dev");
        }
        if keep {
            out.push_str(line);
            out.push('\n');
        }
    }
    assert!(out.contains("[profile.dev.package.\"*\"]"), "{out}");
    out
}

fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return out;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}
