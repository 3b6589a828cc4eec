//! The layering of ARCHITECTURE.md, enforced: every `crate::<module>` path in `src/`
//! (outside comments and `#[cfg(test)]` code) must name a module its stage may import,
//! and neither the modules nor the files inside one module may import each other in a
//! cycle. Parsing is textual on purpose: it reads what a reviewer reads.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Modules every stage may import: dense linear algebra, the output writer, the levers
/// messages name, the option enums' names and the error-enum macro, none of which knows
/// anything of the crate.
const FOUNDATION: &[&str] = &["linalg", "output", "lever", "names", "error_enum"];

/// Each top-level module and the modules it may import (the stages before it).
const ALLOWED: &[(&str, &[&str])] = &[
    ("linalg", &[]),
    ("output", &[]),
    ("lever", &[]),
    ("names", &[]),
    ("error_enum", &[]),
    ("present", &[]),
    ("model", &[]),
    ("urdf", &["model"]),
    ("spec", &["model", "urdf"]),
    ("inputs", &["urdf", "model", "spec"]),
    ("dynamics", &["model", "spec"]),
    ("symbolic", &["model", "dynamics"]),
    ("analysis", &[]),
    (
        "linearize",
        &["model", "spec", "dynamics", "symbolic", "analysis"],
    ),
    (
        "starter",
        &[
            "present",
            "urdf",
            "model",
            "spec",
            "inputs",
            "dynamics",
            "linearize",
        ],
    ),
    ("synthesis", &["spec", "analysis", "linearize"]),
    (
        "design",
        &[
            "model",
            "spec",
            "inputs",
            "dynamics",
            "analysis",
            "linearize",
            "synthesis",
        ],
    ),
    (
        "artifact",
        &[
            "present",
            "model",
            "spec",
            "inputs",
            "dynamics",
            "analysis",
            "linearize",
            "synthesis",
            "design",
        ],
    ),
    (
        "simulate",
        &[
            "model",
            "spec",
            "inputs",
            "dynamics",
            "analysis",
            "linearize",
            "artifact",
        ],
    ),
    (
        "codegen",
        &[
            "present",
            "model",
            "spec",
            "inputs",
            "dynamics",
            "symbolic",
            "analysis",
            "linearize",
            "synthesis",
            "design",
            "artifact",
        ],
    ),
    (
        "report",
        &[
            "present",
            "model",
            "spec",
            "inputs",
            "dynamics",
            "analysis",
            "linearize",
            "synthesis",
            "design",
            "artifact",
            "simulate",
        ],
    ),
    (
        "job",
        &[
            "present",
            "synthesis",
            "model",
            "spec",
            "inputs",
            "dynamics",
            "linearize",
            "design",
            "artifact",
            "simulate",
            "codegen",
            "report",
        ],
    ),
    ("config", &["inputs", "artifact", "codegen", "job"]),
];

