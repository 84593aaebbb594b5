//! What can go wrong in a study: every failure names the file, shard, row or run it
//! concerns; [`Context`] adds what was being done, as the messages read "doing X: cause".

use std::path::PathBuf;

use rsp_experiment::scenario::ScenarioError;

use crate::replay::ReplayError;
use crate::sweep::SweepError;

/// A study's failure.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Of the experiment layer: an output folder, a run that could not start.
    #[error(transparent)]
    Experiment(#[from] rsp_experiment::Error),
    /// A file that could not be read or written: `context` names it.
    #[error("{context}")]
    Io {
        /// What was being done, naming the path.
        context: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A Parquet file that could not be written or read: `context` names it.
    #[error("{context}")]
    Parquet {
        /// What was being done, naming the path.
        context: String,
        /// The Parquet library's error.
        #[source]
        source: parquet::errors::ParquetError,
    },
    /// The Parquet library refused a rows file's schema or data.
    #[error(transparent)]
    Rows(#[from] parquet::errors::ParquetError),
    /// A figure that could not be drawn.
    #[error("cannot draw {}: {message}", path.display())]
    Figure {
        /// The figure's file.
        path: PathBuf,
        /// The plotting library's message.
        message: String,
    },
    /// A sweep file that does not validate.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// A scenario file that does not validate.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A run that cannot be replayed.
    #[error(transparent)]
    Replay(#[from] ReplayError),
    /// A file that is not the JSON it must be.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// A file that could not be read as text.
    #[error(transparent)]
    Text(#[from] rsp_model::bounded_read::TextError),
    /// A scenario that could not be written as TOML.
    #[error(transparent)]
    Toml(#[from] toml::ser::Error),
    /// The worker threads could not be started.
    #[error(transparent)]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// A count or index out of its type's range (a negative one read from a file).
    #[error(transparent)]
    Integer(#[from] std::num::TryFromIntError),
    /// Data that is not what it must be (a shard, a row, a manifest, a study's runs): the
    /// message says what and where.
    #[error("{0}")]
    Invalid(String),
    /// `context` failed because of `source`.
    #[error("{context}")]
    Context {
        /// What was being done.
        context: String,
        /// Why it failed.
        #[source]
        source: Box<Error>,
    },
}

/// Adds what was being done to a failure, as [`Error::Io`], [`Error::Parquet`] or
/// [`Error::Context`].
pub trait Context<T> {
    /// The failure, with `context`.
    fn context(self, context: impl Into<String>) -> Result<T, Error>;
    /// The failure, with the context `f` makes (only on failure).
    fn with_context(self, f: impl FnOnce() -> String) -> Result<T, Error>;
}

impl<T> Context<T> for Result<T, std::io::Error> {
    fn context(self, context: impl Into<String>) -> Result<T, Error> {
        self.map_err(|source| Error::Io {
            context: context.into(),
            source,
        })
    }

    fn with_context(self, f: impl FnOnce() -> String) -> Result<T, Error> {
        self.map_err(|source| Error::Io {
            context: f(),
            source,
        })
    }
}

impl<T> Context<T> for Result<T, parquet::errors::ParquetError> {
    fn context(self, context: impl Into<String>) -> Result<T, Error> {
        self.map_err(|source| Error::Parquet {
            context: context.into(),
            source,
        })
    }

    fn with_context(self, f: impl FnOnce() -> String) -> Result<T, Error> {
        self.map_err(|source| Error::Parquet {
            context: f(),
            source,
        })
    }
}

/// [`Context`] for the errors that become an [`Error`] of their own.
macro_rules! context_through_error {
    ($($source:ty),* $(,)?) => {$(
        impl<T> Context<T> for Result<T, $source> {
            fn context(self, context: impl Into<String>) -> Result<T, Error> {
                self.map_err(|e| Error::Context {
                    context: context.into(),
                    source: Box::new(e.into()),
                })
            }

            fn with_context(self, f: impl FnOnce() -> String) -> Result<T, Error> {
                self.map_err(|e| Error::Context {
                    context: f(),
                    source: Box::new(e.into()),
                })
            }
        }
    )*};
}

context_through_error!(
    Error,
    rsp_experiment::Error,
    SweepError,
    ScenarioError,
    serde_json::Error,
    rsp_model::bounded_read::TextError,
    toml::ser::Error,
    std::num::TryFromIntError,
);
