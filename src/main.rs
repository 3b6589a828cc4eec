//! The `hinfgen` command line: a thin shell over the library's stages.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use miette::{Diagnostic, Report};
use nalgebra::{DMatrix, DVector, Vector3};

use hinfgen::inputs;
use hinfgen::linearize::{self, LinearizeOptions, Method, StaticModel};
use hinfgen::model::{Base, JointKind, Model};
use hinfgen::present::{matrix, num, numbered};

#[derive(Parser)]
#[command(
    name = "hinfgen",
    version,
    about = "URDF + constraint spec → verified H∞ observer-based controller crate",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    main: MainArgs,
}

#[derive(Args)]
struct MainArgs {
    /// The robot's URDF (its spec is the same path with .toml unless --spec is given).
    urdf: Option<PathBuf>,
    /// The constraint spec (TOML).
    #[arg(long)]
    spec: Option<PathBuf>,
    /// Where to write the generated crate (default generated/<robot>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Move q₀ onto the constraint manifold first (Gauss–Newton, joint limits kept).
    #[arg(long)]
    project: bool,
    /// Ship a design whose sampled loop (at the crate's rate) exceeds the certified γ.
    #[arg(long)]
    allow_sampled_excess: bool,
    /// Ship a controller that does not hold the nonlinear robot at rest or after a small
    /// push (the check `hinfgen simulate` makes before every crate is written).
    #[arg(long)]
    allow_falling: bool,
    /// Skip the nonlinear experiments after the gate (region of attraction, pushes,
    /// offsets, noise, model error): the crate, REPORT.md and design.json then say they
    /// were not run and how to run them (`hinfgen simulate`).
    #[arg(long)]
    no_simulate: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Validate the URDF and spec and print a model summary.
    Check {
        urdf: PathBuf,
        #[arg(long)]
        spec: Option<PathBuf>,
        /// How the root link is attached: `fixed` (as the URDF is written) or `floating`
        /// (a free-flyer root joint `root_joint`). Default: the spec's `base`, else fixed.
        #[arg(long, value_enum)]
        base: Option<Base>,
    },
    /// Write a commented starting spec for a URDF (stdout, or --out).
    Init {
        urdf: PathBuf,
        /// `fixed` (as the URDF is written) or `floating` (a free-flyer root joint).
        #[arg(long, value_enum, default_value = "fixed")]
        base: Base,
        /// Write the spec here instead of stdout (an existing file is not overwritten).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Evaluate the rigid-body dynamics at a state (Pinocchio's quantities).
    Dynamics {
        urdf: PathBuf,
        /// JSON file {"q": {joint: value}, "v": {…}, "tau": {…}, "a": {…}}; missing entries are 0.
        #[arg(long)]
        at: PathBuf,
        /// Gravity in world axes, m/s² (default 0,0,-9.81).
        #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
        gravity: Option<Vector3<f64>>,
        /// How the root link is attached: `fixed` (default, as the URDF is written) or
        /// `floating` (a free-flyer root joint `root_joint`, as Pinocchio's).
        #[arg(long, value_enum, default_value = "fixed")]
        base: Base,
        #[arg(long)]
        json: bool,
    },
    /// Linearize on the constraint manifold and run the structural checks.
    Linearize {
        urdf: PathBuf,
        #[arg(long)]
        spec: Option<PathBuf>,
        #[arg(long, value_enum)]
        method: Option<Method>,
        /// Static-state model (default: the spec's, else position).
        #[arg(long, value_enum)]
        static_states: Option<StaticModel>,
        /// Move q₀ onto the constraint manifold first (Gauss–Newton, joint limits respected).
        #[arg(long)]
        project: bool,
        #[arg(long)]
        json: bool,
    },
    /// Synthesize the H∞ observer-based controller (Theorem 1) and verify it.
    Synthesize {
        urdf: PathBuf,
        #[arg(long)]
        spec: Option<PathBuf>,
        /// ε search: `auto` (log bracket + bisection, default) or `grid` (the paper's κ grid).
        #[arg(long, value_enum)]
        search: Option<hinfgen::spec::Search>,
        #[arg(long, value_enum)]
        static_states: Option<StaticModel>,
        #[arg(long)]
        json: bool,
    },
    /// Design the controller and write REPORT.md with SVG plots (response, γ(ε), poles, σ).
    Report {
        urdf: PathBuf,
        #[arg(long)]
        spec: Option<PathBuf>,
        /// Folder of the report (default generated/<robot>/).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Leave out the solver's wall-clock timings, so that re-running gives the same bytes.
        #[arg(long)]
        no_timings: bool,
    },
    /// Run the controller in closed loop with the nonlinear constrained plant.
    Simulate {
        urdf: PathBuf,
        #[arg(long)]
        spec: Option<PathBuf>,
        /// A design.json or a folder holding one (default: generated/<robot>/design.json
        /// when present, else the design pipeline).
        #[arg(long)]
        design: Option<PathBuf>,
        #[arg(long, value_enum, default_value = "all")]
        experiment: hinfgen::simulate::Experiment,
        /// RK4 steps per controller sample.
        #[arg(long, default_value_t = 1)]
        substeps: usize,
        /// The links whose masses and inertias the model-error experiment scales
        /// (comma-separated URDF link names; default: all links).
        #[arg(long, value_delimiter = ',', num_args = 1..)]
        model_links: Option<Vec<String>>,
        /// White sensor noise σ per sample (sensor units) of the noise experiment
        /// (default 0.001).
        #[arg(long, value_name = "SIGMA")]
        noise: Option<f64>,
        #[arg(long)]
        json: bool,
    },
}

fn parse_vec3(s: &str) -> Result<Vector3<f64>, String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("expected X,Y,Z (three numbers), got `{s}`"));
    }
    let mut v = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        v[i] = p
            .trim()
            .parse::<f64>()
            .map_err(|e| format!("`{p}` is not a number: {e}"))?;
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// A failure the binary reports: a diagnostic from a stage or a plain message.
enum Failure {
    Diagnostic(Report),
    Message(String),
}

