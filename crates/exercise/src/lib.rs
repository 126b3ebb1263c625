//! The rehabilitation exercise of Sensors 2023 (docs/models.md §9): the EASY/MEDIUM/HARD assist/resist force
//! law with its variable-stiffness cone, a simulated subject on an admittance-controlled handle,
//! session logs as MCAP (they open in Foxglove), and the clinical metrics read back from logs.
//!
//! * [`law`] — the robot's force for a handle position and a patient force (pure function).
//! * [`subject`] — a model of a person reaching: minimum-jerk intent, strength cap, lateral
//!   wander, tremor. A model, not a person: see its documentation for what it leaves out.
//! * [`session`] — phases, repetitions and the 500 Hz admittance plant, streaming [`Sample`]s
//!   to a [`session::SampleSink`].
//! * [`log`] — the MCAP writer (zstd chunks; the state channels in ROS 2's CDR with `ros2msg`
//!   schemas, the others JSON with JSON schemas) and the
//!   [`log::read_session`] reader, which parses bytes it is given and does no I/O of its own.
//! * [`report`] — per-repetition and per-mode metrics (Sensors 2023 Tables 2–4).
//! * [`published`] — the study's published figures and a cohort's comparison, cell by cell.
//! * [`scene`] — the session in 3-D beside its own channels: the robot's joints (recorded or
//!   by IK) on `/tf`, the exercise line, stiffness cone and forces on `/scene`, phase changes
//!   on `/log` (Foxglove's messages, as [`viewer`] models them).
//! * [`rtde`] — a recorded session from the cobot's RTDE CSV log, as the same samples.
#![warn(missing_docs)]

pub mod cohort;
pub mod config;
mod error;
pub mod law;
pub mod log;
pub mod published;
pub mod report;
pub mod rtde;
pub mod scene;
pub mod session;
pub mod subject;

pub use config::{ExerciseConfig, Mode, Phase};
pub use error::{Error, Result};
/// The nalgebra version of the public API ([`Vector3`]), so dependants need not pin their own.
pub use nalgebra;
pub use session::Sample;

/// 3-vector, `f64`.
pub type Vector3 = nalgebra::Vector3<f64>;
/// Unit quaternion, `f64` (the handle's orientation).
pub type UnitQuaternion = nalgebra::UnitQuaternion<f64>;
