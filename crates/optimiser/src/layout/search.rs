//! Layout optimisation: the grid over candidate planes, then Nelder–Mead refinement from each
//! plane's best cells (thesis §3.7: `fminsearch` on `1/I_av`; docs/models.md §7).

use crate::layout::grid::{self, Cell, ExclusionBox, GridSpec, Plane, PlaneMap};
use crate::numerics::nelder_mead::{self, NelderMeadOptions};
use crate::station::{Objective, Scores, Station};
use crate::Result;
use kinematics::Vector3;
use rayon::prelude::*;
use serde::Serialize;

/// An objective with the name it is reported under (`velocity`, `force`, `weighted`).
#[derive(Debug, Clone, PartialEq)]
pub struct NamedObjective {
    /// Report key.
    pub name: String,
    /// What is maximised.
    pub objective: Objective,
}

impl NamedObjective {
    /// The thesis's two objectives, each refined on its own: velocity and force.
    pub fn thesis() -> Vec<NamedObjective> {
        vec![
            NamedObjective {
                name: "velocity".into(),
                objective: Objective::Velocity,
            },
            NamedObjective {
                name: "force".into(),
                objective: Objective::Force,
            },
        ]
    }
}

/// A box the refined base must stay in (closed intervals, m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bounds {
    /// x interval.
    pub x: (f64, f64),
    /// y interval.
    pub y: (f64, f64),
    /// z interval.
    pub z: (f64, f64),
}

impl Bounds {
    fn contains(&self, p: &Vector3) -> bool {
        let inside = |v: f64, (lo, hi): (f64, f64)| v >= lo && v <= hi;
        inside(p.x, self.x) && inside(p.y, self.y) && inside(p.z, self.z)
    }
}

/// Settings of the local step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefineOptions {
    /// Nelder–Mead settings (`fminsearch` defaults).
    pub nelder_mead: NelderMeadOptions,
    /// Refine from this many of the best grid cells per plane and objective (thesis: 1).
    pub starts: usize,
    /// Optional box the base must stay in.
    pub bounds: Option<Bounds>,
    /// Polish Nelder–Mead's optimum by a pattern search (`compass_polish`: the 26 neighbour
    /// moves from one grid step down to [`POLISH_MIN_STEP`], at most [`POLISH_EVALUATIONS`]
    /// evaluations). With `best`, `nearest` and `limits` the objective is piecewise (one piece
    /// per branch choice) and collision and torque checks make cliffs, where a simplex stops
    /// short (checked against a 1 cm lattice: crates/optimiser/tests/refine_brute_force.rs).
    /// Off by default: the thesis's method is the single Nelder–Mead (Table 14).
    pub polish: bool,
}

/// Most refinement starts per plane and objective.
pub const MAX_STARTS: usize = 100;

/// Most planes of one optimisation.
pub const MAX_PLANES: usize = 100;

/// Most grid cells of one optimisation, over all its planes (each plane also within
/// [`grid::MAX_CELLS_PER_PLANE`]).
pub const MAX_CELLS_IN_ALL: usize = 5_000_000;

/// Most refinement evaluations of one optimisation in the worst case: planes × objectives ×
/// starts × Nelder–Mead's evaluation budget.
pub const MAX_REFINE_EVALUATIONS_IN_ALL: f64 = 1e8;
/// Most Nelder–Mead iterations or evaluations of one refinement.
pub const MAX_REFINE_EVALUATIONS: usize = 1_000_000;

impl RefineOptions {
    /// Checks every setting; the error names the field (`refine.starts`, `refine.bounds.x`, …).
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: String| {
            Err(crate::Error::InvalidInput {
                field: format!("refine.{field}"),
                reason,
            })
        };
        if !(1..=MAX_STARTS).contains(&self.starts) {
            return bad(
                "starts",
                format!("{} is outside 1–{MAX_STARTS}", self.starts),
            );
        }
        let nm = &self.nelder_mead;
        for (name, v) in [
            ("x_tolerance", nm.x_tolerance),
            ("f_tolerance", nm.f_tolerance),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, format!("{v} must be a positive finite number"));
            }
        }
        for (name, v) in [
            ("max_iterations", nm.max_iterations),
            ("max_evaluations", nm.max_evaluations),
        ] {
            if let Some(v) = v {
                if !(1..=MAX_REFINE_EVALUATIONS).contains(&v) {
                    return bad(name, format!("{v} is outside 1–{MAX_REFINE_EVALUATIONS}"));
                }
            }
        }
        if let Some(b) = &self.bounds {
            for (axis, (lo, hi)) in [("x", b.x), ("y", b.y), ("z", b.z)] {
                if lo.is_nan() || hi.is_nan() || lo > hi {
                    return bad(
                        &format!("bounds.{axis}"),
                        format!("[{lo}, {hi}] must be numbers with min <= max"),
                    );
                }
            }
        }
        Ok(())
    }
}

