//! The default experiment set of every shipped robot with and without the certified early
//! stops (`hinfgen::simulate::certify`: the pushes and regions of attraction on the design's
//! loop, every model-error run on its scaled plant's own), in one run: the wall time and the
//! robot time of each, their ratio, the model-error runs' task time, and every figure compared. Verdicts, limits, peaks, settling times
//! and torques must be identical; contact extremes may differ by a relative 1e-4 (on the
//! safe side); the bench panics otherwise. Also the region of attraction over every
//! coordinate (`--all`) against the default set (the coordinates z weighs).
//!
//! `cargo bench --bench early_stop` (minutes: solo12's full set runs twice).

use std::path::Path;
use std::time::Instant;

use hinfgen::simulate::experiments::weighed_coordinates;
use hinfgen::simulate::{run_experiments, simulation_plant, Experiment, ExperimentOptions};
use serde_json::Value;

/// Every number of `a` and `b` compared: exact, except under a `contacts` or
/// `at_push_limit` key where a relative 1e-4 is allowed. Returns the paths that differ.
fn compare(a: &Value, b: &Value, path: &str, contact: bool, out: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, v) in x {
                if k == "timings" {
                    continue;
                }
                let c = contact || k == "contacts" || k == "at_push_limit";
                compare(v, &y[k], &format!("{path}.{k}"), c, out);
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            if x.len() != y.len() {
                out.push(format!("{path}: {} vs {} entries", x.len(), y.len()));
            }
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                compare(u, v, &format!("{path}[{i}]"), contact, out);
            }
        }
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            let close = contact && (x - y).abs() <= 1e-4 * x.abs().max(1e-3);
            if x != y && !close {
                out.push(format!("{path}: {x} vs {y}"));
            }
        }
        _ if a != b => out.push(format!("{path}: {a} vs {b}")),
        _ => {}
    }
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    println!(
        "robot              full wall  robot s   early wall  robot s   ratio (wall)   figures"
    );
    for robot in [
        "quadruped",
        "three_link",
        "three_link_paper",
        "bolt",
        "solo12",
    ] {
        let inputs = hinfgen::inputs::load(&root.join(format!("robots/{robot}.urdf")), None)
            .expect("robot loads");
        let design =
            hinfgen::config::load_design(&root.join("generated").join(robot).join("design.json"))
                .expect("design.json");
        let plant = simulation_plant(&inputs.urdf.model, &inputs.spec, &design).expect("plant");
        let weighed = weighed_coordinates(&inputs.spec.spec, &inputs.urdf.model);
        let run = |early_stop: bool, roa_only: Option<Vec<usize>>| {
            let opts = ExperimentOptions {
                early_stop,
                roa_only,
                ..ExperimentOptions::default()
            };
            let t = Instant::now();
            let r = run_experiments(&plant, &design, Experiment::All, &opts, &|_, _| {})
                .expect("experiments run");
            (t.elapsed().as_secs_f64(), r)
        };
        let (full_s, full) = run(false, weighed.clone());
        let (early_s, early) = run(true, weighed.clone());
        let (a, b) = (
            serde_json::to_value(&full.figures).expect("json"),
            serde_json::to_value(&early.figures).expect("json"),
        );
        let mut diff = Vec::new();
        compare(&a, &b, "", false, &mut diff);
        println!(
            "{robot:<18} {full_s:>8.2} s {:>8.0}   {early_s:>8.2} s {:>8.0}   {:>8.2}×       {}",
            full.timings.robot_s,
            early.timings.robot_s,
            full_s / early_s,
            if diff.is_empty() {
                "the same".to_string()
            } else {
                format!("{} differ", diff.len())
            }
        );
        println!(
            "  model error: {:.2} s of task time full, {:.2} s early-stopped",
            full.timings.model_s, early.timings.model_s
        );
        assert!(diff.is_empty(), "{robot}: {diff:#?}");
        // the region of attraction: every coordinate against the default set
        let roa = |only: Option<Vec<usize>>| {
            let opts = ExperimentOptions {
                roa_only: only,
                ..ExperimentOptions::default()
            };
            let t = Instant::now();
            let r =
                run_experiments(&plant, &design, Experiment::Roa, &opts, &|_, _| {}).expect("runs");
            (
                t.elapsed().as_secs_f64(),
                r.figures.roa.map_or(0, |v| v.len()),
            )
        };
        let (all_s, all_n) = roa(None);
        let (def_s, def_n) = roa(weighed);
        println!(
            "  region of attraction: {all_n} rows in {all_s:.2} s (--all), {def_n} in {def_s:.2} s (what z weighs)"
        );
    }
}
