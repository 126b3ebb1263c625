//! The one error type of the crate.

/// What can go wrong configuring, simulating, logging or reading a session.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration value is out of range; names the field.
    #[error("{field}: {reason}")]
    InvalidConfig {
        /// The field (with the file where known).
        field: String,
        /// Why it was rejected.
        reason: String,
    },
    /// A log or CSV file is not what it should be.
    #[error("{origin}: {reason}")]
    BadInput {
        /// The file.
        origin: String,
        /// What is wrong.
        reason: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP layer failed.
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, Error>;
