//! Library reports (serde) as Python dicts shaped exactly like the CLI's `--json`: through
//! JSON's data model, so fixed-size arrays become lists and non-finite numbers `None`.

use pyo3::prelude::*;
use serde::Serialize;

/// `value` as the Python object `json.loads` would make of its JSON.
pub(crate) fn json_dict<'py, T: Serialize>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(value).map_err(crate::errors::value_error)?;
    Ok(pythonize::pythonize(py, &v)?)
}
