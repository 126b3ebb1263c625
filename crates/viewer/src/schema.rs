//! A channel's schema, embedded in the MCAP file so that a viewer knows how to show each
//! message: Foxglove's own JSON schemas (vendored unmodified from
//! [foxglove/schemas](https://github.com/foxglove/schemas), `schemas/jsonschema/`, commit
//! dd8b4f38df88908e05f3ddee18ffddfa5ef7a4cd; MIT licence, `schemas/foxglove/LICENSE` in this
//! crate), or a schema of the project's own ([`Schema::json`], [`Schema::ros2`]).

/// How a schema is written, and so how its messages are encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SchemaEncoding {
    /// A JSON schema (`jsonschema`); the messages are JSON.
    JsonSchema,
    /// A ROS 2 message definition (`ros2msg`); the messages are CDR.
    Ros2Msg,
}

impl SchemaEncoding {
    /// The MCAP schema encoding: `jsonschema` or `ros2msg`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::JsonSchema => "jsonschema",
            Self::Ros2Msg => "ros2msg",
        }
    }

    /// The MCAP message encoding that goes with it: `json` or `cdr`.
    pub fn message_encoding(self) -> &'static str {
        match self {
            Self::JsonSchema => "json",
            Self::Ros2Msg => "cdr",
        }
    }
}

/// A schema: its name, encoding and text.
///
/// # Examples
/// ```
/// use viewer::schema::{self, SchemaEncoding};
/// assert_eq!(schema::FRAME_TRANSFORMS.name, "foxglove.FrameTransforms");
/// assert_eq!(schema::FRAME_TRANSFORMS.encoding.message_encoding(), "json");
/// let mine = viewer::Schema::json("rehab.Note", r#"{"type":"object"}"#);
/// assert_eq!(mine.encoding, SchemaEncoding::JsonSchema);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Schema {
    /// The schema's name (`foxglove.SceneUpdate`, `geometry_msgs/msg/PoseStamped`, …).
    pub name: &'static str,
    /// How it is written.
    pub encoding: SchemaEncoding,
    /// Its text.
    pub text: &'static str,
}

impl Schema {
    /// A JSON schema named `name`.
    pub const fn json(name: &'static str, text: &'static str) -> Self {
        Self {
            name,
            encoding: SchemaEncoding::JsonSchema,
            text,
        }
    }

    /// A ROS 2 message definition named `name` (its messages CDR).
    pub const fn ros2(name: &'static str, text: &'static str) -> Self {
        Self {
            name,
            encoding: SchemaEncoding::Ros2Msg,
            text,
        }
    }
}

/// `foxglove.FrameTransforms`: a batch of parent → child transforms (`/tf`).
pub const FRAME_TRANSFORMS: Schema = Schema::json(
    "foxglove.FrameTransforms",
    include_str!("../schemas/foxglove/FrameTransforms.json"),
);
/// `foxglove.SceneUpdate`: entities of primitives to draw (`/scene`).
pub const SCENE_UPDATE: Schema = Schema::json(
    "foxglove.SceneUpdate",
    include_str!("../schemas/foxglove/SceneUpdate.json"),
);
/// `foxglove.Log`: a text message with a level (`/log`).
pub const LOG: Schema = Schema::json("foxglove.Log", include_str!("../schemas/foxglove/Log.json"));
/// `foxglove.Grid`: a 2-D grid of values placed in 3-D (`/map`).
pub const GRID: Schema = Schema::json(
    "foxglove.Grid",
    include_str!("../schemas/foxglove/Grid.json"),
);
