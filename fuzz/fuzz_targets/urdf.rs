//! The URDF reader: `hinfgen::urdf::load_str` on arbitrary text. It must return Ok or a
//! positioned error, never panic, overflow the stack or hang; its labels must lie in
//! the text on character boundaries, and the first error must render.
#![no_main]

use libfuzzer_sys::fuzz_target;

mod common;

fuzz_target!(|data: &[u8]| {
    common::report_stack_overflow();
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match hinfgen::urdf::load_str("fuzz.urdf", text) {
        Ok(loaded) => {
            for w in &loaded.warnings {
                assert!(w.to_string().starts_with("fuzz.urdf:"), "{w}");
                common::render(w);
            }
        }
        Err(errors) => {
            assert!(!errors.errors.is_empty());
            for e in &errors.errors {
                assert!(e.to_string().starts_with("fuzz.urdf:"), "{e}");
                common::check_labels(e, text);
            }
            // Rendering all of them made inputs with many errors take 100 ms (miette
            // reads the text from its start for every label), and those tripped the
            // 1 s timeout on a loaded machine; the first renders, the rest are checked.
            common::render(&errors.errors[0]);
        }
    }
});
