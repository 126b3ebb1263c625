//! Placement of an exercise trajectory in a slice of the workspace (CAD&A 2023 §3, docs/models.md §8): the
//! trajectory is moved in the slice by `(a, b, β)` — a translation in the slice's plane and a
//! rotation about its normal — and scored by its worst point, `m_min`; the best placement gives
//! `m_opt = max m_min`.

use crate::numerics::nelder_mead::{self, NelderMeadOptions};
use crate::workspace::map::Axis;
use crate::{Error, Result};
use kinematics::Vector3;
use serde::Serialize;
use std::f64::consts::TAU;

pub use super::trajectory::{Trajectory, MAX_SAMPLES};

/// Most placements one search scores (β values × a values × b values).
pub const MAX_PLACEMENTS: usize = 2_000_000;
/// Most IK solves one search makes (placements × samples).
pub const MAX_SEARCH_POINTS: f64 = 1e8;

/// A plane of the workspace a trajectory is placed in: a point and two orthonormal in-plane
/// axes `u`, `v` (plane coordinates `(a, b)` are along them), normal `u × v`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SlicePlane {
    /// The plane's origin (m, robot base frame).
    pub origin: [f64; 3],
    /// First in-plane axis (unit).
    pub u: [f64; 3],
    /// Second in-plane axis (unit).
    pub v: [f64; 3],
    /// The unit normal `u × v`.
    pub normal: [f64; 3],
}

impl SlicePlane {
    /// The slice `axis = value`: z slices use (x, y), x slices (y, z), y slices (x, z).
    ///
    /// # Examples
    /// ```
    /// use optimiser::workspace::{placement::SlicePlane, Axis};
    /// let p = SlicePlane::of_axis(Axis::Z, 0.4);
    /// assert_eq!(p.point(0.1, 0.2), kinematics::Vector3::new(0.1, 0.2, 0.4));
    /// ```
    pub fn of_axis(axis: Axis, value: f64) -> Self {
        let (origin, u, v) = match axis {
            Axis::Z => ([0.0, 0.0, value], Vector3::x(), Vector3::y()),
            Axis::X => ([value, 0.0, 0.0], Vector3::y(), Vector3::z()),
            Axis::Y => ([0.0, value, 0.0], Vector3::x(), Vector3::z()),
        };
        Self::from_axes(origin, u, v)
    }

    /// The plane through `point` with normal `normal` (any length but zero): `u` is the base's
    /// x axis projected into the plane (its y axis when the normal is along x), `v = n × u`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a zero or non-finite normal or a non-finite point.
    ///
    /// # Examples
    /// ```
    /// use optimiser::workspace::placement::SlicePlane;
    /// // A vertical plane through (0.4, 0, 0.3) facing the robot (normal along x).
    /// let p = SlicePlane::through([0.4, 0.0, 0.3], [1.0, 0.0, 0.0]).unwrap();
    /// assert_eq!(p.point(0.0, 0.0), kinematics::Vector3::new(0.4, 0.0, 0.3));
    /// assert!((p.point(0.1, 0.2).x - 0.4).abs() < 1e-15);
    /// assert!(SlicePlane::through([0.0; 3], [0.0; 3]).is_err());
    /// ```
    pub fn through(point: [f64; 3], normal: [f64; 3]) -> Result<Self> {
        let n = Vector3::from(normal);
        let finite = point.iter().chain(&normal).all(|v| v.is_finite());
        let Some(n) = n.try_normalize(1e-12).filter(|_| finite) else {
            return Err(Error::InvalidInput {
                field: "plane".into(),
                reason: format!(
                    "point {point:?}, normal {normal:?}: needs finite values and a non-zero normal"
                ),
            });
        };
        let reference = if n.x.abs() > 0.9 {
            Vector3::y()
        } else {
            Vector3::x()
        };
        let u = (reference - n * n.dot(&reference)).normalize();
        Ok(Self::from_axes(point, u, n.cross(&u)))
    }

    fn from_axes(origin: [f64; 3], u: Vector3, v: Vector3) -> Self {
        let n = u.cross(&v);
        Self {
            origin,
            u: [u.x, u.y, u.z],
            v: [v.x, v.y, v.z],
            normal: [n.x, n.y, n.z],
        }
    }

