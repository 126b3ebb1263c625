//! Foxglove's messages as plain data, serialised field for field as Foxglove's JSON schemas
//! ([`crate::schema`]) name them, in the schemas' order.
//!
//! Lists a message never fills here (`metadata`, `triangles`, `models`, a line's per-point
//! `colors` and `indices`, an update's `deletions`) are written empty, as the schemas require
//! them present.

use crate::frames::FrameId;
use crate::schema::{self, Schema};
use kinematics::{Pose, Rotation3};
use serde::Serialize;

/// A time stamp: seconds and nanoseconds since the Unix epoch (`{"sec", "nsec"}`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: u64,
    /// Nanoseconds within the second.
    pub nsec: u32,
}

impl Time {
    /// The stamp of `ns` nanoseconds since the Unix epoch.
    pub fn from_ns(ns: u64) -> Self {
        Self {
            sec: ns / 1_000_000_000,
            // Below 10⁹: always fits.
            nsec: u32::try_from(ns % 1_000_000_000).unwrap_or(0),
        }
    }

    /// A lifetime of 0: the entity stays until it is replaced.
    pub const FOREVER: Time = Time { sec: 0, nsec: 0 };
}

/// A 3-vector `{"x", "y", "z"}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

impl Vector3 {
    /// The vector with all three components `v`.
    pub fn repeat(v: f64) -> Self {
        Self { x: v, y: v, z: v }
    }
}

impl From<&kinematics::Vector3> for Vector3 {
    fn from(v: &kinematics::Vector3) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<kinematics::Vector3> for Vector3 {
    fn from(v: kinematics::Vector3) -> Self {
        Self::from(&v)
    }
}

/// A 2-vector `{"x", "y"}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Vector2 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
}

/// A unit quaternion `{"x", "y", "z", "w"}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quaternion {
    /// x (i).
    pub x: f64,
    /// y (j).
    pub y: f64,
    /// z (k).
    pub z: f64,
    /// w (the real part).
    pub w: f64,
}

impl From<&Rotation3> for Quaternion {
    fn from(r: &Rotation3) -> Self {
        let q = kinematics::UnitQuaternion::from_rotation_matrix(r);
        Self {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }
    }
}

/// A pose `{"position", "orientation"}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseValue {
    /// The position.
    pub position: Vector3,
    /// The orientation.
    pub orientation: Quaternion,
}

impl From<&Pose> for PoseValue {
    fn from(p: &Pose) -> Self {
        Self {
            position: Vector3::from(&p.translation.vector),
            orientation: Quaternion::from(&p.rotation),
        }
    }
}

impl PoseValue {
    /// A position with no rotation.
    pub fn at(position: &kinematics::Vector3) -> Self {
        Self::from(&Pose::from_parts((*position).into(), Rotation3::identity()))
    }
}

/// A colour `{"r", "g", "b", "a"}`, each in 0–1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Opacity.
    pub a: f64,
}

impl Color {
    /// The colour of red, green, blue and opacity in 0–1.
    pub const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Self {
        Self { r, g, b, a }
    }
}

/// A list that is always empty (`[]`), where a schema requires the field.
pub type Empty = [(); 0];

/// `foxglove.FrameTransform`: the pose of `child_frame_id` in `parent_frame_id`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameTransform {
    /// When.
    pub timestamp: Time,
    /// The parent frame.
    pub parent_frame_id: FrameId,
    /// The child frame.
    pub child_frame_id: FrameId,
    /// The child's origin in the parent.
    pub translation: Vector3,
    /// The child's axes in the parent.
    pub rotation: Quaternion,
}

impl FrameTransform {
    /// `child` at `pose` in `parent`.
    pub fn new(timestamp: Time, parent: FrameId, child: FrameId, pose: &Pose) -> Self {
        Self {
            timestamp,
            parent_frame_id: parent,
            child_frame_id: child,
            translation: Vector3::from(&pose.translation.vector),
            rotation: Quaternion::from(&pose.rotation),
        }
    }
}

/// `foxglove.FrameTransforms`: a batch of transforms (`/tf`).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct FrameTransforms {
    /// The transforms.
    pub transforms: Vec<FrameTransform>,
}

/// `foxglove.ArrowPrimitive`: an arrow along its pose's x axis, its tail at the pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ArrowPrimitive {
    /// Tail position and direction (x axis).
    pub pose: PoseValue,
    /// Shaft length (m).
    pub shaft_length: f64,
    /// Shaft diameter (m).
    pub shaft_diameter: f64,
    /// Head length (m).
    pub head_length: f64,
    /// Head diameter (m).
    pub head_diameter: f64,
    /// Colour.
    pub color: Color,
}

