//! A scenario's population: its patients drawn or listed, and how their `I_av` are
//! aggregated.

use super::*;

impl Scenario {
    /// The population's patients and aggregate (see [`PopulationSpec`]), checked; `None`
    /// without a `[population]`.
    pub fn population_patients(
        &self,
    ) -> Result<Option<(Vec<PatientSpec>, crate::layout::population::Aggregate)>> {
        use crate::layout::population::Aggregate;
        use rand::SeedableRng;
        use rand_distr::Distribution;
        let Some(p) = &self.population else {
            return Ok(None);
        };
        let bad = |field: &str, reason: String| Error::InvalidInput {
            field: format!("population.{field}"),
            reason,
        };
        let aggregate = match (p.aggregate.as_str(), p.percentile) {
            ("mean", None) => Aggregate::Mean,
            ("min", None) => Aggregate::Min,
            ("percentile", Some(q)) => {
                let a = Aggregate::Percentile(q);
                a.validate()?;
                a
            }
            ("percentile", None) => {
                return Err(bad(
                    "percentile",
                    "aggregate = \"percentile\" needs it".into(),
                ))
            }
            ("mean" | "min", Some(_)) => {
                return Err(bad(
                    "percentile",
                    "only with aggregate = \"percentile\"".into(),
                ))
            }
            (other, _) => {
                return Err(bad(
                    "aggregate",
                    format!("'{other}' is not mean, min or percentile"),
                ))
            }
        };
        let sides = if p.sides.is_empty() {
            vec![self.patient.side]
        } else {
            p.sides.clone()
        };
        let mut patients = Vec::new();
        for &h in &p.heights {
            for &side in &sides {
                patients.push(PatientSpec {
                    height: h,
                    arm_lengths: None,
                    side,
                    mass_kg: None,
                });
            }
        }
        patients.extend(p.patients.iter().cloned());
        if let Some(d) = &p.distribution {
            if !(d.mean.is_finite() && d.sd.is_finite() && d.sd >= 0.0) {
                return Err(bad(
                    "distribution",
                    "mean and sd must be finite, sd >= 0".into(),
                ));
            }
            if !(kinematics::human::HEIGHT_RANGE.0..=kinematics::human::HEIGHT_RANGE.1)
                .contains(&d.mean)
            {
                return Err(bad(
                    "distribution.mean",
                    format!("{} m is outside 1.0-2.3 m", d.mean),
                ));
            }
            if d.count == 0 || d.count > MAX_POPULATION {
                return Err(bad(
                    "distribution.count",
                    format!("{} is not in 1..={MAX_POPULATION}", d.count),
                ));
            }
            let normal = rand_distr::Normal::new(d.mean, d.sd)
                .map_err(|e| bad("distribution", e.to_string()))?;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(d.seed);
            let (lo, hi) = kinematics::human::HEIGHT_RANGE;
            for k in 0..d.count {
                let side = sides[k % sides.len()];
                let h = loop {
                    let h = normal.sample(&mut rng);
                    if (lo..=hi).contains(&h) {
                        break h;
                    }
                };
                patients.push(PatientSpec {
                    height: h,
                    arm_lengths: None,
                    side,
                    mass_kg: None,
                });
            }
        }
        if patients.is_empty() {
            return Err(bad(
                "heights",
                "a population needs heights, patient entries or a distribution".into(),
            ));
        }
        if patients.len() > MAX_POPULATION {
            return Err(bad(
                "heights",
                format!("{} patients; at most {MAX_POPULATION}", patients.len()),
            ));
        }
        for (i, q) in patients.iter().enumerate() {
            let mut one = self.clone();
            one.patient = q.clone();
            one.population = None;
            one.arm()
                .map_err(|e| bad(&format!("patient {i}"), e.to_string()))?;
        }
        Ok(Some((patients, aggregate)))
    }

    /// The population the scenario describes (see [`crate::layout::population`]): one station
    /// per patient, each with its shoulder's offset from the first patient's on the same chair
    /// and the patient-frame furniture moved with it.
    pub fn population(&self) -> Result<Option<crate::layout::population::Population>> {
        use crate::collision::PatientBody;
        use crate::layout::population::{Member, Population};
        let Some((patients, aggregate)) = self.population_patients()? else {
            return Ok(None);
        };
        let reference = &patients[0];
        let at = |p: &PatientSpec| PatientBody::shoulder_over_seat(p.height, p.side);
        let r = at(reference);
        let mut members = Vec::with_capacity(patients.len());
        for p in &patients {
            let offset = at(p) - r;
            let mut one = self.clone();
            one.patient = p.clone();
            one.population = None;
            for o in &mut one.obstacles {
                if o.frame.as_deref().is_none_or(|f| f == "patient") {
                    for k in 0..3 {
                        o.xyz[k] -= offset[k];
                    }
                }
            }
            let label = match p.arm_lengths {
                Some([a, f, h]) => format!("{a}/{f}/{h} m"),
                None => format!("{:.3} m", p.height),
            } + " "
                + p.side.as_str();
            members.push(Member {
                label,
                station: one.station()?,
                offset,
            });
        }
        Ok(Some(Population { members, aggregate }))
    }
}
