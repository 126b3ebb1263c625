//! Layout search: where to put the robot base in front of the patient.
//!
//! * [`grid`] — the global step: `I_av` over a grid of base positions on candidate planes, in
//!   parallel (thesis §3.7, docs/models.md §7).
//! * [`search`] — the whole optimisation: the grid on every plane, then Nelder–Mead from each
//!   plane's best cells (the thesis's `fminsearch` on `1/I_av`).
//! * [`population`] — one base for many patients: the mean, minimum or a percentile of their
//!   `I_av`.
//! * [`scenario`] — scenario files (TOML) that describe a patient, a robot, the station's
//!   settings, the grid, planes, exclusions, objectives and the refinement.

pub mod grid;
pub mod population;
pub mod scenario;
pub mod search;
pub mod summary;

pub use grid::{ExclusionBox, GridSpec, Plane, PlaneMap};
pub use scenario::Scenario;
pub use search::{
    optimise, optimise_with_progress, progress_total, Bounds, LayoutProblem, NamedObjective,
    ObjectiveResult, Optimum, PlaneResult, RefineOptions,
};
