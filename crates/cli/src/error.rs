//! The command-line error: one line on stderr and an exit code.

use std::fmt;

/// An error the user can act on (bad input: exit code 2) or an internal failure (exit code 1).
#[derive(Debug)]
pub struct CliError {
    /// One line, naming the file, option or field and the reason.
    pub message: String,
    /// Process exit code.
    pub code: i32,
}

impl CliError {
    /// Bad input from the user: exit code 2.
    pub fn input(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            code: 2,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<kinematics::Error> for CliError {
    /// Every library error reaching the CLI comes from the user's input (files, names, values).
    fn from(e: kinematics::Error) -> Self {
        Self::input(e.to_string())
    }
}

/// Result alias of the CLI.
pub type CliResult<T> = Result<T, CliError>;
