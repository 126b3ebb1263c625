//! Manipulability maps of a robot's workspace for a fixed end-effector orientation (CAD&A 2023
//! §2, docs/models.md §8): IK at every point of a 3-D grid, the index there, slices of the map.

use crate::station::robot_ik::joint_distance2;
use crate::Result;
use kinematics::ik::{self, ur::UrSolver, IkOptions};
use kinematics::{wrap_angle, Chain, Matrix6xX, Pose, Rotation3, Translation3, Vector3};
use manipulability::{
    force_capacity, inverse_condition_number, yoshikawa, yoshikawa_translational,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

impl WorkspaceMap {
    /// The map as CSV, `x,y,z,index,reachable,q1..qn`: positions in metres, joint values in
    /// the data files' units (degrees for revolute joints of `chain`, metres for prismatic
    /// ones); an unreachable point has `index` and the joints empty and `reachable` false.
    ///
    /// # Errors
    /// [`crate::Error::NonFinite`] for a non-finite value.
    pub fn to_csv(&self, chain: &Chain) -> Result<String> {
        let mut csv = String::from("x,y,z,index,reachable");
        for i in 1..=chain.dof() {
            csv.push_str(&format!(",q{i}"));
        }
        csv.push('\n');
        for (k, p) in self.points.iter().enumerate() {
            let what = format!("map point {k}");
            let num = |v: f64| crate::numerics::csv::number(v, &what);
            let mut cells: Vec<String> =
                p.position.iter().map(|v| num(*v)).collect::<Result<_>>()?;
            match (&p.index, &p.q) {
                (Some(m), Some(q)) => {
                    cells.push(num(*m)?);
                    cells.push("true".into());
                    for (j, v) in chain.joints().iter().zip(q) {
                        cells.push(num(match j.kind {
                            kinematics::JointKind::Revolute => v.to_degrees(),
                            kinematics::JointKind::Prismatic => *v,
                        })?);
                    }
                }
                _ => {
                    cells.push(String::new());
                    cells.push("false".into());
                    cells.extend(std::iter::repeat_n(String::new(), chain.dof()));
                }
            }
            csv.push_str(&cells.join(","));
            csv.push('\n');
        }
        Ok(csv)
    }
}

/// Which index a map holds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MapIndex {
    /// `sqrt(det(J Jᵀ))` of the full 6 × n Jacobian (CAD&A 2023 eq. 1).
    Yoshikawa,
    /// `sqrt(det(Jp Jpᵀ))` of the translational block.
    Translational,
    /// `σ_min/σ_max` of J.
    InverseCondition,
    /// The largest force along the given direction before a joint reaches its torque limit (N).
    ForceCapacity([f64; 3]),
}

/// The names of the map indices, as [`MapIndex::name`] gives them.
pub const MAP_INDEX_NAMES: [&str; 4] = [
    "yoshikawa",
    "translational",
    "inverse-condition",
    "force-capacity",
];

impl MapIndex {
    /// The index called `name` (one of [`MAP_INDEX_NAMES`]); `direction` is the force's
    /// direction for `force-capacity` (ignored otherwise).
    ///
    /// # Errors
    /// [`crate::Error::InvalidInput`] naming `index` for an unknown name, or `direction` for a
    /// zero or non-finite direction of `force-capacity`.
    ///
    /// # Examples
    /// ```
    /// use optimiser::workspace::MapIndex;
    /// assert_eq!(MapIndex::from_name("yoshikawa", [0.0; 3]).unwrap(), MapIndex::Yoshikawa);
    /// assert!(MapIndex::from_name("force-capacity", [0.0; 3]).is_err());
    /// ```
    pub fn from_name(name: &str, direction: [f64; 3]) -> Result<Self> {
        Ok(match name {
            "yoshikawa" => MapIndex::Yoshikawa,
            "translational" => MapIndex::Translational,
            "inverse-condition" => MapIndex::InverseCondition,
            "force-capacity" => {
                let d = Vector3::from(direction);
                if !(d.iter().all(|v| v.is_finite()) && d.norm() > 0.0) {
                    return Err(crate::Error::InvalidInput {
                        field: "direction".into(),
                        reason: "must be a non-zero finite vector".into(),
                    });
                }
                MapIndex::ForceCapacity(direction)
            }
            other => {
                return Err(crate::Error::InvalidInput {
                    field: "index".into(),
                    reason: format!(
                        "unknown index '{other}'; known: {}",
                        MAP_INDEX_NAMES.join(", ")
                    ),
                })
            }
        })
    }

