//! One function per command: load, call the library, print.

use std::path::Path;

use miette::Report;

use hinfgen::inputs;
use hinfgen::job::{MainJob, Observer, Simulated, Stage};
use hinfgen::linearize::{self, LinearizeOptions, Method, StaticModel};
use hinfgen::model::Base;
use hinfgen::present::num;
use hinfgen::{Design, StoredDesign};

use super::args::MainArgs;
use super::print;
use super::progress::{JobProgress, Progress};
use super::Failure;

fn print_warnings(loaded: &hinfgen::urdf::LoadedUrdf) {
    for w in &loaded.warnings {
        eprintln!("{:?}", Report::new(w.clone()));
    }
}

fn json<T: serde::Serialize>(value: &T) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(value)
        .map_err(|e| Failure::Message(format!("cannot write JSON: {e}")))?;
    println!("{text}");
    Ok(())
}

pub(crate) fn init(urdf: &Path, base: Base, out: Option<&Path>) -> Result<(), Failure> {
    let loaded = inputs::load_urdf(urdf, base)?;
    print_warnings(&loaded);
    let text = hinfgen::starter::starter_spec(&loaded, base)?;
    // what the spec's comments warn of, also where the user looks first
    let warned: Vec<&str> = text
        .lines()
        .filter_map(|l| l.strip_prefix("# warning: "))
        .collect();
    if !warned.is_empty() {
        eprintln!("warning: {}", warned.join(" "));
    }
    match out {
        None => print!("{text}"),
        Some(path) => {
            if path.exists() {
                return Err(Failure::Message(format!(
                    "{} exists; hinfgen init does not overwrite a spec: remove it or choose another --out",
                    path.display()
                )));
            }
            std::fs::write(path, text)
                .map_err(|e| Failure::Message(format!("cannot write {}: {e}", path.display())))?;
            eprintln!("wrote {}", path.display());
        }
    }
    Ok(())
}

pub(crate) fn check(urdf: &Path, spec: Option<&Path>, base: Option<Base>) -> Result<(), Failure> {
    // Without a spec (none given, none beside the URDF): the model and the names a spec
    // can use, so that a new user can write one.
    if spec.is_none() && !inputs::default_spec_path(urdf, None).exists() {
        let base = base.unwrap_or_default();
        let loaded = inputs::load_urdf(urdf, base)?;
        print_warnings(&loaded);
        print!("{}", hinfgen::starter::summary(&loaded, base));
        return Ok(());
    }
    let inputs = inputs::load(urdf, spec)?;
    if let Some(b) = base.filter(|b| *b != inputs.spec.spec.base) {
        return Err(Failure::Message(format!(
            "--base {} contradicts the spec {}, whose base is `{}`: write `base = \"{}\"` in the spec or drop --base",
            b.name(),
            inputs.spec_path.display(),
            inputs.spec.spec.base.name(),
            b.name()
        )));
    }
    print_warnings(&inputs.urdf);
    print!("{}", hinfgen::starter::check_summary(&inputs)?);
    Ok(())
}

pub(crate) fn dynamics(
    urdf: &Path,
    at: &Path,
    gravity: Option<nalgebra::Vector3<f64>>,
    base: Base,
    as_json: bool,
) -> Result<(), Failure> {
    let loaded = inputs::load_urdf(urdf, base)?;
    let model = &loaded.model;
    let s = inputs::load_state(model, at)?;
    let g = gravity.unwrap_or(hinfgen::dynamics::STANDARD_GRAVITY);
    let snap = hinfgen::dynamics::snapshot(model, &s.q, &s.v, &s.tau, &s.a, &g)?;
    if as_json {
        return json(&snap);
    }
    print_warnings(&loaded);
    print::print_snapshot(model, &snap);
    Ok(())
}

