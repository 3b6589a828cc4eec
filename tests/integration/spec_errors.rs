//! Malformed specs in `tests/fixtures/bad_spec/`: each is rejected with the right code,
//! message and line; no input makes the parser or the checker panic.
use hinfgen::model::Model;
use hinfgen::spec::{Spec, SpecError, SpecErrors};
use miette::Diagnostic;

fn model() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/three_link_paper.urdf");
    let text = std::fs::read_to_string(path).unwrap();
    Model::from_urdf(&urdf_rs::read_from_string(&text).unwrap()).unwrap()
}

fn fixture(name: &str) -> String {
    let path = format!(
        "{}/tests/fixtures/bad_spec/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(path).unwrap()
}

/// Parses and checks a fixture against the paper's three-link arm.
fn errors(name: &str) -> SpecErrors {
    let text = fixture(name);
    let file = format!("{name}.toml");
    match Spec::from_toml(&file, &text) {
        Err(e) => e,
        Ok(spec) => match spec.check(&model()) {
            Err(e) => e,
            Ok(_) => panic!("{name}: accepted"),
        },
    }
}

fn code(e: &SpecError) -> String {
    e.code().map(|c| c.to_string()).unwrap_or_default()
}

/// One expected problem: (code suffix, message substring, line, help substring).
type Expect = (&'static str, &'static str, usize, Option<&'static str>);

fn assert_has(name: &str, all: &SpecErrors, (c, msg, line, help): Expect) {
    let found = all.iter().any(|e| {
        code(e) == format!("hinfgen::spec::{c}")
            && e.message().contains(msg)
            && e.line() == line
            && help.is_none_or(|h| e.help_text().is_some_and(|t| t.contains(h)))
            && e.to_string().starts_with(&format!("{name}.toml:{line}:"))
    });
    assert!(
        found,
        "{name}: no `{c}` error with {msg:?} on line {line} (help {help:?}); got:\n{}",
        all.iter()
            .map(|e| format!("  [{}] {} (help: {:?})", code(e), e, e.help_text()))
            .collect::<Vec<_>>()
            .join("\n")
    );
}

fn single(name: &str, expect: Expect) {
    let all = errors(name);
    assert_eq!(all.len(), 1, "{name}: expected one problem, got {all}");
    assert_has(name, &all, expect);
}

#[test]
fn unknown_top_level_key() {
    single(
        "unknown_top_level_key",
        (
            "unknown_key",
            "unknown top-level key `gravty`",
            3,
            Some("did you mean `gravity`?"),
        ),
    );
}

#[test]
fn unknown_key_in_section() {
    single(
        "unknown_key_in_section",
        (
            "unknown_key",
            "unknown key `axis` in [[constraint]] #1",
            8,
            Some("did you mean `axes`?"),
        ),
    );
}

#[test]
fn wrong_value_type() {
    single(
        "wrong_value_type",
        (
            "invalid_value",
            "found string \"joint1\", expected a list",
            2,
            None,
        ),
    );
}

#[test]
fn unknown_constraint_kind() {
    single(
        "unknown_constraint_kind",
        (
            "unknown_value",
            "unknown value `pinn`",
            6,
            Some("did you mean `pin`?"),
        ),
    );
}

#[test]
fn unknown_link_suggests_a_urdf_link() {
    single(
        "unknown_link",
        (
            "unknown_name",
            "link `tipp` is not a link of robot `three_link_paper`",
            7,
            Some("did you mean `tip`?"),
        ),
    );
}

#[test]
fn unknown_actuated_joint_lists_the_coordinates() {
    single(
        "unknown_actuated_joint",
        (
            "unknown_name",
            "actuated joint `elbow`",
            2,
            Some("`joint1`, `joint2`, `joint3`"),
        ),
    );
}

#[test]
fn unknown_sensor_coordinate() {
    single(
        "unknown_sensor_coordinate",
        (
            "unknown_name",
            "`q.jiont1` is not a coordinate",
            15,
            Some("did you mean `q.joint1`?"),
        ),
    );
}

#[test]
fn bad_expression_points_inside_the_string() {
    let all = errors("bad_expression");
    assert_has(
        "bad_expression",
        &all,
        ("expression", "bad expression \"pi/\"", 11, Some("-2*pi/3")),
    );
    // Line 11: `q = { joint1 = "pi/4", joint2 = "pi/", …`: the caret is just past `/`.
    let e = all.iter().next().unwrap();
    let text = fixture("bad_expression");
    let line = text.lines().nth(10).unwrap();
    let col = line.find("\"pi/\"").unwrap() + 1 + "\"pi/".len();
    assert_eq!(e.line_column(), (11, col), "{e}");
    assert_eq!(&text[e.span()], "\"", "points at the closing quote: {e}");
}

#[test]
fn bad_axis() {
    single(
        "bad_axis",
        (
            "unknown_value",
            "unknown value `w`",
            8,
            Some("`x`, `y`, `z`"),
        ),
    );
}

#[test]
fn zero_direction() {
    single(
        "zero_direction",
        ("invalid_value", "`direction` is the zero vector", 23, None),
    );
}

#[test]
fn duplicate_constraint_names_label_both() {
    let all = errors("duplicate_constraint_names");
    assert_eq!(all.len(), 1, "{all}");
    assert_has(
        "duplicate_constraint_names",
        &all,
        ("duplicate", "two constraints are named `tip`", 11, None),
    );
    let labels: Vec<_> = all.iter().next().unwrap().labels().unwrap().collect();
    assert_eq!(
        labels.len(),
        2,
        "second use and first use are both labelled"
    );
}

#[test]
fn empty_actuated() {
    single(
        "empty_actuated",
        ("invalid_value", "`actuated` is empty", 2, None),
    );
}

#[test]
fn invalid_syntax() {
    single("invalid_syntax", ("syntax", "invalid TOML", 10, None));
}

#[test]
fn several_problems_are_all_reported() {
    let name = "several_problems";
    let all = errors(name);
    assert_eq!(all.len(), 4, "{all}");
    assert_has(
        name,
        &all,
        ("dimension", "`gravity` needs 3 numbers", 3, None),
    );
    assert_has(
        name,
        &all,
        ("unknown_value", "unknown value `pinn`", 7, Some("`pin`")),
    );
    assert_has(name, &all, ("expression", "unknown name `pj`", 12, None));
    assert_has(name, &all, ("invalid_value", "zero vector", 24, None));
    let lines: Vec<usize> = all.iter().map(SpecError::line).collect();
    assert_eq!(lines, [3, 7, 12, 24], "in file order");
    assert!(all
        .to_string()
        .starts_with("4 problems in spec `several_problems.toml`"));
}

#[test]
fn several_unknown_names_are_all_reported() {
    let name = "several_unknown_names";
    let all = errors(name);
    assert_eq!(all.len(), 3, "{all}");
    assert_has(
        name,
        &all,
        ("unknown_name", "`joint7`", 2, Some("`joint1`")),
    );
    assert_has(name, &all, ("unknown_name", "`tipp`", 7, Some("`tip`")));
    assert_has(
        name,
        &all,
        ("unknown_name", "`v.jiont1`", 15, Some("`v.joint1`")),
    );
}

#[test]
fn key_of_another_kind() {
    single(
        "key_not_allowed",
        (
            "key_not_allowed",
            "`other_link` does not apply to a `pin` constraint",
            8,
            None,
        ),
    );
}

#[test]
fn noise_length_mismatch() {
    single(
        "noise_length_mismatch",
        (
            "dimension",
            "2 noise entries but there is 1 disturbance",
            16,
            None,
        ),
    );
}

#[test]
fn missing_constraint_name_points_at_the_header() {
    single(
        "missing_constraint_name",
        (
            "missing_key",
            "[[constraint]] #1 needs a `name` key",
            4,
            None,
        ),
    );
}

#[test]
fn unknown_output_word() {
    single(
        "unknown_output_word",
        (
            "unknown_value",
            "unknown value `one`",
            26,
            Some("did you mean `ones`?"),
        ),
    );
}

#[test]
fn unknown_scalar_type() {
    single(
        "unknown_scalar",
        (
            "unknown_value",
            "unknown value `f16` in [codegen]",
            26,
            Some("`f64`, `f32`"),
        ),
    );
}

#[test]
fn unknown_solver() {
    single(
        "unknown_solver",
        (
            "unknown_value",
            "unknown value `mosek` in [synthesis]",
            26,
            Some("`auto`, `clarabel`, `structured`"),
        ),
    );
}

#[test]
fn single_brackets_for_an_array_of_tables() {
    single(
        "not_array_of_tables",
        (
            "invalid_value",
            "`constraint` must be an array of tables",
            4,
            Some("[[constraint]]"),
        ),
    );
}

#[test]
fn every_fixture_is_tested_and_renders() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/bad_spec");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        let all = errors(&name);
        for e in all.iter() {
            // Graphical rendering works (span in range, source attached).
            let mut out = String::new();
            miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
                .render_report(&mut out, e)
                .unwrap();
            assert!(out.contains(&format!("{name}.toml:")), "{out}");
            assert!(e.source_code().is_some(), "{e}");
            assert!(e.labels().is_some_and(|mut l| l.next().is_some()), "{e}");
            assert!(e.code().is_some(), "{e}");
        }
        n += 1;
    }
    assert!(n >= 14, "{n} fixtures");
}

