//! One module per sub-command.

pub(crate) mod arm;
pub(crate) mod batch;
pub(crate) mod check;
pub(crate) mod dynamics;
pub(crate) mod fk;
pub(crate) mod ik;
pub(crate) mod import_rtde;
pub(crate) mod index;
pub(crate) mod map;
pub(crate) mod merge;
pub(crate) mod optimise;
pub(crate) mod place;
pub(crate) mod report;
pub(crate) mod robots;
pub(crate) mod scene;
pub(crate) mod session_log;
pub(crate) mod session_scene;
pub(crate) mod simulate;
