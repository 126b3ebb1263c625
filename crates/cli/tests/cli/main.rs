//! End-to-end tests of the `rehab-layout` binary, one module per command or concern, all on
//! the one harness of [`harness`].

mod bad_input;
mod batch;
mod check;
mod cluster;
mod docs;
mod exercise_commands;
mod golden;
mod harness;
mod index;
mod kinematics_commands;
mod optimise;
mod outputs;
mod scene;
mod session_scene;
mod workspace;
