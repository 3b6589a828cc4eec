//! Refusing files that still need xacro: `<xacro:…>` elements, `${…}` substitutions and
//! `$(arg …)`-style commands. A file that only declares `xmlns:xacro` (as xacro's own
//! output does) is plain URDF and passes. Comments are not looked at.

use roxmltree::{Document, Node};

use super::error::UrdfError;
use super::source::{span, SourceFile};

/// Substitution openers of xacro: properties `${…}` and commands `$(…)`.
const OPENERS: [&str; 2] = ["${", "$("];

/// The first xacro construct of the document (with a count of the others), if any.
pub(crate) fn check(file: &SourceFile, doc: &Document<'_>) -> Option<UrdfError> {
    let text = file.text();
    let mut found: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    for node in doc.descendants() {
        if node.is_element() {
            let qname_start = node.range().start + 1;
            let raw_qname = text
                .get(qname_start..)
                .and_then(|t| {
                    t.split(|c: char| c.is_whitespace() || c == '>' || c == '/')
                        .next()
                })
                .unwrap_or("");
            if is_xacro_element(&node, raw_qname) {
                found.push((
                    qname_start - 1..qname_start + raw_qname.len(),
                    format!("the element `<{raw_qname}>`"),
                ));
            }
            for attr in node.attributes() {
                if let Some((range, sub)) = substitution_in(text, attr.range_value()) {
                    found.push((
                        range,
                        format!("the substitution `{sub}` in `{}`", attr.name()),
                    ));
                }
            }
        } else if node.is_text() {
            if let Some((range, sub)) = substitution_in(text, node.range()) {
                found.push((range, format!("the substitution `{sub}`")));
            }
        }
    }
    let (range, what) = found.first()?.clone();
    let construct = match found.len() {
        1 => what,
        2 => format!("{what}, and 1 more xacro construct"),
        n => format!("{what}, and {} more xacro constructs", n - 1),
    };
    Some(error(file, range, construct))
}

/// The xacro error for a construct at `range`.
pub(crate) fn error(
    file: &SourceFile,
    range: std::ops::Range<usize>,
    construct: String,
) -> UrdfError {
    UrdfError::Xacro {
        at: file.location(range.start),
        construct,
        src: file.named_source(),
        span: span(range),
    }
}

fn is_xacro_element(node: &Node<'_, '_>, raw_qname: &str) -> bool {
    raw_qname.starts_with("xacro:")
        || node
            .tag_name()
            .namespace()
            .is_some_and(|ns| ns.contains("ros.org/wiki/xacro"))
}

/// The first `${…}` or `$(…)` substitution in `text[range]`: its range in `text` and its
/// text.
fn substitution_in(
    text: &str,
    range: std::ops::Range<usize>,
) -> Option<(std::ops::Range<usize>, &str)> {
    let raw = text.get(range.clone()).unwrap_or("");
    let (i, sub) = first_substitution(raw)?;
    let start = range.start + i;
    Some((start..start + sub.len(), sub))
}

/// The byte offset and text of the first `${…}` or `$(…)` in `raw` (up to its closing
/// brace, or to the end of `raw` when unclosed).
fn first_substitution(raw: &str) -> Option<(usize, &str)> {
    let i = OPENERS.iter().filter_map(|o| raw.find(o)).min()?;
    let close = if raw[i + 1..].starts_with('{') {
        '}'
    } else {
        ')'
    };
    let end = raw[i..].find(close).map_or(raw.len(), |j| i + j + 1);
    Some((i, &raw[i..end]))
}

#[cfg(test)]
mod tests {
    use super::first_substitution;

    #[test]
    fn finds_substitutions() {
        assert_eq!(first_substitution("0 0 ${l/2}"), Some((4, "${l/2}")));
        assert_eq!(first_substitution("$(arg x) y"), Some((0, "$(arg x)")));
        assert_eq!(first_substitution("${open"), Some((0, "${open")));
        assert_eq!(first_substitution("costs $5"), None);
    }
}
