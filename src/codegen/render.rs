//! Rendering: askama templates in `templates/` filled with exact literals, then formatted
//! with syn + prettyplease. Pure: no file system.

use std::collections::BTreeMap;

use askama::Template;

use super::CodegenError;
use crate::artifact::reference::{trajectory, Trajectory};
use crate::artifact::stored::{ModelCheck, StoredDesign, StoredNonlinear};
use crate::spec::Scalar;

/// Steps of the replayed trajectory in the generated tests (at 1 kHz: 0.5 s of the response).
pub const REPLAY_STEPS: usize = 500;

/// An exact Rust `f64` expression: the shortest round-trip decimal (`{:?}`), `0.0` for both
/// zeros, `f64::INFINITY` / `f64::NEG_INFINITY` for infinities.
///
/// # Errors
/// NaN has no place in a generated constant.
pub fn f64_literal(x: f64) -> Result<String, CodegenError> {
    if x.is_nan() {
        return Err(CodegenError::Invalid(
            "a NaN would reach the generated code".into(),
        ));
    }
    Ok(if x == 0.0 {
        "0.0".to_string()
    } else {
        crate::symbolic::emit::literal(x)
    })
}

/// An exact Rust `f32` expression for the f32 nearest to `x`: its shortest round-trip
/// decimal, `0.0` for both zeros, `f32::INFINITY` / `f32::NEG_INFINITY` for infinities.
///
/// # Errors
/// NaN, and a finite `x` beyond f32's range (it would become an infinity).
pub fn f32_literal(x: f64) -> Result<String, CodegenError> {
    let y = x as f32;
    if x.is_nan() || (x.is_finite() && y.is_infinite()) {
        return Err(CodegenError::Invalid(format!(
            "{x:e} has no f32 value for the generated code (scalar = \"f32\")"
        )));
    }
    Ok(if y == 0.0 {
        "0.0".to_string()
    } else if y == f32::INFINITY {
        "f32::INFINITY".to_string()
    } else if y == f32::NEG_INFINITY {
        "f32::NEG_INFINITY".to_string()
    } else {
        format!("{y:?}")
    })
}

/// A C literal of `x` in the crate's scalar type (`double`, or `float` with an `f`
/// suffix), exact: the sign of a zero is kept, infinities are `HUGE_VAL` / `HUGE_VALF`.
///
/// # Errors
/// As [`f32_literal`] / [`f64_literal`].
fn c_lit(scalar: Scalar, x: f64) -> Result<String, CodegenError> {
    let huge = match scalar {
        Scalar::F64 => "HUGE_VAL",
        Scalar::F32 => "HUGE_VALF",
    };
    if x.is_infinite() {
        return Ok(if x > 0.0 {
            huge.into()
        } else {
            format!("-{huge}")
        });
    }
    let text = lit(scalar, x)?;
    let text = if x == 0.0 && x.is_sign_negative() {
        "-0.0".to_string()
    } else {
        text
    };
    Ok(match scalar {
        Scalar::F64 => text,
        Scalar::F32 => format!("{text}f"),
    })
}

fn c_vec(scalar: Scalar, v: &[f64]) -> Result<String, CodegenError> {
    let items: Result<Vec<String>, _> = v.iter().map(|x| c_lit(scalar, *x)).collect();
    Ok(items?.join(", "))
}

fn c_rows(scalar: Scalar, m: &[Vec<f64>]) -> Result<String, CodegenError> {
    let rows: Result<Vec<String>, _> = m
        .iter()
        .map(|r| c_vec(scalar, r).map(|t| format!("{{ {t} }}")))
        .collect();
    Ok(rows?.join(",\n    "))
}

/// The C type of the crate's scalar.
fn c_real(scalar: Scalar) -> &'static str {
    match scalar {
        Scalar::F64 => "double",
        Scalar::F32 => "float",
    }
}

