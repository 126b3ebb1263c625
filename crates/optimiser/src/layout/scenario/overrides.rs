//! Changes to a scenario by name, as a program other than the CLI gives them (the Python
//! package's keyword arguments): a key of `[patient]`, `[robot]` or `[station]` by its name
//! in the file, a whole top-level section, or one of the CLI's two shorthands, `robot` (the
//! preset, replacing a URDF robot) and `height` (clearing measured arm lengths).

use super::{PatientSpec, RobotSpec, Scenario, StationSpec};
use crate::{Error, Result};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// Where each override key lands: the section of the scenario file whose key it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OverrideTarget {
    /// A key of `[patient]`.
    Patient,
    /// A key of `[robot]`.
    Robot,
    /// A key of `[station]`.
    Station,
    /// A whole top-level section or value (`grid`, `plane`, `exclusion`, …).
    Section,
}

/// Every key [`Scenario::with_overrides`] takes, with its section. `robot` is the preset's
/// name (as `--robot`), `height` the patient's height (as `--height`, clearing `arm_lengths`).
pub const OVERRIDE_KEYS: &[(&str, OverrideTarget)] = {
    use OverrideTarget::*;
    &[
        ("height", Patient),
        ("arm_lengths", Patient),
        ("side", Patient),
        ("mass_kg", Patient),
        ("robot", Robot),
        ("preset", Robot),
        ("handle_length_m", Robot),
        ("urdf", Robot),
        ("root_link", Robot),
        ("tip_link", Robot),
        ("ik_policy", Station),
        ("convention", Station),
        ("closure_tolerance_m", Station),
        ("human_q", Station),
        ("human_ik", Station),
        ("collision", Station),
        ("clearance_m", Station),
        ("robot_seed_deg", Station),
        ("torque", Station),
        ("limb_support", Station),
        ("exercise_force_n", Station),
        ("payload_kg", Station),
        ("payload_com_m", Station),
        ("torque_limit_nm", Station),
        ("name", Section),
        ("grid", Section),
        ("plane", Section),
        ("exclusion", Section),
        ("obstacle", Section),
        ("objectives", Section),
        ("refine", Section),
        ("check", Section),
        ("population", Section),
    ]
};

impl Scenario {
    /// This scenario with `overrides` applied in order, then checked as a scenario file is.
    /// A value of `None` removes the key (its default applies). Keys: [`OVERRIDE_KEYS`].
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the key: an unknown key, a value of the wrong type, or
    /// a scenario the changes make invalid.
    ///
    /// # Examples
    /// ```
    /// use optimiser::layout::Scenario;
    /// let s = Scenario::thesis()
    ///     .with_overrides(&[
    ///         ("robot".into(), Some(toml::Value::from("panda"))),
    ///         ("ik_policy".into(), Some(toml::Value::from("best"))),
    ///         ("height".into(), Some(toml::Value::from(1.85))),
    ///     ])
    ///     .unwrap();
    /// assert_eq!(s.robot.preset, "panda");
    /// assert_eq!(s.patient.height, 1.85);
    /// assert!(Scenario::thesis().with_overrides(&[("hieght".into(), None)]).is_err());
    /// ```
    pub fn with_overrides(&self, overrides: &[(String, Option<toml::Value>)]) -> Result<Self> {
        let mut s = self.clone();
        for (key, value) in overrides {
            s.apply(key, value.clone())?;
        }
        s.validate("overrides")?;
        Ok(s)
    }

    fn apply(&mut self, key: &str, value: Option<toml::Value>) -> Result<()> {
        let Some(&(_, target)) = OVERRIDE_KEYS.iter().find(|(k, _)| *k == key) else {
            let known: Vec<&str> = OVERRIDE_KEYS.iter().map(|(k, _)| *k).collect();
            return Err(Error::InvalidInput {
                field: key.into(),
                reason: format!("not a scenario key; known: {}", known.join(", ")),
            });
        };
        match target {
            OverrideTarget::Patient => {
                if key == "height" {
                    // As `--height`: the height's lengths replace measured ones.
                    self.patient.arm_lengths = None;
                }
                self.patient = with_key::<PatientSpec>(&self.patient, key, key, value)?;
            }
            OverrideTarget::Robot => {
                let field = if key == "robot" {
                    self.robot.urdf = None;
                    "preset"
                } else {
                    key
                };
                self.robot = with_key::<RobotSpec>(&self.robot, field, key, value)?;
            }
            OverrideTarget::Station => {
                self.station = with_key::<StationSpec>(&self.station, key, key, value)?;
            }
            OverrideTarget::Section => {
                // Read the section alone, as a scenario holding nothing else (the rest of this
                // one is not written out, so nothing else is touched).
                let mut alone = toml::Table::new();
                set(&mut alone, key, value);
                let read: Scenario = from_table(alone, key)?;
                match key {
                    "name" => self.name = read.name,
                    "grid" => self.grid = read.grid,
                    "plane" => self.planes = read.planes,
                    "exclusion" => self.exclusions = read.exclusions,
                    "obstacle" => self.obstacles = read.obstacles,
                    "objectives" => self.objectives = read.objectives,
                    "refine" => self.refine = read.refine,
                    "check" => self.check = read.check,
                    "population" => self.population = read.population,
                    _ => {
                        return Err(Error::InvalidInput {
                            field: key.into(),
                            reason: "not a section of a scenario".into(),
                        })
                    }
                }
            }
        }
        Ok(())
    }
}

