//! Foxglove's message schemas the logs use, vendored unmodified from
//! [foxglove/schemas](https://github.com/foxglove/schemas) (`schemas/jsonschema/`, commit
//! dd8b4f38df88908e05f3ddee18ffddfa5ef7a4cd; MIT licence, `schemas/foxglove/LICENSE` in this
//! crate). They are embedded as the MCAP schemas of the channels that follow them, so Foxglove
//! knows how to show each message.

/// `foxglove.FrameTransforms`: a batch of parent → child transforms (`/tf`).
pub const FRAME_TRANSFORMS: &str = include_str!("../schemas/foxglove/FrameTransforms.json");
/// `foxglove.SceneUpdate`: entities of primitives to draw (`/scene`).
pub const SCENE_UPDATE: &str = include_str!("../schemas/foxglove/SceneUpdate.json");
/// `foxglove.Log`: a text message with a level (`/log`).
pub const LOG: &str = include_str!("../schemas/foxglove/Log.json");
/// `foxglove.Grid`: a 2-D grid of values placed in 3-D (`/map`).
pub const GRID: &str = include_str!("../schemas/foxglove/Grid.json");