/// Parses and checks `text`; returns whether it was accepted. Every error must carry a
/// location and a span inside the text.
fn run(model: &Model, text: &str) -> bool {
    let r = Spec::from_toml("mutated.toml", text).and_then(|s| s.check(model));
    match r {
        Ok(_) => true,
        Err(all) => {
            assert!(!all.is_empty());
            for e in all.iter() {
                let span = e.span();
                assert!(
                    span.start <= span.end && span.end <= text.len(),
                    "{e}: {span:?}"
                );
                assert!(e.to_string().starts_with("mutated.toml:"), "{e}");
                let _ = e.line_column();
            }
            false
        }
    }
}

#[test]
fn no_panic_on_truncated_or_mutated_specs() {
    let model = model();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/three_link_paper.toml");
    let good = std::fs::read_to_string(path).unwrap();
    assert!(run(&model, &good));
    // Every prefix.
    for end in (0..good.len()).filter(|&i| good.is_char_boundary(i)) {
        run(&model, &good[..end]);
    }
    // Every line deleted, and every line doubled.
    let lines: Vec<&str> = good.lines().collect();
    for i in 0..lines.len() {
        let mut del = lines.clone();
        del.remove(i);
        run(&model, &del.join("\n"));
        let mut dup = lines.clone();
        dup.insert(i, lines[i]);
        run(&model, &dup.join("\n"));
    }
    // Single-byte replacements with characters that matter to TOML and to expressions.
    let bytes = good.as_bytes();
    let mut rng: u64 = 0x9E37_79B9_7F4A_7C15;
    let pool = b"[]{}\"'=.,-+*/()0123456789e#\nxyzpiq ";
    for _ in 0..4000 {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        let at = (rng % bytes.len() as u64) as usize;
        let with = pool[((rng >> 32) % pool.len() as u64) as usize];
        let mut m = bytes.to_vec();
        m[at] = with;
        if let Ok(text) = String::from_utf8(m) {
            run(&model, &text);
        }
    }
}

