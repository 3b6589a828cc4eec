//! Diagnostics of the spec stage: every problem is a [`SpecError`] pointing at the TOML.

use std::fmt;
use std::sync::Arc;

use miette::{Diagnostic, NamedSource, SourceSpan};

/// A byte range in the spec text.
pub type Span = std::ops::Range<usize>;
use crate::urdf::SourceText;

/// The miette source of the spec text (long lines cut around the label when rendered).
pub type SpecSource = NamedSource<SourceText>;

/// The spec file being read: its name (as given by the caller) and its text, shared by
/// every diagnostic that points into it.
#[derive(Clone)]
pub struct Source {
    name: String,
    text: Arc<str>,
    /// Byte offset of the start of each line (a line:column is a binary search, not a
    /// scan of the text before it).
    line_starts: Arc<[usize]>,
}

impl fmt::Debug for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Source")
            .field("name", &self.name)
            .field("len", &self.text.len())
            .finish()
    }
}

impl Source {
    /// Wraps a file name and its text.
    pub fn new(name: &str, text: &str) -> Source {
        let line_starts: Vec<usize> = std::iter::once(0)
            .chain(
                text.bytes()
                    .enumerate()
                    .filter(|&(_, b)| b == b'\n')
                    .map(|(i, _)| i + 1),
            )
            .collect();
        Source {
            name: name.to_string(),
            text: Arc::from(text),
            line_starts: line_starts.into(),
        }
    }

    /// The file name given to [`super::Spec::from_toml`].
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The full TOML text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// A miette source for diagnostics of later stages that point into the spec.
    pub(crate) fn named_source(&self) -> NamedSource<SourceText> {
        NamedSource::new(self.name.clone(), SourceText::new(self.text.clone()))
            .with_language("toml")
    }

    /// 1-based (line, column) of a byte offset; columns count characters. Offsets past
    /// the end or inside a character are clamped, never a panic.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        // line_starts[0] = 0 ≤ offset, so the line is at least 1
        let line = self.line_starts.partition_point(|&s| s <= offset);
        let line_start = self.line_starts[line - 1];
        let column = self.text[line_start..offset].chars().count() + 1;
        (line, column)
    }

    /// `file:line:column` of a byte offset.
    pub fn location(&self, offset: usize) -> String {
        let (line, column) = self.line_column(offset);
        format!("{}:{line}:{column}", self.name)
    }

    /// Clamps a span to the text so that miette never gets an out-of-range label.
    fn clamp(&self, span: &Span) -> SourceSpan {
        let len = self.text.len();
        let start = span.start.min(len);
        let end = span.end.clamp(start, len);
        SourceSpan::from(start..end)
    }
}

/// What a [`SpecError`] is about; decides its `code(hinfgen::spec::…)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The text is not valid TOML.
    Syntax,
    /// Arrays, inline tables or dotted keys nested deeper than the TOML reader goes.
    TooDeep,
    /// A key the spec format does not know.
    UnknownKey,
    /// A value that is not one of the allowed words (an enum variant).
    UnknownValue,
    /// A value of the wrong TOML type, or otherwise not what the key needs.
    InvalidValue,
    /// A required key is absent.
    MissingKey,
    /// A key that exists, but not for this `kind`.
    KeyNotAllowed,
    /// An arithmetic expression string that does not parse or evaluate.
    Expression,
    /// Two entries with the same name.
    Duplicate,
    /// A link, joint or coordinate name the model does not have.
    UnknownName,
    /// Sizes that do not fit (matrix rows, noise entries, …).
    Dimension,
}

impl ErrorKind {
    /// The diagnostic code's last part (`hinfgen::spec::<this>`).
    pub fn code(&self) -> &'static str {
        match self {
            ErrorKind::Syntax => "syntax",
            ErrorKind::TooDeep => "too_deep",
            ErrorKind::UnknownKey => "unknown_key",
            ErrorKind::UnknownValue => "unknown_value",
            ErrorKind::InvalidValue => "invalid_value",
            ErrorKind::MissingKey => "missing_key",
            ErrorKind::KeyNotAllowed => "key_not_allowed",
            ErrorKind::Expression => "expression",
            ErrorKind::Duplicate => "duplicate",
            ErrorKind::UnknownName => "unknown_name",
            ErrorKind::Dimension => "dimension",
        }
    }
}

/// One problem in a spec file, with its place in the TOML.
///
/// Display reads `file:line:column: message`; as a miette [`Diagnostic`] it carries a
/// `code(hinfgen::spec::…)` named by its [`ErrorKind`], a help line, the source and a
/// labelled span (a duplicate name also labels its first use).
#[derive(Debug, Clone)]
pub struct SpecError {
    kind: ErrorKind,
    /// The message, without location.
    message: String,
    /// `file:line:column` of the span start.
    location: String,
    /// The spec text.
    src: NamedSource<SourceText>,
    /// The labelled span and its label.
    span: SourceSpan,
    label: String,
    /// The first use of a duplicated name.
    first: Option<SourceSpan>,
    help: Option<String>,
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.location, self.message)
    }
}