impl Default for RefineOptions {
    fn default() -> Self {
        Self {
            nelder_mead: NelderMeadOptions::default(),
            starts: 1,
            bounds: None,
            polish: false,
        }
    }
}

/// Bounds the work of an optimisation as a whole before it starts: at most [`MAX_PLANES`]
/// planes, [`MAX_CELLS_IN_ALL`] grid cells over all of them (`cells` a plane), and
/// [`MAX_REFINE_EVALUATIONS_IN_ALL`] refinement evaluations in the worst case.
///
/// # Errors
/// [`crate::Error::InvalidInput`] naming `plane` or `refine`.
pub fn check_work(
    planes: usize,
    cells: usize,
    objectives: usize,
    refine: Option<&RefineOptions>,
) -> Result<()> {
    let bad = |field: &str, reason: String| {
        Err(crate::Error::InvalidInput {
            field: field.to_string(),
            reason,
        })
    };
    if planes > MAX_PLANES {
        return bad("plane", format!("{planes} planes, more than {MAX_PLANES}"));
    }
    if cells.saturating_mul(planes) > MAX_CELLS_IN_ALL {
        return bad(
            "plane",
            format!(
                "{planes} planes of {cells} grid cells: {} cells in all, more than {MAX_CELLS_IN_ALL}",
                cells.saturating_mul(planes)
            ),
        );
    }
    if let Some(r) = refine {
        let budget = r.nelder_mead.max_evaluations.unwrap_or(200 * 3) as f64;
        let worst = planes as f64 * objectives as f64 * r.starts as f64 * budget;
        if worst > MAX_REFINE_EVALUATIONS_IN_ALL {
            return bad(
                "refine",
                format!(
                    "{planes} planes × {objectives} objectives × {} starts × {budget} evaluations may take {worst:.3e} evaluations, more than {MAX_REFINE_EVALUATIONS_IN_ALL:.0e}",
                    r.starts
                ),
            );
        }
    }
    Ok(())
}

/// Everything the optimisation needs.
#[derive(Debug, Clone)]
pub struct LayoutProblem<'a> {
    /// The station (patient, robot, policy); the reference patient's with a population.
    pub station: &'a Station,
    /// Score the layout for these patients at the same base instead of `station`'s alone.
    pub population: Option<&'a crate::layout::population::Population>,
    /// Candidate planes.
    pub planes: Vec<Plane>,
    /// The x–y grid of every plane.
    pub grid: GridSpec,
    /// Zones where the base may not stand.
    pub exclusions: Vec<ExclusionBox>,
    /// What is maximised (each reported separately).
    pub objectives: Vec<NamedObjective>,
    /// Local refinement, if any.
    pub refine: Option<RefineOptions>,
    /// With a collision check: measure every grid cell's smallest clearance exactly (for the
    /// plane CSVs), rather than only whether each pose keeps the margin (faster; the cells'
    /// `min_clearance_m` is then `None`).
    pub clearance_figures: bool,
}

impl LayoutProblem<'_> {
    /// What the layout scores: the population when there is one, else the station.
    pub fn target(&self) -> grid::Target<'_> {
        match self.population {
            Some(p) => grid::Target::Population(p),
            None => grid::Target::Station(self.station),
        }
    }

    /// Checks the problem before any work: planes (at least one, finite heights, distinct
    /// names), the grid's size, at least one objective, and the refinement settings.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: String| {
            Err(crate::Error::InvalidInput {
                field: field.to_string(),
                reason,
            })
        };
        if self.planes.is_empty() {
            return bad("planes", "at least one plane is needed".into());
        }
        for (i, p) in self.planes.iter().enumerate() {
            if !p.z.is_finite() {
                return bad(&format!("plane[{i}].z"), format!("{} is not finite", p.z));
            }
            if self.planes[..i].iter().any(|q| q.name == p.name) {
                return bad(
                    &format!("plane[{i}].name"),
                    format!("'{}' is used twice", p.name),
                );
            }
        }
        if self.objectives.is_empty() {
            return bad("objectives", "at least one objective is needed".into());
        }
        for (i, o) in self.objectives.iter().enumerate() {
            if let Objective::Weighted(w) = o.objective {
                if !(0.0..=1.0).contains(&w) {
                    return bad(
                        &format!("objectives[{i}].weight"),
                        format!("{w} is outside [0, 1]"),
                    );
                }
            }
        }
        if let Some(r) = &self.refine {
            r.validate()?;
        }
        check_work(
            self.planes.len(),
            self.grid.cells()?,
            self.objectives.len(),
            self.refine.as_ref(),
        )?;
        Ok(())
    }
}

