//! The station as Foxglove 3-D messages (docs/scenes.md): the frame tree on `/tf`
//! (`foxglove.FrameTransforms`) and the solids on `/scene` (`foxglove.SceneUpdate`), one pose
//! of the cloud per second of log time. Pure data: the messages are JSON values; writing them
//! (MCAP) is the front end's.
//!
//! Frames: `world` (the patient frame) → `robot_base` (the base position and the preset's
//! mounting) → `robot_link_1` … `robot_link_n`, `robot_tool`; `world` → `arm_link_1` …
//! `arm_link_7`, `arm_hand` (the patient's arm at the pose's posture). Every robot solid is
//! drawn in its link's frame, so the 3-D panel moves them with `/tf`; the patient's segments and
//! the furniture are drawn in `world`.

use crate::station::Station;
use crate::Result;
use kinematics::geometry::{Point3, Shape, Solid};
use kinematics::nalgebra::UnitQuaternion;
use kinematics::{Pose, Rotation3, Vector3};
use manipulability::{alignment_index, Ellipsoid};
use serde_json::{json, Value};

/// Topic of the frame tree.
pub const TOPIC_TF: &str = "/tf";
/// Topic of the solids.
pub const TOPIC_SCENE: &str = "/scene";
/// Topic of the markers at the optima of the I_av maps.
pub const TOPIC_OPTIMA: &str = "/map/optima";

/// The topic of one plane's I_av map for one objective: `/map/{plane}/{objective}`.
pub fn map_topic(plane: &str, objective: &str) -> String {
    format!("/map/{plane}/{objective}")
}

/// One message: topic, schema name, log time (ns), JSON body.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// Topic.
    pub topic: String,
    /// Foxglove schema name.
    pub schema: &'static str,
    /// Log time (ns since the Unix epoch).
    pub log_time_ns: u64,
    /// The message.
    pub body: Value,
}

fn time(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

fn vec3(v: &Vector3) -> Value {
    json!({"x": v.x, "y": v.y, "z": v.z})
}

fn quat(r: &Rotation3) -> Value {
    let q = UnitQuaternion::from_rotation_matrix(r);
    json!({"x": q.i, "y": q.j, "z": q.k, "w": q.w})
}

fn pose(p: &Pose) -> Value {
    json!({"position": vec3(&p.translation.vector), "orientation": quat(&p.rotation)})
}

fn colour(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

/// A colour from red (0) through yellow to green (1) for an index.
fn index_colour(v: f64) -> Value {
    let v = v.clamp(0.0, 1.0);
    colour((2.0 * (1.0 - v)).min(1.0), (2.0 * v).min(1.0), 0.1, 0.6)
}

fn transform(ns: u64, parent: &str, child: &str, p: &Pose) -> Value {
    json!({
        "timestamp": time(ns),
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": vec3(&p.translation.vector),
        "rotation": quat(&p.rotation),
    })
}

/// The primitives of `solid` (pose relative to its frame): `(kind, primitive)` pairs for a
/// `SceneEntity`'s `spheres`, `cylinders` and `cubes`. A capsule is a cylinder and two balls; a
/// hull is drawn as its bounding ball.
fn primitives(solid: &Solid, c: &Value) -> Vec<(&'static str, Value)> {
    let p = &solid.pose;
    let ball = |centre: Point3, r: f64| {
        let at = Pose::from_parts(centre.coords.into(), Rotation3::identity());
        (
            "spheres",
            json!({"pose": pose(&(p * at)), "size": vec3(&Vector3::repeat(2.0 * r)), "color": c}),
        )
    };
    match &solid.shape {
        Shape::Sphere { radius } => vec![ball(Point3::origin(), *radius)],
        Shape::Capsule { a, b, radius } => {
            let axis = b - a;
            let len = axis.norm();
            let rot = if len > 1e-12 {
                Rotation3::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
                    Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
                })
            } else {
                Rotation3::identity()
            };
            let mid = Pose::from_parts(nalgebra_center(a, b).coords.into(), rot);
            vec![
                (
                    "cylinders",
                    json!({
                        "pose": pose(&(p * mid)),
                        "size": vec3(&Vector3::new(2.0 * radius, 2.0 * radius, len)),
                        "bottom_scale": 1.0, "top_scale": 1.0, "color": c,
                    }),
                ),
                ball(*a, *radius),
                ball(*b, *radius),
            ]
        }
        Shape::Cylinder { radius, length } => vec![(
            "cylinders",
            json!({
                "pose": pose(p),
                "size": vec3(&Vector3::new(2.0 * radius, 2.0 * radius, *length)),
                "bottom_scale": 1.0, "top_scale": 1.0, "color": c,
            }),
        )],
        Shape::Cuboid { size } => vec![(
            "cubes",
            json!({"pose": pose(p), "size": vec3(size), "color": c}),
        )],
        Shape::ConvexHull { .. } => {
            let (centre, r) = solid.shape.bounding_ball();
            vec![ball(centre, r)]
        }
    }
}

