//! The TOML reader's own errors as diagnostics: syntax errors, its recursion guard, and
//! serde's messages (unknown keys and values, missing keys, wrong types) with suggestions.

use crate::spec::error::{ErrorKind, Sink, Source, SpecError};
use crate::spec::suggest;
use crate::spec::types::Span;

/// The deepest nesting of arrays, inline tables and dotted keys the TOML reader accepts:
/// the `toml` crate's recursion guard (its parser is event-based and builds no deeper
/// value than this, so nesting cannot overflow the stack here). A unit test pins it.
pub(crate) const TOML_MAX_NESTING: usize = 80;

/// Whether a `toml` error is its recursion guard's (worded "cannot recurse further; max
/// recursion depth met" for values, "recursion limit" for key paths).
fn is_depth_error(message: &str) -> bool {
    message.starts_with("cannot recurse further") || message == "recursion limit"
}

/// Where a key path of about [`TOML_MAX_NESTING`] parts starts, for toml's "recursion
/// limit", which has no span: the first line with that many dots outside quotes before
/// its `=` (or in its `[table]` header), else the start of the file.
fn long_key(text: &str) -> Span {
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let mut dots = 0;
        let mut quote = None;
        for c in line.chars() {
            match (quote, c) {
                (Some(q), c) if c == q => quote = None,
                (Some(_), _) => {}
                (None, '"' | '\'') => quote = Some(c),
                (None, '.') => dots += 1,
                (None, '=' | '#') => break,
                _ => {}
            }
        }
        if dots + 1 >= TOML_MAX_NESTING {
            let indent = line.len() - line.trim_start().len();
            return offset + indent..offset + indent + 1;
        }
        offset += line.len();
    }
    0..0
}

/// The syntax errors of a file the TOML reader could not read, one diagnostic each (the
/// recursion guard's once, where it first has a span).
pub(super) fn syntax_errors(sink: &mut Sink<'_>, text: &str, syntax: &[toml::de::Error]) {
    // toml's recursion guard fires at the first key, array or inline table too deep
    // (with a span) and again for a too long key path (without one): one error, at
    // the first place that has a span.
    let too_deep = syntax
        .iter()
        .filter(|e| is_depth_error(e.message()))
        .min_by_key(|e| e.span().map_or(usize::MAX, |s| s.start));
    if let Some(e) = too_deep {
        let span = e.span().unwrap_or_else(|| long_key(text));
        sink.push(
            ErrorKind::TooDeep,
            &span,
            format!(
                "invalid TOML: nested more than {TOML_MAX_NESTING} levels deep, deeper than the TOML reader goes"
            ),
            format!("more than {TOML_MAX_NESTING} levels deep"),
            Some(
                "a spec nests arrays, inline tables and dotted keys only a few levels: look for brackets or braces that are opened but never closed"
                    .into(),
            ),
        );
    }
    // toml reports an unclosed array once per level, all at the same place: once here
    let mut seen = std::collections::BTreeSet::new();
    for e in syntax.iter().filter(|e| !is_depth_error(e.message())) {
        let span = e.span().unwrap_or(0..0);
        let message = first_line(e.message());
        if !seen.insert((span.start, span.end, message.clone())) {
            continue;
        }
        sink.push(
            ErrorKind::Syntax,
            &span,
            format!("invalid TOML: {message}"),
            "here",
            Some("see https://toml.io for the syntax".into()),
        );
    }
}

fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or("").trim().to_string()
}

/// The names between backticks in a serde message, in order.
fn backticked(message: &str) -> Vec<&str> {
    message.split('`').skip(1).step_by(2).collect()
}

/// Turns a serde/toml error into a diagnostic with a suggestion. `context` names the
/// table (for messages), `fallback` is used when the error has no span.
pub(super) fn de_error(
    source: &Source,
    e: &toml::de::Error,
    context: &str,
    fallback: &Span,
) -> SpecError {
    let message = first_line(e.message());
    let span = e.span().unwrap_or_else(|| fallback.clone());
    let names = backticked(&message);
    // "unknown field `x`, expected one of `a`, `b`" (and variants): the name, the names
    // expected, and the closest of them as help.
    let unknown = |what: &str| {
        let name = names.first().copied().unwrap_or("");
        let expected: Vec<&str> = names.iter().skip(1).copied().collect();
        let help = suggest::help(name, expected.iter().copied(), what);
        (name, expected, help)
    };
    if message.starts_with("unknown field ") {
        let (key, _, help) = unknown("the keys of this table");
        return SpecError::new(
            ErrorKind::UnknownKey,
            source,
            &span,
            format!("unknown key `{key}` in {context}"),
            "unknown key",
            help,
        );
    }
    if message.starts_with("unknown variant ") {
        let (value, expected, help) = unknown("the allowed values");
        return SpecError::new(
            ErrorKind::UnknownValue,
            source,
            &span,
            format!("unknown value `{value}` in {context}"),
            format!(
                "expected one of {}",
                expected
                    .iter()
                    .map(|x| format!("`{x}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            help,
        );
    }
    if message.starts_with("missing field ") {
        let key = names.first().copied().unwrap_or("");
        return SpecError::new(
            ErrorKind::MissingKey,
            source,
            &span,
            format!("{context} needs a `{key}` key"),
            format!("no `{key}` here"),
            None,
        );
    }
    let (message, help) = if let Some(rest) = message.strip_prefix("invalid type: ") {
        let (found, expected) = rest.split_once(", expected ").unwrap_or((rest, "?"));
        let plain = |s: &str| {
            let s = s
                .replace("a sequence", "a list [...]")
                .replace("sequence", "list")
                .replace("a map", "a table");
            // serde names Rust types; a spec's reader knows numbers, whole numbers, true/false
            match s.as_str() {
                "f64" | "f32" => "a number".to_string(),
                "u64" | "u32" | "usize" | "i64" | "i32" => "a whole number".to_string(),
                "a boolean" | "bool" => "true or false".to_string(),
                _ => s,
            }
        };
        // a number written as a string ("1"): say so, with the number as it should be
        let quoted_number = found
            .strip_prefix("string \"")
            .and_then(|f| f.strip_suffix('"'))
            .filter(|f| f.trim().parse::<f64>().is_ok())
            .map(str::to_string);
        let (found, expected) = (plain(found), plain(expected));
        let help = match quoted_number {
            Some(n) if expected.contains("number") => {
                format!("write the number without quotes: `{}`", n.trim())
            }
            _ => format!("write {expected} here"),
        };
        (
            format!("wrong type in {context}: found {found}, expected {expected}"),
            Some(help),
        )
    } else if let Some(rest) = message.strip_prefix("wanted ") {
        (
            format!("wrong type in {context}: expected {rest}"),
            Some("write one of the allowed words as a quoted string".into()),
        )
    } else {
        (format!("{message} in {context}"), None)
    };
    SpecError::new(
        ErrorKind::InvalidValue,
        source,
        &span,
        message,
        "this value",
        help,
    )
}
