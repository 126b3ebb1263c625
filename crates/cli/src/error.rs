//! The command-line error: one line on stderr and an exit code.
//!
//! Exit codes: 0 success; 1 the run could not finish for a reason outside the input (a full
//! disk, an unwritable folder, no solution where one was asked for); 2 bad input (an option, a
//! file or a field, named in the message); 130 interrupted (SIGINT, SIGTERM, SIGHUP); 141 the
//! reader of standard output went away (a broken pipe: the run ends quietly).

use std::fmt;

/// An error the user can act on: bad input (exit code 2) or a failure of the run (exit code 1).
#[derive(Debug)]
pub(crate) struct CliError {
    /// One line, naming the file, option or field and the reason.
    pub message: String,
    /// Process exit code.
    pub code: u8,
}

/// Exit code of bad input.
pub(crate) const EXIT_INPUT: u8 = 2;
/// Exit code of a run that failed for a reason outside its input.
pub(crate) const EXIT_FAILURE: u8 = 1;

impl CliError {
    /// Bad input from the user: exit code 2.
    pub(crate) fn input(message: impl Into<String>) -> Self {
        Self {
            message: one_line(message.into()),
            code: EXIT_INPUT,
        }
    }

    /// A failure that is not the input's fault (I/O, no solution): exit code 1.
    pub(crate) fn failure(message: impl Into<String>) -> Self {
        Self {
            message: one_line(message.into()),
            code: EXIT_FAILURE,
        }
    }
}

/// Folds a multi-line message into one line (`; ` between the lines).
fn one_line(message: String) -> String {
    if !message.contains('\n') {
        return message;
    }
    message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<kinematics::Error> for CliError {
    /// Every kinematics error reaching the CLI comes from the user's input (files, names, values).
    fn from(e: kinematics::Error) -> Self {
        Self::input(e.to_string())
    }
}

impl From<optimiser::Error> for CliError {
    /// Optimiser errors name the scenario field or the input at fault.
    fn from(e: optimiser::Error) -> Self {
        Self::input(e.to_string())
    }
}

impl From<exercise::Error> for CliError {
    /// I/O errors are failures of the run; everything else is bad input.
    fn from(e: exercise::Error) -> Self {
        match e {
            exercise::Error::Io { .. } => Self::failure(e.to_string()),
            other => Self::input(other.to_string()),
        }
    }
}

/// An optimiser error whose field is a command-line flag (`step` → `--step`).
pub(crate) fn as_flag(e: optimiser::Error) -> CliError {
    match e {
        optimiser::Error::InvalidInput { field, reason } => {
            CliError::input(format!("--{field}: {reason}"))
        }
        other => other.into(),
    }
}

/// Result alias of the CLI.
pub(crate) type CliResult<T> = Result<T, CliError>;
