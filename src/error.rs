//! The crate's one error type. Every fallible public function returns [`Result`].

use std::path::PathBuf;

/// Everything that can go wrong in trajswarm. Variants carry named fields so that a message can
/// say which field, which file or which value was at fault.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A value given by the user (file, CLI flag, JSON line) is invalid.
    #[error("invalid {field}: {reason}")]
    Invalid {
        /// What was invalid: a field, flag, key or file.
        field: String,
        /// Why, with the value at fault.
        reason: String,
    },

    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },

    /// A file named by the user could not be read; `what` says which file it was meant to be
    /// (`"robot file"`, `"scenario file"`).
    #[error("cannot read the {what} {path}: {source}")]
    Read {
        /// Which file it was meant to be.
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },

    /// A file could not be parsed (TOML, JSON).
    #[error("{path}: {message}")]
    Parse {
        /// The file (or `"<stdin>"`, `"line N"`).
        path: String,
        /// The parser's message, with the line and column where it has them.
        message: String,
    },

    /// A pose has no inverse-kinematics solution.
    #[error("unreachable pose: {reason}")]
    Unreachable {
        /// Why no solution exists.
        reason: String,
    },

    /// The GPU backend failed or is unavailable.
    #[error("GPU backend: {reason}")]
    Gpu {
        /// What failed (no adapter, a device error, a buffer too large).
        reason: String,
    },
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Invalid {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// `Result` with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
