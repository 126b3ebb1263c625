//! Building a map: every point searched on its own, then warm starts from reached
//! neighbours, with a halo so that no point depends on the box; a plane's indices.

use super::solver::WARM_ITERATIONS;
use super::*;
use crate::Result;
use kinematics::{Chain, Matrix6xX, Pose, Rotation3, Translation3, Vector3};
use rayon::prelude::*;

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
/// ([`crate::numerics::steps::lattice_span`]), so the same point has the same coordinates in any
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
    spec.index.check_for(chain)?;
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
        // Points a Panda-like arm's closed form finds no configuration at are not retried.
        let frontier: Vec<usize> = frontier
            .into_par_iter()
            .filter(|&k| !solver.ruled_out(&target(k)))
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
