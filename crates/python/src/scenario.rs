//! The scenario a Python call runs: a scenario file or the embedded thesis scenario, with the
//! call's keyword arguments applied by [`Scenario::with_overrides`] (the names of the file's
//! keys, plus `robot` and `height` as the CLI's flags).

use crate::errors::{field_error, value_error};
use optimiser::layout::Scenario;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The scenario at `path` (the embedded thesis scenario when `None`) with `overrides`.
pub(crate) fn load(
    path: Option<PathBuf>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<Scenario> {
    let scenario = match path {
        Some(p) => Scenario::from_file(&p).map_err(value_error)?,
        None => Scenario::thesis(),
    };
    let Some(overrides) = overrides else {
        return Ok(scenario);
    };
    let mut changes = Vec::with_capacity(overrides.len());
    for (key, value) in overrides.iter() {
        let key: String = key.extract()?;
        let value = if value.is_none() {
            None
        } else {
            Some(toml_value(&key, &value)?)
        };
        changes.push((key, value));
    }
    scenario.with_overrides(&changes).map_err(value_error)
}

/// A Python value (numbers, strings, lists, dicts, numpy arrays and scalars) as the TOML
/// value the scenario file would hold.
fn toml_value(key: &str, value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    // numpy arrays and scalars become plain Python lists and numbers first.
    let plain = if value.hasattr("tolist")? {
        value.call_method0("tolist")?
    } else {
        value.clone()
    };
    if let Ok(p) = plain.extract::<PathBuf>() {
        if !plain.is_instance_of::<pyo3::types::PyString>() {
            return Ok(toml::Value::String(p.display().to_string()));
        }
    }
    pythonize::depythonize::<toml::Value>(&plain)
        .map_err(|e| field_error(key, format!("not a scenario value: {e}")))
}