    /// The 3-D point of plane coordinates `(a, b)`: `origin + a·u + b·v`.
    pub fn point(&self, a: f64, b: f64) -> Vector3 {
        Vector3::from(self.origin) + self.direction(a, b)
    }

    /// The 3-D direction of a plane vector `(a, b)`: `a·u + b·v`.
    pub fn direction(&self, a: f64, b: f64) -> Vector3 {
        Vector3::from(self.u) * a + Vector3::from(self.v) * b
    }

    /// The plane coordinates of a 3-D point (projected onto the plane).
    pub fn coordinates(&self, p: &Vector3) -> (f64, f64) {
        let d = p - Vector3::from(self.origin);
        (d.dot(&Vector3::from(self.u)), d.dot(&Vector3::from(self.v)))
    }
}

/// Which slice a trajectory is placed in, as a user names it: `auto`, `z=0.4` (or `x=…`,
/// `y=…`), `plane=X,Y,Z,NX,NY,NZ` (the plane through a point with a normal).
///
/// # Examples
/// ```
/// use optimiser::workspace::{placement::SliceChoice, Axis};
/// assert_eq!("z=0.4".parse::<SliceChoice>().unwrap(), SliceChoice::Axis(Axis::Z, 0.4));
/// assert_eq!("auto".parse::<SliceChoice>().unwrap(), SliceChoice::Auto);
/// assert!("w=1".parse::<SliceChoice>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SliceChoice {
    /// The best z slice of a 5 cm map of the robot's reach, above the mounting surface when it
    /// is checked ([`SliceChoice::resolve`]).
    Auto,
    /// The slice `axis = value` (m).
    Axis(Axis, f64),
    /// The plane through a point with a normal ([`SlicePlane::through`]).
    Plane {
        /// A point of the plane (m).
        point: [f64; 3],
        /// Its normal (any length but zero).
        normal: [f64; 3],
    },
}

impl std::str::FromStr for SliceChoice {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        let bad = |reason: String| Error::InvalidInput {
            field: "slice".into(),
            reason,
        };
        let numbers = |field: &str, text: &str, n: usize| -> Result<Vec<f64>> {
            let at = |reason: String| Error::InvalidInput {
                field: field.into(),
                reason,
            };
            let v: Vec<f64> = text
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| at(format!("'{text}' holds a value that is not a number")))?;
            if v.len() != n {
                return Err(at(format!(
                    "expected {n} comma-separated values, got {}",
                    v.len()
                )));
            }
            if !v.iter().all(|x| x.is_finite()) {
                return Err(at(format!("'{text}' holds a value that is not finite")));
            }
            Ok(v)
        };
        if s == "auto" {
            return Ok(SliceChoice::Auto);
        }
        if let Some(plane) = s.strip_prefix("plane=") {
            let v = numbers("slice plane", plane, 6)?;
            return Ok(SliceChoice::Plane {
                point: [v[0], v[1], v[2]],
                normal: [v[3], v[4], v[5]],
            });
        }
        let (axis, value) = s.split_once('=').ok_or_else(|| {
            bad("expected z=VALUE, x=VALUE, y=VALUE, auto or plane=X,Y,Z,NX,NY,NZ".into())
        })?;
        let axis = match axis.trim() {
            "x" => Axis::X,
            "y" => Axis::Y,
            "z" => Axis::Z,
            other => return Err(bad(format!("unknown axis '{other}'"))),
        };
        Ok(SliceChoice::Axis(axis, numbers("slice", value, 1)?[0]))
    }
}

