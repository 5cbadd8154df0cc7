//! Outputs written completely before any is put in place, then put in place together, so a
//! failed or interrupted run never truncates or replaces an earlier result.
//!
//! A regular file is written to a temporary beside it, created exclusively under an
//! unpredictable name (never through a planted link), with the replaced file's owner and
//! mode; it is synced before it is renamed onto the target and the directory after. Several
//! outputs are renamed one after the other, each replaced file kept as a hard link until all
//! renames are done, so that a failed rename undoes the earlier ones. Anything else (a
//! device, a pipe) is written in place and never renamed over.

use super::interrupt;
use super::paths::{Output, Target};
use anyhow::{Context, Result};
use std::fs::{File, Metadata, Permissions};
use std::io::Write;
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use tempfile::{NamedTempFile, TempPath};

/// A temporary file that is to replace `target`.
struct Temporary {
    path: TempPath,
    target: PathBuf,
    /// The target existed when the run started.
    replaces: bool,
}

/// An output being written.
pub struct Staged {
    given: PathBuf,
    file: File,
    /// `None` for an output written in place, or once renamed onto its target.
    temporary: Option<Temporary>,
}

impl Staged {
    /// Opens `output` for writing: a new temporary beside a regular file, or the node itself
    /// (a pipe waits at most `wait` for its reader).
    pub fn create(output: &Output, wait: std::time::Duration) -> Result<Self> {
        let given = output.given.clone();
        match &output.target {
            Target::Replace { path, existing } => {
                let (file, temporary) = temporary_beside(path, existing.as_ref())
                    .with_context(|| format!("cannot write {}", given.display()))?;
                Ok(Staged { given, file, temporary: Some(temporary) })
            }
            Target::InPlace { path, node } => {
                let file =
                    open_in_place(path, node, wait).with_context(|| format!("cannot write {}", given.display()))?;
                Ok(Staged { given, file, temporary: None })
            }
        }
    }

    /// The output as given.
    pub fn name(&self) -> &Path {
        &self.given
    }

    /// Another handle on the file written.
    pub fn file(&self) -> Result<File> {
        self.file.try_clone().with_context(|| format!("cannot write {}", self.given.display()))
    }

    /// Writes `bytes` to the file.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        self.file
            .write_all(bytes)
            .and_then(|()| self.file.flush())
            .with_context(|| format!("cannot write {}", self.given.display()))
    }

    /// Syncs a temporary to disk (a node written in place is not a file to sync).
    fn sync(&self) -> Result<()> {
        match &self.temporary {
            Some(_) => self.file.sync_all().with_context(|| format!("cannot write {}", self.given.display())),
            None => Ok(()),
        }
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if let Some(t) = self.temporary.take() {
            let path = t.path.to_path_buf();
            // Removed before it is forgotten, so that a signal in between still removes it.
            drop(t);
            interrupt::forget_temporary(&path);
        }
    }
}

/// Creates the temporary of `target`: 0666 less the umask for a new file, the owner and mode
/// of the one it replaces otherwise.
fn temporary_beside(target: &Path, existing: Option<&Metadata>) -> std::io::Result<(File, Temporary)> {
    let dir = target.parent().expect("a resolved path has a directory");
    let prefix = temporary_prefix(target.file_name().expect("a resolved path has a file name"));
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".partial").permissions(Permissions::from_mode(0o666));
    let named = interrupt::create_temporary(|| builder.tempfile_in(dir))?;
    if let Some(m) = existing {
        // Only root can give a file away; the mode is kept whoever runs.
        let _ = std::os::unix::fs::fchown(named.as_file(), Some(m.uid()), Some(m.gid()));
        named.as_file().set_permissions(m.permissions())?;
    }
    let (file, path) = named.into_parts();
    Ok((file, Temporary { path, target: target.to_path_buf(), replaces: existing.is_some() }))
}

/// Puts every staged output in place, or none: each is synced first, then the temporaries
/// are renamed onto their targets; if a rename fails, those done are undone. Signals wait
/// while this runs (see [`interrupt`]).
pub fn commit(staged: &mut [Staged]) -> Result<()> {
    if staged.is_empty() {
        return Ok(());
    }
    for s in staged.iter() {
        s.sync()?;
    }
    let names: Vec<String> = staged.iter().map(|s| s.given.display().to_string()).collect();
    interrupt::committing(names.join(" and "), || rename_all(staged))
}

/// The renames of [`commit`]: the targets that could not be kept for undoing go last.
fn rename_all(staged: &mut [Staged]) -> Result<()> {
    let mut pending: Vec<(&mut Staged, Option<NamedTempFile<()>>)> = staged
        .iter_mut()
        .filter(|s| s.temporary.is_some())
        .map(|s| {
            let backup = s.temporary.as_ref().filter(|t| t.replaces).and_then(|t| backup(&t.target));
            (s, backup)
        })
        .collect();
    pending.sort_by_key(|(s, backup)| s.temporary.as_ref().is_some_and(|t| t.replaces) && backup.is_none());
    let mut done: Vec<(PathBuf, Option<NamedTempFile<()>>)> = Vec::new();
    for (s, backup) in pending {
        let t = s.temporary.take().expect("filtered above");
        let temp = t.path.to_path_buf();
        if let Err(e) = t.path.persist(&t.target) {
            s.temporary = Some(Temporary { path: e.path, ..t });
            undo(done);
            return Err(e.error).with_context(|| format!("cannot write {}", s.given.display()));
        }
        interrupt::forget_temporary(&temp);
        done.push((t.target, backup));
    }
    for (target, _) in &done {
        // The renames are done: a directory that cannot be synced does not undo them.
        let _ = File::open(target.parent().expect("a resolved path has a directory")).and_then(|d| d.sync_all());
    }
    Ok(())
}

