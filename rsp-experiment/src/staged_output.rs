//! Output folders written all or nothing.
//!
//! A command's files are written into a staging folder inside the output folder and moved
//! into place only when every one of them was written: a failure while computing or
//! writing leaves the folder as it was (no mix of old and new files). An output folder
//! that cannot be written, or a folder standing where a file must go, is found before any
//! work starts. Every file stays under the output folder: paths are relative and made of
//! plain names only. Files of earlier runs that this one does not write stay as they were;
//! the final moves are renames within one file system, so only a failing file system could
//! interrupt them.

use std::path::{Component, Path, PathBuf};

use crate::error::{Error, io};

/// An output folder being written.
#[derive(Debug)]
pub struct Staged {
    out: PathBuf,
    staging: PathBuf,
    files: Vec<PathBuf>,
    committed: bool,
}

impl Staged {
    /// Creates `out` if needed and a staging folder in it, so that an unwritable `out`
    /// fails here, before any work.
    pub fn new(out: &Path) -> Result<Self, Error> {
        std::fs::create_dir_all(out).map_err(io(|| {
            format!("cannot create the output folder {}", out.display())
        }))?;
        let staging = out.join(format!(".rspm-staging-{}", std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging)
                .map_err(io(|| format!("cannot clear {}", staging.display())))?;
        }
        std::fs::create_dir(&staging).map_err(io(|| {
            format!("cannot write into the output folder {}", out.display())
        }))?;
        Ok(Self {
            out: out.to_path_buf(),
            staging,
            files: Vec::new(),
            committed: false,
        })
    }

    /// Where to write the file that will be `out/relative`: a path in the staging folder,
    /// its parent folders created. `relative` must be made of plain names (no `..`, no
    /// root, no prefix).
    pub fn file(&mut self, relative: impl AsRef<Path>) -> Result<PathBuf, Error> {
        let relative = relative.as_ref();
        if relative.as_os_str().is_empty()
            || !relative
                .components()
                .all(|c| matches!(c, Component::Normal(_)))
        {
            return Err(Error::OutsideOutput {
                path: relative.to_path_buf(),
                out: self.out.clone(),
            });
        }
        let destination = self.out.join(relative);
        if destination.is_dir() {
            return Err(Error::FolderInTheWay { path: destination });
        }
        let path = self.staging.join(relative);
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
        &self.staging
    }

    /// The final path of `out/relative` (for messages and links).
    pub fn destination(&self, relative: impl AsRef<Path>) -> PathBuf {
        self.out.join(relative)
    }

    /// Moves every file into place, replacing what was there.
    pub fn commit(mut self) -> Result<(), Error> {
        if let Some(blocked) = self
            .files
            .iter()
            .map(|r| self.out.join(r))
            .find(|to| to.is_dir())
        {
            return Err(Error::FolderInTheWay { path: blocked });
        }
        for relative in &self.files {
            let (from, to) = (self.staging.join(relative), self.out.join(relative));
            if let Some(parent) = to.parent() {
                std::fs::create_dir_all(parent)
                    .map_err(io(|| format!("cannot create {}", parent.display())))?;
            }
            std::fs::rename(&from, &to).map_err(io(|| {
                format!("cannot move {} to {}", from.display(), to.display())
            }))?;
        }
        self.committed = true;
        std::fs::remove_dir_all(&self.staging)
            .map_err(io(|| format!("cannot remove {}", self.staging.display())))
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: a leftover staging folder holds nothing the user relies on.
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}
