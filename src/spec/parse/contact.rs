//! A constraint's `contact`: a foot on the ground (`"ground"`, with `friction`, `normal`
//! and a weld's `sole`) or a bilateral constraint (`"bilateral"`, the default). The
//! friction coefficient and the normal may come from the top level (`friction`, gravity),
//! which can be written after the constraints, so [`Parser::contact_defaults`] completes
//! them once the whole file is read.

use toml::Spanned;

use super::Parser;
use crate::spec::error::ErrorKind;
use crate::spec::raw::*;
use crate::spec::types::*;

/// How far (in the squared components of the unit normal) the normal may point along an
/// axis a ground contact does not hold: the rows must push along the normal.
const NORMAL_TOLERANCE: f64 = 1e-9;

impl Parser<'_> {
    /// The `contact` of a constraint of `kind` (its keys checked; `friction` and `normal`
    /// NaN when left to the top level, see [`Parser::contact_defaults`]).
    pub(super) fn contact(
        &mut self,
        raw: &RawConstraint,
        kind: RawConstraintKind,
        ctx: &str,
    ) -> Option<Contact> {
        let ground = match &raw.contact {
            Some(c) if *c.get_ref() == RawContact::Ground => c.span(),
            _ => {
                let what = "a bilateral constraint (add `contact = \"ground\"` for a foot)";
                self.not_allowed(&raw.friction, "friction", what);
                self.not_allowed(&raw.normal, "normal", what);
                self.not_allowed(&raw.sole, "sole", what);
                return Some(Contact::Bilateral);
            }
        };
        if !matches!(kind, RawConstraintKind::Pin | RawConstraintKind::Weld) {
            self.sink.push(
                ErrorKind::InvalidValue,
                &ground,
                format!("{ctx}: a ground contact is a foot: `kind = \"pin\"` (a point foot) or `\"weld\"` (a flat foot)"),
                "not a pin or a weld",
                Some("a tie or a locked joint is never a foot on the ground: write `contact = \"bilateral\"` or leave `contact` out".into()),
            );
            return None;
        }
        let friction = self
            .positive(&raw.friction, &format!("{ctx} `friction`"), false)
            .map(|x| x.unwrap_or(f64::NAN));
        let normal = match &raw.normal {
            None => Some([f64::NAN; 3]),
            Some(n) => self.unit_normal(n, ctx),
        };
        let sole = match &raw.sole {
            None => Some(None),
            Some(s) if kind == RawConstraintKind::Pin => {
                self.sink.push(
                    ErrorKind::KeyNotAllowed,
                    &s.span(),
                    format!("{ctx}: a pin is a point foot; it has no `sole`"),
                    "a sole on a point",
                    Some("to stand on a flat foot, write `kind = \"weld\"` with the rotation axes it holds, e.g. `axes = [\"x\", \"y\", \"z\", \"rx\", \"ry\"]`".into()),
                );
                None
            }
            Some(s) => self.sole(s, ctx).map(Some),
        };
        Some(Contact::Ground(GroundContact {
            friction: friction?,
            normal: normal?,
            sole: sole?,
            span: ground,
        }))
    }

    fn unit_normal(&mut self, n: &Numbers, ctx: &str) -> Option<[f64; 3]> {
        let v = self.vec3(n, &format!("{ctx} `normal`"))?;
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if !(len.is_finite() && len > 0.0) {
            self.sink.push(
                ErrorKind::InvalidValue,
                &n.span(),
                format!("{ctx}: `normal` must be a nonzero direction"),
                "no direction",
                Some("the ground's normal, out of the ground, e.g. `normal = [0, 0, 1]`".into()),
            );
            return None;
        }
        Some([v[0] / len, v[1] / len, v[2] / len])
    }

    fn sole(&mut self, s: &Spanned<RawSole>, ctx: &str) -> Option<Sole> {
        let raw = s.get_ref();
        let mut side = |v: &Option<Spanned<Vec<f64>>>, key: &str| -> Option<[f64; 2]> {
            let Some(v) = v else {
                self.sink.push(
                    ErrorKind::MissingKey,
                    &s.span(),
                    format!("{ctx}: `sole` needs `{key} = [min, max]`"),
                    format!("no `{key}`"),
                    Some("the support rectangle in the link's frame (m), e.g. `sole = { x = [-0.05, 0.05], y = [-0.02, 0.02] }`".into()),
                );
                return None;
            };
            match v.get_ref().as_slice() {
                [a, b] if a.is_finite() && b.is_finite() && a < b => Some([*a, *b]),
                _ => {
                    self.sink.push(
                        ErrorKind::InvalidValue,
                        &v.span(),
                        format!("{ctx}: `sole.{key}` must be [min, max] with min < max (m)"),
                        "not an interval",
                        Some(format!("e.g. `{key} = [-0.05, 0.05]`: where the sole ends on either side of the link's origin along its {key} axis")),
                    );
                    None
                }
            }
        };
        let x = side(&raw.x, "x");
        let y = side(&raw.y, "y");
        Some(Sole { x: x?, y: y? })
    }

    /// Completes every ground contact once the file is read: `friction` from the top
    /// level, `normal` from gravity; then checks that the rows push along the normal and
    /// that a weld holding a tilt has a sole.
    pub(super) fn contact_defaults(&mut self) {
        let top = self.spec.friction;
        // a top-level `friction` written but invalid is reported already
        let top_written = self.spec.key_span("friction").is_some();
        let g = self.spec.gravity;
        let glen = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        let mut constraints = std::mem::take(&mut self.spec.constraints);
        for c in &mut constraints {
            let ctx = format!("constraint `{}`", c.name.as_str());
            let Contact::Ground(gc) = &mut c.contact else {
                continue;
            };
            if gc.friction.is_nan() {
                match top {
                    Some(mu) => gc.friction = mu,
                    None if top_written => {}
                    None => self.sink.push(
                        ErrorKind::MissingKey,
                        &gc.span,
                        format!("{ctx}: a ground contact needs a friction coefficient"),
                        "no `friction` here or at the top level",
                        Some("add `friction = 0.8` at the top of the spec (every foot; dry rubber on concrete is about 0.8) or in this table".into()),
                    ),
                }
            }
            if gc.normal[0].is_nan() {
                if glen > 0.0 && glen.is_finite() {
                    gc.normal = [-g[0] / glen, -g[1] / glen, -g[2] / glen];
                } else {
                    self.sink.push(
                        ErrorKind::MissingKey,
                        &gc.span,
                        format!("{ctx}: without gravity the ground's normal is not known"),
                        "no `normal`",
                        Some("give it: `normal = [0, 0, 1]` (out of the ground)".into()),
                    );
                    continue;
                }
            }
            let n = gc.normal;
            let (held, tilts) = match &c.kind {
                ConstraintKind::Pin { axes, .. } => (axes.clone(), false),
                ConstraintKind::Weld { axes, .. } => {
                    let t: Vec<Axis> = axes
                        .iter()
                        .filter_map(|a| match a {
                            PoseAxis::Translation(t) => Some(*t),
                            PoseAxis::Rotation(_) => None,
                        })
                        .collect();
                    // a rotation row about an axis across the normal needs a moment the
                    // sole must carry; one about the normal itself is torsion
                    let tilt = axes.iter().any(|a| match a {
                        PoseAxis::Rotation(r) => n[r.index()].abs() < 1.0 - 1e-9,
                        PoseAxis::Translation(_) => false,
                    });
                    (t, tilt)
                }
                _ => continue,
            };
            let unheld: f64 = [Axis::X, Axis::Y, Axis::Z]
                .iter()
                .filter(|a| !held.contains(a))
                .map(|a| n[a.index()] * n[a.index()])
                .sum();
            if unheld > NORMAL_TOLERANCE {
                let missing: Vec<&str> = [Axis::X, Axis::Y, Axis::Z]
                    .iter()
                    .filter(|a| !held.contains(a) && n[a.index()] != 0.0)
                    .map(|a| a.as_str())
                    .collect();
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &gc.span,
                    format!(
                        "{ctx}: a ground contact pushes along the normal [{}, {}, {}], but its rows do not hold the foot along it",
                        n[0] + 0.0, n[1] + 0.0, n[2] + 0.0
                    ),
                    "the normal force has no row",
                    Some(format!("add {} to `axes`", missing.iter().map(|a| format!("\"{a}\"")).collect::<Vec<_>>().join(", "))),
                );
            }
            if tilts && gc.sole.is_none() {
                self.sink.push(
                    ErrorKind::MissingKey,
                    &gc.span,
                    format!("{ctx}: a flat foot that holds a tilt needs its `sole`: the moment it may carry depends on it"),
                    "no `sole`",
                    Some("add `sole = { x = [min, max], y = [min, max] }` (m, the link's frame; `hinfgen check` prints the foot's collision geometry), or hold no tilt (leave \"rx\", \"ry\" out of `axes`)".into()),
                );
            }
        }
        self.spec.constraints = constraints;
    }
}