fn nalgebra_center(a: &Point3, b: &Point3) -> Point3 {
    Point3::from((a.coords + b.coords) / 2.0)
}

/// A `foxglove.SceneEntity` of `solids` in `frame` (frame-locked), every primitive coloured `c`
/// (`{"r", "g", "b", "a"}` in 0–1; a capsule is drawn as a cylinder and two balls, a hull as
/// its bounding ball), stamped `ns` (ns since the Unix epoch).
pub fn solids_entity(ns: u64, frame: &str, id: &str, solids: &[Solid], c: &Value) -> Value {
    let mut e = json!({
        "timestamp": time(ns), "frame_id": frame, "id": id,
        "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": true,
        "metadata": [], "arrows": [], "cubes": [], "spheres": [], "cylinders": [],
        "lines": [], "triangles": [], "texts": [], "models": [],
    });
    for s in solids {
        for (kind, prim) in primitives(s, c) {
            e[kind].as_array_mut().expect("a list").push(prim);
        }
    }
    e
}

/// The robot's collision solids as one `foxglove.SceneEntity` per link, each in its link's
/// frame (`robot_base`, `robot_link_1` … `robot_link_n`, `robot_tool`), so that a frame tree
/// on `/tf` moves them: the entities of [`station_scene`] and of a session's scene
/// (`exercise::scene`).
pub fn robot_entities(robot: &kinematics::Chain, ns: u64) -> Vec<Value> {
    let n = robot.dof();
    let grey = colour(0.75, 0.75, 0.78, 0.9);
    let mut entities = Vec::new();
    for link in 0..=n + 1 {
        let solids: Vec<Solid> = robot
            .geometry()
            .iter()
            .filter(|g| g.link == link)
            .map(|g| g.solid.clone())
            .collect();
        if solids.is_empty() {
            continue;
        }
        let frame = if link == 0 {
            "robot_base".to_string()
        } else {
            frame_name(link, n, "robot_link_", "robot_tool")
        };
        entities.push(solids_entity(
            ns,
            &frame,
            &format!("robot/{frame}"),
            &solids,
            &grey,
        ));
    }
    entities
}

/// The patient's solids (skin-coloured, entity `patient`) and the furniture (wood, entity
/// `furniture`) as `foxglove.SceneEntity` values in `world`: the station scene's and a
/// session's scene's.
pub fn patient_and_furniture(ns: u64, patient: &[Solid], furniture: &[Solid]) -> [Value; 2] {
    [
        solids_entity(
            ns,
            "world",
            "patient",
            patient,
            &colour(0.95, 0.75, 0.6, 0.8),
        ),
        solids_entity(
            ns,
            "world",
            "furniture",
            furniture,
            &colour(0.55, 0.4, 0.25, 0.6),
        ),
    ]
}

/// An ellipsoid at `centre` (world) as a scaled, rotated ball (semi-axes scaled by `scale`).
fn ellipsoid(centre: &Vector3, e: &Ellipsoid, scale: f64, c: &Value) -> Value {
    let m = kinematics::Matrix3::from_columns(&e.axes);
    // A right-handed frame of the eigenvectors.
    let m = if m.determinant() < 0.0 {
        kinematics::Matrix3::from_columns(&[e.axes[0], e.axes[1], -e.axes[2]])
    } else {
        m
    };
    let r = Rotation3::from_matrix(&m);
    let size = Vector3::new(e.semi_axes[0], e.semi_axes[1], e.semi_axes[2]) * (2.0 * scale);
    json!({"pose": pose(&Pose::from_parts((*centre).into(), r)), "size": vec3(&size), "color": c})
}

/// Frame `i` of a chain's link frames: `{prefix}{i}`, or `tip` for the last (the tool).
fn frame_name(i: usize, dof: usize, prefix: &str, tip: &str) -> String {
    if i == dof + 1 {
        tip.to_string()
    } else {
        format!("{prefix}{i}")
    }
}

/// The transforms of a chain's link frames `frames` (index 0 the root, already placed as
/// `root`), each relative to the one before.
fn chain_transforms(ns: u64, root: &str, frames: &[Pose], prefix: &str, tip: &str) -> Vec<Value> {
    let dof = frames.len() - 2;
    (1..frames.len())
        .map(|i| {
            let parent = if i == 1 {
                root.to_string()
            } else {
                frame_name(i - 1, dof, prefix, tip)
            };
            transform(
                ns,
                &parent,
                &frame_name(i, dof, prefix, tip),
                &(frames[i - 1].inverse() * frames[i]),
            )
        })
        .collect()
}

