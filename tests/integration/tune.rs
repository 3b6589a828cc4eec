//! Issue 27: `[synthesis] tune = "auto"` picks the decay rate and gain bounds the spec
//! leaves out, keeps those it writes, and every candidate it reports was designed,
//! verified and gated; the choice is checked here against the design it produced.

use std::path::Path;

use hinfgen::job::{MainJob, Silent};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The three-link arm's shipped spec with its `[synthesis]` replaced by `synthesis`.
fn arm_with(synthesis: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let text = std::fs::read_to_string(format!("{ROOT}/robots/three_link.toml")).unwrap();
    let start = text.find("[synthesis]").unwrap();
    let end = text[start..]
        .find("\n[loads]")
        .map_or(text.len(), |e| start + e);
    let spec = format!("{}{synthesis}\n{}", &text[..start], &text[end..]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("three_link.toml");
    std::fs::write(&path, spec).unwrap();
    (dir, path)
}

/// max Re λ of the design's verified closed loop (the design's own poles, not the tuner's
/// record).
fn slowest_pole(out: &hinfgen::job::JobOutput) -> f64 {
    out.design
        .verification
        .poles
        .iter()
        .map(|p| p.0)
        .fold(f64::NEG_INFINITY, f64::max)
}

fn run(spec: &Path) -> hinfgen::job::JobOutput {
    let inputs = hinfgen::inputs::load(
        Path::new(&format!("{ROOT}/robots/three_link.urdf")),
        Some(spec),
    )
    .unwrap();
    MainJob::new()
        .simulate(false)
        .run(&inputs, &Silent)
        .unwrap_or_else(|e| panic!("{e:?}"))
}

#[test]
fn auto_picks_a_decay_rate_the_design_meets_and_reports_every_candidate() {
    let (_dir, spec) = arm_with("[synthesis]\ntune = \"auto\"\n");
    let out = run(&spec);
    let t = out.tuning.as_ref().expect("tuned");
    let alpha = t.chosen.min_decay_rate;
    assert!(alpha >= hinfgen::job::tune::ALPHA_FLOOR, "{t:?}");
    assert!(alpha <= hinfgen::job::tune::ALPHA_CAP, "{t:?}");
    // the design is the chosen candidate's: its poles meet α, its bounds hold (checked
    // from the gains, not from the tuner's record)
    let slowest = slowest_pole(&out);
    assert!(
        slowest <= -alpha * (1.0 - 1e-6),
        "slowest pole {slowest}, α {alpha}"
    );
    let kr = out.design.gains.k_r.clone().singular_values()[0];
    let l = out.design.gains.l.clone().singular_values()[0];
    assert!(
        kr <= t.chosen.max_gain_kr.unwrap() * (1.0 + 1e-9),
        "‖K_r‖ {kr}"
    );
    assert!(l <= t.chosen.max_gain_l.unwrap() * (1.0 + 1e-9), "‖L‖ {l}");
    assert!(out.gate.holds());
    let chosen = t
        .candidates
        .iter()
        .find(|c| c.knobs == t.chosen)
        .expect("the choice is a candidate");
    assert_eq!(chosen.verdict, "holds");
    assert!((chosen.gamma.unwrap() - out.design.gamma()).abs() <= 1e-12 * out.design.gamma());
    // every faster candidate that held was not taken for a stated reason
    assert!(
        ["decay_cap", "gain_bounds", "sample_rate", "gate", "gamma"].contains(&t.limit.as_str()),
        "{}",
        t.limit
    );
    // the record reaches design.json and reads back
    let text = out.artifact.to_json().unwrap();
    let back = hinfgen::codegen::StoredDesign::from_json("design.json", &text).unwrap();
    assert_eq!(back.tuning.as_ref(), Some(t));
}

#[test]
fn values_the_spec_writes_are_kept() {
    let (_dir, spec) = arm_with(
        "[synthesis]\ntune = \"auto\"\nmin_decay_rate = 1.0\nmax_gain_kr = 5000.0\nmax_gain_l = 50.0\n",
    );
    let out = run(&spec);
    let t = out.tuning.as_ref().expect("tuned");
    assert_eq!(t.chosen.min_decay_rate, 1.0);
    assert_eq!(t.chosen.max_gain_kr, Some(5000.0));
    assert_eq!(t.chosen.max_gain_l, Some(50.0));
    assert_eq!(t.limit, "fixed");
    assert_eq!(t.candidates.len(), 1, "{t:?}");
    // the same design as without tune
    let (_d2, plain) =
        arm_with("[synthesis]\nmin_decay_rate = 1.0\nmax_gain_kr = 5000.0\nmax_gain_l = 50.0\n");
    let untuned = run(&plain);
    assert!(untuned.tuning.is_none());
    assert_eq!(untuned.design.gains.k_r, out.design.gains.k_r);
}

/// Issue 27: the fixed-base arms of tests/fixtures/urdf/ design from the spec `init`
/// writes, with no edit and no override: the tuned design holds the nonlinear arm and
/// meets the decay rate it chose. ur5 (35 s); the double pendulum (3 s), whose joint
/// torque on a 0.27 kg link (‖D₁‖ = 1250) the solver meets rescaled, and whose upright
/// posture holds nothing, so its load unit is checked against gravity's stiffness.
/// (talos_left_arm takes a minute and the legged robots several: README, "Your own robot".)
#[test]
#[ignore = "ur5's tuner (five designs, over half a minute); .ci/run runs it"]
fn init_specs_of_the_arms_design_as_written() {
    for robot in ["double_pendulum", "ur5_robot"] {
        let urdf = format!("{ROOT}/tests/fixtures/urdf/{robot}.urdf");
        let loaded = hinfgen::urdf::load_file(Path::new(&urdf)).unwrap();
        let text = hinfgen::starter::starter_spec(&loaded, hinfgen::model::Base::Fixed).unwrap();
        assert!(text.contains("tune = \"auto\""), "{robot}");
        let dir = tempfile::tempdir().unwrap();
        let spec = dir.path().join(format!("{robot}.toml"));
        std::fs::write(&spec, &text).unwrap();
        let inputs = hinfgen::inputs::load(Path::new(&urdf), Some(&spec)).unwrap();
        let out = MainJob::new()
            .simulate(false)
            .run(&inputs, &Silent)
            .unwrap_or_else(|e| panic!("{robot}: {e:?}"));
        let t = out.tuning.as_ref().expect("tuned");
        assert!(out.gate.holds(), "{robot}");
        let slowest = slowest_pole(&out);
        assert!(
            t.chosen.min_decay_rate >= hinfgen::job::tune::ALPHA_FLOOR
                && slowest <= -t.chosen.min_decay_rate * (1.0 - 1e-6),
            "{robot}: α {} slowest {slowest}",
            t.chosen.min_decay_rate
        );
        assert!(
            out.artifact.figures.sampled.hinf_norm <= out.design.gamma() * (1.0 + 1e-6),
            "{robot}: the sampled loop meets γ"
        );
    }
}
