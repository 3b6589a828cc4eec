//! Loading the two inputs of every command: the URDF and its constraint spec.

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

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

/// Why the inputs could not be loaded. Each variant renders the underlying diagnostics
/// (file:line:column, labelled spans).
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum InputError {
    #[error(transparent)]
    #[diagnostic(transparent)]
    Urdf(#[from] UrdfErrors),
    #[error(transparent)]
    #[diagnostic(transparent)]
    Spec(#[from] SpecErrors),
    #[error("cannot read the spec {path}: {message}")]
    #[diagnostic(
        code(hinfgen::inputs::spec_missing),
        help("write a constraint spec beside the URDF (same name, .toml) or pass --spec; see docs/spec.md")
    )]
    SpecIo { path: String, message: String },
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
