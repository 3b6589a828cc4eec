//! The spec reader: `Spec::from_toml` then `Spec::check` against the shipped robots it
//! can describe (read once): a spec with a fixed base against the three-link arm
//! (`robots/three_link.urdf`) and the planar quadruped with its feet on the ground
//! (`robots/quadruped.urdf`: ground contacts, friction, loads on base coordinates), one
//! with `base = "floating"` against solo12 on a free-flyer (`robots/solo12.urdf`: root
//! coordinates, welds and soles, IMU rows). Ok or positioned errors whose spans lie inside
//! the text on character boundaries; never a panic, a stack overflow or a hang; the
//! first error renders.
#![no_main]

use std::sync::OnceLock;

use hinfgen::model::{Base, Model};
use hinfgen::spec::Spec;
use libfuzzer_sys::fuzz_target;

mod common;

/// The robots a spec of `base` is checked against.
fn models(base: Base) -> &'static [Model] {
    static FIXED: OnceLock<Vec<Model>> = OnceLock::new();
    static FLOATING: OnceLock<Vec<Model>> = OnceLock::new();
    let load = |name: &str, text: &str, base: Base| {
        hinfgen::urdf::load_str(name, text)
            .and_then(|u| u.with_base(base))
            .expect("a shipped robot loads")
            .model
    };
    match base {
        Base::Floating => FLOATING.get_or_init(|| {
            vec![load(
                "solo12.urdf",
                include_str!("../../robots/solo12.urdf"),
                Base::Floating,
            )]
        }),
        _ => FIXED.get_or_init(|| {
            vec![
                load(
                    "three_link.urdf",
                    include_str!("../../robots/three_link.urdf"),
                    Base::Fixed,
                ),
                load(
                    "quadruped.urdf",
                    include_str!("../../robots/quadruped.urdf"),
                    Base::Fixed,
                ),
            ]
        }),
    }
}

fn check_errors(errors: &hinfgen::spec::SpecErrors, text: &str) {
    assert!(!errors.is_empty());
    for e in errors.iter() {
        let span = e.span();
        assert!(
            span.start <= span.end && span.end <= text.len(),
            "{e}: {span:?}"
        );
        assert!(
            text.is_char_boundary(span.start) && text.is_char_boundary(span.end),
            "{e}: {span:?} splits a character"
        );
        assert!(e.to_string().starts_with("fuzz.toml:"), "{e}");
        common::check_labels(e, text);
    }
    // Rendering every error took 90 % of the time (miette wraps text); the first
    // exercises the same code, and the others' spans are checked above.
    common::render(errors.iter().next().expect("an error"));
}

fuzz_target!(|data: &[u8]| {
    common::report_stack_overflow();
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let spec = match Spec::from_toml("fuzz.toml", text) {
        Ok(spec) => spec,
        Err(errors) => return check_errors(&errors, text),
    };
    for model in models(spec.base) {
        if let Err(errors) = spec.check(model) {
            check_errors(&errors, text);
        }
    }
});
