//! The one error type of the crate.

/// What can go wrong while writing what a viewer shows.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The MCAP layer failed (an I/O error of the file underneath, most often).
    #[error("MCAP: {0}")]
    Mcap(#[from] ::mcap::McapError),
    /// A message holds a NaN or an infinity where a number must be finite (nothing is
    /// written).
    #[error("{topic}: a non-finite number at {path}")]
    NonFinite {
        /// The message's topic.
        topic: String,
        /// The field, by its path in the message (`transforms[2].translation.x`).
        path: String,
    },
    /// A message could not be serialised.
    #[error("{topic}: cannot be written: {reason}")]
    Serialise {
        /// The message's topic.
        topic: String,
        /// serde_json's reason.
        reason: String,
    },
    /// A writer option is out of its range.
    #[error("{option}: {reason}")]
    InvalidOption {
        /// The option.
        option: &'static str,
        /// Why it was refused.
        reason: String,
    },
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, Error>;
