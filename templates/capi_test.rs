//! The C ABI end to end: builds this crate as a `staticlib` (features `capi`,
//! `panic-handler`), compiles `tests/c/replay.c` against `include/{{ crate_ident }}.h` with
//! the system C compiler (`cc`, or `$CC`) and runs it: the same response as
//! `tests/replay.rs`, bit for bit, and the error codes.
#![cfg(feature = "capi")]

use std::path::{Path, PathBuf};
use std::process::Command;

#[test]
fn the_c_replay_matches_the_rust_step_bit_for_bit() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
        .join("capi");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let built = Command::new(cargo)
        .args(["rustc", "--release", "--lib", "--features", "capi,panic-handler"])
        .args(["--crate-type", "staticlib", "--manifest-path"])
        .arg(root.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(&target)
        .status()
        .expect("cargo runs");
    assert!(built.success(), "building the staticlib failed");
    let lib = target.join("release").join("lib{{ crate_ident }}.a");
    let exe = target.join("{{ crate_ident }}_replay_c");
    let cc = std::env::var_os("CC").unwrap_or_else(|| "cc".into());
    let compiled = Command::new(&cc)
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-I"])
        .arg(root.join("include"))
        .arg(root.join("tests/c/replay.c"))
        .arg(&lib)
        .args(["-lm", "-o"])
        .arg(&exe)
        .status()
        .unwrap_or_else(|e| panic!("the C compiler {cc:?} (set $CC) did not run: {e}"));
    assert!(compiled.success(), "tests/c/replay.c did not compile");
    let out = Command::new(&exe).output().expect("the replay runs");
    assert!(
        out.status.success(),
        "the C replay failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}
