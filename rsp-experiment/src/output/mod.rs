//! Output written whole, or not at all: one policy for every command's `--out`
//! (`docs/output.md`).
//!
//! - **A folder is the run's alone** ([`Staged`]). It must be absent, empty, or an
//!   earlier output of rspm's (it holds the marker [`MARKER`]); anything else is refused
//!   before any work, as a command never deletes what it did not write. The run writes
//!   into a staging folder beside it; when every file is written, the staging folder
//!   takes the output's place in one atomic exchange (Linux; two renames elsewhere) and
//!   the earlier output is removed. A rerun therefore replaces the folder whole: never a
//!   mix of two runs, and a failed or interrupted run leaves it as it was.
//! - **A file** ([`write_file`]) is written to a temporary file beside it, then renamed
//!   over it; a device or FIFO is written through; a symbolic link is followed.
//! - **Inputs are never outputs** ([`Inputs`]): an output file that is one of the
//!   command's inputs, or an output folder holding one, is refused, naming both.
//! - **Interruptions leave nothing behind.** Staging paths are registered while they live
//!   and locked by their process: a signal handler removes them with
//!   [`abandon_all`], and those of a process that died are removed (and said so) by the
//!   next run into the same place.

mod file;
mod folder;
mod staging;

use std::path::{Path, PathBuf};

pub use file::write_file;
pub use folder::Staged;
pub use staging::abandon_all;

use crate::error::Error;

/// The most bytes a command writes without `--allow-large` (1 GB): a run estimated above
/// it is refused before any work, saying the estimate.
pub const MAX_BYTES: u64 = 1_000_000_000;

/// `n` bytes in decimal units, as a size is said to the user (`2.2 GB`, `5.4 kB`).
pub fn size_text(n: u64) -> String {
    let n = n as f64;
    match n {
        n if n >= 1e9 => format!("{:.1} GB", n / 1e9),
        n if n >= 1e6 => format!("{:.1} MB", n / 1e6),
        n if n >= 1e3 => format!("{:.1} kB", n / 1e3),
        n => format!("{n} bytes"),
    }
}

/// The file that marks a folder as an output of rspm's: it lists the folder's files.
pub const MARKER: &str = ".rspm-output.json";

/// The files and folders a command reads, which no output may overwrite or replace.
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    paths: Vec<PathBuf>,
}

impl Inputs {
    /// No inputs.
    pub fn none() -> Self {
        Self::default()
    }

    /// The inputs `paths` (paths that do not exist are ignored when checking).
    pub fn of<P: AsRef<Path>>(paths: impl IntoIterator<Item = P>) -> Self {
        Self {
            paths: paths
                .into_iter()
                .map(|p| p.as_ref().to_path_buf())
                .collect(),
        }
    }

    /// These inputs and `path`.
    #[must_use]
    pub fn and(mut self, path: impl AsRef<Path>) -> Self {
        self.paths.push(path.as_ref().to_path_buf());
        self
    }

    /// Refuses an output folder `target` (named `out`) that is or holds an input.
    fn outside_folder(&self, target: &Path, out: &Path) -> Result<(), Error> {
        for input in &self.paths {
            if let Ok(resolved) = std::fs::canonicalize(input)
                && resolved.starts_with(target)
            {
                return Err(Error::OutputIsInput {
                    output: out.to_path_buf(),
                    input: input.clone(),
                    how: if resolved == target { "is" } else { "holds" },
                });
            }
        }
        Ok(())
    }

    /// Refuses an output file `target` (named `out`) that is an input.
    fn not_file(&self, target: &Path, out: &Path) -> Result<(), Error> {
        let Ok(output) = std::fs::metadata(target) else {
            return Ok(());
        };
        for input in &self.paths {
            if let Ok(read) = std::fs::metadata(input)
                && same_file(&read, &output)
            {
                return Err(Error::OutputIsInput {
                    output: out.to_path_buf(),
                    input: input.clone(),
                    how: "is",
                });
            }
        }
        Ok(())
    }
}

#[cfg(unix)]
fn same_file(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt as _;
    (a.dev(), a.ino()) == (b.dev(), b.ino())
}

#[cfg(not(unix))]
fn same_file(a: &std::fs::Metadata, b: &std::fs::Metadata) -> bool {
    a.len() == b.len() && a.modified().ok() == b.modified().ok() && a.is_file() && b.is_file()
}

/// Swaps the folders `a` and `b`: atomically on Linux (`renameat2` with
/// `RENAME_EXCHANGE`), by two renames where the file system lacks it (NFS, some FUSE file
/// systems), `b` put back if the second fails.
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::ffi::OsStrExt as _;
        let c = |p: &Path| {
            std::ffi::CString::new(p.as_os_str().as_bytes())
                .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))
        };
        let (ca, cb) = (c(a)?, c(b)?);
        // SAFETY: both are valid NUL-terminated paths that outlive the call.
        let done = unsafe {
            libc::renameat2(
                libc::AT_FDCWD,
                ca.as_ptr(),
                libc::AT_FDCWD,
                cb.as_ptr(),
                libc::RENAME_EXCHANGE,
            )
        };
        if done == 0 {
            return Ok(());
        }
        let e = std::io::Error::last_os_error();
        if !matches!(e.raw_os_error(), Some(libc::ENOSYS | libc::EINVAL)) {
            return Err(e);
        }
    }
    let mut aside = a.as_os_str().to_owned();
    aside.push(".aside");
    let aside = PathBuf::from(aside);
    std::fs::rename(b, &aside)?;
    if let Err(e) = std::fs::rename(a, b) {
        let _ = std::fs::rename(&aside, b);
        return Err(e);
    }
    std::fs::rename(&aside, a)
}

/// A note to the user on standard error; a failing standard error is no reason to fail.
fn announce(text: &str) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "note: {text}");
}

/// The first few of `names`, and how many there are.
fn some_names(names: &[String]) -> String {
    const SHOWN: usize = 3;
    let shown: Vec<&str> = names.iter().take(SHOWN).map(String::as_str).collect();
    match names.len() {
        n if n <= SHOWN => shown.join(", "),
        n => format!("{}, … ({n} entries)", shown.join(", ")),
    }
}