    /// The index's name (one of [`MAP_INDEX_NAMES`]).
    pub fn name(&self) -> &'static str {
        match self {
            MapIndex::Yoshikawa => MAP_INDEX_NAMES[0],
            MapIndex::Translational => MAP_INDEX_NAMES[1],
            MapIndex::InverseCondition => MAP_INDEX_NAMES[2],
            MapIndex::ForceCapacity(_) => MAP_INDEX_NAMES[3],
        }
    }

    /// The index at configuration `q` (its Jacobian `jac` is computed here).
    pub fn value(&self, chain: &Chain, q: &[f64], jac: &mut Matrix6xX) -> Result<f64> {
        chain.jacobian_into(q, jac)?;
        Ok(match self {
            MapIndex::Yoshikawa => yoshikawa(jac),
            MapIndex::Translational => yoshikawa_translational(&jac.fixed_rows::<3>(0)),
            MapIndex::InverseCondition => inverse_condition_number(jac),
            MapIndex::ForceCapacity(d) => {
                let tau: Vec<f64> = chain
                    .joints()
                    .iter()
                    .map(|j| j.max_effort.unwrap_or(f64::INFINITY))
                    .collect();
                // +∞ where no joint carries the load (the structure holds it): an honest
                // value, refused by the finite-only writers rather than written as a number.
                force_capacity(jac, &Vector3::from(*d), &tau).map_err(|e| {
                    crate::Error::InvalidInput {
                        field: "direction".into(),
                        reason: e.to_string(),
                    }
                })?
            }
        })
    }
}

/// How a redundant arm's configuration is chosen at a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Redundancy {
    /// The first solution the search meets — what CAD&A 2023 mapped: in a map, the first start
    /// of the point's fixed list that converges ([`PointSolver::solve_point`]); along a path,
    /// the solution continued from the previous sample.
    #[default]
    Seed,
    /// The best over the solutions found, then climbed over the self-motion, holding the pose,
    /// within the limits: the best the arm can do at that point.
    Maximise,
}

/// What to map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapSpec {
    /// x range (m, robot base frame).
    pub x: (f64, f64),
    /// y range (m).
    pub y: (f64, f64),
    /// z range (m).
    pub z: (f64, f64),
    /// Grid step (m).
    pub step: f64,
    /// The fixed end-effector orientation.
    pub rotation: Rotation3,
    /// The index.
    pub index: MapIndex,
    /// Redundancy resolution.
    pub redundancy: Redundancy,
}

/// Seed 001's flange orientation, `R = [[0,0,1],[0,1,0],[−1,0,0]]` (flange axis along +x).
pub fn paper_flange_rotation() -> Rotation3 {
    Rotation3::from_matrix_unchecked(kinematics::Matrix3::new(
        0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0,
    ))
}

impl MapSpec {
    /// The Panda's reachable box at 5 cm with CAD&A 2023's orientation, Yoshikawa, `seed`
    /// (the benchmark case).
    pub fn panda_5cm() -> Self {
        Self {
            x: (-0.9, 0.9),
            y: (-0.9, 0.9),
            z: (-0.4, 1.2),
            step: 0.05,
            rotation: paper_flange_rotation(),
            index: MapIndex::Yoshikawa,
            redundancy: Redundancy::Seed,
        }
    }
}

/// One grid point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapPoint {
    /// Position (m).
    pub position: [f64; 3],
    /// The index, `None` where the pose is unreachable.
    pub index: Option<f64>,
    /// The configuration found (rad), `None` where unreachable.
    pub q: Option<Vec<f64>>,
}

/// A map: points in x-major, then y, then z order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorkspaceMap {
    /// x values.
    pub xs: Vec<f64>,
    /// y values.
    pub ys: Vec<f64>,
    /// z values.
    pub zs: Vec<f64>,
    /// `xs.len()·ys.len()·zs.len()` points, index `(ix·ny + iy)·nz + iz`.
    pub points: Vec<MapPoint>,
}

/// An axis of the map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Slices at constant x.
    X,
    /// Slices at constant y.
    Y,
    /// Slices at constant z.
    Z,
}

impl WorkspaceMap {
    /// The point at grid indices `(ix, iy, iz)`.
    pub fn at(&self, ix: usize, iy: usize, iz: usize) -> &MapPoint {
        &self.points[(ix * self.ys.len() + iy) * self.zs.len() + iz]
    }

    /// Reachable points.
    pub fn reachable(&self) -> usize {
        self.points.iter().filter(|p| p.index.is_some()).count()
    }