/// The literal of `x` in the crate's scalar type.
fn lit(scalar: Scalar, x: f64) -> Result<String, CodegenError> {
    match scalar {
        Scalar::F64 => f64_literal(x),
        Scalar::F32 => f32_literal(x),
    }
}

fn vec_in(scalar: Scalar, v: &[f64]) -> Result<String, CodegenError> {
    let items: Result<Vec<String>, _> = v.iter().map(|x| lit(scalar, *x)).collect();
    Ok(format!("[{}]", items?.join(", ")))
}

fn mat_in(scalar: Scalar, m: &[Vec<f64>]) -> Result<String, CodegenError> {
    let rows: Result<Vec<String>, _> = m.iter().map(|r| vec_in(scalar, r)).collect();
    Ok(format!("[{}]", rows?.join(", ")))
}

fn vec_lit(v: &[f64]) -> Result<String, CodegenError> {
    vec_in(Scalar::F64, v)
}

fn mat_lit(m: &[Vec<f64>]) -> Result<String, CodegenError> {
    mat_in(Scalar::F64, m)
}

/// `a`, `b` as the markdown list "`a`, `b`".
fn code_list(v: &[String]) -> String {
    v.iter()
        .map(|s| format!("`{s}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn names_lit(v: &[String]) -> String {
    v.iter()
        .map(|s| format!("{s:?}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Short human figure for docs (not a constant).
fn fig(x: f64) -> String {
    format!("{x:.6e}")
}

#[derive(Template)]
#[template(path = "controller.rs", escape = "none")]
struct ControllerBody {
    p: usize,
    u: usize,
    n: usize,
    n_r: usize,
    n_rho: usize,
    nq: usize,
    nv: usize,
    sensor_names: String,
    input_names: String,
    state_names: String,
    q0: String,
    v0: String,
    y_op: String,
    u0: String,
    tau_min: String,
    tau_max: String,
    k_r: String,
    k_rho: String,
    l: String,
    k: String,
    phi: String,
    gamma_y: String,
    phi_e: String,
    gamma_u: String,
    rate: String,
    dt: String,
    gamma_bound: String,
    epsilon: String,
    hinf_c: String,
    hinf_d: String,
    radius_d: String,
    saturate: bool,
    /// The scalar type's name, and whether it is f32 (with the rounded loop's figures).
    real: &'static str,
    f32: bool,
    radius_f32: String,
    hinf_f32: String,
}

#[derive(Template)]
#[template(path = "lib.rs", escape = "none")]
struct LibRs<'a> {
    robot: &'a str,
    version: &'a str,
    urdf_file: &'a str,
    spec_file: &'a str,
    p: usize,
    u: usize,
    n: usize,
    n_r: usize,
    n_rho: usize,
    gamma_text: String,
    hinf_c_text: String,
    rate_text: String,
    radius_d_text: String,
    hinf_d_text: String,
    crate_ident: &'a str,
    real: &'static str,
    f32: bool,
    radius_f32_text: String,
    hinf_f32_text: String,
}

#[derive(Template)]
#[template(path = "Cargo.toml.tpl", escape = "none")]
struct CargoToml<'a> {
    version: &'a str,
    input_hash: &'a str,
    crate_name: &'a str,
    crate_ident: &'a str,
    robot: &'a str,
}

/// `src/capi.rs` (feature `capi`): the `extern "C"` functions.
#[derive(Template)]
#[template(path = "capi.rs", escape = "none")]
struct CapiRs<'a> {
    crate_ident: &'a str,
    real: &'static str,
    c_real: &'static str,
}

/// `tests/capi.rs`: builds the staticlib and runs the C replay.
#[derive(Template)]
#[template(path = "capi_test.rs", escape = "none")]
struct CapiTest<'a> {
    crate_ident: &'a str,
}

/// `include/<crate>.h`.
#[derive(Template)]
#[template(path = "header.h", escape = "none")]
struct Header<'a> {
    version: &'a str,
    input_hash: &'a str,
    urdf_file: &'a str,
    spec_file: &'a str,
    crate_name: &'a str,
    crate_ident: &'a str,
    robot: &'a str,
    guard: String,
    prefix: String,
    c_real: &'static str,
    rate_text: String,
    rate_lit: String,
    dt_lit: String,
    p: usize,
    u: usize,
    n: usize,
    nq: usize,
    nv: usize,
    sensors: &'a [String],
    actuators: &'a [String],
    sensor_names: String,
    actuator_names: String,
    q0: String,
    y_op: String,
    u0: String,
    tau_min: String,
    tau_max: String,
}