#[test]
fn no_panic_on_hostile_values() {
    let model = model();
    let cases = [
        "gravity = [1e400, 0, 0]",
        "gravity = [\"1/0\", 0, 0]",
        "gravity = [\"((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((1\", 0, 0]",
        "gravity = [\"\\u00e9\", 0, 0]",
        "gravity = [\"pi/\\t\", 0, 0]",
        "gravity = ['''pi/''', 0, 0]",
        "actuated = [\"\"]",
        "[output]\nC1 = []",
        "[output]\nC1 = [[1, 2], [3]]",
        "[output]\nC1 = [[1e999]]",
        "[synthesis]\nepsilon = [1.0]",
        "[synthesis]\nkappa_step = -1",
        "[codegen]\ncrate_name = \"9lives\"",
        "[[sensor]]\nname = \"s\"\nrow = { \"x\" = 1 }",
        "[[sensor]]\nname = \"s\"\nkind = \"orientation\"",
        "[[disturbance]]\nname = \"d\"\nkind = \"force\"\nlink = \"link2\"\npoint = \"cog\"",
        "[[constraint]]\nname = \"t\"\nkind = \"tie\"\nlink = \"link3\"\nother_link = \"tip\"\naxes = [\"y\"]",
        "[operating_point]\nq = { joint1 = 1e308, joint2 = \"1e308*10\" }",
        "constraint = 3",
        "sensor = [1, 2]",
    ];
    for c in cases {
        let text = format!("actuated = [\"joint1\"]\n{c}\n");
        assert!(!run(&model, &text), "accepted: {c}");
    }
}

