//! The words of the option enums (the spec's, the CLI's and the JSON's), taken from the
//! enums' serde names: each enum spells its words once, in its `#[serde(...)]` attributes,
//! and [`serde_names!`] derives the rest from them. Imports nothing of the crate.
//!
//! For a unit-only enum with `Copy`, `Serialize` and `Deserialize` (derived, no explicit
//! discriminants), `crate::names::serde_names!(Base);` gives:
//!
//! - `Base::name(&self) -> &'static str`: the word serde writes for the value;
//! - `Base::names() -> &'static [&'static str]`: every word serde accepts, in declaration
//!   order (serde's own variant list, which its "unknown variant" message quotes);
//! - `Display` (the name) and `FromStr` (exactly what serde reads; an unknown word is an
//!   [`UnknownName`] that lists the accepted ones), so `"floating".parse::<Base>()`.

use std::fmt;

use serde::de::{self, Deserialize, Deserializer, Visitor};

/// Every name serde accepts for the unit-only enum `T`, in declaration order: the
/// variant list its derived `Deserialize` hands to `deserialize_enum`.
///
/// # Panics
/// When `T`'s `Deserialize` is not serde's derive of an externally tagged enum (a
/// programming error: [`serde_names!`] is only for such enums, and each one's unit test
/// calls this).
pub(crate) fn names_of<T: for<'de> Deserialize<'de>>() -> &'static [&'static str] {
    match T::deserialize(VariantList) {
        Err(Captured(Some(names))) => names,
        _ => panic!(
            "serde_names! on `{}`, whose Deserialize is not a derived enum's",
            std::any::type_name::<T>()
        ),
    }
}

/// The value of `T` whose serde name is `word` (exactly what serde reads).
pub(crate) fn parse_name<T: for<'de> Deserialize<'de>>(word: &str) -> Result<T, UnknownName> {
    T::deserialize(de::value::StrDeserializer::<de::value::Error>::new(word)).map_err(|_| {
        UnknownName {
            value: word.to_string(),
            names: names_of::<T>(),
        }
    })
}

/// A word that is none of an option's names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownName {
    /// The word given.
    pub value: String,
    /// The accepted words, in declaration order.
    pub names: &'static [&'static str],
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown value `{}`, expected one of ", self.value)?;
        for (i, n) in self.names.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "`{n}`")?;
        }
        Ok(())
    }
}

impl std::error::Error for UnknownName {}

/// `name()`, `names()`, `Display` and `FromStr` of unit-only enums, from their serde
/// names (see the module documentation).
macro_rules! serde_names {
    ($($t:ident),+ $(,)?) => {$(
        impl $t {
            /// The word the spec, the CLI and the JSON use for this value (its serde name).
            pub fn name(&self) -> &'static str {
                $crate::names::names_of::<$t>()[*self as usize]
            }

            /// Every word accepted for this option, in declaration order (its serde names).
            pub fn names() -> &'static [&'static str] {
                $crate::names::names_of::<$t>()
            }
        }

        impl ::std::fmt::Display for $t {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl ::std::str::FromStr for $t {
            type Err = $crate::names::UnknownName;

            fn from_str(word: &str) -> Result<$t, $crate::names::UnknownName> {
                $crate::names::parse_name(word)
            }
        }
    )+};
}
pub(crate) use serde_names;

/// Test support: `T`'s names are exactly `expected`, and `name()`, `Display`, `FromStr`
/// and serde (JSON both ways) agree on every one of them.
#[cfg(test)]
macro_rules! assert_serde_names {
    ($t:ident, $expected:expr) => {{
        let expected: &[&str] = &$expected;
        assert_eq!($t::names(), expected, "names of {}", stringify!($t));
        for word in expected {
            let value: $t = word.parse().unwrap();
            assert_eq!(value.name(), *word);
            assert_eq!(value.to_string(), *word);
            assert_eq!(
                serde_json::to_string(&value).unwrap(),
                format!("\"{word}\"")
            );
            let back: $t = serde_json::from_str(&format!("\"{word}\"")).unwrap();
            assert_eq!(back.name(), *word);
        }
        let unknown = "no such word".parse::<$t>().unwrap_err();
        assert_eq!(unknown.names, expected);
    }};
}
#[cfg(test)]
pub(crate) use assert_serde_names;

/// The error [`VariantList`] returns: the variant list when serde asked for an enum.
#[derive(Debug)]
struct Captured(Option<&'static [&'static str]>);

impl fmt::Display for Captured {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("not an enum")
    }
}

impl std::error::Error for Captured {}

impl de::Error for Captured {
    fn custom<M: fmt::Display>(_: M) -> Self {
        Captured(None)
    }
}

/// A deserializer that reads nothing: it answers serde's `deserialize_enum` with the
/// variant list it was given.
struct VariantList;

impl<'de> Deserializer<'de> for VariantList {
    type Error = Captured;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Captured> {
        Err(Captured(None))
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Captured> {
        Err(Captured(Some(variants)))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
        byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map struct
        identifier ignored_any
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
    #[serde(rename_all = "snake_case")]
    enum Shape {
        Round,
        SharpCorner,
    }
    serde_names!(Shape);

    #[test]
    fn names_come_from_serde() {
        assert_serde_names!(Shape, ["round", "sharp_corner"]);
        assert_eq!(Shape::SharpCorner.name(), "sharp_corner");
        assert_eq!("round".parse::<Shape>(), Ok(Shape::Round));
    }

    #[test]
    fn an_unknown_word_lists_the_names() {
        let e = "Round".parse::<Shape>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown value `Round`, expected one of `round`, `sharp_corner`"
        );
    }

    #[test]
    #[should_panic(expected = "not a derived enum")]
    fn a_struct_has_no_names() {
        #[derive(serde::Deserialize)]
        struct NotAnEnum {
            _x: f64,
        }
        names_of::<NotAnEnum>();
    }
}