/// `tests/c/replay.c`.
#[derive(Template)]
#[template(path = "replay.c", escape = "none")]
struct ReplayC<'a> {
    version: &'a str,
    input_hash: &'a str,
    urdf_file: &'a str,
    spec_file: &'a str,
    crate_ident: &'a str,
    prefix: String,
    c_real: &'static str,
    steps: usize,
    y_rows: String,
    tau_rows: String,
}

#[derive(Template)]
#[template(path = "README.md", escape = "none")]
struct Readme<'a> {
    version: &'a str,
    input_hash: &'a str,
    crate_name: &'a str,
    robot: &'a str,
    urdf_file: &'a str,
    spec_file: &'a str,
    rate_text: String,
    dt_text: String,
    p: usize,
    u: usize,
    n: usize,
    n_r: usize,
    n_rho: usize,
    sensor_list: String,
    input_list: String,
    gamma_text: String,
    hinf_c_text: String,
    hinf_d_text: String,
    radius_d_text: String,
    saturation_text: String,
    model_states: usize,
    real: &'static str,
    f32: bool,
    f32_text: String,
    replay_tol: &'static str,
    crate_ident: &'a str,
    /// The constant loads (empty: the row is left out).
    loads_text: String,
    simulation_text: String,
}

#[derive(Template)]
#[template(path = "replay.rs", escape = "none")]
struct Replay<'a> {
    version: &'a str,
    steps: usize,
    rate_text: String,
    crate_ident: String,
    y_rows: String,
    tau_rows: String,
    real: &'static str,
    close_tol: &'static str,
    close_text: &'static str,
    /// f32 only: the f64 loop's torques, the rounding bound and the samples it covers.
    f32: bool,
    tau_f64_rows: String,
    tol_rows: String,
    checked: usize,
}

#[derive(Template)]
#[template(path = "model_test.rs", escape = "none")]
struct ModelTest<'a> {
    version: &'a str,
    crate_ident: String,
    states: usize,
    nq: usize,
    nv: usize,
    nc: usize,
    gravity: String,
    q: String,
    v: String,
    h: String,
    j: String,
    jdot_v: String,
    mass: String,
    bias: String,
}

fn rendered<T: Template>(t: &T, what: &str) -> Result<String, CodegenError> {
    t.render()
        .map_err(|e| CodegenError::Invalid(format!("template {what}: {e}")))
}

/// Parses and pretty-prints Rust source; `header` lines are put first (prettyplease drops
/// plain comments).
fn format_rust(header: &str, src: &str, what: &str) -> Result<String, CodegenError> {
    let file = syn::parse_file(src)
        .map_err(|e| CodegenError::Invalid(format!("generated {what} does not parse: {e}")))?;
    Ok(format!("{header}{}", prettyplease::unparse(&file)))
}

/// The `@generated` header line of every Rust file.
pub fn header(d: &StoredDesign) -> String {
    format!(
        "// @generated by hinfgen {} from {} + {}; inputs sha256 {}. Do not edit: regenerate.\n",
        d.hinfgen_version, d.urdf_file, d.spec_file, d.input_hash
    )
}

