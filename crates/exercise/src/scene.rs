//! A session in 3-D for Foxglove (docs/scenes.md): the robot's joints along the session on
//! `/tf`, the exercise drawn on `/scene`, the phase changes on `/log` and the joint positions
//! on `/robot/joints`, written into the same MCAP file as the session's own channels.
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | `world` → `exercise` (the session log's) → `robot_base` → `robot_link_1` … `robot_link_n` → `robot_tool` from the robot's joints; with a patient arm, `world` → `arm_base` → `arm_link_1` … `arm_link_7` → `arm_hand` |
//! | `/scene` | `foxglove.SceneUpdate` | once: the caller's entities (robot solids, patient, furniture), the exercise line `P_i → P_f` and the stiffness cone; then at every scene step the patient's force (red) and the robot's (blue) as arrows at the handle (0.01 m per N) and the patient's arm |
//! | `/log` | `foxglove.Log` | each phase change (INFO), and where the robot cannot follow the handle (WARNING) |
//! | `/robot/joints` | `rehab.JointPositions` | joint names and values (rad), whether the robot reaches the handle, the residual (m); for a robot with link inertials the model's joint torques `efforts_nm` and their largest share of the limits `effort_share` |
//!
//! The joint torques (docs/loads.md) are the recursive Newton–Euler algorithm's at the scene
//! step's joints, with the joints' rates and accelerations by differences between consecutive
//! scene steps (zero at the first), gravity where the robot stands and the robot's force on
//! the handle as the tool's force on its environment; `effort_share` is
//! `max_i |τᵢ| / τ_max,i` (absent without torque limits). Foxglove's Plot panel draws
//! `/robot/joints.efforts_nm[0]` and the rest.
//!
//! The robot's joints come from the recording where it has them (RTDE `actual_q`), otherwise
//! from inverse kinematics of the handle pose: UR arms in closed form, the branch nearest to
//! the previous joints (continuous joint paths), other arms numerically from the previous
//! joints. The patient's arm, where one is given, follows the handle by position-only IK of
//! the arm chain from its previous posture, within the joint limits.
//!
//! The 3-D channels are written every [`DEFAULT_SCENE_EVERY`]-th control step by default
//! (50 Hz at the 500 Hz control rate: Foxglove replays it smoothly), the session's own channels
//! at their own rate.
//!
//! # Examples
//! ```
//! use exercise::log::{LogOptions, McapSink};
//! use exercise::scene::{SceneSink, SessionScene, ToolOrientation};
//! use exercise::{session, subject::SubjectParams, ExerciseConfig};
//!
//! let robot = kinematics::preset::load("ur5e").unwrap();
//! let scene = SessionScene::new(robot).tool(ToolOrientation::FlangeDown);
//! let sink = McapSink::new(std::io::Cursor::new(Vec::new()), LogOptions::default()).unwrap();
//! let mut sink = SceneSink::new(sink, scene).unwrap();
//! let cfg = ExerciseConfig { repetitions: 1, ..ExerciseConfig::default() };
//! session::simulate(&cfg, &SubjectParams::control(), 1, &mut sink).unwrap();
//! assert!(sink.unreached_steps() == 0);
//! let bytes = sink.finish().unwrap().into_inner();
//! assert!(bytes.len() > 1000);
//! ```

use crate::log::McapSink;
use crate::session::{Sample, SampleSink};
use crate::subject::SubjectParams;
use crate::{Error, ExerciseConfig, Phase, Result, Vector3};
use kinematics::ik::ur::UrSolver;
use kinematics::ik::{self as numerical, IkOptions};
use kinematics::{Chain, Pose, Rotation3};
use serde::Serialize;
use std::io::{Seek, Write};
use viewer::draw::{self, palette};
use viewer::message::{
    CylinderPrimitive, FrameTransform, FrameTransforms, LinePrimitive, Log, LogLevel, PoseValue,
    SceneEntity, SceneUpdate, SizedPrimitive, Time,
};
use viewer::{schema, ChannelId, FrameId, Schema};

pub use crate::log::{TOPIC_JOINTS, TOPIC_TF};
/// Topic of the drawn scene.
pub const TOPIC_SCENE: &str = "/scene";
/// Topic of the phase changes and warnings.
pub const TOPIC_LOG: &str = "/log";

/// Default: the 3-D channels every 10th control step (50 Hz at 500 Hz).
pub const DEFAULT_SCENE_EVERY: u32 = 10;

/// How far the robot's tool, at a recording's joints, may lie from the recorded TCP for the
/// two to count as the same pose (m): beyond it the scene's robot (or its tool) is not the one
/// that made the recording.
pub const RECORDED_TCP_TOLERANCE_M: f64 = 1e-3;

/// Arrow length per newton of force (m/N).
pub const ARROW_M_PER_N: f64 = 0.01;

/// The schema of `/robot/joints`.
pub const JOINTS_SCHEMA: Schema = Schema::json(
    "rehab.JointPositions",
    concat!(
        r#"{"title":"rehab.JointPositions","description":"The robot's joint positions at one instant","type":"object","properties":{"timestamp":"#,
        r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"required":["sec","nsec"]}"#,
        r#","names":{"type":"array","items":{"type":"string"}},"positions":{"type":"array","items":{"type":"number"},"description":"rad (revolute) or m (prismatic), in the order of names"},"#,
        r#""source":{"type":"string","enum":["recorded","ik"]},"reached":{"type":"boolean","description":"whether the tool is at the handle pose"},"residual_m":{"type":"number","minimum":0,"description":"distance between the tool and the handle"},"#,
        r#""efforts_nm":{"type":"array","items":{"type":"number"},"description":"the model's joint torques (N m; N for prismatic joints), in the order of names: Newton-Euler with gravity, the rates and accelerations between scene steps and the robot's force on the handle; absent for a robot without link inertials"},"#,
        r#""effort_share":{"type":"number","minimum":0,"description":"max over the joints of |effort| / torque limit; absent without efforts or limits"}},"#,
        r#""required":["timestamp","names","positions","source","reached","residual_m"]}"#
    ),
);

