//! What a layout optimisation reports: each plane's optima (grid and refined) with their
//! collision and torque figures, and, for a population, every patient at the population's
//! optima against their own. `rehab-layout optimise --json` prints a [`LayoutSummary`];
//! the Python package returns the same.

use crate::layout::population::{Aggregate, Population};
use crate::layout::{self, LayoutProblem, Optimum, PlaneResult, Scenario};
use crate::station::Station;
use crate::Result;
use serde::Serialize;
use std::collections::BTreeMap;

/// A layout optimisation's report (the `optimise --json` document).
///
/// # Examples
/// ```
/// use optimiser::layout::{self, summary::LayoutSummary, Scenario};
/// let mut scenario = Scenario::thesis();
/// scenario.refine.enabled = false;
/// scenario.grid.step = 0.3;
/// let setup = scenario.layout_setup().unwrap();
/// let problem = scenario.layout_problem(&setup);
/// let results = layout::optimise(&problem).unwrap();
/// let summary = LayoutSummary::new(&scenario, &problem, &results, 0.0).unwrap();
/// assert_eq!(summary.planes[0].name, "I");
/// let best = &summary.planes[0].grid["force"];
/// // The grid optimum is the best cell: no evaluated cell of plane I beats it.
/// assert!(results[0].map.cells.iter().all(|c| c.scores.force <= best.value));
/// ```
#[derive(Debug, Serialize)]
pub struct LayoutSummary<'a> {
    /// The scenario as run.
    pub scenario: &'a Scenario,
    /// One entry per plane.
    pub planes: Vec<PlaneSummary>,
    /// With a `[population]`: every patient at each chosen base, against their own optimum.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub population: Option<PopulationSummary>,
    /// Wall-clock time of the optimisation (s).
    pub elapsed_s: f64,
}

/// One plane's optima, by objective name.
#[derive(Debug, Serialize)]
pub struct PlaneSummary {
    /// The plane's name.
    pub name: String,
    /// Its height (m).
    pub z: f64,
    /// The best grid cell per objective.
    pub grid: BTreeMap<String, OptimumSummary>,
    /// The refined optimum per objective (empty when the refinement is off).
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub refined: BTreeMap<String, OptimumSummary>,
}

/// One optimum with the feasibility figures of the checks the station runs.
#[derive(Debug, Clone, Serialize)]
pub struct OptimumSummary {
    /// Base position (m).
    pub base: [f64; 3],
    /// The objective's value.
    pub value: f64,
    /// I_av, velocity.
    pub velocity: f64,
    /// I_av, force.
    pub force: f64,
    /// Function evaluations of the refinement (refined optima only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub evaluations: Option<usize>,
    /// Closed poses that keep the clearance margin, when collisions are checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feasible_poses: Option<usize>,
    /// Closed poses inside the margin (scored 0), when collisions are checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub infeasible_poses: Option<usize>,
    /// The smallest clearance over the closed poses (m), when collisions are checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_clearance_m: Option<f64>,
    /// The nearest pair at the pose of the smallest clearance.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nearest: Option<[String; 2]>,
    /// Every closed pose lost to the patient's hand (the handle's length is the fix).
    #[serde(skip)]
    pub blocked_by_the_hand: bool,
    /// The smallest torque margin over the closed poses, when torques are checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_torque_margin: Option<f64>,
    /// The pose and the joint with that margin.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque_limited_by: Option<[String; 2]>,
    /// Closed poses beyond a torque limit (scored 0), when torques are checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque_limited_poses: Option<usize>,
}

impl OptimumSummary {
    /// The optimum, with its feasibility figures when `station` checks collisions or torques
    /// (one more evaluation of the base).
    pub fn new(o: &Optimum, station: &Station) -> Result<Self> {
        let mut out = Self {
            base: o.base,
            value: o.value,
            velocity: o.scores.velocity,
            force: o.scores.force,
            evaluations: o.evaluations,
            feasible_poses: None,
            infeasible_poses: None,
            min_clearance_m: None,
            nearest: None,
            blocked_by_the_hand: false,
            min_torque_margin: None,
            torque_limited_by: None,
            torque_limited_poses: None,
        };
        if station.collisions().is_none() && station.torques().is_none() {
            return Ok(out);
        }
        let e = station.evaluate(&kinematics::Vector3::from(o.base))?;
        if station.torques().is_some() {
            out.min_torque_margin = e.least_torque_margin().map(|(_, t)| t.margin);
            out.torque_limited_by = e
                .least_torque_margin()
                .map(|(p, t)| [p.label.to_string(), t.limiting_joint.clone()]);
            out.torque_limited_poses = Some(e.torque_limited_poses());
        }
        if station.collisions().is_some() {
            out.feasible_poses = Some(e.feasible_poses());
            out.infeasible_poses = Some(e.infeasible_poses());
            out.min_clearance_m = e.min_clearance();
            out.nearest = e.nearest().map(|(_, c)| [c.robot.clone(), c.other.clone()]);
            out.blocked_by_the_hand = e.every_pose_blocked_by_the_hand();
        }
        Ok(out)
    }
}

