//! The session log writer: a [`SampleSink`] that writes a session's channels through the
//! project's MCAP writer ([`viewer::McapWriter`]).

use super::{
    ros2, LogOptions, RECORDED_ROBOT_SCHEMA, SESSION_CHANNELS, TOPIC_RECORDED_ROBOT, TOPIC_TF,
};
use crate::session::{Sample, SampleSink};
use crate::subject::SubjectParams;
use crate::{Error, ExerciseConfig, Phase, Result};
use serde::Serialize;
use std::io::{Seek, Write};
use viewer::message::{FrameTransform, FrameTransforms, Time, Vector3};
use viewer::{ChannelId, FrameId, McapWriter, Schema};

/// The frame the state messages name (`FrameId::Exercise`).
const EXERCISE_FRAME: &str = "exercise";

/// A [`SampleSink`] writing MCAP to any `Write + Seek`.
///
/// # Examples
/// ```
/// use exercise::log::{LogOptions, McapSink};
/// use exercise::{session, subject::SubjectParams, ExerciseConfig};
/// let mut sink = McapSink::new(std::io::Cursor::new(Vec::new()), LogOptions::default()).unwrap();
/// let cfg = ExerciseConfig { repetitions: 1, ..ExerciseConfig::default() };
/// session::simulate(&cfg, &SubjectParams::control(), 7, &mut sink).unwrap();
/// let bytes = sink.finish().unwrap().into_inner();
/// assert_eq!(&bytes[..8], b"\x89MCAP0\r\n");
/// ```
pub struct McapSink<W: Write + Seek> {
    writer: McapWriter<W>,
    channels: [ChannelId; 6],
    step: u64,
    options: LogOptions,
    mode: &'static str,
    buf: Vec<u8>,
    /// The `/robot/state` channel, added at a replay's first recorded row.
    recorded: Option<ChannelId>,
    /// `/tf`, where the exercise frame is placed in `world`.
    tf: ChannelId,
    /// Where the exercise frame stands in `world`.
    world_from_exercise: kinematics::Pose,
    /// Control steps between two placements of the exercise frame (one second).
    steps_per_placement: u64,
}

/// `/exercise/config`: the configuration, subject and seed.
#[derive(Serialize)]
struct ConfigMessage<'a> {
    timestamp: Time,
    config: &'a ExerciseConfig,
    subject: &'a SubjectParams,
    seed: u64,
}

/// `/exercise/events`: a phase transition.
#[derive(Serialize)]
struct EventMessage {
    timestamp: Time,
    from: &'static str,
    to: &'static str,
    repetition: u32,
}

/// `/robot/state`: what a recording says of the robot beyond the handle.
#[derive(Serialize)]
struct RecordedMessage<'a> {
    timestamp: Time,
    force: Vector3,
    torque: Vector3,
    #[serde(skip_serializing_if = "Option::is_none")]
    joint_positions: Option<&'a [f64; 6]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    joint_velocities: Option<&'a [f64; 6]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    joint_currents: Option<&'a [f64; 6]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    joint_torques: Option<&'a [f64; 6]>,
}

impl<W: Write + Seek> McapSink<W> {
    /// Starts a log on `w`.
    ///
    /// # Errors
    /// Invalid options ([`LogOptions::validate`]) or the writer's error.
    pub fn new(w: W, options: LogOptions) -> Result<Self> {
        options.validate()?;
        let writer = McapWriter::new(w, &options.mcap)?;
        Self::start(writer, options)
    }

    /// Starts a log on `w` whose compression and writing run on a thread of their own while
    /// the caller simulates and formats the next messages, on a second core; the same bytes
    /// ([`McapWriter::on_writer_thread`]; docs/performance.md has what it gains). Errors of the
    /// writer thread come back at the sink's next call or at [`McapSink::finish`].
    ///
    /// # Examples
    /// ```
    /// use exercise::log::{LogOptions, McapSink};
    /// let sink = McapSink::on_writer_thread(std::io::Cursor::new(Vec::new()), LogOptions::default())
    ///     .unwrap();
    /// let bytes = sink.finish().unwrap().into_inner();
    /// assert_eq!(&bytes[..8], b"\x89MCAP0\r\n");
    /// ```
    pub fn on_writer_thread(w: W, options: LogOptions) -> Result<Self>
    where
        W: Send + 'static,
    {
        options.validate()?;
        let writer = McapWriter::on_writer_thread(w, &options.mcap)?;
        Self::start(writer, options)
    }

