//! The values the tables share: numbers and expressions, point lists, names, linear
//! combinations of states, matrices, positive options; and the checks every table makes
//! (a missing key, a key its kind does not use, names used twice).

use std::collections::BTreeMap;

use toml::Spanned;

use super::Parser;
use crate::spec::error::{ErrorKind, SpecError};
use crate::spec::expr;
use crate::spec::raw::{Expr, Numbers};
use crate::spec::types::*;

/// `s`, or its first 40 characters and `…` when longer (a message quotes the text it is
/// about; the label shows the place).
fn abbreviate(s: &str) -> String {
    crate::spec::suggest::shorten(s)
}

/// A name as written, with its span.
pub(super) fn name_of(s: &Spanned<String>) -> Name {
    Name {
        name: s.get_ref().clone(),
        span: s.span(),
    }
}

impl Parser<'_> {
    /// Evaluates a number or expression string; errors point inside the string.
    pub(super) fn number(
        &mut self,
        e: &Spanned<Expr>,
        fallback: &Span,
        context: &str,
    ) -> Option<Number> {
        let span = if e.span() == (0..0) {
            fallback.clone()
        } else {
            e.span()
        };
        match e.get_ref() {
            Expr::Number(v) if v.is_finite() => Some(Number { value: *v, span }),
            Expr::Number(_) => {
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &span,
                    format!("{context}: the number is not finite"),
                    "not finite",
                    Some("use a finite number".into()),
                );
                None
            }
            Expr::Text(s) => match expr::eval(s) {
                Ok(value) => Some(Number { value, span }),
                Err(err) => {
                    let inner = self.inside_string(&span, s, &err.span);
                    self.sink.push(
                        ErrorKind::Expression,
                        &inner,
                        format!(
                            "{context}: bad expression \"{}\": {}",
                            abbreviate(s),
                            err.message
                        ),
                        err.message.clone(),
                        Some(
                            "write a number, `pi`, + - * /, and parentheses, e.g. \"-2*pi/3\""
                                .into(),
                        ),
                    );
                    None
                }
            },
        }
    }

    /// Maps a byte range inside a string's content to the file, when the literal has no
    /// escapes (otherwise the whole literal).
    fn inside_string(&self, literal: &Span, content: &str, inner: &Span) -> Span {
        let text = self.source().text();
        let Some(raw) = text.get(literal.clone()) else {
            return literal.clone();
        };
        let quote = if raw.starts_with("\"\"\"") || raw.starts_with("'''") {
            3
        } else if raw.starts_with('"') || raw.starts_with('\'') {
            1
        } else {
            return literal.clone();
        };
        let start = literal.start + quote;
        match text.get(start..start + content.len()) {
            Some(c) if c == content && inner.end <= content.len() => {
                let end = (start + inner.end).max(start + inner.start);
                // An empty range at the end still gets a visible caret on the closing quote.
                if inner.start == inner.end {
                    return start + inner.start..start + inner.start + 1;
                }
                start + inner.start..end
            }
            _ => literal.clone(),
        }
    }

    pub(super) fn vec3(&mut self, v: &Numbers, context: &str) -> Option<[f64; 3]> {
        let items = v.get_ref();
        if items.len() != 3 {
            self.sink.push(
                ErrorKind::Dimension,
                &v.span(),
                format!("{context} needs 3 numbers [x, y, z], found {}", items.len()),
                format!("{} numbers", items.len()),
                None,
            );
            return None;
        }
        let n = self.numbers(items, &v.span(), context)?;
        Some([n[0], n[1], n[2]])
    }

    /// The values of `items` (each evaluated, every error reported), or `None` if one is
    /// not a number.
    pub(super) fn numbers(
        &mut self,
        items: &[Spanned<Expr>],
        fallback: &Span,
        context: &str,
    ) -> Option<Vec<f64>> {
        let mut out = Vec::with_capacity(items.len());
        let mut ok = true;
        for e in items {
            match self.number(e, fallback, context) {
                Some(n) => out.push(n.value),
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    pub(super) fn name(
        &mut self,
        n: &Option<Spanned<String>>,
        table: &Span,
        context: &str,
        key: &str,
    ) -> Option<Name> {
        match n {
            Some(s) if s.get_ref().trim().is_empty() => {
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &s.span(),
                    format!("{context}: `{key}` is empty"),
                    "empty",
                    None,
                );
                None
            }
            Some(s) => Some(name_of(s)),
            None => {
                self.missing(
                    table,
                    context,
                    &format!("a `{key}` key"),
                    &format!("`{key}`"),
                    None,
                );
                None
            }
        }
    }

    /// The table's `kind`, which it needs (`help` names the kinds).
    pub(super) fn kind<K: Copy>(
        &mut self,
        kind: &Option<Spanned<K>>,
        table: &Span,
        context: &str,
        help: &str,
    ) -> Option<K> {
        match kind {
            Some(k) => Some(*k.get_ref()),
            None => {
                self.missing(table, context, "a `kind` key", "`kind`", Some(help));
                None
            }
        }
    }

    /// A key (or keys) `table` needs and does not have, reported at its header: "`context`
    /// needs `what`", labelled "no `keys` in this table".
    pub(super) fn missing(
        &mut self,
        table: &Span,
        context: &str,
        what: &str,
        keys: &str,
        help: Option<&str>,
    ) {
        let head = self.header_span(table);
        self.sink.push(
            ErrorKind::MissingKey,
            &head,
            format!("{context} needs {what}"),
            format!("no {keys} in this table"),
            help.map(str::to_string),
        );
    }

    /// The first line of a table (its header or first key), for "missing key" labels.
    fn header_span(&self, table: &Span) -> Span {
        let text = self.source().text();
        let start = table.start.min(text.len());
        // Back up to the `[[…]]` header when the span starts after it.
        let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
        let prev = text[..line_start.saturating_sub(1)]
            .rfind('\n')
            .map_or(0, |i| i + 1);
        let prev_line = text.get(prev..line_start).unwrap_or("");
        let s = if start == line_start && prev_line.trim_start().starts_with('[') {
            prev
        } else {
            start
        };
        let end = text[s..].find('\n').map_or(text.len(), |i| s + i);
        s..end.max(s)
    }

    pub(super) fn not_allowed<T>(&mut self, v: &Option<Spanned<T>>, key: &str, what: &str) {
        if let Some(v) = v {
            self.sink.push(
                ErrorKind::KeyNotAllowed,
                &v.span(),
                format!("`{key}` does not apply to {what}"),
                "not used by this kind",
                Some("remove it, or change `kind`".into()),
            );
        }
    }

    pub(super) fn unique(&mut self, names: &[Name], what: &str) {
        let mut first: BTreeMap<&str, &Name> = BTreeMap::new();
        let mut dups = Vec::new();
        for n in names {
            if let Some(f) = first.get(n.name.as_str()) {
                dups.push((n.clone(), (*f).clone()));
            } else {
                first.insert(&n.name, n);
            }
        }
        for (n, f) in dups {
            let e = SpecError::duplicate(
                self.source(),
                &n.span,
                &f.span,
                format!("two {what}s are named `{}`", n.name),
                Some(format!("give each {what} its own name")),
            );
            self.sink.add(e);
        }
    }

    /// Linear-combination terms from `{ "q.<coordinate>" = c, … }`.
    pub(super) fn terms(
        &mut self,
        m: &BTreeMap<Spanned<String>, Spanned<Expr>>,
        fallback: &Span,
        ctx: &str,
    ) -> Option<Vec<Term>> {
        let mut out = Vec::new();
        let mut ok = true;
        for (k, v) in m {
            let key = k.get_ref();
            let (part, coordinate) = match key.split_once('.') {
                Some(("q", c)) if !c.is_empty() => (StatePart::Position, c),
                Some(("v", c)) if !c.is_empty() => (StatePart::Velocity, c),
                _ => {
                    self.sink.push(
                        ErrorKind::InvalidValue,
                        &k.span(),
                        format!("{ctx}: `{key}` is not a state name"),
                        "expected `q.<coordinate>` or `v.<coordinate>`",
                        Some(format!(
                            "write \"q.{0}\" for a position or \"v.{0}\" for a velocity",
                            key.trim_start_matches("q.").trim_start_matches("v.")
                        )),
                    );
                    ok = false;
                    continue;
                }
            };
            let Some(n) = self.number(v, fallback, &format!("{ctx} `{key}`")) else {
                ok = false;
                continue;
            };
            out.push(Term {
                part,
                coordinate: coordinate.to_string(),
                coefficient: n.value,
                span: k.span(),
            });
        }
        out.sort_by_key(|t| t.span.start);
        ok.then_some(out)
    }

    pub(super) fn matrix(
        &mut self,
        m: &[Vec<f64>],
        span: &Span,
        ctx: &str,
    ) -> Option<Vec<Vec<f64>>> {
        let cols = m.first().map_or(0, Vec::len);
        if m.is_empty() || cols == 0 {
            self.sink.push(
                ErrorKind::Dimension,
                span,
                format!("{ctx} is an empty matrix"),
                "empty",
                Some("write rows of numbers, e.g. [[1.0, 0.0]]".into()),
            );
            return None;
        }
        if let Some(i) = m.iter().position(|r| r.len() != cols) {
            self.sink.push(
                ErrorKind::Dimension,
                span,
                format!(
                    "{ctx}: row {} has {} entries but row 1 has {cols}",
                    i + 1,
                    m[i].len()
                ),
                "ragged matrix",
                Some("every row needs the same number of entries".into()),
            );
            return None;
        }
        if m.iter().flatten().any(|x| !x.is_finite()) {
            self.sink.push(
                ErrorKind::InvalidValue,
                span,
                format!("{ctx} has an entry that is not finite"),
                "not finite",
                None,
            );
            return None;
        }
        Some(m.to_vec())
    }

    pub(super) fn positive(
        &mut self,
        v: &Option<Spanned<f64>>,
        ctx: &str,
        allow_zero: bool,
    ) -> Option<Option<f64>> {
        let Some(v) = v else { return Some(None) };
        let x = *v.get_ref();
        let ok = x.is_finite() && (x > 0.0 || (allow_zero && x == 0.0));
        if !ok {
            let want = if allow_zero { "≥ 0" } else { "> 0" };
            self.sink.push(
                ErrorKind::InvalidValue,
                &v.span(),
                format!("{ctx} must be a finite number {want}, found {x}"),
                format!("must be {want}"),
                None,
            );
            return None;
        }
        Some(Some(x))
    }
}
