//! What every target does with an error: render it as the CLI does (miette's graphical
//! handler), so that a label outside the text or inside a character shows up here too.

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
