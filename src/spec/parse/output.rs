//! `[output]`: the performance output z = C₁ r + C₂ e + D₃ w (+ the effort rows): its
//! blocks as words or matrices, C₁ as physical weights, the effort weight, and the sizes
//! the blocks must agree on.

use toml::Spanned;

use super::values::name_of;
use super::Parser;
use crate::spec::error::{ErrorKind, SpecError};
use crate::spec::raw::*;
use crate::spec::suggest;
use crate::spec::types::*;

impl Parser<'_> {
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

    pub(super) fn output(&mut self, raw: RawOutput, span: Span) {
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
                if let Some(rows) = self.weights(w) {
                    out.c1 = ActiveOutput::Weights(rows);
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
            out.effort = self.row_weights(e.get_ref(), &e.span(), "effort");
        }
        if let Some(c) = &raw.contact {
            out.contact = self.row_weights(&c.get_ref().0, &c.span(), "contact");
            out.contact_span = c.span();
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

    /// `[output] weights`: one row of physical weights per performance output.
    fn weights(&mut self, w: &Spanned<RawWeights>) -> Option<Vec<Vec<Term>>> {
        if w.get_ref().0.is_empty() {
            self.sink.push(
                ErrorKind::InvalidValue,
                &w.span(),
                "[output] `weights` is empty",
                "no row",
                None,
            );
            return None;
        }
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
        ok.then_some(rows)
    }

    /// `[output] effort` or `contact`: weights must be finite and ≥ 0; `0` (or all zeros)
    /// is no term.
    fn row_weights(&mut self, e: &RawEffort, span: &Span, key: &str) -> RowWeights {
        match e {
            RawEffort::All(x) => {
                if !(x.is_finite() && *x >= 0.0) {
                    self.weight_invalid(span, *x, key, "");
                    RowWeights::None
                } else if *x == 0.0 {
                    RowWeights::None
                } else {
                    RowWeights::All(*x)
                }
            }
            RawEffort::Each(m) => {
                let mut each = Vec::new();
                for (k, v) in m {
                    let x = *v.get_ref();
                    if !(x.is_finite() && x >= 0.0) {
                        self.weight_invalid(&v.span(), x, key, &format!(" for `{}`", k.get_ref()));
                        continue;
                    }
                    each.push((name_of(k), x));
                }
                if each.iter().all(|(_, x)| *x == 0.0) {
                    RowWeights::None
                } else {
                    RowWeights::Each(each)
                }
            }
        }
    }

    fn weight_invalid(&mut self, span: &Span, x: f64, key: &str, what: &str) {
        let help = if key == "contact" {
            "a weight ≥ 0 on the ground contacts' force deviations in z, e.g. `contact = 1`"
        } else {
            "a weight ρ ≥ 0 on the actuator torque in z, e.g. `effort = 0.01`"
        };
        self.sink.push(
            ErrorKind::InvalidValue,
            span,
            format!("[output] `{key}`{what} must be a finite number ≥ 0, found {x}"),
            "must be ≥ 0",
            Some(help.into()),
        );
    }

    /// Column counts that are known without the model (D₃: one per disturbance).
    pub(super) fn output_dimensions(&mut self) {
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
}