    /// The largest index and its point.
    pub fn best(&self) -> Option<&MapPoint> {
        self.points
            .iter()
            .filter(|p| p.index.is_some())
            .max_by(|a, b| a.index.unwrap_or(0.0).total_cmp(&b.index.unwrap_or(0.0)))
    }

    /// Values of `axis`.
    pub fn axis_values(&self, axis: Axis) -> &[f64] {
        match axis {
            Axis::X => &self.xs,
            Axis::Y => &self.ys,
            Axis::Z => &self.zs,
        }
    }

    /// The points of slice `k` along `axis`.
    pub fn slice(&self, axis: Axis, k: usize) -> Vec<&MapPoint> {
        let (nx, ny, nz) = (self.xs.len(), self.ys.len(), self.zs.len());
        let mut out = Vec::new();
        for ix in 0..nx {
            for iy in 0..ny {
                for iz in 0..nz {
                    let keep = match axis {
                        Axis::X => ix == k,
                        Axis::Y => iy == k,
                        Axis::Z => iz == k,
                    };
                    if keep {
                        out.push(self.at(ix, iy, iz));
                    }
                }
            }
        }
        out
    }

    /// The slice along `axis` holding the most points whose index is at least
    /// `fraction` of the map's largest (CAD&A 2023's sub-zones). Returns `(k, value, count)`.
    pub fn best_slice(&self, axis: Axis, fraction: f64) -> Option<(usize, f64, usize)> {
        self.best_slice_above(axis, fraction, f64::NEG_INFINITY)
    }

    /// [`WorkspaceMap::best_slice`] counting only points at or above `min_z` (m): where the
    /// patient can work, above the robot's mounting surface. A z slice below `min_z` is never
    /// chosen; `None` when no point above it reaches the fraction.
    ///
    /// # Examples
    /// ```
    /// use optimiser::workspace::{build_map, MapSpec, Axis};
    /// let ur = kinematics::preset::load("ur5e").unwrap();
    /// let spec = MapSpec { x: (0.2, 0.6), y: (-0.3, 0.3), z: (-0.3, 0.3), step: 0.1,
    ///                      ..MapSpec::panda_5cm() };
    /// let map = build_map(&ur, &spec).unwrap();
    /// let (_, z, _) = map.best_slice_above(Axis::Z, 0.5, 0.0).unwrap();
    /// assert!(z >= 0.0);
    /// ```
    pub fn best_slice_above(
        &self,
        axis: Axis,
        fraction: f64,
        min_z: f64,
    ) -> Option<(usize, f64, usize)> {
        let top = self
            .points
            .iter()
            .filter(|p| p.position[2] >= min_z)
            .filter_map(|p| p.index)
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))))?;
        let values = self.axis_values(axis);
        (0..values.len())
            .map(|k| {
                let n = self
                    .slice(axis, k)
                    .iter()
                    .filter(|p| p.position[2] >= min_z)
                    .filter(|p| p.index.is_some_and(|m| m >= fraction * top))
                    .count();
                (k, values[k], n)
            })
            .filter(|(_, _, n)| *n > 0)
            .max_by(|a, b| a.2.cmp(&b.2).then(b.0.cmp(&a.0)))
    }
}

/// An IK solver for fixed-orientation targets: closed form where the robot has one, otherwise
/// the bounded numerical solver — by a search that depends on the point alone
/// ([`PointSolver::solve_point`], for maps), or continued from sample to sample along a path
/// ([`path_indices`]).
pub struct PointSolver<'a> {
    chain: &'a Chain,
    closed_form: Option<UrSolver>,
    /// Spheres `(centre, radius)` outside which the tool cannot be (see [`Chain::reach_spheres`]).
    spheres: Vec<(Vector3, f64)>,
    /// Spheres outside which the last joint's origin cannot be ([`Chain::last_joint_spheres`]).
    wrist_spheres: Vec<(Vector3, f64)>,
    options: IkOptions,
    default_seed: Vec<f64>,
    /// The point search's starts after the default seed ([`MAP_STARTS`] of them).
    starts: Vec<Vec<f64>>,
    /// Obstacles a configuration must clear, when given, with their share that does not
    /// depend on the configuration (the base stays at the origin), measured once.
    obstacles: Option<(&'a crate::collision::Collisions, crate::collision::AtBase)>,
}

/// Starts of a point's search besides the default seed ([`PointSolver::solve_point`]):
/// Halton configurations spread over the joint ranges ([`kinematics::ik::spread_starts`]).
pub const MAP_STARTS: usize = 24;

