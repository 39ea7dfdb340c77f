//! Files are written only where asked (docs/json.md): output paths are
//! checked before any computation, a folder the user names is created (one level, never its
//! parents), and the extension of a figure decides its format (`.svg`, `.png`) or is refused.

use anyhow::Result;
use std::path::Path;

/// The figure formats `--out FILE` writes (plotters' SVG and bitmap backends; no PDF backend
/// without system libraries).
pub const FIGURE_EXTS: [&str; 2] = ["svg", "png"];

/// Refuses an output file whose extension is not one of `exts` ("unsupported extension") or
/// whose folder does not exist (no folder is created for a file).
///
/// # Errors
/// [`delaystab::Error::InvalidParameter`] naming `flag` (exit status 2).
pub fn check_output(flag: &str, path: &Path, exts: &[&str]) -> Result<()> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !ext.as_deref().is_some_and(|e| exts.contains(&e)) {
        let wanted = exts
            .iter()
            .map(|e| format!(".{e}"))
            .collect::<Vec<_>>()
            .join(" or ");
        let what = match &ext {
            Some(e) => format!("unsupported extension .{e}"),
            None => "no extension".to_string(),
        };
        return Err(delaystab::Error::invalid_input(
            flag,
            format!(
                "{}: {what}; the file name must end in {wanted}",
                path.display()
            ),
        )
        .into());
    }
    check_parent(flag, path)
}

/// Refuses a path whose folder does not exist.
///
/// # Errors
/// [`delaystab::Error::InvalidParameter`] naming `flag`.
pub fn check_parent(flag: &str, path: &Path) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        return Err(delaystab::Error::invalid_input(
            flag,
            format!(
                "{}: the folder {} does not exist",
                path.display(),
                dir.display()
            ),
        )
        .into());
    }
    Ok(())
}

/// Makes the output folder `dir` named by `flag`: an existing folder is used, a missing one is
/// created when its parent exists (parents are never created).
///
/// # Errors
/// [`delaystab::Error::InvalidParameter`] naming `flag` for a missing parent or a path that
/// is a file; [`delaystab::Error::Io`] when the folder cannot be created.
pub fn output_dir(flag: &str, dir: &Path) -> Result<()> {
    if dir.is_dir() {
        return Ok(());
    }
    if dir.exists() {
        return Err(delaystab::Error::invalid_input(
            flag,
            format!("{} exists and is not a folder", dir.display()),
        )
        .into());
    }
    check_parent(flag, dir)?;
    std::fs::create_dir(dir).map_err(|e| delaystab::Error::io(dir, e))?;
    Ok(())
}

/// Writes `text` to `path`, naming `flag` in the error.
///
/// # Errors
/// [`delaystab::Error::InvalidParameter`] naming `flag` when the file cannot be written.
pub fn write_file(flag: &str, path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| {
        delaystab::Error::invalid_input(flag, format!("cannot write {}: {e}", path.display()))
    })?;
    Ok(())
}
