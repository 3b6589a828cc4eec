//! REPORT.md: Markdown tables with labelled rows and columns, numbers by [`num`].

use std::fmt::Write as _;
use std::path::Path;

use nalgebra::DMatrix;

use super::data::{PlotData, RESPONSE_SAMPLES, ZOOM_FACTOR};
use super::plots::log_floor;
use super::{row, ReportError, ReportOptions};
use crate::analysis::verify::GAMMA_SLACK;
use crate::design::Design;
use crate::inputs::Inputs;
use crate::linearize::pipeline::MANIFOLD_TOLERANCE;
use crate::linearize::StaticModel;
use crate::present::numbered;
use crate::present::{num, num_or_dash};
use crate::spec::{InputPoint, Search};
use crate::synthesis::search::kappa_of;

/// A table cell: `|` escaped, line breaks flattened.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// A Markdown table of `m` under a `#### title` heading. Entries below 1e-12 of the
/// largest are round-off of the finite differences and print as 0.
fn matrix(
    out: &mut String,
    title: &str,
    what: &str,
    m: &DMatrix<f64>,
    rows: &[String],
    cols: &[String],
) {
    let _ = writeln!(
        out,
        "#### {title}\n\n{} × {}: {what}.\n",
        m.nrows(),
        m.ncols()
    );
    if m.is_empty() {
        out.push_str("(empty)\n\n");
        return;
    }
    let label = |l: &[String], i: usize| l.get(i).cloned().unwrap_or_else(|| format!("{}", i + 1));
    let floor = 1e-12 * m.amax();
    out.push('|');
    out.push_str(&format!(" {} |", cell(title)));
    for j in 0..m.ncols() {
        let _ = write!(out, " {} |", cell(&label(cols, j)));
    }
    out.push_str("\n| --- |");
    for _ in 0..m.ncols() {
        out.push_str(" ---: |");
    }
    out.push('\n');
    for i in 0..m.nrows() {
        let _ = write!(out, "| {} |", cell(&label(rows, i)));
        for j in 0..m.ncols() {
            let x = m[(i, j)];
            let _ = write!(out, " {} |", num(if x.abs() < floor { 0.0 } else { x }));
        }
        out.push('\n');
    }
    out.push('\n');
}

/// A two-column key/value table.
fn kv(out: &mut String, head: (&str, &str), rows: &[(String, String)]) {
    let _ = writeln!(out, "| {} | {} |\n| --- | --- |", head.0, head.1);
    for (k, v) in rows {
        let _ = writeln!(out, "| {} | {} |", cell(k), cell(v));
    }
    out.push('\n');
}

fn file_name(name: &str) -> String {
    Path::new(name)
        .file_name()
        .map_or_else(|| name.to_string(), |f| f.to_string_lossy().into_owned())
}

/// How far below its bound a value is.
fn below(bound: f64, value: f64) -> String {
    if value == 0.0 {
        "exactly 0".into()
    } else {
        format!("{}× below", num(bound / value))
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "pass"
    } else {
        "FAIL"
    }
}

/// The smallest σ_min/σ₁ over the PBH-tested eigenvalues, with the eigenvalue, if any.
fn pbh_margin(report: &crate::analysis::PbhReport) -> Option<(f64, String)> {
    report
        .tested
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(l, s)| (*s, complex(l.re, l.im)))
}

fn complex(re: f64, im: f64) -> String {
    if im == 0.0 {
        num(re)
    } else if im > 0.0 {
        format!("{} + {}i", num(re), num(im))
    } else {
        format!("{} − {}i", num(re), num(-im))
    }
}

/// Everything a section reads.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    design: &'a Design,
    inputs: &'a Inputs,
    data: &'a PlotData,
    opts: &'a ReportOptions<'a>,
    lin: &'a crate::linearize::Linearization,
    m: &'a crate::analysis::LinearModel,
    v: &'a crate::analysis::verify::Verification,
    model: &'a crate::model::Model,
    spec: &'a crate::spec::Spec,
}

