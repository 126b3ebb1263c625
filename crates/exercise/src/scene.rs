//! A session in 3-D for Foxglove (docs/scenes.md): the robot's joints along the session on
//! `/tf`, the exercise drawn on `/scene`, the phase changes on `/log` and the joint positions
//! on `/robot/joints`, written into the same MCAP file as the session's own channels.
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/tf` | `foxglove.FrameTransforms` | `world` → `robot_base` → `robot_link_1` … `robot_link_n` → `robot_tool` from the robot's joints; with a patient arm, `world` → `arm_base` → `arm_link_1` … `arm_link_7` → `arm_hand` |
//! | `/scene` | `foxglove.SceneUpdate` | once: the caller's entities (robot solids, patient, furniture), the exercise line `P_i → P_f` and the stiffness cone; then at every scene step the patient's force (red) and the robot's (blue) as arrows at the handle (0.01 m per N) and the patient's arm |
//! | `/log` | `foxglove.Log` | each phase change (INFO), and where the robot cannot follow the handle (WARNING) |
//! | `/robot/joints` | `rehab.JointPositions` | joint names and values (rad), whether the robot reaches the handle, the residual (m) |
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

use crate::json_write as jw;
use crate::log::{write_timestamp, ChannelId, McapSink};
use crate::session::{Sample, SampleSink};
use crate::subject::SubjectParams;
use crate::{Error, ExerciseConfig, Phase, Result, Vector3};
use kinematics::ik::ur::UrSolver;
use kinematics::ik::{self as numerical, IkOptions};
use kinematics::{Chain, Pose, Rotation3};
use std::io::{Seek, Write};

/// Topic of the frame tree.
pub const TOPIC_TF: &str = "/tf";
/// Topic of the drawn scene.
pub const TOPIC_SCENE: &str = "/scene";
/// Topic of the phase changes and warnings.
pub const TOPIC_LOG: &str = "/log";
/// Topic of the robot's joint positions.
pub const TOPIC_JOINTS: &str = "/robot/joints";

/// Default: the 3-D channels every 10th control step (50 Hz at 500 Hz).
pub const DEFAULT_SCENE_EVERY: u32 = 10;

/// How far the robot's tool, at a recording's joints, may lie from the recorded TCP for the
/// two to count as the same pose (m): beyond it the scene's robot (or its tool) is not the one
/// that made the recording.
pub const RECORDED_TCP_TOLERANCE_M: f64 = 1e-3;

/// Arrow length per newton of force (m/N).
pub const ARROW_M_PER_N: f64 = 0.01;

/// The schema of `/robot/joints`.
pub const JOINTS_SCHEMA: &str = concat!(
    r#"{"title":"rehab.JointPositions","description":"The robot's joint positions at one instant","type":"object","properties":{"timestamp":"#,
    r#"{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}},"required":["sec","nsec"]}"#,
    r#","names":{"type":"array","items":{"type":"string"}},"positions":{"type":"array","items":{"type":"number"},"description":"rad (revolute) or m (prismatic), in the order of names"},"#,
    r#""source":{"type":"string","enum":["recorded","ik"]},"reached":{"type":"boolean","description":"whether the tool is at the handle pose"},"residual_m":{"type":"number","minimum":0,"description":"distance between the tool and the handle"}},"#,
    r#""required":["timestamp","names","positions","source","reached","residual_m"]}"#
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
    entities: Vec<serde_json::Value>,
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

    /// `foxglove.SceneEntity` JSON values drawn once at the start (robot solids in the
    /// `robot_link_i` frames, the patient, furniture in `world`).
    pub fn entities(mut self, entities: Vec<serde_json::Value>) -> Self {
        self.entities = entities;
        self
    }

    /// The patient's arm, following the handle.
    pub fn patient_arm(mut self, arm: PatientArm) -> Self {
        self.arm = Some(arm);
        self
    }

    /// Writes the 3-D channels every `n`-th control step (`n ≥ 1`).
    pub fn every(mut self, n: u32) -> Result<Self> {
        if n == 0 {
            return Err(Error::InvalidConfig {
                field: "scene every".into(),
                reason: "must be at least 1 (every control step)".into(),
            });
        }
        self.every = n;
        Ok(self)
    }

    fn validate(&self) -> Result<()> {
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

/// Frame `i` of a chain of `dof` joints: `{prefix}{i}`, the root for 0, `tip` for `dof + 1`.
fn frame_name(i: usize, dof: usize, root: &str, prefix: &str, tip: &str) -> String {
    match i {
        0 => root.to_string(),
        i if i == dof + 1 => tip.to_string(),
        i => format!("{prefix}{i}"),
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
    robot_frames: Vec<String>,
    arm_frames: Vec<String>,
    names: Vec<String>,
    channels: [ChannelId; 4],
    q: Vec<f64>,
    arm_q: Vec<f64>,
    step: u64,
    unreached: u64,
    warned: bool,
    buf: Vec<u8>,
}

impl<W: Write + Seek> SceneSink<W> {
    /// Adds the 3-D channels of `scene` to `inner`.
    ///
    /// # Errors
    /// A scene whose initial joints or arm seed do not fit its chains, or an MCAP error.
    pub fn new(mut inner: McapSink<W>, scene: SessionScene) -> Result<Self> {
        scene.validate()?;
        let channels = [
            inner.add_channel(
                TOPIC_TF,
                "foxglove.FrameTransforms",
                crate::foxglove::FRAME_TRANSFORMS,
            )?,
            inner.add_channel(
                TOPIC_SCENE,
                "foxglove.SceneUpdate",
                crate::foxglove::SCENE_UPDATE,
            )?,
            inner.add_channel(TOPIC_LOG, "foxglove.Log", crate::foxglove::LOG)?,
            inner.add_channel(TOPIC_JOINTS, "rehab.JointPositions", JOINTS_SCHEMA)?,
        ];
        let robot = &scene.robot;
        let n = robot.dof();
        let robot_frames = (0..=n + 1)
            .map(|i| frame_name(i, n, "robot_base", "robot_link_", "robot_tool"))
            .collect();
        let arm_frames = scene
            .arm
            .as_ref()
            .map(|a| {
                let m = a.chain.dof();
                (0..=m + 1)
                    .map(|i| frame_name(i, m, "arm_base", "arm_link_", "arm_hand"))
                    .collect()
            })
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
            buf: Vec::with_capacity(4096),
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

    fn write_transforms(
        buf: &mut Vec<u8>,
        ns: u64,
        names: &[String],
        frames: &[Pose],
        first: &mut bool,
    ) {
        for i in 1..frames.len() {
            let rel = frames[i - 1].inverse() * frames[i];
            transform(buf, ns, &names[i - 1], &names[i], &rel, first);
        }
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
                self.log(s.t, 3, &text)?;
            }
        } else {
            self.warned = false;
        }
        let ns = self.inner.stamp_ns(s.t);
        let err = |e: kinematics::Error| Error::InvalidConfig {
            field: "robot joints".into(),
            reason: e.to_string(),
        };
        let frames = self.scene.robot.link_frames(&self.q).map_err(err)?;
        let hand_world =
            self.scene.world_from_robot * kinematics::geometry::Point3::from(s.position);
        self.follow_arm(&hand_world.coords)?;
        let b = &mut self.buf;
        b.clear();
        b.extend_from_slice(br#"{"transforms":["#);
        let mut first = true;
        if world_static {
            let base = self.scene.world_from_robot * frames[0];
            transform(b, ns, "world", "robot_base", &base, &mut first);
        }
        Self::write_transforms(b, ns, &self.robot_frames, &frames, &mut first);
        let arm_frames = match &self.scene.arm {
            Some(arm) => Some(arm.chain.link_frames(&self.arm_q).map_err(err)?),
            None => None,
        };
        if let Some(af) = &arm_frames {
            if world_static {
                transform(b, ns, "world", "arm_base", &af[0], &mut first);
            }
            Self::write_transforms(b, ns, &self.arm_frames, af, &mut first);
        }
        b.extend_from_slice(b"]}");
        let channel = self.channels[0];
        self.inner.write(channel, s.t, &self.buf)?;
        // Joint positions.
        let b = &mut self.buf;
        b.clear();
        b.push(b'{');
        write_timestamp(b, ns);
        b.extend_from_slice(br#","names":["#);
        for (i, n) in self.names.iter().enumerate() {
            if i > 0 {
                b.push(b',');
            }
            jw::string(b, n);
        }
        b.extend_from_slice(br#"],"positions":["#);
        for (i, v) in self.q.iter().enumerate() {
            if i > 0 {
                b.push(b',');
            }
            jw::num(b, *v);
        }
        b.extend_from_slice(if s.joints.is_some() {
            br#"],"source":"recorded""#
        } else {
            br#"],"source":"ik""#
        });
        b.extend_from_slice(if reached {
            br#","reached":true,"residual_m":"#
        } else {
            br#","reached":false,"residual_m":"#
        });
        jw::num(b, residual);
        b.push(b'}');
        let channel = self.channels[3];
        self.inner.write(channel, s.t, &self.buf)?;
        // Forces at the handle, and the arm.
        let rot = self.scene.world_from_robot.rotation;
        let b = &mut self.buf;
        b.clear();
        b.extend_from_slice(br#"{"deletions":[],"entities":["#);
        entity_open(b, ns, "world", "exercise/forces", false);
        let mut first = true;
        for (f, c) in [(s.f_patient, RED), (s.f_robot, BLUE)] {
            arrow(b, &hand_world.coords, &(rot * f), c, &mut first);
        }
        entity_close(b);
        if let (Some(arm), Some(af)) = (&self.scene.arm, &arm_frames) {
            b.push(b',');
            entity_open(b, ns, "world", "patient/arm", false);
            b.extend_from_slice(
                br#"],"cubes":[],"spheres":[],"cylinders":[],"lines":[{"type":0,"pose":"#,
            );
            pose(b, &Pose::identity());
            b.extend_from_slice(br#","thickness":0.07,"scale_invariant":false,"points":["#);
            for (k, &i) in arm.drawn_frames.iter().enumerate() {
                if k > 0 {
                    b.push(b',');
                }
                vec3(b, &af[i].translation.vector);
            }
            b.extend_from_slice(br#"],"color":"#);
            colour(b, SKIN);
            b.extend_from_slice(br#","colors":[],"indices":[]}"#);
            entity_close_after_lines(b);
        }
        b.extend_from_slice(b"]}");
        let channel = self.channels[1];
        self.inner.write(channel, s.t, &self.buf)
    }

    fn log(&mut self, t: f64, level: u8, text: &str) -> Result<()> {
        let ns = self.inner.stamp_ns(t);
        let b = &mut self.buf;
        b.clear();
        b.push(b'{');
        write_timestamp(b, ns);
        b.extend_from_slice(br#","level":"#);
        jw::uint(b, u64::from(level));
        b.extend_from_slice(br#","message":"#);
        jw::string(b, text);
        b.extend_from_slice(br#","name":"exercise","file":"","line":0}"#);
        let channel = self.channels[2];
        self.inner.write(channel, t, &self.buf)
    }

    /// The entities drawn once: the caller's, the exercise line and the stiffness cone.
    fn fixed_scene(&mut self, config: &ExerciseConfig) -> Result<()> {
        let ns = self.inner.stamp_ns(0.0);
        let w = &self.scene.world_from_robot;
        let a = (w * kinematics::geometry::Point3::from(config.start())).coords;
        let f = (w * kinematics::geometry::Point3::from(config.target())).coords;
        let mut body = serde_json::json!({"deletions": [], "entities": []});
        let ts = serde_json::json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000});
        let list = body["entities"].as_array_mut().expect("a list");
        for e in &self.scene.entities {
            let mut e = e.clone();
            e["timestamp"] = ts.clone();
            list.push(e);
        }
        let text = serde_json::to_string(&body).map_err(|e| Error::InvalidConfig {
            field: "scene entities".into(),
            reason: format!("cannot be written: {e}"),
        })?;
        let mut b = text.into_bytes();
        // Remove the closing `]}` and append the exercise.
        b.truncate(b.len() - 2);
        if !self.scene.entities.is_empty() {
            b.push(b',');
        }
        let axis = f - a;
        let length = axis.norm();
        let along = Rotation3::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
            Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        });
        entity_open(&mut b, ns, "world", "exercise/line", false);
        b.extend_from_slice(br#"],"cubes":[],"spheres":["#);
        for (k, (p, c)) in [(a, GREEN), (f, GOLD)].iter().enumerate() {
            if k > 0 {
                b.push(b',');
            }
            b.extend_from_slice(br#"{"pose":"#);
            pose(
                &mut b,
                &Pose::from_parts((*p).into(), Rotation3::identity()),
            );
            b.extend_from_slice(br#","size":{"x":0.03,"y":0.03,"z":0.03},"color":"#);
            colour(&mut b, *c);
            b.push(b'}');
        }
        // The cone: apex at P_f, radius σ·|P_f − P_i| at P_i (ρ = σ·d).
        b.extend_from_slice(br#"],"cylinders":[{"pose":"#);
        pose(&mut b, &Pose::from_parts(((a + f) / 2.0).into(), along));
        let d = 2.0 * config.sigma * length;
        b.extend_from_slice(br#","size":"#);
        jw::xyz(&mut b, d, d, length);
        b.extend_from_slice(br#","bottom_scale":1,"top_scale":0,"color":"#);
        colour(&mut b, CONE);
        b.extend_from_slice(br#"}],"lines":[{"type":0,"pose":"#);
        pose(&mut b, &Pose::identity());
        b.extend_from_slice(br#","thickness":0.004,"scale_invariant":false,"points":["#);
        vec3(&mut b, &a);
        b.push(b',');
        vec3(&mut b, &f);
        b.extend_from_slice(br#"],"color":"#);
        colour(&mut b, GOLD);
        b.extend_from_slice(br#","colors":[],"indices":[]}"#);
        entity_close_after_lines(&mut b);
        b.extend_from_slice(b"]}");
        let channel = self.channels[1];
        self.inner.write(channel, 0.0, &b)
    }
}

type Rgba = [f64; 4];
const RED: Rgba = [0.9, 0.2, 0.2, 1.0];
const BLUE: Rgba = [0.2, 0.4, 1.0, 1.0];
const GREEN: Rgba = [0.2, 0.8, 0.3, 1.0];
const GOLD: Rgba = [1.0, 0.8, 0.2, 1.0];
const CONE: Rgba = [1.0, 0.8, 0.2, 0.15];
const SKIN: Rgba = [0.95, 0.75, 0.6, 0.9];

fn vec3(b: &mut Vec<u8>, v: &Vector3) {
    jw::xyz(b, v.x, v.y, v.z);
}

fn quat(b: &mut Vec<u8>, r: &Rotation3) {
    let q = kinematics::nalgebra::UnitQuaternion::from_rotation_matrix(r);
    jw::xyzw(b, q.i, q.j, q.k, q.w);
}

fn pose(b: &mut Vec<u8>, p: &Pose) {
    b.extend_from_slice(br#"{"position":"#);
    vec3(b, &p.translation.vector);
    b.extend_from_slice(br#","orientation":"#);
    quat(b, &p.rotation);
    b.push(b'}');
}

fn colour(b: &mut Vec<u8>, c: Rgba) {
    b.extend_from_slice(br#"{"r":"#);
    jw::num(b, c[0]);
    b.extend_from_slice(br#","g":"#);
    jw::num(b, c[1]);
    b.extend_from_slice(br#","b":"#);
    jw::num(b, c[2]);
    b.extend_from_slice(br#","a":"#);
    jw::num(b, c[3]);
    b.push(b'}');
}

fn transform(b: &mut Vec<u8>, ns: u64, parent: &str, child: &str, p: &Pose, first: &mut bool) {
    if !*first {
        b.push(b',');
    }
    *first = false;
    b.push(b'{');
    write_timestamp(b, ns);
    b.extend_from_slice(br#","parent_frame_id":"#);
    jw::string(b, parent);
    b.extend_from_slice(br#","child_frame_id":"#);
    jw::string(b, child);
    b.extend_from_slice(br#","translation":"#);
    vec3(b, &p.translation.vector);
    b.extend_from_slice(br#","rotation":"#);
    quat(b, &p.rotation);
    b.push(b'}');
}

/// Opens a `SceneEntity` up to its `arrows` list (left open).
fn entity_open(b: &mut Vec<u8>, ns: u64, frame: &str, id: &str, frame_locked: bool) {
    b.push(b'{');
    write_timestamp(b, ns);
    b.extend_from_slice(br#","frame_id":"#);
    jw::string(b, frame);
    b.extend_from_slice(br#","id":"#);
    jw::string(b, id);
    b.extend_from_slice(if frame_locked {
        br#","lifetime":{"sec":0,"nsec":0},"frame_locked":true,"metadata":[],"arrows":["#
    } else {
        br#","lifetime":{"sec":0,"nsec":0},"frame_locked":false,"metadata":[],"arrows":["#
    });
}

/// Closes an entity opened by [`entity_open`] right after its arrows.
fn entity_close(b: &mut Vec<u8>) {
    b.extend_from_slice(
        br#"],"cubes":[],"spheres":[],"cylinders":[],"lines":[],"triangles":[],"texts":[],"models":[]}"#,
    );
}

/// Closes an entity after its `lines` list's last element.
fn entity_close_after_lines(b: &mut Vec<u8>) {
    b.extend_from_slice(br#"],"triangles":[],"texts":[],"models":[]}"#);
}

/// An arrow for force `f` (world frame) with its tail at `at`, 0.01 m per N; none for a
/// force under 0.1 N.
fn arrow(b: &mut Vec<u8>, at: &Vector3, f: &Vector3, c: Rgba, first: &mut bool) {
    let n = f.norm();
    if n < 0.1 {
        return;
    }
    if !*first {
        b.push(b',');
    }
    *first = false;
    let r = Rotation3::rotation_between(&Vector3::x(), f)
        .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI));
    let length = n * ARROW_M_PER_N;
    let head = (0.3 * length).min(0.04);
    b.extend_from_slice(br#"{"pose":"#);
    pose(b, &Pose::from_parts((*at).into(), r));
    b.extend_from_slice(br#","shaft_length":"#);
    jw::num(b, length - head);
    b.extend_from_slice(br#","shaft_diameter":0.008,"head_length":"#);
    jw::num(b, head);
    b.extend_from_slice(br#","head_diameter":0.02,"color":"#);
    colour(b, c);
    b.push(b'}');
}

impl<W: Write + Seek> SampleSink for SceneSink<W> {
    fn begin(&mut self, config: &ExerciseConfig, subject: &SubjectParams, seed: u64) -> Result<()> {
        self.inner.begin(config, subject, seed)?;
        self.fixed_scene(config)
    }

    fn sample(&mut self, s: &Sample) -> Result<()> {
        self.inner.sample(s)?;
        let due = self.step % u64::from(self.scene.every) == 0 || s.phase == Phase::Done;
        // The world's fixed transforms once per 50 scene steps (a replay that starts late
        // still finds them soon).
        let world_static = self.step % (50 * u64::from(self.scene.every)) == 0;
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
        self.log(t, 2, &text)
    }
}
