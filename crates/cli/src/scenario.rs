//! The scenario a command runs: a file or the embedded thesis scenario, with the command
//! line's changes (`optimise`, `scene`, a session's station).

use crate::error::{CliError, CliResult};
use crate::robot::load_preset;
use optimiser::layout::Scenario;

/// Command-line changes to a scenario.
pub(crate) struct Overrides<'a> {
    /// `--height` (clears measured lengths).
    pub(crate) height: Option<f64>,
    /// `--robot` (a preset; replaces a URDF robot).
    pub(crate) robot: Option<&'a str>,
    /// `--human-ik`.
    pub(crate) human_ik: Option<optimiser::station::HumanIkMethod>,
    /// `--ik-policy`.
    pub(crate) ik_policy: Option<optimiser::station::IkPolicy>,
}

/// The scenario file (or the embedded thesis scenario) with the command line's changes,
/// checked: the patient, and the robot preset when there is no URDF.
pub(crate) fn load_scenario(
    path: Option<&std::path::Path>,
    o: &Overrides<'_>,
) -> CliResult<Scenario> {
    let mut scenario = match path {
        Some(path) => Scenario::from_file(path),
        None => Ok(Scenario::thesis()),
    }?;
    if let Some(h) = o.height {
        scenario.patient.height = h;
        scenario.patient.arm_lengths = None;
    }
    if let Some(r) = o.robot {
        scenario.robot.preset = r.to_string();
        scenario.robot.urdf = None;
    }
    if let Some(m) = o.human_ik {
        scenario.station.human_ik = m;
    }
    if let Some(p) = o.ik_policy {
        scenario.station.ik_policy = p;
    }
    scenario
        .arm()
        .map_err(|e| CliError::input(format!("--height / patient: {e}")))?;
    if scenario.robot.urdf.is_none() {
        load_preset(&scenario.robot.preset)?;
    }
    Ok(scenario)
}
