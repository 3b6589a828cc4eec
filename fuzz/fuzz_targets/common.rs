//! What every target shares: rendering an error as the CLI does (miette's graphical
//! handler), so that a label outside the text or inside a character shows up here too;
//! and making a stack overflow a reported crash.

use miette::{Diagnostic, GraphicalReportHandler, GraphicalTheme};

/// Renders `d` (with its related diagnostics) to a string; panics only if miette fails.
pub fn render(d: &dyn Diagnostic) -> String {
    let mut out = String::new();
    GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor())
        .with_width(100)
        .render_report(&mut out, d)
        .expect("miette renders the diagnostic");
    out
}

/// Every label of `d` lies inside `text` on character boundaries.
pub fn check_labels(d: &dyn Diagnostic, text: &str) {
    for label in d.labels().into_iter().flatten() {
        let (start, end) = (label.offset(), label.offset() + label.len());
        assert!(end <= text.len(), "{d}: label {start}..{end} past the end");
        assert!(
            text.is_char_boundary(start) && text.is_char_boundary(end),
            "{d}: label {start}..{end} splits a character"
        );
    }
}

/// Lets libFuzzer report a stack overflow like any crash (with the input saved).
///
/// libFuzzer's `main` is C++, so Rust's runtime never installs its stack-overflow
/// handler, and libFuzzer's SIGSEGV handler runs on the exhausted stack itself: the
/// process died of a bare SIGSEGV, with no message and no artifact. This gives the
/// thread an alternate signal stack and re-registers libFuzzer's handler to run on it.
/// Called at the start of every input; it acts once.
pub fn report_stack_overflow() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        const SIZE: usize = 1 << 20;
        let stack: &'static mut [u8] = Box::leak(vec![0u8; SIZE].into_boxed_slice());
        // SAFETY: the alternate stack lives for the rest of the process (leaked); the
        // handlers are the ones libFuzzer installed, only their flags change.
        unsafe {
            let ss = libc::stack_t {
                ss_sp: stack.as_mut_ptr().cast(),
                ss_flags: 0,
                ss_size: SIZE,
            };
            assert_eq!(libc::sigaltstack(&ss, std::ptr::null_mut()), 0);
            for signal in [libc::SIGSEGV, libc::SIGBUS] {
                let mut action: libc::sigaction = std::mem::zeroed();
                libc::sigaction(signal, std::ptr::null(), &mut action);
                if action.sa_sigaction != libc::SIG_DFL && action.sa_sigaction != libc::SIG_IGN {
                    action.sa_flags |= libc::SA_ONSTACK;
                    libc::sigaction(signal, &action, std::ptr::null_mut());
                }
            }
        }
    });
}