/// The handle's orientation the robot holds, in the robot frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ToolOrientation {
    /// The tool's z axis pointing down (rotation diag(1, −1, −1)): the flange above the
    /// handle, the usual pose of an arm guiding a hand on a table. Simulations, whose handle
    /// does not turn, default to it.
    FlangeDown,
    /// A fixed rotation.
    Fixed(Rotation3),
    /// The sample's own orientation (a recording's TCP orientation).
    Recorded,
}

/// The patient's arm that follows the handle.
#[derive(Debug, Clone)]
pub struct PatientArm {
    /// The arm chain, its base placed at the shoulder in the world frame.
    pub chain: Chain,
    /// The first posture (rad), the start of the first IK.
    pub seed: Vec<f64>,
    /// The link frames drawn as the arm's line (shoulder, elbow, wrist, hand: for the 7-DOF
    /// human arm frames 0, 4, 6 and the tool).
    pub drawn_frames: Vec<usize>,
}

/// What the 3-D channels show: the robot, where it stands, the handle's orientation, the
/// entities drawn once, the patient's arm, and the rate.
#[derive(Debug, Clone)]
pub struct SessionScene {
    robot: Chain,
    world_from_robot: Pose,
    tool: ToolOrientation,
    initial: Option<Vec<f64>>,
    entities: Vec<SceneEntity>,
    arm: Option<PatientArm>,
    every: u32,
}

impl SessionScene {
    /// The scene of `robot` standing at the world's origin (the exercise's robot frame is the
    /// chain's world frame), handle orientation [`ToolOrientation::FlangeDown`], no entities,
    /// no patient, every [`DEFAULT_SCENE_EVERY`]-th step.
    pub fn new(robot: Chain) -> Self {
        Self {
            robot,
            world_from_robot: Pose::identity(),
            tool: ToolOrientation::FlangeDown,
            initial: None,
            entities: Vec::new(),
            arm: None,
            every: DEFAULT_SCENE_EVERY,
        }
    }