    fn start(mut writer: McapWriter<W>, options: LogOptions) -> Result<Self> {
        let mut channels = [None; 6];
        for (slot, c) in channels.iter_mut().zip(&SESSION_CHANNELS) {
            *slot = Some(writer.add_channel(c.topic, &c.schema)?);
        }
        let channels = channels.map(|c| c.expect("every session channel was added"));
        let tf = writer.add_channel(TOPIC_TF, &viewer::schema::FRAME_TRANSFORMS)?;
        Ok(Self {
            writer,
            channels,
            step: 0,
            options,
            mode: "easy",
            buf: Vec::with_capacity(512),
            recorded: None,
            tf,
            world_from_exercise: kinematics::Pose::identity(),
            steps_per_placement: 500,
        })
    }

    /// Places the exercise frame (the frame of `P_i`, `P_f` and the samples, [`FrameId::Exercise`])
    /// in `world` (default: where `world` is); the log's `/tf` says so at its start and every
    /// second after, so that a viewer starting anywhere in the log places the session's poses
    /// and forces.
    pub fn place_exercise(&mut self, world_from_exercise: kinematics::Pose) {
        self.world_from_exercise = world_from_exercise;
    }

    /// The `/tf` channel (a scene adds its frames there).
    pub fn tf_channel(&self) -> ChannelId {
        self.tf
    }

    /// Writes `world → exercise` on `/tf` at session time `t`.
    fn place_exercise_frame(&mut self, t: f64) -> Result<()> {
        let tf = FrameTransforms {
            transforms: vec![FrameTransform::new(
                self.stamp(t),
                FrameId::World,
                FrameId::Exercise,
                &self.world_from_exercise,
            )],
        };
        self.write_json(self.tf, TOPIC_TF, t, &tf)
    }

    /// Adds a channel on `topic` whose messages follow `schema`.
    pub fn add_channel(&mut self, topic: &str, schema: &Schema) -> Result<ChannelId> {
        Ok(self.writer.add_channel(topic, schema)?)
    }

    /// Writes `message` as JSON on a channel of [`add_channel`](Self::add_channel) at session
    /// time `t` (s; logged at [`LogOptions::stamp_ns`] of `t`, as the message's own `timestamp`
    /// field should be: [`McapSink::stamp`]).
    pub fn write_json<T: Serialize + ?Sized>(
        &mut self,
        channel: ChannelId,
        topic: &str,
        t: f64,
        message: &T,
    ) -> Result<()> {
        let ns = self.options.stamp_ns(t);
        Ok(self.writer.write_json(channel, topic, ns, message)?)
    }

    /// The time stamp of session time `t` (s).
    pub fn stamp(&self, t: f64) -> Time {
        Time::from_ns(self.options.stamp_ns(t))
    }

    /// The log time (ns since the Unix epoch) of session time `t` (s).
    pub fn stamp_ns(&self, t: f64) -> u64 {
        self.options.stamp_ns(t)
    }

    /// Finishes the file (summary, indexes) and returns the inner writer.
    pub fn finish(self) -> Result<W> {
        Ok(self.writer.finish()?)
    }

    /// Writes the CDR message in `self.buf` on session channel `channel` (an index of
    /// [`SESSION_CHANNELS`]).
    fn put(&mut self, channel: usize, t: f64) -> Result<()> {
        let ns = self.options.stamp_ns(t);
        Ok(self.writer.write(self.channels[channel], ns, &self.buf)?)
    }

    /// Writes `message` as JSON on session channel `channel`.
    fn put_json<T: Serialize>(&mut self, channel: usize, t: f64, message: &T) -> Result<()> {
        let id = self.channels[channel];
        self.write_json(id, SESSION_CHANNELS[channel].topic, t, message)
    }
}

fn sample_is_finite(s: &Sample) -> bool {
    let l = &s.law;
    s.t.is_finite()
        && s.position.iter().all(|v| v.is_finite())
        && s.orientation.coords.iter().all(|v| v.is_finite())
        && s.f_patient.iter().all(|v| v.is_finite())
        && s.f_robot.iter().all(|v| v.is_finite())
        && [l.dist, l.d, l.k, l.f_parallel, l.f_perp]
            .iter()
            .all(|v| v.is_finite())
}

/// The events' and the configuration's places in [`SESSION_CHANNELS`].
const EVENTS: usize = 4;
const CONFIG: usize = 5;