impl<E: Diagnostic + Send + Sync + 'static> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure::Diagnostic(Report::new(e))
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Check { urdf, spec, base }) => check(&urdf, spec.as_deref(), base),
        Some(Command::Init { urdf, base, out }) => init(&urdf, base, out.as_deref()),
        Some(Command::Dynamics {
            urdf,
            at,
            gravity,
            base,
            json,
        }) => dynamics(&urdf, &at, gravity, base, json),
        Some(Command::Linearize {
            urdf,
            spec,
            method,
            static_states,
            project,
            json,
        }) => linearize_cmd(&urdf, spec.as_deref(), method, static_states, project, json),
        Some(Command::Synthesize {
            urdf,
            spec,
            search,
            static_states,
            json,
        }) => synthesize_cmd(&urdf, spec.as_deref(), search, static_states, json).map(|_| ()),
        Some(Command::Report {
            urdf,
            spec,
            out,
            no_timings,
        }) => report_cmd(&urdf, spec.as_deref(), out.as_deref(), !no_timings),
        Some(Command::Simulate {
            urdf,
            spec,
            design,
            experiment,
            substeps,
            model_links,
            noise,
            json,
        }) => {
            let opts = hinfgen::simulate::CommandOptions {
                experiment,
                substeps,
                model_links,
                noise,
                json,
            };
            let bar = Progress::new(!json, "simulate", "tasks");
            let out = hinfgen::simulate::command(
                &urdf,
                spec.as_deref(),
                design.as_deref(),
                &opts,
                &|d, t| bar.update(d, t),
            );
            bar.finish();
            out.map(|s| print!("{s}")).map_err(Failure::from)
        }
        None => match &cli.main.urdf {
            Some(urdf) => main_job(&cli.main, urdf),
            None => Err(Failure::Message(
                "no URDF given: run `hinfgen robots/quadruped.urdf`, or `hinfgen --help`".into(),
            )),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Diagnostic(r)) => {
            eprintln!("{r:?}");
            ExitCode::FAILURE
        }
        Err(Failure::Message(m)) => {
            eprintln!("error: {m}");
            ExitCode::FAILURE
        }
    }
}

fn print_warnings(loaded: &hinfgen::urdf::LoadedUrdf) {
    for w in &loaded.warnings {
        eprintln!("{:?}", Report::new(w.clone()));
    }
}

fn joint_kind_name(k: &JointKind) -> &'static str {
    match k {
        JointKind::Revolute { .. } => "revolute",
        JointKind::Prismatic { .. } => "prismatic",
        JointKind::Planar { .. } => "planar",
        JointKind::Floating => "floating",
    }
}

