//! One case run: the layout optimisation of its scenario, or its evaluation at the study's
//! bases, as one row of `cases.jsonl`.

use super::{Case, CaseParams, Study};
use crate::layout;
use crate::Result;
use kinematics::Vector3;
use serde::{Deserialize, Serialize};

/// One objective's optimum on one plane of a case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseOptimum {
    /// Plane name.
    pub plane: String,
    /// Objective name.
    pub objective: String,
    /// The refined optimum's base (the grid's when not refined), m.
    pub base: [f64; 3],
    /// Its objective value (I_av).
    pub value: f64,
    /// The best grid cell's value.
    pub grid_value: f64,
    /// Closed poses keeping the margin at the optimum, when collisions are checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feasible_poses: Option<usize>,
    /// The smallest clearance at the optimum (m), when collisions are checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_clearance_m: Option<f64>,
}

/// A case evaluated at one of the study's bases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseEvaluation {
    /// The base (m).
    pub base: [f64; 3],
    /// Velocity I_av.
    pub velocity: f64,
    /// Force I_av.
    pub force: f64,
    /// Poses the robot closes.
    pub closed_poses: usize,
    /// Closed poses keeping the margin, when collisions are checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feasible_poses: Option<usize>,
    /// The smallest clearance (m), when collisions are checked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_clearance_m: Option<f64>,
}

/// A finished case: one row of `cases.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// The study's hash.
    pub study: String,
    /// The case's id.
    pub case_id: String,
    /// Its index in the study.
    pub index: usize,
    /// Its parameters.
    pub params: CaseParams,
    /// Per plane and objective, in the scenario's order (empty when the study gives bases).
    #[serde(default)]
    pub optima: Vec<CaseOptimum>,
    /// At each of the study's bases, when it gives them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub evaluations: Vec<CaseEvaluation>,
    /// Wall time of the case (s): the only field that differs between runs.
    pub time_s: f64,
}

/// Runs case `case` of `study`: the layout optimisation of its scenario (rayon's current pool).
///
/// # Errors
/// The scenario's, the station's and the optimisation's errors.
pub fn run_case(study: &Study, case: &Case) -> Result<CaseResult> {
    let start = std::time::Instant::now();
    let scenario = study.case_scenario(case)?;
    let station = scenario.station()?;
    if let Some(bases) = &study.bases {
        let mut evaluations = Vec::with_capacity(bases.len());
        for b in bases {
            let e = station.evaluate(&Vector3::from(*b))?;
            let checked = station.collisions().is_some();
            evaluations.push(CaseEvaluation {
                base: *b,
                velocity: e.scores.velocity,
                force: e.scores.force,
                closed_poses: e.poses.iter().filter(|p| p.closed).count(),
                feasible_poses: checked.then(|| e.feasible_poses()),
                min_clearance_m: e.min_clearance(),
            });
        }
        return Ok(CaseResult {
            study: study.hash.clone(),
            case_id: case.id.clone(),
            index: case.index,
            params: case.params.clone(),
            optima: Vec::new(),
            evaluations,
            time_s: start.elapsed().as_secs_f64(),
        });
    }
    let problem = scenario.problem(&station);
    let planes = layout::optimise(&problem)?;
    let mut optima = Vec::new();
    for p in &planes {
        for o in &p.objectives {
            let best = o.refined.as_ref().unwrap_or(&o.grid);
            let (feasible_poses, min_clearance_m) = if station.collisions().is_some() {
                let e = station.evaluate(&Vector3::from(best.base))?;
                (Some(e.feasible_poses()), e.min_clearance())
            } else {
                (None, None)
            };
            optima.push(CaseOptimum {
                plane: p.map.plane.name.clone(),
                objective: o.name.clone(),
                base: best.base,
                value: best.value,
                grid_value: o.grid.value,
                feasible_poses,
                min_clearance_m,
            });
        }
    }
    Ok(CaseResult {
        study: study.hash.clone(),
        case_id: case.id.clone(),
        index: case.index,
        params: case.params.clone(),
        optima,
        evaluations: Vec::new(),
        time_s: start.elapsed().as_secs_f64(),
    })
}
