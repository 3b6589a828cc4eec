//! TOML text → [`Spec`]: reads each section on its own (so one bad section does not hide
//! the problems of the others), maps serde's messages to diagnostics with suggestions,
//! and checks everything that does not need the model.

use std::collections::BTreeMap;

use serde::de::DeserializeOwned;
use toml::de::{DeTable, DeValue, ValueDeserializer};
use toml::Spanned;

use super::error::{ErrorKind, Sink, Source, SpecError, SpecErrors};
use super::expr;
use super::raw::*;
use super::suggest;
use super::types::*;

/// Top-level keys, in the order the reference documents them.
pub const TOP_LEVEL_KEYS: &[&str] = &[
    "base",
    "gravity",
    "actuated",
    "constraint",
    "operating_point",
    "sensor",
    "disturbance",
    "loads",
    "load",
    "output",
    "linearization",
    "synthesis",
    "codegen",
];

const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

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

/// Parses a spec; see [`Spec::from_toml`].
pub fn parse(file_name: &str, text: &str) -> Result<Spec, SpecErrors> {
    let source = Source::new(file_name, text);
    let mut sink = Sink::new(&source);
    let (root, syntax) = DeTable::parse_recoverable(text);
    if !syntax.is_empty() {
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
        return Err(SpecErrors::new(source.name(), sink.errors));
    }
    let mut p = Parser {
        sink,
        spec: Spec {
            source: source.clone(),
            base: Base::default(),
            base_span: None,
            gravity: DEFAULT_GRAVITY,
            key_spans: Default::default(),
            constraints: Vec::new(),
            actuated: Vec::new(),
            operating_point: OperatingPoint::default(),
            sensors: Vec::new(),
            disturbances: Vec::new(),
            loads: Loads::default(),
            output: Output::default(),
            linearization: Linearization::default(),
            synthesis: Synthesis::default(),
            codegen: Codegen::default(),
        },
        seen_actuated: false,
        seen_sensor: false,
        seen_disturbance: false,
    };
    let root_span = root.span();
    let end = root_span.end.min(text.len());
    for (key, value) in root.into_inner() {
        p.top_level(key, value);
    }
    if !p.seen_actuated {
        p.sink.push(
            ErrorKind::MissingKey,
            &(0..0),
            "the spec has no `actuated` list",
            "expected `actuated = [\"joint\", …]` in this file",
            Some("list the joints whose torque the controller sets, in the order of u".into()),
        );
    }
    // A `[[sensor]]` section whose entries all had errors has been reported already.
    if p.spec.sensors.is_empty() && !p.seen_sensor {
        p.sink.push(
            ErrorKind::MissingKey,
            &(end..end),
            "the spec has no `[[sensor]]`",
            "an observer needs at least one measurement",
            Some("add e.g. `[[sensor]]\nname = \"q1\"\nrow = { \"q.joint1\" = 1.0 }`".into()),
        );
    }
    if p.spec.disturbances.is_empty() && !p.seen_disturbance {
        p.sink.push(
            ErrorKind::MissingKey,
            &(end..end),
            "the spec has no `[[disturbance]]`",
            "an H∞ design needs at least one disturbance input w",
            Some(
                "add e.g. `[[disturbance]]\nname = \"push\"\nkind = \"force\"\nlink = \"…\"\ndirection = [1, 0, 0]`"
                    .into(),
            ),
        );
    }
    p.output_dimensions();
    let Parser { sink, spec, .. } = p;
    sink.into_result(spec)
}