/// REPORT.md of a design: one section after the other, each a function below.
pub fn render(
    design: &Design,
    inputs: &Inputs,
    data: &PlotData,
    opts: &ReportOptions,
) -> Result<String, ReportError> {
    let lin = &design.linearization;
    let c = Ctx {
        design,
        inputs,
        data,
        opts,
        lin,
        m: &lin.model,
        v: &design.verification,
        model: &inputs.urdf.model,
        spec: &inputs.spec.spec,
    };
    let mut out = String::new();
    section_header_and_inputs(&mut out, &c)?;
    section_summary(&mut out, &c)?;
    section_plots(&mut out, &c)?;
    section_model(&mut out, &c)?;
    section_operating_point(&mut out, &c)?;
    section_matrices(&mut out, &c)?;
    section_poles(&mut out, &c)?;
    section_checks(&mut out, &c)?;
    super::simulation::section(
        &mut out,
        opts.simulation,
        design.contact_margin.as_ref(),
        &file_name(inputs.urdf.name()),
        &file_name(c.spec.file_name()),
    );
    super::options::section(&mut out, design, c.spec, opts.simulation);
    if let Some(t) = opts.tuning {
        section_tuning(&mut out, t);
    }
    section_solver(&mut out, &c)?;
    section_warnings(&mut out, &c)?;
    Ok(out)
}

/// What `tune = "auto"` chose, why it stopped there, and every candidate it tried.
fn section_tuning(out: &mut String, t: &crate::design::tuning::Tuning) {
    let bound = |b: Option<f64>| b.map_or_else(|| "none".to_string(), num);
    let _ = writeln!(out, "## Tuning (`tune = \"auto\"`)\n");
    let _ = writeln!(
        out,
        "The design stage chose `min_decay_rate = {}` rad/s, `max_gain_kr = {}`, `max_gain_l = {}`; \
         what stopped a faster design: {} ({}). Every candidate below was a full design, verified \
         continuous and sampled, whose controller was run on the nonlinear plant (the gate).\n",
        num(t.chosen.min_decay_rate),
        bound(t.chosen.max_gain_kr),
        bound(t.chosen.max_gain_l),
        t.limit,
        t.reason
    );
    let _ = writeln!(
        out,
        "| α (rad/s) | max_gain_kr | max_gain_l | verdict | γ | detail |"
    );
    let _ = writeln!(out, "| --- | --- | --- | --- | --- | --- |");
    for c in &t.candidates {
        super::row(
            out,
            &[
                &num(c.knobs.min_decay_rate),
                &bound(c.knobs.max_gain_kr),
                &bound(c.knobs.max_gain_l),
                &c.verdict,
                &c.gamma.map_or_else(|| "—".to_string(), num),
                &c.detail,
            ],
        );
    }
    let _ = writeln!(out);
}

/// The report's "header and inputs" section.
fn section_header_and_inputs(out: &mut String, c: &Ctx) -> Result<(), ReportError> {
    let inputs = c.inputs;
    let model = c.model;
    let spec = c.spec;
    let urdf_name = file_name(inputs.urdf.name());
    let spec_name = file_name(spec.file_name());
    let urdf_text = inputs.urdf.source.text();
    let spec_text = spec.source.text();
    let (urdf_bytes, spec_bytes) = (urdf_text.as_bytes(), spec_text.as_bytes());
    let _ = writeln!(
        out,
        "# H∞ design report: `{}`\n\nhinfgen {} designed this controller from `{urdf_name}` and `{spec_name}` \
         (orthogonal decomposition, Theorem 1's LMI, ε search) and verified it independently \
         (closed-loop eigenvalues, H∞ norm by Hamiltonian iteration, exact response to w = e^(−t)). \
         Numbers have 6 significant digits; `hinfgen synthesize --json` prints them in full.\n",
        model.name,
        env!("CARGO_PKG_VERSION")
    );
    out.push_str(
        "## Inputs\n\nHash: SHA-256 of each file's bytes; *both* is the inputs' hash in the \
         crate's `Cargo.toml`, README and `@generated` headers (SHA-256 of a tag, then each \
         file preceded by its length as 8 little-endian bytes).\n\n",
    );
    out.push_str("| input | file | bytes | SHA-256 |\n| --- | --- | ---: | --- |\n");
    for (input, name, text, bytes) in [
        ("URDF", &urdf_name, urdf_text, urdf_bytes),
        ("spec", &spec_name, spec_text, spec_bytes),
    ] {
        let _ = writeln!(
            out,
            "| {input} | `{}` | {} | `{}` |",
            cell(name),
            text.len(),
            crate::inputs::file_hash(bytes)
        );
    }
    let _ = writeln!(
        out,
        "| both | — | {} | `{}` |\n",
        urdf_text.len() + spec_text.len(),
        crate::inputs::input_hash(urdf_bytes, spec_bytes)
    );
    Ok(())
}

