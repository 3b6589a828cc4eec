//! Writing output: a crate is written into a temporary folder beside its destination and
//! renamed into place, so a failure at any point leaves the previous crate untouched; a file
//! or crate whose bytes did not change is not rewritten (cargo does not rebuild for nothing).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::CodegenError;

fn io(path: &Path, e: std::io::Error) -> CodegenError {
    CodegenError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Whether `dir` already holds exactly these bytes for every file (other files, such as
/// `target/` or `Cargo.lock`, are ignored).
fn unchanged(dir: &Path, files: &BTreeMap<String, String>) -> bool {
    files
        .iter()
        .all(|(rel, text)| std::fs::read(dir.join(rel)).is_ok_and(|b| b == text.as_bytes()))
}

/// Writes `files` (relative `/`-separated paths → contents) as the folder `dir`, atomically.
/// Returns whether anything changed.
///
/// # Errors
/// [`CodegenError::Io`] naming the path; the previous `dir` is then intact.
pub fn write_crate(dir: &Path, files: &BTreeMap<String, String>) -> Result<bool, CodegenError> {
    if dir.is_dir() && unchanged(dir, files) {
        return Ok(false);
    }
    let name = dir
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .ok_or_else(|| CodegenError::Io {
            path: dir.display().to_string(),
            message: "the output folder needs a name".into(),
        })?;
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).map_err(|e| io(&parent, e))?;
    let pid = std::process::id();
    let tmp = parent.join(format!(".{name}.hinfgen-new-{pid}"));
    let old = parent.join(format!(".{name}.hinfgen-old-{pid}"));
    let cleanup = |p: &Path| {
        if p.exists() {
            let _ = std::fs::remove_dir_all(p);
        }
    };
    cleanup(&tmp);
    let fill = || -> Result<(), CodegenError> {
        for (rel, text) in files {
            let path = tmp.join(rel);
            if let Some(p) = path.parent() {
                std::fs::create_dir_all(p).map_err(|e| io(p, e))?;
            }
            std::fs::write(&path, text).map_err(|e| io(&path, e))?;
        }
        Ok(())
    };
    if let Err(e) = fill() {
        cleanup(&tmp);
        return Err(e);
    }
    let had_old = dir.exists();
    if had_old {
        cleanup(&old);
        if let Err(e) = std::fs::rename(dir, &old) {
            cleanup(&tmp);
            return Err(io(dir, e));
        }
    }
    if let Err(e) = std::fs::rename(&tmp, dir) {
        if had_old {
            let _ = std::fs::rename(&old, dir);
        }
        cleanup(&tmp);
        return Err(io(dir, e));
    }
    if had_old {
        cleanup(&old);
    }
    Ok(true)
}

/// Writes one file only if its bytes differ, through a temporary file and a rename.
/// Returns whether it changed.
///
/// # Errors
/// [`CodegenError::Io`] naming the path.
pub fn write_if_changed(path: &Path, text: &str) -> Result<bool, CodegenError> {
    if std::fs::read(path).is_ok_and(|b| b == text.as_bytes()) {
        return Ok(false);
    }
    if let Some(p) = path.parent() {
        if !p.as_os_str().is_empty() {
            std::fs::create_dir_all(p).map_err(|e| io(p, e))?;
        }
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".hinfgen-tmp-{}", std::process::id()));
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, text).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(path, e)
    })?;
    Ok(true)
}
