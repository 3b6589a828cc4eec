//! `[operating_point]`: q and v by coordinate name, and how u₀ is chosen.

use super::values::name_of;
use super::Parser;
use crate::spec::raw::{NameMap, RawOperatingPoint};
use crate::spec::types::*;

impl Parser<'_> {
    pub(super) fn operating_point(&mut self, raw: RawOperatingPoint) {
        if let Some(q) = &raw.q {
            self.spec.operating_point.q = self.name_map(q, "[operating_point] q");
        }
        if let Some(v) = &raw.v {
            self.spec.operating_point.v = self.name_map(v, "[operating_point] v");
        }
        if let Some(u0) = raw.u0 {
            self.spec.operating_point.u0 = *u0.get_ref();
            self.spec.operating_point.u0_span = Some(u0.span());
        }
    }

    /// `{ coordinate = value, … }` in file order; entries whose value has errors are left out.
    fn name_map(&mut self, m: &NameMap, ctx: &str) -> Vec<(Name, Number)> {
        let mut out = Vec::new();
        for (k, v) in m.get_ref() {
            let name = name_of(k);
            if let Some(n) = self.number(v, &m.span(), &format!("{ctx} `{}`", name.name)) {
                out.push((name, n));
            }
        }
        out.sort_by_key(|(n, _)| n.span.start);
        out
    }
}
