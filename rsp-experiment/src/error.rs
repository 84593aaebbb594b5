//! What can go wrong in the experiment layer beyond a scenario file's own problems
//! ([`crate::scenario::ScenarioError`]): a run that cannot start, and files and folders that
//! cannot be written.

use std::path::PathBuf;

use crate::run::RunError;

/// A failure of the experiment layer, with the file or run it concerns.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file or folder could not be created, written, moved or removed: `context` says
    /// which and how, `source` why.
    #[error("{context}")]
    Io {
        /// What was being done, naming the path.
        context: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// An output path that is not a plain relative path inside the output folder.
    #[error("refusing to write {}: output paths must stay inside {}", path.display(), out.display())]
    OutsideOutput {
        /// The path asked for.
        path: PathBuf,
        /// The output folder.
        out: PathBuf,
    },
    /// A file stands where the output folder must go.
    #[error("cannot write the output folder {}: a file of that name is in the way", path.display())]
    NotAFolder {
        /// The folder asked for.
        path: PathBuf,
    },
    /// An output folder's path that does not end in a name (`..`, `/`).
    #[error("{} does not name an output folder", path.display())]
    NotAFolderName {
        /// The path given.
        path: PathBuf,
    },
    /// An output folder that is not empty and was not written by rspm: never replaced,
    /// as it may hold anything.
    #[error(
        "{} is not empty and is not an output of rspm's (it holds {holds}): name a new or \
         empty folder, or remove it first",
        path.display()
    )]
    NotAnOutput {
        /// The folder.
        path: PathBuf,
        /// Some of what it holds.
        holds: String,
    },
    /// An output folder that a rename cannot replace (the current folder, a mount point).
    #[error("cannot replace the output folder {}: {why}", path.display())]
    NotReplaceable {
        /// The folder.
        path: PathBuf,
        /// Why not.
        why: &'static str,
    },
    /// An output file's path that cannot be a file.
    #[error("cannot write the file {}: {why}", path.display())]
    NotAFile {
        /// The path given.
        path: PathBuf,
        /// Why not.
        why: &'static str,
    },
    /// An output that would overwrite or replace one of the command's inputs.
    #[error(
        "refusing to write {}: it {how} {}, which this command reads",
        output.display(),
        input.display()
    )]
    OutputIsInput {
        /// The output path.
        output: PathBuf,
        /// The input it is or holds.
        input: PathBuf,
        /// `is` or `holds`.
        how: &'static str,
    },
    /// The process is being stopped by a signal: no new output starts.
    #[error("interrupted")]
    Interrupted,
    /// A run could not start.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A thread running simulations panicked.
    #[error("a simulation thread panicked")]
    ThreadPanicked,
}

/// The [`Error::Io`] of an I/O error, with `context` naming what was being done.
pub fn io(context: impl FnOnce() -> String) -> impl FnOnce(std::io::Error) -> Error {
    move |source| Error::Io {
        context: context(),
        source,
    }
}

/// An error with its chain of causes, `: `-separated, as the command prints it: what the
/// front doors that hand a message on (the Python bindings, the C ABI) report.
pub fn chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}