pub(crate) fn linearize(
    urdf: &Path,
    spec: Option<&Path>,
    method: Option<Method>,
    static_states: Option<StaticModel>,
    project: bool,
    as_json: bool,
) -> Result<(), Failure> {
    let inputs = inputs::load(urdf, spec)?;
    let opts = LinearizeOptions {
        method,
        static_model: static_states,
        project,
    };
    let lin = linearize::linearize(&inputs.urdf.model, &inputs.spec, &opts)?;
    if as_json {
        return json(&lin.to_json());
    }
    print_warnings(&inputs.urdf);
    print::print_linearization(&lin);
    Ok(())
}

/// Runs the design with a progress bar of the ε search (hidden when `show` is false,
/// e.g. for `--json`).
fn design_with_progress(
    inputs: &inputs::Inputs,
    opts: &hinfgen::design::DesignOptions,
    show: bool,
) -> Result<Design, hinfgen::DesignError> {
    let bar = Progress::new(show, "ε search", "solves");
    let design = hinfgen::design::design(&inputs.urdf.model, &inputs.spec, opts, |d, t| {
        bar.update(d, t)
    });
    bar.finish();
    design
}

pub(crate) fn synthesize(
    urdf: &Path,
    spec: Option<&Path>,
    search: Option<hinfgen::spec::Search>,
    static_states: Option<StaticModel>,
    as_json: bool,
) -> Result<(), Failure> {
    let inputs = inputs::load(urdf, spec)?;
    let mut opts = hinfgen::design::DesignOptions::from_spec(&inputs.spec);
    opts.linearize.static_model = static_states;
    if let Some(s) = search {
        opts.search.kind = s;
    }
    let design = design_with_progress(&inputs, &opts, !as_json)?;
    if as_json {
        return json(&design.to_json());
    }
    print::print_design(&design);
    Ok(())
}

/// The writer's treatment of edited files for a `--overwrite-edits` switch.
pub(crate) fn edits(overwrite: bool) -> hinfgen::output::Edits {
    if overwrite {
        hinfgen::output::Edits::Overwrite
    } else {
        hinfgen::output::Edits::Keep
    }
}

pub(crate) fn report(
    urdf: &Path,
    spec: Option<&Path>,
    out: Option<&Path>,
    timings: bool,
    edits: hinfgen::output::Edits,
) -> Result<(), Failure> {
    let inputs = inputs::load(urdf, spec)?;
    let dir = out.map_or_else(|| hinfgen::job::default_out_dir(&inputs), Path::to_path_buf);
    // an edited report file stops the run before the design, not after it
    hinfgen::output::preflight(&dir, hinfgen::output::Mode::Update, edits)?;
    let opts = hinfgen::design::DesignOptions::from_spec(&inputs.spec);
    let design = design_with_progress(&inputs, &opts, true)?;
    let report_opts = hinfgen::report::ReportOptions {
        timings,
        edits,
        ..Default::default()
    };
    let files = hinfgen::report::write_report_with(&design, &inputs, &dir, &report_opts)?;
    println!(
        "γ = {}, verified ‖T_wz‖∞ = {}; report written to {}",
        num(design.gamma()),
        num(design.verification.hinf_norm.unwrap_or(f64::NAN)),
        files.report.display()
    );
    for p in &files.plots {
        println!("  {}", p.display());
    }
    Ok(())
}

pub(crate) fn simulate(
    urdf: &Path,
    spec: Option<&Path>,
    design: Option<&Path>,
    opts: &hinfgen::job::SimulateOptions,
) -> Result<(), Failure> {
    let inputs = inputs::load(urdf, spec)?;
    let bar = Progress::new(!opts.json, "simulate", "tasks");
    let out = hinfgen::job::simulate_command(&inputs, design, opts, &|d, t| bar.update(d, t));
    bar.finish();
    let (text, warnings) = out?;
    // on stderr: stdout may be the JSON
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    print!("{text}");
    Ok(())
}

/// The main job's observer: progress lines on stderr, and each stage's figures on stdout
/// as soon as they are known.
struct MainJobView {
    progress: JobProgress,
}

