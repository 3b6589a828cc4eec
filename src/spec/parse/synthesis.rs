//! `[synthesis]`: the ε search, the κ step, the gain bounds, the margin and the decay rate.

use super::Parser;
use crate::spec::error::ErrorKind;
use crate::spec::raw::RawSynthesis;

impl Parser<'_> {
    pub(super) fn synthesis(&mut self, raw: RawSynthesis) {
        if let Some(s) = raw.search {
            self.spec.synthesis.search = *s.get_ref();
        }
        if let Some(s) = raw.solver {
            self.spec.synthesis.solver = *s.get_ref();
        }
        if let Some(Some(k)) = self.positive(&raw.kappa_step, "[synthesis] `kappa_step`", false) {
            self.spec.synthesis.kappa_step = k;
        }
        if let Some(e) = &raw.epsilon {
            let v = e.get_ref();
            let ok = v.len() == 2 && v.iter().all(|x| x.is_finite()) && v[0] > 0.0 && v[0] < v[1];
            if ok {
                self.spec.synthesis.epsilon = [v[0], v[1]];
            } else {
                self.sink.push(
                    ErrorKind::InvalidValue,
                    &e.span(),
                    "[synthesis] `epsilon` must be a range [low, high] with 0 < low < high",
                    "not a valid range",
                    Some("e.g. `epsilon = [1e-5, 1.0]`".into()),
                );
            }
        }
        if let Some(x) = self.positive(&raw.max_gain_kr, "[synthesis] `max_gain_kr`", false) {
            self.spec.synthesis.max_gain_kr = x;
        }
        if let Some(x) = self.positive(&raw.max_gain_l, "[synthesis] `max_gain_l`", false) {
            self.spec.synthesis.max_gain_l = x;
        }
        if let Some(x) = self.positive(&raw.margin, "[synthesis] `margin`", true) {
            self.spec.synthesis.margin = x;
        }
        if let Some(Some(x)) =
            self.positive(&raw.min_decay_rate, "[synthesis] `min_decay_rate`", true)
        {
            self.spec.synthesis.min_decay_rate = x;
            self.spec.synthesis.min_decay_rate_given = true;
        }
        if let Some(t) = raw.tune {
            self.spec.synthesis.tune = *t.get_ref();
        }
    }
}
