//! The global step: I_av over a grid of base positions on candidate planes (thesis §3.7,
//! docs/models.md §7), evaluated in parallel.

use crate::station::{Objective, Scores, Station};
use crate::Result;
use kinematics::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A horizontal plane of candidate base positions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plane {
    /// Name for reports (`I`, `II`, …).
    pub name: String,
    /// Height of the base (m, patient frame).
    pub z: f64,
}

/// The x–y grid of a plane: `lo + i·step` up to `hi` on each axis (Matlab's `lo:step:hi`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// x range (m).
    pub x: (f64, f64),
    /// y range (m).
    pub y: (f64, f64),
    /// Spacing (m).
    pub step: f64,
}

/// Most cells of one plane's grid.
pub const MAX_CELLS_PER_PLANE: usize = 5_000_000;

impl GridSpec {
    /// The x values; an error for a bad range or step, or more than [`MAX_CELLS_PER_PLANE`].
    pub fn xs(&self) -> Result<Vec<f64>> {
        crate::numerics::steps::axis(
            ("grid.x", "grid.step"),
            self.x.0,
            self.x.1,
            self.step,
            MAX_CELLS_PER_PLANE,
        )
    }

    /// The y values (see [`GridSpec::xs`]).
    pub fn ys(&self) -> Result<Vec<f64>> {
        crate::numerics::steps::axis(
            ("grid.y", "grid.step"),
            self.y.0,
            self.y.1,
            self.step,
            MAX_CELLS_PER_PLANE,
        )
    }

    /// The number of cells, checked against [`MAX_CELLS_PER_PLANE`] before anything is built.
    pub fn cells(&self) -> Result<usize> {
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(crate::Error::InvalidInput {
                field: "grid.step".into(),
                reason: format!("{:?} must be a positive number", self.step),
            });
        }
        let nx = crate::numerics::steps::count(
            ("grid.x", "grid.step"),
            self.x.0,
            self.x.1,
            self.step,
            MAX_CELLS_PER_PLANE,
        )?;
        let ny = crate::numerics::steps::count(
            ("grid.y", "grid.step"),
            self.y.0,
            self.y.1,
            self.step,
            MAX_CELLS_PER_PLANE,
        )?;
        crate::numerics::steps::product("grid.step", &[nx, ny], MAX_CELLS_PER_PLANE)
    }
}

/// A region where the robot base may not stand (the thesis's rectangle beside the patient):
/// open intervals on each axis; `I_av := 0` inside.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExclusionBox {
    /// x interval (m).
    pub x: (f64, f64),
    /// y interval (m).
    pub y: (f64, f64),
    /// z interval (m).
    pub z: (f64, f64),
}

impl ExclusionBox {
    /// Whether `p` lies strictly inside.
    pub fn contains(&self, p: &Vector3) -> bool {
        let inside = |v: f64, (lo, hi): (f64, f64)| v > lo && v < hi;
        inside(p.x, self.x) && inside(p.y, self.y) && inside(p.z, self.z)
    }
}

/// One grid cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cell {
    /// Base position (m).
    pub base: [f64; 3],
    /// Both I_av (0 in an exclusion zone).
    pub scores: Scores,
    /// Whether the cell lies in an exclusion zone.
    pub excluded: bool,
    /// Feasibility figures, when the station checks collisions (and the cell is not excluded).
    pub clearance: Option<crate::station::CellClearance>,
}

/// I_av over one plane, cells in the thesis's order (x outer, y inner).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlaneMap {
    /// The plane.
    pub plane: Plane,
    /// x values.
    pub xs: Vec<f64>,
    /// y values.
    pub ys: Vec<f64>,
    /// `xs.len() · ys.len()` cells, index `ix·ys.len() + iy`.
    pub cells: Vec<Cell>,
}

impl PlaneMap {
    /// The cell with the highest objective (the first such in cell order on ties, as Matlab's `max`).
    pub fn best(&self, objective: Objective) -> &Cell {
        let mut best = &self.cells[0];
        for c in &self.cells[1..] {
            if objective.of(c.scores.velocity, c.scores.force)
                > objective.of(best.scores.velocity, best.scores.force)
            {
                best = c;
            }
        }
        best
    }

    /// The `k` best cells by objective (stable order on ties).
    pub fn best_k(&self, objective: Objective, k: usize) -> Vec<&Cell> {
        let mut idx: Vec<usize> = (0..self.cells.len()).collect();
        let val = |c: &Cell| objective.of(c.scores.velocity, c.scores.force);
        idx.sort_by(|&a, &b| val(&self.cells[b]).total_cmp(&val(&self.cells[a])));
        idx.into_iter().take(k).map(|i| &self.cells[i]).collect()
    }
}

