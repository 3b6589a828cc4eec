//! `actuated`: the coordinates whose generalized force is an input, in the order of u.

use toml::Spanned;

use super::values::name_of;
use super::Parser;
use crate::spec::error::ErrorKind;
use crate::spec::types::Name;

impl Parser<'_> {
    pub(super) fn actuated(&mut self, a: Spanned<Vec<Spanned<String>>>) {
        if a.get_ref().is_empty() {
            self.sink.push(
                ErrorKind::InvalidValue,
                &a.span(),
                "`actuated` is empty",
                "no actuated joint",
                Some("list at least one joint whose torque the controller sets".into()),
            );
            return;
        }
        let names: Vec<Name> = a.get_ref().iter().map(name_of).collect();
        let before = self.sink.errors.len();
        self.unique(&names, "actuated entry");
        if self.sink.errors.len() == before {
            self.spec.actuated = names;
        }
    }
}
