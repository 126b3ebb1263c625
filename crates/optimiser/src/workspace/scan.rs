//! The default box around a robot's reach, and the scan of flange orientations that keeps the
//! map of the largest mean index (CAD&A 2023 keeps the orientation of the highest
//! manipulability).

use super::{build_map_with, MapSpec, WorkspaceMap};
use crate::{Error, Result};
use kinematics::{Chain, Rotation3};
use serde::Serialize;

/// The box `[xmin, xmax, ymin, ymax, zmin, zmax]` (m, robot base frame) of a map when none is
/// given: ±¾ of the robot's reach (at most 1.5 m) around its base, from half that below the
/// base to the full amount above it.
pub fn reach_box(chain: &Chain) -> [f64; 6] {
    let r = reach_half_width(chain);
    let b = chain.base().translation.vector;
    [b.x - r, b.x + r, b.y - r, b.y + r, b.z - 0.5 * r, b.z + r]
}

/// ¾ of the robot's reach, at most 1.5 m: the half-width of [`reach_box`] and of a placement
/// search's default range.
pub fn reach_half_width(chain: &Chain) -> f64 {
    (chain.reach_bound() * 0.75).min(1.5)
}

/// The flange orientations a scan maps: `nominal`, and with a tilt the nominal turned by ±tilt
/// about the base's x, y and z axes (`R = R_axis(±tilt) · R_nominal`), labelled `nominal`,
/// `x+15`, `x-15`, ….
///
/// # Errors
/// [`Error::InvalidInput`] naming `scan_tilt` for a tilt outside (0, 180] degrees.
///
/// # Examples
/// ```
/// use optimiser::workspace::scan::orientation_candidates;
/// let r = kinematics::Rotation3::identity();
/// assert_eq!(orientation_candidates(&r, None).unwrap().len(), 1);
/// let all = orientation_candidates(&r, Some(15.0)).unwrap();
/// assert_eq!(all.len(), 7);
/// assert_eq!(all[1].0, "x+15");
/// ```
pub fn orientation_candidates(
    nominal: &Rotation3,
    tilt_deg: Option<f64>,
) -> Result<Vec<(String, Rotation3)>> {
    let mut out = vec![("nominal".to_string(), *nominal)];
    let Some(t) = tilt_deg else {
        return Ok(out);
    };
    if !(t.is_finite() && t > 0.0 && t <= 180.0) {
        return Err(Error::InvalidInput {
            field: "scan_tilt".into(),
            reason: format!("{t} must be in (0, 180] degrees"),
        });
    }
    for (name, axis) in [
        ("x", kinematics::Vector3::x_axis()),
        ("y", kinematics::Vector3::y_axis()),
        ("z", kinematics::Vector3::z_axis()),
    ] {
        for sign in [1.0, -1.0] {
            let turn = Rotation3::from_axis_angle(&axis, sign * t.to_radians());
            let label = format!("{name}{}{t}", if sign > 0.0 { "+" } else { "-" });
            out.push((label, turn * nominal));
        }
    }
    Ok(out)
}

/// One scanned orientation's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScannedOrientation {
    /// The tilt from the nominal orientation: `nominal`, or an axis and a signed angle
    /// (`x+15`).
    pub tilt: String,
    /// Mean index over the lattice, unreachable points counting 0.
    pub mean_index: f64,
    /// Reachable points.
    pub reachable: usize,
    /// The map's largest index.
    pub best_index: Option<f64>,
}

/// The result of a scan: the kept map, its orientation, and every candidate's figures.
#[derive(Debug, Clone, PartialEq)]
pub struct OrientationScan {
    /// The map of the largest mean index (the first of equals).
    pub map: WorkspaceMap,
    /// Its flange orientation.
    pub rotation: Rotation3,
    /// Every candidate's figures, in [`orientation_candidates`]' order.
    pub candidates: Vec<ScannedOrientation>,
}

/// Maps `spec` at every orientation of [`orientation_candidates`] (`spec.rotation` the nominal)
/// and keeps the map of the largest mean index; with no tilt, the one map of `spec`.
///
/// # Errors
/// Those of [`orientation_candidates`] and [`build_map_with`].
pub fn scan_orientations(
    chain: &Chain,
    spec: &MapSpec,
    tilt_deg: Option<f64>,
    obstacles: Option<&crate::collision::Collisions>,
) -> Result<OrientationScan> {
    let mut candidates = Vec::new();
    let mut kept: Option<(f64, Rotation3, WorkspaceMap)> = None;
    for (tilt, rotation) in orientation_candidates(&spec.rotation, tilt_deg)? {
        let candidate = MapSpec { rotation, ..*spec };
        let map = build_map_with(chain, &candidate, obstacles)?;
        let mean = map.points.iter().filter_map(|p| p.index).sum::<f64>() / map.points.len() as f64;
        candidates.push(ScannedOrientation {
            tilt,
            mean_index: mean,
            reachable: map.reachable(),
            best_index: map.best().and_then(|p| p.index),
        });
        if kept.as_ref().is_none_or(|(m, _, _)| mean > *m) {
            kept = Some((mean, rotation, map));
        }
    }
    let (_, rotation, map) = kept.ok_or_else(|| Error::InvalidInput {
        field: "scan_tilt".into(),
        reason: "no orientation to map".into(),
    })?;
    Ok(OrientationScan {
        map,
        rotation,
        candidates,
    })
}
