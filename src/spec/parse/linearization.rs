//! `[linearization]`: the method, the static-state model, user bases and the rank tolerance.

use super::Parser;
use crate::spec::raw::RawLinearization;

impl Parser<'_> {
    pub(super) fn linearization(&mut self, raw: RawLinearization) {
        let l = &mut self.spec.linearization;
        if let Some(m) = raw.method {
            l.method = *m.get_ref();
        }
        if let Some(s) = raw.static_states {
            l.static_states = *s.get_ref();
        }
        if let Some(b) = &raw.basis {
            let m = self.matrix(b.get_ref(), &b.span(), "[linearization] `basis`");
            self.spec.linearization.basis = m;
            self.spec.linearization.basis_span = b.span();
        }
        if let Some(b) = &raw.static_basis {
            let m = self.matrix(b.get_ref(), &b.span(), "[linearization] `static_basis`");
            self.spec.linearization.static_basis = m;
            self.spec.linearization.static_basis_span = b.span();
        }
        if let Some(t) = self.positive(
            &raw.rank_tolerance,
            "[linearization] `rank_tolerance`",
            false,
        ) {
            self.spec.linearization.rank_tolerance = t;
        }
    }
}
