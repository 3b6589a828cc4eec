//! Parsing the text as XML (roxmltree, which keeps byte ranges), with syntax errors
//! turned into positioned diagnostics.

use roxmltree::{Document, Error, ParsingOptions};

use super::error::UrdfError;
use super::source::{span, SourceFile};

/// Parses `file` as XML. DTDs are allowed (some exporters write one); entity expansion
/// is bounded by roxmltree.
pub(crate) fn parse(file: &SourceFile) -> Result<Document<'_>, Box<UrdfError>> {
    let options = ParsingOptions {
        allow_dtd: true,
        ..ParsingOptions::default()
    };
    Document::parse_with_options(file.text(), options).map_err(|e| Box::new(syntax_error(file, &e)))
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
