//! `design.json`'s `integrity`: the SHA-256 of each stored part, so that a reader refuses
//! a file edited after hinfgen wrote it and names the part that changed.
//!
//! A part is a top-level key, or `key.sub` for each key of a top-level object
//! (`discrete.K`, `gains.K_r`, `figures.gamma`, …). Its digest is over the compact JSON of
//! its value: serde_json writes the shortest round-tripping form of every float and reads
//! it back (`float_roundtrip`) to the same bits, so a file's values hash alike on writing
//! and on reading, whatever its layout.

use std::collections::BTreeMap;

use serde_json::Value;

/// The key of the record in `design.json`.
pub(crate) const KEY: &str = "integrity";

/// The digest of every part of `design` (a serialized design without `integrity`).
pub(crate) fn digests(design: &Value) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let Value::Object(top) = design else {
        out.insert(String::new(), digest(design));
        return out;
    };
    for (key, value) in top.iter().filter(|(k, _)| *k != KEY) {
        match value {
            Value::Object(parts) => {
                for (sub, v) in parts {
                    out.insert(format!("{key}.{sub}"), digest(v));
                }
            }
            v => {
                out.insert(key.clone(), digest(v));
            }
        }
    }
    out
}

fn digest(v: &Value) -> String {
    crate::inputs::file_hash(v.to_string().as_bytes())
}

/// What differs between the digests a file records and those of its values, one phrase
/// per part in the parts' order (empty when nothing does).
pub(crate) fn changes(
    recorded: &BTreeMap<String, String>,
    computed: &BTreeMap<String, String>,
) -> Vec<String> {
    let mut out = Vec::new();
    for (part, h) in computed {
        match recorded.get(part) {
            Some(r) if r == h => {}
            Some(_) => out.push(format!("{part} was changed")),
            None => out.push(format!("{part} was added")),
        }
    }
    for part in recorded.keys().filter(|p| !computed.contains_key(*p)) {
        out.push(format!("{part} was removed"));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_changed_number_names_its_part_and_layout_does_not_matter() {
        let a: Value =
            serde_json::from_str(r#"{"d": {"K": [[1.5, 2]], "P": [[0.1]]}, "x": 3}"#).unwrap();
        let spaced: Value =
            serde_json::from_str("{ \"x\" : 3 ,\n \"d\": {\"P\": [[1e-1]], \"K\": [[1.5, 2]]}}")
                .unwrap();
        assert!(changes(&digests(&a), &digests(&spaced)).is_empty());
        let b: Value =
            serde_json::from_str(r#"{"d": {"K": [[1500, 2]], "P": [[0.1]]}, "x": 3}"#).unwrap();
        assert_eq!(changes(&digests(&a), &digests(&b)), ["d.K was changed"]);
        let c: Value = serde_json::from_str(r#"{"d": {"K": [[1.5, 2]]}, "y": 3}"#).unwrap();
        assert_eq!(
            changes(&digests(&a), &digests(&c)),
            ["y was added", "d.P was removed", "x was removed"]
        );
    }
}
