//! The spec reader: `Spec::from_toml` then `Spec::check` against a fixed small robot
//! (`robots/three_link.urdf`, read once). Ok or positioned errors whose spans lie inside
//! the text on character boundaries; never a panic, a stack overflow or a hang; the
//! first error renders.
#![no_main]

use std::sync::OnceLock;

use hinfgen::model::Model;
use hinfgen::spec::Spec;
use libfuzzer_sys::fuzz_target;

mod common;

fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        let text = include_str!("../../robots/three_link.urdf");
        hinfgen::urdf::load_str("three_link.urdf", text)
            .expect("the fixed robot loads")
            .model
    })
}

fuzz_target!(|data: &[u8]| {
    common::report_stack_overflow();
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let model = model();
    let result = Spec::from_toml("fuzz.toml", text).and_then(|spec| spec.check(model));
    if let Err(errors) = result {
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
});
