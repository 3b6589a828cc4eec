//! `HINFGEN_BUILD_ID`: a digest of the sources this build compiles (src/, templates/, the
//! pure-Rust LAPACK subset and the lock file). The main job keys what it reuses from an
//! earlier run (the baseline design, `design.json`'s `baseline.key`) by it, so a changed
//! hinfgen never takes a figure an older one computed. No dependencies: a build script's
//! own dependencies would be compiled for every clean build.

use std::fs;
use std::path::{Path, PathBuf};

const ROOTS: [&str; 5] = [
    "src",
    "templates",
    "crates/hinfgen-lapack/src",
    "Cargo.lock",
    "Cargo.toml",
];

fn files(p: &Path, out: &mut Vec<PathBuf>) {
    if p.is_dir() {
        let Ok(entries) = fs::read_dir(p) else { return };
        for e in entries.flatten() {
            files(&e.path(), out);
        }
    } else if p.is_file() {
        out.push(p.to_path_buf());
    }
}

/// FNV-1a over 64 bits, continued from `h`: two seeds give a 128-bit digest, enough to
/// tell builds apart (not a security property).
fn fnv(bytes: &[u8], mut h: u64) -> u64 {
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn main() {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into()));
    let mut all = Vec::new();
    for r in ROOTS {
        let p = root.join(r);
        if p.exists() {
            println!("cargo:rerun-if-changed={r}");
            files(&p, &mut all);
        }
    }
    all.sort();
    let (mut a, mut b) = (0xcbf2_9ce4_8422_2325_u64, 0x8422_2325_cbf2_9ce4_u64);
    for f in &all {
        let rel = f
            .strip_prefix(&root)
            .unwrap_or(f)
            .to_string_lossy()
            .into_owned();
        let bytes = fs::read(f).unwrap_or_default();
        for part in [rel.as_bytes(), &(bytes.len() as u64).to_le_bytes(), &bytes] {
            a = fnv(part, a);
            b = fnv(part, b.rotate_left(1));
        }
    }
    println!("cargo:rustc-env=HINFGEN_BUILD_ID={a:016x}{b:016x}");
}