/// `s`, or its first 40 characters and `…` when longer (a message quotes the text it is
/// about; the label shows the place).
fn abbreviate(s: &str) -> String {
    match s.char_indices().nth(40) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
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
fn de_error(source: &Source, e: &toml::de::Error, context: &str, fallback: &Span) -> SpecError {
    let message = first_line(e.message());
    let span = e.span().unwrap_or_else(|| fallback.clone());
    let names = backticked(&message);
    if message.starts_with("unknown field ") {
        let key = names.first().copied().unwrap_or("");
        let expected: Vec<&str> = names.iter().skip(1).copied().collect();
        let help = suggest::help(key, expected.iter().copied(), "the keys of this table");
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
        let value = names.first().copied().unwrap_or("");
        let expected: Vec<&str> = names.iter().skip(1).copied().collect();
        let help = suggest::help(value, expected.iter().copied(), "the allowed values");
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
            s.replace("a sequence", "a list [...]")
                .replace("sequence", "list")
                .replace("a map", "a table")
        };
        let (found, expected) = (plain(found), plain(expected));
        (
            format!("wrong type in {context}: found {found}, expected {expected}"),
            Some(format!("write {expected} here")),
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

struct Parser<'a> {
    sink: Sink<'a>,
    spec: Spec,
    seen_actuated: bool,
    /// Whether a `[[sensor]]` / `[[disturbance]]` section was present (even with errors).
    seen_sensor: bool,
    seen_disturbance: bool,
}

impl Parser<'_> {
    fn source(&self) -> &Source {
        self.sink.source
    }

    fn de<T: DeserializeOwned>(&mut self, value: Spanned<DeValue<'_>>, context: &str) -> Option<T> {
        let span = value.span();
        match T::deserialize(ValueDeserializer::from(value)) {
            Ok(t) => Some(t),
            Err(e) => {
                let err = de_error(self.source(), &e, context, &span);
                self.sink.add(err);
                None
            }
        }
    }

    fn top_level(&mut self, key: Spanned<std::borrow::Cow<'_, str>>, value: Spanned<DeValue<'_>>) {
        let key_span = key.span();
        self.spec
            .key_spans
            .entry(key.get_ref().to_string())
            .or_insert_with(|| key_span.clone());
        match key.get_ref().as_ref() {
            "base" => {
                if let Some(b) = self.de::<Spanned<Base>>(value, "`base`") {
                    self.spec.base_span = Some(b.span());
                    self.spec.base = *b.get_ref();
                }
            }
            "gravity" => {
                if let Some(g) = self.de::<Numbers>(value, "`gravity`") {
                    if let Some(g) = self.vec3(&g, "`gravity`") {
                        self.spec.gravity = g;
                    }
                }
            }
            "actuated" => {
                self.seen_actuated = true;
                if let Some(a) = self.de::<Spanned<Vec<Spanned<String>>>>(value, "`actuated`") {
                    self.actuated(a);
                }
            }
            "constraint" => {
                let items = self.tables(value, "constraint", Self::constraint);
                self.spec.constraints.extend(items);
                let names: Vec<Name> = self
                    .spec
                    .constraints
                    .iter()
                    .map(|c| c.name.clone())
                    .collect();
                self.unique(&names, "constraint");
            }
            "operating_point" => {
                if let Some(raw) = self.de::<RawOperatingPoint>(value, "[operating_point]") {
                    self.operating_point(raw);
                }
            }
            "sensor" => {
                self.seen_sensor = true;
                let items = self.tables(value, "sensor", Self::sensor);
                self.spec.sensors.extend(items);
                let names: Vec<Name> = self.spec.sensors.iter().map(|c| c.name.clone()).collect();
                self.unique(&names, "sensor");
            }
            "disturbance" => {
                self.seen_disturbance = true;
                let items = self.tables(value, "disturbance", Self::disturbance);
                self.spec.disturbances.extend(items);
                let names: Vec<Name> = self
                    .spec
                    .disturbances
                    .iter()
                    .map(|c| c.name.clone())
                    .collect();
                self.unique(&names, "disturbance");
            }
            "loads" => {
                if let Some(raw) = self.de::<RawLoads>(value, "[loads]") {
                    if let Some(e) = raw.estimate {
                        self.spec.loads.estimate = *e.get_ref();
                    }
                    if let Some(u) = raw.unit {
                        let v = *u.get_ref();
                        if v.is_finite() && v > 0.0 {
                            self.spec.loads.unit = v;
                        } else {
                            self.sink.push(
                                ErrorKind::InvalidValue,
                                &u.span(),
                                format!("[loads] `unit` = {v} is not a positive number"),
                                "not > 0",
                                Some(
                                    "the load per unit of its static state, e.g. `unit = 10.0`"
                                        .into(),
                                ),
                            );
                        }
                    }
                }
            }
            "load" => {
                let items = self.tables(value, "load", Self::load);
                self.spec.loads.entries.extend(items);
                let names: Vec<Name> = self
                    .spec
                    .loads
                    .entries
                    .iter()
                    .map(|c| c.name.clone())
                    .collect();
                self.unique(&names, "load");
            }
            "output" => {
                let span = value.span();
                if let Some(raw) = self.de::<RawOutput>(value, "[output]") {
                    self.output(raw, span);
                }
            }
            "linearization" => {
                if let Some(raw) = self.de::<RawLinearization>(value, "[linearization]") {
                    self.linearization(raw);
                }
            }
            "synthesis" => {
                if let Some(raw) = self.de::<RawSynthesis>(value, "[synthesis]") {
                    self.synthesis(raw);
                }
            }
            "codegen" => {
                if let Some(raw) = self.de::<RawCodegen>(value, "[codegen]") {
                    self.codegen(raw);
                }
            }
            other => {
                let help =
                    suggest::help(other, TOP_LEVEL_KEYS.iter().copied(), "the top-level keys");
                self.sink.push(
                    ErrorKind::UnknownKey,
                    &key_span,
                    format!("unknown top-level key `{other}`"),
                    "unknown key",
                    help,
                );
            }
        }
    }

    /// Each table of a `[[name]]` array, deserialized and converted by `convert` with its
    /// span and a context such as "[[sensor]] #2"; those with errors are left out (the
    /// errors are collected).
    fn tables<R: DeserializeOwned, T>(
        &mut self,
        value: Spanned<DeValue<'_>>,
        name: &str,
        convert: impl Fn(&mut Self, R, Span, &str) -> Option<T>,
    ) -> Vec<T> {
        let mut out = Vec::new();
        for (i, item) in self.array_of_tables(value, name).into_iter().enumerate() {
            let ctx = format!("[[{name}]] #{}", i + 1);
            let span = item.span();
            if let Some(raw) = self.de::<R>(item, &ctx) {
                out.extend(convert(self, raw, span, &ctx));
            }
        }
        out
    }

    /// The tables of a `[[name]]` array; an error (with a hint) for anything else.
    fn array_of_tables<'i>(
        &mut self,
        value: Spanned<DeValue<'i>>,
        name: &str,
    ) -> Vec<Spanned<DeValue<'i>>> {
        let span = value.span();
        match value.into_inner() {
            DeValue::Array(items) => {
                let mut out = Vec::new();
                for item in items {
                    if item.get_ref().is_table() {
                        out.push(item);
                    } else {
                        self.sink.push(
                            ErrorKind::InvalidValue,
                            &item.span(),
                            format!("each `{name}` entry must be a table"),
                            "not a table",
                            Some(format!("write each one as a `[[{name}]]` section")),
                        );
                    }
                }
                out
            }
            _ => {
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &span,
                    format!("`{name}` must be an array of tables"),
                    "not an array of tables",
                    Some(format!(
                        "write `[[{name}]]` (double brackets), once per entry"
                    )),
                );
                Vec::new()
            }
        }
    }

    /// Evaluates a number or expression string; errors point inside the string.
    fn number(&mut self, e: &Spanned<Expr>, fallback: &Span, context: &str) -> Option<Number> {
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

    fn vec3(&mut self, v: &Numbers, context: &str) -> Option<[f64; 3]> {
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
        let mut out = [0.0; 3];
        let mut ok = true;
        for (o, e) in out.iter_mut().zip(items) {
            match self.number(e, &v.span(), context) {
                Some(n) => *o = n.value,
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    fn name(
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
            Some(s) => Some(Name {
                name: s.get_ref().clone(),
                span: s.span(),
            }),
            None => {
                let head = self.header_span(table);
                self.sink.push(
                    ErrorKind::MissingKey,
                    &head,
                    format!("{context} needs a `{key}` key"),
                    format!("no `{key}` in this table"),
                    None,
                );
                None
            }
        }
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

    fn not_allowed<T>(&mut self, v: &Option<Spanned<T>>, key: &str, what: &str) {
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

    fn unique(&mut self, names: &[Name], what: &str) {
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

    fn actuated(&mut self, a: Spanned<Vec<Spanned<String>>>) {
        if a.get_ref().is_empty() {
            self.sink.push(
                ErrorKind::InvalidValue,
                &a.span(),
                "`actuated` is empty",
                "no actuated joint",
                Some("list at least one joint whose torque the controller sets".into()),
            );
            return;
        }
        let names: Vec<Name> = a
            .get_ref()
            .iter()
            .map(|s| Name {
                name: s.get_ref().clone(),
                span: s.span(),
            })
            .collect();
        let before = self.sink.errors.len();
        self.unique(&names, "actuated entry");
        if self.sink.errors.len() == before {
            self.spec.actuated = names;
        }
    }

    fn axes(
        &mut self,
        axes: &Option<Spanned<Vec<Spanned<RawPoseAxis>>>>,
        table: &Span,
        ctx: &str,
    ) -> Option<Vec<Axis>> {
        let Some(axes) = axes else {
            let head = self.header_span(table);
            self.sink.push(
                ErrorKind::MissingKey,
                &head,
                format!("{ctx} needs an `axes` key"),
                "no `axes` in this table",
                Some("e.g. `axes = [\"y\", \"z\"]`: the world axes held fixed".into()),
            );
            return None;
        };
        let pose = self.pose_axes(axes, ctx, "\"x\", \"y\", \"z\"")?;
        let mut out = Vec::new();
        let mut ok = true;
        for (p, a) in pose.iter().zip(axes.get_ref()) {
            match p {
                PoseAxis::Translation(axis) => out.push(*axis),
                PoseAxis::Rotation(_) => {
                    self.sink.push(
                        ErrorKind::InvalidValue,
                        &a.span(),
                        format!(
                            "{ctx}: `{}` is a rotation axis; a point constraint holds positions only",
                            p.as_str()
                        ),
                        "a rotation axis",
                        Some(
                            "to hold the link's orientation too, use `kind = \"weld\"` (a flat foot, a grasp)"
                                .into(),
                        ),
                    );
                    ok = false;
                }
            }
        }
        ok.then_some(out)
    }

    /// The entries of `axes`, each once; `allowed` names them for the empty-list help.
    fn pose_axes(
        &mut self,
        axes: &Spanned<Vec<Spanned<RawPoseAxis>>>,
        ctx: &str,
        allowed: &str,
    ) -> Option<Vec<PoseAxis>> {
        if axes.get_ref().is_empty() {
            self.sink.push(
                ErrorKind::InvalidValue,
                &axes.span(),
                format!("{ctx}: `axes` is empty"),
                "no axis",
                Some(format!("list one or more of {allowed}")),
            );
            return None;
        }
        let mut out: Vec<PoseAxis> = Vec::new();
        let mut spans: Vec<Span> = Vec::new();
        let mut ok = true;
        for a in axes.get_ref() {
            let axis = match a.get_ref() {
                RawPoseAxis::X => PoseAxis::Translation(Axis::X),
                RawPoseAxis::Y => PoseAxis::Translation(Axis::Y),
                RawPoseAxis::Z => PoseAxis::Translation(Axis::Z),
                RawPoseAxis::Rx => PoseAxis::Rotation(Axis::X),
                RawPoseAxis::Ry => PoseAxis::Rotation(Axis::Y),
                RawPoseAxis::Rz => PoseAxis::Rotation(Axis::Z),
            };
            if let Some(i) = out.iter().position(|x| *x == axis) {
                let e = SpecError::duplicate(
                    self.source(),
                    &a.span(),
                    &spans[i],
                    format!("{ctx}: axis `{}` is listed twice", axis.as_str()),
                    Some("list each axis once".into()),
                );
                self.sink.add(e);
                ok = false;
            }
            out.push(axis);
            spans.push(a.span());
        }
        ok.then_some(out)
    }

    fn optional_vec3(
        &mut self,
        v: &Option<Numbers>,
        ctx: &str,
        key: &str,
    ) -> Option<Option<[f64; 3]>> {
        match v {
            None => Some(None),
            Some(v) => self.vec3(v, &format!("{ctx} `{key}`")).map(Some),
        }
    }

    fn target3(&mut self, t: &Option<Spanned<OneOrMany>>, ctx: &str) -> Option<Option<[f64; 3]>> {
        let Some(t) = t else { return Some(None) };
        match t.get_ref() {
            OneOrMany::Many(items) => {
                let v = Spanned::new(t.span(), items.clone());
                self.vec3(&v, &format!("{ctx} `target`")).map(Some)
            }
            OneOrMany::One(_) => {
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &t.span(),
                    format!("{ctx}: `target` must be a point [x, y, z]"),
                    "a single number",
                    None,
                );
                None
            }
        }
    }

    fn constraint(&mut self, raw: RawConstraint, span: Span, ctx: &str) -> Option<Constraint> {
        let name = self.name(&raw.name, &span, ctx, "name");
        let Some(kind) = raw.kind else {
            let head = self.header_span(&span);
            self.sink.push(
                ErrorKind::MissingKey,
                &head,
                format!("{ctx} needs a `kind` key"),
                "no `kind` in this table",
                Some("`kind` is one of \"pin\", \"tie\", \"weld\", \"joint\"".into()),
            );
            return None;
        };
        let kind = match kind.get_ref() {
            RawConstraintKind::Pin => {
                let what = "a `pin` constraint";
                self.not_allowed(&raw.other_link, "other_link", what);
                self.not_allowed(&raw.other_point, "other_point", what);
                self.not_allowed(&raw.joint, "joint", what);
                let link = self.name(&raw.link, &span, ctx, "link");
                let point = self.optional_vec3(&raw.point, ctx, "point");
                let axes = self.axes(&raw.axes, &span, ctx);
                let target = self.target3(&raw.target, ctx);
                ConstraintKind::Pin {
                    link: link?,
                    point: point?.unwrap_or([0.0; 3]),
                    axes: axes?,
                    target: target?,
                }
            }
            RawConstraintKind::Weld => {
                let what = "a `weld` constraint";
                self.not_allowed(&raw.other_link, "other_link", what);
                self.not_allowed(&raw.other_point, "other_point", what);
                self.not_allowed(&raw.joint, "joint", what);
                let link = self.name(&raw.link, &span, ctx, "link");
                let point = self.optional_vec3(&raw.point, ctx, "point");
                let axes = match &raw.axes {
                    None => Some(PoseAxis::ALL.to_vec()),
                    Some(a) => {
                        self.pose_axes(a, ctx, "\"x\", \"y\", \"z\", \"rx\", \"ry\", \"rz\"")
                    }
                };
                let target = self.target3(&raw.target, ctx);
                ConstraintKind::Weld {
                    link: link?,
                    point: point?.unwrap_or([0.0; 3]),
                    axes: axes?,
                    target: target?,
                }
            }
            RawConstraintKind::Tie => {
                self.not_allowed(&raw.joint, "joint", "a `tie` constraint");
                let link = self.name(&raw.link, &span, ctx, "link");
                let other = self.name(&raw.other_link, &span, ctx, "other_link");
                let point = self.optional_vec3(&raw.point, ctx, "point");
                let other_point = self.optional_vec3(&raw.other_point, ctx, "other_point");
                let axes = self.axes(&raw.axes, &span, ctx);
                let target = self.target3(&raw.target, ctx);
                ConstraintKind::Tie {
                    link: link?,
                    point: point?.unwrap_or([0.0; 3]),
                    other_link: other?,
                    other_point: other_point?.unwrap_or([0.0; 3]),
                    axes: axes?,
                    target: target?,
                }
            }
            RawConstraintKind::Joint => {
                let what = "a `joint` constraint";
                self.not_allowed(&raw.link, "link", what);
                self.not_allowed(&raw.point, "point", what);
                self.not_allowed(&raw.other_link, "other_link", what);
                self.not_allowed(&raw.other_point, "other_point", what);
                self.not_allowed(&raw.axes, "axes", what);
                let joint = self.name(&raw.joint, &span, ctx, "joint");
                let target = match &raw.target {
                    None => Some(None),
                    Some(t) => match t.get_ref() {
                        OneOrMany::One(e) => self
                            .number(e, &t.span(), &format!("{ctx} `target`"))
                            .map(|n| Some(n.value)),
                        OneOrMany::Many(_) => {
                            self.sink.push(
                                ErrorKind::InvalidValue,
                                &t.span(),
                                format!("{ctx}: `target` of a joint constraint is one number"),
                                "a list",
                                None,
                            );
                            None
                        }
                    },
                };
                ConstraintKind::Joint {
                    joint: joint?,
                    target: target?,
                }
            }
        };
        Some(Constraint {
            name: name?,
            kind,
            span,
        })
    }

    fn name_map(&mut self, m: &NameMap, ctx: &str) -> Vec<(Name, Number)> {
        let mut out = Vec::new();
        for (k, v) in m.get_ref() {
            let name = Name {
                name: k.get_ref().clone(),
                span: k.span(),
            };
            if let Some(n) = self.number(v, &m.span(), &format!("{ctx} `{}`", name.name)) {
                out.push((name, n));
            }
        }
        out.sort_by_key(|(n, _)| n.span.start);
        out
    }

    fn operating_point(&mut self, raw: RawOperatingPoint) {
        if let Some(q) = &raw.q {
            self.spec.operating_point.q = self.name_map(q, "[operating_point] q");
        }
        if let Some(v) = &raw.v {
            self.spec.operating_point.v = self.name_map(v, "[operating_point] v");
        }
        if let Some(u0) = raw.u0 {
            self.spec.operating_point.u0 = match u0.get_ref() {
                RawInputPoint::Zero => InputPoint::Zero,
                RawInputPoint::Equilibrium => InputPoint::Equilibrium,
            };
        }
    }

    /// Linear-combination terms from `{ "q.<coordinate>" = c, … }`.
    fn terms(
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

    fn sensor(&mut self, raw: RawSensor, span: Span, ctx: &str) -> Option<Sensor> {
        let name = self.name(&raw.name, &span, ctx, "name");
        let kind = raw
            .kind
            .as_ref()
            .map_or(RawSensorKind::Linear, |k| *k.get_ref());
        let measurement = match kind {
            RawSensorKind::Linear => {
                let what = "a linear sensor (give `kind` for a frame quantity)";
                self.not_allowed(&raw.frame, "frame", what);
                self.not_allowed(&raw.axis, "axis", what);
                match &raw.row {
                    None => {
                        let head = self.header_span(&span);
                        self.sink.push(
                            ErrorKind::MissingKey,
                            &head,
                            format!("{ctx} needs a `row` key (or a `kind`)"),
                            "no `row` in this table",
                            Some("e.g. `row = { \"q.joint1\" = 1.0 }`, or `kind = \"orientation\"` with `frame` and `axis`".into()),
                        );
                        None
                    }
                    Some(row) if row.get_ref().is_empty() => {
                        self.sink.push(
                            ErrorKind::InvalidValue,
                            &row.span(),
                            format!("{ctx}: `row` is empty"),
                            "no term",
                            Some("e.g. `row = { \"q.joint1\" = 1.0 }`".into()),
                        );
                        None
                    }
                    Some(row) => self
                        .terms(row.get_ref(), &row.span(), &format!("{ctx} `row`"))
                        .map(Measurement::Linear),
                }
            }
            RawSensorKind::Orientation | RawSensorKind::AngularRate => {
                let kind_name = if kind == RawSensorKind::Orientation {
                    "an `orientation` sensor"
                } else {
                    "an `angular_rate` sensor"
                };
                self.not_allowed(&raw.row, "row", kind_name);
                let frame = self.name(&raw.frame, &span, ctx, "frame");
                let axis = match &raw.axis {
                    Some(a) => Some(match a.get_ref() {
                        RawAxis::X => Axis::X,
                        RawAxis::Y => Axis::Y,
                        RawAxis::Z => Axis::Z,
                    }),
                    None => {
                        let head = self.header_span(&span);
                        self.sink.push(
                            ErrorKind::MissingKey,
                            &head,
                            format!("{ctx} needs an `axis` key"),
                            "no `axis` in this table",
                            Some("the world axis of the rotation: \"x\", \"y\" or \"z\"".into()),
                        );
                        None
                    }
                };
                match (frame, axis) {
                    (Some(frame), Some(axis)) => Some(if kind == RawSensorKind::Orientation {
                        Measurement::Orientation { frame, axis }
                    } else {
                        Measurement::AngularRate { frame, axis }
                    }),
                    _ => None,
                }
            }
        };
        let (noise, noise_span) = match &raw.noise {
            None => (Some(Vec::new()), span.clone()),
            Some(n) => {
                let ctx_n = format!("{ctx} `noise`");
                let values = match n.get_ref() {
                    OneOrMany::One(e) => self.number(e, &n.span(), &ctx_n).map(|x| vec![x.value]),
                    OneOrMany::Many(items) if items.is_empty() => {
                        self.sink.push(
                            ErrorKind::InvalidValue,
                            &n.span(),
                            format!("{ctx}: `noise` is an empty list"),
                            "empty",
                            Some("give one number per disturbance, or leave `noise` out".into()),
                        );
                        None
                    }
                    OneOrMany::Many(items) => {
                        let mut v = Vec::new();
                        let mut ok = true;
                        for e in items {
                            match self.number(e, &n.span(), &ctx_n) {
                                Some(x) => v.push(x.value),
                                None => ok = false,
                            }
                        }
                        ok.then_some(v)
                    }
                };
                (values, n.span())
            }
        };
        Some(Sensor {
            name: name?,
            measurement: measurement?,
            noise: noise?,
            noise_span,
            span,
        })
    }

    fn disturbance(&mut self, raw: RawDisturbance, span: Span, ctx: &str) -> Option<Disturbance> {
        let name = self.name(&raw.name, &span, ctx, "name");
        let Some(kind) = raw.kind else {
            let head = self.header_span(&span);
            self.sink.push(
                ErrorKind::MissingKey,
                &head,
                format!("{ctx} needs a `kind` key"),
                "no `kind` in this table",
                Some("`kind` is \"force\" or \"joint\"".into()),
            );
            return None;
        };
        let kind = match kind.get_ref() {
            RawDisturbanceKind::Force => {
                self.not_allowed(&raw.joint, "joint", "a `force` disturbance");
                let link = self.name(&raw.link, &span, ctx, "link");
                let point = match &raw.point {
                    None => Some(ForcePoint::Local([0.0; 3])),
                    Some(p) => match p.get_ref() {
                        RawPoint::Word(w) if w == "com" => Some(ForcePoint::CenterOfMass),
                        RawPoint::Word(w) => {
                            let help = suggest::help(w, ["com"], "the allowed words");
                            self.sink.push(
                                ErrorKind::UnknownValue,
                                &p.span(),
                                format!("{ctx}: unknown point `{w}`"),
                                "expected \"com\" or [x, y, z]",
                                help,
                            );
                            None
                        }
                        RawPoint::Coordinates(c) => {
                            let v = Spanned::new(p.span(), c.clone());
                            self.vec3(&v, &format!("{ctx} `point`"))
                                .map(ForcePoint::Local)
                        }
                    },
                };
                let direction = match &raw.direction {
                    None => {
                        let head = self.header_span(&span);
                        self.sink.push(
                            ErrorKind::MissingKey,
                            &head,
                            format!("{ctx} needs a `direction` key"),
                            "no `direction` in this table",
                            Some(
                                "the world direction of the force, e.g. `direction = [0, 0, 1]`"
                                    .into(),
                            ),
                        );
                        None
                    }
                    Some(d) => match self.vec3(d, &format!("{ctx} `direction`")) {
                        Some(v) if v.iter().all(|x| *x == 0.0) => {
                            self.sink.push(
                                ErrorKind::InvalidValue,
                                &d.span(),
                                format!("{ctx}: `direction` is the zero vector"),
                                "zero vector",
                                Some(
                                    "give the world direction of the force, e.g. [0, 0, 1]".into(),
                                ),
                            );
                            None
                        }
                        other => other,
                    },
                };
                DisturbanceKind::Force {
                    link: link?,
                    point: point?,
                    direction: direction?,
                }
            }
            RawDisturbanceKind::Joint => {
                let what = "a `joint` disturbance";
                self.not_allowed(&raw.link, "link", what);
                self.not_allowed(&raw.point, "point", what);
                self.not_allowed(&raw.direction, "direction", what);
                let joint = self.name(&raw.joint, &span, ctx, "joint");
                DisturbanceKind::Joint { joint: joint? }
            }
        };
        Some(Disturbance {
            name: name?,
            kind,
            span,
        })
    }

    /// A `[[load]]`: `coordinate = …` (a generalized force on it) or `link`, `point`,
    /// `direction` (a force at a point, mapped as a force disturbance's). The name defaults
    /// to the coordinate's or the link's.
    fn load(&mut self, raw: RawLoad, span: Span, ctx: &str) -> Option<Load> {
        let kind = if raw.coordinate.is_some() {
            let what = "a load on a `coordinate`";
            self.not_allowed(&raw.link, "link", what);
            self.not_allowed(&raw.point, "point", what);
            self.not_allowed(&raw.direction, "direction", what);
            RawDisturbanceKind::Joint
        } else if raw.link.is_some() {
            RawDisturbanceKind::Force
        } else {
            let head = self.header_span(&span);
            self.sink.push(
                ErrorKind::MissingKey,
                &head,
                format!("{ctx} needs a `coordinate` or a `link`"),
                "no `coordinate` or `link` in this table",
                Some(
                    "`coordinate = \"<joint or base coordinate>\"` for a generalized force, or `link`, \
                     `point` and `direction` for a force at a point"
                        .into(),
                ),
            );
            return None;
        };
        let name = raw
            .name
            .clone()
            .or_else(|| raw.coordinate.clone())
            .or_else(|| raw.link.clone());
        let d = self.disturbance(
            RawDisturbance {
                name,
                kind: Some(Spanned::new(span.clone(), kind)),
                link: raw.link,
                point: raw.point,
                direction: raw.direction,
                joint: raw.coordinate,
            },
            span,
            ctx,
        )?;
        Some(Load {
            name: d.name,
            kind: d.kind,
            span: d.span,
        })
    }

    fn block(&mut self, b: &Spanned<RawBlock>, key: &str) -> Option<Block> {
        match b.get_ref() {
            RawBlock::Word(w) => match w.as_str() {
                "ones" => Some(Block::Ones),
                "zero" | "zeros" => Some(Block::Zero),
                _ => {
                    let help = suggest::help(w, ["ones", "zero"], "the allowed words");
                    self.sink.push(
                        ErrorKind::UnknownValue,
                        &b.span(),
                        format!("[output] `{key}`: unknown value `{w}`"),
                        "expected \"ones\", \"zero\" or a matrix",
                        help,
                    );
                    None
                }
            },
            RawBlock::Number(x) if *x == 0.0 => Some(Block::Zero),
            RawBlock::Number(x) if x.is_finite() => Some(Block::Matrix(vec![vec![*x]])),
            RawBlock::Number(_) => {
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &b.span(),
                    format!("[output] `{key}` is not finite"),
                    "not finite",
                    None,
                );
                None
            }
            RawBlock::Matrix(m) => self
                .matrix(m, &b.span(), &format!("[output] `{key}`"))
                .map(Block::Matrix),
        }
    }

    fn matrix(&mut self, m: &[Vec<f64>], span: &Span, ctx: &str) -> Option<Vec<Vec<f64>>> {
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

    fn output(&mut self, raw: RawOutput, span: Span) {
        let mut out = Output {
            span,
            ..Output::default()
        };
        match (&raw.c1, &raw.weights) {
            (Some(_), Some(w)) => {
                self.sink.push(
                    ErrorKind::KeyNotAllowed,
                    &w.span(),
                    "[output] has both `C1` and `weights`",
                    "`weights` defines C₁ too",
                    Some(
                        "give C₁ either directly (`C1`) or as physical `weights`, not both".into(),
                    ),
                );
            }
            (Some(c1), None) => {
                if let Some(b) = self.block(c1, "C1") {
                    out.c1 = ActiveOutput::Block(b);
                }
            }
            (None, Some(w)) => {
                if w.get_ref().0.is_empty() {
                    self.sink.push(
                        ErrorKind::InvalidValue,
                        &w.span(),
                        "[output] `weights` is empty",
                        "no row",
                        None,
                    );
                } else {
                    let mut rows = Vec::new();
                    let mut ok = true;
                    for (i, r) in w.get_ref().0.iter().enumerate() {
                        let ctx = format!("[output] `weights` row {}", i + 1);
                        if r.is_empty() {
                            self.sink.push(
                                ErrorKind::InvalidValue,
                                &w.span(),
                                format!("{ctx} is empty"),
                                "empty row",
                                None,
                            );
                            ok = false;
                            continue;
                        }
                        match self.terms(r, &w.span(), &ctx) {
                            Some(t) => rows.push(t),
                            None => ok = false,
                        }
                    }
                    if ok {
                        out.c1 = ActiveOutput::Weights(rows);
                    }
                }
            }
            (None, None) => {}
        }
        if let Some(c2) = &raw.c2 {
            if let Some(b) = self.block(c2, "C2") {
                out.c2 = b;
            }
        }
        if let Some(d3) = &raw.d3 {
            if let Some(b) = self.block(d3, "D3") {
                out.d3 = b;
            }
        }
        if let Some(e) = &raw.effort {
            out.effort = self.effort(e);
        }
        // Row counts of explicit blocks must agree.
        let mut rows: Vec<(&str, usize, Span)> = Vec::new();
        match (&out.c1, &raw.c1, &raw.weights) {
            (ActiveOutput::Block(b), Some(s), _) => {
                if let Some(r) = b.rows() {
                    rows.push(("C1", r, s.span()));
                }
            }
            (ActiveOutput::Weights(w), _, Some(s)) => rows.push(("weights", w.len(), s.span())),
            _ => {}
        }
        if let (Some(r), Some(s)) = (out.c2.rows(), &raw.c2) {
            rows.push(("C2", r, s.span()));
        }
        if let (Some(r), Some(s)) = (out.d3.rows(), &raw.d3) {
            rows.push(("D3", r, s.span()));
        }
        if let Some((k0, r0, _)) = rows.first().cloned() {
            for (k, r, s) in rows.iter().skip(1) {
                if *r != r0 {
                    self.sink.push(
                        ErrorKind::Dimension,
                        s,
                        format!("[output] `{k}` has {r} rows but `{k0}` has {r0}"),
                        format!("{r} rows"),
                        Some("every block of z has one row per performance output".into()),
                    );
                }
            }
        }
        self.spec.output = out;
    }

    /// `[output] effort`: weights must be finite and ≥ 0; `0` (or all zeros) is no term.
    fn effort(&mut self, e: &Spanned<RawEffort>) -> Effort {
        match e.get_ref() {
            RawEffort::All(x) => {
                if !(x.is_finite() && *x >= 0.0) {
                    self.effort_invalid(&e.span(), *x, "");
                    Effort::None
                } else if *x == 0.0 {
                    Effort::None
                } else {
                    Effort::All(*x)
                }
            }
            RawEffort::Each(m) => {
                let mut each = Vec::new();
                for (k, v) in m {
                    let x = *v.get_ref();
                    if !(x.is_finite() && x >= 0.0) {
                        self.effort_invalid(&v.span(), x, &format!(" for `{}`", k.get_ref()));
                        continue;
                    }
                    let name = Name {
                        name: k.get_ref().clone(),
                        span: k.span(),
                    };
                    each.push((name, x));
                }
                if each.iter().all(|(_, x)| *x == 0.0) {
                    Effort::None
                } else {
                    Effort::Each(each)
                }
            }
        }
    }

    fn effort_invalid(&mut self, span: &Span, x: f64, what: &str) {
        self.sink.push(
            ErrorKind::InvalidValue,
            span,
            format!("[output] `effort`{what} must be a finite number ≥ 0, found {x}"),
            "must be ≥ 0",
            Some("a weight ρ ≥ 0 on the actuator torque in z, e.g. `effort = 0.01`".into()),
        );
    }

    /// Column counts that are known without the model (D₃: one per disturbance).
    fn output_dimensions(&mut self) {
        let nw = self.spec.disturbances.len();
        if let Some(c) = self.spec.output.d3.cols() {
            if nw > 0 && c != nw {
                let span = self.spec.output.span.clone();
                self.sink.push(
                    ErrorKind::Dimension,
                    &span,
                    format!("[output] `D3` has {c} columns but there are {nw} disturbances (one column each)"),
                    "in this table",
                    Some("D₃ has one column per [[disturbance]]".into()),
                );
            }
        }
        for s in &self.spec.sensors {
            if s.noise.len() > 1 && nw > 0 && s.noise.len() != nw {
                let e = SpecError::new(
                    ErrorKind::Dimension,
                    self.sink.source,
                    &s.noise_span,
                    format!(
                        "sensor `{}` has {} noise entries but there {}",
                        s.name.name,
                        s.noise.len(),
                        if nw == 1 {
                            "is 1 disturbance".to_string()
                        } else {
                            format!("are {nw} disturbances")
                        }
                    ),
                    format!("{} entries", s.noise.len()),
                    Some("give one number per [[disturbance]], or a single number".into()),
                );
                self.sink.errors.push(e);
            }
        }
    }

    fn positive(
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

    fn linearization(&mut self, raw: RawLinearization) {
        let l = &mut self.spec.linearization;
        if let Some(m) = raw.method {
            l.method = *m.get_ref();
        }
        if let Some(s) = raw.static_states {
            l.static_states = *s.get_ref();
        }
        if let Some(b) = &raw.basis {
            let m = self.matrix(b.get_ref(), &b.span(), "[linearization] `basis`");
            self.spec.linearization.basis = m;
            self.spec.linearization.basis_span = b.span();
        }
        if let Some(b) = &raw.static_basis {
            let m = self.matrix(b.get_ref(), &b.span(), "[linearization] `static_basis`");
            self.spec.linearization.static_basis = m;
            self.spec.linearization.static_basis_span = b.span();
        }
        if let Some(t) = self.positive(
            &raw.rank_tolerance,
            "[linearization] `rank_tolerance`",
            false,
        ) {
            self.spec.linearization.rank_tolerance = t;
        }
    }

    fn synthesis(&mut self, raw: RawSynthesis) {
        if let Some(s) = raw.search {
            self.spec.synthesis.search = *s.get_ref();
        }
        if let Some(Some(k)) = self.positive(&raw.kappa_step, "[synthesis] `kappa_step`", false) {
            self.spec.synthesis.kappa_step = k;
        }
        if let Some(e) = &raw.epsilon {
            let v = e.get_ref();
            let ok = v.len() == 2 && v.iter().all(|x| x.is_finite()) && v[0] > 0.0 && v[0] < v[1];
            if ok {
                self.spec.synthesis.epsilon = [v[0], v[1]];
            } else {
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &e.span(),
                    "[synthesis] `epsilon` must be a range [low, high] with 0 < low < high",
                    "not a valid range",
                    Some("e.g. `epsilon = [1e-5, 1.0]`".into()),
                );
            }
        }
        if let Some(x) = self.positive(&raw.max_gain_kr, "[synthesis] `max_gain_kr`", false) {
            self.spec.synthesis.max_gain_kr = x;
        }
        if let Some(x) = self.positive(&raw.max_gain_l, "[synthesis] `max_gain_l`", false) {
            self.spec.synthesis.max_gain_l = x;
        }
        if let Some(x) = self.positive(&raw.margin, "[synthesis] `margin`", true) {
            self.spec.synthesis.margin = x;
        }
        if let Some(Some(x)) =
            self.positive(&raw.min_decay_rate, "[synthesis] `min_decay_rate`", true)
        {
            self.spec.synthesis.min_decay_rate = x;
        }
    }

    fn codegen(&mut self, raw: RawCodegen) {
        if let Some(Some(r)) =
            self.positive(&raw.sample_rate_hz, "[codegen] `sample_rate_hz`", false)
        {
            self.spec.codegen.sample_rate_hz = r;
        }
        if let Some(s) = raw.saturate {
            self.spec.codegen.saturate = s;
        }
        if let Some(n) = &raw.crate_name {
            let name = n.get_ref();
            let valid = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
                && name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
            if valid {
                self.spec.codegen.crate_name = Some(name.clone());
            } else {
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &n.span(),
                    format!("[codegen] `crate_name` `{name}` is not a valid crate name"),
                    "invalid crate name",
                    Some("start with a letter; use letters, digits, `_` and `-`".into()),
                );
            }
        }
    }
}