/// The report's "summary" section.
fn section_summary(out: &mut String, c: &Ctx) -> Result<(), ReportError> {
    let design = c.design;
    let v = c.v;
    out.push_str("## Summary\n\n");
    let hinf = v.hinf_norm.unwrap_or(f64::NAN);
    kv(
        out,
        ("quantity", "value"),
        &[
            (
                "γ (guaranteed bound on ‖T_wz‖∞)".into(),
                num(design.gamma()),
            ),
            ("ε".into(), num(design.chosen.epsilon)),
            ("κ = ε/(1+ε)".into(), num(kappa_of(design.chosen.epsilon))),
            ("solver status".into(), design.chosen.status.name().into()),
            ("‖T_wz‖∞ (verified)".into(), num(hinf)),
            (
                "peak frequency (rad/s)".into(),
                num(v.peak_frequency.unwrap_or(f64::NAN)),
            ),
            (
                "‖z‖₂/‖w‖₂ for w = e^(−t)".into(),
                v.l2_ratio_exp.map_or("n/a".into(), num),
            ),
            ("max Re λ (1/s)".into(), num(v.spectral_abscissa)),
            ("fastest |λ| (rad/s)".into(), num(v.fastest_pole)),
            ("‖K_r‖₂".into(), num(v.gain_norm_kr)),
            ("‖L‖₂".into(), num(v.gain_norm_l)),
            ("‖A_ρ + B K_ρ‖₂".into(), num(v.rho_residual)),
        ],
    );
    Ok(())
}

/// The report's "plots" section.
fn section_plots(out: &mut String, c: &Ctx) -> Result<(), ReportError> {
    let data = c.data;
    let r = &data.response;
    let t_end = r.times.last().copied().unwrap_or(0.0);
    out.push_str("## Plots\n\n");
    let _ = writeln!(
        out,
        "Response to w(t) = e^(−t) on every disturbance channel from rest, {RESPONSE_SAMPLES} exact samples \
         on 0 ≤ t ≤ {} s (matrix exponential of the system augmented with ẇ = −w), as the paper's \
         Figures 3–4 and 6–7. The linear plot has z on the left axis and w on the right; the log plot \
         draws |z| and w, with values below {} drawn at {}.\n",
        num(t_end),
        num(log_floor(data)),
        num(log_floor(data))
    );
    out.push_str("![z(t) and w(t), linear scale](response.svg)\n\n![|z(t)| and w(t), log scale](response_log.svg)\n\n");
    let accepted = data.trials.iter().filter(|t| t.gamma.is_some()).count();
    let _ = writeln!(
        out,
        "γ(ε) over the search: {} trials, {accepted} with an accepted γ (circles), {} without \
         (triangles on the top edge); the chosen design is the filled red circle.\n\n\
         ![γ(ε) over the ε search](gamma_epsilon.svg)\n",
        data.trials.len(),
        data.trials.len() - accepted
    );
    let zoom = match &data.zoom {
        Some((bound, slow)) => format!(
            "; the second panel shows the {} slow poles, |λ| ≤ {} (the next is more than {}× faster)",
            slow.len(),
            num(*bound),
            num(ZOOM_FACTOR)
        ),
        None => String::new(),
    };
    let disc = match &data.discrete_poles {
        Some(z) => format!(
            "; the right panel shows the {} discrete poles and the unit circle",
            z.len()
        ),
        None => String::new(),
    };
    let _ = writeln!(
        out,
        "Closed-loop poles (×): the left panel shows all {}{zoom}{disc}.\n\n![closed-loop poles](poles.svg)\n",
        data.poles.len()
    );
    let s = &data.sigma;
    let _ = writeln!(
        out,
        "Singular values of T_wz(jω): {} series over {} frequencies from {} to {} rad/s (log-spaced, plus the \
         peak frequency), with γ (red) and the verified ‖T_wz‖∞ (cyan, the dot at its peak).\n\n\
         ![singular values of w → z](sigma.svg)\n",
        s.sigmas.len(),
        s.omegas.len(),
        num(s.omegas.first().copied().unwrap_or(f64::NAN)),
        num(s.omegas.last().copied().unwrap_or(f64::NAN))
    );
    Ok(())
}