fn body(d: &StoredDesign) -> Result<String, CodegenError> {
    let (n, p, u) = d.dims();
    let bounds = d.torque_bounds();
    let lo: Vec<f64> = bounds.iter().map(|b| b.0).collect();
    let hi: Vec<f64> = bounds.iter().map(|b| b.1).collect();
    let f = &d.figures;
    let sc = d.scalar;
    let (radius_f32, hinf_f32) = match (&f.rounded_f32, sc) {
        (Some(r), Scalar::F32) => (
            f64_literal(r.spectral_radius)?,
            f64_literal(r.hinf_norm.unwrap_or(f64::INFINITY))?,
        ),
        (None, Scalar::F32) => return Err(CodegenError::Invalid(
            "an f32 crate needs the design's f32 re-verification (figures.f32): re-run the design"
                .into(),
        )),
        _ => (String::new(), String::new()),
    };
    let t = ControllerBody {
        real: sc.name(),
        f32: sc == Scalar::F32,
        radius_f32,
        hinf_f32,
        p,
        u,
        n,
        n_r: d.gains.K_r.first().map_or(0, Vec::len),
        n_rho: n - d.gains.K_r.first().map_or(0, Vec::len),
        nq: d.q0.len(),
        nv: d.v0.len(),
        sensor_names: names_lit(&d.sensor_names),
        input_names: names_lit(&d.input_names),
        state_names: names_lit(&d.state_names),
        q0: vec_in(sc, &d.q0)?,
        v0: vec_in(sc, &d.v0)?,
        y_op: vec_in(sc, &d.y_op)?,
        u0: vec_in(sc, &d.u0)?,
        tau_min: vec_in(sc, &lo)?,
        tau_max: vec_in(sc, &hi)?,
        k_r: mat_in(sc, &d.gains.K_r)?,
        k_rho: mat_in(sc, &d.gains.K_rho)?,
        l: mat_in(sc, &d.gains.L)?,
        k: mat_in(sc, &d.discrete.K)?,
        phi: mat_in(sc, &d.discrete.Phi)?,
        gamma_y: mat_in(sc, &d.discrete.Gamma)?,
        rate: f64_literal(d.sample_rate_hz)?,
        dt: f64_literal(1.0 / d.sample_rate_hz)?,
        gamma_bound: f64_literal(f.gamma)?,
        epsilon: f64_literal(f.epsilon)?,
        hinf_c: f64_literal(f.hinf_norm)?,
        hinf_d: f64_literal(f.sampled.hinf_norm)?,
        radius_d: f64_literal(f.sampled.spectral_radius)?,
        phi_e: mat_in(sc, &d.discrete.Phi_e)?,
        gamma_u: mat_in(sc, &d.discrete.Gamma_u)?,
        saturate: d.saturates(),
    };
    rendered(&t, "controller.rs")
}

/// The module a build script writes into `OUT_DIR` (no inner attributes, so that it can be
/// `include!`d), formatted.
///
/// # Errors
/// Invalid data (NaN, bad shapes) or a template that renders to invalid Rust.
pub fn module(d: &StoredDesign) -> Result<String, CodegenError> {
    d.check().map_err(CodegenError::Invalid)?;
    format_rust(&header(d), &body(d)?, "module")
}

/// The files of the generated crate, by relative path (`/`-separated), deterministic.
///
/// # Errors
/// As [`module`].
/// "`back_hip`, `back_knee` (in the static states as d ≈ Λ ρ, `design.json` `model.Lambda`)",
/// or empty without loads.
fn loads_text(d: &StoredDesign) -> String {
    if d.model.loads.is_empty() {
        return String::new();
    }
    let names: Vec<String> = d.model.loads.iter().map(|s| format!("`{s}`")).collect();
    format!(
        "{} (N·m or N; part of the static states, d ≈ Λ ρ̂ with Λ = `model.Lambda` of `design.json`)",
        names.join(", ")
    )
}