impl PlaneMap {
    /// The map as CSV, `x,y,z,velocity,force` (m, the two I_av), cells in order.
    ///
    /// # Errors
    /// [`crate::Error::NonFinite`] for a non-finite value.
    ///
    /// When collisions are checked (any cell has figures), three more columns:
    /// `feasible_poses` (closed poses that keep the margin), `infeasible_poses` (closed poses
    /// inside it, scored 0) and `min_clearance_m` (the smallest clearance over the closed
    /// poses; empty when none closes or the cell is excluded).
    pub fn to_csv(&self) -> Result<String> {
        let checked = self.cells.iter().any(|c| c.clearance.is_some());
        let mut csv = String::from(if checked {
            "x,y,z,velocity,force,feasible_poses,infeasible_poses,min_clearance_m\n"
        } else {
            "x,y,z,velocity,force\n"
        });
        for (k, c) in self.cells.iter().enumerate() {
            let [x, y, z] = c.base;
            let row = [x, y, z, c.scores.velocity, c.scores.force];
            let what = format!("plane {} cell {k}", self.plane.name);
            if !checked {
                crate::numerics::csv::push_row(&mut csv, &row, &what)?;
                continue;
            }
            let mut line = String::new();
            crate::numerics::csv::push_row(&mut line, &row, &what)?;
            line.pop();
            let feasible = c.clearance.map_or(0, |f| f.feasible_poses);
            let infeasible = c.clearance.map_or(0, |f| f.infeasible_poses);
            let min = c
                .clearance
                .and_then(|f| f.min_clearance_m)
                .map_or(String::new(), |m| format!("{m}"));
            csv.push_str(&format!("{line},{feasible},{infeasible},{min}\n"));
        }
        Ok(csv)
    }
}

/// What a layout scores: one patient's station, or a population at the same base.
#[derive(Debug, Clone, Copy)]
pub enum Target<'a> {
    /// One patient.
    Station(&'a Station),
    /// Many patients ([`crate::layout::population`]).
    Population(&'a crate::layout::population::Population),
}

impl Target<'_> {
    /// Whether `base` (the reference patient's frame) lies in an exclusion zone of any patient:
    /// the zones are keep-outs around each patient, so each holds in that patient's own frame
    /// (a population's patient `i` sees the base at `base − offset_i`).
    pub fn excluded(&self, base: &Vector3, exclusions: &[ExclusionBox]) -> bool {
        let inside = |b: &Vector3| exclusions.iter().any(|e| e.contains(b));
        match self {
            Target::Station(_) => inside(base),
            Target::Population(p) => p.members.iter().any(|m| inside(&(base - m.offset))),
        }
    }

    /// `I_av` at `base`.
    pub fn scores(&self, base: &Vector3) -> Result<Scores> {
        match self {
            Target::Station(s) => s.scores(base),
            Target::Population(p) => p.scores(base),
        }
    }

    /// What a grid cell records (see [`Station::cell`]).
    pub fn cell(
        &self,
        base: &Vector3,
        exact_clearance: bool,
    ) -> Result<(Scores, Option<crate::station::CellClearance>)> {
        match self {
            Target::Station(s) => s.cell(base, exact_clearance),
            Target::Population(p) => p.cell(base, exact_clearance),
        }
    }
}

/// I_av at `base`, 0 inside any exclusion zone (of any patient, [`Target::excluded`]).
pub fn scores_at(
    station: Target<'_>,
    base: &Vector3,
    exclusions: &[ExclusionBox],
) -> Result<(Scores, bool)> {
    if station.excluded(base, exclusions) {
        return Ok((
            Scores {
                velocity: 0.0,
                force: 0.0,
            },
            true,
        ));
    }
    Ok((station.scores(base)?, false))
}

/// One grid cell at `base`: [`scores_at`] with the station's feasibility figures (the
/// smallest clearance measured exactly when `exact_clearance`, see [`Station::cell`]).
pub fn cell_at(
    station: Target<'_>,
    base: &Vector3,
    exclusions: &[ExclusionBox],
    exact_clearance: bool,
) -> Result<Cell> {
    let b = [base.x, base.y, base.z];
    if station.excluded(base, exclusions) {
        return Ok(Cell {
            base: b,
            scores: Scores {
                velocity: 0.0,
                force: 0.0,
            },
            excluded: true,
            clearance: None,
        });
    }
    let (scores, clearance) = station.cell(base, exact_clearance)?;
    Ok(Cell {
        base: b,
        scores,
        excluded: false,
        clearance,
    })
}

/// Evaluates every cell of a plane in parallel (rayon's current pool).
///
/// # Behavior
/// Each cell is independent and evaluated by the same pure function, and results are
/// collected in cell order, so the map is identical whatever the number of threads.
/// `progress` is called once per cell, from worker threads.
pub fn map_plane(
    station: Target<'_>,
    plane: &Plane,
    grid: &GridSpec,
    exclusions: &[ExclusionBox],
    exact_clearance: bool,
    progress: &(dyn Fn() + Sync),
) -> Result<PlaneMap> {
    grid.cells()?;
    let (xs, ys) = (grid.xs()?, grid.ys()?);
    let bases: Vec<Vector3> = xs
        .iter()
        .flat_map(|&x| ys.iter().map(move |&y| Vector3::new(x, y, plane.z)))
        .collect();
    let cells = bases
        .par_iter()
        .map(|b| {
            let cell = cell_at(station, b, exclusions, exact_clearance)?;
            progress();
            Ok(cell)
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(PlaneMap {
        plane: plane.clone(),
        xs,
        ys,
        cells,
    })
}
