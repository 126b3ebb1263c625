//! Layouts for a whole patient population (docs/batch.md "Population layouts"): one base for
//! many patients, scored by the mean, the minimum or a percentile of each patient's `I_av` at
//! that base.
//!
//! **Frames.** The patients sit on the same chair, so their shoulders are not at one point: the
//! base is given in the first (reference) patient's frame, and patient `i` sees it at
//! `base − offset_i`, where `offset_i` is the difference of the two exercising shoulders'
//! positions over the seat from the body model ([`PatientBody::shoulder_over_seat`],
//! docs/models.md §10.2). Furniture given in the patient frame moves with the reference frame
//! the same way.
//!
//! [`PatientBody::shoulder_over_seat`]: crate::collision::PatientBody::shoulder_over_seat

use crate::station::{CellClearance, Scores, Station};
use crate::{Error, Result};
use kinematics::Vector3;
use serde::{Deserialize, Serialize};

/// How the patients' indices combine into the population's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Aggregate {
    /// The mean over the patients.
    Mean,
    /// The worst patient's.
    Min,
    /// The `p`-th percentile, nearest rank: the value at rank `⌈p/100 · n⌉` of the `n` values
    /// sorted ascending (`p` in (0, 100]; 100 is the maximum).
    Percentile(f64),
}

impl std::fmt::Display for Aggregate {
    /// `mean`, `min`, or `percentile 90` (the names of the scenario file's `aggregate`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Aggregate::Mean => f.write_str("mean"),
            Aggregate::Min => f.write_str("min"),
            Aggregate::Percentile(p) => write!(f, "percentile {p}"),
        }
    }
}

impl Aggregate {
    /// The aggregate of `values` (not empty).
    ///
    /// # Examples
    /// ```
    /// use optimiser::layout::population::Aggregate;
    /// let v = [0.5, 0.9, 0.7, 0.6];
    /// assert_eq!(Aggregate::Min.of(&v), 0.5);
    /// assert_eq!(Aggregate::Percentile(50.0).of(&v), 0.6);
    /// assert!((Aggregate::Mean.of(&v) - 0.675).abs() < 1e-15);
    /// ```
    pub fn of(self, values: &[f64]) -> f64 {
        match self {
            Aggregate::Mean => values.iter().sum::<f64>() / values.len() as f64,
            Aggregate::Min => values.iter().copied().fold(f64::INFINITY, f64::min),
            Aggregate::Percentile(p) => {
                let mut v = values.to_vec();
                v.sort_by(f64::total_cmp);
                let rank = ((p / 100.0) * v.len() as f64).ceil().max(1.0) as usize;
                v[rank.min(v.len()) - 1]
            }
        }
    }

    /// Checks a percentile's `p`.
    pub fn validate(&self) -> Result<()> {
        if let Aggregate::Percentile(p) = *self {
            if !(p.is_finite() && p > 0.0 && p <= 100.0) {
                return Err(Error::InvalidInput {
                    field: "population.percentile".into(),
                    reason: format!("{p} is not in (0, 100]"),
                });
            }
        }
        Ok(())
    }
}

/// One patient of a population.
#[derive(Debug, Clone)]
pub struct Member {
    /// For reports: height and side, or the measured lengths.
    pub label: String,
    /// The patient's station.
    pub station: Station,
    /// Where this patient's exercising shoulder is relative to the reference patient's (m):
    /// the patient sees the base at `base − offset`.
    pub offset: Vector3,
}

/// The patients a layout serves and how their indices combine.
#[derive(Debug, Clone)]
pub struct Population {
    /// The patients, the reference first.
    pub members: Vec<Member>,
    /// How their indices combine.
    pub aggregate: Aggregate,
}

impl Population {
    /// Every patient's `I_av` at `base` (reference frame).
    pub fn each(&self, base: &Vector3) -> Result<Vec<Scores>> {
        self.members
            .iter()
            .map(|m| m.station.scores(&(base - m.offset)))
            .collect()
    }

    /// The population's `I_av` at `base`: each index aggregated over the patients.
    pub fn scores(&self, base: &Vector3) -> Result<Scores> {
        let each = self.each(base)?;
        Ok(self.combine(&each))
    }

    fn combine(&self, each: &[Scores]) -> Scores {
        let v: Vec<f64> = each.iter().map(|s| s.velocity).collect();
        let f: Vec<f64> = each.iter().map(|s| s.force).collect();
        Scores {
            velocity: self.aggregate.of(&v),
            force: self.aggregate.of(&f),
        }
    }

    /// What a grid cell records for the population (see [`Station::cell`]): the aggregated
    /// scores, and with collisions the poses summed over the patients and the smallest
    /// clearance of any.
    pub fn cell(
        &self,
        base: &Vector3,
        exact_clearance: bool,
    ) -> Result<(Scores, Option<CellClearance>)> {
        let mut each = Vec::with_capacity(self.members.len());
        let mut clearance: Option<CellClearance> = None;
        for m in &self.members {
            let (s, c) = m.station.cell(&(base - m.offset), exact_clearance)?;
            each.push(s);
            if let Some(c) = c {
                clearance = Some(match clearance {
                    None => c,
                    Some(a) => CellClearance {
                        feasible_poses: a.feasible_poses + c.feasible_poses,
                        infeasible_poses: a.infeasible_poses + c.infeasible_poses,
                        min_clearance_m: match (a.min_clearance_m, c.min_clearance_m) {
                            (Some(x), Some(y)) => Some(x.min(y)),
                            (x, y) => x.or(y),
                        },
                    },
                });
            }
        }
        Ok((self.combine(&each), clearance))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_take_the_nearest_rank() {
        let v = [3.0, 1.0, 2.0, 5.0, 4.0];
        assert_eq!(Aggregate::Percentile(100.0).of(&v), 5.0);
        assert_eq!(Aggregate::Percentile(20.0).of(&v), 1.0);
        assert_eq!(Aggregate::Percentile(21.0).of(&v), 2.0);
        assert_eq!(Aggregate::Percentile(0.1).of(&v), 1.0);
        assert!(Aggregate::Percentile(0.0).validate().is_err());
        assert!(Aggregate::Percentile(101.0).validate().is_err());
    }
}