pub fn crate_files(d: &StoredDesign) -> Result<BTreeMap<String, String>, CodegenError> {
    d.check().map_err(CodegenError::Invalid)?;
    let (n, p, u) = d.dims();
    let version = d.hinfgen_version.as_str();
    let f = &d.figures;
    let rate_text = format!("{}", d.sample_rate_hz);
    let n_r = d.gains.K_r.first().map_or(0, Vec::len);
    let ident = d.crate_name.replace('-', "_");
    let lib = LibRs {
        robot: &d.robot,
        version,
        urdf_file: &d.urdf_file,
        spec_file: &d.spec_file,
        p,
        u,
        n,
        n_r,
        n_rho: n - n_r,
        gamma_text: fig(f.gamma),
        hinf_c_text: fig(f.hinf_norm),
        rate_text: rate_text.clone(),
        radius_d_text: format!("{:.9}", f.sampled.spectral_radius),
        hinf_d_text: fig(f.sampled.hinf_norm),
        crate_ident: &ident,
        real: d.scalar.name(),
        f32: d.scalar == Scalar::F32,
        radius_f32_text: f
            .rounded_f32
            .as_ref()
            .map_or(String::new(), |r| format!("{:.9}", r.spectral_radius)),
        hinf_f32_text: f
            .rounded_f32
            .as_ref()
            .and_then(|r| r.hinf_norm)
            .map_or(String::new(), fig),
    };
    let mut files = BTreeMap::new();
    let Trajectory { y, tau } = trajectory(d, REPLAY_STEPS);
    files.insert("src/controller.rs".to_string(), module(d)?);
    files.insert(
        "src/lib.rs".to_string(),
        format_rust(&header(d), &rendered(&lib, "lib.rs")?, "src/lib.rs")?,
    );
    files.insert(
        "Cargo.toml".to_string(),
        rendered(
            &CargoToml {
                version,
                input_hash: &d.input_hash,
                crate_name: &d.crate_name,
                crate_ident: &ident,
                robot: &d.robot,
            },
            "Cargo.toml",
        )?,
    );
    capi_files(d, &ident, &y, &tau, &mut files)?;
    let saturation_text = if d.torque_bounds().iter().any(|b| b.1.is_finite()) {
        let parts: Vec<String> = d
            .input_names
            .iter()
            .zip(d.torque_bounds())
            .map(|(name, (_, hi))| format!("{name} ±{hi}"))
            .collect();
        format!("at the URDF effort limits: {}", parts.join(", "))
    } else {
        "none".to_string()
    };
    files.insert(
        "README.md".to_string(),
        rendered(
            &Readme {
                version,
                input_hash: &d.input_hash,
                crate_name: &d.crate_name,
                robot: &d.robot,
                urdf_file: &d.urdf_file,
                spec_file: &d.spec_file,
                rate_text: rate_text.clone(),
                dt_text: format!("{}", 1.0 / d.sample_rate_hz),
                p,
                u,
                n,
                n_r,
                n_rho: n - n_r,
                sensor_list: code_list(&d.sensor_names),
                input_list: code_list(&d.input_names),
                loads_text: loads_text(d),
                gamma_text: fig(f.gamma),
                hinf_c_text: fig(f.hinf_norm),
                hinf_d_text: fig(f.sampled.hinf_norm),
                radius_d_text: format!("{:.9}", f.sampled.spectral_radius),
                saturation_text,
                model_states: nonlinear_of(d)?.checks.len(),
                real: d.scalar.name(),
                f32: d.scalar == Scalar::F32,
                f32_text: rounded_text(d),
                replay_tol: match d.scalar {
                    Scalar::F64 => "1e-12",
                    Scalar::F32 => "1e-6",
                },
                crate_ident: &ident,
                simulation_text: crate::artifact::simulation::readme_section(
                    d.simulation.as_ref(),
                    d.figures.contact_margin.as_ref(),
                    &d.urdf_file,
                    &d.spec_file,
                ),
            },
            "README.md",
        )?,
    );
    let sc = d.scalar;
    let (tau_f64_rows, tol_rows, checked) = if sc == Scalar::F32 {
        let b = super::rounding::rounding_bound(d, REPLAY_STEPS)?;
        (mat_lit(&b.tau_f64)?, mat_lit(&b.tolerance)?, b.samples)
    } else {
        (String::new(), String::new(), 0)
    };
    let (close_tol, close_text) = match sc {
        Scalar::F64 => ("1e-12", "1e-12"),
        Scalar::F32 => ("1e-6", "1e-6"),
    };
    let replay = Replay {
        version,
        steps: REPLAY_STEPS,
        rate_text,
        crate_ident: ident.clone(),
        y_rows: mat_in(sc, &y)?,
        tau_rows: mat_in(sc, &tau)?,
        real: sc.name(),
        close_tol,
        close_text,
        f32: sc == Scalar::F32,
        tau_f64_rows,
        tol_rows,
        checked,
    };
    files.insert(
        "tests/replay.rs".to_string(),
        format_rust(
            &header(d),
            &rendered(&replay, "replay.rs")?,
            "tests/replay.rs",
        )?,
    );
    files.insert("src/model.rs".to_string(), model_rs(d)?);
    files.insert(
        "tests/model.rs".to_string(),
        format_rust(&header(d), &model_test(d, version)?, "tests/model.rs")?,
    );
    files.insert(
        ".gitignore".to_string(),
        "/target\n/Cargo.lock\n".to_string(),
    );
    files.insert("design.json".to_string(), d.to_json()?);
    Ok(files)
}