impl SliceChoice {
    /// The plane chosen. `Auto` maps the robot's reach ([`super::scan::reach_box`]) at 5 cm
    /// with `spec`'s orientation, index and redundancy, clearing `obstacles`, and takes the z
    /// slice of [`super::WorkspaceMap::best_slice_above`] (points at ≥ 50 % of the best, at or
    /// above `min_z`).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `slice` for a bad plane or a map with no reachable point
    /// above `min_z`; the map's errors.
    pub fn resolve(
        &self,
        chain: &kinematics::Chain,
        spec: &super::MapSpec,
        obstacles: Option<&crate::collision::Collisions>,
        min_z: f64,
    ) -> Result<SlicePlane> {
        match *self {
            SliceChoice::Axis(axis, value) => Ok(SlicePlane::of_axis(axis, value)),
            SliceChoice::Plane { point, normal } => {
                SlicePlane::through(point, normal).map_err(|e| Error::InvalidInput {
                    field: "slice".into(),
                    reason: e.to_string(),
                })
            }
            SliceChoice::Auto => {
                let b = super::scan::reach_box(chain);
                let spec = super::MapSpec {
                    x: (b[0], b[1]),
                    y: (b[2], b[3]),
                    z: (b[4], b[5]),
                    step: 0.05,
                    ..*spec
                };
                let map = super::build_map_with(chain, &spec, obstacles)?;
                let (_, z, _) = map.best_slice_above(Axis::Z, 0.5, min_z).ok_or_else(|| {
                    Error::InvalidInput {
                        field: "slice auto".into(),
                        reason: "no reachable point in the map".into(),
                    }
                })?;
                Ok(SlicePlane::of_axis(Axis::Z, z))
            }
        }
    }
}

/// A placement `(a, b, β)`: the trajectory rotated by β about the slice normal, then moved by
/// `(a, b)` in the plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Placement {
    /// First plane coordinate (m).
    pub a: f64,
    /// Second plane coordinate (m).
    pub b: f64,
    /// Rotation about the slice's normal (rad), in [0, 2π).
    pub beta: f64,
}

impl Placement {
    /// The placed samples and tangents in 3-D.
    pub fn apply(&self, traj: &Trajectory, plane: &SlicePlane) -> (Vec<Vector3>, Vec<Vector3>) {
        let (s, c) = self.beta.sin_cos();
        let rot = |p: [f64; 2]| [c * p[0] - s * p[1], s * p[0] + c * p[1]];
        let pts = traj.points.iter().map(|p| {
            let r = rot(*p);
            plane.point(self.a + r[0], self.b + r[1])
        });
        let tans = traj.tangents.iter().map(|t| {
            let r = rot(*t);
            plane.direction(r[0], r[1])
        });
        (pts.collect(), tans.collect())
    }
}

/// The search grid over placements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacementSearch {
    /// Range of `a` (m).
    pub a: (f64, f64),
    /// Range of `b` (m).
    pub b: (f64, f64),
    /// Step of `a` and `b` (m).
    pub step: f64,
    /// Step of β (rad), over [0, 2π).
    pub beta_step: f64,
    /// Refine the best grid placement with Nelder–Mead.
    pub refine: bool,
}

impl PlacementSearch {
    /// The default search for `chain`: `a` and `b` over ±¾ of its reach (at most 1.5 m) at
    /// 0.05 m, β every 15°, refined.
    pub fn around(chain: &kinematics::Chain) -> Self {
        let r = super::scan::reach_half_width(chain);
        Self {
            a: (-r, r),
            b: (-r, r),
            step: 0.05,
            beta_step: 15f64.to_radians(),
            refine: true,
        }
    }

    /// The search over `[amin, amax, bmin, bmax, step, beta_step_deg]`, refined.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `search` for steps that are not positive.
    pub fn from_values(v: [f64; 6]) -> Result<Self> {
        if !(v[4] > 0.0 && v[5] > 0.0) {
            return Err(Error::InvalidInput {
                field: "search".into(),
                reason: "steps must be positive".into(),
            });
        }
        Ok(Self {
            a: (v[0], v[1]),
            b: (v[2], v[3]),
            step: v[4],
            beta_step: v[5].to_radians(),
            refine: true,
        })
    }
}

/// A scored placement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ScoredPlacement {
    /// The placement.
    pub placement: Placement,
    /// Its worst-point index `m_min`.
    pub m_min: f64,
}

/// The search result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlacementResult {
    /// The best placement (`m_opt` = its `m_min`).
    pub best: ScoredPlacement,
    /// The lowest-scoring feasible grid placement, for contrast.
    pub worst: ScoredPlacement,
    /// Feasible grid placements.
    pub feasible: usize,
    /// Grid placements tried.
    pub tried: usize,
    /// The best grid placement's β (rad), the β of `best_beta_map`.
    pub best_beta: f64,
    /// `m_min` over the `(a, b)` grid for the best β (row-major in `a`, `None` = infeasible).
    pub best_beta_map: Vec<Option<f64>>,
    /// `a` values of that map.
    pub a_values: Vec<f64>,
    /// `b` values of that map.
    pub b_values: Vec<f64>,
}

