//! The TOML shape, as serde reads it: every section `deny_unknown_fields`, every value
//! `Spanned` so that later checks can point at it. Kind-specific keys are all optional
//! here; `parse` decides which apply to which `kind`.

use std::collections::BTreeMap;
use std::fmt;

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use toml::Spanned;

use super::types::{LinearizationMethod, LoadEstimate, Search, StaticStates};

/// A number, or a string holding an arithmetic expression (evaluated by `parse`).
#[derive(Debug, Clone)]
pub enum Expr {
    Number(f64),
    Text(String),
}

impl<'de> Deserialize<'de> for Expr {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Expr, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Expr;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or an expression string such as \"pi/4\"")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Expr, E> {
                Ok(Expr::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Expr, E> {
                Ok(Expr::Number(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Expr, E> {
                Ok(Expr::Number(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<Expr, E> {
                Ok(Expr::Text(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

/// `[x, y, z]` (or any length; `parse` checks it), entries numbers or expressions.
pub type Numbers = Spanned<Vec<Spanned<Expr>>>;

/// A map from names (e.g. `"q.joint1"`) to numbers, keys and values spanned.
pub type NameMap = Spanned<BTreeMap<Spanned<String>, Spanned<Expr>>>;

/// One number or a list of numbers (`noise`, `target`).
#[derive(Debug, Clone)]
pub enum OneOrMany {
    One(Spanned<Expr>),
    Many(Vec<Spanned<Expr>>),
}

impl<'de> Deserialize<'de> for OneOrMany {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<OneOrMany, D::Error> {
        // A bare scalar has no inner span here; `parse` uses the outer `Spanned`'s.
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = OneOrMany;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number, an expression string, or a list of them")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<OneOrMany, E> {
                Ok(OneOrMany::One(Spanned::new(0..0, Expr::Number(v as f64))))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<OneOrMany, E> {
                Ok(OneOrMany::One(Spanned::new(0..0, Expr::Number(v as f64))))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<OneOrMany, E> {
                Ok(OneOrMany::One(Spanned::new(0..0, Expr::Number(v))))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<OneOrMany, E> {
                Ok(OneOrMany::One(Spanned::new(
                    0..0,
                    Expr::Text(v.to_string()),
                )))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<OneOrMany, A::Error> {
                let mut out = Vec::new();
                while let Some(x) = seq.next_element::<Spanned<Expr>>()? {
                    out.push(x);
                }
                Ok(OneOrMany::Many(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// A block of `[output]`: a word (`"ones"`, `"zero"`), a number, or a matrix.
#[derive(Debug, Clone)]
pub enum RawBlock {
    Word(String),
    Number(f64),
    Matrix(Vec<Vec<f64>>),
}

impl<'de> Deserialize<'de> for RawBlock {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<RawBlock, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawBlock;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"ones\", \"zero\", a number, or a matrix [[…], …]")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawBlock, E> {
                Ok(RawBlock::Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawBlock, E> {
                Ok(RawBlock::Number(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawBlock, E> {
                Ok(RawBlock::Number(v))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawBlock, E> {
                Ok(RawBlock::Word(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawBlock, A::Error> {
                let mut rows = Vec::new();
                while let Some(r) = seq.next_element::<Vec<f64>>()? {
                    rows.push(r);
                }
                Ok(RawBlock::Matrix(rows))
            }
        }
        d.deserialize_any(V)
    }
}

/// `weights`: one map, or a list of maps (one row of z each).
#[derive(Debug, Clone)]
pub struct RawWeights(pub Vec<BTreeMap<Spanned<String>, Spanned<Expr>>>);

impl<'de> Deserialize<'de> for RawWeights {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<RawWeights, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawWeights;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table { \"q.joint\" = weight, … } or a list of such tables")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawWeights, A::Error> {
                let mut row = BTreeMap::new();
                while let Some((k, v)) = map.next_entry::<Spanned<String>, Spanned<Expr>>()? {
                    row.insert(k, v);
                }
                Ok(RawWeights(vec![row]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawWeights, A::Error> {
                let mut rows = Vec::new();
                while let Some(r) =
                    seq.next_element::<BTreeMap<Spanned<String>, Spanned<Expr>>>()?
                {
                    rows.push(r);
                }
                Ok(RawWeights(rows))
            }
        }
        d.deserialize_any(V)
    }
}

/// `[output] effort`: one weight for every actuator, or a table actuated coordinate → weight.
#[derive(Debug, Clone)]
pub enum RawEffort {
    All(f64),
    Each(BTreeMap<Spanned<String>, Spanned<f64>>),
}

impl<'de> Deserialize<'de> for RawEffort {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<RawEffort, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawEffort;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number, or a table { actuated_joint = weight, … }")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawEffort, E> {
                Ok(RawEffort::All(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawEffort, E> {
                Ok(RawEffort::All(v as f64))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawEffort, E> {
                Ok(RawEffort::All(v))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawEffort, A::Error> {
                let mut each = BTreeMap::new();
                while let Some((k, v)) = map.next_entry::<Spanned<String>, Spanned<f64>>()? {
                    each.insert(k, v);
                }
                Ok(RawEffort::Each(each))
            }
        }
        d.deserialize_any(V)
    }
}

/// A world axis as written.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RawAxis {
    X,
    Y,
    Z,
}

/// An entry of a constraint's `axes`: a world axis of position, or (`weld` only) of
/// rotation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RawPoseAxis {
    X,
    Y,
    Z,
    Rx,
    Ry,
    Rz,
}

/// `kind` of a constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RawConstraintKind {
    Pin,
    Tie,
    Joint,
    Weld,
}

/// `[[constraint]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawConstraint {
    pub name: Option<Spanned<String>>,
    pub kind: Option<Spanned<RawConstraintKind>>,
    pub link: Option<Spanned<String>>,
    pub point: Option<Numbers>,
    pub other_link: Option<Spanned<String>>,
    pub other_point: Option<Numbers>,
    pub axes: Option<Spanned<Vec<Spanned<RawPoseAxis>>>>,
    pub target: Option<Spanned<OneOrMany>>,
    pub joint: Option<Spanned<String>>,
}

/// `u0`.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RawInputPoint {
    Zero,
    Equilibrium,
}

/// `[operating_point]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOperatingPoint {
    pub q: Option<NameMap>,
    pub v: Option<NameMap>,
    pub u0: Option<Spanned<RawInputPoint>>,
}

/// `kind` of a sensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RawSensorKind {
    Linear,
    Orientation,
    AngularRate,
}

/// `[[sensor]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSensor {
    pub name: Option<Spanned<String>>,
    pub kind: Option<Spanned<RawSensorKind>>,
    pub row: Option<NameMap>,
    pub frame: Option<Spanned<String>>,
    pub axis: Option<Spanned<RawAxis>>,
    pub noise: Option<Spanned<OneOrMany>>,
}

/// `kind` of a disturbance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RawDisturbanceKind {
    Force,
    Joint,
}

/// `point` of a force: `"com"` or coordinates.
#[derive(Debug, Clone)]
pub enum RawPoint {
    Word(String),
    Coordinates(Vec<Spanned<Expr>>),
}

impl<'de> Deserialize<'de> for RawPoint {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<RawPoint, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawPoint;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("\"com\" or a point [x, y, z]")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawPoint, E> {
                Ok(RawPoint::Word(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawPoint, A::Error> {
                let mut out = Vec::new();
                while let Some(x) = seq.next_element::<Spanned<Expr>>()? {
                    out.push(x);
                }
                Ok(RawPoint::Coordinates(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// `[[disturbance]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDisturbance {
    pub name: Option<Spanned<String>>,
    pub kind: Option<Spanned<RawDisturbanceKind>>,
    pub link: Option<Spanned<String>>,
    pub point: Option<Spanned<RawPoint>>,
    pub direction: Option<Numbers>,
    pub joint: Option<Spanned<String>>,
}

/// `[loads]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLoads {
    pub estimate: Option<Spanned<LoadEstimate>>,
    pub unit: Option<Spanned<f64>>,
}

/// `[[load]]`: a coordinate, or a force at a point of a link.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLoad {
    pub name: Option<Spanned<String>>,
    pub coordinate: Option<Spanned<String>>,
    pub link: Option<Spanned<String>>,
    pub point: Option<Spanned<RawPoint>>,
    pub direction: Option<Numbers>,
}

/// `[output]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOutput {
    #[serde(rename = "C1", alias = "c1")]
    pub c1: Option<Spanned<RawBlock>>,
    #[serde(rename = "C2", alias = "c2")]
    pub c2: Option<Spanned<RawBlock>>,
    #[serde(rename = "D3", alias = "d3")]
    pub d3: Option<Spanned<RawBlock>>,
    pub weights: Option<Spanned<RawWeights>>,
    pub effort: Option<Spanned<RawEffort>>,
}

/// `[linearization]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLinearization {
    pub method: Option<Spanned<LinearizationMethod>>,
    pub basis: Option<Spanned<Vec<Vec<f64>>>>,
    pub static_basis: Option<Spanned<Vec<Vec<f64>>>>,
    pub static_states: Option<Spanned<StaticStates>>,
    pub rank_tolerance: Option<Spanned<f64>>,
}

/// `[synthesis]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSynthesis {
    pub search: Option<Spanned<Search>>,
    pub kappa_step: Option<Spanned<f64>>,
    pub epsilon: Option<Spanned<Vec<f64>>>,
    pub max_gain_kr: Option<Spanned<f64>>,
    pub max_gain_l: Option<Spanned<f64>>,
    pub margin: Option<Spanned<f64>>,
    pub min_decay_rate: Option<Spanned<f64>>,
}

/// `[codegen]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCodegen {
    pub sample_rate_hz: Option<Spanned<f64>>,
    pub saturate: Option<bool>,
    pub crate_name: Option<Spanned<String>>,
}