/// An optimum: the base, its objective value and both indices there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Optimum {
    /// Base position (m).
    pub base: [f64; 3],
    /// Objective value (I_av for `velocity` or `force`).
    pub value: f64,
    /// Both I_av at the base.
    pub scores: Scores,
    /// Function evaluations of the refinement (refined optima only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluations: Option<usize>,
    /// Nelder–Mead iterations (refined optima only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iterations: Option<usize>,
}

/// The result for one objective on one plane.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObjectiveResult {
    /// The objective's report key.
    pub name: String,
    /// The objective itself (look results up by it: [`PlaneResult::objective`]).
    pub objective: Objective,
    /// Best grid cell.
    pub grid: Optimum,
    /// Best refined point (when refinement ran).
    pub refined: Option<Optimum>,
}

/// The result for one plane.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlaneResult {
    /// The full map.
    pub map: PlaneMap,
    /// One entry per objective, in the problem's order.
    pub objectives: Vec<ObjectiveResult>,
}

impl PlaneResult {
    /// The result for `objective` (the first one, if the problem lists it twice).
    ///
    /// # Examples
    /// ```
    /// use optimiser::layout::{self, Scenario};
    /// use optimiser::station::Objective;
    /// let scenario = Scenario::thesis();
    /// let station = scenario.station().unwrap();
    /// let planes = layout::optimise(&scenario.problem(&station)).unwrap();
    /// let force = planes[0].objective(Objective::Force).unwrap();
    /// assert!(force.grid.value > 0.8);
    /// ```
    pub fn objective(&self, objective: Objective) -> Option<&ObjectiveResult> {
        self.objectives.iter().find(|o| o.objective == objective)
    }
}

/// Runs the grid on every plane, then the refinements, all in rayon's current pool.
///
/// # Behavior
/// Deterministic: the grid is collected in cell order and each refinement is a sequential
/// Nelder–Mead run started from a grid cell, so results do not depend on the thread count.
/// The refinement minimises `1/value` like the thesis; a base in an exclusion zone or outside
/// the bounds has value 0 (cost `+∞`).
///
/// # Errors
/// [`LayoutProblem::validate`]'s errors, before any work; a station evaluation's error.
///
/// # Examples
/// See the crate documentation; [`optimise_with_progress`] reports progress as it goes.
pub fn optimise(problem: &LayoutProblem<'_>) -> Result<Vec<PlaneResult>> {
    optimise_with_progress(problem, &|| {})
}

/// [`optimise`], calling `progress` once per grid cell and once per refinement, from worker
/// threads ([`progress_total`] ticks in all).
pub fn optimise_with_progress(
    problem: &LayoutProblem<'_>,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<PlaneResult>> {
    problem.validate()?;
    // Planes run in parallel, and each plane's refinements start as soon as its own grid is
    // done, so the refinements of one plane overlap the grid of the other (rayon's nested
    // work stealing). Every result is collected in order: the thread count changes nothing.
    problem
        .planes
        .par_iter()
        .map(|plane| optimise_plane(problem, plane, progress))
        .collect()
}

fn optimise_plane(
    problem: &LayoutProblem<'_>,
    plane: &Plane,
    progress: &(dyn Fn() + Sync),
) -> Result<PlaneResult> {
    let map = grid::map_plane(
        problem.target(),
        plane,
        &problem.grid,
        &problem.exclusions,
        problem.clearance_figures,
        progress,
    )?;
    let mut jobs: Vec<(usize, Cell)> = Vec::new();
    if let Some(r) = &problem.refine {
        for (oi, o) in problem.objectives.iter().enumerate() {
            for c in map.best_k(o.objective, r.starts.max(1)) {
                jobs.push((oi, *c));
            }
        }
    }
    let refined: Vec<(usize, Optimum)> = jobs
        .par_iter()
        .map(|(oi, cell)| {
            let r = problem.refine.as_ref().expect("jobs only with refinement");
            let o = refine(problem, problem.objectives[*oi].objective, cell, r)?;
            progress();
            Ok((*oi, o))
        })
        .collect::<Result<Vec<_>>>()?;
    let objectives = problem
        .objectives
        .iter()
        .enumerate()
        .map(|(oi, o)| {
            let c = map.best(o.objective);
            let best_refined = refined
                .iter()
                .filter(|(q, _)| *q == oi)
                .map(|(_, r)| *r)
                .fold(None, |acc: Option<Optimum>, r| match acc {
                    Some(a) if a.value >= r.value => Some(a),
                    _ => Some(r),
                });
            ObjectiveResult {
                name: o.name.clone(),
                objective: o.objective,
                grid: Optimum {
                    base: c.base,
                    value: o.objective.of(c.scores.velocity, c.scores.force),
                    scores: c.scores,
                    evaluations: None,
                    iterations: None,
                },
                refined: best_refined,
            }
        })
        .collect();
    Ok(PlaneResult { map, objectives })
}