/// The README's row on the loop with the matrices rounded to f32.
fn rounded_text(d: &StoredDesign) -> String {
    let Some(r) = &d.figures.rounded_f32 else {
        return "not computed (a design.json written before it)".into();
    };
    let what = match d.scalar {
        Scalar::F32 => "this crate's loop",
        Scalar::F64 => "what `[codegen] scalar = \"f32\"` would give",
    };
    match r.hinf_norm {
        Some(h) if r.holds => format!(
            "{what}: spectral radius {:.9}, ‖T_wz‖∞ = {} (`figures.f32` of `design.json`)",
            r.spectral_radius,
            fig(h)
        ),
        _ => format!("{what}: {}", r.finding),
    }
}

/// The C ABI's files: `src/capi.rs`, `include/<crate>.h`, `tests/c/replay.c` (the replayed
/// response `y`, `tau` through the C ABI) and `tests/capi.rs` (which builds and runs it).
fn capi_files(
    d: &StoredDesign,
    ident: &str,
    y: &[Vec<f64>],
    tau: &[Vec<f64>],
    files: &mut BTreeMap<String, String>,
) -> Result<(), CodegenError> {
    let sc = d.scalar;
    let (n, p, u) = d.dims();
    let prefix = ident.to_ascii_uppercase();
    let bounds = d.torque_bounds();
    let lo: Vec<f64> = bounds.iter().map(|b| b.0).collect();
    let hi: Vec<f64> = bounds.iter().map(|b| b.1).collect();
    let capi = CapiRs {
        crate_ident: ident,
        real: sc.name(),
        c_real: c_real(sc),
    };
    files.insert(
        "src/capi.rs".to_string(),
        format_rust(&header(d), &rendered(&capi, "src/capi.rs")?, "src/capi.rs")?,
    );
    files.insert(
        "tests/capi.rs".to_string(),
        format_rust(
            &header(d),
            &rendered(&CapiTest { crate_ident: ident }, "tests/capi.rs")?,
            "tests/capi.rs",
        )?,
    );
    let h = Header {
        version: &d.hinfgen_version,
        input_hash: &d.input_hash,
        urdf_file: &d.urdf_file,
        spec_file: &d.spec_file,
        crate_name: &d.crate_name,
        crate_ident: ident,
        robot: &d.robot,
        guard: format!("{prefix}_H"),
        prefix: prefix.clone(),
        c_real: c_real(sc),
        rate_text: format!("{}", d.sample_rate_hz),
        rate_lit: c_lit(Scalar::F64, d.sample_rate_hz)?,
        dt_lit: c_lit(Scalar::F64, 1.0 / d.sample_rate_hz)?,
        p,
        u,
        n,
        nq: d.q0.len(),
        nv: d.v0.len(),
        sensors: &d.sensor_names,
        actuators: &d.input_names,
        sensor_names: names_lit(&d.sensor_names),
        actuator_names: names_lit(&d.input_names),
        q0: c_vec(sc, &d.q0)?,
        y_op: c_vec(sc, &d.y_op)?,
        u0: c_vec(sc, &d.u0)?,
        tau_min: c_vec(sc, &lo)?,
        tau_max: c_vec(sc, &hi)?,
    };
    files.insert(format!("include/{ident}.h"), rendered(&h, "the C header")?);
    let replay = ReplayC {
        version: &d.hinfgen_version,
        input_hash: &d.input_hash,
        urdf_file: &d.urdf_file,
        spec_file: &d.spec_file,
        crate_ident: ident,
        prefix,
        c_real: c_real(sc),
        steps: y.len(),
        y_rows: c_rows(sc, y)?,
        tau_rows: c_rows(sc, tau)?,
    };
    files.insert(
        "tests/c/replay.c".to_string(),
        rendered(&replay, "tests/c/replay.c")?,
    );
    Ok(())
}

