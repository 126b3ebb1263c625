//! CSV rows of numbers for the data files the crate writes (maps): finite numbers only, so a
//! file never carries a NaN that a reader would take for a value.

use crate::{Error, Result};

/// Appends `values` as one CSV row (comma-separated, newline-terminated) to `out`; `what`
/// names the file and row in the error.
///
/// # Errors
/// [`Error::NonFinite`] for a NaN or infinite value (nothing is appended).
///
/// # Examples
/// ```
/// let mut csv = String::new();
/// optimiser::numerics::csv::push_row(&mut csv, &[1.0, 0.5], "x").unwrap();
/// assert_eq!(csv, "1,0.5\n");
/// assert!(optimiser::numerics::csv::push_row(&mut csv, &[f64::NAN], "x").is_err());
/// ```
pub fn push_row(out: &mut String, values: &[f64], what: &str) -> Result<()> {
    let row: Vec<String> = values
        .iter()
        .map(|v| number(*v, what))
        .collect::<Result<_>>()?;
    out.push_str(&row.join(","));
    out.push('\n');
    Ok(())
}

/// One CSV cell: `v` written in full precision, or [`Error::NonFinite`] naming `what`.
pub fn number(v: f64, what: &str) -> Result<String> {
    if v.is_finite() {
        Ok(v.to_string())
    } else {
        Err(Error::NonFinite {
            what: format!("{what}: value {v}"),
        })
    }
}
