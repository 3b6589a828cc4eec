//! The TOML shape, as serde reads it: every section `deny_unknown_fields`, every value
//! `Spanned` so that later checks can point at it. Kind-specific keys are all optional
//! here; `parse` decides which apply to which `kind`.

use std::collections::BTreeMap;
use std::fmt;

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use toml::Spanned;

use super::types::{
    InputPoint, LinearizationMethod, LoadEstimate, Scalar, Search, Solver, StaticStates, Tune,
};

/// `impl Deserialize for $ty` by a visitor that takes what its arms name: a number
/// (`number: |v| …`, `v: f64`; an integer is read as `v as f64`), a string
/// (`str: |v| …`, `v: &str`), a list of `T` (`seq<T>: |v| …`, `v: Vec<T>`), or a table
/// (`map<K, V>: |v| …`, `v: BTreeMap<K, V>`); anything else is refused with `$expecting`.
macro_rules! deserialize_any {
    (
        $ty:ident, $expecting:literal
        $(, number: |$n:ident| $number:expr)?
        $(, str: |$s:ident| $str:expr)?
        $(, seq<$item:ty>: |$l:ident| $seq:expr)?
        $(, map<$key:ty, $value:ty>: |$m:ident| $map:expr)?
    ) => {
        impl<'de> Deserialize<'de> for $ty {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<$ty, D::Error> {
                struct V;
                impl<'de> Visitor<'de> for V {
                    type Value = $ty;
                    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                        f.write_str($expecting)
                    }
                    $(
                        fn visit_i64<E: de::Error>(self, v: i64) -> Result<$ty, E> {
                            self.visit_f64(v as f64)
                        }
                        fn visit_u64<E: de::Error>(self, v: u64) -> Result<$ty, E> {
                            self.visit_f64(v as f64)
                        }
                        fn visit_f64<E: de::Error>(self, $n: f64) -> Result<$ty, E> {
                            Ok($number)
                        }
                    )?
                    $(
                        fn visit_str<E: de::Error>(self, $s: &str) -> Result<$ty, E> {
                            Ok($str)
                        }
                    )?
                    $(
                        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<$ty, A::Error> {
                            let mut $l = Vec::new();
                            while let Some(x) = seq.next_element::<$item>()? {
                                $l.push(x);
                            }
                            Ok($seq)
                        }
                    )?
                    $(
                        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<$ty, A::Error> {
                            let mut $m = BTreeMap::new();
                            while let Some((k, v)) = map.next_entry::<$key, $value>()? {
                                $m.insert(k, v);
                            }
                            Ok($map)
                        }
                    )?
                }
                d.deserialize_any(V)
            }
        }
    };
}

/// A number, or a string holding an arithmetic expression (evaluated by `parse`).
#[derive(Debug, Clone)]
pub enum Expr {
    Number(f64),
    Text(String),
}

deserialize_any!(
    Expr,
    "a number or an expression string such as \"pi/4\"",
    number: |v| Expr::Number(v),
    str: |v| Expr::Text(v.to_string())
);

/// `[x, y, z]` (or any length; `parse` checks it), entries numbers or expressions.
pub(crate) type Numbers = Spanned<Vec<Spanned<Expr>>>;

/// A map from names (e.g. `"q.joint1"`) to numbers, keys and values spanned.
pub(crate) type NameMap = Spanned<BTreeMap<Spanned<String>, Spanned<Expr>>>;

/// One number or a list of numbers (`noise`, `target`).
#[derive(Debug, Clone)]
pub enum OneOrMany {
    One(Spanned<Expr>),
    Many(Vec<Spanned<Expr>>),
}

// A bare scalar has no inner span here; `parse` uses the outer `Spanned`'s.
deserialize_any!(
    OneOrMany,
    "a number, an expression string, or a list of them",
    number: |v| OneOrMany::One(Spanned::new(0..0, Expr::Number(v))),
    str: |v| OneOrMany::One(Spanned::new(0..0, Expr::Text(v.to_string()))),
    seq<Spanned<Expr>>: |v| OneOrMany::Many(v)
);

/// A block of `[output]`: a word (`"ones"`, `"zero"`), a number, or a matrix.
#[derive(Debug, Clone)]
pub enum RawBlock {
    Word(String),
    Number(f64),
    Matrix(Vec<Vec<f64>>),
}

deserialize_any!(
    RawBlock,
    "\"ones\", \"zero\", a number, or a matrix [[…], …]",
    number: |v| RawBlock::Number(v),
    str: |v| RawBlock::Word(v.to_string()),
    seq<Vec<f64>>: |v| RawBlock::Matrix(v)
);

/// `weights`: one map, or a list of maps (one row of z each).
#[derive(Debug, Clone)]
pub struct RawWeights(pub Vec<BTreeMap<Spanned<String>, Spanned<Expr>>>);

deserialize_any!(
    RawWeights,
    "a table { \"q.joint\" = weight, … } or a list of such tables",
    seq<BTreeMap<Spanned<String>, Spanned<Expr>>>: |v| RawWeights(v),
    map<Spanned<String>, Spanned<Expr>>: |v| RawWeights(vec![v])
);

/// `[output] effort`: one weight for every actuator, or a table actuated coordinate → weight.
#[derive(Debug, Clone)]
pub enum RawEffort {
    All(f64),
    Each(BTreeMap<Spanned<String>, Spanned<f64>>),
}

deserialize_any!(
    RawEffort,
    "a number, or a table { actuated_joint = weight, … }",
    number: |v| RawEffort::All(v),
    map<Spanned<String>, Spanned<f64>>: |v| RawEffort::Each(v)
);

/// `[output] contact`: one weight for every ground contact, or a table contact → weight.
#[derive(Debug, Clone)]
pub struct RawContactWeight(pub RawEffort);

deserialize_any!(
    RawContactWeight,
    "a number, or a table { contact_name = weight, … }",
    number: |v| RawContactWeight(RawEffort::All(v)),
    map<Spanned<String>, Spanned<f64>>: |v| RawContactWeight(RawEffort::Each(v))
);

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
    pub contact: Option<Spanned<RawContact>>,
    pub friction: Option<Spanned<f64>>,
    pub normal: Option<Numbers>,
    pub sole: Option<Spanned<RawSole>>,
}

/// `contact` of a constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RawContact {
    Ground,
    Bilateral,
}

/// `sole = { x = [min, max], y = [min, max] }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSole {
    pub x: Option<Spanned<Vec<f64>>>,
    pub y: Option<Spanned<Vec<f64>>>,
}

/// `[operating_point]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOperatingPoint {
    pub q: Option<NameMap>,
    pub v: Option<NameMap>,
    pub u0: Option<Spanned<InputPoint>>,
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

deserialize_any!(
    RawPoint,
    "\"com\" or a point [x, y, z]",
    str: |v| RawPoint::Word(v.to_string()),
    seq<Spanned<Expr>>: |v| RawPoint::Coordinates(v)
);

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
    pub contact: Option<Spanned<RawContactWeight>>,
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
    pub tune: Option<Spanned<Tune>>,
    pub solver: Option<Spanned<Solver>>,
}

/// `[codegen]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCodegen {
    pub sample_rate_hz: Option<Spanned<f64>>,
    pub saturate: Option<bool>,
    pub crate_name: Option<Spanned<String>>,
    pub scalar: Option<Spanned<Scalar>>,
}