/// The station scene at `base`: per pose of the cloud (one second apart from `start_ns`), the
/// frame tree and the solids, with the human's and the robot's normalised ellipsoids of `kind`
/// (velocity or force) at the hand (0.15 m per unit semi-axis), the robot's coloured by that
/// kind's index at the pose, and a label.
///
/// # Errors
/// The station's evaluation errors.
pub fn station_scene(
    station: &Station,
    base: &Vector3,
    body: &crate::collision::PatientBody,
    furniture: &[Solid],
    kind: manipulability::EllipsoidKind,
    start_ns: u64,
) -> Result<Vec<Message>> {
    let eval = station.evaluate(base)?;
    let robot = station.robot();
    let at_base = Pose::from_parts((*base).into(), Rotation3::identity());
    let mut out = Vec::new();
    for (k, (p, hp)) in eval.poses.iter().zip(station.human_poses()).enumerate() {
        let ns = start_ns + k as u64 * 1_000_000_000;
        // The frame tree: each frame relative to its parent.
        let rf = robot.link_frames(&p.robot_q)?;
        let hf = &hp.frames;
        let mut tf = vec![transform(ns, "world", "robot_base", &(at_base * rf[0]))];
        tf.extend(chain_transforms(
            ns,
            "robot_base",
            &rf,
            "robot_link_",
            "robot_tool",
        ));
        tf.push(transform(ns, "world", "arm_base", &hf[0]));
        tf.extend(chain_transforms(
            ns,
            "arm_base",
            hf,
            "arm_link_",
            "arm_hand",
        ));
        out.push(Message {
            topic: TOPIC_TF.into(),
            schema: "foxglove.FrameTransforms",
            log_time_ns: ns,
            body: json!({"transforms": tf}),
        });
        // The solids.
        let grey = colour(0.75, 0.75, 0.78, 0.9);
        let mut entities = robot_entities(robot, ns);
        let mut patient = body.fixed.clone();
        patient.extend(body.arm_solids(hf));
        entities.extend(patient_and_furniture(ns, &patient, furniture));
        // The cloud's targets, the ellipsoids at this pose's hand, and a label.
        let mut marks = solids_entity(ns, "world", "pose", &[], &grey);
        for (j, t) in station.human_poses().iter().enumerate() {
            let c = if j == k {
                colour(0.1, 0.4, 1.0, 1.0)
            } else {
                colour(0.3, 0.3, 0.9, 0.4)
            };
            marks["spheres"]
                .as_array_mut()
                .expect("a list")
                .push(json!({
                    "pose": pose(&Pose::from_parts(t.target.translation, Rotation3::identity())),
                    "size": vec3(&Vector3::repeat(0.02)), "color": c,
                }));
        }
        let hand = hp.hand.translation.vector;
        if p.closed {
            let robot_e = station.robot_ellipsoids(&p.robot_q)?.get(kind).normalised();
            let human_e = match kind {
                manipulability::EllipsoidKind::Velocity => hp.velocity,
                manipulability::EllipsoidKind::Force => hp.force,
            };
            let c = index_colour(alignment_index(&human_e, &robot_e));
            let spheres = marks["spheres"].as_array_mut().expect("a list");
            spheres.push(ellipsoid(
                &hand,
                &human_e,
                0.15,
                &colour(0.95, 0.75, 0.6, 0.35),
            ));
            spheres.push(ellipsoid(&hand, &robot_e, 0.15, &c));
        }
        marks["texts"].as_array_mut().expect("a list").push(json!({
            "pose": pose(&Pose::from_parts((hand + Vector3::new(0.0, 0.0, 0.12)).into(), Rotation3::identity())),
            "billboard": true, "font_size": 14.0, "scale_invariant": true,
            "color": colour(1.0, 1.0, 1.0, 1.0),
            "text": format!(
                "{}: velocity {:.3}, force {:.3}, {}{}",
                p.label, p.velocity, p.force,
                if p.closed { "closed" } else { "open" },
                p.branch.map(|b| format!(", {b}")).unwrap_or_default()
            ),
        }));
        entities.push(marks);
        out.push(Message {
            topic: TOPIC_SCENE.into(),
            schema: "foxglove.SceneUpdate",
            log_time_ns: ns,
            body: json!({"deletions": [], "entities": entities}),
        });
    }
    Ok(out)
}

