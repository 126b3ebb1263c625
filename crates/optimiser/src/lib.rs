//! Station evaluation and layout optimisation.
//!
//! * [`station`] — a cobot station (patient arm, robot preset, base position, the cloud of 18
//!   hand poses) and its layout quality `I_av`, the thesis's human–robot ellipsoid alignment
//!   index averaged over the cloud (thesis §3, docs/models.md §4–§6).
//! * [`fminunc`] — the quasi-Newton minimiser that imitates Matlab's `fminunc`, used to
//!   reproduce the thesis's robot IK (`ikunc`).
//! * [`grid`] and [`layout`] — the global grid over candidate planes (rayon) and the
//!   Nelder–Mead refinement ([`nelder_mead`], `fminsearch`'s rules).
//! * [`toolbox_cost`] — the Robotics Toolbox's `ikcon`/`ikunc` pose cost.
#![warn(missing_docs)]

mod error;
pub mod fminunc;
pub mod grid;
pub mod layout;
pub mod nelder_mead;
pub mod placement;
pub mod scenario;
pub mod station;
pub mod steps;
pub mod toolbox_cost;
pub mod workspace;

pub use error::{Error, Result};
