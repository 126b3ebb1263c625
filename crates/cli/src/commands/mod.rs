//! One module per sub-command.

pub mod exercise_cmd;
pub mod fk;
pub mod ik;
pub mod index;
pub mod optimise;
pub mod robots;
pub mod workspace_cmd;