/// The I_av maps of the planes as `foxglove.Grid` messages, one per plane and objective on
/// [`map_topic`], stamped `ns`, and one `foxglove.SceneUpdate` on [`TOPIC_OPTIMA`] marking each
/// optimum (the refined one where refinement ran, else the best cell) with a ball and a label.
///
/// A grid lies in the plane `z` of its plane (frame `world`, the patient frame), its corner at
/// the first cell's lower corner, one cell per grid base (`cell_size` = the grid step), columns
/// along x and rows along y. Each cell packs the objective's value as `FLOAT32` field `i_av`
/// (0 for an excluded cell) and a colour (`red`, `green`, `blue`, `alpha` as `UINT8`: red → green
/// by the value, excluded cells transparent), so the 3-D panel shows it coloured as it is or
/// colour-mapped by `i_av`.
///
/// # Examples
/// ```
/// use optimiser::layout::{self, Scenario};
/// let scenario = Scenario::thesis();
/// let station = scenario.station().unwrap();
/// let planes = layout::optimise(&scenario.problem(&station)).unwrap();
/// let messages = optimiser::scene::map_grids(&planes, 0);
/// // Two planes × two objectives, and the optima's markers.
/// assert_eq!(messages.len(), 5);
/// assert_eq!(messages[0].schema, "foxglove.Grid");
/// ```
pub fn map_grids(results: &[crate::layout::PlaneResult], ns: u64) -> Vec<Message> {
    use base64::Engine as _;
    const STRIDE: usize = 8;
    let mut out = Vec::new();
    let mut marks = solids_entity(ns, "world", "optima", &[], &colour(1.0, 1.0, 1.0, 1.0));
    for p in results {
        let map = &p.map;
        let (nx, ny) = (map.xs.len(), map.ys.len());
        let step = |v: &[f64]| if v.len() > 1 { v[1] - v[0] } else { 0.1 };
        let (dx, dy) = (step(&map.xs), step(&map.ys));
        for o in &p.objectives {
            let mut data = vec![0u8; nx * ny * STRIDE];
            for (ix, _) in map.xs.iter().enumerate() {
                for iy in 0..ny {
                    let cell = &map.cells[ix * ny + iy];
                    let v = o.objective.of(cell.scores.velocity, cell.scores.force);
                    let at = (iy * nx + ix) * STRIDE;
                    data[at..at + 4].copy_from_slice(&(v as f32).to_le_bytes());
                    let t = v.clamp(0.0, 1.0);
                    let rgba = if cell.excluded {
                        [0, 0, 0, 0]
                    } else {
                        [
                            (255.0 * (2.0 * (1.0 - t)).min(1.0)).round() as u8,
                            (255.0 * (2.0 * t).min(1.0)).round() as u8,
                            25,
                            200,
                        ]
                    };
                    data[at + 4..at + 8].copy_from_slice(&rgba);
                }
            }
            let corner = Vector3::new(map.xs[0] - dx / 2.0, map.ys[0] - dy / 2.0, map.plane.z);
            let field = |name: &str, offset: usize, kind: u8| json!({"name": name, "offset": offset, "type": kind});
            out.push(Message {
                topic: map_topic(&map.plane.name, &o.name),
                schema: "foxglove.Grid",
                log_time_ns: ns,
                body: json!({
                    "timestamp": time(ns),
                    "frame_id": "world",
                    "pose": pose(&Pose::from_parts(corner.into(), Rotation3::identity())),
                    "column_count": nx,
                    "cell_size": {"x": dx, "y": dy},
                    "row_stride": nx * STRIDE,
                    "cell_stride": STRIDE,
                    // FLOAT32 = 7, UINT8 = 1 (foxglove.NumericType).
                    "fields": [
                        field("i_av", 0, 7),
                        field("red", 4, 1),
                        field("green", 5, 1),
                        field("blue", 6, 1),
                        field("alpha", 7, 1),
                    ],
                    "data": base64::engine::general_purpose::STANDARD.encode(&data),
                }),
            });
            let best = o.refined.as_ref().unwrap_or(&o.grid);
            let at = Vector3::from(best.base);
            let ball = Pose::from_parts(at.into(), Rotation3::identity());
            marks["spheres"]
                .as_array_mut()
                .expect("a list")
                .push(json!({
                    "pose": pose(&ball), "size": vec3(&Vector3::repeat(0.05)),
                    "color": colour(0.1, 0.4, 1.0, 1.0),
                }));
            let label = Pose::from_parts(
                (at + Vector3::new(0.0, 0.0, 0.08)).into(),
                Rotation3::identity(),
            );
            marks["texts"].as_array_mut().expect("a list").push(json!({
                "pose": pose(&label), "billboard": true, "font_size": 14.0,
                "scale_invariant": true, "color": colour(1.0, 1.0, 1.0, 1.0),
                "text": format!("plane {} {}: I_av {:.4} at ({:.3}, {:.3}, {:.3})",
                    map.plane.name, o.name, best.value, at.x, at.y, at.z),
            }));
        }
    }
    out.push(Message {
        topic: TOPIC_OPTIMA.into(),
        schema: "foxglove.SceneUpdate",
        log_time_ns: ns,
        body: json!({"deletions": [], "entities": [marks]}),
    });
    out
}
