//! `--obstacles FILE.toml` of `index`, `map` and `place`: furniture in the scenario's
//! `[[obstacle]]` format (docs/models.md §10.3), and an optional margin.

use crate::error::{CliError, CliResult};
use std::path::Path;

/// The file's contents.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObstacleFile {
    /// The margin (m), where the command takes it from the file.
    #[serde(default)]
    pub(crate) clearance_m: Option<f64>,
    /// The obstacles.
    #[serde(default)]
    pub(crate) obstacle: Vec<kinematics::geometry::ShapeSpec>,
}

/// Reads an obstacle file; errors name the file and the line.
pub(crate) fn read(path: &Path) -> CliResult<ObstacleFile> {
    let text = crate::files::read_text(path)?;
    toml::from_str(&text).map_err(|e| {
        CliError::input(format!(
            "{}: {}",
            path.display(),
            kinematics::input::toml_error(&e, &text)
        ))
    })
}
