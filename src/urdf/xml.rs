//! Parsing the text as XML (roxmltree, which keeps byte ranges), with syntax errors
//! turned into positioned diagnostics, and a bound on the element nesting depth.
//!
//! The depth bound protects what reads the text after roxmltree: urdf-rs reads it twice
//! more (RustyXML, then serde-xml-rs), and both recurse once per nested element, so a
//! file nested some ten thousand levels deep overflowed the stack. roxmltree itself
//! builds its tree with an explicit stack (it has no depth limit, and needs none), so
//! the bound is checked on its tree, before anything else sees the text.

use roxmltree::{Document, Error, ParsingOptions};

use super::error::UrdfError;
use super::source::{span, start_tag_end, SourceFile};

/// Deepest element nesting accepted (`<robot>` is level 1). Real URDFs nest about five
/// levels (`robot/link/collision/geometry/mesh`); the bound only stops hostile or broken
/// files before a recursive reader sees them.
pub const MAX_NESTING: usize = 256;

/// Parses `file` as XML. DTDs are allowed (some exporters write one); entity expansion
/// is bounded by roxmltree; elements nested deeper than [`MAX_NESTING`] are refused.
pub(crate) fn parse(file: &SourceFile) -> Result<Document<'_>, Box<UrdfError>> {
    let options = ParsingOptions {
        allow_dtd: true,
        ..ParsingOptions::default()
    };
    let doc = Document::parse_with_options(file.text(), options)
        .map_err(|e| Box::new(syntax_error(file, &e)))?;
    check_depth(file, &doc)?;
    Ok(doc)
}

/// The first element nested deeper than [`MAX_NESTING`], as an error. One pass in
/// document order (parents before children) with each node's depth stored by its id:
/// no recursion here either.
fn check_depth(file: &SourceFile, doc: &Document<'_>) -> Result<(), Box<UrdfError>> {
    let mut depth: Vec<usize> = Vec::new();
    for node in doc.descendants() {
        let id = node.id().get_usize();
        let parent = node.parent().map_or(0, |p| depth[p.id().get_usize()]);
        let d = parent + usize::from(node.is_element());
        if depth.len() <= id {
            depth.resize(id + 1, 0);
        }
        depth[id] = d;
        if d > MAX_NESTING {
            let start = node.range().start;
            let end = start_tag_end(file.text(), start);
            return Err(Box::new(UrdfError::TooDeep {
                at: file.location(start),
                element: node.tag_name().name().to_string(),
                limit: MAX_NESTING,
                src: file.named_source(),
                span: span(start..end),
            }));
        }
    }
    Ok(())
}

fn syntax_error(file: &SourceFile, e: &Error) -> UrdfError {
    let text = file.text();
    let pos = e.pos();
    let mut offset = file.offset_of(pos.row as usize, pos.col as usize);
    if let Error::UnknownNamespace(prefix, _) = e {
        if prefix == "xacro" {
            // roxmltree points just after the `<` of the element
            let start = if offset > 0 && text.as_bytes()[offset - 1] == b'<' {
                offset - 1
            } else {
                offset
            };
            let qname: String = text[start..]
                .trim_start_matches('<')
                .chars()
                .take_while(|c| !c.is_whitespace() && !matches!(c, '>' | '/' | '='))
                .collect();
            let end = (start + 1 + qname.len()).min(text.len());
            return super::xacro::error(
                file,
                start..end,
                format!("`{qname}`, with no `xmlns:xacro` declaration"),
            );
        }
    }
    let message = match e {
        Error::UnexpectedCloseTag(expected, actual, _) => format!(
            "`<{expected}>` is not closed: found `</{actual}>` where `</{expected}>` was expected"
        ),
        Error::UnexpectedEndOfStream | Error::UnclosedRootNode => {
            offset = text.trim_end().len();
            "the file ends before every element is closed (is it truncated?)".to_string()
        }
        Error::NoRootNode => "the file has no root element (expected `<robot>`)".to_string(),
        Error::UnknownNamespace(prefix, _) => {
            format!(
                "the namespace prefix `{prefix}:` is not declared (missing `xmlns:{prefix}=\"…\"`)"
            )
        }
        other => {
            // roxmltree ends its messages with " at row:col"; the location is ours.
            let m = other.to_string();
            let suffix = format!(" at {pos}");
            match m.find(&suffix) {
                Some(i) => format!("{}{}", &m[..i], &m[i + suffix.len()..]),
                None => m,
            }
        }
    };
    let end = text[offset..]
        .chars()
        .next()
        .map_or(offset, |c| offset + c.len_utf8());
    UrdfError::Xml {
        at: file.location(offset),
        message,
        src: file.named_source(),
        span: span(offset..end),
    }
}
