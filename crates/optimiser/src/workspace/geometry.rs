//! What a map's or a placement's configurations must clear: the robot's mounting surface (the
//! half-space below its base plane) and obstacles in the robot's base frame, with a margin.

use crate::collision::{CollisionSpec, Collisions, Obstacle, ObstacleFrame};
use crate::{Error, Result};
use kinematics::geometry::ShapeSpec;
use kinematics::Chain;
use serde::Serialize;

/// What the geometry check of a map or placement covered, for its report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapGeometry {
    /// Whether the mounting surface was an obstacle.
    pub mount: bool,
    /// Obstacles besides the mounting surface.
    pub obstacles: usize,
    /// The margin (m).
    pub clearance_m: f64,
    /// Why nothing was checked, when so.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// The check of `chain`'s configurations against `obstacles` (in the robot's base frame; a
/// `frame` of their own is refused) kept `clearance_m` away, and against the mounting surface
/// when `mount`: the collision check to map with (`None` when there is nothing to check) and
/// what it covers. `origin` names the obstacles' file in errors.
///
/// A robot without collision solids cannot be checked: an error when obstacles were given, a
/// note (nothing checked) when only the mounting surface was asked for.
///
/// # Errors
/// [`Error::InvalidInput`] naming `origin` and the obstacle for an obstacle with a frame or a
/// bad shape, or `obstacles` for a robot without solids or a bad margin.
pub fn map_obstacles(
    chain: &Chain,
    obstacles: &[ShapeSpec],
    clearance_m: f64,
    mount: bool,
    origin: &str,
) -> Result<(Option<Collisions>, MapGeometry)> {
    let mut spec = CollisionSpec {
        body: None,
        obstacles: Vec::new(),
        clearance_m,
    };
    for (i, o) in obstacles.iter().enumerate() {
        if o.frame.is_some() {
            return Err(Error::InvalidInput {
                field: format!("{origin}: obstacle[{i}] ('{}').frame", o.name),
                reason: "map obstacles are in the robot's base frame; give no frame".into(),
            });
        }
        let mut obstacle = Obstacle::from_spec(o, i).map_err(|e| Error::InvalidInput {
            field: origin.to_string(),
            reason: e.to_string(),
        })?;
        obstacle.frame = ObstacleFrame::Base;
        spec.obstacles.push(obstacle);
    }
    if mount {
        spec.obstacles.push(Collisions::mounting_surface());
    }
    let report = MapGeometry {
        mount,
        obstacles: obstacles.len(),
        clearance_m,
        note: None,
    };
    if spec.obstacles.is_empty() {
        return Ok((None, report));
    }
    if chain.geometry().is_empty() {
        if !obstacles.is_empty() {
            return Err(Error::InvalidInput {
                field: "obstacles".into(),
                reason: format!("robot '{}' has no collision solids to check", chain.name()),
            });
        }
        return Ok((
            None,
            MapGeometry {
                mount: false,
                note: Some("not checked: the robot has no collision solids".into()),
                ..report
            },
        ));
    }
    let c = Collisions::new(chain, &spec).map_err(|e| Error::InvalidInput {
        field: "obstacles".into(),
        reason: e.to_string(),
    })?;
    Ok((Some(c), report))
}
