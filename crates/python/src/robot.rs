//! `rehab_layout.Robot`: a kinematic chain (preset or URDF) with its forward and inverse
//! kinematics, manipulability measures and dynamics.

use crate::arrays::{array1, flat_rows, matrix, pose, pose_array, pose_entries, vector};
use crate::errors::{field_error, value_error, NoSolution};
use kinematics::dynamics::{Wrench, GRAVITY};
use kinematics::ik::{self, ur::UrSolver, IkOptions};
use kinematics::{preset, urdf, Chain, Vector3};
use manipulability::{Convention, EllipsoidPair};
use numpy::ndarray::{Array2, Array3};
use numpy::{AllowTypeChange, IntoPyArray, PyArray2, PyArray3, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use std::path::PathBuf;

/// The most configurations `fk_many` takes in one call: 16 × 10⁶ poses, 2 GiB of output.
const MAX_BATCH: usize = 16_000_000;

/// A robot arm: a serial chain from its base to its tool, SI units and radians.
#[pyclass(module = "rehab_layout", frozen)]
pub struct Robot {
    pub(crate) chain: Chain,
}

impl Robot {
    fn q(&self, q: &PyArrayLike1<'_, f64, AllowTypeChange>, field: &str) -> PyResult<Vec<f64>> {
        vector(q, field, self.chain.dof())
    }
}

#[pymethods]
impl Robot {
    /// The embedded preset called `name` (see `rehab_layout.presets()`).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        let chain = preset::load(name).map_err(value_error)?;
        Ok(Self { chain })
    }

    /// The chain of a URDF file from `base_link` to `tip_link`, with its inertials; with
    /// `geometry`, also its links' collision shapes (meshes read from the paths the URDF
    /// gives, for the collision-checked maps).
    #[staticmethod]
    #[pyo3(signature = (path, base_link, tip_link, geometry=false))]
    fn from_urdf(path: PathBuf, base_link: &str, tip_link: &str, geometry: bool) -> PyResult<Self> {
        let chain = if geometry {
            urdf::load_file_with_geometry(&path, base_link, tip_link)
        } else {
            urdf::load_file(&path, base_link, tip_link)
        }
        .map_err(value_error)?;
        Ok(Self { chain })
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> &str {
        self.chain.name()
    }

    /// The number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// The joint names, base to tool.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain.joints().iter().map(|j| j.name.clone()).collect()
    }

    /// Each joint's limits (rad or m), shape (n, 2); ±inf for a joint without limits.
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let j = self.chain.joints();
        Array2::from_shape_fn((j.len(), 2), |(i, k)| match (j[i].limits, k) {
            (Some(l), 0) => l.lower,
            (Some(l), _) => l.upper,
            (None, 0) => f64::NEG_INFINITY,
            (None, _) => f64::INFINITY,
        })
        .into_pyarray(py)
    }

    /// Each joint's largest torque (N·m; N for a prismatic joint), shape (n,).
    #[getter]
    fn torque_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        Ok(array1(py, self.chain.torque_limits().map_err(value_error)?))
    }

    /// The tool pose at `q` in the world frame, a (4, 4) homogeneous matrix.
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(&q, "q")?;
        let p = self.chain.fk(&q).map_err(value_error)?;
        Ok(pose_array(py, &p))
    }

    /// The tool poses of N configurations (rows of `Q`, shape (N, n)), shape (N, 4, 4);
    /// computed in parallel with the GIL released; at most [`MAX_BATCH`] rows.
    fn fk_many<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike2<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let dof = self.chain.dof();
        let q = flat_rows(&q, "Q", dof)?;
        // A chain has at least one joint.
        let n = q.len() / dof;
        if n > MAX_BATCH {
            return Err(field_error(
                "Q",
                format!("{n} configurations, at most {MAX_BATCH} per call"),
            ));
        }
        let chain = &self.chain;
        let input: &[f64] = &q;
        let out = py.detach(|| -> kinematics::Result<Vec<f64>> {
            // Blocks of poses per task: large enough to amortise rayon's scheduling, small
            // enough to balance two to hundreds of cores.
            const BLOCK: usize = 1024;
            let mut out = vec![0.0; 16 * n];
            out.par_chunks_mut(16 * BLOCK)
                .zip(input.par_chunks(dof * BLOCK))
                .try_for_each(|(poses, qs)| {
                    for (slot, qi) in poses.chunks_exact_mut(16).zip(qs.chunks_exact(dof)) {
                        slot.copy_from_slice(&pose_entries(&chain.fk(qi)?));
                    }
                    Ok(())
                })?;
            Ok(out)
        });
        let out = out.map_err(value_error)?;
        let a = Array3::from_shape_vec((n, 4, 4), out).expect("16 entries per pose");
        Ok(a.into_pyarray(py))
    }

    /// The world-frame geometric Jacobian at `q`, shape (6, n): linear velocity rows first.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(&q, "q")?;
        let j = self.chain.jacobian(&q).map_err(value_error)?;
        Ok(matrix(py, &j))
    }

    /// Numerical inverse kinematics of the (4, 4) target `T` from `seed` (zeros clamped into
    /// the limits by default), within the joint limits. Returns the joint values; raises
    /// `NoSolution` with the residuals when the solver's tolerances are not met.
    #[pyo3(signature = (target, seed=None, position_only=false))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        target: PyArrayLike2<'py, f64, AllowTypeChange>,
        seed: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
        position_only: bool,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let target = pose(&target, "target")?;
        let seed = match seed {
            Some(s) => self.q(&s, "seed")?,
            None => {
                let mut z = vec![0.0; self.chain.dof()];
                self.chain.clamp_to_limits(&mut z);
                z
            }
        };
        let options = if position_only {
            IkOptions::position_only()
        } else {
            IkOptions::default()
        };
        let chain = &self.chain;
        let s = py
            .detach(|| ik::solve(chain, &target, &seed, &options))
            .map_err(value_error)?;
        if !s.converged {
            return Err(NoSolution::new_err(format!(
                "no solution for {}: best position error {:.3e} m, orientation error {:.3e} rad after {} iterations",
                chain.name(),
                s.position_error,
                s.orientation_error,
                s.iterations
            )));
        }
        Ok(array1(py, s.q))
    }

    /// Every closed-form solution of a UR-family arm for the (4, 4) target `T`: a dict with
    /// `q` (k, 6), `branch` (k names such as "left/up/noflip"), `wrist_singular` and
    /// `within_limits` (k booleans each), `shoulder_singular`; raises `NoSolution` (with the
    /// reason) when there is none, `ValueError` for an arm that is not of the UR family.
    fn ik_all<'py>(
        &self,
        py: Python<'py>,
        target: PyArrayLike2<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let target = pose(&target, "target")?;
        let solver = UrSolver::new(&self.chain).map_err(value_error)?;
        let res = solver.solve(&target);
        if res.solutions.is_empty() {
            let why = res
                .unreachable
                .map_or("no solution".to_string(), |u| format!("{u:?}"));
            return Err(NoSolution::new_err(format!(
                "no closed-form solution for {}: {why}",
                self.chain.name()
            )));
        }
        let k = res.solutions.len();
        let q = Array2::from_shape_fn((k, 6), |(i, j)| res.solutions[i].q[j]);
        let d = PyDict::new(py);
        d.set_item("q", q.into_pyarray(py))?;
        let branch: Vec<String> = res.solutions.iter().map(|s| s.branch.to_string()).collect();
        d.set_item("branch", branch)?;
        let singular: Vec<bool> = res.solutions.iter().map(|s| s.wrist_singular).collect();
        d.set_item("wrist_singular", singular)?;
        let within: Vec<bool> = res
            .solutions
            .iter()
            .map(|s| self.chain.within_limits(&s.q, 1e-9))
            .collect();
        d.set_item("within_limits", within)?;
        d.set_item("shoulder_singular", res.shoulder_singular)?;
        Ok(d)
    }

    /// Yoshikawa's manipulability `w = √det(J Jᵀ)` of the full 6 × n Jacobian at `q`.
    fn yoshikawa(&self, q: PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<f64> {
        let q = self.q(&q, "q")?;
        let j = self.chain.jacobian(&q).map_err(value_error)?;
        Ok(manipulability::yoshikawa(&j))
    }

    /// The inverse condition number `σ_min / σ_max` of the 6 × n Jacobian at `q`, in [0, 1].
    fn inverse_condition(&self, q: PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<f64> {
        let q = self.q(&q, "q")?;
        let j = self.chain.jacobian(&q).map_err(value_error)?;
        Ok(manipulability::inverse_condition_number(&j))
    }

    /// The translational velocity and force ellipsoids at `q`: a dict
    /// `{"velocity": {"axes": (3, 3), "semi_axes": (3,)}, "force": {...}}`, the rows of `axes`
    /// the unit axis directions (world frame), largest semi-axis first. `convention` is
    /// "thesis" (the source thesis's naming) or "textbook" (Yoshikawa's).
    #[pyo3(signature = (q, convention="thesis"))]
    fn ellipsoids<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
        convention: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let q = self.q(&q, "q")?;
        let convention: Convention = convention.parse().map_err(|_| {
            field_error(
                "convention",
                format!("{convention:?} is not one of thesis, textbook"),
            )
        })?;
        let j = self.chain.jacobian(&q).map_err(value_error)?;
        let pair = EllipsoidPair::from_jacobian(&j, convention);
        let d = PyDict::new(py);
        for (name, e) in [("velocity", pair.velocity), ("force", pair.force)] {
            let one = PyDict::new(py);
            let axes = Array2::from_shape_fn((3, 3), |(i, k)| e.axes[i][k]);
            one.set_item("axes", axes.into_pyarray(py))?;
            one.set_item("semi_axes", array1(py, e.semi_axes.to_vec()))?;
            d.set_item(name, one)?;
        }
        Ok(d)
    }

    /// The joint torques `τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + Jᵀ f` (recursive Newton–Euler),
    /// `force` the force `f` (N) the tool applies to its surroundings, world axes;
    /// `gravity` in m/s² (default 9.81 along −z).
    #[pyo3(signature = (q, qd, qdd, gravity=None, force=None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
        qd: PyArrayLike1<'py, f64, AllowTypeChange>,
        qdd: PyArrayLike1<'py, f64, AllowTypeChange>,
        gravity: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
        force: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let (q, qd, qdd) = (self.q(&q, "q")?, self.q(&qd, "qd")?, self.q(&qdd, "qdd")?);
        let gravity = vector3(gravity, "gravity", GRAVITY)?;
        let wrench = Wrench::force(vector3(force, "force", Vector3::zeros())?);
        let tau = self
            .chain
            .inverse_dynamics(&q, &qd, &qdd, &gravity, &wrench)
            .map_err(value_error)?;
        Ok(array1(py, tau))
    }

    /// The gravity torques `g(q)` (N·m): what each joint applies to hold the arm still.
    #[pyo3(signature = (q, gravity=None))]
    fn gravity_torques<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
        gravity: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let q = self.q(&q, "q")?;
        let gravity = vector3(gravity, "gravity", GRAVITY)?;
        let tau = self
            .chain
            .gravity_torques(&q, &gravity)
            .map_err(value_error)?;
        Ok(array1(py, tau))
    }

    /// The joint-space mass matrix `M(q)` (composite rigid bodies), shape (n, n).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.q(&q, "q")?;
        let m = self.chain.mass_matrix(&q).map_err(value_error)?;
        Ok(matrix(py, &m))
    }

    fn __repr__(&self) -> String {
        format!("Robot({:?}, dof={})", self.chain.name(), self.chain.dof())
    }
}

/// An optional 3-vector argument, `default` when absent.
fn vector3(
    v: Option<PyArrayLike1<'_, f64, AllowTypeChange>>,
    field: &str,
    default: Vector3,
) -> PyResult<Vector3> {
    match v {
        None => Ok(default),
        Some(v) => {
            let v = vector(&v, field, 3)?;
            Ok(Vector3::new(v[0], v[1], v[2]))
        }
    }
}

/// The names of the embedded robot presets.
#[pyfunction]
pub(crate) fn presets() -> Vec<&'static str> {
    preset::names()
}
