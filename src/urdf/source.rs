//! The URDF text with its name, byte offset ↔ line:column conversion, and the source map
//! (spans of `<link>` and `<joint>` elements and their attributes) later stages use to
//! point at the URDF.

use std::collections::BTreeMap;
use std::fmt;
use std::sync::Arc;

use miette::{MietteError, MietteSpanContents, NamedSource, SourceCode, SourceSpan, SpanContents};

/// A position in a URDF file, for messages: `file:line:column`, 1-based, the column
/// counted in characters.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Location {
    /// The file path or name the text was loaded under.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters (not bytes).
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// The text of one URDF file and its name (the path for a file on disk).
#[derive(Debug, Clone)]
pub struct SourceFile {
    name: String,
    text: Arc<str>,
    /// Byte offset of the start of each line.
    line_starts: Vec<usize>,
}

impl SourceFile {
    /// Wraps `text`, loaded under `name`.
    pub fn new(name: impl Into<String>, text: impl Into<Arc<str>>) -> SourceFile {
        let text: Arc<str> = text.into();
        let mut line_starts = vec![0];
        line_starts.extend(
            text.bytes()
                .enumerate()
                .filter(|&(_, b)| b == b'\n')
                .map(|(i, _)| i + 1),
        );
        SourceFile {
            name: name.into(),
            text,
            line_starts,
        }
    }

    /// The name (path) the text was loaded under.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The whole text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The text shared, for building diagnostics cheaply.
    pub fn shared_text(&self) -> Arc<str> {
        Arc::clone(&self.text)
    }

    /// The text as a miette source carrying the file name.
    pub(crate) fn named_source(&self) -> NamedSource<SourceText> {
        NamedSource::new(&self.name, SourceText::new(Arc::clone(&self.text)))
    }

    /// The `file:line:column` of a byte offset (clamped to the text; an offset inside a
    /// multi-byte character counts as that character).
    pub fn location(&self, offset: usize) -> Location {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset).max(1);
        let start = self.line_starts[line - 1];
        let column = self
            .text
            .get(start..)
            .map(|rest| {
                rest.char_indices()
                    .take_while(|&(i, _)| i < offset - start)
                    .count()
            })
            .unwrap_or(0)
            + 1;
        Location {
            file: self.name.clone(),
            line,
            column,
        }
    }

    /// The byte offset of a 1-based line and character column (clamped to the text).
    pub(crate) fn offset_of(&self, line: usize, column: usize) -> usize {
        let Some(&start) = self.line_starts.get(line.saturating_sub(1)) else {
            return self.text.len();
        };
        let rest = &self.text[start..];
        rest.char_indices()
            .nth(column.saturating_sub(1))
            .map_or(self.text.len(), |(i, _)| start + i)
    }
}

/// The source text of a diagnostic, as miette reads it: the text itself, except that a
/// snippet from a very long line (a minified file) is cut to a window around the label.
///
/// miette pads a label's underline with `{:width$}`, and a width over 65 535 panics
/// ("Formatting argument out of range"): an error past column 65 535 of one line made
/// rendering the error (every CLI command) panic. Found by fuzzing (`fuzz/README.md`).
#[derive(Clone)]
pub struct SourceText(Arc<str>);

/// A snippet whose lines are all shorter than this (in bytes) is shown as it is.
const LONG_LINE: usize = 4096;
/// Bytes shown on each side of a label on a long line.
const WINDOW: usize = 200;

impl SourceText {
    /// Wraps a shared text.
    pub fn new(text: Arc<str>) -> SourceText {
        SourceText(text)
    }

    /// The whole text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Debug for SourceText {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "SourceText({} bytes)", self.0.len())
    }
}

