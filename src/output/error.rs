//! Errors of the output layer: reading and writing the files of a results directory.

use std::path::PathBuf;

/// Errors of reading and writing results files.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Reading or writing a file failed.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The cause (in the message, not a separate `source()`, so that a report of the
        /// error chain says it once).
        cause: std::io::Error,
    },
    /// Parquet encoding or decoding failed.
    #[error("{}: {cause}", path.display())]
    Parquet {
        /// The file.
        path: PathBuf,
        /// The cause (in the message, not a separate `source()`, so that a report of the
        /// error chain says it once).
        cause: parquet::errors::ParquetError,
    },
    /// Building or reading an Arrow record batch failed.
    #[error("{}: {cause}", path.display())]
    Arrow {
        /// The file.
        path: PathBuf,
        /// The cause (in the message, not a separate `source()`, so that a report of the
        /// error chain says it once).
        cause: arrow_schema::ArrowError,
    },
    /// A results directory or file is not what was expected.
    #[error("{}: {message}", path.display())]
    Dataset {
        /// The directory or file.
        path: PathBuf,
        /// What is wrong and what to do.
        message: String,
    },
}

/// Result with the output layer's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), cause: source }
    }

    /// A Parquet error on `path`.
    pub fn parquet(path: impl Into<PathBuf>, source: parquet::errors::ParquetError) -> Self {
        Error::Parquet { path: path.into(), cause: source }
    }

    /// An Arrow error on `path`.
    pub fn arrow(path: impl Into<PathBuf>, source: arrow_schema::ArrowError) -> Self {
        Error::Arrow { path: path.into(), cause: source }
    }

    /// `path` is not a results directory or file as expected: `message` says why.
    pub fn dataset(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Dataset { path: path.into(), message: message.into() }
    }
}

/// The output layer's error builders (`io`, `parquet`, `arrow`, `dataset`) on an error
/// type of a higher layer that wraps [`Error`] (`From<output::Error>`), so that its code
/// writes `Error::io(path, e)` in its own type.
macro_rules! output_error_builders {
    ($t:ty) => {
        impl $t {
            /// An I/O error on `path`.
            pub fn io(path: impl Into<std::path::PathBuf>, source: std::io::Error) -> Self {
                $crate::output::Error::io(path, source).into()
            }

            /// A Parquet error on `path`.
            pub fn parquet(
                path: impl Into<std::path::PathBuf>,
                source: parquet::errors::ParquetError,
            ) -> Self {
                $crate::output::Error::parquet(path, source).into()
            }

            /// An Arrow error on `path`.
            pub fn arrow(path: impl Into<std::path::PathBuf>, source: arrow_schema::ArrowError) -> Self {
                $crate::output::Error::arrow(path, source).into()
            }

            /// `path` is not a results directory or file as expected: `message` says why.
            pub fn dataset(path: impl Into<std::path::PathBuf>, message: impl Into<String>) -> Self {
                $crate::output::Error::dataset(path, message).into()
            }
        }
    };
}
pub(crate) use output_error_builders;
