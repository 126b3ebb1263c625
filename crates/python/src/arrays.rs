//! numpy in and out: vectors, matrices and poses, with their lengths and finiteness checked
//! before the libraries see them.

use crate::errors::field_error;
use kinematics::Pose;
use numpy::ndarray::{Array1, Array2};
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, ToPyArray};
use pyo3::prelude::*;

/// A 1-D input as a vector of `len` finite numbers.
pub(crate) fn vector(
    x: &PyArrayLike1<'_, f64, AllowTypeChange>,
    field: &str,
    len: usize,
) -> PyResult<Vec<f64>> {
    let v: Vec<f64> = x.as_array().iter().copied().collect();
    if v.len() != len {
        return Err(field_error(
            field,
            format!("{} values, expected {len}", v.len()),
        ));
    }
    finite(field, &v)?;
    Ok(v)
}

/// A 2-D input `cols` wide as its entries row after row, every entry finite: borrowed from
/// the array when it is C-contiguous `float64`, copied otherwise.
pub(crate) fn flat_rows<'a>(
    x: &'a PyArrayLike2<'_, f64, AllowTypeChange>,
    field: &str,
    cols: usize,
) -> PyResult<std::borrow::Cow<'a, [f64]>> {
    let a = x.as_array();
    if a.ncols() != cols {
        return Err(field_error(
            field,
            format!("shape {:?}, expected (N, {cols})", a.shape()),
        ));
    }
    let flat = match a.to_slice() {
        Some(s) => std::borrow::Cow::Borrowed(s),
        None => std::borrow::Cow::Owned(a.iter().copied().collect()),
    };
    finite(field, &flat)?;
    Ok(flat)
}

/// A 2-D input `cols` wide as an (N, cols) array, every entry finite ([`flat_rows`]).
pub(crate) fn rows(
    x: &PyArrayLike2<'_, f64, AllowTypeChange>,
    field: &str,
    cols: usize,
) -> PyResult<Array2<f64>> {
    let n = x.as_array().nrows();
    let flat = flat_rows(x, field, cols)?.into_owned();
    Ok(Array2::from_shape_vec((n, cols), flat).expect("N · cols entries"))
}

/// Refuses NaN and infinities, naming the first.
pub(crate) fn finite(field: &str, v: &[f64]) -> PyResult<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(field_error(field, format!("entry {i} is {}", v[i]))),
        None => Ok(()),
    }
}

/// A 4 × 4 homogeneous transform as a pose: the last row `0 0 0 1`, the rotation proper
/// (checked by [`kinematics::pose_from_rows`]).
pub(crate) fn pose(t: &PyArrayLike2<'_, f64, AllowTypeChange>, field: &str) -> PyResult<Pose> {
    let a = t.as_array();
    if a.shape() != [4, 4] {
        return Err(field_error(
            field,
            format!("shape {:?}, expected (4, 4)", a.shape()),
        ));
    }
    let v: Vec<f64> = a.iter().copied().collect();
    finite(field, &v)?;
    let last = [a[[3, 0]], a[[3, 1]], a[[3, 2]], a[[3, 3]]];
    if last
        .iter()
        .zip([0.0, 0.0, 0.0, 1.0])
        .any(|(x, y)| (x - y).abs() > 1e-9)
    {
        return Err(field_error(field, "the last row must be 0 0 0 1"));
    }
    let r = |i: usize| [a[[i, 0]], a[[i, 1]], a[[i, 2]]];
    kinematics::pose_from_rows([a[[0, 3]], a[[1, 3]], a[[2, 3]]], [r(0), r(1), r(2)])
        .map_err(|e| field_error(field, e))
}

/// A pose as its 4 × 4 homogeneous matrix, row-major.
#[inline]
pub(crate) fn pose_entries(p: &Pose) -> [f64; 16] {
    let r = p.rotation.matrix();
    let t = &p.translation.vector;
    [
        r[(0, 0)],
        r[(0, 1)],
        r[(0, 2)],
        t.x,
        r[(1, 0)],
        r[(1, 1)],
        r[(1, 2)],
        t.y,
        r[(2, 0)],
        r[(2, 1)],
        r[(2, 2)],
        t.z,
        0.0,
        0.0,
        0.0,
        1.0,
    ]
}

/// A pose as a (4, 4) array.
pub(crate) fn pose_array<'py>(py: Python<'py>, p: &Pose) -> Bound<'py, PyArray2<f64>> {
    let a = Array2::from_shape_vec((4, 4), pose_entries(p).to_vec()).expect("16 entries");
    a.to_pyarray(py)
}

/// An nalgebra matrix as a (rows, cols) array.
pub(crate) fn matrix<'py, R, C, S>(
    py: Python<'py>,
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>>
where
    R: nalgebra::Dim,
    C: nalgebra::Dim,
    S: nalgebra::RawStorage<f64, R, C>,
{
    let (r, c) = m.shape();
    Array2::from_shape_fn((r, c), |(i, j)| m[(i, j)]).to_pyarray(py)
}

/// A vector as a 1-D array.
pub(crate) fn array1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    Array1::from_vec(v).to_pyarray(py)
}
