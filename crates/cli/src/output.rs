//! Standard output that never panics, and small formatting helpers shared by the commands.
//!
//! The crate's `println!`/`print!`/`eprintln!` (defined in `main.rs`) go through
//! [`write_stdout`] and [`write_stderr`]: a reader that went away (a broken pipe, `| head`) ends
//! the run quietly with exit code 141, the code a shell reports for SIGPIPE; any other failure
//! to write standard output (a full disk) is an error naming the stream, exit code 1. Either
//! way, temporary files of the run are removed first.

use crate::error::{CliError, CliResult, EXIT_FAILURE};
use kinematics::nalgebra::{Dim, Matrix, RawStorage};
use std::io::Write;

/// Exit code after a broken pipe on standard output (128 + SIGPIPE, as a shell reports it).
pub(crate) const EXIT_BROKEN_PIPE: u8 = 141;

/// Writes formatted text to standard output, or ends the run as described in the module docs.
pub(crate) fn write_stdout(args: std::fmt::Arguments<'_>) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args) {
        stdout_failed(&e);
    }
}

/// Writes formatted text to standard error; a closed or full standard error is ignored (there
/// is nowhere left to report it).
pub(crate) fn write_stderr(args: std::fmt::Arguments<'_>) {
    let _ = std::io::stderr().lock().write_fmt(args);
}

/// Flushes standard output at the end of a run.
pub(crate) fn flush_stdout() {
    if let Err(e) = std::io::stdout().lock().flush() {
        stdout_failed(&e);
    }
}

/// Ends the process after a failed write to standard output.
fn stdout_failed(e: &std::io::Error) -> ! {
    crate::files::abandon_all();
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(EXIT_BROKEN_PIPE.into());
    }
    write_stderr(format_args!("error: standard output: {e}\n"));
    std::process::exit(EXIT_FAILURE.into());
}

/// A matrix as a list of rows (for JSON).
pub(crate) fn matrix_rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    m: &Matrix<f64, R, C, S>,
) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
        .collect()
}

/// Prints rows of numbers, aligned, with `decimals` decimals.
pub(crate) fn print_matrix(rows: &[Vec<f64>], decimals: usize) {
    for row in rows {
        let cells: Vec<String> = row
            .iter()
            .map(|v| format!("{:>w$.d$}", clean(*v), w = decimals + 4, d = decimals))
            .collect();
        println!("  [{}]", cells.join(" "));
    }
}

/// Joins numbers with commas at `decimals` decimals.
pub(crate) fn join(values: &[f64], decimals: usize) -> String {
    values
        .iter()
        .map(|v| format!("{:.d$}", clean(*v), d = decimals))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Turns −0.0 into 0.0 for display.
fn clean(v: f64) -> f64 {
    if v == 0.0 {
        0.0
    } else {
        v
    }
}

/// `value` as pretty JSON, refused if any number in it is NaN or infinite (JSON cannot say
/// so, and a silent `null` would be a wrong answer); `what` names the output in the error.
pub(crate) fn to_json<T: serde::Serialize>(value: &T, what: &str) -> CliResult<String> {
    viewer::finite::check(value).map_err(|path| {
        CliError::failure(format!(
            "{what}: the result has a non-finite number ({path}); nothing written"
        ))
    })?;
    serde_json::to_string_pretty(value)
        .map_err(|e| CliError::failure(format!("{what}: cannot serialise the result: {e}")))
}

/// `value` as one line of compact JSON (a `.jsonl` row), checked as [`to_json`].
pub(crate) fn to_json_line<T: serde::Serialize>(value: &T, what: &str) -> CliResult<String> {
    viewer::finite::check(value).map_err(|path| {
        CliError::failure(format!(
            "{what}: a row has a non-finite number ({path}); nothing written"
        ))
    })?;
    serde_json::to_string(value)
        .map_err(|e| CliError::failure(format!("{what}: cannot serialise a row: {e}")))
}

/// Prints `value` as pretty JSON on stdout (every command's `--json`), checked as [`to_json`].
pub(crate) fn print_json<T: serde::Serialize>(value: &T) -> CliResult<()> {
    let text = to_json(value, "--json")?;
    println!("{text}");
    Ok(())
}
