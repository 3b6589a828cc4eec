//! The design report for every robot in `robots/`: numbers against the design JSON, SVGs
//! parsed and their data series counted, byte-identical reruns.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use hinfgen::design::{design, Design, DesignError, DesignOptions};
use hinfgen::inputs::{self, Inputs};
use hinfgen::report::{self, ReportOptions, RESPONSE_SAMPLES};
use serde_json::Value;

fn robots() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
    let mut urdfs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "urdf"))
        .collect();
    urdfs.sort();
    urdfs
}

/// Robots whose design is expected to fail, with a fragment of the expected diagnosis.
/// Empty: every shipped robot synthesizes. A robot that fails and is not listed here fails
/// the test.
const EXPECTED_FAILURES: &[(&str, &str)] = &[];

fn design_of(urdf: &Path) -> (Inputs, Result<Design, DesignError>) {
    let inputs = inputs::load(urdf, None).expect("the shipped robots load");
    let opts = DesignOptions::from_spec(&inputs.spec);
    let d = design(&inputs.urdf.model, &inputs.spec, &opts, |_, _| {});
    (inputs, d)
}

fn tempdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hinfgen-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Rows of the first Markdown table after the line `heading` (header row included,
/// separator row dropped), cells trimmed.
fn table(md: &str, heading: &str) -> Vec<Vec<String>> {
    let mut lines = md.lines().skip_while(|l| l.trim() != heading);
    assert!(
        lines.next().is_some(),
        "heading `{heading}` not in the report"
    );
    lines
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .filter(|l| !l.starts_with("| ---"))
        .map(|l| {
            l.trim()
                .trim_start_matches('|')
                .trim_end_matches('|')
                .split(" | ")
                .map(|c| c.trim().replace("\\|", "|"))
                .collect()
        })
        .collect()
}

fn kv(md: &str, heading: &str) -> BTreeMap<String, String> {
    table(md, heading)
        .into_iter()
        .skip(1)
        .map(|r| (r[0].clone(), r[1].clone()))
        .collect()
}

fn f(s: &str) -> f64 {
    s.parse()
        .unwrap_or_else(|_| panic!("`{s}` is not a number"))
}

/// Six significant digits, printed: relative 5e-6 (plus round-off floored to 0).
fn close(report: f64, json: f64, scale: f64, what: &str) {
    if json.is_nan() {
        assert!(report.is_nan(), "{what}: {report} vs NaN");
        return;
    }
    let tol = 5.1e-6 * json.abs() + 1e-12 * scale;
    assert!(
        (report - json).abs() <= tol,
        "{what}: report {report} vs JSON {json}"
    );
}

fn json_matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}

fn check_matrix(md: &str, title: &str, json: &Value) {
    let want = json_matrix(json);
    let t = table(md, &format!("#### {title}"));
    let body = &t[1..];
    assert_eq!(body.len(), want.len(), "{title}: rows");
    let scale = want.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    for (i, (row, wrow)) in body.iter().zip(&want).enumerate() {
        assert_eq!(row.len() - 1, wrow.len(), "{title}: columns of row {i}");
        for (j, (c, w)) in row[1..].iter().zip(wrow).enumerate() {
            close(f(c), *w, scale, &format!("{title}[{i}][{j}]"));
        }
    }
}

fn color(c: (u8, u8, u8)) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// Number of vertices of each `<polyline>`.
fn polylines(doc: &roxmltree::Document) -> Vec<usize> {
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .map(|n| {
            n.attribute("points")
                .unwrap_or("")
                .split_whitespace()
                .count()
        })
        .collect()
}

fn count(doc: &roxmltree::Document, tag: &str, attr: &str, value: &str) -> usize {
    doc.descendants()
        .filter(|n| n.has_tag_name(tag) && n.attribute(attr) == Some(value))
        .count()
}

