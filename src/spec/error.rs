//! Diagnostics of the spec stage: every problem is a [`SpecError`] pointing at the TOML.

use std::fmt;
use std::sync::Arc;

use miette::{Diagnostic, NamedSource, SourceSpan};

use super::types::Span;

/// The spec file being read: its name (as given by the caller) and its text, shared by
/// every diagnostic that points into it.
#[derive(Clone)]
pub struct Source {
    name: String,
    text: Arc<str>,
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
        Source {
            name: name.to_string(),
            text: Arc::from(text),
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
    pub fn named_source(&self) -> NamedSource<Arc<str>> {
        NamedSource::new(self.name.clone(), self.text.clone()).with_language("toml")
    }

    /// 1-based (line, column) of a byte offset; columns count characters. Offsets past
    /// the end or inside a character are clamped, never a panic.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() + 1;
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

/// One problem in a spec file, with its place in the TOML.
///
/// Display reads `file:line:column: message`; as a miette [`Diagnostic`] it carries a
/// `code(hinfgen::spec::…)`, a help line, the source and a labelled span.
#[derive(Debug, Clone, thiserror::Error, Diagnostic)]
#[non_exhaustive]
pub enum SpecError {
    /// The text is not valid TOML.
    #[error("{location}: {message}")]
    #[diagnostic(code(hinfgen::spec::syntax))]
    Syntax {
        /// The message, without location.
        message: String,
        /// `file:line:column` of the span start.
        location: String,
        /// The spec text.
        #[source_code]
        src: NamedSource<Arc<str>>,
        /// The labelled span.
        #[label("{label}")]
        span: SourceSpan,
        /// The label text.
        label: String,
        /// The help line.
        #[help]
        help: Option<String>,
    },
    /// A key the spec format does not know.
    #[error("{location}: {message}")]
    #[diagnostic(code(hinfgen::spec::unknown_key))]
    UnknownKey {
        /// The message, without location.
        message: String,
        /// `file:line:column` of the span start.
        location: String,
        /// The spec text.
        #[source_code]
        src: NamedSource<Arc<str>>,
        /// The labelled span.
        #[label("{label}")]
        span: SourceSpan,
        /// The label text.
        label: String,
        /// The help line.
        #[help]
        help: Option<String>,
    },
    /// A value that is not one of the allowed words.
    #[error("{location}: {message}")]
    #[diagnostic(code(hinfgen::spec::unknown_value))]
    UnknownValue {
        /// The message, without location.
        message: String,
        /// `file:line:column` of the span start.
        location: String,
        /// The spec text.
        #[source_code]
        src: NamedSource<Arc<str>>,
        /// The labelled span.
        #[label("{label}")]
        span: SourceSpan,
        /// The label text.
        label: String,
        /// The help line.
        #[help]
        help: Option<String>,
    },
    /// A value of the wrong type or out of its range.
    #[error("{location}: {message}")]
    #[diagnostic(code(hinfgen::spec::invalid_value))]
    InvalidValue {
        /// The message, without location.
        message: String,
        /// `file:line:column` of the span start.
        location: String,
        /// The spec text.
        #[source_code]
        src: NamedSource<Arc<str>>,
        /// The labelled span.
        #[label("{label}")]
        span: SourceSpan,
        /// The label text.
        label: String,
        /// The help line.
        #[help]
        help: Option<String>,
    },
    /// A required key is absent.
    #[error("{location}: {message}")]
    #[diagnostic(code(hinfgen::spec::missing_key))]
    MissingKey {
        /// The message, without location.
        message: String,
        /// `file:line:column` of the span start.
        location: String,
        /// The spec text.
        #[source_code]
        src: NamedSource<Arc<str>>,
        /// The labelled span.
        #[label("{label}")]
        span: SourceSpan,
        /// The label text.
        label: String,
        /// The help line.
        #[help]
        help: Option<String>,
    },
    /// A key that does not apply to this `kind`.
    #[error("{location}: {message}")]
    #[diagnostic(code(hinfgen::spec::key_not_allowed))]
    KeyNotAllowed {
        /// The message, without location.
        message: String,
        /// `file:line:column` of the span start.
        location: String,
        /// The spec text.
        #[source_code]
        src: NamedSource<Arc<str>>,
        /// The labelled span.
        #[label("{label}")]
        span: SourceSpan,
        /// The label text.
        label: String,
        /// The help line.
        #[help]
        help: Option<String>,
    },
    /// An expression string that does not parse or evaluate.
    #[error("{location}: {message}")]
    #[diagnostic(code(hinfgen::spec::expression))]
    Expression {
        /// The message, without location.
        message: String,
        /// `file:line:column` of the span start.
        location: String,
        /// The spec text.
        #[source_code]
        src: NamedSource<Arc<str>>,
        /// The labelled span.
        #[label("{label}")]
        span: SourceSpan,
        /// The label text.
        label: String,
        /// The help line.
        #[help]
        help: Option<String>,
    },
    /// Two entries share a name.
    #[error("{location}: {message}")]
    #[diagnostic(code(hinfgen::spec::duplicate))]
    Duplicate {
        /// The message, without location.
        message: String,
        /// `file:line:column` of the span start.
        location: String,
        /// The spec text.
        #[source_code]
        src: NamedSource<Arc<str>>,
        /// The labelled span.
        #[label("{label}")]
        span: SourceSpan,
        /// The label text.
        label: String,
        /// The first use of a duplicated name.
        #[label("first used here")]
        first: Option<SourceSpan>,
        /// The help line.
        #[help]
        help: Option<String>,
    },
    /// A name the model does not have.
    #[error("{location}: {message}")]
    #[diagnostic(code(hinfgen::spec::unknown_name))]
    UnknownName {
        /// The message, without location.
        message: String,
        /// `file:line:column` of the span start.
        location: String,
        /// The spec text.
        #[source_code]
        src: NamedSource<Arc<str>>,
        /// The labelled span.
        #[label("{label}")]
        span: SourceSpan,
        /// The label text.
        label: String,
        /// The help line.
        #[help]
        help: Option<String>,
    },
    /// Sizes that do not fit.
    #[error("{location}: {message}")]
    #[diagnostic(code(hinfgen::spec::dimension))]
    Dimension {
        /// The message, without location.
        message: String,
        /// `file:line:column` of the span start.
        location: String,
        /// The spec text.
        #[source_code]
        src: NamedSource<Arc<str>>,
        /// The labelled span.
        #[label("{label}")]
        span: SourceSpan,
        /// The label text.
        label: String,
        /// The help line.
        #[help]
        help: Option<String>,
    },
}

impl SpecError {
    /// Builds an error of `kind` at `span` of `source`.
    pub(crate) fn new(
        kind: ErrorKind,
        source: &Source,
        span: &Span,
        message: impl Into<String>,
        label: impl Into<String>,
        help: Option<String>,
    ) -> SpecError {
        let message = message.into();
        let location = source.location(span.start);
        let src = source.named_source();
        let span_ = source.clamp(span);
        let label = label.into();
        match kind {
            ErrorKind::Syntax => SpecError::Syntax {
                message,
                location,
                src,
                span: span_,
                label,
                help,
            },
            ErrorKind::UnknownKey => SpecError::UnknownKey {
                message,
                location,
                src,
                span: span_,
                label,
                help,
            },
            ErrorKind::UnknownValue => SpecError::UnknownValue {
                message,
                location,
                src,
                span: span_,
                label,
                help,
            },
            ErrorKind::InvalidValue => SpecError::InvalidValue {
                message,
                location,
                src,
                span: span_,
                label,
                help,
            },
            ErrorKind::MissingKey => SpecError::MissingKey {
                message,
                location,
                src,
                span: span_,
                label,
                help,
            },
            ErrorKind::KeyNotAllowed => SpecError::KeyNotAllowed {
                message,
                location,
                src,
                span: span_,
                label,
                help,
            },
            ErrorKind::Expression => SpecError::Expression {
                message,
                location,
                src,
                span: span_,
                label,
                help,
            },
            ErrorKind::Duplicate => SpecError::Duplicate {
                message,
                location,
                src,
                span: span_,
                label,
                first: None,
                help,
            },
            ErrorKind::UnknownName => SpecError::UnknownName {
                message,
                location,
                src,
                span: span_,
                label,
                help,
            },
            ErrorKind::Dimension => SpecError::Dimension {
                message,
                location,
                src,
                span: span_,
                label,
                help,
            },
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
        if let SpecError::Duplicate { first: f, .. } = &mut e {
            *f = Some(source.clamp(first));
        }
        e
    }

    /// What the error is about.
    pub fn kind(&self) -> ErrorKind {
        match self {
            SpecError::Syntax { .. } => ErrorKind::Syntax,
            SpecError::UnknownKey { .. } => ErrorKind::UnknownKey,
            SpecError::UnknownValue { .. } => ErrorKind::UnknownValue,
            SpecError::InvalidValue { .. } => ErrorKind::InvalidValue,
            SpecError::MissingKey { .. } => ErrorKind::MissingKey,
            SpecError::KeyNotAllowed { .. } => ErrorKind::KeyNotAllowed,
            SpecError::Expression { .. } => ErrorKind::Expression,
            SpecError::Duplicate { .. } => ErrorKind::Duplicate,
            SpecError::UnknownName { .. } => ErrorKind::UnknownName,
            SpecError::Dimension { .. } => ErrorKind::Dimension,
        }
    }

    fn parts(&self) -> (&str, &str, &SourceSpan, &Option<String>) {
        match self {
            SpecError::Syntax {
                message,
                location,
                span,
                help,
                ..
            }
            | SpecError::UnknownKey {
                message,
                location,
                span,
                help,
                ..
            }
            | SpecError::UnknownValue {
                message,
                location,
                span,
                help,
                ..
            }
            | SpecError::InvalidValue {
                message,
                location,
                span,
                help,
                ..
            }
            | SpecError::MissingKey {
                message,
                location,
                span,
                help,
                ..
            }
            | SpecError::KeyNotAllowed {
                message,
                location,
                span,
                help,
                ..
            }
            | SpecError::Expression {
                message,
                location,
                span,
                help,
                ..
            }
            | SpecError::Duplicate {
                message,
                location,
                span,
                help,
                ..
            }
            | SpecError::UnknownName {
                message,
                location,
                span,
                help,
                ..
            }
            | SpecError::Dimension {
                message,
                location,
                span,
                help,
                ..
            } => (message, location, span, help),
        }
    }

    /// The message without the location prefix.
    pub fn message(&self) -> &str {
        self.parts().0
    }

    /// `file:line:column` of the start of the labelled span.
    pub fn location(&self) -> &str {
        self.parts().1
    }

    /// 1-based line of the labelled span.
    pub fn line(&self) -> usize {
        self.line_column().0
    }

    /// 1-based (line, column) of the labelled span, parsed back from [`Self::location`].
    pub fn line_column(&self) -> (usize, usize) {
        let mut it = self.location().rsplitn(3, ':');
        let column = it.next().and_then(|c| c.parse().ok()).unwrap_or(0);
        let line = it.next().and_then(|l| l.parse().ok()).unwrap_or(0);
        (line, column)
    }

    /// The labelled byte range in the TOML text.
    pub fn span(&self) -> Span {
        let s = self.parts().2;
        s.offset()..s.offset() + s.len()
    }

    /// The help line, if any (e.g. a "did you mean `…`?").
    pub fn help_text(&self) -> Option<&str> {
        self.parts().3.as_deref()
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
    pub fn add(&mut self, e: SpecError) {
        self.errors.push(e);
    }

    pub fn into_result<T>(self, value: T) -> Result<T, SpecErrors> {
        if self.errors.is_empty() {
            Ok(value)
        } else {
            Err(SpecErrors::new(self.source.name(), self.errors))
        }
    }
}
