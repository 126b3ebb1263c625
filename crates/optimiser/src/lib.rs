//! Station evaluation, layout search, workspace maps and trajectory placement.
//!
//! The pipeline (see `ARCHITECTURE.md`): a [`station::Station`] joins the patient's arm and a
//! robot; its layout quality `I_av` at a base position is the thesis's human–robot ellipsoid
//! alignment index averaged over a cloud of 18 hand poses (docs/models.md §4–§6). On top of it:
//!
//! * [`station`] — the cloud of hand poses, the patient's IK (thesis `ikcon`), the robot's IK
//!   under an explicit branch policy (thesis `ikunc`), the per-pose and averaged indices.
//! * [`layout`] — where to put the base: the grid over candidate planes ([`layout::grid`]), the
//!   Nelder–Mead refinement ([`layout::search`]) and scenario files ([`layout::scenario`]).
//! * [`workspace`] — manipulability maps of a robot's workspace ([`workspace::map`]) and the
//!   best placement of an exercise trajectory in them ([`workspace::placement`]).
//! * [`collision`] — robot, patient and furniture geometry (parry3d): the clearance at every
//!   closed pose, and the feasibility that scores an infeasible pose 0.
//! * [`scene`] — the station as Foxglove 3-D messages (frame tree, solids, ellipsoids).
//! * [`study`] — batch studies: a base scenario swept over axes, cases with stable ids, shards.
//! * [`numerics`] — `fminunc`- and `fminsearch`-compatible minimisers, the Robotics Toolbox's
//!   IK cost, grid axes.
//!
//! The crates this API takes types from are re-exported ([`kinematics`], [`manipulability`],
//! and through them nalgebra), so one dependency is enough.
//!
//! # Examples
//! The thesis's layout optimisation on the embedded default scenario:
//! ```
//! use optimiser::layout::{self, Scenario};
//! let scenario = Scenario::thesis();
//! let station = scenario.station().unwrap();
//! let problem = scenario.problem(&station);
//! let planes = layout::optimise(&problem).unwrap();
//! let best = &planes[0].objectives[0].grid;
//! assert!(best.value > 0.7); // plane I, velocity: 0.73 at (−0.2, 1.1, 0)
//! ```
#![warn(missing_docs)]

pub mod collision;
mod error;
pub mod layout;
pub mod loads;
pub mod numerics;
pub mod scene;
pub mod session_station;
pub mod station;
pub mod study;
pub mod workspace;

pub use error::{Error, Result};
pub use kinematics;
pub use manipulability;
