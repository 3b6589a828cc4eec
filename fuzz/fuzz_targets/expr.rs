//! The expression parser of spec numbers (`"pi/6"`, `"-2*(pi/3)"`): a finite value or an
//! error whose span lies inside the text on character boundaries; never a panic or a
//! stack overflow however deep the parentheses or signs.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[allow(dead_code)] // only report_stack_overflow is used here
mod common;

fuzz_target!(|data: &[u8]| {
    common::report_stack_overflow();
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match hinfgen::spec::eval_expression(text) {
        Ok(v) => assert!(v.is_finite(), "{text:?} gave {v}"),
        Err(e) => {
            let s = e.span;
            assert!(s.start <= s.end && s.end <= text.len(), "{text:?}: {s:?}");
            assert!(
                text.is_char_boundary(s.start) && text.is_char_boundary(s.end),
                "{text:?}: {s:?} splits a character"
            );
        }
    }
});
