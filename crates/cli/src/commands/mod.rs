//! One module per sub-command.

pub(crate) mod batch;
pub(crate) mod check;
pub(crate) mod exercise_cmd;
pub(crate) mod fk;
pub(crate) mod ik;
pub(crate) mod index;
pub(crate) mod optimise;
pub(crate) mod robots;
pub(crate) mod scene;
pub(crate) mod session_scene;
pub(crate) mod workspace_cmd;
