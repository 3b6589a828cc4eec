//! `[loads]` (which loads to estimate, the unit of their static states) and `[[load]]`
//! (one constant load: on a coordinate, or a force at a point of a link).

use toml::Spanned;

use super::Parser;
use crate::spec::error::ErrorKind;
use crate::spec::raw::*;
use crate::spec::types::*;

impl Parser<'_> {
    pub(super) fn loads(&mut self, raw: RawLoads) {
        if let Some(e) = raw.estimate {
            self.spec.loads.estimate = *e.get_ref();
        }
        if let Some(u) = raw.unit {
            let v = *u.get_ref();
            if v.is_finite() && v > 0.0 {
                self.spec.loads.unit = v;
                self.spec.loads.unit_span = Some(u.span());
            } else {
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &u.span(),
                    format!("[loads] `unit` = {v} is not a positive number"),
                    "not > 0",
                    Some("the load per unit of its static state, e.g. `unit = 10.0`".into()),
                );
            }
        }
    }

    /// A `[[load]]`: `coordinate = …` (a generalized force on it) or `link`, `point`,
    /// `direction` (a force at a point, mapped as a force disturbance's). The name defaults
    /// to the coordinate's or the link's.
    pub(super) fn load(&mut self, raw: RawLoad, span: Span, ctx: &str) -> Option<Load> {
        let kind = if raw.coordinate.is_some() {
            let what = "a load on a `coordinate`";
            self.not_allowed(&raw.link, "link", what);
            self.not_allowed(&raw.point, "point", what);
            self.not_allowed(&raw.direction, "direction", what);
            RawDisturbanceKind::Joint
        } else if raw.link.is_some() {
            RawDisturbanceKind::Force
        } else {
            self.missing(
                &span,
                ctx,
                "a `coordinate` or a `link`",
                "`coordinate` or `link`",
                Some(
                    "`coordinate = \"<joint or base coordinate>\"` for a generalized force, or `link`, \
                     `point` and `direction` for a force at a point",
                ),
            );
            return None;
        };
        let name = raw
            .name
            .clone()
            .or_else(|| raw.coordinate.clone())
            .or_else(|| raw.link.clone());
        // keys the load's own kind refused above are reported once, as a load's (not again
        // as "a `joint` disturbance")
        let on_coordinate = kind == RawDisturbanceKind::Joint;
        let d = self.disturbance(
            RawDisturbance {
                name,
                kind: Some(Spanned::new(span.clone(), kind)),
                link: raw.link.filter(|_| !on_coordinate),
                point: raw.point.filter(|_| !on_coordinate),
                direction: raw.direction.filter(|_| !on_coordinate),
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
}