/// Iterations of one start of the point search, and of a warm start.
const START_ITERATIONS: usize = 60;
const WARM_ITERATIONS: usize = 25;
/// A start whose error falls by less than 1 % over this many iterations is given up.
const STALL_WINDOW: usize = 3;

impl<'a> PointSolver<'a> {
    /// Prepares a solver for `chain`.
    pub fn new(chain: &'a Chain) -> Self {
        let closed_form = UrSolver::new(chain).ok();
        Self {
            chain,
            starts: if closed_form.is_some() {
                Vec::new()
            } else {
                kinematics::ik::spread_starts(chain, MAP_STARTS)
            },
            closed_form,
            spheres: chain.reach_spheres(),
            wrist_spheres: chain.last_joint_spheres(),
            options: IkOptions::default().with_tolerances(1e-6, 1e-6),
            default_seed: kinematics::ik::mid_range(chain),
            obstacles: None,
        }
    }

    /// With obstacles: a configuration that comes closer to them than their margin (or
    /// overlaps the robot itself) does not count as reaching the point; the closed form
    /// then takes the nearest branch that clears them.
    pub fn with_obstacles(mut self, obstacles: &'a crate::collision::Collisions) -> Self {
        let at = obstacles.at_base(&kinematics::Translation3::identity(), self.chain.base());
        self.obstacles = Some((obstacles, at));
        self
    }

    /// Whether `q` clears the obstacles (always, without any): the robot alone, so no
    /// patient arm.
    fn clear(&self, q: &[f64]) -> bool {
        match (&self.obstacles, self.chain.link_frames(q)) {
            (None, _) => true,
            (Some((o, at)), Ok(frames)) => o
                .check_at(at, &frames, &[], false)
                .feasible(o.clearance_m()),
            (Some(_), Err(_)) => false,
        }
    }

    /// The seed used when there is no warm start.
    pub fn default_seed(&self) -> &[f64] {
        &self.default_seed
    }

    /// Whether no configuration can reach the pose: its position outside the reach spheres,
    /// or its last joint's origin outside theirs.
    fn out_of_reach(&self, target: &Pose) -> bool {
        let p = target.translation.vector;
        let w = self.chain.last_joint_origin(target);
        self.spheres.iter().any(|(c, r)| (p - c).norm() > *r)
            || self.wrist_spheres.iter().any(|(c, r)| (w - c).norm() > *r)
    }

    /// The closed-form branches within the limits that clear the obstacles.
    fn branches(&self, cf: &UrSolver, target: &Pose) -> Vec<Vec<f64>> {
        cf.solve(target)
            .solutions
            .iter()
            .filter(|s| self.chain.within_limits(&s.q, 1e-9))
            .filter(|s| self.clear(&s.q))
            .map(|s| s.q.to_vec())
            .collect()
    }

    /// A converged, clear solution of the numerical IK from `start` with `iterations`.
    fn solve_from(&self, target: &Pose, start: &[f64], iterations: usize) -> Option<Vec<f64>> {
        let quick = self
            .options
            .with_max_iterations(iterations)
            .with_restarts(0)
            .with_stall_window(STALL_WINDOW);
        let s = ik::solve(self.chain, target, start, &quick).ok()?;
        (s.converged && self.clear(&s.q)).then_some(s.q)
    }

    /// The point's own search, which depends on the target alone (never on neighbours):
    /// returns the configuration and its index, `None` when nothing reaches it.
    ///
    /// # Behavior
    /// Closed form: every branch within the limits that clears the obstacles; `Seed` takes the
    /// branch nearest the default seed, `Maximise` the branch of the largest index. Numerical:
    /// the IK (1e-6 m and rad, 60 iterations) from the default seed, then from each of the
    /// [`MAP_STARTS`] spread starts in their fixed order; `Seed` takes the first solution,
    /// `Maximise` tries every start and climbs the index over the self-motion
    /// ([`crate::numerics::self_motion::climb`], obstacles cleared) from the best solution.
    ///
    /// # Errors
    /// Those of the index and of the climb (not expected for a well-formed chain).
    pub fn solve_point(
        &self,
        target: &Pose,
        redundancy: Redundancy,
        index: &MapIndex,
        jac: &mut Matrix6xX,
    ) -> Result<Option<(f64, Vec<f64>)>> {
        if self.out_of_reach(target) {
            return Ok(None);
        }
        let found: Vec<Vec<f64>> = match &self.closed_form {
            Some(cf) => {
                let mut branches = self.branches(cf, target);
                if redundancy == Redundancy::Seed {
                    branches.sort_by(|a, b| {
                        joint_distance2(a, &self.default_seed)
                            .total_cmp(&joint_distance2(b, &self.default_seed))
                    });
                    branches.truncate(1);
                }
                branches
            }
            None => {
                let mut found = Vec::new();
                for start in std::iter::once(&self.default_seed).chain(&self.starts) {
                    if let Some(q) = self.solve_from(target, start, START_ITERATIONS) {
                        found.push(q);
                        if redundancy == Redundancy::Seed {
                            break;
                        }
                    }
                }
                found
            }
        };
        let mut best: Option<(f64, Vec<f64>)> = None;
        for q in found {
            let m = index.value(self.chain, &q, jac)?;
            if best.as_ref().is_none_or(|(b, _)| m > *b) {
                best = Some((m, q));
            }
        }
        match best {
            Some((_, q)) if redundancy == Redundancy::Maximise && self.closed_form.is_none() => {
                self.climbed(target, &q, index, jac).map(Some)
            }
            other => Ok(other),
        }
    }

