//! `[[constraint]]`: `pin`, `tie`, `weld` and `joint` constraints, their axes and targets
//! (their `contact` is read in `contact`).

use toml::Spanned;

use super::Parser;
use crate::spec::error::{ErrorKind, SpecError};
use crate::spec::raw::*;
use crate::spec::types::*;

impl Parser<'_> {
    fn axes(
        &mut self,
        axes: &Option<Spanned<Vec<Spanned<RawPoseAxis>>>>,
        table: &Span,
        ctx: &str,
    ) -> Option<Vec<Axis>> {
        let Some(axes) = axes else {
            self.missing(
                table,
                ctx,
                "an `axes` key",
                "`axes`",
                Some("e.g. `axes = [\"y\", \"z\"]`: the world axes held fixed"),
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

    /// A point `[x, y, z]` in link coordinates (key `key`); the link origin when absent.
    fn point(&mut self, v: &Option<Numbers>, ctx: &str, key: &str) -> Option<[f64; 3]> {
        match v {
            None => Some([0.0; 3]),
            Some(v) => self.vec3(v, &format!("{ctx} `{key}`")),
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

    pub(super) fn constraint(
        &mut self,
        raw: RawConstraint,
        span: Span,
        ctx: &str,
    ) -> Option<Constraint> {
        let name = self.name(&raw.name, &span, ctx, "name");
        let help = "`kind` is one of \"pin\", \"tie\", \"weld\", \"joint\"";
        let raw_kind = self.kind(&raw.kind, &span, ctx, help)?;
        let contact = self.contact(&raw, raw_kind, ctx);
        let kind = match raw_kind {
            RawConstraintKind::Pin | RawConstraintKind::Weld => {
                let weld = raw_kind == RawConstraintKind::Weld;
                let what = if weld {
                    "a `weld` constraint"
                } else {
                    "a `pin` constraint"
                };
                self.not_allowed(&raw.other_link, "other_link", what);
                self.not_allowed(&raw.other_point, "other_point", what);
                self.not_allowed(&raw.joint, "joint", what);
                let link = self.name(&raw.link, &span, ctx, "link");
                let point = self.point(&raw.point, ctx, "point");
                if weld {
                    let axes = match &raw.axes {
                        None => Some(PoseAxis::ALL.to_vec()),
                        Some(a) => {
                            self.pose_axes(a, ctx, "\"x\", \"y\", \"z\", \"rx\", \"ry\", \"rz\"")
                        }
                    };
                    let target = self.target3(&raw.target, ctx);
                    ConstraintKind::Weld {
                        link: link?,
                        point: point?,
                        axes: axes?,
                        target: target?,
                    }
                } else {
                    let axes = self.axes(&raw.axes, &span, ctx);
                    let target = self.target3(&raw.target, ctx);
                    ConstraintKind::Pin {
                        link: link?,
                        point: point?,
                        axes: axes?,
                        target: target?,
                    }
                }
            }
            RawConstraintKind::Tie => {
                self.not_allowed(&raw.joint, "joint", "a `tie` constraint");
                let link = self.name(&raw.link, &span, ctx, "link");
                let other = self.name(&raw.other_link, &span, ctx, "other_link");
                let point = self.point(&raw.point, ctx, "point");
                let other_point = self.point(&raw.other_point, ctx, "other_point");
                let axes = self.axes(&raw.axes, &span, ctx);
                let target = self.target3(&raw.target, ctx);
                ConstraintKind::Tie {
                    link: link?,
                    point: point?,
                    other_link: other?,
                    other_point: other_point?,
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
            contact: contact?,
            span,
        })
    }
}
