//! Placement of an exercise trajectory in a slice of the workspace (seed 001 §3, SPEC §8): the
//! trajectory is moved in the slice by `(a, b, β)` — a translation in the slice's plane and a
//! rotation about its normal — and scored by its worst point, `m_min`; the best placement gives
//! `m_opt = max m_min`.

use crate::nelder_mead::{self, NelderMeadOptions};
use crate::workspace::Axis;
use kinematics::Vector3;
use serde::Serialize;

/// A trajectory in its own plane coordinates `(u, v)`, with unit tangents.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Sample points `(u, v)` (m).
    pub points: Vec<[f64; 2]>,
    /// Unit tangents `(u, v)` at the samples.
    pub tangents: Vec<[f64; 2]>,
}

impl Trajectory {
    /// The shoulder-abduction arc of seed 001: centre at the origin, `radius` (the arm's
    /// length), from `start_deg` to `end_deg`, `samples ≥ 2` points.
    pub fn arc(radius: f64, start_deg: f64, end_deg: f64, samples: usize) -> Option<Self> {
        if !(radius.is_finite() && radius > 0.0 && start_deg.is_finite() && end_deg.is_finite())
            || samples < 2
            || start_deg == end_deg
        {
            return None;
        }
        let sign = (end_deg - start_deg).signum();
        let (mut points, mut tangents) = (Vec::new(), Vec::new());
        for k in 0..samples {
            let a =
                (start_deg + (end_deg - start_deg) * k as f64 / (samples - 1) as f64).to_radians();
            points.push([radius * a.cos(), radius * a.sin()]);
            tangents.push([-sign * a.sin(), sign * a.cos()]);
        }
        Some(Self { points, tangents })
    }

    /// A polyline through waypoints (plane coordinates), tangents by central differences.
    pub fn waypoints(points: Vec<[f64; 2]>) -> Option<Self> {
        if points.len() < 2 || points.iter().flatten().any(|v| !v.is_finite()) {
            return None;
        }
        let n = points.len();
        let tangents = (0..n)
            .map(|k| {
                let (a, b) = (points[k.saturating_sub(1)], points[(k + 1).min(n - 1)]);
                let (du, dv) = (b[0] - a[0], b[1] - a[1]);
                let l = (du * du + dv * dv).sqrt();
                if l > 0.0 {
                    [du / l, dv / l]
                } else {
                    [1.0, 0.0]
                }
            })
            .collect();
        Some(Self { points, tangents })
    }
}

/// A slice of the workspace: the plane `axis = value`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SlicePlane {
    /// The constant axis.
    pub axis: Axis,
    /// Its value (m).
    pub value: f64,
}

impl SlicePlane {
    /// The 3-D point of plane coordinates `(u, v)`: z-slices use (x, y), x-slices (y, z),
    /// y-slices (x, z).
    pub fn point(&self, u: f64, v: f64) -> Vector3 {
        match self.axis {
            Axis::Z => Vector3::new(u, v, self.value),
            Axis::X => Vector3::new(self.value, u, v),
            Axis::Y => Vector3::new(u, self.value, v),
        }
    }

    /// The 3-D direction of a plane vector.
    pub fn direction(&self, u: f64, v: f64) -> Vector3 {
        self.point(u, v) - self.point(0.0, 0.0)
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
    /// Rotation (degrees).
    pub beta_deg: f64,
}

impl Placement {
    /// The placed samples and tangents in 3-D.
    pub fn apply(&self, traj: &Trajectory, plane: &SlicePlane) -> (Vec<Vector3>, Vec<Vector3>) {
        let (s, c) = self.beta_deg.to_radians().sin_cos();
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
    /// Step of β (degrees), over [0, 360).
    pub beta_step_deg: f64,
    /// Refine the best grid placement with Nelder–Mead.
    pub refine: bool,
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
    /// The best grid placement's β (degrees), the β of `best_beta_map`.
    pub best_beta_deg: f64,
    /// `m_min` over the `(a, b)` grid for the best β (row-major in `a`, `None` = infeasible).
    pub best_beta_map: Vec<Option<f64>>,
    /// `a` values of that map.
    pub a_values: Vec<f64>,
    /// `b` values of that map.
    pub b_values: Vec<f64>,
}

/// Searches placements. `score(points, tangents)` returns `m_min` of a placed trajectory
/// (`None` when a sample is unreachable); it is called once per placement, in parallel.
pub fn search<F>(
    traj: &Trajectory,
    plane: &SlicePlane,
    spec: &PlacementSearch,
    score: F,
) -> Option<PlacementResult>
where
    F: Fn(&[Vector3], &[Vector3]) -> Option<f64> + Sync,
{
    use rayon::prelude::*;
    let axis = |(lo, hi): (f64, f64)| -> Vec<f64> {
        let n = ((hi - lo) / spec.step + 1e-9).floor().max(0.0) as usize;
        (0..=n).map(|i| lo + i as f64 * spec.step).collect()
    };
    let (av, bv) = (axis(spec.a), axis(spec.b));
    let nb = (360.0 / spec.beta_step_deg).round().max(1.0) as usize;
    let betas: Vec<f64> = (0..nb).map(|k| k as f64 * spec.beta_step_deg).collect();
    let mut all: Vec<Placement> = Vec::with_capacity(betas.len() * av.len() * bv.len());
    for &beta_deg in &betas {
        for &a in &av {
            for &b in &bv {
                all.push(Placement { a, b, beta_deg });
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
    let (ib, mb) = *feasible
        .iter()
        .max_by(|x, y| x.1.total_cmp(&y.1).then(y.0.cmp(&x.0)))?;
    let (iw, mw) = *feasible
        .iter()
        .min_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)))?;
    let mut best = ScoredPlacement {
        placement: all[ib],
        m_min: mb,
    };
    if spec.refine {
        let cost = |x: &[f64]| {
            let p = Placement {
                a: x[0],
                b: x[1],
                beta_deg: x[2],
            };
            eval(&p).map_or(f64::INFINITY, |m| -m)
        };
        let start = [best.placement.a, best.placement.b, best.placement.beta_deg];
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
                    beta_deg: r.x[2].rem_euclid(360.0),
                },
                m_min: -r.f,
            };
        }
    }
    let kb = ib / (av.len() * bv.len());
    let best_beta_map = scores[kb * av.len() * bv.len()..(kb + 1) * av.len() * bv.len()].to_vec();
    Some(PlacementResult {
        best_beta_deg: all[ib].beta_deg,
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
    })
}