    /// `q` climbed over the self-motion by `index`, obstacles cleared; with its index.
    fn climbed(
        &self,
        target: &Pose,
        q: &[f64],
        index: &MapIndex,
        jac: &mut Matrix6xX,
    ) -> Result<(f64, Vec<f64>)> {
        let mut probe = Matrix6xX::zeros(self.chain.dof());
        let q = crate::numerics::self_motion::climb(self.chain, target, q, |q| {
            if self.obstacles.is_some() && !self.clear(q) {
                return Ok(f64::NEG_INFINITY);
            }
            index.value(self.chain, q, &mut probe)
        })?;
        Ok((index.value(self.chain, &q, jac)?, q))
    }
}

/// Most points of one workspace map.
pub const MAX_MAP_POINTS: usize = 5_000_000;

/// Rounds of warm starts from neighbours in [`build_map`] (and the width of the halo of
/// points computed around the box so that a point's value does not depend on the box).
pub const PROPAGATION_ROUNDS: usize = 3;

/// A reached point: its index and configuration.
type Reached = (f64, Vec<f64>);

/// The 6 face neighbours of a grid point (one step along ±x, ±y, ±z), in a fixed order.
const NEIGHBOURS: [(isize, isize, isize); 6] = [
    (-1, 0, 0),
    (1, 0, 0),
    (0, -1, 0),
    (0, 1, 0),
    (0, 0, -1),
    (0, 0, 1),
];

/// Builds the map: every point's own search, then warm starts propagated from solved
/// neighbours.
///
/// # Behavior
/// The points lie on the lattice of multiples of the step inside the box
/// ([`crate::numerics::steps::lattice`]), so the same point has the same coordinates in any
/// box. 1. Every point is searched on its own ([`PointSolver::solve_point`]), in parallel;
/// its answer depends on the point alone. 2. Every point still unreached (inside the reach
/// spheres) with a reached neighbour among its 6 (one step along ±x, ±y, ±z) is tried from each reached neighbour's
/// configuration (in a fixed order, first success kept; `Maximise` climbs it), for
/// [`PROPAGATION_ROUNDS`] rounds, each reading only the previous round's map — so the map does
/// not depend on the thread count. Both steps also run on a halo of [`PROPAGATION_ROUNDS`]
/// lattice points around the box (not returned): every point of the box then has the same
/// neighbours, to the depth the rounds reach, in any box that holds it, so its value never
/// depends on the box. Unreachable points are kept, marked `None`.
pub fn build_map(chain: &Chain, spec: &MapSpec) -> Result<WorkspaceMap> {
    build_map_with(chain, spec, None)
}