fn init(urdf: &std::path::Path, base: Base, out: Option<&std::path::Path>) -> Result<(), Failure> {
    let loaded = inputs::load_urdf(urdf, base)?;
    print_warnings(&loaded);
    let text = hinfgen::starter::starter_spec(&loaded, base)?;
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

fn check(
    urdf: &std::path::Path,
    spec: Option<&std::path::Path>,
    base: Option<Base>,
) -> Result<(), Failure> {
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
    let model = &inputs.urdf.model;
    let fixed = inputs
        .urdf
        .robot
        .joints
        .iter()
        .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Fixed))
        .count();
    println!("robot `{}` ({})", model.name, inputs.urdf.name());
    println!(
        "  {} links, {} movable joints, {} fixed joints, {} degrees of freedom, total mass {} kg",
        inputs.urdf.robot.links.len(),
        model.joints.len(),
        fixed,
        model.nv,
        num(model.total_mass())
    );
    for j in &model.joints {
        let lim = match (j.limits.lower, j.limits.upper) {
            (Some(a), Some(b)) => format!(" limits [{}, {}]", num(a), num(b)),
            _ => String::new(),
        };
        let damping = if j.damping != 0.0 {
            format!(" damping {}", num(j.damping))
        } else {
            String::new()
        };
        println!(
            "    {:<20} {:<9}{lim}{damping}",
            j.name,
            joint_kind_name(&j.kind)
        );
    }
    for m in &model.mimics {
        println!(
            "    mimic: {} = {}·{} + {}",
            model.joints[m.joint].name,
            num(m.multiplier),
            model.joints[m.source].name,
            num(m.offset)
        );
    }
    let spec = &inputs.spec;
    println!("spec {}", inputs.spec_path.display());
    let q0 = DVector::from_vec(spec.q0.clone());
    let plant = hinfgen::dynamics::RobotPlant::new(model, spec, &q0)
        .map_err(|e| Failure::Message(e.to_string()))?;
    use hinfgen::dynamics::ConstrainedPlant;
    let h = plant.constraint(&q0);
    let j = plant.constraint_jacobian(&q0);
    let rank = linearize::decompose::constraint_rank(&j, spec.spec.linearization.rank_tolerance);
    println!(
        "  {} constraint rows ({}), rank {}",
        plant.row_names.len(),
        plant.row_names.join(", "),
        rank
    );
    println!("  residual ‖h(q₀)‖ = {:.3e}", h.norm());
    println!("  actuated: {}", spec.spec.actuated_names().join(", "));
    println!(
        "  {} sensors, {} disturbances, {} performance outputs",
        spec.sensors.len(),
        spec.disturbances.len(),
        spec.spec.output.rows()
    );
    for n in &spec.notes {
        println!("  note: {n}");
    }
    Ok(())
}

/// Reads `{"q": {name: value}, …}` into the model's vectors; unknown names are an error.
fn read_state(model: &Model, path: &std::path::Path) -> Result<[DVector<f64>; 4], Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::Message(format!("cannot read {}: {e}", path.display())))?;
    let value: BTreeMap<String, BTreeMap<String, f64>> =
        serde_json::from_str(&text).map_err(|e| {
            Failure::Message(format!(
            "{}:{}:{}: {e} (expected {{\"q\": {{joint: value}}, \"v\": …, \"tau\": …, \"a\": …}})",
            path.display(),
            e.line(),
            e.column()
        ))
        })?;
    let names = model.coordinate_names();
    let mut q = model.neutral();
    let mut out = [
        DVector::zeros(model.nv),
        DVector::zeros(model.nv),
        DVector::zeros(model.nv),
    ];
    for (key, entries) in &value {
        let slot = match key.as_str() {
            "q" => None,
            "v" => Some(0),
            "tau" => Some(1),
            "a" => Some(2),
            other => {
                return Err(Failure::Message(format!(
                    "{}: unknown key `{other}` (expected q, v, tau, a)",
                    path.display()
                )))
            }
        };
        for (name, value) in entries {
            let index = match slot {
                None => model.configuration_index(name),
                Some(_) => names.iter().position(|n| n == name),
            };
            let Some(i) = index else {
                let valid = match slot {
                    None => model.configuration_names(),
                    Some(_) => names.clone(),
                };
                return Err(Failure::Message(format!(
                    "{}: `{key}.{name}` is not a coordinate of `{}` ({key} takes: {}; a legged robot's base is `root_joint.*` with --base floating)",
                    path.display(),
                    model.name,
                    valid.join(", ")
                )));
            };
            match slot {
                None => q[i] = *value,
                Some(s) => out[s][i] = *value,
            }
        }
    }
    let [v, tau, a] = out;
    Ok([q, v, tau, a])
}

