//! `rehab_layout.Station` (one station's layout index at any base) and
//! `rehab_layout.optimise` (the layout search).

use crate::arrays::flat_rows;
use crate::errors::value_error;
use kinematics::Vector3;
use numpy::ndarray::{Array1, Array2};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLike1, PyArrayLike2};
use optimiser::layout::summary::LayoutSummary;
use optimiser::layout::{self, PlaneResult};
use optimiser::station::report::StationReport;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use std::path::PathBuf;

/// The most bases `index_many` takes in one call.
const MAX_BASES: usize = 10_000_000;

/// A station: the patient, the robot and the checks of a scenario, ready to score bases.
#[pyclass(module = "rehab_layout", frozen)]
pub struct Station {
    station: optimiser::station::Station,
    postures_given: bool,
}

#[pymethods]
impl Station {
    /// The station of `scenario` (a scenario file; the embedded thesis scenario when `None`)
    /// with `overrides`: the scenario file's keys by name (`robot`, `height`, `arm_lengths`,
    /// `side`, `ik_policy`, `human_ik`, `convention`, `collision`, `torque`, …).
    #[new]
    #[pyo3(signature = (scenario=None, **overrides))]
    fn new(scenario: Option<PathBuf>, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let scenario = crate::scenario::load(scenario, overrides)?;
        let station = scenario.station().map_err(value_error)?;
        Ok(Self {
            station,
            postures_given: scenario.station.human_q.is_some(),
        })
    }

    /// The layout index at robot base `base` (m, patient frame): the dict of
    /// `rehab-layout index --json` (`velocity`, `force`, and every pose).
    fn index<'py>(
        &self,
        py: Python<'py>,
        base: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let b = crate::arrays::vector(&base, "base", 3)?;
        let base = Vector3::new(b[0], b[1], b[2]);
        let station = &self.station;
        let eval = py.detach(|| station.evaluate(&base)).map_err(value_error)?;
        let report = StationReport::new(station, &eval, &base, self.postures_given);
        crate::dicts::json_dict(py, &report)
    }

    /// The layout index at N bases (rows of `bases`, shape (N, 3)), in parallel with the GIL
    /// released: a dict of arrays `velocity`, `force` (N,) and, when the station checks
    /// collisions or torques, `feasible_poses` and `infeasible_poses` (N,).
    fn index_many<'py>(
        &self,
        py: Python<'py>,
        bases: PyArrayLike2<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let bases = flat_rows(&bases, "bases", 3)?;
        let n = bases.len() / 3;
        if n > MAX_BASES {
            return Err(crate::errors::field_error(
                "bases",
                format!("{n} bases, at most {MAX_BASES} per call"),
            ));
        }
        let (station, bases): (_, &[f64]) = (&self.station, &bases);
        let cells = py
            .detach(|| {
                bases
                    .par_chunks_exact(3)
                    .map(|b| station.cell(&Vector3::new(b[0], b[1], b[2]), false))
                    .collect::<optimiser::Result<Vec<_>>>()
            })
            .map_err(value_error)?;
        let d = PyDict::new(py);
        let column = |f: &dyn Fn(usize) -> f64| Array1::from_shape_fn(cells.len(), f);
        d.set_item(
            "velocity",
            column(&|i| cells[i].0.velocity).into_pyarray(py),
        )?;
        d.set_item("force", column(&|i| cells[i].0.force).into_pyarray(py))?;
        if cells.iter().any(|c| c.1.is_some()) {
            let count = |f: &dyn Fn(&optimiser::station::CellClearance) -> usize| {
                Array1::from_shape_fn(cells.len(), |i| count_of(cells[i].1.as_ref().map_or(0, f)))
            };
            d.set_item(
                "feasible_poses",
                count(&|c| c.feasible_poses).into_pyarray(py),
            )?;
            d.set_item(
                "infeasible_poses",
                count(&|c| c.infeasible_poses).into_pyarray(py),
            )?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("Station(robot={:?})", self.station.robot().name())
    }
}

/// The layout search of `scenario` (a scenario file; the embedded thesis scenario when
/// `None`) with `overrides`: the dict of `rehab-layout optimise --json`, each plane with its
/// grid as arrays under `"map"` (`x` (nx,), `y` (ny,), `velocity`, `force`, `excluded` and,
/// with checks, `feasible_poses`, all (nx, ny)).
#[pyfunction]
#[pyo3(signature = (scenario=None, **overrides))]
pub(crate) fn optimise<'py>(
    py: Python<'py>,
    scenario: Option<PathBuf>,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let start = std::time::Instant::now();
    let scenario = crate::scenario::load(scenario, overrides)?;
    let (summary, results) = py
        .detach(|| -> optimiser::Result<_> {
            let setup = scenario.layout_setup()?;
            let problem = scenario.layout_problem(&setup);
            let results = layout::optimise(&problem)?;
            let elapsed = start.elapsed().as_secs_f64();
            let summary = LayoutSummary::new(&scenario, &problem, &results, elapsed)?;
            Ok((summary, results))
        })
        .map_err(value_error)?;
    let out = crate::dicts::json_dict(py, &summary)?;
    let planes = out.get_item("planes")?.cast_into::<PyList>()?;
    for (plane, result) in planes.iter().zip(&results) {
        plane.set_item("map", plane_map(py, result)?)?;
    }
    Ok(out)
}

/// One plane's grid as (nx, ny) arrays, cell `[ix, iy]` at `(x[ix], y[iy])`.
fn plane_map<'py>(py: Python<'py>, result: &PlaneResult) -> PyResult<Bound<'py, PyDict>> {
    let m = &result.map;
    let (nx, ny) = (m.xs.len(), m.ys.len());
    let grid = |f: &dyn Fn(&optimiser::layout::grid::Cell) -> f64| {
        Array2::from_shape_fn((nx, ny), |(i, j)| f(&m.cells[i * ny + j]))
    };
    let d = PyDict::new(py);
    d.set_item("x", Array1::from_vec(m.xs.clone()).into_pyarray(py))?;
    d.set_item("y", Array1::from_vec(m.ys.clone()).into_pyarray(py))?;
    d.set_item("velocity", grid(&|c| c.scores.velocity).into_pyarray(py))?;
    d.set_item("force", grid(&|c| c.scores.force).into_pyarray(py))?;
    let excluded = Array2::from_shape_fn((nx, ny), |(i, j)| m.cells[i * ny + j].excluded);
    d.set_item("excluded", excluded.into_pyarray(py))?;
    if m.cells.iter().any(|c| c.clearance.is_some()) {
        let feasible = Array2::from_shape_fn((nx, ny), |(i, j)| {
            count_of(
                m.cells[i * ny + j]
                    .clearance
                    .map_or(0, |c| c.feasible_poses),
            )
        });
        d.set_item("feasible_poses", feasible.into_pyarray(py))?;
    }
    Ok(d)
}

/// A pose count as numpy's default integer.
fn count_of(n: usize) -> i64 {
    i64::try_from(n).unwrap_or(i64::MAX)
}
