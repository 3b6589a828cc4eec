//! The shared robots from `hinfgen init` to a crate's figures (issue 27; not a test): for
//! each URDF of tests/fixtures/urdf/ the suite's `tune` and `published_robots` tests cover
//! only in part, `init` writes the spec (floating base for the legged ones), and the full
//! main job runs on it with no edit, its experiments included, as
//! `hinfgen init ROBOT.urdf [--base floating] --out ROBOT.toml && hinfgen ROBOT.urdf` does.
//! Prints per robot what `tune` chose and why it stopped, the wall time, γ, the slowest
//! pole and the push limit (on the floor for the legged robots), or why it does not design.
//!
//! `cargo bench --bench init_designs [-- ROBOT…]` (minutes per legged robot on 2 cores:
//! solo12 ~3 min, a1 ~8 min).

use std::path::Path;
use std::time::Instant;

use hinfgen::job::{MainJob, Silent};
use hinfgen::model::Base;

const ROBOTS: [(&str, Base); 6] = [
    ("double_pendulum", Base::Fixed),
    ("ur5_robot", Base::Fixed),
    ("talos_left_arm", Base::Fixed),
    ("bolt", Base::Floating),
    ("solo12", Base::Floating),
    ("a1", Base::Floating),
];

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let only: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let dir = tempfile::tempdir().expect("a temporary folder");
    for (robot, base) in ROBOTS {
        if !only.is_empty() && !only.iter().any(|o| o == robot) {
            continue;
        }
        let urdf = root.join(format!("tests/fixtures/urdf/{robot}.urdf"));
        let start = Instant::now();
        let loaded = hinfgen::urdf::load_file(&urdf).expect("the fixture loads");
        let text = match hinfgen::starter::starter_spec(&loaded, base) {
            Ok(t) => t,
            Err(e) => {
                println!("{robot}: init: {e}");
                continue;
            }
        };
        let spec = dir.path().join(format!("{robot}.toml"));
        std::fs::write(&spec, &text).expect("writes the spec");
        let inputs = match hinfgen::inputs::load(&urdf, Some(&spec)) {
            Ok(i) => i,
            Err(e) => {
                println!("{robot}: the init spec does not load: {e}");
                continue;
            }
        };
        match MainJob::new().run(&inputs, &Silent) {
            Ok(out) => {
                let secs = start.elapsed().as_secs_f64();
                let slowest = out
                    .design
                    .verification
                    .poles
                    .iter()
                    .map(|p| p.0)
                    .fold(f64::NEG_INFINITY, f64::max);
                let tuned = out.tuning.as_ref().map_or("as written".to_string(), |t| {
                    format!(
                        "α {} rad/s, K_r ≤ {}, L ≤ {} (limit {}; {} candidates)",
                        t.chosen.min_decay_rate,
                        t.chosen.max_gain_kr.map_or("∞".into(), |k| k.to_string()),
                        t.chosen.max_gain_l.map_or("∞".into(), |k| k.to_string()),
                        t.limit,
                        t.candidates.len()
                    )
                });
                let push = out
                    .simulated
                    .as_ref()
                    .and_then(|s| s.report.figures.push_limit_text(""))
                    .unwrap_or_else(|| "—".into());
                println!(
                    "{robot}: {secs:.0} s; tune {tuned}; γ {:.4}; slowest pole {slowest:.3} rad/s; \
                     gate holds {}; push recovered up to {push}",
                    out.design.gamma(),
                    out.gate.holds()
                );
            }
            Err(e) => println!(
                "{robot}: does not design ({:.0} s): {:?}",
                start.elapsed().as_secs_f64(),
                miette::Report::new(e)
            ),
        }
    }
}