/// Issue 13: input nested 20 000 deep must not overflow the stack. The TOML reader
/// refuses arrays, inline tables and dotted keys nested deeper than toml's recursion
/// guard allows, where the guard is first exceeded; an expression string is refused at
/// its 65th nested parenthesis or sign, inside the string. Each is one positioned error.
#[test]
fn deep_nesting_is_one_positioned_error() {
    let model = model();
    let head = "actuated = [\"joint1\"]\n";
    let deep = 20_000;
    let cases: Vec<(&str, String)> = vec![
        (
            "array",
            format!("{head}a = {}1{}\n", "[".repeat(deep), "]".repeat(deep)),
        ),
        ("unclosed array", format!("{head}a = {}", "[".repeat(deep))),
        (
            "inline table",
            format!("{head}a = {}1{}\n", "{b = ".repeat(deep), "}".repeat(deep)),
        ),
        (
            "dotted key",
            format!("{head}{} = 1\n", vec!["k"; deep].join(".")),
        ),
        (
            "table header",
            format!("{head}[{}]\n", vec!["k"; deep].join(".")),
        ),
    ];
    for (what, text) in &cases {
        let all = Spec::from_toml("deep.toml", text).unwrap_err();
        // unclosed, the end of the file is also reported (once, not once per level)
        let n = if what.starts_with("unclosed") { 2 } else { 1 };
        assert_eq!(all.len(), n, "{what}: {all}");
        let e = all.iter().next().unwrap();
        assert_eq!(code(e), "hinfgen::spec::too_deep", "{what}: {e}");
        assert_eq!(e.line(), 2, "{what}: {e}");
        assert!(e.message().contains("nested more than"), "{what}: {e}");
        assert!(e.help_text().is_some(), "{what}");
        assert!(!run(&model, text));
    }
    // The limit is the toml crate's guard, 80 levels: 80 nested arrays read (and fail
    // only as an unknown key), the 81st `[` is refused.
    for (levels, refused) in [(80, false), (81, true)] {
        let text = format!("{head}a = {}1{}\n", "[".repeat(levels), "]".repeat(levels));
        let all = Spec::from_toml("deep.toml", &text).unwrap_err();
        let deep = all.iter().find(|e| code(e) == "hinfgen::spec::too_deep");
        assert_eq!(deep.is_some(), refused, "{levels}: {all}");
        if let Some(e) = deep {
            assert!(e.message().contains("more than 80 levels"), "{e}");
            // `a = ` is 4 characters: the 81st `[` is at column 5 + 80
            assert_eq!(e.line_column(), (2, 85), "{e}");
        }
    }
    // A key path of 81 parts trips only toml's spanless "recursion limit": the error
    // points at the start of that key.
    for (text, column) in [
        (format!("{head}  {} = 1\n", vec!["k"; 81].join(".")), 3),
        (format!("{head}[{}]\n", vec!["k"; 81].join(".")), 1),
    ] {
        let all = Spec::from_toml("deep.toml", &text).unwrap_err();
        let e = all.iter().find(|e| code(e) == "hinfgen::spec::too_deep");
        let e = e.unwrap_or_else(|| panic!("{all}"));
        assert_eq!(e.line_column(), (2, column), "{e}");
    }
    // an expression: the error points at the 65th `(` of the string
    let parens = "(".repeat(deep);
    let text = format!("{head}[operating_point]\nq = {{ joint1 = \"{parens}\" }}\n");
    let all = Spec::from_toml("deep.toml", &text).unwrap_err();
    let expr: Vec<&SpecError> = all
        .iter()
        .filter(|e| code(e) == "hinfgen::spec::expression")
        .collect();
    assert_eq!(expr.len(), 1, "{all}");
    let e = expr[0];
    assert!(e.message().contains("nested more than 64 levels"), "{e}");
    // the message quotes the start of the string only
    assert!(e.message().len() < 200, "{e}");
    let content = text.find("= \"(").unwrap() + 3;
    assert_eq!(e.span(), content + 64..content + 65, "{e}");
    // `q = { joint1 = "` is 16 characters: the string starts at column 17
    assert_eq!(e.line_column(), (3, 17 + 64), "{e}");
}

