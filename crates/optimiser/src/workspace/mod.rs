//! Workspace maps and the placement of an exercise trajectory in them (CAD&A 2023,
//! docs/models.md §8).
//!
//! * [`spec`] — what a map holds: index, redundancy, box, step and flange orientation.
//! * [`map`] — a map's points, slices and the best slice, as CSV.
//! * [`solver`] — IK for fixed-orientation targets, point by point.
//! * [`build`] — every point's own search, then warm starts from neighbours.
//! * [`path`] — the index along a continuous joint path.
//! * [`scan`] — the default box, and the scan of flange orientations.
//! * [`geometry`] — what configurations must clear: the mounting surface and obstacles.
//! * [`placement`] — a trajectory moved in a slice by `(a, b, β)`, scored by its worst point
//!   (`m_min`); the best placement gives `m_opt`.

pub mod build;
pub mod geometry;
pub mod map;
pub mod path;
pub mod placement;
pub mod scan;
pub mod solver;
pub mod spec;
mod trajectory;

pub use build::{build_map, build_map_with, plane_indices, MAX_MAP_POINTS, PROPAGATION_ROUNDS};
pub use geometry::{map_obstacles, MapGeometry};
pub use map::{Axis, MapPoint, SliceGrid, WorkspaceMap};
pub use path::{
    climb_path, path_force_capacity, path_indices, path_torques, PathSample, SampleTorques,
    MAX_JOINT_STEP, PATH_STARTS,
};
pub use solver::{maximise, PointSolver, MAP_STARTS};
pub use spec::{paper_flange_rotation, MapIndex, MapSpec, Redundancy, MAP_INDEX_NAMES};