    /// Places the robot's frame (the frame of `P_i`, `P_f` and the samples) in the world.
    pub fn placed(mut self, world_from_robot: Pose) -> Self {
        self.world_from_robot = world_from_robot;
        self
    }

    /// The handle orientation the robot's tool holds.
    pub fn tool(mut self, tool: ToolOrientation) -> Self {
        self.tool = tool;
        self
    }

    /// The joints the first IK starts from (default: the middle of each joint's range, or 0);
    /// the branch nearest to them is taken first.
    pub fn initial_joints(mut self, q: Vec<f64>) -> Self {
        self.initial = Some(q);
        self
    }

    /// Entities drawn once at the start (robot solids in the `robot_link_i` frames,
    /// [`viewer::draw::robot_entities`]; the patient and the furniture in `world`), stamped
    /// with the session's start.
    pub fn entities(mut self, entities: Vec<SceneEntity>) -> Self {
        self.entities = entities;
        self
    }

    /// The patient's arm, following the handle.
    pub fn patient_arm(mut self, arm: PatientArm) -> Self {
        self.arm = Some(arm);
        self
    }

    /// Writes the 3-D channels every `n`-th control step (`n ≥ 1`, checked by
    /// [`SceneSink::new`]).
    pub fn every(mut self, n: u32) -> Self {
        self.every = n;
        self
    }

    /// Checks the scene: a rate of at least every control step, initial joints and an arm
    /// seed that fit their chains, drawn frames that exist ([`SceneSink::new`] does first).
    pub fn validate(&self) -> Result<()> {
        if self.every == 0 {
            return Err(Error::InvalidConfig {
                field: "scene every".into(),
                reason: "must be at least 1 (every control step)".into(),
            });
        }
        let bad = |field: &str, e: kinematics::Error| Error::InvalidConfig {
            field: field.into(),
            reason: e.to_string(),
        };
        if let Some(q) = &self.initial {
            self.robot
                .check_q(q)
                .map_err(|e| bad("initial joints", e))?;
        }
        if let Some(arm) = &self.arm {
            arm.chain
                .check_q(&arm.seed)
                .map_err(|e| bad("patient arm seed", e))?;
            if let Some(&i) = arm.drawn_frames.iter().find(|&&i| i > arm.chain.dof() + 1) {
                return Err(Error::InvalidConfig {
                    field: "patient arm drawn frames".into(),
                    reason: format!(
                        "frame {i} does not exist (the chain has frames 0–{})",
                        arm.chain.dof() + 1
                    ),
                });
            }
        }
        Ok(())
    }
}

/// The shortest signed angle from `a` to `b`.
fn wrapped(b: f64, a: f64) -> f64 {
    let d = (b - a).rem_euclid(std::f64::consts::TAU);
    if d > std::f64::consts::PI {
        d - std::f64::consts::TAU
    } else {
        d
    }
}

/// A [`SampleSink`] that writes a session's own channels through a [`McapSink`] and its 3-D
/// channels beside them.
pub struct SceneSink<W: Write + Seek> {
    inner: McapSink<W>,
    scene: SessionScene,
    ur: Option<UrSolver>,
    robot_frames: Vec<FrameId>,
    arm_frames: Vec<FrameId>,
    names: Vec<String>,
    channels: Channels,
    q: Vec<f64>,
    arm_q: Vec<f64>,
    step: u64,
    unreached: u64,
    warned: bool,
    /// The `/tf` message, its room kept from one scene step to the next.
    tf: FrameTransforms,
    /// The joint torques, for a robot with link inertials.
    efforts: Option<Efforts>,
}

