//! Workspace maps and the placement of an exercise trajectory in them (CAD&A 2023,
//! docs/models.md §8).
//!
//! * [`map`] — the manipulability map of a robot's workspace for a fixed end-effector
//!   orientation: IK at every point of a 3-D grid, the index there, slices of the map.
//! * [`placement`] — a trajectory moved in a slice by `(a, b, β)`, scored by its worst point
//!   (`m_min`); the best placement gives `m_opt`.

pub mod map;
pub mod placement;

pub use map::{
    build_map, build_map_with, climb_path, maximise, paper_flange_rotation, path_force_capacity,
    path_indices, plane_indices, Axis, MapIndex, MapPoint, MapSpec, PathSample, PointSolver,
    Redundancy, WorkspaceMap,
};