/// The report's "model" section.
fn section_model(out: &mut String, c: &Ctx) -> Result<(), ReportError> {
    let lin = c.lin;
    let m = c.m;
    let model = c.model;
    out.push_str("## Model\n\n");
    let act = lin.input_names.join(", ");
    let rows = lin.constraint_rows.join(", ");
    let static_model = match lin.static_model {
        StaticModel::Position => "position (offsets of h(q) = 0: n_ρ = rank J)",
        StaticModel::Full => "full (position and velocity offsets: n_ρ = rank G)",
    };
    let n_rho_before = lin.decomposition.static_basis.ncols() + lin.load_names.len();
    let mut rows_kv = vec![
        ("robot".into(), model.name.clone()),
        (
            "bodies, joints".into(),
            format!("{}, {}", model.bodies.len(), model.joints.len()),
        ),
        (
            "DoF n_v (configuration size n_q)".into(),
            format!("{} ({})", model.nv, model.nq),
        ),
        ("actuated inputs n_u".into(), format!("{} ({act})", m.n_u())),
        (
            "constraint rows".into(),
            format!("{} ({rows})", lin.constraint_rows.len()),
        ),
        ("rank J".into(), lin.decomposition.rank_j.to_string()),
        ("rank G".into(), lin.decomposition.rank_g.to_string()),
        (
            "active states n_r = dim null(G)".into(),
            m.n_r().to_string(),
        ),
        ("static-state model".into(), static_model.into()),
        (
            "static states n_ρ".into(),
            format!("{} ({} before reduction)", m.n_rho(), n_rho_before),
        ),
        (
            "sensors n_y".into(),
            format!("{} ({})", m.n_y(), lin.sensor_names.join(", ")),
        ),
        (
            "disturbances n_w".into(),
            format!("{} ({})", m.n_w(), lin.disturbance_names.join(", ")),
        ),
        ("performance outputs n_z".into(), m.n_z().to_string()),
        ("linearization".into(), lin.method.name().into()),
    ];
    if !lin.load_names.is_empty() {
        // Loads are static states too (docs/method.md §3b): listed by name.
        rows_kv.insert(
            10,
            (
                "constant loads n_d (static states)".into(),
                format!("{} ({})", lin.load_names.len(), lin.load_names.join(", ")),
            ),
        );
    }
    kv(out, ("quantity", "value"), &rows_kv);
    out.push_str("### Reduced directions\n\n");
    if lin.checks.removed.is_empty() {
        out.push_str("None: the linearization removed no static direction.\n\n");
    } else {
        let _ = writeln!(
            out,
            "{} static direction(s) removed by the linearization, each with its reason \
             (so n_ρ is smaller than the static-state model gives):\n",
            lin.checks.removed.len()
        );
        for r in &lin.checks.removed {
            let _ = writeln!(out, "- {r}");
        }
        out.push('\n');
    }
    if !lin.checks.unobservable_static_directions.is_empty() {
        out.push_str("Static directions invisible to the sensors:\n\n");
        for r in &lin.checks.unobservable_static_directions {
            let _ = writeln!(out, "- {r}");
        }
        out.push('\n');
    }
    let r_names = numbered("r", m.n_r());
    let rho_names = numbered("ρ", m.n_rho());
    matrix(
        out,
        "Nᵀ",
        "active directions r in physical coordinates x = (δq, v)",
        &lin.null_basis.transpose(),
        &r_names,
        &lin.state_names,
    );
    matrix(
        out,
        "Rᵀ",
        "static directions ρ in physical coordinates",
        &lin.static_basis.transpose(),
        &rho_names,
        &lin.state_names,
    );
    if !lin.load_names.is_empty() {
        matrix(
            out,
            "Λᵀ",
            "the load part of each static state (d = Λ ρ, N·m or N)",
            &lin.load_basis.transpose(),
            &rho_names,
            &lin.load_names,
        );
    }
    Ok(())
}

/// The report's "operating point" section.
fn section_operating_point(out: &mut String, c: &Ctx) -> Result<(), ReportError> {
    let lin = c.lin;
    let model = c.model;
    let spec = c.spec;
    out.push_str("## Operating point\n\n");
    let qn = model.configuration_names();
    let _ = writeln!(
        out,
        "‖h(q₀)‖ = {}, ‖J q̇₀‖ = {} (tolerance {}){}. u₀ = {}; the drift the linear model drops is ‖Nᵀφ(x₀, u₀, 0)‖ = {}.\n",
        num(lin.manifold_residual.0),
        num(lin.manifold_residual.1),
        num(MANIFOLD_TOLERANCE),
        lin.projected_by
            .map_or(String::new(), |d| format!("; q₀ was projected onto the manifold, moved by ‖δq‖ = {}", num(d))),
        match spec.operating_point.u0 {
            InputPoint::Zero => "0 (spec: u0 = \"zero\")",
            InputPoint::Equilibrium if lin.standing.is_none() => "the least-squares equilibrium torque (spec: u0 = \"equilibrium\")",
            InputPoint::Equilibrium => "the holding torque with the most contact margin (spec: u0 = \"equilibrium\")",
            InputPoint::MinimumNorm => "the minimum-norm (least-squares) holding torque (spec: u0 = \"minimum_norm\")",
        },
        num(lin.drift.norm())
    );
    let q0 = DMatrix::from_column_slice(lin.q0.len(), 1, lin.q0.as_slice());
    matrix(
        out,
        "q₀",
        "configuration (rad or m)",
        &q0,
        &qn,
        &["value".into()],
    );
    if lin.v0.iter().any(|x| *x != 0.0) {
        let v0 = DMatrix::from_column_slice(lin.v0.len(), 1, lin.v0.as_slice());
        matrix(
            out,
            "v₀",
            "velocity",
            &v0,
            &model.coordinate_names(),
            &["value".into()],
        );
    }
    let u0 = DMatrix::from_column_slice(lin.u0.len(), 1, lin.u0.as_slice());
    matrix(
        out,
        "u₀",
        "input at the operating point (N·m or N)",
        &u0,
        &lin.input_names,
        &["value".into()],
    );
    if let Some(s) = &lin.standing {
        standing_forces(out, s, spec.operating_point.u0);
    }
    Ok(())
}

