//! Stage `report`: a human report of a verified design — `REPORT.md` with every number that
//! matters, and SVG plots (plotters, SVG backend, no fonts, no browser).
//!
//! | file | content |
//! | --- | --- |
//! | `REPORT.md` | inputs' hash, summary, model, operating point, matrices, gains, poles, checks with margins, solver statistics, timings |
//! | `response.svg` | z(t) for w(t) = e^{−t} from rest, w overlaid (right axis), linear scale |
//! | `response_log.svg` | \|z(t)\| and w(t), log scale |
//! | `gamma_epsilon.svg` | γ(ε) of every ε-search trial, log-log, chosen point and trials without an accepted γ marked |
//! | `poles.svg` | closed-loop poles: all, the slow ones, and the discrete ones when given |
//! | `sigma.svg` | singular values of the closed loop w → z over log ω, γ and the verified ‖T_wz‖∞ |
//! | `push.svg` | the nonlinear loop's ‖q ⊖ q₀‖∞ after pushes at three amplitudes, the sampled linear prediction overlaid (when simulated) |
//! | `contacts.svg` | each ground contact's normal force and friction ratio during the pushes at ½ and 1 × the floor limit, μ drawn (when simulated with ground contacts) |
//! | `roa.svg` | the region of attraction per coordinate and sign, with its bracket (when simulated) |
//!
//! Every number comes from the [`Design`] and the analysis stage; nothing is re-solved.
//! Output is deterministic: the same design and inputs give the same bytes, except the
//! wall-clock timings of the solver, which [`ReportOptions::timings`] leaves out.
//!
//! Files are written to temporary names in the target folder and renamed into place only
//! once every file has been written, so a failure leaves the previous report intact.
//!
//! The sampled-data closed loop (its poles in the z-plane, at the crate's period) is the
//! design's own ([`Design::sampled`]). The main job renders with `timings: false`, so that
//! the checked-in report can be compared for staleness.

mod data;
mod markdown;
pub mod options;
mod plots;
mod simulation;

use std::path::{Path, PathBuf};

use crate::design::Design;
use crate::inputs::Inputs;

pub use data::{
    frequency_grid, horizon, PlotData, PushTrace, Response, Sigma, SimulationData,
    RESPONSE_SAMPLES, SIGMA_SAMPLES, ZOOM_FACTOR,
};
pub use plots::{
    ACCEPTED, DISCRETE_POLE, GAMMA, INPUT, LINEAR, NONLINEAR, NORM, POLE, REJECTED, ROA_BRACKET,
    ROA_CONVERGES, SERIES, SIZE, SLOW_POLE,
};
pub use simulation::HEADING as SIMULATION_HEADING;

/// The report's file names, in the order they are written.
pub const FILES: [&str; 6] = [
    "REPORT.md",
    "response.svg",
    "response_log.svg",
    "gamma_epsilon.svg",
    "poles.svg",
    "sigma.svg",
];

/// The plots of the section "Nonlinear closed loop", written after [`FILES`] when the
/// simulation ran ([`ReportOptions::simulation`]).
pub(crate) const SIMULATION_FILES: [&str; 2] = ["push.svg", "roa.svg"];

/// The plot of the ground contacts' forces during the pushes (when some constraint is a
/// ground contact and a push was traced).
pub(crate) const CONTACTS_FILE: &str = "contacts.svg";

/// Why a report could not be produced.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum ReportError {
    #[error(transparent)]
    #[diagnostic(transparent)]
    Output(#[from] crate::output::OutputError),
    #[error("the report's {what} could not be computed")]
    #[diagnostic(code(hinfgen::report::analysis))]
    Analysis {
        what: String,
        #[source]
        source: crate::analysis::AnalysisError,
    },
    #[error("the plot {plot} could not be drawn: {message}")]
    #[diagnostic(code(hinfgen::report::plot))]
    Plot { plot: String, message: String },
}

