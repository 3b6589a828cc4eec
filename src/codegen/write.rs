//! Writing the generated crate: through [`crate::output`], so a failure leaves the previous
//! crate untouched, a folder or file hinfgen did not write is never replaced, and a crate
//! whose bytes did not change is not rewritten (cargo does not rebuild for nothing).

use std::collections::BTreeMap;
use std::path::Path;

use super::CodegenError;
use crate::output::{self, Edits, Mode};

/// Writes `files` (relative `/`-separated paths → contents) as the crate folder `dir`:
/// files hinfgen wrote there before and no longer writes are removed; files of others
/// (`target/`, `Cargo.lock`, a user's notes) are kept; a file of hinfgen's that the user
/// edited is replaced only with [`Edits::Overwrite`]. Returns whether anything changed.
///
/// # Errors
/// [`CodegenError::Output`]: `dir` is a file, or a folder hinfgen did not generate, or a
/// file there was edited, or an I/O failure; the previous `dir` is then intact.
pub fn write_crate(
    dir: &Path,
    files: &BTreeMap<String, String>,
    edits: Edits,
) -> Result<bool, CodegenError> {
    Ok(output::write_folder(dir, files, Mode::Replace, edits)?)
}

/// Writes one file only if its bytes differ, through a temporary file and a rename.
/// Returns whether it changed.
///
/// # Errors
/// [`CodegenError::Output`] naming the path.
pub fn write_if_changed(path: &Path, text: &str) -> Result<bool, CodegenError> {
    Ok(output::write_if_changed(path, text)?)
}
