//! Loading and checking scale with the number of links (issue 13: `hinfgen check` was
//! cubic — a 1000-link chain took 22 s, 10 000 links did not finish). A 3000-link chain
//! and a wide tree go through the binary's `check`; the peak heap of loading and checking
//! grows linearly (counted by this test's allocator: structural, not a timing).

use std::alloc::{GlobalAlloc, Layout, System};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

use hinfgen::dynamics::ConstrainedPlant;
use hinfgen::dynamics::RobotPlant;
use hinfgen::linearize::decompose::constraint_rank;
use nalgebra::DVector;

#[path = "support/scale_urdf.rs"]
mod scale_urdf;
use scale_urdf::{chain_urdf, spec_toml, wide_tree_urdf};

/// The system allocator, counting the bytes live and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(bytes: usize) {
    let now = LIVE.fetch_add(bytes, Ordering::Relaxed) + bytes;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

// SAFETY: every call is forwarded to `System` with the same arguments.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
            grew(new_size);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The tests of this file run one at a time, so that no other test allocates while a
/// peak is measured.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn write(
    dir: &std::path::Path,
    urdf: &str,
    spec: &str,
) -> (std::path::PathBuf, std::path::PathBuf) {
    let (u, s) = (dir.join("robot.urdf"), dir.join("robot.toml"));
    std::fs::write(&u, urdf).unwrap();
    std::fs::write(&s, spec).unwrap();
    (u, s)
}

/// What `check` computes (main.rs): the inputs, the plant at q₀, h(q₀), J(q₀) and its
/// rank. Returns the rank.
fn load_and_check(urdf: &std::path::Path, spec: &std::path::Path) -> usize {
    let inputs = hinfgen::inputs::load(urdf, Some(spec)).unwrap();
    let model = &inputs.urdf.model;
    let q0 = DVector::from_vec(inputs.spec.q0.clone());
    let plant = RobotPlant::new(model, &inputs.spec, &q0).unwrap();
    assert!(plant.constraint(&q0).norm() < 1e-9);
    let j = plant.constraint_jacobian(&q0);
    constraint_rank(&j, inputs.spec.spec.linearization.rank_tolerance)
}

/// Peak live heap bytes of `load_and_check` over what was live before it.
fn peak_of(urdf: &std::path::Path, spec: &std::path::Path) -> (usize, usize) {
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let rank = load_and_check(urdf, spec);
    (PEAK.load(Ordering::Relaxed) - base, rank)
}

/// Four times the links, at most about four times the peak heap (it was n²: the 2nv × 2nv
/// bases of the full decomposition and the nv × nv mass-matrix buffer), with and without
/// a constraint on the last link; and a small multiple of the file size.
#[test]
fn peak_heap_of_load_and_check_is_linear_in_links() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    for pin in [false, true] {
        let mut peaks = Vec::new();
        for n in [1000, 4000] {
            let urdf = chain_urdf(n, 0);
            let last = format!("l{}", n - 1);
            let (u, s) = write(dir.path(), &urdf, &spec_toml(pin.then_some(last.as_str())));
            let (peak, rank) = peak_of(&u, &s);
            assert_eq!(rank, if pin { 3 } else { 0 });
            // about 13 bytes per byte of URDF (urdf-rs over the whole text made it 55)
            assert!(
                peak < 30 * urdf.len(),
                "{n} links, pin {pin}: peak {peak} B for {} B of URDF",
                urdf.len()
            );
            peaks.push(peak);
        }
        let ratio = peaks[1] as f64 / peaks[0] as f64;
        println!("pin {pin}: peak heap {peaks:?} B for 1000 and 4000 links (×{ratio:.2})");
        assert!(
            ratio < 5.0,
            "pin {pin}: peak heap {peaks:?} B for 1000 and 4000 links (×{ratio:.2})"
        );
    }
}

fn check(urdf: &std::path::Path, spec: &std::path::Path) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_hinfgen"))
        .arg("check")
        .arg(urdf)
        .arg("--spec")
        .arg(spec)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// `hinfgen check` on a 3000-link chain (a pin on its last link) and a 3000-link wide tree.
#[test]
fn check_of_3000_links_finishes() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let (u, s) = write(dir.path(), &chain_urdf(3000, 0), &spec_toml(Some("l2999")));
    let text = check(&u, &s);
    assert!(
        text.contains("3001 links, 3000 movable joints, 0 fixed joints, 3000 degrees of freedom"),
        "{text}"
    );
    assert!(
        text.contains("3 constraint rows (tip.x, tip.y, tip.z), rank 3"),
        "{text}"
    );
    let (u, s) = write(dir.path(), &wide_tree_urdf(3000), &spec_toml(None));
    let text = check(&u, &s);
    assert!(text.contains("3001 links, 3000 movable joints"), "{text}");
    assert!(text.contains("0 constraint rows (), rank 0"), "{text}");
}