/// What a report includes beyond the design.
#[derive(Debug, Clone, Copy)]
pub struct ReportOptions<'a> {
    /// Include the solver's wall-clock timings (default true). They are the only content
    /// that differs between two designs of the same inputs; leave them out for a report
    /// that is checked in and compared byte for byte.
    pub timings: bool,
    /// The nonlinear closed loop's figures and trajectories (`None`: not simulated, and
    /// the section "Nonlinear closed loop" says so and how to run it).
    pub simulation: Option<&'a SimulationData>,
    /// Whether the report's files replace a copy the user edited (default: no, the write
    /// is refused naming the file).
    pub edits: crate::output::Edits,
    /// What `tune = "auto"` chose and tried (its section; `None`: no section).
    pub tuning: Option<&'a crate::design::tuning::Tuning>,
}

impl Default for ReportOptions<'_> {
    fn default() -> Self {
        ReportOptions {
            timings: true,
            simulation: None,
            edits: crate::output::Edits::Keep,
            tuning: None,
        }
    }
}

/// A rendered report: file name → content, in [`FILES`] order.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub files: Vec<(String, String)>,
    /// The data the plots were drawn from.
    pub data: PlotData,
}

/// The files a report was written to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReportFiles {
    /// The folder.
    pub dir: PathBuf,
    /// `dir/REPORT.md`.
    pub report: PathBuf,
    /// The SVG plots, in [`FILES`] order.
    pub plots: Vec<PathBuf>,
}

/// Renders the report in memory.
pub fn render(
    design: &Design,
    inputs: &Inputs,
    opts: &ReportOptions,
) -> Result<Report, ReportError> {
    let data = data::plot_data(design)?;
    let files = vec![
        (
            FILES[0].to_string(),
            markdown::render(design, inputs, &data, opts)?,
        ),
        (FILES[1].to_string(), plots::response(&data)?),
        (FILES[2].to_string(), plots::response_log(&data)?),
        (FILES[3].to_string(), plots::gamma_epsilon(&data)?),
        (FILES[4].to_string(), plots::poles(&data)?),
        (FILES[5].to_string(), plots::sigma(&data)?),
    ];
    let mut files = files;
    if let Some(sim) = opts.simulation {
        files.push((SIMULATION_FILES[0].to_string(), plots::push(sim)?));
        files.push((SIMULATION_FILES[1].to_string(), plots::roa(sim)?));
        if let Some(svg) = plots::contacts(sim)? {
            files.push((CONTACTS_FILE.to_string(), svg));
        }
    }
    Ok(Report { files, data })
}

/// Writes `REPORT.md` and the plots into `dir` (created if missing), with the default
/// options (timings included, no discrete part).
pub fn write_report(
    design: &Design,
    inputs: &Inputs,
    dir: &Path,
) -> Result<ReportFiles, ReportError> {
    write_report_with(design, inputs, dir, &ReportOptions::default())
}

/// [`write_report`] with options.
pub fn write_report_with(
    design: &Design,
    inputs: &Inputs,
    dir: &Path,
    opts: &ReportOptions,
) -> Result<ReportFiles, ReportError> {
    let report = render(design, inputs, opts)?;
    write_files(dir, &report.files, opts.edits)?;
    let mut paths = report.files.iter().map(|(name, _)| dir.join(name));
    let first = paths.next().unwrap_or_else(|| dir.join(FILES[0]));
    Ok(ReportFiles {
        dir: dir.to_path_buf(),
        report: first,
        plots: paths.collect(),
    })
}

/// One Markdown table row, `| a | b | … |`, the way the report's tables write theirs.
fn row(out: &mut String, cells: &[&dyn std::fmt::Display]) {
    use std::fmt::Write as _;
    for c in cells {
        let _ = write!(out, "| {c} ");
    }
    out.push_str("|\n");
}

/// Adds the report's files to `dir` (created if missing) through [`crate::output`]:
/// other files there stay, a file hinfgen did not write is never overwritten.
fn write_files(
    dir: &Path,
    files: &[(String, String)],
    edits: crate::output::Edits,
) -> Result<(), ReportError> {
    let set = files.iter().cloned().collect();
    crate::output::write_folder(dir, &set, crate::output::Mode::Update, edits)?;
    Ok(())
}