/// A hard link to `target` under a new name beside it, removed when dropped.
fn backup(target: &Path) -> Option<NamedTempFile<()>> {
    let dir = target.parent()?;
    let prefix = temporary_prefix(target.file_name()?);
    tempfile::Builder::new().prefix(&prefix).suffix(".old").make_in(dir, |p| std::fs::hard_link(target, p)).ok()
}

/// Puts back what the renames in `done` replaced: the kept file, or no file.
fn undo(done: Vec<(PathBuf, Option<NamedTempFile<()>>)>) {
    for (target, backup) in done.into_iter().rev() {
        let _ = match &backup {
            Some(b) => std::fs::rename(b.path(), &target),
            None => std::fs::remove_file(&target),
        };
    }
}

/// Opens the node at `path` for writing in place. A pipe is opened without blocking, retried
/// until a reader comes for at most `wait` (where opening it plainly would wait for one
/// forever), then written as usual, blocking.
fn open_in_place(path: &Path, node: &std::fs::Metadata, wait: std::time::Duration) -> std::io::Result<File> {
    use std::os::unix::fs::{FileTypeExt, OpenOptionsExt};
    if !node.file_type().is_fifo() {
        return std::fs::OpenOptions::new().write(true).open(path);
    }
    let start = std::time::Instant::now();
    loop {
        let opened = std::fs::OpenOptions::new().write(true).custom_flags(libc_nonblock()).open(path);
        match opened {
            Ok(file) => {
                let flags = rustix::fs::fcntl_getfl(&file)?;
                rustix::fs::fcntl_setfl(&file, flags - rustix::fs::OFlags::NONBLOCK)?;
                return Ok(file);
            }
            // No reader yet.
            Err(e) if e.raw_os_error() == Some(rustix::io::Errno::NXIO.raw_os_error()) => {
                if start.elapsed() >= wait {
                    let why = format!("a pipe with no reader for {} s", wait.as_secs_f64());
                    return Err(std::io::Error::other(why));
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            Err(e) => return Err(e),
        }
    }
}

/// `O_NONBLOCK`, as `OpenOptionsExt::custom_flags` takes it.
fn libc_nonblock() -> i32 {
    rustix::fs::OFlags::NONBLOCK.bits() as i32
}

/// How long an output that is a pipe may wait for its reader where no `--viewer-timeout` says.
pub const READER_WAIT: std::time::Duration = std::time::Duration::from_secs(10);

/// The prefix of a temporary beside the file `name`: `.NAME.`, the name cut to at most
/// [`TEMPORARY_NAME_BYTES`] bytes (on a character's boundary), so that with the random part and
/// the suffix (16 bytes at most) the temporary's name stays within a file system's 255 bytes.
fn temporary_prefix(name: &std::ffi::OsStr) -> String {
    let name = name.to_string_lossy();
    let mut end = name.len().min(TEMPORARY_NAME_BYTES);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    format!(".{}.", &name[..end])
}

/// The most of a target's name a temporary's name repeats, bytes.
const TEMPORARY_NAME_BYTES: usize = 200;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::paths::resolve;

    fn staged(path: &Path, bytes: &[u8]) -> Staged {
        let output = Output { option: "-o", given: path.into(), target: resolve(path).unwrap() };
        let mut s = Staged::create(&output, READER_WAIT).unwrap();
        s.write_all(bytes).unwrap();
        s
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut n: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        n.sort();
        n
    }

    #[test]
    fn a_failed_rename_undoes_the_earlier_ones() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.rrd"), dir.path().join("b.json"));
        std::fs::write(&a, b"earlier a").unwrap();
        let mut outputs = [staged(&a, b"new a"), staged(&b, b"new b")];
        // b.json becomes a directory with a file in it: no file can be renamed onto it.
        std::fs::create_dir(&b).unwrap();
        std::fs::write(b.join("x"), b"").unwrap();
        assert!(commit(&mut outputs).is_err());
        drop(outputs);
        assert_eq!(std::fs::read(&a).unwrap(), b"earlier a");
        assert_eq!(names(dir.path()), ["a.rrd", "b.json"]);
    }

    #[test]
    fn a_commit_keeps_the_mode_and_a_link_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let (real, link) = (dir.path().join("real.rrd"), dir.path().join("link.rrd"));
        std::fs::write(&real, b"earlier").unwrap();
        std::fs::set_permissions(&real, Permissions::from_mode(0o640)).unwrap();
        std::os::unix::fs::symlink("real.rrd", &link).unwrap();
        let mut outputs = [staged(&link, b"new"), staged(&dir.path().join("s.json"), b"{}")];
        commit(&mut outputs).unwrap();
        drop(outputs);
        assert_eq!(std::fs::read(&real).unwrap(), b"new");
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::metadata(&real).unwrap().permissions().mode() & 0o7777, 0o640);
        assert_eq!(names(dir.path()), ["link.rrd", "real.rrd", "s.json"]);
    }

    #[test]
    fn a_temporary_is_never_opened_through_a_planted_link() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, b"untouched").unwrap();
        // Predictable names (`.NAME.partial-PID`, this process's and others') point at the victim.
        for pid in [std::process::id(), 1, 2] {
            std::os::unix::fs::symlink(&victim, dir.path().join(format!(".out.rrd.partial-{pid}"))).unwrap();
        }
        let s = staged(&dir.path().join("out.rrd"), b"data");
        drop(s);
        assert_eq!(std::fs::read(&victim).unwrap(), b"untouched");
    }
}
