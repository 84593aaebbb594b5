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
    /// A folder stands where a file must go.
    #[error("cannot write {}: a folder of that name is in the way", path.display())]
    FolderInTheWay {
        /// The file's path.
        path: PathBuf,
    },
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