/// The command line's files (the binary crate): they reach the library only through
/// `hinfgen::`, never the library's private paths.
const CLI: &[&str] = &["main", "cli"];

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a file without comments and without its `#[cfg(test)]` items (unit tests
/// may reach anywhere).
fn code(text: &str) -> String {
    let mut out = String::new();
    let mut skip_depth: Option<i64> = None;
    let mut depth = 0i64;
    let mut pending_cfg_test = false;
    for line in text.lines() {
        let trimmed = line.trim_start();
        let line = match line.find("//") {
            Some(i) if !line[..i].contains('"') => &line[..i],
            _ => line,
        };
        if trimmed.starts_with("#[cfg(test)]") {
            pending_cfg_test = true;
            continue;
        }
        let opens = line.matches('{').count() as i64;
        let closes = line.matches('}').count() as i64;
        if pending_cfg_test && skip_depth.is_none() {
            pending_cfg_test = false;
            if opens > closes {
                skip_depth = Some(depth);
            } else {
                // A one-line item under cfg(test).
                depth += opens - closes;
                continue;
            }
        }
        depth += opens - closes;
        if let Some(d) = skip_depth {
            if depth <= d {
                skip_depth = None;
            }
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// Identifiers following `prefix` in `code` (e.g. `crate::` → `linearize`).
fn paths_after(code: &str, prefix: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().next_back();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let ident: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if !ident.is_empty() {
            found.insert(ident);
        }
    }
    // `use crate::{a, b::c}` groups.
    let mut rest = code;
    let group = format!("{prefix}{{");
    while let Some(i) = rest.find(&group) {
        rest = &rest[i + group.len()..];
        let mut depth = 1;
        let mut item = String::new();
        let mut at_start = true;
        for c in rest.chars() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                ',' if depth == 1 => at_start = true,
                c if at_start && (c.is_alphanumeric() || c == '_') => item.push(c),
                _ => {
                    if !item.is_empty() {
                        found.insert(std::mem::take(&mut item));
                    }
                    if !c.is_whitespace() {
                        at_start = false;
                    }
                }
            }
        }
        if !item.is_empty() {
            found.insert(item);
        }
    }
    found
}

/// (top-level module, file name within it) of a source file.
fn module_of(path: &Path) -> (String, String) {
    let rel = path.strip_prefix(src()).unwrap();
    let mut parts = rel.iter().map(|p| p.to_string_lossy().into_owned());
    let first = parts.next().unwrap();
    match parts.next() {
        Some(file) => (first, file.trim_end_matches(".rs").to_string()),
        None => (first.trim_end_matches(".rs").to_string(), "mod".to_string()),
    }
}

fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(node.to_string(), 1);
        stack.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            match state.get(next.as_str()).copied().unwrap_or(0) {
                1 => {
                    let start = stack.iter().position(|s| s == next).unwrap();
                    let mut cycle = stack[start..].to_vec();
                    cycle.push(next.clone());
                    return Some(cycle);
                }
                0 => {
                    if let Some(c) = visit(next, graph, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(node.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for node in graph.keys() {
        if state.get(node.as_str()).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = visit(node, graph, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

struct Imports {
    /// module → modules it imports.
    modules: BTreeMap<String, BTreeSet<String>>,
    /// module → (file → files of the same module it imports).
    files: BTreeMap<String, BTreeMap<String, BTreeSet<String>>>,
    /// Where each cross-module import was seen, for the failure message.
    seen_in: BTreeMap<(String, String), PathBuf>,
}

fn imports() -> Imports {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let mut out = Imports {
        modules: BTreeMap::new(),
        files: BTreeMap::new(),
        seen_in: BTreeMap::new(),
    };
    for path in files {
        let (module, file) = module_of(&path);
        if CLI.contains(&module.as_str()) || module == "lib" {
            continue;
        }
        let code = code(&std::fs::read_to_string(&path).unwrap());
        let siblings: BTreeSet<String> = {
            let dir = path.parent().unwrap();
            if dir == src() {
                BTreeSet::new()
            } else {
                std::fs::read_dir(dir)
                    .unwrap()
                    .map(|e| {
                        e.unwrap()
                            .path()
                            .file_stem()
                            .unwrap()
                            .to_string_lossy()
                            .into_owned()
                    })
                    .collect()
            }
        };
        let entry = out.modules.entry(module.clone()).or_default();
        for target in paths_after(&code, "crate::") {
            if target == module {
                // `crate::<own module>::file` is an intra-module import.
                continue;
            }
            entry.insert(target.clone());
            out.seen_in
                .entry((module.clone(), target))
                .or_insert(path.clone());
        }
        let mut local = paths_after(&code, "super::");
        local.extend(paths_after(&code, &format!("crate::{module}::")));
        let local: BTreeSet<String> = local
            .into_iter()
            .filter(|f| siblings.contains(f) && *f != file && file != "mod")
            .collect();
        out.files.entry(module).or_default().insert(file, local);
    }
    out
}

#[test]
fn every_module_imports_only_the_stages_before_it() {
    let allowed: BTreeMap<&str, BTreeSet<&str>> = ALLOWED
        .iter()
        .map(|(m, a)| (*m, a.iter().copied().collect()))
        .collect();
    let imports = imports();
    let mut problems = Vec::new();
    for (module, targets) in &imports.modules {
        let Some(ok) = allowed.get(module.as_str()) else {
            problems.push(format!(
                "module `{module}` is not in the layering table of tests/integration/architecture.rs (and ARCHITECTURE.md)"
            ));
            continue;
        };
        for t in targets {
            if !ok.contains(t.as_str()) && !FOUNDATION.contains(&t.as_str()) {
                let at = &imports.seen_in[&(module.clone(), t.clone())];
                problems.push(format!(
                    "`{module}` imports `{t}` ({}), which its stage may not",
                    at.display()
                ));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn no_module_cycle() {
    let imports = imports();
    // The parse sees the real graph (a checker that finds nothing proves nothing).
    assert!(imports.modules["linearize"].contains("dynamics"));
    assert!(imports.modules["codegen"].contains("design"));
    assert_eq!(find_cycle(&imports.modules), None);
}

#[test]
fn no_file_cycle_inside_a_module() {
    let imports = imports();
    for (module, files) in &imports.files {
        assert_eq!(find_cycle(files), None, "inside `{module}`");
    }
}

#[test]
fn the_checker_sees_imports_and_cycles() {
    let text = "use crate::{model::Model, dynamics};\n// crate::symbolic in a comment\nfn f() { crate::analysis::x(); }\n#[cfg(test)]\nmod tests {\n    use crate::report;\n}\n";
    let found = paths_after(&code(text), "crate::");
    let expect: BTreeSet<String> = ["model", "dynamics", "analysis"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    assert_eq!(found, expect);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("a".into());
    assert!(find_cycle(&g).is_some());
    g.get_mut("b").unwrap().clear();
    assert_eq!(find_cycle(&g), None);
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(src().join(rel)).unwrap()
}

/// lib.rs declares exactly the modules of the layering table (and nothing else is a
/// module of the library), so a new module cannot skip its place in the order.
#[test]
fn lib_declares_the_modules_of_the_table() {
    let lib = code(&read("lib.rs"));
    let declared: BTreeSet<String> = lib
        .lines()
        .filter_map(|l| {
            let l = l.trim();
            l.strip_prefix("pub mod ")
                .or_else(|| l.strip_prefix("mod "))
                .or_else(|| l.strip_prefix("pub(crate) mod "))
        })
        .map(|m| m.trim_end_matches(';').to_string())
        .collect();
    let table: BTreeSet<String> = ALLOWED.iter().map(|(m, _)| m.to_string()).collect();
    assert_eq!(declared, table);
}

/// The CLI parses and dispatches: main.rs stays small, its files use the library only by
/// its public paths, and no library file knows clap.
#[test]
fn the_cli_is_thin_and_alone_in_knowing_clap() {
    let main = read("main.rs");
    assert!(
        main.lines().count() <= 300,
        "src/main.rs has {} lines (≤ 300: parse and dispatch only)",
        main.lines().count()
    );
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let mut cli_files = 0;
    for path in files {
        let (module, _) = module_of(&path);
        let text = code(&std::fs::read_to_string(&path).unwrap());
        if CLI.contains(&module.as_str()) {
            cli_files += 1;
            for target in paths_after(&text, "crate::") {
                assert_eq!(
                    target,
                    "cli",
                    "{} reaches `crate::{target}`",
                    path.display()
                );
            }
        } else {
            assert!(
                !text.contains("clap::") && !text.contains("use clap"),
                "{} uses clap: command-line types belong to src/cli",
                path.display()
            );
        }
    }
    assert!(cli_files >= 2, "the checker saw the CLI's files");
}
