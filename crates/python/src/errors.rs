//! Library errors as Python exceptions: `ValueError` with the library's own message for
//! every bad input, `NoSolution` for a pose the inverse kinematics cannot reach.

use pyo3::exceptions::{PyException, PyValueError};
use pyo3::PyErr;
use std::fmt::Display;

pyo3::create_exception!(
    rehab_layout,
    NoSolution,
    PyException,
    "No inverse-kinematics solution within the solver's tolerances; the message gives the residual."
);

/// `ValueError(message)`.
pub(crate) fn value_error(e: impl Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `ValueError("field: message")`.
pub(crate) fn field_error(field: &str, e: impl Display) -> PyErr {
    PyValueError::new_err(format!("{field}: {e}"))
}