/// `foxglove.CubePrimitive` and `foxglove.SpherePrimitive`: a box or an ellipsoid of `size`
/// (full extents along its pose's axes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SizedPrimitive {
    /// Centre and axes.
    pub pose: PoseValue,
    /// Full extents (m).
    pub size: Vector3,
    /// Colour.
    pub color: Color,
}

/// `foxglove.CylinderPrimitive`: a cylinder or cone along its pose's z axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CylinderPrimitive {
    /// Centre and axes.
    pub pose: PoseValue,
    /// Diameters along x and y, length along z (m).
    pub size: Vector3,
    /// Radius at the bottom (−z) as a share of the size.
    pub bottom_scale: f64,
    /// Radius at the top (+z) as a share of the size.
    pub top_scale: f64,
    /// Colour.
    pub color: Color,
}

/// `foxglove.LinePrimitive` of type `LINE_STRIP` (0): the points joined in order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinePrimitive {
    /// Always 0 (`LINE_STRIP`).
    #[serde(rename = "type")]
    pub kind: u8,
    /// The frame of the points.
    pub pose: PoseValue,
    /// Thickness (m).
    pub thickness: f64,
    /// Whether the thickness is in pixels.
    pub scale_invariant: bool,
    /// The points.
    pub points: Vec<Vector3>,
    /// Colour.
    pub color: Color,
    /// Per-point colours (none).
    pub colors: Empty,
    /// Point indices (none: all, in order).
    pub indices: Empty,
}

impl LinePrimitive {
    /// A line strip through `points` (in the entity's frame).
    pub fn strip(points: Vec<Vector3>, thickness: f64, color: Color) -> Self {
        Self {
            kind: 0,
            pose: PoseValue::from(&Pose::identity()),
            thickness,
            scale_invariant: false,
            points,
            color,
            colors: [],
            indices: [],
        }
    }
}

/// `foxglove.TextPrimitive`: a label.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TextPrimitive {
    /// Where.
    pub pose: PoseValue,
    /// Whether it always faces the camera.
    pub billboard: bool,
    /// Font size.
    pub font_size: f64,
    /// Whether the font size is in pixels.
    pub scale_invariant: bool,
    /// Colour.
    pub color: Color,
    /// The text.
    pub text: String,
}

impl TextPrimitive {
    /// A white, camera-facing label of 14 pixels at `position`.
    pub fn label(position: &kinematics::Vector3, text: String) -> Self {
        Self {
            pose: PoseValue::at(position),
            billboard: true,
            font_size: 14.0,
            scale_invariant: true,
            color: Color::rgba(1.0, 1.0, 1.0, 1.0),
            text,
        }
    }
}

/// `foxglove.SceneEntity`: primitives drawn in one frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneEntity {
    /// When.
    pub timestamp: Time,
    /// The frame the primitives are given in.
    pub frame_id: FrameId,
    /// The entity's id (a later entity of the same id replaces it).
    pub id: String,
    /// How long it stays ([`Time::FOREVER`]: until replaced).
    pub lifetime: Time,
    /// Whether it moves with its frame after it is drawn.
    pub frame_locked: bool,
    /// Key–value metadata (none).
    pub metadata: Empty,
    /// Arrows.
    pub arrows: Vec<ArrowPrimitive>,
    /// Boxes.
    pub cubes: Vec<SizedPrimitive>,
    /// Balls and ellipsoids.
    pub spheres: Vec<SizedPrimitive>,
    /// Cylinders and cones.
    pub cylinders: Vec<CylinderPrimitive>,
    /// Line strips.
    pub lines: Vec<LinePrimitive>,
    /// Triangles (none).
    pub triangles: Empty,
    /// Labels.
    pub texts: Vec<TextPrimitive>,
    /// Meshes (none).
    pub models: Empty,
}

impl SceneEntity {
    /// An empty entity `id` in `frame`, stamped `timestamp`, that stays until replaced.
    pub fn new(timestamp: Time, frame_id: FrameId, id: impl Into<String>) -> Self {
        Self {
            timestamp,
            frame_id,
            id: id.into(),
            lifetime: Time::FOREVER,
            frame_locked: false,
            metadata: [],
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: [],
            texts: Vec::new(),
            models: [],
        }
    }