/// Searches placements. `score(points, tangents)` returns `m_min` of a placed trajectory
/// (`None` when a sample is unreachable); it is called once per placement, in parallel.
/// The refinement stays inside the `a`/`b` box of the search.
///
/// # Returns
/// `Ok(None)` when no placement is feasible.
///
/// # Errors
/// [`Error::InvalidInput`] for a reversed or non-finite box, a step that is not positive, a β
/// step outside (0°, 360°], or more than [`MAX_PLACEMENTS`] placements or
/// [`MAX_SEARCH_POINTS`] IK solves — checked before anything is scored.
pub fn search<F>(
    traj: &Trajectory,
    plane: &SlicePlane,
    spec: &PlacementSearch,
    score: F,
) -> Result<Option<PlacementResult>>
where
    F: Fn(&[Vector3], &[Vector3]) -> Option<f64> + Sync,
{
    use rayon::prelude::*;
    let b = spec.beta_step;
    if !(b.is_finite() && b > 0.0 && b <= TAU) {
        return Err(Error::InvalidInput {
            field: "search beta step".into(),
            reason: format!("{:?}° must be in (0°, 360°]", b.to_degrees()),
        });
    }
    let nb = (TAU / spec.beta_step).round().max(1.0) as usize;
    let count = |field: &str, (lo, hi): (f64, f64)| {
        crate::numerics::steps::count((field, "search step"), lo, hi, spec.step, MAX_PLACEMENTS)
    };
    let (na, nbv) = (count("search a", spec.a)?, count("search b", spec.b)?);
    let placements = crate::numerics::steps::product("search", &[nb, na, nbv], MAX_PLACEMENTS)?;
    let solves = placements as f64 * traj.points.len() as f64;
    if solves > MAX_SEARCH_POINTS {
        return Err(Error::InvalidInput {
            field: "search".into(),
            reason: format!(
                "{placements} placements × {} samples = {solves:.3e} IK solves, more than {MAX_SEARCH_POINTS:.0e}",
                traj.points.len()
            ),
        });
    }
    let axis = |field: &str, (lo, hi): (f64, f64)| {
        crate::numerics::steps::axis((field, "search step"), lo, hi, spec.step, MAX_PLACEMENTS)
    };
    let (av, bv) = (axis("search a", spec.a)?, axis("search b", spec.b)?);
    let betas: Vec<f64> = (0..nb).map(|k| k as f64 * spec.beta_step).collect();
    let mut all: Vec<Placement> = Vec::with_capacity(betas.len() * av.len() * bv.len());
    for &beta in &betas {
        for &a in &av {
            for &b in &bv {
                all.push(Placement { a, b, beta });
            }
        }
    }
    let eval = |p: &Placement| {
        let (pts, tans) = p.apply(traj, plane);
        score(&pts, &tans)
    };
    let scores: Vec<Option<f64>> = all.par_iter().map(eval).collect();
    let feasible: Vec<(usize, f64)> = scores
        .iter()
        .enumerate()
        .filter_map(|(i, s)| s.map(|v| (i, v)))
        .collect();
    let Some(&(ib, mb)) = feasible
        .iter()
        .max_by(|x, y| x.1.total_cmp(&y.1).then(y.0.cmp(&x.0)))
    else {
        return Ok(None);
    };
    let Some(&(iw, mw)) = feasible
        .iter()
        .min_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)))
    else {
        return Ok(None);
    };
    let mut best = ScoredPlacement {
        placement: all[ib],
        m_min: mb,
    };
    if spec.refine {
        let cost = |x: &[f64]| {
            let inside = |v: f64, (lo, hi): (f64, f64)| v >= lo && v <= hi;
            if !(inside(x[0], spec.a) && inside(x[1], spec.b)) {
                return f64::INFINITY;
            }
            let p = Placement {
                a: x[0],
                b: x[1],
                beta: x[2],
            };
            eval(&p).map_or(f64::INFINITY, |m| -m)
        };
        let start = [best.placement.a, best.placement.b, best.placement.beta];
        let opts = NelderMeadOptions {
            x_tolerance: 1e-4,
            f_tolerance: 1e-6,
            ..NelderMeadOptions::default()
        };
        let r = nelder_mead::minimise(cost, &start, &opts);
        if r.f.is_finite() && -r.f > best.m_min {
            best = ScoredPlacement {
                placement: Placement {
                    a: r.x[0],
                    b: r.x[1],
                    beta: r.x[2].rem_euclid(TAU),
                },
                m_min: -r.f,
            };
        }
    }
    let kb = ib / (av.len() * bv.len());
    let best_beta_map = scores[kb * av.len() * bv.len()..(kb + 1) * av.len() * bv.len()].to_vec();
    Ok(Some(PlacementResult {
        best_beta: all[ib].beta,
        best,
        worst: ScoredPlacement {
            placement: all[iw],
            m_min: mw,
        },
        feasible: feasible.len(),
        tried: all.len(),
        best_beta_map,
        a_values: av,
        b_values: bv,
    }))
}

