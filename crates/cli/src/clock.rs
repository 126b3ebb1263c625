//! The wall clock, read once where a log or scene needs a start time and none was given.

use crate::error::{CliError, CliResult};

/// Now, whole seconds since the Unix epoch, in nanoseconds.
pub(crate) fn now_ns() -> CliResult<u64> {
    let d = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_err(|e| CliError::failure(format!("clock: {e}")))?;
    Ok(d.as_secs() * 1_000_000_000)
}
