//! `[[sensor]]`: a linear combination of states, or a frame's orientation or angular rate
//! about a world axis, with its row of D₂ (`noise`).

use toml::Spanned;

use super::Parser;
use crate::spec::error::ErrorKind;
use crate::spec::raw::*;
use crate::spec::types::*;

impl Parser<'_> {
    pub(super) fn sensor(&mut self, raw: RawSensor, span: Span, ctx: &str) -> Option<Sensor> {
        let name = self.name(&raw.name, &span, ctx, "name");
        let kind = raw
            .kind
            .as_ref()
            .map_or(RawSensorKind::Linear, |k| *k.get_ref());
        let measurement = match kind {
            RawSensorKind::Linear => self.linear_row(&raw, &span, ctx),
            RawSensorKind::Orientation | RawSensorKind::AngularRate => {
                self.frame_measurement(&raw, kind, &span, ctx)
            }
        };
        let (noise, noise_span) = match &raw.noise {
            None => (Some(Vec::new()), span.clone()),
            Some(n) => (self.noise(n, ctx), n.span()),
        };
        Some(Sensor {
            name: name?,
            measurement: measurement?,
            noise: noise?,
            noise_span,
            span,
        })
    }

    /// `row = { "q.joint1" = 1.0, … }`.
    fn linear_row(&mut self, raw: &RawSensor, span: &Span, ctx: &str) -> Option<Measurement> {
        let what = "a linear sensor (give `kind` for a frame quantity)";
        self.not_allowed(&raw.frame, "frame", what);
        self.not_allowed(&raw.axis, "axis", what);
        match &raw.row {
            None => {
                self.missing(
                    span,
                    ctx,
                    "a `row` key (or a `kind`)",
                    "`row`",
                    Some("e.g. `row = { \"q.joint1\" = 1.0 }`, or `kind = \"orientation\"` with `frame` and `axis`"),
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

    /// `kind = "orientation"` or `"angular_rate"`, with `frame` and `axis`.
    fn frame_measurement(
        &mut self,
        raw: &RawSensor,
        kind: RawSensorKind,
        span: &Span,
        ctx: &str,
    ) -> Option<Measurement> {
        let kind_name = if kind == RawSensorKind::Orientation {
            "an `orientation` sensor"
        } else {
            "an `angular_rate` sensor"
        };
        self.not_allowed(&raw.row, "row", kind_name);
        let frame = self.name(&raw.frame, span, ctx, "frame");
        let axis = match &raw.axis {
            Some(a) => Some(match a.get_ref() {
                RawAxis::X => Axis::X,
                RawAxis::Y => Axis::Y,
                RawAxis::Z => Axis::Z,
            }),
            None => {
                self.missing(
                    span,
                    ctx,
                    "an `axis` key",
                    "`axis`",
                    Some("the world axis of the rotation: \"x\", \"y\" or \"z\""),
                );
                None
            }
        };
        let (frame, axis) = (frame?, axis?);
        Some(if kind == RawSensorKind::Orientation {
            Measurement::Orientation { frame, axis }
        } else {
            Measurement::AngularRate { frame, axis }
        })
    }

    /// `noise`: one number, or one per disturbance.
    fn noise(&mut self, n: &Spanned<OneOrMany>, ctx: &str) -> Option<Vec<f64>> {
        let ctx_n = format!("{ctx} `noise`");
        match n.get_ref() {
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
            OneOrMany::Many(items) => self.numbers(items, &n.span(), &ctx_n),
        }
    }
}