/// A scored placement with the trajectory's force capacity along it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvaluatedPlacement {
    /// The placement and its `m_min`.
    pub scored: ScoredPlacement,
    /// The smallest, over the trajectory's samples, of the largest force along the tangent
    /// that the robot can apply before a joint reaches its torque limit (N).
    pub force_capacity_n: f64,
    /// With [`PathScoring::force_n`]: the smallest torque margin along the trajectory, its
    /// weight and the force included ([`crate::workspace::path_torques`]).
    pub min_torque_margin: Option<f64>,
}

/// The whole placement study of one trajectory: the search, then the best and the worst
/// feasible placement with the force capacity along each, and the best one's joint path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlacementStudy {
    /// The search's result (grid, best, worst, the best β's map).
    pub search: PlacementResult,
    /// The best placement (`m_opt` = its `m_min`, after the climb along the path with
    /// `Maximise`) and its force capacity.
    pub best: EvaluatedPlacement,
    /// The worst feasible grid placement and its force capacity.
    pub worst: EvaluatedPlacement,
    /// The best placement's samples: position (m), index and configuration (rad).
    pub best_path: Vec<([f64; 3], crate::workspace::PathSample)>,
    /// With [`PathScoring::force_n`]: the joint torques along the best and the worst
    /// placement, sample by sample.
    pub torques: Option<[Vec<crate::workspace::SampleTorques>; 2]>,
}

/// How a placed trajectory is solved and scored.
#[derive(Debug, Clone, Copy)]
pub struct PathScoring<'a> {
    /// The flange's fixed rotation.
    pub rotation: kinematics::Rotation3,
    /// The index whose smallest value along the path is `m_min`.
    pub index: crate::workspace::MapIndex,
    /// `Seed`: the first continuous path found; `Maximise`: the best of the continuous paths,
    /// and the best placement's path climbed over the self-motion
    /// ([`crate::workspace::climb_path`]).
    pub redundancy: crate::workspace::Redundancy,
    /// Obstacles every configuration must clear (see
    /// [`crate::workspace::PointSolver::with_obstacles`]).
    pub obstacles: Option<&'a crate::collision::Collisions>,
    /// The exercise force along the trajectory (N, either sense): a placement at which any
    /// sample's joint torques — the robot's weight and this force — exceed a limit is
    /// infeasible (docs/loads.md). `None`: torques are not checked.
    pub force_n: Option<f64>,
}

