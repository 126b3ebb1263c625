//! The one error type of the crate.

use std::path::PathBuf;

/// Everything that can go wrong while building or using a chain.
///
/// Each variant names what was being read (file, preset or field) and why it
/// was rejected, so that a command-line front end can print it as one line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read from disk.
    #[error("{path}: cannot read file: {source}")]
    Io {
        /// The file that was being read.
        path: PathBuf,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// A file is not something that can be read as input (not a regular file, too large, not
    /// UTF-8).
    #[error("{path}: {reason}")]
    Input {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A URDF document could not be parsed, or does not describe the requested chain.
    #[error("{origin}: {reason}")]
    Urdf {
        /// The file name (or `<string>` for an in-memory document).
        origin: String,
        /// What is wrong, naming the link or joint concerned.
        reason: String,
    },
    /// A robot preset (TOML) could not be parsed or holds an invalid value.
    #[error("{origin}: {reason}")]
    Preset {
        /// The preset name or file name.
        origin: String,
        /// What is wrong, with the line and field where known.
        reason: String,
    },
    /// No preset of that name exists.
    #[error("unknown robot '{name}'; known robots: {known}")]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// Comma-separated list of the known names.
        known: String,
    },
    /// A chain was built from inconsistent parts.
    #[error("invalid chain: {0}")]
    InvalidChain(String),
    /// A joint vector does not have one value per joint.
    #[error("expected {expected} joint values, got {got}")]
    JointCount {
        /// Degrees of freedom of the chain.
        expected: usize,
        /// Length of the vector given.
        got: usize,
    },
    /// A numeric input is out of its admissible range or not finite.
    #[error("{field}: {reason}")]
    InvalidValue {
        /// The quantity concerned (for example `height`).
        field: String,
        /// Why it was rejected.
        reason: String,
    },
    /// Joint torques were asked of a chain that has no link inertials.
    #[error("robot '{robot}' has no link inertials (each link's mass, centre of mass and inertia), which joint torques need")]
    MissingInertials {
        /// The chain's name.
        robot: String,
    },
    /// The chain does not have the structure a closed-form solver needs.
    #[error("closed-form IK not applicable: {0}")]
    NotApplicable(String),
}

/// Result alias used throughout the crate.
pub type Result<T> = std::result::Result<T, Error>;
