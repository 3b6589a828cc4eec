//! The build-script API, modelled on prost-build:
//!
//! ```no_run
//! // build.rs: the whole pipeline (solves the SDP; seconds).
//! hinfgen::Config::new()
//!     .spec("robots/quadruped.toml")
//!     .compile("robots/quadruped.urdf")?;
//! // or, solver-free: regenerate from a stored design.
//! hinfgen::Config::from_design("generated/quadruped/design.json").generate()?;
//! # Ok::<(), hinfgen::config::ConfigError>(())
//! ```
//!
//! Either writes `<crate_name>.rs` into `OUT_DIR` (or [`Config::out_dir`]), only if its bytes
//! changed, to be used as
//! `mod controller { include!(concat!(env!("OUT_DIR"), "/quadruped_controller.rs")); }`.
//! Inside a build script (`OUT_DIR` set) every input is announced with
//! `cargo:rerun-if-changed=` and every warning and error is printed as `cargo:warning=`.

use std::path::{Path, PathBuf};

use crate::artifact::{ArtifactError, StoredDesign};
use crate::codegen::{self, CodegenError};
use crate::inputs::{self, InputError};
use crate::job::{JobError, MainJob, Silent};

crate::error_enum::error_enum! {
/// Why a build-script run failed.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum ConfigError {
    transparent {
        Inputs(InputError),
        /// The main job failed: no design, or one that does not hold.
        Job(JobError),
        Codegen(CodegenError),
        /// A stored design that cannot be read, or an input that cannot be hashed.
        Artifact(ArtifactError),
    }
    #[error(
        "no output folder: OUT_DIR is not set (not in a build script) and no out_dir was given"
    )]
    #[diagnostic(
        code(hinfgen::config::out_dir),
        help("call .out_dir(…) or run from a build script")
    )]
    NoOutDir,
    #[error("this Config was made with Config::new(); generate() needs Config::from_design(path)")]
    #[diagnostic(
        code(hinfgen::config::no_design),
        help("use .compile(urdf) to run the whole pipeline")
    )]
    NoDesign,
}
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The module file written (or left as it was).
    pub path: PathBuf,
    /// Whether its bytes changed.
    pub changed: bool,
    /// The design it was generated from.
    pub design: StoredDesign,
    /// Non-fatal findings (also printed as `cargo:warning=` in a build script).
    pub warnings: Vec<String>,
}

/// Options of a build-script run; see the module.
#[derive(Debug, Clone, Default)]
pub struct Config {
    spec: Option<PathBuf>,
    out_dir: Option<PathBuf>,
    design: Option<PathBuf>,
    cargo_metadata: Option<bool>,
    /// The main job's checks and options ([`Config::compile`]).
    job: MainJob,
}

impl Config {
    /// Defaults: spec beside the URDF, output to `OUT_DIR`.
    pub fn new() -> Config {
        Config::default()
    }

    /// Regenerates from a stored `design.json` (as written beside every generated crate)
    /// without solving anything; see [`Config::generate`].
    pub fn from_design(path: impl AsRef<Path>) -> Config {
        Config {
            design: Some(path.as_ref().to_path_buf()),
            ..Config::default()
        }
    }

    /// The constraint spec (default: the URDF path with `.toml`).
    pub fn spec(&mut self, path: impl AsRef<Path>) -> &mut Config {
        self.spec = Some(path.as_ref().to_path_buf());
        self
    }

    /// Where the module is written (default: `OUT_DIR`).
    pub fn out_dir(&mut self, path: impl AsRef<Path>) -> &mut Config {
        self.out_dir = Some(path.as_ref().to_path_buf());
        self
    }

    /// Whether to print `cargo:` lines (default: when `OUT_DIR` is set, i.e. in a build script).
    pub fn cargo_metadata(&mut self, on: bool) -> &mut Config {
        self.cargo_metadata = Some(on);
        self
    }

    crate::job::switches! { via job:
        /// Whether [`Config::compile`] runs the nonlinear experiments of `hinfgen simulate` on
        /// the design (default: yes; seconds to tens of seconds). Their figures are in
        /// [`Generated::design`]`.simulation`; a run whose small-push response departs from
        /// the linear model by more than 2 % is a warning.
        simulate,
        /// Whether [`Config::compile`] emits a controller that lets the nonlinear robot leave
        /// x₀ at rest or after a small push (default: no, the build fails with the gate's
        /// verdict, as the CLI's main job does).
        allow_falling,
        /// Whether [`Config::compile`] emits a design whose sampled loop exceeds the certified
        /// γ (default: no; with it, the sampled norm is a warning).
        allow_sampled_excess,
    }