fn check_report(robot: &str, d: &Design, inputs: &Inputs, dir: &Path) {
    let files = report::write_report(d, inputs, dir).expect("report written");
    assert_eq!(files.report, dir.join("REPORT.md"));
    assert_eq!(files.plots.len(), 5);
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
    let md = std::fs::read_to_string(&files.report).unwrap();
    let j = serde_json::to_value(d.to_json()).unwrap();

    // Summary against the JSON.
    let s = kv(&md, "## Summary");
    let g = j["gamma"].as_f64().unwrap();
    close(f(&s["γ (guaranteed bound on ‖T_wz‖∞)"]), g, 0.0, "gamma");
    close(f(&s["ε"]), j["epsilon"].as_f64().unwrap(), 0.0, "epsilon");
    close(
        f(&s["κ = ε/(1+ε)"]),
        j["kappa"].as_f64().unwrap(),
        0.0,
        "kappa",
    );
    assert_eq!(s["solver status"], j["status"].as_str().unwrap());
    close(
        f(&s["‖T_wz‖∞ (verified)"]),
        j["hinf_norm"].as_f64().unwrap(),
        0.0,
        "hinf",
    );
    close(
        f(&s["peak frequency (rad/s)"]),
        j["peak_frequency"].as_f64().unwrap_or(f64::NAN),
        0.0,
        "peak",
    );
    close(
        f(&s["‖z‖₂/‖w‖₂ for w = e^(−t)"]),
        j["l2_ratio_exp"].as_f64().unwrap(),
        0.0,
        "l2 ratio",
    );
    close(
        f(&s["fastest |λ| (rad/s)"]),
        j["fastest_pole"].as_f64().unwrap(),
        0.0,
        "fastest",
    );
    close(
        f(&s["‖K_r‖₂"]),
        j["gain_norms"]["K_r"].as_f64().unwrap(),
        0.0,
        "‖K_r‖",
    );
    close(
        f(&s["‖L‖₂"]),
        j["gain_norms"]["L"].as_f64().unwrap(),
        0.0,
        "‖L‖",
    );
    let rho = j["rho_residual"].as_f64().unwrap();
    close(f(&s["‖A_ρ + B K_ρ‖₂"]), rho, 0.0, "rho residual");

    // Model.
    let m = kv(&md, "## Model");
    assert_eq!(m["active states n_r = dim null(G)"], j["n_r"].to_string());
    assert!(m["static states n_ρ"].starts_with(&format!("{} (", j["n_rho"])));
    let removed = j["removed"].as_array().unwrap();
    let bullets = md
        .split("### Reduced directions")
        .nth(1)
        .unwrap()
        .split("\n#")
        .next()
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("- "))
        .count();
    assert!(bullets >= removed.len(), "{robot}: removed directions");
    for r in removed {
        assert!(md.contains(r.as_str().unwrap()), "{robot}: {r}");
    }

    // Gains.
    check_matrix(&md, "K_r", &j["K_r"]);
    check_matrix(&md, "K_ρ", &j["K_rho"]);
    check_matrix(&md, "L", &j["L"]);

    // Poles, in the verification's order.
    let poles = table(&md, "## Closed-loop poles");
    let jp = json_matrix(&j["poles"]);
    assert_eq!(poles.len() - 1, jp.len());
    let scale = jp.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    for (row, p) in poles[1..].iter().zip(&jp) {
        close(f(&row[1]), p[0], scale, "Re λ");
        close(f(&row[2]), p[1], scale, "Im λ");
    }

    // Checks: every row passes for a verified design (warn only for the drift of u0 = 0).
    for row in &table(&md, "## Checks")[1..] {
        assert!(row[1] != "FAIL", "{robot}: check failed: {row:?}");
    }
    // The PBH rows state the tolerance the linearization decided with, and their margin
    // is the printed value over it, recomputed here with nalgebra's SVD of the PBH matrix
    // of (A_r, B) at each unstable eigenvalue.
    let tol = hinfgen::linearize::pipeline::pbh_rank_tolerance(d.linearization.method);
    let checks = table(&md, "## Checks");
    let stab = checks
        .iter()
        .find(|r| r[0].contains("stabilizable"))
        .expect("a stabilizability row");
    assert_eq!(
        stab[3],
        format!("> {}", hinfgen::present::num(tol)),
        "{robot}"
    );
    let m = &d.linearization.model;
    let (nr, nu) = (m.n_r(), m.n_u());
    let eig = m.a_r.clone().complex_eigenvalues();
    let mut worst = f64::INFINITY;
    for lam in eig.iter().filter(|l| l.re >= 0.0) {
        let mut pbh = nalgebra::DMatrix::<nalgebra::Complex<f64>>::zeros(nr, nr + nu);
        for i in 0..nr {
            for j in 0..nr {
                pbh[(i, j)] = nalgebra::Complex::new(m.a_r[(i, j)], 0.0);
            }
            pbh[(i, i)] -= lam;
            for j in 0..nu {
                pbh[(i, nr + j)] = nalgebra::Complex::new(m.b[(i, j)], 0.0);
            }
        }
        let sv = pbh.singular_values();
        worst = worst.min(sv.min() / sv.max());
    }
    if worst.is_finite() {
        close(f(&stab[2]), worst, worst, "PBH σ_min/σ₁ of (A_r, B)");
    }

    // Solver statistics and trials.
    let sol = kv(&md, "## Solver");
    assert_eq!(sol["solves"], j["solves"].to_string());
    let statuses: BTreeMap<String, u64> = table(&md, "### Statuses")[1..]
        .iter()
        .map(|r| (r[0].clone(), r[1].parse().unwrap()))
        .collect();
    let js: BTreeMap<String, u64> = j["statuses"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| (k.clone(), v.as_u64().unwrap()))
        .collect();
    assert_eq!(statuses, js);
    let trials = table(&md, "### Trials");
    let jt = json_matrix(&j["trials"]);
    assert_eq!(trials.len() - 1, jt.len());
    for (row, t) in trials[1..].iter().zip(&jt) {
        close(f(&row[1]), t[0], 0.0, "trial ε");
        if t[1].is_nan() {
            assert_eq!(row[4], "—");
        } else {
            close(f(&row[4]), t[1], 0.0, "trial γ");
        }
    }
    assert!(sol.contains_key("search ms") && sol.contains_key("per-solve ms (mean)"));

    // Inputs' hash.
    let urdf_text = std::fs::read_to_string(inputs.urdf.name()).unwrap();
    let spec_text = std::fs::read_to_string(&inputs.spec_path).unwrap();
    // SHA-256 computed here from the files on disk; "both" is the crate's inputs hash.
    use sha2::{Digest, Sha256};
    let hex = |d: &[u8]| d.iter().map(|b| format!("{b:02x}")).collect::<String>();
    let hashes = table(&md, "## Inputs");
    assert_eq!(
        hashes[1][3],
        format!("`{}`", hex(&Sha256::digest(urdf_text.as_bytes())))
    );
    assert_eq!(
        hashes[2][3],
        format!("`{}`", hex(&Sha256::digest(spec_text.as_bytes())))
    );
    let mut both = Sha256::new();
    both.update(b"hinfgen-inputs-v1\0");
    both.update((urdf_text.len() as u64).to_le_bytes());
    both.update(urdf_text.as_bytes());
    both.update((spec_text.len() as u64).to_le_bytes());
    both.update(spec_text.as_bytes());
    assert_eq!(hashes[3][3], format!("`{}`", hex(&both.finalize())));

    // SVGs: parse, count the data series.
    let n_z = j["closed_loop"]["C"].as_array().unwrap().len();
    let n_w = j["closed_loop"]["B"][0].as_array().unwrap().len();
    let svg = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
    for name in ["response.svg", "response_log.svg"] {
        let text = svg(name);
        let doc = roxmltree::Document::parse(&text).expect("SVG parses");
        let series = polylines(&doc)
            .into_iter()
            .filter(|n| *n == RESPONSE_SAMPLES)
            .count();
        assert_eq!(series, n_z + 1, "{robot} {name}: z series and w");
        assert!(doc.descendants().any(|n| n.has_tag_name("text")));
    }
    let text = svg("sigma.svg");
    let doc = roxmltree::Document::parse(&text).unwrap();
    let plots = md
        .lines()
        .find(|l| l.starts_with("Singular values of T_wz"))
        .unwrap();
    let n_omega: usize = plots
        .split(" frequencies")
        .next()
        .unwrap()
        .rsplit(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(n_omega >= report::SIGMA_SAMPLES);
    let lens = polylines(&doc);
    assert_eq!(
        lens.iter().filter(|n| **n == n_omega).count(),
        n_z.min(n_w),
        "{robot} sigma.svg: singular value series"
    );
    for c in [report::GAMMA, report::NORM] {
        let lines: Vec<usize> = doc
            .descendants()
            .filter(|n| n.has_tag_name("polyline") && n.attribute("stroke") == Some(&color(c)))
            .map(|n| n.attribute("points").unwrap().split_whitespace().count())
            .collect();
        assert_eq!(lines, vec![2], "{robot} sigma.svg: the γ and norm lines");
    }
    let text = svg("gamma_epsilon.svg");
    let doc = roxmltree::Document::parse(&text).unwrap();
    let accepted = jt.iter().filter(|t| !t[1].is_nan()).count();
    let circles = doc
        .descendants()
        .filter(|n| {
            n.has_tag_name("circle")
                && n.attribute("stroke") == Some(&color(report::ACCEPTED))
                && n.attribute("r") == Some("3")
        })
        .count();
    assert_eq!(
        circles, accepted,
        "{robot} gamma_epsilon.svg: accepted trials"
    );
    assert!(polylines(&doc).contains(&accepted));
    assert_eq!(
        count(&doc, "polygon", "fill", &color(report::REJECTED)),
        jt.len() - accepted,
        "{robot} gamma_epsilon.svg: trials without γ"
    );
    assert_eq!(count(&doc, "circle", "fill", &color(report::GAMMA)), 1);
    let text = svg("poles.svg");
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert_eq!(
        count(&doc, "line", "stroke", &color(report::POLE)),
        2 * jp.len(),
        "{robot} poles.svg: one × (two lines) per pole"
    );
    let slow = md
        .split("the second panel shows the ")
        .nth(1)
        .map(|rest| rest.split(' ').next().unwrap().parse::<usize>().unwrap());
    let mut mags: Vec<f64> = jp.iter().map(|p| p[0].hypot(p[1])).collect();
    mags.sort_by(f64::total_cmp);
    let gap = mags.windows(2).map(|w| w[1] / w[0]).fold(0.0, f64::max);
    assert_eq!(
        slow.is_some(),
        gap >= report::ZOOM_FACTOR,
        "{robot}: slow-pole panel"
    );
    assert_eq!(
        count(&doc, "line", "stroke", &color(report::SLOW_POLE)),
        2 * slow.unwrap_or(0),
        "{robot} poles.svg: slow-pole panel"
    );
}