impl<W: Write + Seek> SampleSink for McapSink<W> {
    fn begin(&mut self, config: &ExerciseConfig, subject: &SubjectParams, seed: u64) -> Result<()> {
        self.mode = config.mode.as_str();
        self.steps_per_placement = config.rate_hz.round().max(1.0) as u64;
        let message = ConfigMessage {
            timestamp: self.stamp(0.0),
            config,
            subject,
            seed,
        };
        self.put_json(CONFIG, 0.0, &message)?;
        self.place_exercise_frame(0.0)
    }

    fn sample(&mut self, s: &Sample) -> Result<()> {
        if !sample_is_finite(s) {
            return Err(Error::NonFinite {
                t: s.t,
                what: "a sample (position, force or the law's output)".into(),
            });
        }
        let log = self.step.is_multiple_of(u64::from(self.options.every)) || s.phase == Phase::Done;
        if self.step > 0 && self.step.is_multiple_of(self.steps_per_placement) {
            self.place_exercise_frame(s.t)?;
        }
        self.step += 1;
        if !log {
            return Ok(());
        }
        let stamp = ros2::Time::from_ns(self.stamp_ns(s.t))?;
        // Every state message is in the exercise's frame, which `/tf` places in `world`.
        let header = ros2::Header {
            stamp,
            frame_id: EXERCISE_FRAME,
        };
        let (p, o) = (s.position, s.orientation.quaternion());
        let pose = ros2::PoseStamped {
            header,
            pose: ros2::Pose {
                position: ros2::Xyz::from(&p),
                orientation: ros2::Quaternion {
                    x: o.i,
                    y: o.j,
                    z: o.k,
                    w: o.w,
                },
            },
        };
        ros2::encode(&mut self.buf, &pose)?;
        self.put(0, s.t)?;
        for (channel, force) in [(1, &s.f_patient), (2, &s.f_robot)] {
            let message = ros2::Vector3Stamped {
                header,
                vector: ros2::Xyz::from(force),
            };
            ros2::encode(&mut self.buf, &message)?;
            self.put(channel, s.t)?;
        }
        let l = &s.law;
        let state = ros2::ExerciseState {
            stamp,
            phase: s.phase.as_str(),
            repetition: s.repetition,
            mode: self.mode,
            dist_m: l.dist,
            d_m: l.d,
            k_n_per_m: l.k,
            f_parallel_n: l.f_parallel,
            f_perp_n: l.f_perp,
            saturated: l.saturated,
        };
        ros2::encode(&mut self.buf, &state)?;
        self.put(3, s.t)
    }

    fn event(&mut self, t: f64, from: Phase, to: Phase, repetition: u32) -> Result<()> {
        let message = EventMessage {
            timestamp: self.stamp(t),
            from: from.as_str(),
            to: to.as_str(),
            repetition,
        };
        self.put_json(EVENTS, t, &message)
    }

    fn recorded(&mut self, t: f64, robot: &crate::session::RecordedRobot) -> Result<()> {
        let channel = match self.recorded {
            Some(c) => c,
            None => {
                let c = self.add_channel(TOPIC_RECORDED_ROBOT, &RECORDED_ROBOT_SCHEMA)?;
                self.recorded = Some(c);
                c
            }
        };
        let message = RecordedMessage {
            timestamp: self.stamp(t),
            force: Vector3::from(&robot.force),
            torque: Vector3::from(&robot.torque),
            joint_positions: robot.joints.as_ref(),
            joint_velocities: robot.joint_velocities.as_ref(),
            joint_currents: robot.joint_currents.as_ref(),
            joint_torques: robot.joint_torques.as_ref(),
        };
        if viewer::finite::check(&message).is_err() {
            return Err(Error::NonFinite {
                t,
                what: "a recorded robot state".into(),
            });
        }
        self.write_json(channel, TOPIC_RECORDED_ROBOT, t, &message)
    }
}

#[cfg(test)]
mod tests {
    use super::{CONFIG, EVENTS, SESSION_CHANNELS};

    #[test]
    fn the_state_messages_name_the_exercise_frame_of_the_tree() {
        assert_eq!(super::EXERCISE_FRAME, viewer::FrameId::Exercise.to_string());
    }

    #[test]
    fn the_json_channels_are_where_the_sink_writes_them() {
        assert_eq!(SESSION_CHANNELS[EVENTS].topic, super::super::TOPIC_EVENTS);
        assert_eq!(SESSION_CHANNELS[CONFIG].topic, super::super::TOPIC_CONFIG);
    }
}
