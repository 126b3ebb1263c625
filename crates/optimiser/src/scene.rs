//! The station and the layout maps as Foxglove messages ([`viewer`], docs/scenes.md): the
//! frame tree on `/tf` (`foxglove.FrameTransforms`) and the solids on `/scene`
//! (`foxglove.SceneUpdate`), one pose of the cloud per second of log time, and the I_av maps
//! as `foxglove.Grid`. Pure data: [`viewer::write_messages`] writes them.
//!
//! Frames ([`FrameId`]): `world` (the patient frame) → `robot_base` (the base position and the
//! preset's mounting) → `robot_link_1` … `robot_link_n`, `robot_tool`; `world` → `arm_base` →
//! `arm_link_1` … `arm_link_7`, `arm_hand` (the patient's arm at the pose's posture). Every
//! robot solid is drawn in its link's frame, so the 3-D panel moves them with `/tf`; the
//! patient's segments and the furniture are drawn in `world`.

use crate::station::Station;
use crate::Result;
use kinematics::geometry::Solid;
use kinematics::{Pose, Rotation3, Vector3};
use manipulability::{alignment_index, Ellipsoid};
use viewer::draw::{self, palette};
use viewer::message::{
    Body, FrameTransform, FrameTransforms, Grid, PackedElementField, PoseValue, SceneEntity,
    SceneUpdate, SizedPrimitive, TextPrimitive, Time, Vector2, FLOAT32, UINT8,
};
use viewer::{FrameId, Message};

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

/// The MCAP options of a scene file (the library named `rehab-layout scene`).
pub fn write_options() -> viewer::WriteOptions {
    viewer::WriteOptions::new()
        .with_library(concat!("rehab-layout scene ", env!("CARGO_PKG_VERSION")))
}

/// An ellipsoid drawn at `centre`, its semi-axes scaled by `scale`.
fn ellipsoid(
    centre: &Vector3,
    e: &Ellipsoid,
    scale: f64,
    c: viewer::message::Color,
) -> SizedPrimitive {
    draw::ellipsoid(centre, &e.axes, &e.semi_axes, scale, c)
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
    let robot_names = FrameId::robot_chain(robot.dof());
    let mut out = Vec::new();
    for (k, (p, hp)) in eval.poses.iter().zip(station.human_poses()).enumerate() {
        let ns = start_ns + k as u64 * 1_000_000_000;
        let ts = Time::from_ns(ns);
        // The frame tree: each frame relative to its parent.
        let rf = robot.link_frames(&p.robot_q)?;
        let hf = &hp.frames;
        let arm_names = FrameId::arm_chain(hf.len() - 2);
        let mut tf = vec![FrameTransform::new(
            ts,
            FrameId::World,
            FrameId::RobotBase,
            &(at_base * rf[0]),
        )];
        draw::chain_transforms(ts, &robot_names, &rf, &mut tf);
        tf.push(FrameTransform::new(
            ts,
            FrameId::World,
            FrameId::ArmBase,
            &hf[0],
        ));
        draw::chain_transforms(ts, &arm_names, hf, &mut tf);
        out.push(Message::new(
            TOPIC_TF,
            ns,
            Body::FrameTransforms(FrameTransforms { transforms: tf }),
        ));
        // The solids.
        let mut entities = draw::robot_entities(robot, ts);
        let mut patient = body.fixed.clone();
        patient.extend(body.arm_solids(hf));
        entities.extend(draw::patient_and_furniture(ts, &patient, furniture));
        // The cloud's targets, the ellipsoids at this pose's hand, and a label.
        let mut marks = SceneEntity::new(ts, FrameId::World, "pose").frame_locked();
        for (j, t) in station.human_poses().iter().enumerate() {
            marks.spheres.push(SizedPrimitive {
                pose: PoseValue::at(&t.target.translation.vector),
                size: viewer::message::Vector3::repeat(0.02),
                color: if j == k {
                    palette::MARK
                } else {
                    palette::TARGET
                },
            });
        }
        let hand = hp.hand.translation.vector;
        if p.closed {
            let robot_e = station.robot_ellipsoids(&p.robot_q)?.get(kind).normalised();
            let human_e = match kind {
                manipulability::EllipsoidKind::Velocity => hp.velocity,
                manipulability::EllipsoidKind::Force => hp.force,
            };
            let c = draw::index_colour(alignment_index(&human_e, &robot_e));
            marks
                .spheres
                .push(ellipsoid(&hand, &human_e, 0.15, palette::PATIENT_ELLIPSOID));
            marks.spheres.push(ellipsoid(&hand, &robot_e, 0.15, c));
        }
        marks.texts.push(TextPrimitive::label(
            &(hand + Vector3::new(0.0, 0.0, 0.12)),
            format!(
                "{}: velocity {:.3}, force {:.3}, {}{}",
                p.label,
                p.velocity,
                p.force,
                if p.closed { "closed" } else { "open" },
                p.branch.map(|b| format!(", {b}")).unwrap_or_default()
            ),
        ));
        entities.push(marks);
        out.push(Message::new(
            TOPIC_SCENE,
            ns,
            Body::SceneUpdate(SceneUpdate::of(entities)),
        ));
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
/// assert_eq!(messages[0].schema().name, "foxglove.Grid");
/// ```
pub fn map_grids(results: &[crate::layout::PlaneResult], ns: u64) -> Vec<Message> {
    const STRIDE: usize = 8;
    let ts = Time::from_ns(ns);
    let mut out = Vec::new();
    let mut marks = SceneEntity::new(ts, FrameId::World, "optima").frame_locked();
    let count = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
    for p in results {
        let map = &p.map;
        let (nx, ny) = (map.xs.len(), map.ys.len());
        let step = |v: &[f64]| if v.len() > 1 { v[1] - v[0] } else { 0.1 };
        let (dx, dy) = (step(&map.xs), step(&map.ys));
        for o in &p.objectives {
            let mut data = vec![0u8; nx * ny * STRIDE];
            for ix in 0..nx {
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
            let field = |name: &'static str, offset: u32, kind: u8| PackedElementField {
                name,
                offset,
                kind,
            };
            out.push(Message::new(
                map_topic(&map.plane.name, &o.name),
                ns,
                Body::Grid(Grid {
                    timestamp: ts,
                    frame_id: FrameId::World,
                    pose: PoseValue::at(&corner),
                    column_count: count(nx),
                    cell_size: Vector2 { x: dx, y: dy },
                    row_stride: count(nx * STRIDE),
                    cell_stride: count(STRIDE),
                    fields: vec![
                        field("i_av", 0, FLOAT32),
                        field("red", 4, UINT8),
                        field("green", 5, UINT8),
                        field("blue", 6, UINT8),
                        field("alpha", 7, UINT8),
                    ],
                    data,
                }),
            ));
            let best = o.refined.as_ref().unwrap_or(&o.grid);
            let at = Vector3::from(best.base);
            marks.spheres.push(SizedPrimitive {
                pose: PoseValue::at(&at),
                size: viewer::message::Vector3::repeat(0.05),
                color: palette::MARK,
            });
            marks.texts.push(TextPrimitive::label(
                &(at + Vector3::new(0.0, 0.0, 0.08)),
                format!(
                    "plane {} {}: I_av {:.4} at ({:.3}, {:.3}, {:.3})",
                    map.plane.name, o.name, best.value, at.x, at.y, at.z
                ),
            ));
        }
    }
    out.push(Message::new(
        TOPIC_OPTIMA,
        ns,
        Body::SceneUpdate(SceneUpdate::of(vec![marks])),
    ));
    out
}