    /// The same entity locked to its frame (it moves when the frame moves).
    pub fn frame_locked(mut self) -> Self {
        self.frame_locked = true;
        self
    }
}

/// `foxglove.SceneUpdate`: entities to draw (`/scene`).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct SceneUpdate {
    /// Entities to remove (none).
    pub deletions: Empty,
    /// Entities to draw.
    pub entities: Vec<SceneEntity>,
}

impl SceneUpdate {
    /// An update drawing `entities`.
    pub fn of(entities: Vec<SceneEntity>) -> Self {
        Self {
            deletions: [],
            entities,
        }
    }
}

/// `foxglove.Log`: a text line with a level.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Log {
    /// When.
    pub timestamp: Time,
    /// 1 debug, 2 info, 3 warning, 4 error, 5 fatal.
    pub level: u8,
    /// The text.
    pub message: String,
    /// Who says it.
    pub name: String,
    /// Source file (empty).
    pub file: String,
    /// Source line (0).
    pub line: u32,
}

/// The level of a [`Log`] line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogLevel {
    /// Information (2).
    Info,
    /// A warning (3).
    Warning,
}

impl Log {
    /// A line of `name` at `level`.
    pub fn new(timestamp: Time, level: LogLevel, name: &str, message: String) -> Self {
        Self {
            timestamp,
            level: match level {
                LogLevel::Info => 2,
                LogLevel::Warning => 3,
            },
            message,
            name: name.to_string(),
            file: String::new(),
            line: 0,
        }
    }
}

/// `foxglove.PackedElementField`: one field of a grid cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PackedElementField {
    /// Name.
    pub name: &'static str,
    /// Byte offset in the cell.
    pub offset: u32,
    /// `foxglove.NumericType`: 1 `UINT8`, 7 `FLOAT32`.
    #[serde(rename = "type")]
    pub kind: u8,
}

/// `foxglove.NumericType` `UINT8`.
pub const UINT8: u8 = 1;
/// `foxglove.NumericType` `FLOAT32`.
pub const FLOAT32: u8 = 7;

/// `foxglove.Grid`: a 2-D grid of cells placed in 3-D.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grid {
    /// When.
    pub timestamp: Time,
    /// The frame of `pose`.
    pub frame_id: FrameId,
    /// The grid's corner (the first cell's lower corner) and axes (columns along x, rows
    /// along y).
    pub pose: PoseValue,
    /// Cells per row.
    pub column_count: u32,
    /// A cell's extents (m).
    pub cell_size: Vector2,
    /// Bytes per row.
    pub row_stride: u32,
    /// Bytes per cell.
    pub cell_stride: u32,
    /// The cell's fields.
    pub fields: Vec<PackedElementField>,
    /// The cells, row by row (base64 in JSON).
    #[serde(serialize_with = "base64_bytes")]
    pub data: Vec<u8>,
}

fn base64_bytes<S: serde::Serializer>(data: &[u8], s: S) -> Result<S::Ok, S::Error> {
    use base64::Engine as _;
    s.serialize_str(&base64::engine::general_purpose::STANDARD.encode(data))
}

/// A message's content: one of the Foxglove messages above.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Body {
    /// `foxglove.FrameTransforms`.
    FrameTransforms(FrameTransforms),
    /// `foxglove.SceneUpdate`.
    SceneUpdate(SceneUpdate),
    /// `foxglove.Grid`.
    Grid(Grid),
    /// `foxglove.Log`.
    Log(Log),
}

impl Body {
    /// The schema the content follows.
    pub fn schema(&self) -> &'static Schema {
        match self {
            Body::FrameTransforms(_) => &schema::FRAME_TRANSFORMS,
            Body::SceneUpdate(_) => &schema::SCENE_UPDATE,
            Body::Grid(_) => &schema::GRID,
            Body::Log(_) => &schema::LOG,
        }
    }
}

/// One message of a scene: topic, log time and content.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// Topic.
    pub topic: String,
    /// Log time (ns since the Unix epoch).
    pub log_time_ns: u64,
    /// The content.
    pub body: Body,
}

impl Message {
    /// `body` on `topic` at `log_time_ns`.
    pub fn new(topic: impl Into<String>, log_time_ns: u64, body: Body) -> Self {
        Self {
            topic: topic.into(),
            log_time_ns,
            body,
        }
    }

    /// The schema of the content.
    pub fn schema(&self) -> &'static Schema {
        self.body.schema()
    }
}