/// The 3-D channels.
struct Channels {
    tf: ChannelId,
    scene: ChannelId,
    log: ChannelId,
    joints: ChannelId,
}

/// `/robot/joints`: the robot's joints at one scene step.
#[derive(Serialize)]
struct JointPositions<'a> {
    timestamp: Time,
    names: &'a [String],
    positions: &'a [f64],
    source: &'static str,
    reached: bool,
    residual_m: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    efforts_nm: Option<&'a [f64]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    effort_share: Option<f64>,
}

/// The joint torques along a session: the robot's limits, gravity in its frame, and the
/// previous scene step's time, joints and rates (for the differences).
struct Efforts {
    limits: Option<Vec<f64>>,
    gravity: Vector3,
    previous: Option<(f64, Vec<f64>, Vec<f64>)>,
    tau: Vec<f64>,
}

impl Efforts {
    /// For a robot with link inertials, standing as `world_from_robot` places it.
    fn of(robot: &Chain, world_from_robot: &Pose) -> Option<Self> {
        robot.inertials()?;
        Some(Self {
            limits: robot.torque_limits().ok(),
            gravity: world_from_robot.rotation.inverse() * kinematics::dynamics::GRAVITY,
            previous: None,
            tau: vec![0.0; robot.dof()],
        })
    }

    /// The torques at time `t`, joints `q`, the robot pushing the handle with `force`
    /// (robot frame), and their largest share of the limits.
    fn at(&mut self, robot: &Chain, t: f64, q: &[f64], force: &Vector3) -> Result<Option<f64>> {
        let n = q.len();
        let (qd, qdd) = match &self.previous {
            Some((t0, q0, qd0)) if t > *t0 => {
                let dt = t - t0;
                let qd: Vec<f64> = q.iter().zip(q0).map(|(a, b)| (a - b) / dt).collect();
                let qdd = qd.iter().zip(qd0).map(|(a, b)| (a - b) / dt).collect();
                (qd, qdd)
            }
            _ => (vec![0.0; n], vec![0.0; n]),
        };
        robot
            .inverse_dynamics_into(
                q,
                &qd,
                &qdd,
                &self.gravity,
                &kinematics::dynamics::Wrench::force(*force),
                &mut self.tau,
            )
            .map_err(|e| Error::InvalidConfig {
                field: "robot joints".into(),
                reason: e.to_string(),
            })?;
        self.previous = Some((t, q.to_vec(), qd));
        Ok(self.limits.as_ref().map(|l| {
            self.tau
                .iter()
                .zip(l)
                .map(|(t, l)| t.abs() / l)
                .fold(0.0, f64::max)
        }))
    }
}

impl<W: Write + Seek> SceneSink<W> {
    /// Adds the 3-D channels of `scene` to `inner`.
    ///
    /// # Errors
    /// A scene whose initial joints or arm seed do not fit its chains, or an MCAP error.
    pub fn new(mut inner: McapSink<W>, scene: SessionScene) -> Result<Self> {
        scene.validate()?;
        inner.place_exercise(scene.world_from_robot);
        let channels = Channels {
            tf: inner.tf_channel(),
            scene: inner.add_channel(TOPIC_SCENE, &schema::SCENE_UPDATE)?,
            log: inner.add_channel(TOPIC_LOG, &schema::LOG)?,
            joints: inner.add_channel(TOPIC_JOINTS, &JOINTS_SCHEMA)?,
        };
        let robot = &scene.robot;
        let robot_frames = FrameId::robot_chain(robot.dof());
        let arm_frames = scene
            .arm
            .as_ref()
            .map(|a| FrameId::arm_chain(a.chain.dof()))
            .unwrap_or_default();
        let names = robot.joints().iter().map(|j| j.name.clone()).collect();
        let q = scene.initial.clone().unwrap_or_else(|| {
            robot
                .joints()
                .iter()
                .map(|j| j.limits.map_or(0.0, |l| 0.5 * (l.lower + l.upper)))
                .collect()
        });
        let arm_q = scene
            .arm
            .as_ref()
            .map(|a| a.seed.clone())
            .unwrap_or_default();
        Ok(Self {
            inner,
            ur: UrSolver::new(robot).ok(),
            robot_frames,
            arm_frames,
            names,
            channels,
            q,
            arm_q,
            step: 0,
            unreached: 0,
            warned: false,
            tf: FrameTransforms::default(),
            efforts: Efforts::of(&scene.robot, &scene.world_from_robot),
            scene,
        })
    }