impl PlaneSummary {
    /// The plane's optima from its result.
    pub fn new(p: &PlaneResult, station: &Station) -> Result<Self> {
        let mut grid = BTreeMap::new();
        let mut refined = BTreeMap::new();
        for o in &p.objectives {
            grid.insert(o.name.clone(), OptimumSummary::new(&o.grid, station)?);
            if let Some(r) = &o.refined {
                refined.insert(o.name.clone(), OptimumSummary::new(r, station)?);
            }
        }
        Ok(Self {
            name: p.map.plane.name.clone(),
            z: p.map.plane.z,
            grid,
            refined,
        })
    }
}

/// Every patient of a population at the population's optima.
#[derive(Debug, Serialize)]
pub struct PopulationSummary {
    /// How the patients' indices were combined.
    pub aggregate: Aggregate,
    /// One entry per patient.
    pub patients: Vec<PatientSummary>,
}

/// One patient of a population.
#[derive(Debug, Serialize)]
pub struct PatientSummary {
    /// The patient's label.
    pub label: String,
    /// Where this patient's shoulder is relative to the reference's (m).
    pub offset: [f64; 3],
    /// Per plane and objective: the patient's value at the population's base, their own
    /// optimum on that plane, and the loss (own − at the base).
    pub results: Vec<PatientResult>,
}

/// One patient on one plane for one objective.
#[derive(Debug, Serialize)]
pub struct PatientResult {
    /// The plane's name.
    pub plane: String,
    /// The objective's name.
    pub objective: String,
    /// The patient's value at the population's optimum.
    pub at_base: f64,
    /// The patient's own optimum by the same search.
    pub own_optimum: f64,
    /// `own_optimum − at_base`.
    pub loss: f64,
}

impl<'a> LayoutSummary<'a> {
    /// The report of `results`, the optimisation of `problem` built from `scenario`: each plane
    /// with the checks of the problem's station (the population's reference patient's), and,
    /// with a population, every patient's figures ([`PopulationSummary::new`], one layout per
    /// patient in rayon's current pool); `elapsed_s` is the time the optimisation took.
    pub fn new(
        scenario: &'a Scenario,
        problem: &LayoutProblem<'_>,
        results: &[PlaneResult],
        elapsed_s: f64,
    ) -> Result<Self> {
        let population = match problem.population {
            Some(p) => Some(PopulationSummary::new(p, problem, results)?),
            None => None,
        };
        Ok(Self {
            scenario,
            planes: results
                .iter()
                .map(|p| PlaneSummary::new(p, problem.station))
                .collect::<Result<_>>()?,
            population,
            elapsed_s,
        })
    }
}

impl PopulationSummary {
    /// Every patient's value at the population's optima, and their own optimum (one layout
    /// optimisation per patient, in rayon's current pool).
    pub fn new(
        pop: &Population,
        problem: &LayoutProblem<'_>,
        results: &[PlaneResult],
    ) -> Result<Self> {
        let mut patients = Vec::with_capacity(pop.members.len());
        for m in &pop.members {
            let own_problem = LayoutProblem {
                station: &m.station,
                population: None,
                planes: problem.planes.clone(),
                grid: problem.grid,
                exclusions: problem.exclusions.clone(),
                objectives: problem.objectives.clone(),
                refine: problem.refine,
                clearance_figures: false,
            };
            let own = layout::optimise(&own_problem)?;
            let mut rows = Vec::new();
            for (p, mine) in results.iter().zip(&own) {
                for (o, mo) in p.objectives.iter().zip(&mine.objectives) {
                    let best = o.refined.as_ref().unwrap_or(&o.grid);
                    let base = kinematics::Vector3::from(best.base) - m.offset;
                    let s = m.station.scores(&base)?;
                    let at_base = o.objective.of(s.velocity, s.force);
                    let own_optimum = mo.refined.as_ref().unwrap_or(&mo.grid).value;
                    rows.push(PatientResult {
                        plane: p.map.plane.name.clone(),
                        objective: o.name.clone(),
                        at_base,
                        own_optimum,
                        loss: own_optimum - at_base,
                    });
                }
            }
            patients.push(PatientSummary {
                label: m.label.clone(),
                offset: [m.offset.x, m.offset.y, m.offset.z],
                results: rows,
            });
        }
        Ok(Self {
            aggregate: pop.aggregate,
            patients,
        })
    }
}