fn dynamics(
    urdf: &std::path::Path,
    at: &std::path::Path,
    gravity: Option<Vector3<f64>>,
    base: Base,
    json: bool,
) -> Result<(), Failure> {
    let loaded = inputs::load_urdf(urdf, base)?;
    let model = &loaded.model;
    let [q, v, tau, a] = read_state(model, at)?;
    let g = gravity.unwrap_or(hinfgen::dynamics::STANDARD_GRAVITY);
    let snap = hinfgen::dynamics::snapshot(model, &q, &v, &tau, &a, &g)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&snap).map_err(|e| Failure::Message(e.to_string()))?
        );
        return Ok(());
    }
    print_warnings(&loaded);
    let names = model.coordinate_names();
    let col = |x: &[f64]| DMatrix::from_column_slice(x.len(), 1, x);
    let one = vec!["".to_string()];
    let mm = DMatrix::from_fn(model.nv, model.nv, |i, j| snap.mass_matrix[i][j]);
    println!("{}", matrix("mass matrix H(q)", &mm, &names, &names));
    println!(
        "{}",
        matrix(
            "nonlinear effects C(q,v)v + g(q)",
            &col(&snap.nonlinear_effects),
            &names,
            &one
        )
    );
    println!(
        "{}",
        matrix(
            "gravity torque g(q)",
            &col(&snap.gravity_torque),
            &names,
            &one
        )
    );
    if let Some(fd) = &snap.forward_dynamics {
        println!(
            "{}",
            matrix("forward dynamics q̈ for τ", &col(fd), &names, &one)
        );
    }
    println!(
        "{}",
        matrix(
            "inverse dynamics τ for a",
            &col(&snap.inverse_dynamics),
            &names,
            &one
        )
    );
    println!(
        "{}",
        matrix(
            "joint damping torque −d·v (in none of the above)",
            &col(&snap.joint_damping_torque),
            &names,
            &one
        )
    );
    println!("frame positions (world, m)");
    for (name, f) in &snap.frames {
        println!(
            "  {name:<24} {:>10} {:>10} {:>10}",
            num(f.position[0]),
            num(f.position[1]),
            num(f.position[2])
        );
    }
    Ok(())
}

fn linearize_cmd(
    urdf: &std::path::Path,
    spec: Option<&std::path::Path>,
    method: Option<Method>,
    static_states: Option<StaticModel>,
    project: bool,
    json: bool,
) -> Result<(), Failure> {
    let inputs = inputs::load(urdf, spec)?;
    let opts = LinearizeOptions {
        method,
        static_model: static_states,
        project,
    };
    let lin = linearize::linearize(&inputs.urdf.model, &inputs.spec, &opts)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&lin.to_json())
                .map_err(|e| Failure::Message(e.to_string()))?
        );
        return Ok(());
    }
    print_warnings(&inputs.urdf);
    print_linearization(&lin);
    Ok(())
}

fn print_linearization(lin: &linearize::Linearization) {
    let m = &lin.model;
    let r_names = numbered("r", m.n_r());
    let rho_names = numbered("ρ", m.n_rho());
    let e_names: Vec<String> = r_names.iter().chain(rho_names.iter()).cloned().collect();
    println!(
        "linearized with `{}` differences, `{}` static states",
        lin.method.name(),
        lin.static_model.name()
    );
    println!(
        "  constraint rank {} of {} rows; n_r = {} active, n_ρ = {} static",
        lin.decomposition.rank_j,
        lin.constraint_rows.len(),
        m.n_r(),
        m.n_rho()
    );
    print_projection(lin);
    println!(
        "  manifold residual ‖h(q₀)‖ = {:.3e}, ‖J q̇₀‖ = {:.3e}",
        lin.manifold_residual.0, lin.manifold_residual.1
    );
    let u = DMatrix::from_column_slice(lin.u0.len(), 1, lin.u0.as_slice());
    println!("{}", matrix("u₀", &u, &lin.input_names, &["".into()]));
    println!("  drift ‖Nᵀφ(x₀, u₀, 0)‖ = {:.3e}\n", lin.drift.norm());
    println!(
        "{}",
        matrix(
            "Nᵀ (active directions)",
            &lin.null_basis.transpose(),
            &r_names,
            &lin.state_names
        )
    );
    println!(
        "{}",
        matrix(
            "Rᵀ (static directions)",
            &lin.static_basis.transpose(),
            &rho_names,
            &lin.state_names
        )
    );
    if !lin.load_names.is_empty() {
        println!(
            "{}",
            matrix(
                "Λᵀ (the constant loads in each static state, d = Λ ρ)",
                &lin.load_basis.transpose(),
                &rho_names,
                &lin.load_names
            )
        );
    }
    println!("{}", matrix("A_r", &m.a_r, &r_names, &r_names));
    println!("{}", matrix("A_ρ", &m.a_rho, &r_names, &rho_names));
    println!("{}", matrix("B", &m.b, &r_names, &lin.input_names));
    println!("{}", matrix("D₁", &m.d1, &r_names, &lin.disturbance_names));
    println!("{}", matrix("C E", &m.ce, &lin.sensor_names, &e_names));
    println!(
        "{}",
        matrix("D₂", &m.d2, &lin.sensor_names, &lin.disturbance_names)
    );
    println!("{}", matrix("C₁", &m.c1, &numbered("z", m.n_z()), &r_names));
    println!("{}", matrix("C₂", &m.c2, &numbered("z", m.n_z()), &e_names));
    if m.has_effort() {
        let z = numbered("z", m.n_z());
        println!("{}", matrix("D₁₂", &m.d12, &z, &lin.input_names));
    }
    println!(
        "{}",
        matrix("K_ρ = −B⁺A_ρ", &lin.k_rho, &lin.input_names, &rho_names)
    );
    println!("  ‖(I − BB⁺)A_ρ‖ = {:.3e}", lin.k_rho_residual);
    let c = &lin.checks;
    println!("checks");
    println!(
        "  (A_r, B) stabilizable: {}",
        if c.stabilizable { "yes" } else { "NO" }
    );
    println!(
        "  (A_c, C E) detectable: {}",
        if c.detectable { "yes" } else { "NO" }
    );
    for r in &c.removed {
        println!("  removed: {r}");
    }
    for u in &c.uncontrollable_modes {
        println!("  uncontrollable: {u}");
    }
    for u in &c.undetectable_modes {
        println!("  undetectable: {u}");
    }
    for w in &lin.warnings {
        println!("warning: {w}");
    }
}