/// Places `traj` in `plane` for `chain`: [`search`] scored by the worst point of a continuous
/// joint path ([`crate::workspace::path_indices`]: a placement is feasible when one continuous
/// path reaches every sample), then the force capacity along the best and the worst placement,
/// and the best one's joint path. Runs in rayon's current pool.
///
/// # Returns
/// `Ok(None)` when no placement is feasible.
///
/// # Errors
/// The search's errors ([`search`]); the kinematics' errors.
pub fn study(
    chain: &kinematics::Chain,
    scoring: &PathScoring<'_>,
    traj: &Trajectory,
    plane: &SlicePlane,
    spec: &PlacementSearch,
) -> Result<Option<PlacementStudy>> {
    use crate::workspace::{
        climb_path, path_force_capacity, path_indices, path_torques, PointSolver, Redundancy,
    };
    let solver = match scoring.obstacles {
        Some(o) => PointSolver::new(chain).with_obstacles(o),
        None => PointSolver::new(chain),
    };
    let (rotation, index) = (&scoring.rotation, &scoring.index);
    if let Some(f) = scoring.force_n {
        // Refused before the search: a chain without bodies, a bad force.
        path_torques(chain, &[], &[], f)?;
    }
    let path = |pts: &[Vector3]| path_indices(&solver, rotation, index, pts, scoring.redundancy);
    let torques = |samples: &[crate::workspace::PathSample], tans: &[Vector3]| match scoring.force_n
    {
        Some(f) => {
            let qs: Vec<Vec<f64>> = samples.iter().map(|(_, q)| q.clone()).collect();
            path_torques(chain, &qs, tans, f).map(Some)
        }
        None => Ok(None),
    };
    let score = |pts: &[Vector3], tans: &[Vector3]| -> Option<f64> {
        let samples = path(pts).ok()??;
        if let Some(along) = torques(&samples, tans).ok()? {
            if along.iter().any(|t| t.margin < 0.0) {
                return None;
            }
        }
        samples.iter().map(|(m, _)| *m).reduce(f64::min)
    };
    let Some(result) = search(traj, plane, spec, score)? else {
        return Ok(None);
    };
    type Evaluated = (
        EvaluatedPlacement,
        Vec<([f64; 3], crate::workspace::PathSample)>,
        Option<Vec<crate::workspace::SampleTorques>>,
    );
    let evaluate = |sp: &ScoredPlacement, climb: bool| -> Result<Evaluated> {
        let (pts, tans) = sp.placement.apply(traj, plane);
        let mut samples = path(&pts)?.unwrap_or_default();
        if climb && scoring.redundancy == Redundancy::Maximise {
            samples = climb_path(&solver, rotation, index, &pts, &samples)?;
        }
        let qs: Vec<Vec<f64>> = samples.iter().map(|(_, q)| q.clone()).collect();
        let m_min = samples
            .iter()
            .map(|(m, _)| *m)
            .reduce(f64::min)
            .unwrap_or(sp.m_min);
        let along = torques(&samples, &tans)?;
        let evaluated = EvaluatedPlacement {
            scored: ScoredPlacement {
                placement: sp.placement,
                m_min,
            },
            force_capacity_n: path_force_capacity(chain, &qs, &tans)?,
            min_torque_margin: along
                .as_ref()
                .map(|a| a.iter().map(|t| t.margin).fold(f64::INFINITY, f64::min)),
        };
        let positions = pts.iter().map(|p| [p.x, p.y, p.z]);
        Ok((evaluated, positions.zip(samples).collect(), along))
    };
    let (best, best_path, best_torques) = evaluate(&result.best, true)?;
    let (worst, _, worst_torques) = evaluate(&result.worst, false)?;
    Ok(Some(PlacementStudy {
        best,
        worst,
        best_path,
        torques: best_torques.zip(worst_torques).map(|(b, w)| [b, w]),
        search: result,
    }))
}

/// A placement's joint path as CSV: `sample,x,y,z,index,q1..qn` (m; joints in the data files'
/// units, degrees for revolute joints).
///
/// # Errors
/// [`Error::NonFinite`] naming the sample of a non-finite value.
pub fn path_csv(
    chain: &kinematics::Chain,
    path: &[([f64; 3], super::PathSample)],
) -> Result<String> {
    let mut csv = String::from("sample,x,y,z,index");
    for i in 1..=chain.dof() {
        csv.push_str(&format!(",q{i}"));
    }
    csv.push('\n');
    for (k, (p, (m, q))) in path.iter().enumerate() {
        let what = format!("best-path.csv sample {k}");
        let num = |v: f64| crate::numerics::csv::number(v, &what);
        let mut cells = vec![k.to_string()];
        for v in p.iter().chain([m]) {
            cells.push(num(*v)?);
        }
        for (j, v) in chain.joints().iter().zip(q) {
            cells.push(num(match j.kind {
                kinematics::JointKind::Revolute => v.to_degrees(),
                kinematics::JointKind::Prismatic => *v,
            })?);
        }
        csv.push_str(&cells.join(","));
        csv.push('\n');
    }
    Ok(csv)
}