/// The number of progress ticks [`optimise`] will make (cells plus refinements).
pub fn progress_total(problem: &LayoutProblem<'_>) -> usize {
    let cells = problem
        .grid
        .cells()
        .unwrap_or(0)
        .saturating_mul(problem.planes.len());
    let refinements = problem.refine.map_or(0, |r| {
        r.starts.max(1) * problem.objectives.len() * problem.planes.len()
    });
    cells + refinements
}

fn refine(
    problem: &LayoutProblem<'_>,
    objective: Objective,
    start: &Cell,
    options: &RefineOptions,
) -> Result<Optimum> {
    let mut failure = None;
    let mut cost = |x: &[f64]| -> f64 {
        let p = Vector3::new(x[0], x[1], x[2]);
        if options.bounds.is_some_and(|b| !b.contains(&p)) {
            return f64::INFINITY;
        }
        match grid::scores_at(problem.target(), &p, &problem.exclusions) {
            Ok((s, _)) => {
                let v = objective.of(s.velocity, s.force);
                if v > 0.0 {
                    1.0 / v
                } else {
                    f64::INFINITY
                }
            }
            Err(e) => {
                failure.get_or_insert(e);
                f64::INFINITY
            }
        }
    };
    let r = nelder_mead::minimise(&mut cost, &start.base, &options.nelder_mead);
    let (mut x, mut evaluations, mut iterations) = (r.x.clone(), r.evaluations, r.iterations);
    if options.polish {
        let p = compass_polish(&mut cost, &r.x, r.f, problem.grid.step);
        x = p.x;
        evaluations += p.evaluations;
        iterations += p.iterations;
    }
    if let Some(e) = failure {
        return Err(e);
    }
    let base = Vector3::new(x[0], x[1], x[2]);
    let (scores, _) = grid::scores_at(problem.target(), &base, &problem.exclusions)?;
    Ok(Optimum {
        base: x.as_slice().try_into().expect("3 coordinates"),
        value: objective.of(scores.velocity, scores.force),
        scores,
        evaluations: Some(evaluations),
        iterations: Some(iterations),
    })
}

/// A pattern search from `x` (cost `fx`): the 26 moves of length `h` to a cube's neighbours
/// (`h` = `step` at first) are tried, the last successful direction first, and the first that
/// lowers the cost is taken, else `h` is halved, down to [`POLISH_MIN_STEP`]; at most
/// [`POLISH_EVALUATIONS`] evaluations. A move of a grid step reaches a neighbouring piece of a
/// piecewise objective that the simplex did not see, and diagonal moves slide along an
/// exclusion edge or a collision cliff.
fn compass_polish(
    mut cost: impl FnMut(&[f64]) -> f64,
    x: &[f64],
    fx: f64,
    step: f64,
) -> nelder_mead::NelderMeadResult {
    let (mut x, mut fx) = (x.to_vec(), fx);
    let (mut h, mut evaluations, mut iterations) = (step, 0, 0);
    let mut last = 0;
    while h >= POLISH_MIN_STEP && evaluations + DIRECTIONS.len() <= POLISH_EVALUATIONS {
        iterations += 1;
        let mut best: Option<(Vec<f64>, f64)> = None;
        // The last successful move first; the first move that lowers the cost is taken.
        for k in 0..DIRECTIONS.len() {
            let d = DIRECTIONS[(last + k) % DIRECTIONS.len()];
            let y: Vec<f64> = x.iter().zip(d).map(|(v, s)| v + s * h).collect();
            let fy = cost(&y);
            evaluations += 1;
            if fy < fx {
                best = Some((y, fy));
                last = (last + k) % DIRECTIONS.len();
                break;
            }
        }
        match best {
            Some((y, fy)) => (x, fx) = (y, fy),
            None => h *= 0.5,
        }
    }
    nelder_mead::NelderMeadResult {
        x,
        f: fx,
        evaluations,
        iterations,
        converged: h < POLISH_MIN_STEP,
    }
}

/// The 26 moves of [`compass_polish`]: every neighbour of a cube's centre.
const DIRECTIONS: [[f64; 3]; 26] = {
    let mut d = [[0.0; 3]; 26];
    let mut k = 0;
    let mut i = 0;
    while i < 27 {
        if i != 13 {
            d[k] = [
                (i / 9) as f64 - 1.0,
                ((i / 3) % 3) as f64 - 1.0,
                (i % 3) as f64 - 1.0,
            ];
            k += 1;
        }
        i += 1;
    }
    d
};

/// The smallest move of the refinement's polish ([`RefineOptions::polish`]), m.
pub const POLISH_MIN_STEP: f64 = 2e-3;

/// Most cost evaluations of one polish ([`RefineOptions::polish`]).
pub const POLISH_EVALUATIONS: usize = 300;