/// A long step's progress on stderr (the ε search's solves, the simulation's tasks): a
/// bar on a terminal, and otherwise (piped, CI) a line "<what>: done/total <unit>,
/// elapsed" at most once a second and at the end, so a long step is never silent.
/// Hidden when `show` is false (e.g. for `--json`).
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    /// (start, last line printed, done, total) when not on a terminal.
    plain: Option<std::sync::Mutex<(std::time::Instant, std::time::Instant, usize, usize)>>,
    what: &'static str,
    unit: &'static str,
}

impl Progress {
    fn new(show: bool, what: &'static str, unit: &'static str) -> Progress {
        use std::io::IsTerminal;
        let (bar, plain) = if !show {
            (None, None)
        } else if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(0);
            bar.set_style(
                indicatif::ProgressStyle::with_template(&format!(
                    "  {what} {{bar:30}} {{pos}}/{{len}} {unit} {{elapsed}}"
                ))
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            (Some(bar), None)
        } else {
            let now = std::time::Instant::now();
            (None, Some(std::sync::Mutex::new((now, now, 0, 0))))
        };
        Progress {
            bar,
            plain,
            what,
            unit,
        }
    }

    fn update(&self, done: usize, total: usize) {
        if let Some(bar) = &self.bar {
            if total > 0 {
                bar.set_length(total as u64);
            }
            bar.set_position(done as u64);
        }
        if let Some(m) = &self.plain {
            if let Ok(mut t) = m.lock() {
                let now = std::time::Instant::now();
                (t.2, t.3) = (done, total);
                if now.duration_since(t.1).as_secs_f64() >= 1.0 {
                    t.1 = now;
                    self.line(done, total, now.duration_since(t.0));
                }
            }
        }
    }

    fn line(&self, done: usize, total: usize, elapsed: std::time::Duration) {
        let of = if total > 0 {
            format!("/{total}")
        } else {
            String::new()
        };
        eprintln!(
            "  {}: {done}{of} {}, {:.1} s",
            self.what,
            self.unit,
            elapsed.as_secs_f64()
        );
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        if let Some(Ok(t)) = self.plain.as_ref().map(|m| m.lock()) {
            if t.2 > 0 {
                self.line(t.2, t.3, t.0.elapsed());
            }
        }
    }
}

/// Runs the design with a progress bar of the ε search (hidden when `show` is false,
/// e.g. for `--json`).
fn design_with_progress(
    inputs: &inputs::Inputs,
    opts: &hinfgen::design::DesignOptions,
    show: bool,
) -> Result<hinfgen::design::Design, hinfgen::design::DesignError> {
    let bar = Progress::new(show, "ε search", "solves");
    let design = hinfgen::design::design(&inputs.urdf.model, &inputs.spec, opts, |d, t| {
        bar.update(d, t)
    });
    bar.finish();
    design
}