impl SourceCode for SourceText {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        let text: &'a str = &self.0;
        let contents = text.read_span(span, context_lines_before, context_lines_after)?;
        let data = contents.data();
        let long = data.len() > LONG_LINE
            && data
                .split(|&b| b == b'\n')
                .any(|line| line.len() > LONG_LINE);
        if !long {
            return Ok(contents);
        }
        // one window of the line holding the span's start, around that start
        let at = span.offset().min(text.len());
        let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
        let line_end = text[at..].find('\n').map_or(text.len(), |i| at + i);
        let mut lo = at.saturating_sub(WINDOW).max(line_start);
        let mut hi = (at + span.len().min(WINDOW) + WINDOW).min(line_end);
        while !text.is_char_boundary(lo) {
            lo -= 1;
        }
        while !text.is_char_boundary(hi) {
            hi += 1;
        }
        let line = text[..lo].bytes().filter(|&b| b == b'\n').count();
        let column = text[line_start..lo].chars().count();
        Ok(Box::new(MietteSpanContents::new(
            &text.as_bytes()[lo..hi],
            SourceSpan::from(lo..hi),
            line,
            column,
            1,
        )))
    }
}

/// Spans of one `<link>` or `<joint>` element.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ElementSpans {
    /// The start tag, e.g. `<joint name="knee" type="revolute">`.
    pub element: SourceSpan,
    /// Attribute value spans (without quotes), keyed by a path relative to the element:
    /// `"name"` for its own attributes, `"limit/lower"` or `"inertial/mass/value"` for
    /// attributes of nested elements (the first element of each name).
    pub attributes: BTreeMap<String, SourceSpan>,
}

/// Where each link and joint is defined in the URDF text (first definition of a name).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct SourceMap {
    /// Links by name.
    pub links: BTreeMap<String, ElementSpans>,
    /// Joints by name.
    pub joints: BTreeMap<String, ElementSpans>,
}

impl SourceMap {
    /// The start tag of `<link name=…>`.
    pub fn link_span(&self, name: &str) -> Option<SourceSpan> {
        self.links.get(name).map(|e| e.element)
    }

    /// The start tag of `<joint name=…>`.
    pub fn joint_span(&self, name: &str) -> Option<SourceSpan> {
        self.joints.get(name).map(|e| e.element)
    }

    /// An attribute value of a link or of an element inside it, e.g. `"inertial/mass/value"`.
    pub fn link_attr_span(&self, name: &str, path: &str) -> Option<SourceSpan> {
        self.links.get(name)?.attributes.get(path).copied()
    }

    /// An attribute value of a joint or of an element inside it, e.g. `"limit/lower"`.
    pub fn joint_attr_span(&self, name: &str, path: &str) -> Option<SourceSpan> {
        self.joints.get(name)?.attributes.get(path).copied()
    }
}

/// A byte range as a miette span.
pub(crate) fn span(range: std::ops::Range<usize>) -> SourceSpan {
    SourceSpan::from(range.start..range.end.max(range.start))
}

/// The byte offset just after the `>` closing the start tag that begins at `start`
/// (quotes are skipped, so a `>` inside an attribute value does not count).
pub(crate) fn start_tag_end(text: &str, start: usize) -> usize {
    let bytes = text.as_bytes();
    let mut quote: Option<u8> = None;
    let mut i = start;
    while i < bytes.len() {
        let b = bytes[i];
        match quote {
            Some(q) if b == q => quote = None,
            Some(_) => {}
            None if b == b'"' || b == b'\'' => quote = Some(b),
            None if b == b'>' => return i + 1,
            None => {}
        }
        i += 1;
    }
    bytes.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locations_are_one_based_and_count_characters() {
        let f = SourceFile::new("a.urdf", "ab\nçd\n");
        assert_eq!(f.location(0).to_string(), "a.urdf:1:1");
        assert_eq!(f.location(3).to_string(), "a.urdf:2:1");
        // 'ç' is two bytes: 'd' is at byte 5, column 2
        assert_eq!(f.location(5).to_string(), "a.urdf:2:2");
        assert_eq!(f.offset_of(2, 2), 5);
        assert_eq!(f.location(999).line, 3);
    }

    #[test]
    fn start_tag_end_skips_quoted_gt() {
        let t = r#"<a b="x>y" c='>'>rest"#;
        assert_eq!(&t[start_tag_end(t, 0)..], "rest");
    }
}
