//! What the rehab-layout tools show in [Foxglove](https://foxglove.dev): the one owner of the
//! viewer output that the station scene (`optimiser::scene`), the session scene
//! (`exercise::scene`), the session logs (`exercise::log`) and the layout maps use.
//!
//! * [`frames`] — the frame tree's names as typed values ([`FrameId`]): `world`, the robot's
//!   `robot_base` → `robot_link_i` → `robot_tool`, the patient's `arm_base` → `arm_link_i` →
//!   `arm_hand`, and the exercise frame. A solid drawn in `robot_link_3` and the transform that
//!   moves `robot_link_3` name it through the same value, so neither side can rename it alone.
//! * [`message`] — Foxglove's messages as plain data (`foxglove.FrameTransforms`,
//!   `foxglove.SceneUpdate` with its primitives, `foxglove.Log`, `foxglove.Grid`), serialised
//!   field for field as Foxglove's JSON schemas name them.
//! * [`draw`] — the project's solids, ellipsoids, forces and chains as those messages.
//! * [`schema`] — a channel's schema: Foxglove's own JSON schemas (vendored), or the project's.
//! * [`mcap`] — the MCAP writer ([`McapWriter`] with its [`WriteOptions`]): on the caller's
//!   thread or a thread of its own with the same bytes, and whole scenes ([`write_messages`]).
//! * [`finite`] — the check every output goes through: no NaN or infinity in a message
//!   (JSON writes them as `null`, indistinguishable from a missing value).
//!
//! # Examples
//! ```
//! use viewer::{message::Body, FrameId, Message, WriteOptions};
//! use viewer::message::{FrameTransform, FrameTransforms, Time};
//! let pose = kinematics::Pose::translation(0.1, 0.2, 0.3);
//! let tf = FrameTransforms {
//!     transforms: vec![FrameTransform::new(Time::from_ns(0), FrameId::World, FrameId::RobotBase, &pose)],
//! };
//! let messages = [Message::new("/tf", 0, Body::FrameTransforms(tf))];
//! let bytes = viewer::write_messages(&messages, std::io::Cursor::new(Vec::new()), &WriteOptions::new())
//!     .unwrap()
//!     .into_inner();
//! assert_eq!(&bytes[..8], b"\x89MCAP0\r\n");
//! ```
#![warn(missing_docs)]

pub mod draw;
mod error;
pub mod finite;
pub mod frames;
pub mod mcap;
pub mod message;
pub mod schema;

pub use error::{Error, Result};
pub use frames::FrameId;
pub use mcap::{write_messages, ChannelId, Compression, McapWriter, WriteOptions};
pub use message::Message;
pub use schema::Schema;
