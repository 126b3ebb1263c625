//! `rehab_layout.workspace_map` (a manipulability map of a robot's workspace) and
//! `rehab_layout.place` (the best placement of an exercise trajectory in it), with the CLI's
//! `map` and `place` options in SI units and radians.

use crate::arrays::{rows, vector};
use crate::errors::{field_error, value_error, NoSolution};
use crate::robot::Robot;
use kinematics::{Chain, Rotation3};
use numpy::ndarray::{Array1, Array2};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLike1, PyArrayLike2};
use optimiser::collision::Collisions;
use optimiser::workspace::placement::{self, PlacementSearch, SliceChoice, Trajectory};
use optimiser::workspace::scan::{reach_box, scan_orientations};
use optimiser::workspace::{
    map_obstacles, paper_flange_rotation, MapGeometry, MapIndex, MapSpec, Redundancy,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The chain of a `robot` argument: a `Robot` or a preset name (the Panda when absent, as
/// the CLI's `map` and `place`).
fn chain_of(robot: Option<&Bound<'_, PyAny>>) -> PyResult<Chain> {
    let Some(robot) = robot else {
        return kinematics::preset::load("panda").map_err(value_error);
    };
    if let Ok(r) = robot.cast::<Robot>() {
        return Ok(r.get().chain.clone());
    }
    let name: String = robot
        .extract()
        .map_err(|_| field_error("robot", "expected a Robot or a preset name"))?;
    kinematics::preset::load(&name).map_err(value_error)
}

/// The map options shared by `workspace_map` and `place`.
struct MapOptions {
    rotation: Rotation3,
    index: MapIndex,
    redundancy: Redundancy,
}

impl MapOptions {
    fn parse(
        rotation: Option<PyArrayLike2<'_, f64, AllowTypeChange>>,
        index: &str,
        direction: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
        redundancy: &str,
    ) -> PyResult<Self> {
        let rotation = match rotation {
            None => paper_flange_rotation(),
            Some(r) => {
                let a = rows(&r, "rotation", 3)?;
                if a.nrows() != 3 {
                    return Err(field_error("rotation", "expected a (3, 3) rotation matrix"));
                }
                let r = |i: usize| [a[[i, 0]], a[[i, 1]], a[[i, 2]]];
                kinematics::pose_from_rows([0.0; 3], [r(0), r(1), r(2)])
                    .map_err(|e| field_error("rotation", e))?
                    .rotation
            }
        };
        let direction = match direction {
            Some(d) => {
                let d = vector(&d, "direction", 3)?;
                Some([d[0], d[1], d[2]])
            }
            None => None,
        };
        let index = match (index, direction) {
            ("torque-capacity", d) => MapIndex::TorqueCapacity(d),
            ("force-capacity", d) => {
                MapIndex::from_name(index, d.unwrap_or([0.0, 0.0, -1.0])).map_err(value_error)?
            }
            (_, Some(_)) => {
                return Err(field_error(
                    "direction",
                    format!("only with index force-capacity or torque-capacity ({index:?} has no direction)"),
                ))
            }
            (_, None) => MapIndex::from_name(index, [0.0, 0.0, -1.0]).map_err(value_error)?,
        };
        let redundancy = redundancy.parse().map_err(|_| {
            field_error(
                "redundancy",
                format!("{redundancy:?} is not one of seed, maximise"),
            )
        })?;
        Ok(Self {
            rotation,
            index,
            redundancy,
        })
    }

    fn spec(&self, b: [f64; 6], step: f64) -> MapSpec {
        MapSpec {
            x: (b[0], b[1]),
            y: (b[2], b[3]),
            z: (b[4], b[5]),
            step,
            rotation: self.rotation,
            index: self.index,
            redundancy: self.redundancy,
        }
    }
}

/// The mounting surface (unless `mount` is false) as the map's obstacle.
fn obstacles(chain: &Chain, mount: bool) -> PyResult<(Option<Collisions>, MapGeometry)> {
    map_obstacles(chain, &[], 0.0, mount, "").map_err(value_error)
}

/// A map of `index` over the box `bounds` = (xmin, xmax, ymin, ymax, zmin, zmax) (m, the
/// robot's base frame; default around its reach) at `step`, the flange held at `rotation`
/// (default CAD&A 2023's): a dict with `points` (N, 3), `index` (N,, NaN where unreachable),
/// `reachable` (N,), `joints` (N, n, NaN where unreachable), the grid axes `x`, `y`, `z`
/// and the map's `geometry`.
#[pyfunction]
#[pyo3(signature = (robot=None, bounds=None, step=0.05, rotation=None, index="yoshikawa", direction=None, redundancy="seed", mount=true))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn workspace_map<'py>(
    py: Python<'py>,
    robot: Option<&Bound<'py, PyAny>>,
    bounds: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    step: f64,
    rotation: Option<PyArrayLike2<'py, f64, AllowTypeChange>>,
    index: &str,
    direction: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    redundancy: &str,
    mount: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let chain = chain_of(robot)?;
    let b = match bounds {
        Some(b) => {
            let v = vector(&b, "bounds", 6)?;
            [v[0], v[1], v[2], v[3], v[4], v[5]]
        }
        None => reach_box(&chain),
    };
    if !(step.is_finite() && step > 0.0) {
        return Err(field_error("step", "must be a positive number"));
    }
    let options = MapOptions::parse(rotation, index, direction, redundancy)?;
    let spec = options.spec(b, step);
    let (collisions, geometry) = obstacles(&chain, mount)?;
    let scan = py
        .detach(|| scan_orientations(&chain, &spec, None, collisions.as_ref()))
        .map_err(value_error)?;
    let map = scan.map;
    let (n, dof) = (map.points.len(), chain.dof());
    let d = PyDict::new(py);
    let points = Array2::from_shape_fn((n, 3), |(i, k)| map.points[i].position[k]);
    d.set_item("points", points.into_pyarray(py))?;
    let index = Array1::from_shape_fn(n, |i| map.points[i].index.unwrap_or(f64::NAN));
    d.set_item("index", index.into_pyarray(py))?;
    let reachable = Array1::from_shape_fn(n, |i| map.points[i].index.is_some());
    d.set_item("reachable", reachable.into_pyarray(py))?;
    let joints = Array2::from_shape_fn((n, dof), |(i, k)| {
        map.points[i].q.as_ref().map_or(f64::NAN, |q| q[k])
    });
    d.set_item("joints", joints.into_pyarray(py))?;
    d.set_item("x", Array1::from_vec(map.xs.clone()).into_pyarray(py))?;
    d.set_item("y", Array1::from_vec(map.ys.clone()).into_pyarray(py))?;
    d.set_item("z", Array1::from_vec(map.zs.clone()).into_pyarray(py))?;
    d.set_item("robot", chain.name())?;
    d.set_item("index_name", spec.index.name())?;
    d.set_item("geometry", crate::dicts::json_dict(py, &geometry)?)?;
    Ok(d)
}

/// The best placement of an exercise trajectory in the robot's workspace (CAD&A 2023): the
/// abduction `arc` = (radius m, start rad, end rad) in `samples` points, or `waypoints`
/// (N, 2) in the trajectory's plane (m); `slice` as the CLI's `--slice` ("auto", "z=0.3", …);
/// `search` = (a_half, b_half, beta_half… as `--search`: six values) or around the reach;
/// `force` (N) holds every sample to the torque limits. Returns the study's dict (`best`,
/// `worst`, `search` with the (a, b) map at the best β, `best_path`) and `slice`, and raises
/// `NoSolution` when no placement has a continuous joint path through every sample.
#[pyfunction]
#[pyo3(signature = (robot=None, arc=None, waypoints=None, samples=19, slice="auto", search=None, rotation=None, index="yoshikawa", direction=None, redundancy="seed", mount=true, force=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn place<'py>(
    py: Python<'py>,
    robot: Option<&Bound<'py, PyAny>>,
    arc: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    waypoints: Option<PyArrayLike2<'py, f64, AllowTypeChange>>,
    samples: usize,
    slice: &str,
    search: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    rotation: Option<PyArrayLike2<'py, f64, AllowTypeChange>>,
    index: &str,
    direction: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    redundancy: &str,
    mount: bool,
    force: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let chain = chain_of(robot)?;
    let traj = match (arc, waypoints) {
        (Some(a), None) => {
            let a = vector(&a, "arc", 3)?;
            Trajectory::arc(a[0], a[1], a[2], samples).map_err(value_error)?
        }
        (None, Some(w)) => {
            let w = rows(&w, "waypoints", 2)?;
            let text: String = w
                .rows()
                .into_iter()
                .map(|r| format!("{:e},{:e}\n", r[0], r[1]))
                .collect();
            Trajectory::from_csv(&text, "waypoints").map_err(value_error)?
        }
        _ => {
            return Err(field_error(
                "arc",
                "give arc=(r, start, end) or waypoints=(N, 2)",
            ))
        }
    };
    let options = MapOptions::parse(rotation, index, direction, redundancy)?;
    let (collisions, geometry) = obstacles(&chain, mount)?;
    let choice: SliceChoice = slice.parse().map_err(value_error)?;
    let min_z = if geometry.mount {
        0.0
    } else {
        f64::NEG_INFINITY
    };
    let spec = options.spec(reach_box(&chain), 0.05);
    let s = match search {
        Some(v) => {
            let v = vector(&v, "search", 6)?;
            PlacementSearch::from_values([v[0], v[1], v[2], v[3], v[4], v[5]])
                .map_err(value_error)?
        }
        None => PlacementSearch::around(&chain),
    };
    let scoring = placement::PathScoring {
        rotation: options.rotation,
        index: options.index,
        redundancy: options.redundancy,
        obstacles: collisions.as_ref(),
        force_n: force,
    };
    let (plane, study) = py
        .detach(|| -> optimiser::Result<_> {
            let plane = choice.resolve(&chain, &spec, collisions.as_ref(), min_z)?;
            let study = placement::study(&chain, &scoring, &traj, &plane, &s)?;
            Ok((plane, study))
        })
        .map_err(value_error)?;
    let study = study.ok_or_else(|| {
        NoSolution::new_err(
            "no feasible placement: no placement has a continuous joint path through every sample",
        )
    })?;
    let d = crate::dicts::json_dict(py, &study)?.cast_into::<PyDict>()?;
    d.set_item("slice", crate::dicts::json_dict(py, &plane)?)?;
    d.set_item("robot", chain.name())?;
    d.set_item("index_name", options.index.name())?;
    d.set_item("geometry", crate::dicts::json_dict(py, &geometry)?)?;
    let r = &study.search;
    let (na, nb) = (r.a_values.len(), r.b_values.len());
    if r.best_beta_map.len() == na * nb {
        let m = Array2::from_shape_fn((na, nb), |(i, j)| {
            r.best_beta_map[i * nb + j].unwrap_or(f64::NAN)
        });
        d.set_item("best_beta_map", m.into_pyarray(py))?;
    }
    Ok(d)
}