/// `section` with `field` set to `value` (removed for `None`), read back through its own
/// deserializer, so that the file's rules apply; errors name `key`.
fn with_key<T: Serialize + DeserializeOwned>(
    section: &T,
    field: &str,
    key: &str,
    value: Option<toml::Value>,
) -> Result<T> {
    let mut table = to_table(section, key)?;
    set(&mut table, field, value);
    from_table(table, key)
}

fn set(table: &mut toml::Table, field: &str, value: Option<toml::Value>) {
    match value {
        Some(v) => {
            table.insert(field.to_string(), v);
        }
        None => {
            table.remove(field);
        }
    }
}

fn to_table<T: Serialize>(value: &T, key: &str) -> Result<toml::Table> {
    toml::Table::try_from(value).map_err(|e| Error::InvalidInput {
        field: key.into(),
        reason: format!("the scenario cannot be changed here: {e}"),
    })
}

fn from_table<T: DeserializeOwned>(table: toml::Table, key: &str) -> Result<T> {
    T::deserialize(table).map_err(|e| Error::InvalidInput {
        field: key.into(),
        reason: e.message().to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: impl Into<toml::Value>) -> Option<toml::Value> {
        Some(x.into())
    }

    #[test]
    fn every_section_key_is_a_field_of_its_section() {
        // A scenario with every optional field set serializes every key of its sections.
        let mut s = Scenario::thesis();
        s.patient.mass_kg = Some(70.0);
        s.patient.arm_lengths = Some([0.3, 0.25, 0.1]);
        s.robot.urdf = Some("r.urdf".into());
        s.robot.root_link = Some("a".into());
        s.robot.tip_link = Some("b".into());
        s.station.human_q = Some("q.csv".into());
        s.station.robot_seed_deg = Some(vec![0.0; 6]);
        s.station.torque_limit_nm = Some(vec![1.0; 6]);
        let keys = |t: toml::Table| t.keys().cloned().collect::<Vec<_>>();
        let mut fields: Vec<String> = [
            keys(toml::Table::try_from(&s.patient).unwrap()),
            keys(toml::Table::try_from(&s.robot).unwrap()),
            keys(toml::Table::try_from(&s.station).unwrap()),
        ]
        .concat();
        fields.push("robot".into());
        let mut section_keys: Vec<String> = OVERRIDE_KEYS
            .iter()
            .filter(|(_, t)| *t != OverrideTarget::Section)
            .map(|(k, _)| k.to_string())
            .collect();
        fields.sort();
        section_keys.sort();
        assert_eq!(fields, section_keys);
    }

    #[test]
    fn overrides_land_where_the_file_puts_them() {
        let s = Scenario::thesis()
            .with_overrides(&[
                ("arm_lengths".into(), v(vec![0.3, 0.26, 0.09])),
                ("side".into(), v("left")),
                ("collision".into(), v("check")),
                ("clearance_m".into(), v(0.02)),
                ("grid".into(), {
                    let mut t = toml::Table::new();
                    t.insert("x".into(), vec![-1.0, 1.0].into());
                    t.insert("y".into(), vec![0.0, 1.0].into());
                    t.insert("step".into(), 0.25.into());
                    Some(t.into())
                }),
            ])
            .unwrap();
        assert_eq!(s.patient.arm_lengths, Some([0.3, 0.26, 0.09]));
        assert_eq!(s.patient.side, kinematics::human::Side::Left);
        assert_eq!(s.station.collision, super::super::CheckMode::Check);
        assert_eq!(s.station.clearance_m, 0.02);
        assert_eq!(s.grid.step, 0.25);
        // The exclusion zone (with infinite ends) is untouched by a section override.
        assert_eq!(s.exclusions, Scenario::thesis().exclusions);
        // `height` clears measured lengths, as --height does.
        let h = s.with_overrides(&[("height".into(), v(1.8))]).unwrap();
        assert_eq!((h.patient.height, h.patient.arm_lengths), (1.8, None));
    }

    #[test]
    fn bad_overrides_name_the_key() {
        let t = Scenario::thesis();
        let err = |k: &str, val: Option<toml::Value>| {
            t.with_overrides(&[(k.into(), val)])
                .unwrap_err()
                .to_string()
        };
        assert!(err("hieght", v(1.7)).contains("hieght"));
        assert!(err("height", v("tall")).contains("height"));
        assert!(err("height", v(5.0)).contains("patient"));
        assert!(err("ik_policy", v("fastest")).contains("ik_policy"));
        assert!(err("clearance_m", v(-1.0)).contains("clearance_m"));
    }
}
