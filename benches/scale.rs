//! Scaling of loading and checking with the number of links (not a test; issue 13):
//! what `hinfgen check` does — read and validate the URDF, check the spec, build the
//! plant at q₀, h(q₀), J(q₀) and its rank — for serial chains and wide trees of 100 to
//! 10 000 links, with and without a pin on the chain's last link. Prints ms per run and
//! the ms per link, which stays about flat when the work is linear.
//!
//! `cargo bench --bench scale` runs it; `cargo bench --bench scale -- --write DIR` instead
//! writes the URDFs and specs (and a ~50 MB padded chain) to DIR, for measuring the
//! binary: `/usr/bin/time -v hinfgen check DIR/chain_1000.urdf --spec DIR/chain.toml`.

use std::path::Path;
use std::time::Instant;

use hinfgen::dynamics::ConstrainedPlant;
use hinfgen::dynamics::RobotPlant;
use hinfgen::linearize::decompose::constraint_rank;
use nalgebra::DVector;

#[allow(dead_code)]
#[path = "../tests/support/scale_urdf.rs"]
mod scale_urdf;
use scale_urdf::{chain_urdf, spec_toml, wide_tree_urdf};

const SIZES: [usize; 5] = [100, 300, 1000, 3000, 10_000];

fn load_and_check(urdf: &Path, spec: &Path) -> usize {
    let inputs = hinfgen::inputs::load(urdf, Some(spec)).expect("inputs");
    let q0 = DVector::from_vec(inputs.spec.q0.clone());
    let plant = RobotPlant::new(&inputs.urdf.model, &inputs.spec, &q0).expect("plant");
    let _ = plant.constraint(&q0);
    let j = plant.constraint_jacobian(&q0);
    constraint_rank(&j, inputs.spec.spec.linearization.rank_tolerance)
}

fn write_all(dir: &Path) {
    std::fs::create_dir_all(dir).expect("dir");
    std::fs::write(dir.join("chain.toml"), spec_toml(None)).expect("spec");
    for n in SIZES {
        std::fs::write(dir.join(format!("chain_{n}.urdf")), chain_urdf(n, 0)).expect("urdf");
        std::fs::write(dir.join(format!("tree_{n}.urdf")), wide_tree_urdf(n)).expect("urdf");
        let pin = format!("l{}", n - 1);
        std::fs::write(
            dir.join(format!("chain_{n}_pin.toml")),
            spec_toml(Some(&pin)),
        )
        .expect("spec");
    }
    // 10 000 links with 78 <visual> boxes each: about 53 MB
    std::fs::write(dir.join("chain_10000_50mb.urdf"), chain_urdf(10_000, 78)).expect("urdf");
    println!("wrote the URDFs and specs to {}", dir.display());
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--write") {
        let dir = args.get(i + 1).expect("--write DIR");
        write_all(Path::new(dir));
        return;
    }
    let dir = tempfile::tempdir().expect("tempdir");
    let spec = dir.path().join("robot.toml");
    let urdf = dir.path().join("robot.urdf");
    println!(
        "{:<24} {:>10} {:>12} {:>12}",
        "robot", "URDF (kB)", "ms", "µs per link"
    );
    for n in SIZES {
        let cases = [
            ("chain", chain_urdf(n, 0), spec_toml(None)),
            (
                "chain, tip pinned",
                chain_urdf(n, 0),
                spec_toml(Some(&format!("l{}", n - 1))),
            ),
            ("wide tree", wide_tree_urdf(n), spec_toml(None)),
        ];
        for (what, text, spec_text) in cases {
            std::fs::write(&urdf, &text).expect("urdf");
            std::fs::write(&spec, &spec_text).expect("spec");
            let runs = (3000 / n).clamp(1, 10);
            let mut best = f64::INFINITY;
            for _ in 0..runs {
                let t = Instant::now();
                std::hint::black_box(load_and_check(&urdf, &spec));
                best = best.min(t.elapsed().as_secs_f64() * 1e3);
            }
            println!(
                "{:<24} {:>10} {:>12.1} {:>12.1}",
                format!("{what} {n}"),
                text.len() / 1000,
                best,
                best * 1e3 / n as f64
            );
        }
    }
}