#[test]
fn every_robot_gets_a_report() {
    let made = reports_of(false);
    for r in ["three_link_paper", "three_link", "quadruped"] {
        assert!(made.iter().any(|m| m == r), "no report for {r}");
    }
}

/// [`every_robot_gets_a_report`] for [`super::common::HEAVY_ROBOTS`].
#[test]
#[ignore = "a minute of solves (solo12, bolt); .ci/run runs it"]
fn every_heavy_robot_gets_a_report() {
    let made = reports_of(true);
    for r in super::common::HEAVY_ROBOTS {
        assert!(made.iter().any(|m| m == r), "no report for {r}");
    }
}

/// Designs and reports every robot of robots/ that is (or is not) heavy; the robots reported.
fn reports_of(heavy: bool) -> Vec<String> {
    let urdfs: Vec<PathBuf> = robots()
        .into_iter()
        .filter(|u| super::common::is_heavy(&u.file_stem().unwrap().to_string_lossy()) == heavy)
        .collect();
    assert!(urdfs.len() >= 2, "robots/: {urdfs:?}");
    let mut made = Vec::new();
    for urdf in &urdfs {
        let robot = urdf.file_stem().unwrap().to_string_lossy().into_owned();
        // the process's one design of each shipped robot (shared with codegen_generated)
        let (inputs, d) = super::common::shipped_design(urdf);
        let expected = EXPECTED_FAILURES.iter().find(|(r, _)| *r == robot);
        match (d, expected) {
            (Ok(d), None) => {
                let dir = tempdir(&robot);
                check_report(&robot, d, inputs, &dir);
                // A second run over the first gives the same bytes.
                let before: Vec<Vec<u8>> = report::FILES
                    .iter()
                    .map(|f| std::fs::read(dir.join(f)).unwrap())
                    .collect();
                report::write_report(d, inputs, &dir).unwrap();
                for (f, b) in report::FILES.iter().zip(&before) {
                    assert_eq!(
                        &std::fs::read(dir.join(f)).unwrap(),
                        b,
                        "{robot}: {f} changed"
                    );
                }
                let _ = std::fs::remove_dir_all(&dir);
                made.push(robot);
            }
            (Ok(_), Some((_, why))) => {
                panic!(
                    "{robot} was expected to fail ({why}) but designed: update EXPECTED_FAILURES"
                )
            }
            (Err(text), Some((_, why))) => {
                assert!(
                    text.contains(why),
                    "{robot}: expected `{why}`, got `{text}`"
                );
            }
            (Err(e), None) => panic!("{robot}: the design failed: {e}"),
        }
    }
    made
}