impl std::error::Error for SpecError {}

impl Diagnostic for SpecError {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(format!("hinfgen::spec::{}", self.kind.code())))
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h.as_str()) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.src)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        let main = miette::LabeledSpan::new_with_span(Some(self.label.clone()), self.span);
        let first = self
            .first
            .map(|f| miette::LabeledSpan::new_with_span(Some("first used here".into()), f));
        Some(Box::new(std::iter::once(main).chain(first)))
    }
}

impl SpecError {
    pub(crate) fn new(
        kind: ErrorKind,
        source: &Source,
        span: &Span,
        message: impl Into<String>,
        label: impl Into<String>,
        help: Option<String>,
    ) -> SpecError {
        SpecError {
            kind,
            message: message.into(),
            location: source.location(span.start),
            src: source.named_source(),
            span: source.clamp(span),
            label: label.into(),
            first: None,
            help,
        }
    }

    /// A duplicate-name error with a second label on the first use.
    pub(crate) fn duplicate(
        source: &Source,
        span: &Span,
        first: &Span,
        message: impl Into<String>,
        help: Option<String>,
    ) -> SpecError {
        let mut e = SpecError::new(
            ErrorKind::Duplicate,
            source,
            span,
            message,
            "used again here",
            help,
        );
        e.first = Some(source.clamp(first));
        e
    }

    /// What the error is about.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The message without the location prefix.
    pub fn message(&self) -> &str {
        &self.message
    }

    /// `file:line:column` of the start of the labelled span.
    pub fn location(&self) -> &str {
        &self.location
    }

    /// 1-based line of the labelled span.
    pub fn line(&self) -> usize {
        self.line_column().0
    }

    /// 1-based (line, column) of the labelled span, parsed back from [`Self::location`].
    pub fn line_column(&self) -> (usize, usize) {
        let mut it = self.location.rsplitn(3, ':');
        let column = it.next().and_then(|c| c.parse().ok()).unwrap_or(0);
        let line = it.next().and_then(|l| l.parse().ok()).unwrap_or(0);
        (line, column)
    }

    /// The labelled byte range in the TOML text.
    pub fn span(&self) -> Span {
        self.span.offset()..self.span.offset() + self.span.len()
    }

    /// The help line, if any (e.g. a "did you mean `…`?").
    pub fn help_text(&self) -> Option<&str> {
        self.help.as_deref()
    }
}

/// Every problem found in one spec file (never empty when returned as an error).
///
/// Display lists each problem on its own line; as a [`Diagnostic`] the problems are
/// `related` diagnostics so that miette renders all of them.
#[derive(Debug, Clone, thiserror::Error, Diagnostic)]
#[error("{}", render(.file, .errors))]
#[diagnostic(code(hinfgen::spec::invalid))]
pub struct SpecErrors {
    /// The file name.
    pub file: String,
    /// The problems, in the order of the file.
    #[related]
    pub errors: Vec<SpecError>,
}

fn render(file: &str, errors: &[SpecError]) -> String {
    let mut s = match errors.len() {
        1 => format!("1 problem in spec `{file}`:"),
        n => format!("{n} problems in spec `{file}`:"),
    };
    for e in errors {
        s.push_str("\n  ");
        s.push_str(&e.to_string());
    }
    s
}

impl SpecErrors {
    /// Sorts the problems by position so that they read in file order.
    pub(crate) fn new(file: &str, mut errors: Vec<SpecError>) -> SpecErrors {
        errors.sort_by_key(|e| e.span().start);
        SpecErrors {
            file: file.to_string(),
            errors,
        }
    }

    /// The problems.
    pub fn iter(&self) -> std::slice::Iter<'_, SpecError> {
        self.errors.iter()
    }

    /// Number of problems.
    pub fn len(&self) -> usize {
        self.errors.len()
    }

    /// Whether there are none (never true for a returned error).
    pub fn is_empty(&self) -> bool {
        self.errors.is_empty()
    }
}

/// Collects problems while a stage keeps going.
#[derive(Debug)]
pub(crate) struct Sink<'a> {
    pub source: &'a Source,
    pub errors: Vec<SpecError>,
}

impl<'a> Sink<'a> {
    pub fn new(source: &'a Source) -> Sink<'a> {
        Sink {
            source,
            errors: Vec::new(),
        }
    }

    /// Records a problem.
    pub fn push(
        &mut self,
        kind: ErrorKind,
        span: &Span,
        message: impl Into<String>,
        label: impl Into<String>,
        help: Option<String>,
    ) {
        let e = SpecError::new(kind, self.source, span, message, label, help);
        self.errors.push(e);
    }

    /// Records a ready-made problem.
    pub(crate) fn add(&mut self, e: SpecError) {
        self.errors.push(e);
    }

    pub(crate) fn into_result<T>(self, value: T) -> Result<T, SpecErrors> {
        if self.errors.is_empty() {
            Ok(value)
        } else {
            Err(SpecErrors::new(self.source.name(), self.errors))
        }
    }
}
