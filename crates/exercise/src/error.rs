//! The one error type of the crate.

/// What can go wrong configuring, simulating, logging or reading a session.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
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
    /// A simulated or replayed state became NaN or infinite (an unstable configuration).
    #[error("{what} became non-finite at t = {t} s: the admittance loop is unstable; lower rate_hz's step, raise mass_kg or lower damping_n_s_per_m and k_max_n_per_m")]
    NonFinite {
        /// Simulation time (s).
        t: f64,
        /// What was not finite.
        what: String,
    },
    /// Writing the log failed (the MCAP layer, or a message that cannot be written).
    #[error(transparent)]
    Write(#[from] viewer::Error),
}

impl Error {
    /// The error of writing the file at `path`: an MCAP-layer failure becomes [`Error::Io`]
    /// naming the file and the operating system's reason; other errors are kept.
    pub fn at(self, path: &std::path::Path) -> Error {
        match self {
            Error::Write(viewer::Error::Mcap(mcap::McapError::Io(source))) => Error::Io {
                path: path.display().to_string(),
                source,
            },
            other => other,
        }
    }
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, Error>;