    /// Finishes the file and returns the inner writer.
    pub fn finish(self) -> Result<W> {
        self.inner.finish()
    }

    /// Scene steps at which the robot could not reach the handle pose (its joints then stay
    /// where they were), or at which a recording's joints put its tool more than
    /// [`RECORDED_TCP_TOLERANCE_M`] from the recorded TCP; `/robot/joints` says `reached: false`.
    pub fn unreached_steps(&self) -> u64 {
        self.unreached
    }

    /// The robot's joints for a sample: recorded, or IK of the handle pose nearest to the
    /// previous joints. Returns `(reached, residual)`; the joints stay put when not reached.
    fn follow_robot(&mut self, s: &Sample) -> Result<(bool, f64)> {
        if let Some(q) = s.joints {
            if q.len() == self.q.len() {
                self.q.copy_from_slice(&q);
                // The recorded joints reach the recorded TCP only for the robot (and tool) that
                // made the recording: say so when they do not.
                let at = self.tool_pose_error(s)?;
                return Ok((at <= RECORDED_TCP_TOLERANCE_M, at));
            }
        }
        let rotation = self.tool_rotation(s);
        let target = Pose::from_parts(s.position.into(), rotation);
        let robot = &self.scene.robot;
        if let Some(ur) = &self.ur {
            let prev = &self.q;
            let best = ur
                .solve(&target)
                .solutions
                .into_iter()
                .filter_map(|sol| {
                    // The branch continued from the previous joints (no 2π jump), or as solved
                    // where that leaves the limits; none if neither is within them.
                    let continued: Vec<f64> = sol
                        .q
                        .iter()
                        .zip(prev)
                        .map(|(&b, &a)| a + wrapped(b, a))
                        .collect();
                    let q = [continued, sol.q.to_vec()]
                        .into_iter()
                        .find(|q| robot.within_limits(q, 1e-9))?;
                    let d: f64 = q.iter().zip(prev).map(|(b, a)| (b - a).powi(2)).sum();
                    Some((d, q))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some((_, q)) = best {
                self.q = q;
                return Ok((true, 0.0));
            }
        } else {
            let options = IkOptions::default();
            let sol = numerical::solve(robot, &target, &self.q, &options).map_err(|e| {
                Error::InvalidConfig {
                    field: "robot".into(),
                    reason: e.to_string(),
                }
            })?;
            if sol.converged {
                self.q = sol.q;
                return Ok((true, sol.position_error));
            }
        }
        let at = self.tool_pose_error(s)?;
        Ok((false, at))
    }

    fn tool_rotation(&self, s: &Sample) -> Rotation3 {
        match self.scene.tool {
            ToolOrientation::FlangeDown => Rotation3::from_matrix_unchecked(
                kinematics::Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
            ),
            ToolOrientation::Fixed(r) => r,
            ToolOrientation::Recorded => s.orientation.to_rotation_matrix(),
        }
    }

    /// Distance from the robot's tool at the current joints to the sample's position.
    fn tool_pose_error(&self, s: &Sample) -> Result<f64> {
        let p = self
            .scene
            .robot
            .fk(&self.q)
            .map_err(|e| Error::InvalidConfig {
                field: "robot joints".into(),
                reason: e.to_string(),
            })?;
        Ok((p.translation.vector - s.position).norm())
    }

    /// The patient's arm after the hand at world position `hand`.
    fn follow_arm(&mut self, hand: &Vector3) -> Result<()> {
        let Some(arm) = &self.scene.arm else {
            return Ok(());
        };
        let target = Pose::from_parts((*hand).into(), Rotation3::identity());
        let options = IkOptions::position_only().with_max_iterations(60);
        let sol = numerical::solve(&arm.chain, &target, &self.arm_q, &options).map_err(|e| {
            Error::InvalidConfig {
                field: "patient arm".into(),
                reason: e.to_string(),
            }
        })?;
        self.arm_q = sol.q;
        Ok(())
    }

    /// `/tf`, `/robot/joints` and the moving part of `/scene` at one scene step.
    fn scene_step(&mut self, s: &Sample, world_static: bool) -> Result<()> {
        let (reached, residual) = self.follow_robot(s)?;
        if !reached {
            self.unreached += 1;
            if !self.warned {
                self.warned = true;
                let text = if s.joints.is_some() {
                    format!(
                        "at t = {:.3} s the recorded joints put the robot's tool {residual:.4} m from the recorded TCP: is the scene's robot (and its tool) the one that made the recording?",
                        s.t
                    )
                } else {
                    format!(
                        "the robot cannot reach the handle at t = {:.3} s ({:.3}, {:.3}, {:.3}) m: its joints stay where they were",
                        s.t, s.position.x, s.position.y, s.position.z
                    )
                };
                self.log(s.t, LogLevel::Warning, text)?;
            }
        } else {
            self.warned = false;
        }
        let ts = self.inner.stamp(s.t);
        let err = |e: kinematics::Error| Error::InvalidConfig {
            field: "robot joints".into(),
            reason: e.to_string(),
        };
        let frames = self.scene.robot.link_frames(&self.q).map_err(err)?;
        let hand_world =
            self.scene.world_from_robot * kinematics::geometry::Point3::from(s.position);
        self.follow_arm(&hand_world.coords)?;
        let mut tf = std::mem::take(&mut self.tf);
        tf.transforms.clear();
        if world_static {
            let base = self.scene.world_from_robot * frames[0];
            tf.transforms.push(FrameTransform::new(
                ts,
                FrameId::World,
                FrameId::RobotBase,
                &base,
            ));
        }
        draw::chain_transforms(ts, &self.robot_frames, &frames, &mut tf.transforms);
        let arm_frames = match &self.scene.arm {
            Some(arm) => Some(arm.chain.link_frames(&self.arm_q).map_err(err)?),
            None => None,
        };
        if let Some(af) = &arm_frames {
            if world_static {
                tf.transforms.push(FrameTransform::new(
                    ts,
                    FrameId::World,
                    FrameId::ArmBase,
                    &af[0],
                ));
            }
            draw::chain_transforms(ts, &self.arm_frames, af, &mut tf.transforms);
        }
        self.inner
            .write_json(self.channels.tf, TOPIC_TF, s.t, &tf)?;
        let effort_share = match &mut self.efforts {
            Some(e) => e.at(&self.scene.robot, s.t, &self.q, &s.f_robot)?,
            None => None,
        };
        let joints = JointPositions {
            timestamp: ts,
            names: &self.names,
            positions: &self.q,
            source: if s.joints.is_some() { "recorded" } else { "ik" },
            reached,
            residual_m: residual,
            efforts_nm: self.efforts.as_ref().map(|e| e.tau.as_slice()),
            effort_share,
        };
        self.inner
            .write_json(self.channels.joints, TOPIC_JOINTS, s.t, &joints)?;
        // Forces at the handle, and the arm.
        let rot = self.scene.world_from_robot.rotation;
        let mut forces = SceneEntity::new(ts, FrameId::World, "exercise/forces");
        for (f, c) in [
            (s.f_patient, palette::PATIENT_FORCE),
            (s.f_robot, palette::ROBOT_FORCE),
        ] {
            forces.arrows.extend(draw::force_arrow(
                &hand_world.coords,
                &(rot * f),
                ARROW_M_PER_N,
                c,
            ));
        }
        let mut update = SceneUpdate::of(vec![forces]);
        if let (Some(arm), Some(af)) = (&self.scene.arm, &arm_frames) {
            let mut line = SceneEntity::new(ts, FrameId::World, "patient/arm");
            let points = arm
                .drawn_frames
                .iter()
                .map(|&i| af[i].translation.vector.into())
                .collect();
            line.lines
                .push(LinePrimitive::strip(points, 0.07, palette::SKIN));
            update.entities.push(line);
        }
        self.inner
            .write_json(self.channels.scene, TOPIC_SCENE, s.t, &update)
    }

    fn log(&mut self, t: f64, level: LogLevel, text: String) -> Result<()> {
        let line = Log::new(self.inner.stamp(t), level, "exercise", text);
        self.inner
            .write_json(self.channels.log, TOPIC_LOG, t, &line)
    }

    /// The entities drawn once: the caller's, the exercise line and the stiffness cone.
    fn fixed_scene(&mut self, config: &ExerciseConfig) -> Result<()> {
        let ts = self.inner.stamp(0.0);
        let w = &self.scene.world_from_robot;
        let a = (w * kinematics::geometry::Point3::from(config.start())).coords;
        let f = (w * kinematics::geometry::Point3::from(config.target())).coords;
        let mut entities: Vec<SceneEntity> = self
            .scene
            .entities
            .iter()
            .map(|e| SceneEntity {
                timestamp: ts,
                ..e.clone()
            })
            .collect();
        let axis = f - a;
        let length = axis.norm();
        let along = Rotation3::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
            Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        });
        let mut line = SceneEntity::new(ts, FrameId::World, "exercise/line");
        for (p, c) in [(a, palette::START), (f, palette::END)] {
            line.spheres.push(SizedPrimitive {
                pose: PoseValue::at(&p),
                size: viewer::message::Vector3::repeat(0.03),
                color: c,
            });
        }
        // The cone: apex at P_f, radius σ·|P_f − P_i| at P_i (ρ = σ·d).
        let d = 2.0 * config.sigma * length;
        line.cylinders.push(CylinderPrimitive {
            pose: PoseValue::from(&Pose::from_parts(((a + f) / 2.0).into(), along)),
            size: viewer::message::Vector3 {
                x: d,
                y: d,
                z: length,
            },
            bottom_scale: 1.0,
            top_scale: 0.0,
            color: palette::CONE,
        });
        line.lines.push(LinePrimitive::strip(
            vec![a.into(), f.into()],
            0.004,
            palette::END,
        ));
        entities.push(line);
        self.inner.write_json(
            self.channels.scene,
            TOPIC_SCENE,
            0.0,
            &SceneUpdate::of(entities),
        )
    }
}

impl<W: Write + Seek> SampleSink for SceneSink<W> {
    fn begin(&mut self, config: &ExerciseConfig, subject: &SubjectParams, seed: u64) -> Result<()> {
        self.inner.begin(config, subject, seed)?;
        self.fixed_scene(config)
    }

    fn sample(&mut self, s: &Sample) -> Result<()> {
        self.inner.sample(s)?;
        let due = self.step.is_multiple_of(u64::from(self.scene.every)) || s.phase == Phase::Done;
        // The world's fixed transforms once per 50 scene steps (a replay that starts late
        // still finds them soon).
        let world_static = self.step.is_multiple_of(50 * u64::from(self.scene.every));
        self.step += 1;
        if due {
            self.scene_step(s, world_static)?;
        }
        Ok(())
    }

    fn event(&mut self, t: f64, from: Phase, to: Phase, repetition: u32) -> Result<()> {
        self.inner.event(t, from, to, repetition)?;
        let text = format!(
            "repetition {repetition}: {} → {}",
            from.as_str(),
            to.as_str()
        );
        self.log(t, LogLevel::Info, text)
    }
}