#[test]
fn a_fresh_design_gives_an_identical_report_without_timings() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/three_link_paper.urdf");
    let opts = ReportOptions {
        timings: false,
        ..Default::default()
    };
    let mut runs = Vec::new();
    for _ in 0..2 {
        let (inputs, d) = design_of(&urdf);
        runs.push(report::render(&d.unwrap(), &inputs, &opts).unwrap().files);
    }
    assert_eq!(runs[0].len(), report::FILES.len());
    for ((n0, c0), (n1, c1)) in runs[0].iter().zip(&runs[1]) {
        assert_eq!(n0, n1);
        assert!(
            c0 == c1,
            "{n0} differs between two designs of the same inputs"
        );
    }
    let md = &runs[0][0].1;
    assert!(md.contains("left out (deterministic report)"));
    assert!(!md.contains("search ms"));
}

#[test]
fn discrete_poles_are_drawn_and_tabled() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/three_link.urdf");
    let (inputs, d) = design_of(&urdf);
    let d = d.unwrap();
    // The sampled loop the design verified at the crate's rate; its spectral radius is
    // the largest |z|, and the Schur check passes.
    let sv = &d.sampled.verification;
    let z = sv.poles.clone();
    let radius = z.iter().map(|p| p.0.hypot(p.1)).fold(0.0, f64::max);
    assert!((radius - sv.spectral_radius).abs() <= 1e-12 * radius.max(1.0));
    let opts = ReportOptions {
        timings: true,
        simulation: None,
        ..Default::default()
    };
    let r = report::render(&d, &inputs, &opts).unwrap();
    let md = &r.files[0].1;
    let rows = table(md, "### Discrete poles");
    assert_eq!(rows.len() - 1, z.len());
    for (row, p) in rows[1..].iter().zip(&z) {
        close(f(&row[1]), p.0, 1.0, "Re z");
        close(f(&row[2]), p.1, 1.0, "Im z");
    }
    let schur = table(md, "## Checks")
        .into_iter()
        .find(|r| r[0].starts_with("discrete closed loop Schur"))
        .expect("a Schur check row");
    assert_eq!(schur[1], "pass");
    let poles = &r.files.iter().find(|(n, _)| n == "poles.svg").unwrap().1;
    let doc = roxmltree::Document::parse(poles).unwrap();
    assert_eq!(
        count(&doc, "line", "stroke", &color(report::DISCRETE_POLE)),
        2 * z.len()
    );
    // The unit circle.
    assert!(polylines(&doc).contains(&181));
}

