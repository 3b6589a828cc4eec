//! `[codegen]`: the sample rate, saturation, the crate name and the scalar type.

use super::Parser;
use crate::spec::error::ErrorKind;
use crate::spec::raw::RawCodegen;

impl Parser<'_> {
    pub(super) fn codegen(&mut self, raw: RawCodegen) {
        if let Some(Some(r)) =
            self.positive(&raw.sample_rate_hz, "[codegen] `sample_rate_hz`", false)
        {
            self.spec.codegen.sample_rate_hz = r;
        }
        if let Some(s) = raw.saturate {
            self.spec.codegen.saturate = s;
        }
        if let Some(s) = raw.scalar {
            self.spec.codegen.scalar = *s.get_ref();
        }
        if let Some(n) = &raw.crate_name {
            let name = n.get_ref();
            let valid = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
                && name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
            if valid {
                self.spec.codegen.crate_name = Some(name.clone());
            } else {
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &n.span(),
                    format!("[codegen] `crate_name` `{name}` is not a valid crate name"),
                    "invalid crate name",
                    Some("start with a letter; use letters, digits, `_` and `-`".into()),
                );
            }
        }
    }
}
