//! The worker pool of a command (`--threads`).

use crate::error::{CliError, CliResult};

/// Most worker threads a command starts (far above any core count this tool is run on).
pub(crate) const MAX_THREADS: usize = 256;

/// A rayon pool of `threads` workers (default: one per core); 1–[`MAX_THREADS`].
pub(crate) fn pool(threads: Option<usize>) -> CliResult<rayon::ThreadPool> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if !(1..=MAX_THREADS).contains(&n) {
            return Err(CliError::input(format!(
                "--threads: {n} is outside 1–{MAX_THREADS}"
            )));
        }
        b = b.num_threads(n);
    }
    b.build()
        .map_err(|e| CliError::failure(format!("--threads: cannot start the workers: {e}")))
}