#[test]
fn an_unwritable_folder_is_an_error_and_the_old_report_stays() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/three_link.urdf");
    let (inputs, d) = design_of(&urdf);
    let d = d.unwrap();
    let base = tempdir("unwritable");
    std::fs::create_dir_all(&base).unwrap();
    // A file where the folder should be.
    let file = base.join("not_a_dir");
    std::fs::write(&file, "x").unwrap();
    let e = report::write_report(&d, &inputs, &file.join("sub")).unwrap_err();
    assert!(matches!(e, report::ReportError::Output(_)), "{e}");
    // A REPORT.md hinfgen did not write is never overwritten (issue 13)…
    let dir = base.join("out");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("REPORT.md"), "old").unwrap();
    std::fs::write(dir.join("keep.txt"), "mine").unwrap();
    let e = report::write_report(&d, &inputs, &dir).unwrap_err();
    assert!(e.to_string().contains("REPORT.md"), "{e}");
    assert_eq!(
        std::fs::read_to_string(dir.join("REPORT.md")).unwrap(),
        "old"
    );
    // …one it wrote (its title, from before manifests existed) is replaced whole; a file
    // of someone else's beside it is left alone.
    std::fs::write(dir.join("REPORT.md"), "# H∞ design report: `old`\n").unwrap();
    report::write_report(&d, &inputs, &dir).unwrap();
    assert!(std::fs::read_to_string(dir.join("REPORT.md"))
        .unwrap()
        .starts_with("# H∞ design report"));
    assert_eq!(
        std::fs::read_to_string(dir.join("keep.txt")).unwrap(),
        "mine"
    );
    let _ = std::fs::remove_dir_all(&base);
}
