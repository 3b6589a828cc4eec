//! `[[disturbance]]`: a force at a point of a link along a world direction, or a
//! generalized force on one coordinate.

use toml::Spanned;

use super::Parser;
use crate::spec::error::ErrorKind;
use crate::spec::raw::*;
use crate::spec::suggest;
use crate::spec::types::*;

impl Parser<'_> {
    pub(super) fn disturbance(
        &mut self,
        raw: RawDisturbance,
        span: Span,
        ctx: &str,
    ) -> Option<Disturbance> {
        let name = self.name(&raw.name, &span, ctx, "name");
        let help = "`kind` is \"force\" or \"joint\"";
        let kind = match self.kind(&raw.kind, &span, ctx, help)? {
            RawDisturbanceKind::Force => {
                self.not_allowed(&raw.joint, "joint", "a `force` disturbance");
                let link = self.name(&raw.link, &span, ctx, "link");
                let point = self.force_point(&raw.point, ctx);
                let direction = self.direction(&raw.direction, &span, ctx);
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

    /// `point`: `"com"` or `[x, y, z]` in link coordinates (default the link origin).
    fn force_point(&mut self, point: &Option<Spanned<RawPoint>>, ctx: &str) -> Option<ForcePoint> {
        let Some(p) = point else {
            return Some(ForcePoint::Local([0.0; 3]));
        };
        match p.get_ref() {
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
        }
    }

    /// `direction`: the force's world direction, required and not zero.
    fn direction(&mut self, d: &Option<Numbers>, span: &Span, ctx: &str) -> Option<[f64; 3]> {
        let Some(d) = d else {
            self.missing(
                span,
                ctx,
                "a `direction` key",
                "`direction`",
                Some("the world direction of the force, e.g. `direction = [0, 0, 1]`"),
            );
            return None;
        };
        match self.vec3(d, &format!("{ctx} `direction`")) {
            Some(v) if v.iter().all(|x| *x == 0.0) => {
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &d.span(),
                    format!("{ctx}: `direction` is the zero vector"),
                    "zero vector",
                    Some("give the world direction of the force, e.g. [0, 0, 1]".into()),
                );
                None
            }
            other => other,
        }
    }
}
