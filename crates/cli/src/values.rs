//! Parsing of comma-separated numbers as users type them (`--base -0.2,1.1,0`).

use crate::error::{CliError, CliResult};

/// Parses `"a,b,c"` into finite numbers; `option` names the flag in errors.
pub(crate) fn numbers(option: &str, text: &str) -> CliResult<Vec<f64>> {
    text.split(',')
        .enumerate()
        .map(|(i, s)| {
            let s = s.trim();
            let v: f64 = s.parse().map_err(|_| {
                CliError::input(format!("{option}: value {} ('{s}') is not a number", i + 1))
            })?;
            if !v.is_finite() {
                return Err(CliError::input(format!(
                    "{option}: value {} ('{s}') is not a finite number",
                    i + 1
                )));
            }
            Ok(v)
        })
        .collect()
}

/// Parses exactly `n` numbers.
pub(crate) fn exactly<const N: usize>(option: &str, text: &str) -> CliResult<[f64; N]> {
    let v = numbers(option, text)?;
    v.as_slice().try_into().map_err(|_| {
        CliError::input(format!(
            "{option}: expected {N} comma-separated values, got {}",
            v.len()
        ))
    })
}

/// Parses a library enum by its documented name (the name it has in scenario and
/// configuration files, from its serde derive); the error lists the names it knows.
pub(crate) fn named<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, String> {
    use serde::de::IntoDeserializer;
    T::deserialize(text.into_deserializer()).map_err(|e: serde::de::value::Error| e.to_string())
}