/// [`build_map`] where configurations must clear `obstacles` (see
/// [`PointSolver::with_obstacles`]): a point reached only through an obstacle is unreachable.
pub fn build_map_with(
    chain: &Chain,
    spec: &MapSpec,
    obstacles: Option<&crate::collision::Collisions>,
) -> Result<WorkspaceMap> {
    // The box's lattice, and around it a halo of PROPAGATION_ROUNDS points on every side that
    // is computed but not returned: a point of the box then sees the same neighbours, to the
    // depth the propagation reaches, in any box that holds it.
    let halo = PROPAGATION_ROUNDS;
    let axis = |field: &str, (lo, hi): (f64, f64)| -> Result<(Vec<f64>, usize)> {
        use crate::numerics::steps::{lattice_span, lattice_value};
        let (first, n) = lattice_span((field, "step"), lo, hi, spec.step, MAX_MAP_POINTS)?;
        let values = (0..n + 2 * halo)
            .map(|i| lattice_value(first - halo as f64 + i as f64, spec.step))
            .collect();
        Ok((values, n))
    };
    let ((xs, bx), (ys, by), (zs, bz)) = (
        axis("box x", spec.x)?,
        axis("box y", spec.y)?,
        axis("box z", spec.z)?,
    );
    crate::numerics::steps::product("step", &[bx, by, bz], MAX_MAP_POINTS)?;
    let (nx, ny, nz) = (xs.len(), ys.len(), zs.len());
    let solver = match obstacles {
        Some(o) => PointSolver::new(chain).with_obstacles(o),
        None => PointSolver::new(chain),
    };
    let position = |k: usize| {
        let (ix, rest) = (k / (ny * nz), k % (ny * nz));
        Vector3::new(xs[ix], ys[rest / nz], zs[rest % nz])
    };
    let target = |k: usize| Pose::from_parts(Translation3::from(position(k)), spec.rotation);
    let total = nx * ny * nz;
    // 1. Every point on its own.
    let mut found: Vec<Option<Reached>> = (0..total)
        .into_par_iter()
        .map_init(
            || Matrix6xX::zeros(chain.dof()),
            |jac, k| solver.solve_point(&target(k), spec.redundancy, &spec.index, jac),
        )
        .collect::<Result<_>>()?;
    // 2. Warm starts from reached neighbours, round after round.
    let neighbours = |k: usize| {
        let (ix, iy, iz) = (k / (ny * nz), (k / nz) % ny, k % nz);
        NEIGHBOURS.iter().filter_map(move |&(dx, dy, dz)| {
            let a = ix.checked_add_signed(dx).filter(|&a| a < nx)?;
            let b = iy.checked_add_signed(dy).filter(|&b| b < ny)?;
            let c = iz.checked_add_signed(dz).filter(|&c| c < nz)?;
            Some((a * ny + b) * nz + c)
        })
    };
    // A point tries each reached neighbour once: in the first round every one, later only
    // those reached in the round before.
    let mut fresh: Vec<bool> = found.iter().map(Option::is_some).collect();
    for _ in 0..PROPAGATION_ROUNDS {
        let frontier: Vec<usize> = (0..total)
            .filter(|&k| found[k].is_none() && !solver.out_of_reach(&target(k)))
            .filter(|&k| neighbours(k).any(|n| fresh[n]))
            .collect();
        let added: Vec<(usize, Reached)> = frontier
            .par_iter()
            .map_init(
                || Matrix6xX::zeros(chain.dof()),
                |jac, &k| -> Result<Option<(usize, Reached)>> {
                    let t = target(k);
                    for n in neighbours(k).filter(|&n| fresh[n]) {
                        let Some((_, warm)) = &found[n] else { continue };
                        let Some(q) = solver.solve_from(&t, warm, WARM_ITERATIONS) else {
                            continue;
                        };
                        let value = match spec.redundancy {
                            Redundancy::Maximise if solver.closed_form.is_none() => {
                                solver.climbed(&t, &q, &spec.index, jac)?
                            }
                            _ => (spec.index.value(chain, &q, jac)?, q),
                        };
                        return Ok(Some((k, value)));
                    }
                    Ok(None)
                },
            )
            .filter_map(|r| r.transpose())
            .collect::<Result<_>>()?;
        if added.is_empty() {
            break;
        }
        fresh.fill(false);
        for (k, value) in added {
            found[k] = Some(value);
            fresh[k] = true;
        }
    }
    // The box without its halo, in x, y, z order.
    let mut points = Vec::with_capacity(bx * by * bz);
    for ix in halo..halo + bx {
        for iy in halo..halo + by {
            for iz in halo..halo + bz {
                let k = (ix * ny + iy) * nz + iz;
                let p = position(k);
                let (index, q) = match found[k].take() {
                    Some((m, q)) => (Some(m), Some(q)),
                    None => (None, None),
                };
                points.push(MapPoint {
                    position: [p.x, p.y, p.z],
                    index,
                    q,
                });
            }
        }
    }
    let inner = |v: Vec<f64>, n: usize| v[halo..halo + n].to_vec();
    Ok(WorkspaceMap {
        xs: inner(xs, bx),
        ys: inner(ys, by),
        zs: inner(zs, bz),
        points,
    })
}

