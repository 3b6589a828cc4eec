//! The f32 controller and the C ABI on the shipped designs: the rounded loop each
//! `design.json` states (`figures.f32`) against an independent eigenvalue computation, the
//! rounding bound of an f32 crate's replay against the f32 loop itself, and the crates
//! built and run in f32 with their C replay.

use std::path::Path;
use std::process::Command;

use hinfgen::codegen::{self, StoredDesign};
use hinfgen::spec::Scalar;
use nalgebra::DMatrix;

use super::common::root;

const ROBOTS: [&str; 5] = [
    "bolt",
    "quadruped",
    "solo12",
    "three_link",
    "three_link_paper",
];

fn load(robot: &str) -> StoredDesign {
    let path = root().join("generated").join(robot).join("design.json");
    let text = std::fs::read_to_string(&path).expect("readable");
    StoredDesign::from_json(&path.display().to_string(), &text).expect("valid design.json")
}

fn dm(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn f32_of(m: &DMatrix<f64>) -> DMatrix<f64> {
    m.map(|x| f64::from(x as f32))
}

/// The sampled loop (r, x̂) of the stored matrices, the controller's rounded to f32 as an
/// f32 crate stores them, its spectral radius by nalgebra's own Schur decomposition (not
/// hinfgen's eigenvalue code).
fn rounded_radius(d: &StoredDesign) -> f64 {
    let s = &d.discrete;
    let k = f32_of(&dm(&s.K));
    let gamma = f32_of(&dm(&s.Gamma));
    let phi = if d.saturate && d.effort_limits.iter().any(Option::is_some) {
        f32_of(&dm(&s.Phi_e)) + f32_of(&dm(&s.Gamma_u)) * &k
    } else {
        f32_of(&dm(&s.Phi))
    };
    let (nr, n) = (s.plant_Phi.len(), s.Phi.len());
    let mut a = DMatrix::zeros(nr + n, nr + n);
    a.view_mut((0, 0), (nr, nr)).copy_from(&dm(&s.plant_Phi));
    a.view_mut((0, nr), (nr, n))
        .copy_from(&(dm(&s.plant_Gamma_u) * &k));
    a.view_mut((nr, 0), (n, nr))
        .copy_from(&(&gamma * dm(&s.plant_C)));
    a.view_mut((nr, nr), (n, n)).copy_from(&phi);
    a.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

#[test]
fn every_shipped_design_states_its_loop_rounded_to_f32() {
    for robot in ROBOTS {
        let d = load(robot);
        let r = d
            .figures
            .rounded_f32
            .as_ref()
            .unwrap_or_else(|| panic!("{robot}: design.json has no figures.f32"));
        assert!(r.holds, "{robot}: {}", r.finding);
        let independent = rounded_radius(&d);
        assert!(
            (r.spectral_radius - independent).abs() < 1e-10,
            "{robot}: stored {} vs nalgebra {independent}",
            r.spectral_radius
        );
        assert!(r.spectral_radius < 1.0);
        // Rounding costs far less than the loop's distance from the unit circle.
        assert!(
            r.radius_change.abs() < 1e-3 * (1.0 - d.figures.sampled.spectral_radius),
            "{robot}: {r:?}"
        );
        let norm = r.hinf_norm.expect("stable");
        assert!(norm <= d.figures.gamma * (1.0 + 1e-6), "{robot}: {norm}");
        assert!(r.largest_entry_change <= r.unit_roundoff);
    }
}

/// The bound an f32 crate's replay test checks holds for the f32 loop hinfgen computes (the
/// crate's own arithmetic, bit for bit), and it is not vacuous: somewhere the f32 torques
/// come within a few times the bound.
#[test]
fn the_rounding_bound_holds_and_is_tight_on_every_shipped_robot() {
    for robot in ROBOTS {
        let mut d = load(robot);
        d.scalar = Scalar::F32;
        let b = codegen::rounding::rounding_bound(&d, codegen::REPLAY_STEPS).expect("bound");
        assert_eq!(
            b.samples,
            codegen::REPLAY_STEPS,
            "{robot}: a torque nears a limit"
        );
        let f32_loop = hinfgen::codegen::reference::simulate(&d, 1.0, codegen::REPLAY_STEPS);
        let mut worst: f64 = 0.0;
        for (k, (got, want)) in f32_loop.tau.iter().zip(&b.tau_f64).enumerate() {
            for (j, (g, w)) in got.iter().zip(want).enumerate() {
                let off = (g - w).abs();
                let tol = b.tolerance[k][j];
                assert!(
                    off <= tol,
                    "{robot}: step {k} actuator {j}: {off:e} > {tol:e}"
                );
                worst = worst.max(off / tol);
            }
        }
        assert!(
            worst > 1e-2,
            "{robot}: the bound is loose: at most {worst:e} of it used"
        );
        // And f32 is really coarser than f64: the torques differ somewhere.
        assert!(worst > 0.0);
    }
}

/// Renders `robot`'s design in f32 into `dir` and runs its tests with the C ABI (the C
/// replay through `cc`).
fn f32_crate_passes(robot: &str, dir: &Path) {
    let mut d = load(robot);
    d.scalar = Scalar::F32;
    let files = codegen::crate_files(&d).expect("renders in f32");
    for (rel, text) in &files {
        let path = dir.join(rel);
        std::fs::create_dir_all(path.parent().expect("parent")).expect("mkdir");
        std::fs::write(&path, text).expect("write");
    }
    let out = Command::new(env!("CARGO"))
        .args(["test", "--quiet", "--features", "capi", "--manifest-path"])
        .arg(dir.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", root().join("target").join("f32-crates"))
        .env("RUSTFLAGS", "-D warnings")
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "{robot} in f32 with capi:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_three_link_arm_builds_and_replays_in_f32_through_c() {
    let dir = tempfile::tempdir().expect("tempdir");
    f32_crate_passes("three_link", dir.path());
}

/// The same for every shipped robot: five crate builds, so `.ci/run` runs it
/// (`cargo test --test integration f32_capi -- --ignored`).
#[test]
#[ignore = "builds five crates; .ci/run runs it"]
fn every_shipped_robot_builds_and_replays_in_f32_through_c() {
    for robot in ROBOTS {
        let dir = tempfile::tempdir().expect("tempdir");
        f32_crate_passes(robot, dir.path());
    }
}

/// `benches/controller_step.rs` times the quadruped's step in f32 from this file: it must be
/// what hinfgen emits for the shipped design in f32 (`HINFGEN_BLESS=1` rewrites it).
#[test]
fn the_benchmarks_f32_controller_is_fresh() {
    let path = root().join("benches/generated/quadruped_f32_controller.rs");
    let mut d = load("quadruped");
    d.scalar = Scalar::F32;
    let fresh = codegen::module(&d).expect("renders in f32");
    let stored = std::fs::read_to_string(&path).unwrap_or_default();
    if stored != fresh {
        if std::env::var_os("HINFGEN_BLESS").is_some() {
            std::fs::write(&path, &fresh).expect("write");
        } else {
            panic!(
                "benches/generated/quadruped_f32_controller.rs is stale; regenerate with \
                 HINFGEN_BLESS=1 cargo test --test integration the_benchmarks_f32_controller_is_fresh"
            );
        }
    }
}
