//! A scenario's checks, section by section: every message names the file and the field.

use super::*;

/// `e` with its field prefixed by the file it came from (`origin: field`).
fn in_file(origin: &str) -> impl Fn(Error) -> Error + '_ {
    move |e| match e {
        Error::InvalidInput { field, reason } => Error::InvalidInput {
            field: format!("{origin}: {field}"),
            reason,
        },
        other => other,
    }
}

/// An error on `field`.
fn bad(field: impl Into<String>, reason: String) -> Error {
    Error::InvalidInput {
        field: field.into(),
        reason,
    }
}

impl Scenario {
    /// Checks every section; the first problem is the error, naming `origin` and the field.
    pub(super) fn validate(&self, origin: &str) -> Result<()> {
        let at = in_file(origin);
        self.arm().map_err(|e| at(bad("patient", e.to_string())))?;
        self.grid().cells().map_err(&at)?;
        self.validate_planes().map_err(&at)?;
        self.validate_station().map_err(&at)?;
        self.collision_spec().map_err(&at)?;
        self.validate_loads().map_err(&at)?;
        self.validate_check().map_err(&at)?;
        if self.population.is_some() {
            self.population_patients().map_err(&at)?;
        }
        self.validate_objectives().map_err(&at)?;
        let refine = self.refine_options();
        refine.validate().map_err(&at)?;
        crate::layout::search::check_work(
            self.planes.len(),
            self.grid().cells().map_err(&at)?,
            self.objectives.len(),
            self.refine.enabled.then_some(&refine),
        )
        .map_err(&at)
    }

    /// At least one plane, each with one finite height and its own name; exclusion boxes with
    /// min ≤ max.
    fn validate_planes(&self) -> Result<()> {
        if self.planes.is_empty() {
            return Err(bad("plane", "at least one [[plane]] is needed".into()));
        }
        for (i, p) in self.planes.iter().enumerate() {
            match (p.z, p.z_arm_lengths) {
                (Some(z), None) | (None, Some(z)) if z.is_finite() => {}
                _ => {
                    return Err(bad(
                        format!("plane[{i}] ('{}')", p.name),
                        "give exactly one finite z or z_arm_lengths".into(),
                    ))
                }
            }
            if self.planes[..i].iter().any(|q| q.name == p.name) {
                return Err(bad(
                    format!("plane[{i}].name"),
                    format!("'{}' is used twice", p.name),
                ));
            }
        }
        for (i, b) in self.exclusions.iter().enumerate() {
            for (axis, r) in [("x", b.x), ("y", b.y), ("z", b.z)] {
                if r[0].is_nan() || r[1].is_nan() || r[0] > r[1] {
                    return Err(bad(
                        format!("exclusion[{i}].{axis}"),
                        format!("{r:?} must have min <= max"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The robot seed, the handle's length and the closure tolerance.
    fn validate_station(&self) -> Result<()> {
        if let Some(seed) = &self.station.robot_seed_deg {
            if seed.is_empty() || !seed.iter().all(|v| v.is_finite()) {
                return Err(bad(
                    "station.robot_seed_deg",
                    "must be finite angles, one per robot joint".into(),
                ));
            }
        }
        let l = self.robot.handle_length_m;
        let max = crate::collision::MAX_HANDLE_LENGTH_M;
        if !(l.is_finite() && (0.0..=max).contains(&l)) {
            return Err(bad(
                "robot.handle_length_m",
                format!("{l} must be a length in [0, {max}] m"),
            ));
        }
        let c = self.station.closure_tolerance_m;
        if !(c.is_finite() && c > 0.0 && c <= MAX_CLOSURE_TOLERANCE_M) {
            return Err(bad(
                "station.closure_tolerance_m",
                format!("{c} must be a number in (0, {MAX_CLOSURE_TOLERANCE_M}] m"),
            ));
        }
        Ok(())
    }

    /// The loads' values always (a bad entry is never silent); against the robot when torques
    /// are checked (`station.torque`, `check.min_torque_margin`).
    fn validate_loads(&self) -> Result<()> {
        if let Some(p) = &self.population {
            for (i, patient) in p.patients.iter().enumerate() {
                if let Some(m) = patient.mass_kg {
                    kinematics::limb_load::check_body_mass(m).map_err(|e| {
                        bad(format!("population.patient[{i}].mass_kg"), e.to_string())
                    })?;
                }
            }
        }
        let spec = self.load_spec();
        let torques = self.station.torque == CheckMode::Check
            || self
                .check
                .as_ref()
                .is_some_and(|c| c.min_torque_margin.is_some());
        if !torques {
            return spec.validate_values();
        }
        let robot = crate::collision::with_handle(self.robot_chain()?, self.robot.handle_length_m)?;
        spec.validate(&robot, self.rated_payload_kg())
    }

    /// A `[check]`: a finite base, bars in [0, 1] (at least one), valid patients.
    fn validate_check(&self) -> Result<()> {
        let Some(c) = &self.check else {
            return Ok(());
        };
        if !c.base.iter().all(|v| v.is_finite()) {
            return Err(bad("check.base", "must be three finite numbers".into()));
        }
        for (name, v, hi) in [
            ("check.min_index", c.min_index, 1.0),
            ("check.min_closed_fraction", c.min_closed_fraction, 1.0),
            ("check.min_clearance_m", c.min_clearance_m, 1.0),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && (0.0..=hi).contains(&v)) {
                    return Err(bad(name, format!("{v} is not in [0, {hi}]")));
                }
            }
        }
        if let Some(v) = c.min_torque_margin {
            if !(v.is_finite() && (-1.0..=1.0).contains(&v)) {
                return Err(bad(
                    "check.min_torque_margin",
                    format!("{v} is not in [-1, 1]"),
                ));
            }
        }
        if c.min_index.is_none()
            && c.min_closed_fraction.is_none()
            && c.min_clearance_m.is_none()
            && c.min_torque_margin.is_none()
        {
            return Err(bad(
                "check",
                "give at least one of min_index, min_closed_fraction, min_clearance_m, \
                 min_torque_margin"
                    .into(),
            ));
        }
        for (i, p) in c.patients.iter().enumerate() {
            let mut one = self.clone();
            one.patient = p.clone();
            one.arm()
                .map_err(|e| bad(format!("check.patient[{i}]"), e.to_string()))?;
            one.load_spec()
                .validate_values()
                .map_err(|e| bad(format!("check.patient[{i}]"), e.to_string()))?;
        }
        Ok(())
    }

    /// At least one objective; a weight for `weighted` only, in [0, 1].
    fn validate_objectives(&self) -> Result<()> {
        if self.objectives.is_empty() {
            return Err(bad("objectives", "at least one objective is needed".into()));
        }
        for (i, o) in self.objectives.iter().enumerate() {
            match (o.kind.as_str(), o.weight) {
                ("velocity" | "force", None) => {}
                ("weighted", Some(w)) if (0.0..=1.0).contains(&w) => {}
                ("weighted", _) => {
                    return Err(bad(
                        format!("objectives[{i}].weight"),
                        "weighted needs a weight in [0, 1]".into(),
                    ))
                }
                ("velocity" | "force", Some(_)) => {
                    return Err(bad(
                        format!("objectives[{i}].weight"),
                        "only for kind = \"weighted\"".into(),
                    ))
                }
                (k, _) => {
                    return Err(bad(
                        format!("objectives[{i}].kind"),
                        format!("'{k}' is not velocity, force or weighted"),
                    ))
                }
            }
        }
        Ok(())
    }
}