/// The index over a grid of a plane, `points(a, b)` for `a` in `a_values` and `b` in
/// `b_values` (row-major in `a`), each point decided on its own as in a map
/// ([`PointSolver::solve_point`]; `None` = unreachable): the slice a trajectory is placed in,
/// for drawing it under the placement. In parallel, in order.
///
/// # Errors
/// Those of the index (not expected for a well-formed chain).
pub fn plane_indices<F>(
    solver: &PointSolver<'_>,
    rotation: &Rotation3,
    index: &MapIndex,
    redundancy: Redundancy,
    grid: (&[f64], &[f64]),
    point: F,
) -> Result<Vec<Option<f64>>>
where
    F: Fn(f64, f64) -> Vector3 + Sync,
{
    let (a_values, b_values) = grid;
    let cells: Vec<(f64, f64)> = a_values
        .iter()
        .flat_map(|&a| b_values.iter().map(move |&b| (a, b)))
        .collect();
    cells
        .par_iter()
        .map_init(
            || Matrix6xX::zeros(solver.chain.dof()),
            |jac, &(a, b)| {
                let target = Pose::from_parts(Translation3::from(point(a, b)), *rotation);
                Ok(solver
                    .solve_point(&target, redundancy, index, jac)?
                    .map(|(m, _)| m))
            },
        )
        .collect()
}

/// Climbs `index` over the self-motion from `q`, holding the pose `target` and the joint
/// limits ([`crate::numerics::self_motion::climb`]); never returns a configuration with a lower
/// index than `q`. For a non-redundant arm `q` comes back unchanged.
pub fn maximise(chain: &Chain, target: &Pose, q: &[f64], index: &MapIndex) -> Result<Vec<f64>> {
    let mut jac = Matrix6xX::zeros(chain.dof());
    crate::numerics::self_motion::climb(chain, target, q, |q| index.value(chain, q, &mut jac))
}

/// One sample of a path: its index and configuration.
pub type PathSample = (f64, Vec<f64>);

/// The largest change of any joint between consecutive samples of a continuous path (rad): a
/// larger one is a jump to another branch or another part of the self-motion.
pub const MAX_JOINT_STEP: f64 = std::f64::consts::FRAC_PI_4;

/// How many distinct configurations at a path's first sample [`path_indices`] continues.
pub const PATH_STARTS: usize = 4;

impl PointSolver<'_> {
    /// The next sample's configuration continued from `previous`: the closed-form branch
    /// nearest it, or the numerical IK warm-started from it; `None` when none reaches the
    /// target or the continuation would jump more than [`MAX_JOINT_STEP`] on a joint.
    fn continue_from(&self, target: &Pose, previous: &[f64]) -> Option<Vec<f64>> {
        let q = match &self.closed_form {
            Some(cf) => self
                .branches(cf, target)
                .into_iter()
                .map(|q| (joint_distance2(&q, previous), q))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(_, q)| q)?,
            None => self.solve_from(target, previous, WARM_ITERATIONS)?,
        };
        let jump = q
            .iter()
            .zip(previous)
            .map(|(a, b)| wrap_angle(a - b).abs())
            .fold(0.0, f64::max);
        (jump <= MAX_JOINT_STEP).then_some(q)
    }

    /// Distinct configurations at `target`, in the point search's order (closed form: the
    /// branches by distance from the default seed; numerical: the default seed, then the spread
    /// starts), at most `limit`, found one at a time as `visit` asks for more: `visit`
    /// returns `true` to stop.
    fn each_first_configuration<F>(&self, target: &Pose, limit: usize, mut visit: F) -> Result<()>
    where
        F: FnMut(Vec<f64>) -> Result<bool>,
    {
        if self.out_of_reach(target) {
            return Ok(());
        }
        if let Some(cf) = &self.closed_form {
            let mut branches = self.branches(cf, target);
            branches.sort_by(|a, b| {
                joint_distance2(a, &self.default_seed)
                    .total_cmp(&joint_distance2(b, &self.default_seed))
            });
            for q in branches.into_iter().take(limit) {
                if visit(q)? {
                    break;
                }
            }
            return Ok(());
        }
        let mut found: Vec<Vec<f64>> = Vec::new();
        for start in std::iter::once(&self.default_seed).chain(&self.starts) {
            if found.len() == limit {
                break;
            }
            let Some(q) = self.solve_from(target, start, START_ITERATIONS) else {
                continue;
            };
            if found.iter().any(|f| joint_distance2(f, &q) <= 1e-6) {
                continue;
            }
            found.push(q.clone());
            if visit(q)? {
                break;
            }
        }
        Ok(())
    }
}

