//! The one error type of the crate.

/// What can go wrong while building or evaluating a station, searching a layout or mapping a
/// workspace.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An error from the kinematics layer (presets, chains, IK inputs).
    #[error(transparent)]
    Kinematics(#[from] kinematics::Error),
    /// A user-supplied value is unusable; names the field and the reason.
    #[error("{field}: {reason}")]
    InvalidInput {
        /// The file, option or field concerned.
        field: String,
        /// Why it was rejected.
        reason: String,
    },
    /// A result holds a NaN or an infinity where a number must be finite (nothing is written).
    #[error("{what} is not finite")]
    NonFinite {
        /// The quantity, with the file or row where known.
        what: String,
    },
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, Error>;
