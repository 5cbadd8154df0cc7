//! Outputs written to a temporary file beside the target and renamed when complete, so a
//! failed or interrupted run never truncates or clobbers an earlier result.

use anyhow::{Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Temporary files of [`Staged`] writes in progress, removed by [`remove_partial_files`]
/// when the run is interrupted.
static PARTIAL_FILES: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Removes every temporary file of a write in progress (for a Ctrl-C handler: the targets
/// are untouched, and no partial file is left behind).
pub fn remove_partial_files() {
    if let Ok(files) = PARTIAL_FILES.lock() {
        for f in files.iter() {
            let _ = std::fs::remove_file(f);
        }
    }
}

fn forget_partial_file(path: &Path) {
    if let Ok(mut files) = PARTIAL_FILES.lock() {
        files.retain(|f| f != path);
    }
}

/// A file written under a temporary name beside its target, renamed on [`Staged::commit`];
/// removed if dropped uncommitted or if the run is interrupted.
pub struct Staged {
    target: PathBuf,
    temp: PathBuf,
    committed: bool,
}

impl Staged {
    /// Plans a write of `target`; checks that its directory exists.
    pub fn new(target: &Path) -> Result<Self> {
        let dir = target_dir(target)?;
        let name = target.file_name().context("output path has no file name")?.to_string_lossy();
        let temp = dir.join(format!(".{name}.partial-{}", std::process::id()));
        if let Ok(mut files) = PARTIAL_FILES.lock() {
            files.push(temp.clone());
        }
        Ok(Staged { target: target.to_path_buf(), temp, committed: false })
    }

    /// The temporary path to write to.
    pub fn temp(&self) -> &Path {
        &self.temp
    }

    /// Renames the temporary file onto the target.
    pub fn commit(mut self) -> Result<()> {
        std::fs::rename(&self.temp, &self.target)
            .with_context(|| format!("cannot move {} to {}", self.temp.display(), self.target.display()))?;
        forget_partial_file(&self.temp);
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.temp);
            forget_partial_file(&self.temp);
        }
    }
}

/// The directory `target` will be written in, which must exist.
pub fn target_dir(target: &Path) -> Result<PathBuf> {
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        anyhow::bail!("cannot write {}: directory {} does not exist", target.display(), dir.display());
    }
    Ok(dir)
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let staged = Staged::new(path)?;
    let mut f =
        std::fs::File::create(staged.temp()).with_context(|| format!("cannot create {}", staged.temp().display()))?;
    f.write_all(bytes)
        .and_then(|_| f.sync_all())
        .with_context(|| format!("cannot write {}", staged.temp().display()))?;
    staged.commit()
}
