//! An output folder written whole: the run's alone, replaced only by a complete run.

use std::path::{Component, Path, PathBuf};

use super::{Inputs, MARKER, announce, staging::Staging};
use crate::error::{Error, io};

/// An output folder being written.
///
/// Files go into a staging folder beside it (`.NAME.rspm-staging-PID-N`); [`Staged::commit`]
/// puts the whole folder in place: it becomes `out`, swapped atomically with an earlier
/// output of rspm's (which is then removed). Until then `out` is as it was; dropping a
/// `Staged` without committing removes the staging folder.
#[derive(Debug)]
pub struct Staged {
    /// The folder as the user named it (for messages).
    out: PathBuf,
    /// Its resolved path (symbolic links followed).
    target: PathBuf,
    staging: Staging,
    files: Vec<PathBuf>,
}

/// What stands at an output folder's path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Found {
    Nothing,
    EmptyFolder,
    /// An earlier output of rspm's (it holds the marker).
    Output,
}

impl Staged {
    /// Checks that `out` may be written and starts its staging folder, so that a refusal
    /// comes before any work: `out` must be absent, an empty folder or an earlier output
    /// of rspm's, and must not hold any of `inputs`. Missing parent folders are created;
    /// staging folders left beside `out` by a process that died are removed (and said so).
    pub fn new(out: &Path, inputs: &Inputs) -> Result<Self, Error> {
        let target = resolve(out)?;
        inputs.outside_folder(&target, out)?;
        if found(&target, out)? != Found::Nothing {
            replaceable(&target, out)?;
        }
        for stale in super::staging::clear_stale(&target) {
            announce(&format!(
                "removed {}, left by an interrupted run",
                stale.display()
            ));
        }
        let (staging, ()) = Staging::beside(&target, |p| std::fs::create_dir(p))?;
        Ok(Self {
            out: out.to_path_buf(),
            target,
            staging,
            files: Vec::new(),
        })
    }

    /// Where to write the file that will be `out/relative`: a path in the staging folder,
    /// its parent folders created. `relative` must be made of plain names (no `..`, no
    /// root, no prefix) and must not be the marker.
    pub fn file(&mut self, relative: impl AsRef<Path>) -> Result<PathBuf, Error> {
        let relative = relative.as_ref();
        if relative.as_os_str().is_empty()
            || relative == Path::new(MARKER)
            || !relative
                .components()
                .all(|c| matches!(c, Component::Normal(_)))
        {
            return Err(Error::OutsideOutput {
                path: relative.to_path_buf(),
                out: self.out.clone(),
            });
        }
        let path = self.staging.path().join(relative);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .map_err(io(|| format!("cannot create {}", parent.display())))?;
        }
        self.files.push(relative.to_path_buf());
        Ok(path)
    }

    /// Writes `text` as `out/relative` (staged, as [`Staged::file`]).
    pub fn write(&mut self, relative: &str, text: &str) -> Result<(), Error> {
        let path = self.file(relative)?;
        std::fs::write(&path, text).map_err(io(|| format!("writing {}", path.display())))
    }

    /// The staging folder: where [`Staged::file`]'s paths lie.
    pub fn dir(&self) -> &Path {
        self.staging.path()
    }

    /// The final path of `out/relative` (for messages and links).
    pub fn destination(&self, relative: impl AsRef<Path>) -> PathBuf {
        self.out.join(relative)
    }

    /// Puts the folder in place, whole: it becomes `out`, replacing an earlier output of
    /// rspm's there (checked again now, as the run may have been long).
    pub fn commit(mut self) -> Result<(), Error> {
        self.files.sort();
        self.files.dedup();
        let marker = serde_json::json!({
            "written_by": concat!("rspm ", env!("CARGO_PKG_VERSION")),
            "files": self.files,
        });
        let marker_path = self.staging.path().join(MARKER);
        std::fs::write(&marker_path, format!("{marker:#}\n"))
            .map_err(io(|| format!("writing {}", marker_path.display())))?;
        let (from, to) = (self.staging.path(), &self.target);
        let found = found(to, &self.out)?;
        let moved = self.staging.put_in_place(|| match found {
            Found::Nothing | Found::EmptyFolder => std::fs::rename(from, to),
            Found::Output => super::exchange(from, to),
        })?;
        // After an exchange the staging path holds the earlier output, which the drop of
        // `self.staging` removes.
        moved.map_err(io(|| {
            format!(
                "cannot move {} into place as {}",
                from.display(),
                self.out.display()
            )
        }))
    }
}

/// `out` with symbolic links followed: its canonical path if it exists, else its parent's
/// (created) joined with its name.
fn resolve(out: &Path) -> Result<PathBuf, Error> {
    if std::fs::symlink_metadata(out).is_ok() {
        return std::fs::canonicalize(out).map_err(io(|| {
            format!("cannot resolve the output folder {}", out.display())
        }));
    }
    let name = match out.components().next_back() {
        Some(Component::Normal(name)) => name,
        _ => {
            return Err(Error::NotAFolderName {
                path: out.to_path_buf(),
            });
        }
    };
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(parent).map_err(io(|| {
        format!(
            "cannot create {}, the folder of the output folder {}",
            parent.display(),
            out.display()
        )
    }))?;
    let parent = std::fs::canonicalize(parent)
        .map_err(io(|| format!("cannot resolve {}", parent.display())))?;
    Ok(parent.join(name))
}

/// Refuses an existing folder `target` (named `out`) that a rename cannot replace: the
/// current folder, or a mount point (a file system's root: the staging folder beside it is
/// on another file system).
fn replaceable(target: &Path, out: &Path) -> Result<(), Error> {
    let refuse = |why| Error::NotReplaceable {
        path: out.to_path_buf(),
        why,
    };
    if std::env::current_dir().is_ok_and(|here| here.starts_with(target)) {
        return Err(refuse(
            "it is or holds the current folder; name a folder beside it",
        ));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        let device = |p: &Path| std::fs::metadata(p).map(|m| m.dev()).ok();
        if let Some(parent) = target.parent()
            && device(target) != device(parent)
        {
            return Err(refuse(
                "it is a mount point, which cannot be swapped for a new folder; name a folder inside it",
            ));
        }
    }
    Ok(())
}

/// What stands at `target` (`out` as named, for messages), refusing anything but nothing,
/// an empty folder or an earlier output of rspm's.
fn found(target: &Path, out: &Path) -> Result<Found, Error> {
    let Ok(meta) = std::fs::metadata(target) else {
        return Ok(Found::Nothing);
    };
    if !meta.is_dir() {
        return Err(Error::NotAFolder {
            path: out.to_path_buf(),
        });
    }
    if target.join(MARKER).is_file() {
        return Ok(Found::Output);
    }
    let mut names: Vec<String> = std::fs::read_dir(target)
        .map_err(io(|| {
            format!("cannot list the output folder {}", out.display())
        }))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    if names.is_empty() {
        return Ok(Found::EmptyFolder);
    }
    names.sort();
    Err(Error::NotAnOutput {
        path: out.to_path_buf(),
        holds: super::some_names(&names),
    })
}