/// The index and configuration at every sample of a path with a fixed orientation, along a
/// continuous joint path; `None` when no continuous path reaches every sample.
///
/// # Behavior
/// Up to [`PATH_STARTS`] distinct configurations at the first sample (the point search's
/// order) are each continued sample by sample (`PointSolver`'s closed-form branch nearest the
/// previous configuration, or its numerical IK warm-started from it), a continuation failing
/// where a sample is not reached or a joint would move more than [`MAX_JOINT_STEP`] between
/// samples. `Seed`: the first start whose continuation reaches the end. `Maximise`: every
/// start; the continuous path of the largest `m_min` (the smallest index along it), first of
/// equals. A path whose samples lie outside the reach spheres fails before any solve.
pub fn path_indices(
    solver: &PointSolver<'_>,
    rotation: &Rotation3,
    index: &MapIndex,
    points: &[Vector3],
    redundancy: Redundancy,
) -> Result<Option<Vec<PathSample>>> {
    let chain = solver.chain;
    let targets: Vec<Pose> = points
        .iter()
        .map(|p| Pose::from_parts(Translation3::from(*p), *rotation))
        .collect();
    let Some(first) = targets.first() else {
        return Ok(Some(Vec::new()));
    };
    if targets.iter().any(|t| solver.out_of_reach(t)) {
        return Ok(None);
    }
    let mut jac = Matrix6xX::zeros(chain.dof());
    let mut best: Option<(f64, Vec<PathSample>)> = None;
    solver.each_first_configuration(first, PATH_STARTS, |start| {
        let mut path: Vec<PathSample> = Vec::with_capacity(targets.len());
        let mut q = start;
        for (k, t) in targets.iter().enumerate() {
            if k > 0 {
                let Some(next) = solver.continue_from(t, &q) else {
                    return Ok(false);
                };
                q = next;
            }
            path.push((index.value(chain, &q, &mut jac)?, q.clone()));
        }
        let m_min = path.iter().map(|(m, _)| *m).fold(f64::INFINITY, f64::min);
        if best.as_ref().is_none_or(|(b, _)| m_min > *b) {
            best = Some((m_min, path));
        }
        Ok(redundancy == Redundancy::Seed)
    })?;
    Ok(best.map(|(_, path)| path))
}

/// `path` climbed sample by sample over the self-motion by `index` (a redundant arm's
/// `Maximise` along a path): each sample climbed from its own configuration, kept only where it
/// stays within [`MAX_JOINT_STEP`] of the previous sample's (climbed or not) configuration and
/// of the next one's — so the path stays continuous and no sample's index falls.
///
/// # Errors
/// Those of the index and the IK.
pub fn climb_path(
    solver: &PointSolver<'_>,
    rotation: &Rotation3,
    index: &MapIndex,
    points: &[Vector3],
    path: &[PathSample],
) -> Result<Vec<PathSample>> {
    let mut out: Vec<PathSample> = path.to_vec();
    if solver.closed_form.is_some() {
        return Ok(out);
    }
    let mut jac = Matrix6xX::zeros(solver.chain.dof());
    let near = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .all(|(x, y)| wrap_angle(x - y).abs() <= MAX_JOINT_STEP)
    };
    for k in 0..out.len() {
        let target = Pose::from_parts(Translation3::from(points[k]), *rotation);
        let (m, q) = solver.climbed(&target, &out[k].1, index, &mut jac)?;
        let keeps_previous = k == 0 || near(&q, &out[k - 1].1);
        let keeps_next = k + 1 == out.len() || near(&q, &out[k + 1].1);
        if m > out[k].0 && keeps_previous && keeps_next {
            out[k] = (m, q);
        }
    }
    Ok(out)
}

/// The smallest force capacity along the path's tangents (N), for configurations `qs`.
pub fn path_force_capacity(chain: &Chain, qs: &[Vec<f64>], tangents: &[Vector3]) -> Result<f64> {
    if qs.is_empty() || qs.len() != tangents.len() {
        return Err(crate::Error::InvalidInput {
            field: "path".into(),
            reason: format!(
                "{} configurations for {} tangents; one per sample, at least one",
                qs.len(),
                tangents.len()
            ),
        });
    }
    let mut jac = Matrix6xX::zeros(chain.dof());
    let mut worst = f64::INFINITY;
    for (q, t) in qs.iter().zip(tangents) {
        let f = MapIndex::ForceCapacity([t.x, t.y, t.z]).value(chain, q, &mut jac)?;
        worst = worst.min(f);
    }
    Ok(worst)
}
