//! Loading the two inputs of every command: the URDF and its constraint spec.

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

use crate::lever::Lever;
use crate::model::Base;
use crate::spec::{CheckedSpec, Spec, SpecErrors};
use crate::urdf::{self, LoadedUrdf, UrdfErrors};

/// A loaded, validated robot with its checked spec.
#[derive(Debug, Clone)]
pub struct Inputs {
    pub urdf: LoadedUrdf,
    pub spec_path: PathBuf,
    pub spec: CheckedSpec,
}

crate::error_enum::error_enum! {
/// Why the inputs could not be loaded. Each variant renders the underlying diagnostics
/// (file:line:column, labelled spans).
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum InputError {
    transparent {
        Urdf(UrdfErrors),
        Spec(SpecErrors),
    }
    #[error("cannot read the spec {path}: {message}")]
    #[diagnostic(
        code(hinfgen::inputs::spec_missing),
        help("write a constraint spec beside the URDF (same name, .toml) or name it with {}; see docs/spec.md", Lever::Spec)
    )]
    SpecIo { path: String, message: String },
}
}

/// The spec path for a URDF: `--spec` if given, else the URDF's path with `.toml`.
pub fn default_spec_path(urdf: &Path, spec: Option<&Path>) -> PathBuf {
    match spec {
        Some(s) => s.to_path_buf(),
        None => urdf.with_extension("toml"),
    }
}

/// Loads and validates the URDF only, its root attached as `base` says.
pub fn load_urdf(path: &Path, base: Base) -> Result<LoadedUrdf, InputError> {
    Ok(urdf::load_file(path)?.with_base(base)?)
}

/// Loads the URDF and its spec and checks every name of the spec against the robot.
pub fn load(urdf_path: &Path, spec_path: Option<&Path>) -> Result<Inputs, InputError> {
    let urdf = urdf::load_file(urdf_path)?;
    let spec_path = default_spec_path(urdf_path, spec_path);
    let text = std::fs::read_to_string(&spec_path).map_err(|e| InputError::SpecIo {
        path: spec_path.display().to_string(),
        message: e.to_string(),
    })?;
    let spec = Spec::from_toml(&spec_path.display().to_string(), &text)?;
    // The spec says how the root is attached, so the model it names is only known now.
    let urdf = urdf.with_base(spec.base)?;
    let spec = spec.check(&urdf.model)?;
    Ok(Inputs {
        urdf,
        spec_path,
        spec,
    })
}

/// SHA-256 of one file's bytes, as lowercase hex.
pub fn file_hash(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// SHA-256 over the URDF and spec bytes, each preceded by its length, as lowercase hex.
pub fn input_hash(urdf: &[u8], spec: &[u8]) -> String {
    let mut h = Sha256::new();
    h.update(b"hinfgen-inputs-v1\0");
    h.update((urdf.len() as u64).to_le_bytes());
    h.update(urdf);
    h.update((spec.len() as u64).to_le_bytes());
    h.update(spec);
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// A robot state read from a JSON file (`hinfgen dynamics --at`): configuration q (n_q),
/// velocity v, torque τ and acceleration a (n_v each), in the model's coordinate order.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub q: nalgebra::DVector<f64>,
    pub v: nalgebra::DVector<f64>,
    pub tau: nalgebra::DVector<f64>,
    pub a: nalgebra::DVector<f64>,
}

/// Why a state file could not be read.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum StateError {
    #[error("cannot read {path}")]
    #[diagnostic(code(hinfgen::inputs::state_io))]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}:{column}: {message}")]
    #[diagnostic(
        code(hinfgen::inputs::state_json),
        help("write {{\"q\": {{joint: value}}, \"v\": …, \"tau\": …, \"a\": …}}; missing entries are 0")
    )]
    Json {
        path: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{path}: unknown key `{key}`")]
    #[diagnostic(code(hinfgen::inputs::state_key), help("the keys are q, v, tau and a"))]
    Key { path: String, key: String },
    #[error("{path}: `{key}.{name}` is not a coordinate of `{robot}`")]
    #[diagnostic(
        code(hinfgen::inputs::state_coordinate),
        help(
            "{key} takes: {valid}; a legged robot's base is `root_joint.*` with {}",
            Lever::FloatingBase
        )
    )]
    Coordinate {
        path: String,
        key: String,
        name: String,
        robot: String,
        valid: String,
    },
}

/// Reads `{"q": {name: value}, "v": …, "tau": …, "a": …}` into the model's vectors (q
/// from the model's neutral configuration, the rest from zero); unknown names are an error.
///
/// # Errors
/// [`StateError`] naming the file and what is wrong.
pub fn load_state(model: &crate::model::Model, path: &Path) -> Result<State, StateError> {
    use std::collections::BTreeMap;
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| StateError::Io {
        path: file.clone(),
        source,
    })?;
    let value: BTreeMap<String, BTreeMap<String, f64>> =
        serde_json::from_str(&text).map_err(|e| StateError::Json {
            path: file.clone(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })?;
    let names = model.coordinate_names();
    let zeros = || nalgebra::DVector::zeros(model.nv);
    let mut state = State {
        q: model.neutral(),
        v: zeros(),
        tau: zeros(),
        a: zeros(),
    };
    for (key, entries) in &value {
        if !["q", "v", "tau", "a"].contains(&key.as_str()) {
            return Err(StateError::Key {
                path: file,
                key: key.clone(),
            });
        }
        for (name, value) in entries {
            let (slot, index) = match key.as_str() {
                "q" => (&mut state.q, model.configuration_index(name)),
                "v" => (&mut state.v, names.iter().position(|n| n == name)),
                "tau" => (&mut state.tau, names.iter().position(|n| n == name)),
                _ => (&mut state.a, names.iter().position(|n| n == name)),
            };
            let Some(i) = index else {
                let valid = if key == "q" {
                    model.configuration_names()
                } else {
                    names.clone()
                };
                return Err(StateError::Coordinate {
                    path: file,
                    key: key.clone(),
                    name: name.clone(),
                    robot: model.name.clone(),
                    valid: valid.join(", "),
                });
            };
            slot[i] = *value;
        }
    }
    Ok(state)
}