fn synthesize_cmd(
    urdf: &std::path::Path,
    spec: Option<&std::path::Path>,
    search: Option<hinfgen::spec::Search>,
    static_states: Option<StaticModel>,
    json: bool,
) -> Result<hinfgen::design::Design, Failure> {
    let inputs = inputs::load(urdf, spec)?;
    let mut opts = hinfgen::design::DesignOptions::from_spec(&inputs.spec);
    opts.linearize.static_model = static_states;
    if let Some(s) = search {
        opts.search.kind = s;
    }
    let design = design_with_progress(&inputs, &opts, !json)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&design.to_json())
                .map_err(|e| Failure::Message(e.to_string()))?
        );
    } else {
        print_design(&design);
    }
    Ok(design)
}

/// How far `--project` moved q₀ and where to, as a line to paste into the spec.
fn print_projection(lin: &linearize::Linearization) {
    let Some(d) = lin.projected_by else {
        return;
    };
    println!("  q₀ projected onto the manifold: moved by ‖δq‖ = {d:.3e}; in the spec:");
    println!("    [operating_point] q = {{ {} }}", projected_q0(lin));
}

/// q₀ as `[operating_point] q` entries, one per coordinate (zeros left out, as the spec
/// defaults them), each the shortest text that reads back to the same f64.
fn projected_q0(lin: &linearize::Linearization) -> String {
    let names: Vec<&str> = lin
        .state_names
        .iter()
        .filter_map(|n| n.strip_prefix("q."))
        .collect();
    if names.len() != lin.q0.len() {
        // A joint with more configuration than velocity coordinates (a quaternion):
        // no one-to-one names, so the vector as it is.
        let all: Vec<String> = lin.q0.iter().map(|x| format!("{x:e}")).collect();
        return format!("(q = [{}])", all.join(", "));
    }
    names
        .iter()
        .zip(lin.q0.iter())
        .filter(|(_, x)| **x != 0.0)
        .map(|(n, x)| format!("{n} = {x:?}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn print_design(d: &hinfgen::design::Design) {
    let v = &d.verification;
    let lin = &d.linearization;
    let m = &lin.model;
    println!(
        "H∞ design for n_r = {} active, n_ρ = {} static states",
        m.n_r(),
        m.n_rho()
    );
    for r in &lin.checks.removed {
        println!("  removed: {r}");
    }
    print_projection(lin);
    println!(
        "  γ = {}  at ε = {:.4e} (κ = {:.5}), status {}",
        num(d.gamma()),
        d.chosen.epsilon,
        hinfgen::synthesis::search::kappa_of(d.chosen.epsilon),
        d.chosen.status.name()
    );
    println!(
        "  verified: closed loop Hurwitz (max Re λ = {}), ‖T_wz‖∞ = {} ≤ γ{}",
        num(v.spectral_abscissa),
        num(v.hinf_norm.unwrap_or(f64::NAN)),
        match v.peak_frequency {
            Some(f) if f.is_finite() => format!(" (peak at {f:.3} rad/s)"),
            _ => String::new(),
        }
    );
    if let Some(r) = v.l2_ratio_exp {
        println!("  response to w = e^(−t) from rest: ‖z‖₂/‖w‖₂ = {}", num(r));
    }
    if v.min_decay_rate > 0.0 {
        println!(
            "  decay rate: slowest pole Re λ = {} ≤ −α = −{}; α-shifted loop ‖T‖∞ = {} ≤ γ",
            num(v.spectral_abscissa),
            num(v.min_decay_rate),
            num(v.shifted_hinf_norm.unwrap_or(f64::NAN))
        );
    }
    println!(
        "  gains: ‖K_r‖ = {}, ‖L‖ = {}, fastest pole |λ| = {} rad/s, ρ residual ‖A_ρ + B K_ρ‖ = {:.2e}",
        num(v.gain_norm_kr),
        num(v.gain_norm_l),
        num(v.fastest_pole),
        v.rho_residual
    );
    let statuses: Vec<String> = d
        .search
        .statuses_by_name()
        .iter()
        .map(|(k, n)| format!("{n}× {k}"))
        .collect();
    println!(
        "  search: {} solves ({}), {:.1} ms per solve, {:.0} ms in all",
        d.search.solves(),
        statuses.join(", "),
        d.search.per_solve_ms(),
        d.search.search_ms
    );
    for r in &d.rejected {
        println!(
            "  rejected a candidate at ε = {:.4e}: {}",
            r.epsilon, r.reason
        );
    }
    let r_names = numbered("r", m.n_r());
    let e_names: Vec<String> = numbered("e", m.n());
    println!(
        "{}",
        matrix("K_r", &d.gains.k_r, &lin.input_names, &r_names)
    );
    println!(
        "{}",
        matrix(
            "K_ρ",
            &d.gains.k_rho,
            &lin.input_names,
            &numbered("ρ", m.n_rho())
        )
    );
    println!("{}", matrix("L", &d.gains.l, &e_names, &lin.sensor_names));
    let mut poles = v.poles.clone();
    poles.sort_by(|a, b| a.0.total_cmp(&b.0));
    let text: Vec<String> = poles
        .iter()
        .map(|(re, im)| {
            if *im == 0.0 {
                format!("{re:.3}")
            } else {
                format!("{re:.3}{im:+.3}i")
            }
        })
        .collect();
    println!("closed-loop poles: {}", text.join(", "));
}

fn main_job(args: &MainArgs, urdf: &std::path::Path) -> Result<(), Failure> {
    use std::time::Instant;
    let t0 = Instant::now();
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
    let robot_dir = hinfgen::codegen::stored::robot_name(&inputs);
    let dir = match &args.out {
        Some(d) => d.to_path_buf(),
        None => std::path::Path::new("generated").join(&robot_dir),
    };
    hinfgen::output::preflight(&dir, hinfgen::output::Mode::Replace)?;
    let t1 = Instant::now();
    let mut opts = hinfgen::design::DesignOptions::from_spec(&inputs.spec);
    opts.linearize.project = args.project;
    opts.allow_sampled_excess = args.allow_sampled_excess;
    let bar = Progress::new(true, "ε search", "solves");
    let result = hinfgen::config::design_and_store(&inputs, &opts, |d, t| bar.update(d, t));
    bar.finish();
    let (design, mut stored) = result?;
    let t_design = t1.elapsed();
    print_design(&design);
    for w in &design.linearization.warnings {
        println!("warning: {w}");
    }
    print_sampled(&stored);
    // The crate's own controller on the nonlinear constrained plant: at rest at x₀ (5 s)
    // and after a small push. A certificate on the linear model is not enough to ship.
    let t2 = Instant::now();
    let plant = hinfgen::simulate::simulation_plant(model, &inputs.spec, &stored)?;
    let gate = hinfgen::simulate::gate(
        &plant,
        &stored,
        &hinfgen::simulate::RestPoint::of(&design.linearization),
        &hinfgen::simulate::GateOptions::default(),
    )?;
    let t_gate = t2.elapsed();
    if !gate.holds() && !args.allow_falling {
        let fix = if inputs.spec.spec.operating_point.u0 == hinfgen::spec::InputPoint::Zero {
            "set [operating_point] u0 = \"equilibrium\" so the controller supplies the holding torque; "
        } else {
            ""
        };
        let spec_arg = args
            .spec
            .as_ref()
            .map(|s| format!(" --spec {}", s.display()))
            .unwrap_or_default();
        return Err(Failure::Message(format!(
            "the controller does not hold the nonlinear robot, so no crate was written ({} left as it was): {}\n  \
             help: {fix}`hinfgen simulate {}{spec_arg}` shows the runs; --allow-falling writes the crate anyway",
            dir.display(),
            gate.describe(),
            urdf.display()
        )));
    }
    println!(
        "nonlinear plant, the crate's controller in the loop: {}",
        gate.describe()
    );
    // The default experiment set: its figures go into design.json, the README and REPORT.md.
    let t_sim = Instant::now();
    let simulated = if args.no_simulate {
        println!(
            "nonlinear experiments: not run (--no-simulate); `hinfgen simulate {}` runs them",
            urdf.display()
        );
        None
    } else {
        let bar = Progress::new(true, "simulate", "tasks");
        let r = hinfgen::config::simulate_into(&inputs, &mut stored, &|d, t| bar.update(d, t));
        bar.finish();
        let sim = r?;
        print_simulation(&sim.report);
        let options = hinfgen::config::robustness_options(&inputs.spec);
        if !options.is_empty() {
            let bar = Progress::new(true, "the same spec without its options", "tasks");
            let r = hinfgen::config::baseline_into(&inputs, &opts, &mut stored, &|d, t| {
                bar.update(d, t)
            });
            bar.finish();
            r?;
            print_baseline(&stored, &options);
        }
        Some(sim)
    };
    let t_sim = t_sim.elapsed();
    let t3 = Instant::now();
    let files = hinfgen::config::crate_with_report(&inputs, &design, &stored, simulated.as_ref())?;
    let changed = hinfgen::codegen::write_crate(&dir, &files)?;
    let t_codegen = t3.elapsed();
    println!(
        "{} {} (crate `{}`): {}",
        if changed { "wrote" } else { "unchanged" },
        dir.display(),
        stored.crate_name,
        files.keys().cloned().collect::<Vec<_>>().join(", ")
    );
    println!(
        "  test it: cargo test --manifest-path {}",
        dir.join("Cargo.toml").display()
    );
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    println!(
        "timings: load {:.0} ms, linearize + synthesis + verification (continuous and sampled) {:.0} ms, nonlinear check {:.0} ms, nonlinear experiments {:.0} ms, codegen {:.0} ms",
        ms(t_load),
        ms(t_design),
        ms(t_gate),
        ms(t_sim),
        ms(t_codegen)
    );
    Ok(())
}

/// The nonlinear experiments' headline figures (the tables are in REPORT.md).
/// One line comparing the design with the same spec designed without its options.
fn print_baseline(stored: &hinfgen::codegen::StoredDesign, options: &[String]) {
    let Some(b) = &stored.baseline else { return };
    let without = options.join(" and ");
    if let Some(e) = &b.error {
        println!("without {without}: no design ({e})");
        return;
    }
    let mut parts = Vec::new();
    if let (Some(p), Some(q)) = (
        &b.push,
        stored.simulation.as_ref().and_then(|s| s.push.as_ref()),
    ) {
        parts.push(format!("push limit {} → {}", num(p.limit), num(q.limit)));
    }
    if let (Some(m), Some(n)) = (
        &b.model_error,
        stored
            .simulation
            .as_ref()
            .and_then(|s| s.model_error.as_ref()),
    ) {
        parts.push(format!(
            "mass error held −{} … +{} % → −{} … +{} %",
            num(100.0 * m.limit_down),
            num(100.0 * m.limit_up),
            num(100.0 * n.limit_down),
            num(100.0 * n.limit_up)
        ));
    }
    if let Some(a) = b.spectral_abscissa {
        parts.push(format!(
            "slowest pole {} → {} rad/s",
            num(a),
            num(stored.figures.spectral_abscissa)
        ));
    }
    println!("without {without} → with: {}", parts.join(", "));
}

fn print_simulation(r: &hinfgen::simulate::SimulationReport) {
    let f = &r.figures;
    let mut parts = Vec::new();
    if let Some(p) = &f.push {
        parts.push(format!(
            "pushes recovered up to A = {} (fails at {})",
            num(p.limit),
            p.fails.map_or_else(|| "—".to_string(), num)
        ));
    }
    if let Some(m) = &f.model_error {
        parts.push(format!(
            "mass error held −{} % to +{} %",
            num(100.0 * m.limit_down),
            num(100.0 * m.limit_up)
        ));
    }
    if let Some(e) = f.smallest_roa() {
        parts.push(format!(
            "smallest region of attraction {} {}{}",
            e.coordinate,
            e.sign_symbol(),
            num(e.converges)
        ));
    }
    if let Some(a) = &f.linear_agreement {
        parts.push(format!(
            "small push vs linear {} % (peak)",
            num(100.0 * a.peak_difference)
        ));
    }
    parts.push(format!("max ‖h‖ {:.1e}", f.constraint_residual_max));
    println!("nonlinear experiments: {}", parts.join(", "));
    let t = &r.timings;
    println!(
        "  {} runs, {:.0} s of robot time in {:.1} s",
        t.runs, t.robot_s, t.wall_s
    );
}

/// The sampled-data re-verification beside the continuous figures.
fn print_sampled(d: &hinfgen::codegen::StoredDesign) {
    let s = &d.figures.sampled;
    println!(
        "sampled at {} Hz (T = {} s, zero-order hold): spectral radius {:.9} (< 1), ‖T_wz‖∞ = {:.6e} (continuous: verified {:.6e}, γ = {:.6e})",
        s.sample_rate_hz,
        s.dt,
        s.spectral_radius,
        s.hinf_norm,
        d.figures.hinf_norm,
        s.continuous_gamma
    );
    for w in &s.warnings {
        println!("  warning: {w}");
    }
}

fn report_cmd(
    urdf: &std::path::Path,
    spec: Option<&std::path::Path>,
    out: Option<&std::path::Path>,
    timings: bool,
) -> Result<(), Failure> {
    let inputs = inputs::load(urdf, spec)?;
    let opts = hinfgen::design::DesignOptions::from_spec(&inputs.spec);
    let design = design_with_progress(&inputs, &opts, true)?;
    let dir = match out {
        Some(d) => d.to_path_buf(),
        None => {
            let stem = urdf
                .file_stem()
                .map_or_else(|| "robot".into(), |s| s.to_string_lossy().into_owned());
            PathBuf::from("generated").join(stem)
        }
    };
    let report_opts = hinfgen::report::ReportOptions {
        timings,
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