impl Observer for MainJobView {
    fn progress(&self, stage: Stage, done: usize, total: usize) {
        self.progress.progress(stage, done, total);
    }
    fn finished(&self, stage: Stage) {
        self.progress.finished(stage);
    }
    fn designed(&self, design: &Design, artifact: &StoredDesign) {
        print::print_design(design);
        for w in &design.linearization.warnings {
            println!("warning: {w}");
        }
        print::print_sampled(artifact);
    }
    fn gated(&self, gate: &hinfgen::simulate::GateResult) {
        println!(
            "nonlinear plant, the crate's controller in the loop: {}",
            gate.describe()
        );
    }
    fn simulated(&self, s: &Simulated) {
        print::print_simulation(&s.report);
    }
}

pub(crate) fn main_job(args: &MainArgs, urdf: &Path) -> Result<(), Failure> {
    let t0 = std::time::Instant::now();
    let inputs = inputs::load(urdf, args.spec.as_deref())?;
    print_warnings(&inputs.urdf);
    let t_load = t0.elapsed();
    let model = &inputs.urdf.model;
    println!(
        "robot `{}` ({}), {} degrees of freedom; spec {}",
        model.name,
        inputs.urdf.name(),
        model.nv,
        inputs.spec_path.display()
    );
    for n in &inputs.spec.notes {
        println!("  note: {n}");
    }
    // Where the crate goes, checked before any solve: a file or a folder hinfgen did not
    // generate is refused now, not after the design.
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| hinfgen::job::default_out_dir(&inputs));
    let edits = self::edits(args.overwrite_edits);
    hinfgen::output::preflight(&dir, hinfgen::output::Mode::Replace, edits)?;
    let job = MainJob::new()
        .project(args.project)
        .allow_sampled_excess(args.allow_sampled_excess)
        .allow_falling(args.allow_falling)
        .simulate(!args.no_simulate)
        .previous_output(&dir);
    let view = MainJobView {
        progress: JobProgress::new(),
    };
    let out = job.run(&inputs, &view).map_err(|e| match e {
        hinfgen::JobError::Falls(f) => Failure::Message(format!(
            "{f} ({} left as it was)\n  help: {}",
            dir.display(),
            f.fix()
        )),
        e => Failure::from(e),
    })?;
    if args.no_simulate {
        println!(
            "nonlinear experiments: not run (--no-simulate); `hinfgen simulate {}` runs them",
            urdf.display()
        );
    }
    if let Some(t) = &out.tuning {
        print::print_tuning(t);
    }
    print::print_baseline(&out.artifact, &out.baseline_without, out.baseline_reused);
    // the job's own findings (the gate, the contacts' margins, the linear agreement); those
    // of the URDF, the spec, the linearization and the sampled loop are printed already
    let printed: Vec<String> = inputs
        .urdf
        .warnings
        .iter()
        .map(ToString::to_string)
        .chain(inputs.spec.notes.iter().cloned())
        .chain(out.design.linearization.warnings.iter().cloned())
        .chain(out.artifact.figures.sampled.warnings.iter().cloned())
        .collect();
    for w in out.warnings.iter().filter(|w| !printed.contains(w)) {
        println!("warning: {w}");
    }
    let t3 = std::time::Instant::now();
    let files = out.crate_files(&inputs)?;
    let changed = hinfgen::codegen::write_crate(&dir, &files, edits)?;
    let t_codegen = t3.elapsed();
    println!(
        "{} {} (crate `{}`): {}",
        if changed { "wrote" } else { "unchanged" },
        dir.display(),
        out.artifact.crate_name,
        files.keys().cloned().collect::<Vec<_>>().join(", ")
    );
    println!(
        "  test it: cargo test --manifest-path {}",
        dir.join("Cargo.toml").display()
    );
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    let t = &out.timings;
    println!(
        "timings: load {:.0} ms, linearize + synthesis + verification (continuous and sampled) {:.0} ms, nonlinear check {:.0} ms, nonlinear experiments {:.0} ms, codegen {:.0} ms",
        ms(t_load),
        ms(t.design),
        ms(t.gate),
        ms(t.experiments),
        ms(t_codegen)
    );
    Ok(())
}