/// How the chosen torque was chosen, for a family of holding torques of dimension `k`.
fn most_margin(k: usize) -> String {
    if k == 0 {
        "only one torque holds q₀, the minimum-norm one".to_string()
    } else {
        format!(
            "of the torques that hold q₀ within the effort limits (a family of dimension {k}: the feet can squeeze or spread the ground), the one whose smallest contact margin is largest"
        )
    }
}

/// "Standing forces": every ground contact under the minimum-norm holding torque and under
/// the chosen one, and the smallest margin of each (docs/method.md §3c).
fn standing_forces(out: &mut String, s: &crate::linearize::StandingChoice, u0: InputPoint) {
    let chosen = match (u0, s.chosen) {
        (InputPoint::Zero, InputPoint::Equilibrium) => format!(
            "the holding torque u0 = \"equilibrium\" would supply (u₀ = 0 supplies none): {}",
            most_margin(s.family_dimension)
        ),
        (InputPoint::Zero, _) => "the holding torque u₀ = 0 does not supply, the minimum-norm one (none of the family stands)".to_string(),
        (_, InputPoint::Equilibrium) => format!("u₀: {}", most_margin(s.family_dimension)),
        _ => "u₀, the minimum-norm holding torque itself (spec: u0 = \"minimum_norm\")".to_string(),
    };
    let _ = writeln!(
        out,
        "#### Standing forces\n\nMinimum-norm torque vs the equilibrium chosen, each ground contact at rest at q₀. Chosen: \
         {chosen}. A contact's margin is the least of μ f_n − abs f_t, f_n and, for a sole, f_n times the distance of the \
         centre of pressure to the sole's nearest edge over that of the sole's centre (N, docs/method.md §3c). The \
         smallest over the contacts: {} N under the minimum-norm torque, {} N under the chosen one.\n",
        num(s.minimum_norm_margin_n),
        num(s.margin_n)
    );
    out.push_str(
        "| contact | μ | f_n (N), minimum-norm | f_n (N), chosen | abs f_t / f_n, minimum-norm | abs f_t / f_n, chosen | CoP margin (mm), minimum-norm | CoP margin (mm), chosen |\n\
         | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    let mm = |x: Option<f64>| num_or_dash(x.map(|m| 1e3 * m));
    for c in &s.contacts {
        let (a, b) = (&c.minimum_norm, &c.chosen);
        row(
            out,
            &[
                &c.name,
                &num(c.friction),
                &num(a.normal),
                &num(b.normal),
                &num(a.friction_ratio),
                &num(b.friction_ratio),
                &mm(a.cop_margin),
                &mm(b.cop_margin),
            ],
        );
    }
    out.push('\n');
}

/// The report's "matrices" section.
fn section_matrices(out: &mut String, c: &Ctx) -> Result<(), ReportError> {
    let design = c.design;
    let lin = c.lin;
    let m = c.m;
    let r_names = numbered("r", m.n_r());
    let rho_names = numbered("ρ", m.n_rho());
    let e_names: Vec<String> = r_names.iter().chain(&rho_names).cloned().collect();
    let z_names = numbered("z", m.n_z());
    out.push_str("## Linear model\n\nṙ = A_r r + A_ρ ρ + B u + D₁ w, y = C E (r, ρ) + D₂ w, z = C₁ r + C₂ e + D₃ w (hinfgen docs/method.md §3).\n\n");
    matrix(out, "A_r", "active dynamics", &m.a_r, &r_names, &r_names);
    matrix(
        out,
        "A_ρ",
        "static-state coupling",
        &m.a_rho,
        &r_names,
        &rho_names,
    );
    matrix(out, "B", "input", &m.b, &r_names, &lin.input_names);
    matrix(
        out,
        "D₁",
        "disturbance",
        &m.d1,
        &r_names,
        &lin.disturbance_names,
    );
    matrix(
        out,
        "C E",
        "sensors over (r, ρ)",
        &m.ce,
        &lin.sensor_names,
        &e_names,
    );
    matrix(
        out,
        "D₂",
        "sensor noise",
        &m.d2,
        &lin.sensor_names,
        &lin.disturbance_names,
    );
    matrix(
        out,
        "C₁",
        "performance output over r",
        &m.c1,
        &z_names,
        &r_names,
    );
    matrix(
        out,
        "C₂",
        "performance output over the estimation error e",
        &m.c2,
        &z_names,
        &e_names,
    );
    matrix(
        out,
        "D₃",
        "feed-through",
        &m.d3,
        &z_names,
        &lin.disturbance_names,
    );
    if m.has_effort() {
        matrix(
            out,
            "D₁₂",
            "effort term of z ([output] effort)",
            &m.d12,
            &z_names,
            &lin.input_names,
        );
    }

    out.push_str("## Gains\n\nu = u₀ + K_r r̂ + K_ρ ρ̂; the observer's gain is L.\n\n");
    let g = &design.gains;
    matrix(
        out,
        "K_r",
        "state feedback",
        &g.k_r,
        &lin.input_names,
        &r_names,
    );
    matrix(
        out,
        "K_ρ",
        "static-state cancellation",
        &g.k_rho,
        &lin.input_names,
        &rho_names,
    );
    matrix(out, "L", "observer gain", &g.l, &e_names, &lin.sensor_names);
    Ok(())
}

/// The report's "poles" section.
fn section_poles(out: &mut String, c: &Ctx) -> Result<(), ReportError> {
    let data = c.data;
    let v = c.v;
    out.push_str("## Closed-loop poles\n\nEigenvalues of the closed loop (r, e) of hinfgen docs/method.md §4, in the order the verification lists them.\n\n");
    out.push_str("| # | Re λ | Im λ | abs λ | damping ζ |\n| ---: | ---: | ---: | ---: | ---: |\n");
    for (i, (re, im)) in v.poles.iter().enumerate() {
        let a = re.hypot(*im);
        let zeta = if a > 0.0 { -re / a } else { f64::NAN };
        row(out, &[&(i + 1), &num(*re), &num(*im), &num(a), &num(zeta)]);
    }
    out.push('\n');
    if let Some(z) = &data.discrete_poles {
        let _ = writeln!(
            out,
            "### Discrete poles\n\nThe sampled-data closed loop at T = {} s.\n\n| # | Re z | Im z | abs z |\n| ---: | ---: | ---: | ---: |",
            num(c.design.sampled.verification.dt)
        );
        for (i, (re, im)) in z.iter().enumerate() {
            row(out, &[&(i + 1), &num(*re), &num(*im), &num(re.hypot(*im))]);
        }
        out.push('\n');
    }
    Ok(())
}

/// The report's "checks" section.
fn section_checks(out: &mut String, c: &Ctx) -> Result<(), ReportError> {
    let design = c.design;
    let data = c.data;
    let lin = c.lin;
    let m = c.m;
    let v = c.v;
    let spec = c.spec;
    let hinf = v.hinf_norm.unwrap_or(f64::NAN);
    out.push_str("## Checks\n\nEvery check the pipeline makes, with the number it found and the bound it compares with.\n\n");
    out.push_str(
        "| check | result | value | bound | margin |\n| --- | --- | ---: | ---: | --- |\n",
    );
    let mut check = |name: &str, ok: &str, value: String, bound: String, margin: String| {
        let _ = writeln!(
            out,
            "| {} | {ok} | {} | {} | {} |",
            cell(name),
            cell(&value),
            cell(&bound),
            cell(&margin)
        );
    };
    // The reports and the tolerance the linearization stage decided with.
    let rank_tol = lin.checks.rank_tolerance;
    let pbh_row =
        |ok: bool, rep: Option<&crate::analysis::PbhReport>| match rep.and_then(pbh_margin) {
            Some((s, at)) => (
                yes(ok),
                num(s),
                format!("> {}", num(rank_tol)),
                format!(
                    "min σ_min/σ₁ of the PBH matrix at λ = {at}: {}× the tolerance",
                    num(s / rank_tol)
                ),
            ),
            None => (
                yes(ok),
                "—".into(),
                format!("> {}", num(rank_tol)),
                "no eigenvalue with Re λ ≥ 0 to test".into(),
            ),
        };
    let (ok, val, bound, margin) =
        pbh_row(lin.checks.stabilizable, lin.checks.stabilizability.as_ref());
    check("(A_r, B) stabilizable (PBH)", ok, val, bound, margin);
    let (ok, val, bound, margin) =
        pbh_row(lin.checks.detectable, lin.checks.detectability.as_ref());
    check("(A_c, C E) detectable (PBH)", ok, val, bound, margin);
    check(
        "closed loop Hurwitz: max Re λ < 0",
        yes(v.spectral_abscissa < 0.0),
        num(v.spectral_abscissa),
        "< 0".into(),
        format!("decay rate {} 1/s", num(-v.spectral_abscissa)),
    );
    if v.min_decay_rate > 0.0 {
        let alpha = v.min_decay_rate;
        check(
            "decay rate: max Re λ ≤ −α ([synthesis] min_decay_rate)",
            yes(v.spectral_abscissa <= -alpha * (1.0 - 1e-6)),
            num(v.spectral_abscissa),
            format!("≤ −{}", num(alpha)),
            format!("margin {} 1/s", num(-alpha - v.spectral_abscissa)),
        );
        if let Some(h) = v.shifted_hinf_norm {
            check(
                "α-shifted loop: ‖T_wz(s − α)‖∞ ≤ γ",
                yes(h <= design.gamma() * (1.0 + GAMMA_SLACK)),
                num(h),
                format!("γ = {}", num(design.gamma())),
                format!("ratio {}", num(h / design.gamma())),
            );
        }
    }
    check(
        "‖T_wz‖∞ ≤ γ (Hamiltonian iteration)",
        yes(hinf <= design.gamma() * (1.0 + GAMMA_SLACK)),
        num(hinf),
        format!("γ = {} (slack {})", num(design.gamma()), num(GAMMA_SLACK)),
        format!("‖T_wz‖∞/γ = {}", num(hinf / design.gamma())),
    );
    if let Some(l2) = v.l2_ratio_exp {
        check(
            "‖z‖₂/‖w‖₂ ≤ ‖T_wz‖∞ for w = e^(−t)",
            yes(l2 <= hinf * (1.0 + 1e-9)),
            num(l2),
            format!("‖T_wz‖∞ = {}", num(hinf)),
            format!("ratio {}", num(l2 / hinf)),
        );
    }
    let rho_bound = m.rho_cancellation_bound();
    check(
        "ρ cancelled: ‖A_ρ + B K_ρ‖₂",
        if v.rho_residual <= rho_bound {
            "pass"
        } else {
            "warn"
        },
        num(v.rho_residual),
        format!("≤ {}", num(rho_bound)),
        below(rho_bound, v.rho_residual),
    );
    check(
        "K_ρ = −B⁺A_ρ exact: ‖(I − BB⁺)A_ρ‖₂",
        if lin.k_rho_residual <= rho_bound {
            "pass"
        } else {
            "warn"
        },
        num(lin.k_rho_residual),
        format!("≤ {}", num(rho_bound)),
        below(rho_bound, lin.k_rho_residual),
    );
    for (what, value) in [
        ("‖h(q₀)‖", lin.manifold_residual.0),
        ("‖J q̇₀‖", lin.manifold_residual.1),
    ] {
        check(
            &format!("on the constraint manifold: {what}"),
            yes(value <= MANIFOLD_TOLERANCE),
            num(value),
            format!("≤ {}", num(MANIFOLD_TOLERANCE)),
            below(MANIFOLD_TOLERANCE, value),
        );
    }
    let drift = lin.drift.norm();
    check(
        "equilibrium: ‖Nᵀφ(x₀, u₀, 0)‖",
        if drift <= 1e-6 { "pass" } else { "warn" },
        num(drift),
        "≤ 1e-6".into(),
        if drift <= 1e-6 {
            "the linear model drops nothing".into()
        } else {
            "the linear model drops this drift".into()
        },
    );
    let syn = &spec.synthesis;
    for (what, value, bound) in [
        ("‖K_r‖₂", v.gain_norm_kr, syn.max_gain_kr),
        ("‖L‖₂", v.gain_norm_l, syn.max_gain_l),
    ] {
        match bound {
            Some(b) => check(
                &format!("gain bound {what}"),
                yes(value <= b * (1.0 + 1e-6)),
                num(value),
                format!("≤ {} (spec)", num(b)),
                below(b, value),
            ),
            None => check(
                &format!("gain bound {what}"),
                "—",
                num(value),
                "none in the spec".into(),
                "—".into(),
            ),
        }
    }
    if let Some(z) = &data.discrete_poles {
        let rho = z.iter().map(|p| p.0.hypot(p.1)).fold(0.0, f64::max);
        check(
            "discrete closed loop Schur: max abs z < 1",
            yes(rho < 1.0),
            num(rho),
            "< 1".into(),
            format!("1 − max abs z = {}", num(1.0 - rho)),
        );
    }
    let r = &design.sampled.rounded;
    let crate_is = match spec.codegen.scalar {
        crate::spec::Scalar::F32 => "the crate's scalar",
        crate::spec::Scalar::F64 => "if built with scalar = \"f32\"",
    };
    check(
        &format!("matrices rounded to f32 ({crate_is}): max abs z < 1, ‖T_wz‖∞ within the bound"),
        if r.holds { "pass" } else { "warn" },
        num(r.spectral_radius),
        "< 1".into(),
        match r.hinf_norm {
            Some(h) if r.holds => format!(
                "max abs z moved by {}, ‖T_wz‖∞ by {} (to {})",
                num(r.radius_change),
                num(r.hinf_norm_change.unwrap_or(0.0)),
                num(h)
            ),
            _ => r.finding.clone(),
        },
    );
    out.push('\n');
    if !design.rejected.is_empty() {
        out.push_str("Candidates with a smaller γ that failed verification:\n\n");
        for r in &design.rejected {
            let _ = writeln!(out, "- ε = {}: {}", num(r.epsilon), r.reason);
        }
        out.push('\n');
    }
    Ok(())
}

/// The report's "solver" section.
fn section_solver(out: &mut String, c: &Ctx) -> Result<(), ReportError> {
    let design = c.design;
    let opts = c.opts;
    let spec = c.spec;
    let syn = &spec.synthesis;
    out.push_str("## Solver\n\n");
    let st = &design.search;
    let statuses: Vec<String> = st
        .statuses_by_name()
        .iter()
        .map(|(k, n)| format!("{n}× {k}"))
        .collect();
    let mut rows = vec![
        (
            "search".to_string(),
            match syn.search {
                Search::Auto => {
                    "auto (log bracket, then bisection on log ε, two midpoints per round)"
                        .to_string()
                }
                Search::Grid => format!("grid (κ step {})", num(syn.kappa_step)),
            },
        ),
        (
            "ε range".into(),
            format!("[{}, {}]", num(syn.epsilon[0]), num(syn.epsilon[1])),
        ),
        ("solves".into(), st.solves().to_string()),
        ("statuses".into(), statuses.join(", ")),
        (
            "candidates accepted".into(),
            st.candidates.len().to_string(),
        ),
        (
            "candidates rejected by verification".into(),
            design.rejected.len().to_string(),
        ),
        ("chosen ε".into(), num(design.chosen.epsilon)),
        ("chosen status".into(), design.chosen.status.name().into()),
    ];
    if opts.timings {
        rows.push((
            "per-solve ms (mean)".into(),
            format!("{:.1}", st.per_solve_ms()),
        ));
        rows.push(("search ms".into(), format!("{:.0}", st.search_ms)));
    } else {
        rows.push(("timings".into(), "left out (deterministic report)".into()));
    }
    kv(out, ("quantity", "value"), &rows);
    out.push_str("### Statuses\n\n| status | solves |\n| --- | ---: |\n");
    for (k, n) in st.statuses_by_name() {
        let _ = writeln!(out, "| {k} | {n} |");
    }
    out.push_str("\n### Trials\n\nIn the order tried; γ only where the solve was accepted.\n\n");
    if opts.timings {
        out.push_str(
            "| # | ε | κ | status | γ | ms |\n| ---: | ---: | ---: | --- | ---: | ---: |\n",
        );
    } else {
        out.push_str("| # | ε | κ | status | γ |\n| ---: | ---: | ---: | --- | ---: |\n");
    }
    for (i, t) in st.trials.iter().enumerate() {
        let g = num_or_dash(t.gamma);
        let _ = write!(
            out,
            "| {} | {} | {} | {} | {g} |",
            i + 1,
            num(t.epsilon),
            num(kappa_of(t.epsilon)),
            t.status.name()
        );
        if opts.timings {
            let _ = write!(out, " {:.1} |", t.solve_ms);
        }
        out.push('\n');
    }
    out.push('\n');
    Ok(())
}

/// The report's "warnings" section.
fn section_warnings(out: &mut String, c: &Ctx) -> Result<(), ReportError> {
    let inputs = c.inputs;
    let lin = c.lin;
    let model = c.model;
    let notes: Vec<&String> = lin
        .warnings
        .iter()
        .chain(&inputs.spec.notes)
        .chain(&model.notes)
        .collect();
    if !notes.is_empty() {
        out.push_str("## Warnings and notes\n\n");
        for n in notes {
            let _ = writeln!(out, "- {n}");
        }
        out.push('\n');
    }
    Ok(())
}
