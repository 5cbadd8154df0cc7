//! The outputs' paths, checked before anything is computed: what each one names (a regular
//! file to replace, a new file, or something else to write in place), and that no two
//! outputs are the same file.
//!
//! A symbolic link is followed: the file it points to is replaced and the link kept. A link
//! to nothing is refused rather than guessed at.

use crate::options::Outputs;
use std::fs::Metadata;
use std::os::unix::ffi::OsStrExt;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// An output path that cannot name a file to write, or two that name the same one: bad
/// input (exit status 2), found before anything is computed.
#[derive(Debug, thiserror::Error)]
pub enum PathError {
    #[error("cannot write {}: a path ending in / names a directory, not a file", .0.display())]
    TrailingSlash(PathBuf),
    #[error("cannot write {:?}: not a file name", .0)]
    NotAFileName(PathBuf),
    #[error("cannot write {}: it is a directory", .0.display())]
    IsADirectory(PathBuf),
    #[error("cannot write {}: {} is not a directory", path.display(), parent.display())]
    NotADirectory { path: PathBuf, parent: PathBuf },
    #[error("cannot write {}: directory {} does not exist", path.display(), dir.display())]
    NoDirectory { path: PathBuf, dir: PathBuf },
    #[error("cannot write {}: it is a symbolic link to {}, which does not exist", path.display(), target.display())]
    DanglingLink { path: PathBuf, target: PathBuf },
    #[error("{first} and {second} are the same file")]
    SameFile { first: String, second: String },
}

/// What writing an output means.
#[derive(Debug)]
pub enum Target {
    /// A regular file, existing or new: written beside it under a temporary name and renamed
    /// onto it. `path` is the file itself, every symbolic link resolved.
    Replace { path: PathBuf, existing: Option<Metadata> },
    /// Something that exists and is not a regular file (a device such as /dev/null, a pipe):
    /// written in place, since renaming onto it would replace the node by a regular file.
    InPlace { path: PathBuf, node: Metadata },
}

impl Target {
    /// The node written, by device and inode, if it exists.
    fn node(&self) -> Option<(u64, u64)> {
        match self {
            Target::Replace { existing, .. } => existing.as_ref().map(|m| (m.dev(), m.ino())),
            Target::InPlace { node, .. } => Some((node.dev(), node.ino())),
        }
    }

    /// Where a file written by replacement goes: its directory, by device and inode, and its
    /// name. Two new files are one where both are equal, whatever the paths that reach them (a
    /// directory reached through a bind mount has two).
    fn place(&self) -> Option<((u64, u64), std::ffi::OsString)> {
        let Target::Replace { path, .. } = self else { return None };
        let dir = std::fs::metadata(path.parent()?).ok()?;
        Some(((dir.dev(), dir.ino()), path.file_name()?.to_owned()))
    }

    pub fn same_file(&self, other: &Target) -> bool {
        let path = |t: &Target| match t {
            Target::Replace { path, .. } => Some(path.clone()),
            Target::InPlace { .. } => None,
        };
        (path(self).is_some() && path(self) == path(other))
            || (self.node().is_some() && self.node() == other.node())
            || (self.place().is_some() && self.place() == other.place())
    }
}

/// One output: the option that names it, the path as given, and what it resolves to.
#[derive(Debug)]
pub struct Output {
    pub option: &'static str,
    pub given: PathBuf,
    pub target: Target,
}

impl Output {
    fn resolve(option: &'static str, given: &Path) -> anyhow::Result<Self> {
        Ok(Output { option, given: given.to_path_buf(), target: resolve(given)? })
    }

    fn describe(&self) -> String {
        format!("{} {}", self.option, self.given.display())
    }
}

/// The file outputs of a run, checked.
#[derive(Debug)]
pub struct Plan {
    pub recording: Option<Output>,
    pub summary: Option<Output>,
    pub export: Option<Output>,
    /// An output is this process's stdout (then the text report goes to stderr).
    pub writes_stdout: bool,
}

impl Plan {
    /// Resolves the outputs' paths and refuses two that are the same file, or one that is
    /// stdout when the recording also streams there.
    pub fn check(outputs: &Outputs) -> anyhow::Result<Self> {
        let resolve = |option, path: &Option<PathBuf>| path.as_deref().map(|p| Output::resolve(option, p)).transpose();
        let recording = resolve("-o", &outputs.recording)?;
        let summary = resolve("--summary", &outputs.summary)?;
        let export = resolve("--export", &outputs.export)?;
        let all: Vec<&Output> = [&recording, &summary, &export].into_iter().flatten().collect();
        for (k, first) in all.iter().enumerate() {
            if let Some(second) = all[k + 1..].iter().find(|o| o.target.same_file(&first.target)) {
                return Err(PathError::SameFile { first: first.describe(), second: second.describe() }.into());
            }
        }
        let stdout = stdout_node();
        let on_stdout: Vec<&&Output> = all.iter().filter(|o| stdout.is_some() && o.target.node() == stdout).collect();
        if let (true, Some(o)) = (outputs.stdout, on_stdout.first()) {
            return Err(PathError::SameFile { first: o.describe(), second: "--stdout".into() }.into());
        }
        Ok(Plan { writes_stdout: outputs.stdout || !on_stdout.is_empty(), recording, summary, export })
    }
}

