//! TOML text → [`Spec`]: reads each section on its own (so one bad section does not hide
//! the problems of the others), maps serde's messages to diagnostics with suggestions,
//! and checks everything that does not need the model.
//!
//! This root dispatches the top-level keys; each table has its file (`constraint`,
//! `operating_point`, `sensor`, `disturbance`, `loads` (`[loads]` and `[[load]]`),
//! `output`, `linearization`, `synthesis`, `codegen`, and the `actuated` list), the
//! values they share (numbers, names, point lists, matrices) are read in `values`, and
//! the TOML reader's own errors become diagnostics in `toml_errors`.

use serde::de::DeserializeOwned;
use toml::de::{DeTable, DeValue, ValueDeserializer};
use toml::Spanned;

use super::error::{ErrorKind, Sink, Source, SpecErrors};
use super::raw::*;
use super::suggest;
use super::types::*;

mod actuated;
mod codegen;
mod constraint;
mod contact;
mod disturbance;
mod linearization;
mod loads;
mod operating_point;
mod output;
mod sensor;
mod synthesis;
mod toml_errors;
mod values;

/// Top-level keys, in the order the reference documents them.
pub const TOP_LEVEL_KEYS: &[&str] = &[
    "base",
    "gravity",
    "friction",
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

/// Parses a spec; see [`Spec::from_toml`].
pub fn parse(file_name: &str, text: &str) -> Result<Spec, SpecErrors> {
    let source = Source::new(file_name, text);
    let mut sink = Sink::new(&source);
    let (root, syntax) = DeTable::parse_recoverable(text);
    if !syntax.is_empty() {
        toml_errors::syntax_errors(&mut sink, text, &syntax);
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
            friction: None,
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
    p.required_keys(end);
    p.contact_defaults();
    p.output_dimensions();
    let Parser { sink, spec, .. } = p;
    sink.into_result(spec)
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
                let err = toml_errors::de_error(self.source(), &e, context, &span);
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
            "friction" => {
                if let Some(f) = self.de::<Spanned<f64>>(value, "`friction`") {
                    if let Some(mu) = self.positive(&Some(f), "`friction`", false) {
                        self.spec.friction = mu;
                    }
                }
            }
            "actuated" => {
                self.seen_actuated = true;
                if let Some(a) = self.de::<Spanned<Vec<Spanned<String>>>>(value, "`actuated`") {
                    self.actuated(a);
                }
            }
            "constraint" => self.entries(
                value,
                "constraint",
                Self::constraint,
                |s| &mut s.constraints,
                |c| &c.name,
            ),
            "operating_point" => self.table(value, "[operating_point]", Self::operating_point),
            "sensor" => {
                self.seen_sensor = true;
                self.entries(
                    value,
                    "sensor",
                    Self::sensor,
                    |s| &mut s.sensors,
                    |c| &c.name,
                );
            }
            "disturbance" => {
                self.seen_disturbance = true;
                self.entries(
                    value,
                    "disturbance",
                    Self::disturbance,
                    |s| &mut s.disturbances,
                    |c| &c.name,
                );
            }
            "loads" => self.table(value, "[loads]", Self::loads),
            "load" => self.entries(
                value,
                "load",
                Self::load,
                |s| &mut s.loads.entries,
                |c| &c.name,
            ),
            "output" => {
                let span = value.span();
                if let Some(raw) = self.de::<RawOutput>(value, "[output]") {
                    self.output(raw, span);
                }
            }
            "linearization" => self.table(value, "[linearization]", Self::linearization),
            "synthesis" => self.table(value, "[synthesis]", Self::synthesis),
            "codegen" => self.table(value, "[codegen]", Self::codegen),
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

    /// A `[name]` table (`context`), deserialized and read by `read`; nothing is read
    /// when it has errors (they are collected).
    fn table<R: DeserializeOwned>(
        &mut self,
        value: Spanned<DeValue<'_>>,
        context: &str,
        read: fn(&mut Self, R),
    ) {
        if let Some(raw) = self.de::<R>(value, context) {
            read(self, raw);
        }
    }

    /// The entries of a `[[name]]` array (see [`Parser::tables`]) appended to `list`, then
    /// the names of `list` checked to be unique.
    fn entries<R: DeserializeOwned, T>(
        &mut self,
        value: Spanned<DeValue<'_>>,
        name: &str,
        convert: impl Fn(&mut Self, R, Span, &str) -> Option<T>,
        list: fn(&mut Spec) -> &mut Vec<T>,
        entry_name: fn(&T) -> &Name,
    ) {
        let items = self.tables(value, name, convert);
        list(&mut self.spec).extend(items);
        let names: Vec<Name> = list(&mut self.spec)
            .iter()
            .map(|t| entry_name(t).clone())
            .collect();
        self.unique(&names, name);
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

    /// The keys every spec needs: `actuated`, a `[[sensor]]` and a `[[disturbance]]`
    /// (`end`: the end of the file, where the last two are missing).
    fn required_keys(&mut self, end: usize) {
        let at_end = end..end;
        let missing = [
            (
                !self.seen_actuated,
                0..0,
                "the spec has no `actuated` list",
                "expected `actuated = [\"joint\", …]` in this file",
                "list the joints whose torque the controller sets, in the order of u",
            ),
            // A `[[sensor]]` section whose entries all had errors has been reported already.
            (
                self.spec.sensors.is_empty() && !self.seen_sensor,
                at_end.clone(),
                "the spec has no `[[sensor]]`",
                "an observer needs at least one measurement",
                "add e.g. `[[sensor]]\nname = \"q1\"\nrow = { \"q.joint1\" = 1.0 }`",
            ),
            (
                self.spec.disturbances.is_empty() && !self.seen_disturbance,
                at_end,
                "the spec has no `[[disturbance]]`",
                "an H∞ design needs at least one disturbance input w",
                "add e.g. `[[disturbance]]\nname = \"push\"\nkind = \"force\"\nlink = \"…\"\ndirection = [1, 0, 0]`",
            ),
        ];
        for (absent, span, message, label, help) in missing {
            if absent {
                self.sink.push(
                    ErrorKind::MissingKey,
                    &span,
                    message,
                    label,
                    Some(help.into()),
                );
            }
        }
    }
}