    fn cargo(&self) -> bool {
        self.cargo_metadata
            .unwrap_or_else(|| std::env::var_os("OUT_DIR").is_some())
    }

    fn out(&self) -> Result<PathBuf, ConfigError> {
        match &self.out_dir {
            Some(p) => Ok(p.clone()),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or(ConfigError::NoOutDir),
        }
    }

    fn rerun(&self, path: &Path) {
        if self.cargo() {
            println!("cargo:rerun-if-changed={}", path.display());
        }
    }

    /// Inside a build script, an error is printed as `cargo:warning=` lines (cargo shows
    /// them with the failed script's output): the message, then its help.
    fn finish<T>(&self, r: Result<T, ConfigError>) -> Result<T, ConfigError> {
        if let (Err(e), true) = (&r, self.cargo()) {
            let help = miette::Diagnostic::help(e).map(|h| format!("help: {h}"));
            for line in e
                .to_string()
                .lines()
                .chain(help.iter().flat_map(|h| h.lines()))
            {
                println!("cargo:warning=hinfgen: {line}");
            }
        }
        r
    }

    fn emit(&self, stored: StoredDesign, warnings: Vec<String>) -> Result<Generated, ConfigError> {
        let text = codegen::module(&stored)?;
        let path = self.out()?.join(format!("{}.rs", stored.crate_name));
        let changed = codegen::write_if_changed(&path, &text)?;
        if self.cargo() {
            for w in &warnings {
                println!("cargo:warning=hinfgen: {w}");
            }
        }
        Ok(Generated {
            path,
            changed,
            design: stored,
            warnings,
        })
    }

    /// The whole pipeline for `urdf` (with [`Config::from_design`]: regenerates from the
    /// stored design after checking it against these inputs: a warning when they are other
    /// bytes, an error when their names or dimensions differ, see
    /// [`StoredDesign::check_inputs`]).
    ///
    /// # Errors
    /// Invalid inputs, no design, a sample rate too slow, or an I/O failure; inside a build
    /// script each is also printed as `cargo:warning=`.
    pub fn compile(&self, urdf: impl AsRef<Path>) -> Result<Generated, ConfigError> {
        let urdf = urdf.as_ref();
        let r = (|| {
            let spec_path = inputs::default_spec_path(urdf, self.spec.as_deref());
            self.rerun(urdf);
            self.rerun(&spec_path);
            if self.design.is_some() {
                return self.generate_inner(Some((urdf, &spec_path)));
            }
            let inputs = inputs::load(urdf, Some(&spec_path))?;
            let out = self.job.run(&inputs, &Silent)?;
            self.emit(out.artifact, out.warnings)
        })();
        self.finish(r)
    }

    /// Regenerates from the stored design of [`Config::from_design`], solver-free, once it
    /// is found intact and its discrete loop re-verifies ([`StoredDesign::load`]).
    ///
    /// # Errors
    /// [`ConfigError::NoDesign`] for a `Config::new()`; an unreadable or invalid design
    /// file, one edited since it was written, or one whose loop does not re-verify.
    pub fn generate(&self) -> Result<Generated, ConfigError> {
        let r = self.generate_inner(None);
        self.finish(r)
    }

    /// `inputs`: the URDF and spec to check the design against (`compile`).
    fn generate_inner(&self, inputs: Option<(&Path, &Path)>) -> Result<Generated, ConfigError> {
        let path = self.design.as_ref().ok_or(ConfigError::NoDesign)?;
        self.rerun(path);
        let (stored, found) = StoredDesign::load(path)?;
        let mut warnings = stored.figures.sampled.warnings.clone();
        warnings.extend(found);
        if let Some((urdf, spec)) = inputs {
            let inputs = inputs::load(urdf, Some(spec))?;
            warnings.extend(stored.check_inputs(&path.display().to_string(), &inputs)?);
        }
        self.emit(stored, warnings)
    }
}

/// Reads, checks and re-verifies a `design.json` as [`Config::generate`] does (its
/// warnings: [`StoredDesign::load`]).
///
/// # Errors
/// I/O and format errors naming the file, an edited file, a loop that does not re-verify.
pub fn load_design(path: &Path) -> Result<StoredDesign, ConfigError> {
    Ok(StoredDesign::load(path)?.0)
}