/// What `given` names, or why it cannot be written.
pub fn resolve(given: &Path) -> anyhow::Result<Target> {
    check_name(given)?;
    let cannot = || format!("cannot write {}", given.display());
    match std::fs::metadata(given) {
        Ok(m) if m.is_dir() => Err(PathError::IsADirectory(given.into()).into()),
        Ok(m) if m.is_file() => Ok(Target::Replace {
            path: std::fs::canonicalize(given).map_err(anyhow::Error::from).map_err(|e| e.context(cannot()))?,
            existing: Some(m),
        }),
        Ok(node) => Ok(Target::InPlace { path: given.into(), node }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => new_file(given),
        Err(e) if e.kind() == std::io::ErrorKind::NotADirectory => {
            Err(PathError::NotADirectory { path: given.into(), parent: not_a_directory(parent_dir(given)) }.into())
        }
        Err(e) => Err(anyhow::Error::from(e).context(cannot())),
    }
}

/// A name that ends in a file name: not empty, `.`, `..`, `/`, nor ending in `/` or `/.`
/// (which `Path::file_name` would read past).
fn check_name(given: &Path) -> Result<(), PathError> {
    let bytes = given.as_os_str().as_bytes();
    if bytes.ends_with(b"/") && bytes.len() > 1 {
        return Err(PathError::TrailingSlash(given.into()));
    }
    if given.file_name().is_none() || bytes.ends_with(b"/.") || bytes == b"." {
        return Err(PathError::NotAFileName(given.into()));
    }
    Ok(())
}

/// A file to create: its directory must exist.
fn new_file(given: &Path) -> anyhow::Result<Target> {
    if let Ok(target) = std::fs::read_link(given) {
        return Err(PathError::DanglingLink { path: given.into(), target }.into());
    }
    let dir = parent_dir(given);
    let name = given.file_name().expect("checked by check_name");
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => {
            let dir = std::fs::canonicalize(dir)
                .map_err(|e| anyhow::Error::from(e).context(format!("cannot write {}", given.display())))?;
            Ok(Target::Replace { path: dir.join(name), existing: None })
        }
        Ok(_) => Err(PathError::NotADirectory { path: given.into(), parent: dir.into() }.into()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            Err(PathError::NoDirectory { path: given.into(), dir: dir.into() }.into())
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotADirectory => {
            Err(PathError::NotADirectory { path: given.into(), parent: not_a_directory(dir) }.into())
        }
        Err(e) => Err(anyhow::Error::from(e).context(format!("cannot write {}", given.display()))),
    }
}

/// The directory `given` is in (`.` for a bare name).
fn parent_dir(given: &Path) -> &Path {
    match given.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// The first of `dir` and its ancestors that exists and is not a directory.
fn not_a_directory(dir: &Path) -> PathBuf {
    dir.ancestors().find(|a| std::fs::metadata(a).is_ok_and(|m| !m.is_dir())).unwrap_or(dir).to_path_buf()
}

/// This process's stdout, by device and inode.
fn stdout_node() -> Option<(u64, u64)> {
    use std::os::fd::AsFd;
    let fd = std::io::stdout().as_fd().try_clone_to_owned().ok()?;
    let m = std::fs::File::from(fd).metadata().ok()?;
    Some((m.dev(), m.ino()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(given: &str) -> String {
        resolve(Path::new(given)).unwrap_err().to_string()
    }

    #[test]
    fn paths_that_name_no_file_are_refused_with_the_reason() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path().display();
        std::fs::write(dir.path().join("file.json"), b"{}").unwrap();
        assert_eq!(error(&format!("{d}")), format!("cannot write {d}: it is a directory"));
        assert!(error(&format!("{d}/name/")).contains("a path ending in / names a directory"));
        assert!(error("..").contains("not a file name") && error(".").contains("not a file name"));
        assert!(error("").contains("not a file name") && error("/").contains("not a file name"));
        assert_eq!(
            error(&format!("{d}/file.json/x.rrd")),
            format!("cannot write {d}/file.json/x.rrd: {d}/file.json is not a directory")
        );
        assert_eq!(
            error(&format!("{d}/file.json/a/x.rrd")),
            format!("cannot write {d}/file.json/a/x.rrd: {d}/file.json is not a directory")
        );
        assert_eq!(
            error(&format!("{d}/no/x.rrd")),
            format!("cannot write {d}/no/x.rrd: directory {d}/no does not exist")
        );
        std::os::unix::fs::symlink(dir.path().join("gone"), dir.path().join("link")).unwrap();
        assert!(error(&format!("{d}/link")).contains("symbolic link"));
    }

    #[test]
    fn two_new_files_of_one_name_in_one_directory_are_the_same_file_by_any_path() {
        // A directory reached by two paths (a bind mount's two, here a path through `..`): the
        // same directory by device and inode, the same name, so the same file, though neither
        // exists yet.
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("a")).unwrap();
        let new = |path: PathBuf| Target::Replace { path, existing: None };
        let (one, other) = (new(dir.path().join("a/new.rrd")), new(dir.path().join("a/../a/new.rrd")));
        assert!(one.same_file(&other) && other.same_file(&one));
        assert!(!one.same_file(&new(dir.path().join("a/other.rrd"))));
        assert!(!one.same_file(&new(dir.path().join("new.rrd"))));
    }

    #[test]
    fn a_link_resolves_to_its_target_and_a_device_is_written_in_place() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("real.rrd"), b"x").unwrap();
        std::os::unix::fs::symlink("real.rrd", dir.path().join("link.rrd")).unwrap();
        let Target::Replace { path, existing: Some(_) } = resolve(&dir.path().join("link.rrd")).unwrap() else {
            panic!()
        };
        assert_eq!(path, std::fs::canonicalize(dir.path()).unwrap().join("real.rrd"));
        assert!(matches!(resolve(Path::new("/dev/null")).unwrap(), Target::InPlace { .. }));
    }
}
