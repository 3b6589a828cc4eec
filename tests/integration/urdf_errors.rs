//! Every malformed fixture in `tests/fixtures/bad_urdf/` fails with the expected code,
//! message and position; all problems of a file are reported in file order; no input
//! makes the loader panic; and one rendered report is pinned as a snapshot.
use hinfgen::urdf::{load_file, load_str, UrdfErrors, MAX_NESTING};
use miette::{Diagnostic, GraphicalReportHandler, GraphicalTheme};

fn bad(name: &str) -> String {
    format!(
        "{}/tests/fixtures/bad_urdf/{name}",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn load_bad(name: &str) -> UrdfErrors {
    match load_file(bad(name)) {
        Ok(_) => panic!("{name} loaded, but it is malformed"),
        Err(e) => e,
    }
}

/// (file, code after `hinfgen::urdf::`, message substring, line, column)
const CASES: &[(&str, &str, &str, usize, usize)] = &[
    ("unclosed_tag.urdf", "xml", "`<inertial>` is not closed: found `</link>`", 7, 3),
    ("truncated.urdf", "xml", "the file ends before every element is closed", 4, 19),
    ("not_robot.urdf", "not_robot", "the root element is `<model>`", 2, 1),
    ("missing_parent_link.urdf", "missing_link", "joint `shoulder` names parent link `bsae`, which is not defined", 5, 19),
    ("missing_child_link.urdf", "missing_link", "joint `shoulder` names child link `forearm`", 6, 18),
    ("two_roots.urdf", "roots", "2 root links (`base`, `floating_camera`)", 4, 3),
    ("cycle.urdf", "cycle", "the joints form a cycle: b → c → b", 14, 3),
    ("two_parents.urdf", "two_parents", "link `tip` is the child of joint `left_tip` and of joint `base_tip`", 15, 18),
    ("duplicate_link.urdf", "duplicate_link", "link `arm` is defined twice (first at line 3)", 13, 15),
    ("duplicate_joint.urdf", "duplicate_joint", "joint `j1` is defined twice (first at line 5)", 9, 16),
    ("negative_mass.urdf", "negative_mass", "link `arm` has negative mass -2.5 kg", 6, 20),
    ("nan_mass.urdf", "non_finite", "`value=\"NaN\"` of `<mass>` is not a finite number", 5, 20),
    ("missing_mass.urdf", "missing_element", "`<inertial>` has no `<mass>` element", 4, 5),
    ("indefinite_inertia.urdf", "inertia_indefinite", "the inertia of link `arm` is not positive semi-definite (principal moments -0.4, 0.1, 0.6)", 6, 7),
    ("triangle_inertia.urdf", "inertia_triangle", "principal moments 0.1, 0.1, 0.5, but 0.1 + 0.1 < 0.5", 6, 7),
    ("zero_axis.urdf", "zero_axis", "prismatic joint `rail` has a zero axis", 7, 16),
    ("invalid_number.urdf", "invalid_number", "`xyz=\"0 0.1\"` of `<origin>` is not three numbers separated by spaces", 7, 18),
    ("xacro_element.urdf", "xacro", "this file uses xacro (the element `<xacro:property>`)", 3, 3),
    ("xacro_substitution.urdf", "xacro", "the substitution `${length/2}` in `xyz`", 9, 22),
    ("xacro_arg.urdf", "xacro", "the substitution `$(find arm_description)` in `filename`", 6, 25),
    ("xacro_undeclared.urdf", "xacro", "this file uses xacro (`xacro:include`, with no `xmlns:xacro` declaration)", 3, 3),
    ("unknown_joint_type.urdf", "unknown_joint_type", "joint `shoulder` has type `revolut`, which is not a URDF joint type", 4, 32),
    ("spherical_joint.urdf", "unsupported_joint_type", "joint `hip` is of type `spherical`, which hinfgen does not support", 4, 27),
    ("limit_order.urdf", "limit_order", "joint `shoulder` has lower limit 1.5 > upper limit -1.5", 8, 19),
    ("mimic_unknown_joint.urdf", "mimic_unknown_joint", "joint `right_finger` mimics joint `left_fingr`, which is not defined", 16, 19),
    ("mimic_fixed_source.urdf", "mimic_fixed_source", "joint `finger_joint` mimics joint `weld`, which is fixed", 14, 19),
    ("too_deep.urdf", "too_deep", "`<g>` is nested more than 256 elements deep", 258, 1),
];

#[test]
fn each_bad_fixture_reports_its_problem_where_it_is() {
    let mut failures = Vec::new();
    for &(file, code, needle, line, column) in CASES {
        let errors = load_bad(file);
        let e = &errors.errors[0];
        let got_code = e.code().map(|c| c.to_string()).unwrap_or_default();
        let at = e.location().expect("a position");
        let message = e.to_string();
        let expected_prefix = format!("{}:{line}:{column}: ", bad(file));
        let ok = errors.errors.len() == 1
            && got_code == format!("hinfgen::urdf::{code}")
            && message.contains(needle)
            && (at.line, at.column) == (line, column)
            && message.starts_with(&expected_prefix)
            && e.help().is_some()
            && e.labels().is_some_and(|mut l| l.next().is_some());
        if !ok {
            failures.push(format!(
                "{file}: {} error(s); code {got_code}; at {}:{}\n    {message}",
                errors.errors.len(),
                at.line,
                at.column
            ));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn at_least_fifteen_fixtures_and_all_are_tested() {
    let dir = format!("{}/tests/fixtures/bad_urdf", env!("CARGO_MANIFEST_DIR"));
    let files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(files.len() >= 15);
    for f in &files {
        let tested = CASES.iter().any(|c| c.0 == f) || f == "several_problems.urdf";
        assert!(tested, "fixture {f} has no test");
    }
}

#[test]
fn help_suggests_close_names() {
    let e = load_bad("missing_parent_link.urdf");
    assert!(e.errors[0]
        .help()
        .unwrap()
        .to_string()
        .contains("did you mean `base`?"));
    let e = load_bad("unknown_joint_type.urdf");
    assert!(e.errors[0]
        .help()
        .unwrap()
        .to_string()
        .contains("did you mean `revolute`?"));
    let e = load_bad("mimic_unknown_joint.urdf");
    assert!(e.errors[0]
        .help()
        .unwrap()
        .to_string()
        .contains("did you mean `left_finger`?"));
    let e = load_bad("xacro_element.urdf");
    assert!(e.errors[0]
        .help()
        .unwrap()
        .to_string()
        .contains("expand it with xacro first (`xacro robot.urdf.xacro > robot.urdf`)"));
}

#[test]
fn several_problems_are_all_reported_in_file_order() {
    let errors = load_bad("several_problems.urdf");
    let got: Vec<(String, usize)> = errors
        .errors
        .iter()
        .map(|e| (e.code().unwrap().to_string(), e.location().unwrap().line))
        .collect();
    let expected: Vec<(String, usize)> = [
        ("negative_mass", 5),
        ("roots", 9),
        ("zero_axis", 13),
        ("missing_link", 18),
        ("limit_order", 20),
    ]
    .iter()
    .map(|(c, l)| (format!("hinfgen::urdf::{c}"), *l))
    .collect();
    assert_eq!(got, expected);
    // the plain-text form lists every problem with its position
    let text = errors.to_string();
    assert!(text.contains("5 problems in the URDF"), "{text}");
    for line in [5, 9, 13, 18, 20] {
        assert!(
            text.contains(&format!("several_problems.urdf:{line}:")),
            "{text}"
        );
    }
    assert_eq!(errors.related().unwrap().count(), 5);
}

#[test]
fn rendered_report_snapshot() {
    let text = std::fs::read_to_string(bad("limit_order.urdf")).unwrap();
    let errors = load_str("limit_order.urdf", &text).unwrap_err();
    let mut out = String::new();
    GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor())
        .with_width(100)
        .render_report(&mut out, &errors.errors[0])
        .unwrap();
    insta::assert_snapshot!(out);
}

/// Issue 13: XML nested 20 000 deep overflowed the stack in urdf-rs's recursive readers.
/// Nesting past [`MAX_NESTING`] is refused where it first exceeds the limit, before
/// urdf-rs sees the text, however deep it goes; unclosed deep nesting is a syntax error.
#[test]
fn deep_nesting_is_refused_at_the_element_past_the_limit() {
    assert_eq!(MAX_NESTING, 256);
    for depth in [MAX_NESTING + 1, 20_000, 200_000] {
        // `<robot>` is level 1, so the `<a>` at level 257 is the 256th `<a>`
        let inner = depth - 1;
        let text = format!(
            "<robot name=\"r\">\n{}{}\n</robot>\n",
            "<a>".repeat(inner),
            "</a>".repeat(inner)
        );
        let errors = load_str("deep.urdf", &text).unwrap_err();
        assert_eq!(errors.errors.len(), 1, "{depth}: {errors}");
        let e = &errors.errors[0];
        assert_eq!(e.code().unwrap().to_string(), "hinfgen::urdf::too_deep");
        let at = e.location().unwrap();
        assert_eq!((at.line, at.column), (2, 255 * 3 + 1), "{depth}: {e}");
        assert!(e.to_string().starts_with("deep.urdf:2:766: "), "{e}");
        assert!(e.help().is_some());
        let label = e.labels().unwrap().next().unwrap();
        assert_eq!(&text[label.offset()..label.offset() + label.len()], "<a>");
        // never closed: roxmltree (iterative) reports the truncation, no overflow
        let open = format!("<robot name=\"r\">{}", "<a>".repeat(inner));
        let errors = load_str("open.urdf", &open).unwrap_err();
        assert_eq!(
            errors.errors[0].code().unwrap().to_string(),
            "hinfgen::urdf::xml"
        );
    }
    // exactly at the limit is not refused for its depth (urdf-rs copes with 256 levels)
    let inner = MAX_NESTING - 2;
    let text = format!(
        "<robot name=\"r\"><link name=\"a\">{}{}</link></robot>",
        "<g>".repeat(inner),
        "</g>".repeat(inner)
    );
    assert!(load_str("limit.urdf", &text).is_ok());
}

/// Found by hand next to the fuzzer (whose inputs stay shorter): miette panicked
/// ("Formatting argument out of range") rendering a label past column 65 535 of one
/// line, so `hinfgen check` on a minified URDF with a late error panicked. Snippets of
/// long lines are now cut to a window around the label. The file is made here (70 kB).
#[test]
fn errors_far_along_one_long_line_render() {
    let render = |e: &dyn Diagnostic| {
        let mut out = String::new();
        GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor())
            .render_report(&mut out, e)
            .unwrap();
        out
    };
    // one error at column 70 000-odd
    let pad = "x".repeat(70_000);
    let text = format!(
        "<robot name=\"r\"><!-- {pad} --><link name=\"arm\"><inertial><mass value=\"-2.5\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link></robot>"
    );
    let errors = load_str("long.urdf", &text).unwrap_err();
    let e = &errors.errors[0];
    let column = text.find("-2.5").unwrap() + 1;
    assert_eq!(e.location().unwrap().column, column, "{e}");
    let out = render(e);
    assert!(out.contains(&format!("long.urdf:1:{column}")), "{out}");
    assert!(out.contains("negative"), "{out}");
    assert!(
        out.len() < 5_000,
        "the snippet is a window: {} bytes",
        out.len()
    );
    // past that column, 20 joints naming missing links and 21 roots labelled at once
    let links: String = (0..20)
        .map(|i| format!("<link name=\"link_{i}\"/>"))
        .collect();
    let joints: String = (0..20)
        .map(|i| format!("<joint name=\"j{i}\" type=\"fixed\"><parent link=\"lnk_{i}\"/><child link=\"link_{i}\"/></joint>"))
        .collect();
    let text =
        format!("<robot name=\"r\"><!-- {pad} --><link name=\"base\"/>{links}{joints}</robot>");
    let errors = load_str("many.urdf", &text).unwrap_err();
    assert_eq!(errors.errors.len(), 20, "{errors}");
    render(&errors);
    // two labels of one error, near (in one window), apart, and far apart
    for gap in [10, 150, 300, 1_000, 100_000] {
        let between = "y".repeat(gap);
        let text = format!(
            "<robot name=\"r\"><!-- {pad} --><link name=\"a\"/><!-- {between} --><link name=\"a\"/></robot>"
        );
        let errors = load_str("dup.urdf", &text).unwrap_err();
        assert_eq!(
            errors.errors[0].code().unwrap().to_string(),
            "hinfgen::urdf::duplicate_link"
        );
        render(&errors);
    }
}

/// A deterministic generator (splitmix64) so the mutations are the same on every run.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

#[test]
fn truncated_and_mutated_urdfs_never_panic() {
    let mut checked = 0;
    for (seed, name) in [(42, "double_pendulum"), (7, "three_link_paper")] {
        let good = std::fs::read_to_string(format!(
            "{}/tests/fixtures/urdf/{name}.urdf",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap();
        assert!(load_str("good.urdf", &good).is_ok());
        // truncations on char boundaries, in steps: all fail (the root is never closed)
        for cut in (0..good.trim_end().len()).step_by(5) {
            if good.is_char_boundary(cut) {
                assert!(
                    load_str("cut.urdf", &good[..cut]).is_err(),
                    "{name} cut at {cut} loaded"
                );
                checked += 1;
            }
        }
        checked += mutate_and_load(&good, seed, 800);
    }
    assert!(checked > 1600);
}

/// Replaces, deletes, duplicates bytes or injects tokens, `rounds` times; returns how many
/// inputs were loaded (Ok or Err both fine, but every error message names a position).
fn mutate_and_load(good: &str, seed: u64, rounds: usize) -> usize {
    let tokens: [&[u8]; 10] = [
        b"<", b">", b"\"", b"NaN", b"-1e400", b"${x}", b"</link>", b"<joint", b"&amp;", b"\xC3",
    ];
    let mut rng = Rng(seed);
    for _ in 0..rounds {
        let mut bytes = good.as_bytes().to_vec();
        for _ in 0..1 + rng.below(3) {
            let i = rng.below(bytes.len());
            match rng.below(4) {
                0 => bytes[i] = b" <>/=\"'0-.e"[rng.below(11)],
                1 => {
                    bytes.remove(i);
                }
                2 => {
                    let t = tokens[rng.below(tokens.len())];
                    bytes.splice(i..i, t.iter().copied());
                }
                _ => {
                    let j = (i + rng.below(40)).min(bytes.len());
                    let chunk = bytes[i..j].to_vec();
                    bytes.splice(i..i, chunk);
                }
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        if let Err(e) = load_str("mutated.urdf", &text) {
            for err in &e.errors {
                assert!(err.to_string().starts_with("mutated.urdf:"), "{err}");
            }
        }
    }
    rounds
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
    /// Arbitrary text never panics the loader.
    #[test]
    fn arbitrary_text_never_panics(text in "(<robot>|<link name=\"a\"/>|<joint|</robot>|[ -~\n]){0,40}") {
        let _ = load_str("any.urdf", &text);
    }
}

/// A URDF saved as Latin-1 (an accented letter in a comment): the error says the file is
/// not UTF-8, names the byte and its place, and how to re-save it; not "fix the XML".
#[test]
fn a_file_that_is_not_utf8_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("latin1.urdf");
    std::fs::write(
        &path,
        b"<robot name=\"r\">\n  <!-- caf\xe9 -->\n  <link name=\"a\"/>\n</robot>\n",
    )
    .unwrap();
    let errors = load_file(&path).unwrap_err();
    assert_eq!(errors.errors.len(), 1, "{errors}");
    let e = &errors.errors[0];
    assert_eq!(e.code().unwrap().to_string(), "hinfgen::urdf::encoding");
    let at = e.location().unwrap();
    assert_eq!((at.line, at.column), (2, 11), "{e}");
    assert!(e.to_string().contains("byte 0xE9"), "{e}");
    let help = e.help().unwrap().to_string();
    assert!(
        help.contains("UTF-8") && !help.contains("closing tag"),
        "{help}"
    );
}