/// The artifact's `model` module, which a crate needs (an artifact made only to be
/// simulated has none).
fn nonlinear_of(d: &StoredDesign) -> Result<&StoredNonlinear, CodegenError> {
    d.nonlinear.as_ref().ok_or_else(|| {
        CodegenError::Invalid(
            "this design artifact has no model module (it was made only to be simulated): \
             build it with codegen::store"
                .into(),
        )
    })
}

/// `src/model.rs`: the stored emitted module, formatted; its leading `//` comment lines are
/// kept below the `@generated` header (prettyplease drops plain comments).
fn model_rs(d: &StoredDesign) -> Result<String, CodegenError> {
    let src = &nonlinear_of(d)?.source;
    let mut head = header(d);
    for line in src.lines() {
        let t = line.trim_start();
        if t.starts_with("//") && !t.starts_with("///") {
            head.push_str(line);
            head.push('\n');
        } else if !t.is_empty() {
            break;
        }
    }
    head.push('\n');
    format_rust(&head, src, "src/model.rs")
}

fn model_test(d: &StoredDesign, version: &str) -> Result<String, CodegenError> {
    let nl = nonlinear_of(d)?;
    let list = |f: &dyn Fn(&ModelCheck) -> Result<String, CodegenError>| {
        let items: Result<Vec<String>, CodegenError> = nl.checks.iter().map(f).collect();
        Ok::<String, CodegenError>(format!("[{}]", items?.join(", ")))
    };
    let t = ModelTest {
        version,
        crate_ident: d.crate_name.replace('-', "_"),
        states: nl.checks.len(),
        nq: nl.nq,
        nv: nl.nv,
        nc: nl.nc,
        gravity: vec_lit(&nl.gravity)?,
        q: list(&|c| vec_lit(&c.q))?,
        v: list(&|c| vec_lit(&c.v))?,
        h: list(&|c| vec_lit(&c.h))?,
        j: list(&|c| mat_lit(&c.J))?,
        jdot_v: list(&|c| vec_lit(&c.jdot_v))?,
        mass: list(&|c| mat_lit(&c.H))?,
        bias: list(&|c| vec_lit(&c.bias))?,
    };
    rendered(&t, "tests/model.rs")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_round_trip_and_parse_as_rust() {
        for x in [
            1.0,
            -1.5,
            1e-5,
            -1e-300,
            1e300,
            0.1 + 0.2,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            123456789.123,
            -0.0,
        ] {
            let s = f64_literal(x).expect("finite");
            assert!(!s.starts_with("-0.0"), "{s}");
            let back: f64 = s.parse().expect("parses");
            assert_eq!(back, if x == 0.0 { 0.0 } else { x });
            let expr: syn::Expr = syn::parse_str(&s).expect("valid Rust");
            let _ = expr;
        }
        assert!(f64_literal(f64::NAN).is_err());
        assert_eq!(f64_literal(f64::INFINITY).unwrap(), "f64::INFINITY");
    }
}
