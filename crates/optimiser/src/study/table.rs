//! `cases.csv`: a study's rows flattened, one column per plane × objective figure (or per
//! evaluated base), the case's parameters first and its wall time last.

use super::{CaseResult, Study};
use crate::Result;

/// The CSV columns: the optima of planes × objectives `keys`, or the evaluations at `bases`
/// bases (a study that gives bases).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Columns {
    /// `(plane, objective)` pairs, in order.
    pub keys: Vec<(String, String)>,
    /// How many evaluated bases.
    pub bases: usize,
}

const OPTIMUM_COLUMNS: [&str; 7] = [
    "x",
    "y",
    "z",
    "iav",
    "grid_iav",
    "feasible_poses",
    "min_clearance_m",
];

const EVALUATION_COLUMNS: [&str; 8] = [
    "x",
    "y",
    "z",
    "velocity",
    "force",
    "closed_poses",
    "feasible_poses",
    "min_clearance_m",
];

impl Columns {
    /// The study's columns: the first case's planes × objectives, or its bases.
    ///
    /// # Errors
    /// The first case's scenario errors.
    pub fn of_study(study: &Study) -> Result<Self> {
        if let Some(b) = &study.bases {
            return Ok(Self {
                keys: Vec::new(),
                bases: b.len(),
            });
        }
        let Some(first) = study.cases.first() else {
            return Ok(Self::default());
        };
        let s = study.case_scenario(first)?;
        Ok(Self {
            keys: s
                .planes
                .iter()
                .flat_map(|p| {
                    s.objectives
                        .iter()
                        .map(move |o| (p.name.clone(), o.kind.clone()))
                })
                .collect(),
            bases: 0,
        })
    }

    /// These columns widened to hold every row's planes × objectives and evaluations.
    pub fn widened(&self, rows: &[CaseResult]) -> Self {
        let mut out = self.clone();
        for r in rows {
            for o in &r.optima {
                let k = (o.plane.clone(), o.objective.clone());
                if !out.keys.contains(&k) {
                    out.keys.push(k);
                }
            }
            out.bases = out.bases.max(r.evaluations.len());
        }
        out
    }

    /// The header line (no newline).
    pub fn header(&self) -> String {
        let mut h = String::from(
            "case_id,index,scenario,robot,side,height,arm_lengths,ik_policy,human_ik,clearance_m",
        );
        for (plane, objective) in &self.keys {
            let p = field(&format!("{plane}_{objective}"));
            for col in OPTIMUM_COLUMNS {
                h.push_str(&format!(",{p}_{col}"));
            }
        }
        for k in 0..self.bases {
            for col in EVALUATION_COLUMNS {
                h.push_str(&format!(",base{k}_{col}"));
            }
        }
        h.push_str(",time_s");
        h
    }

    /// One row's line (no newline).
    pub fn row(&self, r: &CaseResult) -> String {
        let p = &r.params;
        let opt = |v: Option<String>| v.unwrap_or_default();
        let mut cells = vec![
            r.case_id.clone(),
            r.index.to_string(),
            field(&opt(p.scenario.as_ref().map(|s| s.display().to_string()))),
            field(&opt(p.robot.clone())),
            opt(p.side.map(|s| s.as_str().to_string())),
            opt(p.height.map(|h| h.to_string())),
            field(&opt(p
                .arm_lengths
                .map(|l| format!("{} {} {}", l[0], l[1], l[2])))),
            opt(p.ik_policy.map(|k| k.as_str().to_string())),
            opt(p.human_ik.map(|m| m.as_str().to_string())),
            opt(p.clearance_m.map(|c| c.to_string())),
        ];
        for (plane, objective) in &self.keys {
            match r
                .optima
                .iter()
                .find(|o| &o.plane == plane && &o.objective == objective)
            {
                Some(o) => {
                    cells.extend(o.base.iter().map(|v| v.to_string()));
                    cells.push(o.value.to_string());
                    cells.push(o.grid_value.to_string());
                    cells.push(opt(o.feasible_poses.map(|f| f.to_string())));
                    cells.push(opt(o.min_clearance_m.map(|c| c.to_string())));
                }
                None => cells.extend(std::iter::repeat_n(String::new(), OPTIMUM_COLUMNS.len())),
            }
        }
        for k in 0..self.bases {
            match r.evaluations.get(k) {
                Some(e) => {
                    cells.extend(e.base.iter().map(|v| v.to_string()));
                    cells.push(e.velocity.to_string());
                    cells.push(e.force.to_string());
                    cells.push(e.closed_poses.to_string());
                    cells.push(opt(e.feasible_poses.map(|f| f.to_string())));
                    cells.push(opt(e.min_clearance_m.map(|c| c.to_string())));
                }
                None => cells.extend(std::iter::repeat_n(String::new(), EVALUATION_COLUMNS.len())),
            }
        }
        cells.push(r.time_s.to_string());
        cells.join(",")
    }

    /// The whole file for `rows`: the header and one line per row.
    pub fn text(&self, rows: &[CaseResult]) -> String {
        let mut text = self.header();
        text.push('\n');
        for r in rows {
            text.push_str(&self.row(r));
            text.push('\n');
        }
        text
    }
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