/// Found by hand next to the fuzzer: miette panicked rendering a label past column
/// 65 535 of one line. The TOML here has an expression error at column 70 000-odd.
#[test]
fn an_error_far_along_one_long_line_renders() {
    let pad = " ".repeat(70_000);
    let text = format!("actuated = [\"joint1\"]\ngravity = [\"{pad}pi/\", 0, 0]\n");
    let all = Spec::from_toml("long.toml", &text).unwrap_err();
    let e = all
        .iter()
        .find(|e| code(e) == "hinfgen::spec::expression")
        .unwrap_or_else(|| panic!("{all}"));
    assert!(e.line_column().1 > 70_000, "{e}");
    let mut out = String::new();
    miette::GraphicalReportHandler::new_themed(miette::GraphicalTheme::unicode_nocolor())
        .render_report(&mut out, &all)
        .unwrap();
    assert!(out.contains(e.location()), "{out}");
    assert!(
        out.len() < 10_000,
        "the snippet is a window: {} bytes",
        out.len()
    );
}

/// Found by hand next to the fuzzer: every error's `file:line:column` was found by
/// scanning the text before it, so 5 000 unknown keys (50 kB) took over a second to
/// report. Lines are now located by binary search.
#[test]
fn thousands_of_errors_are_reported_quickly() {
    let mut text = String::from("actuated = [\"joint1\"]\n");
    for i in 0..20_000 {
        text.push_str(&format!("x{i} = 1\n"));
    }
    let start = std::time::Instant::now();
    let all = Spec::from_toml("many.toml", &text).unwrap_err();
    let took = start.elapsed().as_secs_f64();
    let unknown = all
        .iter()
        .filter(|e| code(e) == "hinfgen::spec::unknown_key")
        .count();
    assert_eq!(unknown, 20_000);
    let last = all
        .iter()
        .rev()
        .find(|e| code(e) == "hinfgen::spec::unknown_key")
        .unwrap();
    assert_eq!(last.line_column(), (20_001, 1), "{last}");
    // Speed is measured in benchmarks, not asserted here (machines are noisy).
    eprintln!("20 000 errors located in {took:.2} s");
}
