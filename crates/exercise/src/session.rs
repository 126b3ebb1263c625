//! A session: phases, repetitions and the handle's admittance dynamics at the control rate.

use crate::config::STABILITY_LIMIT;
use crate::law::{self, LawOutput, Line};
use crate::subject::{Subject, SubjectParams};
use crate::{Error, ExerciseConfig, Mode, Phase, Result, Vector3};

/// One control step, as logged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Simulation time (s).
    pub t: f64,
    /// Handle tip position (m).
    pub position: Vector3,
    /// Handle orientation (identity in a simulation, whose handle model does not turn; the
    /// recorded TCP orientation in an RTDE replay).
    pub orientation: crate::UnitQuaternion,
    /// Handle velocity (m/s).
    pub velocity: Vector3,
    /// Force of the patient on the handle (N).
    pub f_patient: Vector3,
    /// Force of the robot on the handle (N).
    pub f_robot: Vector3,
    /// Phase.
    pub phase: Phase,
    /// Repetition (1-based).
    pub repetition: u32,
    /// The force law's quantities (zero outside the guided phase).
    pub law: LawOutput,
    /// The robot's joint positions where recorded (rad; RTDE `actual_q_0..5`), `None` in a
    /// simulation.
    pub joints: Option<[f64; 6]>,
}

/// Checks that the discrete admittance loop is stable with this subject on the handle.
///
/// # Behavior
/// The plant `M·a + B·v = F` is integrated semi-implicitly at `dt = 1/rate_hz`. With the
/// stiffest and most damped the loop can be — the cone's `k_max` plus the subject's
/// impedance amplified by the assist, `k = k_max + (1 + c)·k_s` and
/// `b = B + (1 + c)·b_s` — the update matrix of `x'' = −(k·x + b·v)/M` has
/// `det = 1 − dt·b/M` and `trace = 2 − dt²·k/M − dt·b/M`; both eigenvalues lie inside the
/// unit circle iff `dt·b/M < 2` and `dt²·k/M + 2·dt·b/M < 4` (Jury's criterion). A 10 %
/// margin is required on the second: `dt²·k/M + 2·dt·b/M ≤ 3.6`.
///
/// # Errors
/// [`Error::InvalidConfig`] naming `mass_kg`, `damping_n_s_per_m`, `k_max_n_per_m` and
/// `rate_hz`, with the value of the criterion; also when the subject can never push past
/// its start threshold (the session would never start).
pub fn check_stability(config: &ExerciseConfig, subject: &SubjectParams) -> Result<()> {
    let dt = 1.0 / config.rate_hz;
    let amplify = 1.0 + config.gain.abs();
    let k = config.k_max_n_per_m + amplify * subject.stiffness_n_per_m.max(0.0);
    let b = config.damping_n_s_per_m + amplify * subject.damping_n_s_per_m.max(0.0);
    let m = config.mass_kg;
    let criterion = dt * dt * k / m + 2.0 * dt * b / m;
    if criterion.is_nan() || criterion > STABILITY_LIMIT {
        return Err(Error::InvalidConfig {
            field: "mass_kg / damping_n_s_per_m / k_max_n_per_m / rate_hz".into(),
            reason: format!(
                "the admittance loop would be unstable: dt²·k/M + 2·dt·b/M = {criterion:.3} exceeds {STABILITY_LIMIT} (M = {m} kg, B + subject = {b:.1} N·s/m, k_max + subject = {k:.0} N/m, dt = {dt:.2e} s); raise mass_kg or rate_hz, or lower the damping or k_max"
            ),
        });
    }
    if !subject.can_start() {
        return Err(Error::InvalidConfig {
            field: "subject".into(),
            reason: format!(
                "strength {} N never exceeds the start threshold {} N: the exercise would never start",
                subject.strength_n, subject.threshold_n
            ),
        });
    }
    Ok(())
}

/// What a recording says about the robot beyond the handle's pose and force: the whole tool
/// wrench and, where recorded, the joints' positions, velocities, currents and torques.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordedRobot {
    /// Force on the tool (N; tared).
    pub force: Vector3,
    /// Torque on the tool (N·m; tared).
    pub torque: Vector3,
    /// Joint positions (rad).
    pub joints: Option<[f64; 6]>,
    /// Joint velocities (rad/s).
    pub joint_velocities: Option<[f64; 6]>,
    /// Joint currents (A).
    pub joint_currents: Option<[f64; 6]>,
    /// Joint torques (N·m).
    pub joint_torques: Option<[f64; 6]>,
}

/// Where samples go (an MCAP writer, a collector, or nothing).
pub trait SampleSink {
    /// Called once before the first sample.
    fn begin(&mut self, config: &ExerciseConfig, subject: &SubjectParams, seed: u64) -> Result<()>;
    /// Called once per control step.
    fn sample(&mut self, sample: &Sample) -> Result<()>;
    /// Called at each phase transition (before the first sample of the new phase).
    fn event(&mut self, t: f64, from: Phase, to: Phase, repetition: u32) -> Result<()>;
    /// Called after a replayed recording's sample with what the recording says about the
    /// robot (its whole tool wrench and joint data); simulations never call it. Ignored by
    /// default.
    fn recorded(&mut self, t: f64, robot: &RecordedRobot) -> Result<()> {
        let _ = (t, robot);
        Ok(())
    }
}

/// A sink that keeps nothing (for timing the simulation alone).
#[derive(Debug, Default)]
pub struct NullSink;

impl SampleSink for NullSink {
    fn begin(&mut self, _: &ExerciseConfig, _: &SubjectParams, _: u64) -> Result<()> {
        Ok(())
    }
    fn sample(&mut self, _: &Sample) -> Result<()> {
        Ok(())
    }
    fn event(&mut self, _: f64, _: Phase, _: Phase, _: u32) -> Result<()> {
        Ok(())
    }
}

/// A sink that keeps every sample and event in memory.
#[derive(Debug, Default)]
pub struct Collect {
    /// The samples.
    pub samples: Vec<Sample>,
    /// The events `(t, from, to, repetition)`.
    pub events: Vec<(f64, Phase, Phase, u32)>,
}

impl SampleSink for Collect {
    fn begin(&mut self, _: &ExerciseConfig, _: &SubjectParams, _: u64) -> Result<()> {
        Ok(())
    }
    fn sample(&mut self, s: &Sample) -> Result<()> {
        self.samples.push(*s);
        Ok(())
    }
    fn event(&mut self, t: f64, from: Phase, to: Phase, repetition: u32) -> Result<()> {
        self.events.push((t, from, to, repetition));
        Ok(())
    }
}

/// What happened in one repetition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepetitionOutcome {
    /// Duration of the guided phase (s).
    pub duration_s: f64,
    /// Whether the tip reached `P_f` (rather than the time cap ending the repetition).
    pub completed: bool,
}

/// What happened in a session.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionOutcome {
    /// One entry per repetition.
    pub repetitions: Vec<RepetitionOutcome>,
    /// Control steps simulated.
    pub steps: u64,
}

/// Simulates one session and streams it to `sink`.
///
/// # Behavior
/// At each step of `dt = 1/rate_hz`: the subject's force, then by phase —
/// * SETUP (when `setup_relaxed_s + setup_push_s > 0`): the robot holds the handle at `P_i`
///   for that long while the subject rests, then pushes as hard as it can; then HOLD;
/// * HOLD: the handle stays at `P_i` (the robot holds it: its force is `−F_p`); when
///   `|F_p| > F_t` the exercise starts; a subject who does not push past `F_t` within
///   `max_guided_s` (a tired subject: fatigue lowers the strength from repetition to
///   repetition) ends the session there, HOLD → DONE, with the repetitions done so far;
/// * GUIDED: the admittance `M·a + B·v = F_p + F_robot` with the force law's `F_robot`,
///   integrated semi-implicitly (`v ← v + a·dt`, then `x ← x + v·dt`: stable for the damped
///   plant at 500 Hz); the repetition ends when the tip is within the arrival tolerance of `P_f`
///   (or after `max_guided_s`);
/// * RETURN: the robot drives the handle back to `P_i` along `r` with a minimum-jerk profile;
/// * after `n` repetitions, DONE (one last sample).
///
/// Deterministic: the same configuration, subject and seed give the same samples, bit for bit.
pub fn simulate(
    config: &ExerciseConfig,
    subject: &SubjectParams,
    seed: u64,
    sink: &mut dyn SampleSink,
) -> Result<SessionOutcome> {
    config.validate()?;
    check_stability(config, subject)?;
    let line = Line::new(config.start(), config.target())?;
    let dt = 1.0 / config.rate_hz;
    let mode: Mode = config.mode;
    let assist = 1.0 + config.gain * mode.sign();
    let mut person = Subject::new(subject.clone(), seed, line, assist);
    sink.begin(config, subject, seed)?;
    let (mut x, mut v) = (line.start, Vector3::zeros());
    let mut rep = 1u32;
    let mut step: u64 = 0;
    let mut phase_start = 0.0;
    let mut return_from = line.start;
    let mut outcomes = Vec::new();
    let mut phase = if config.setup_s() > 0.0 {
        person.begin_setup(0.0, config.setup_relaxed_s);
        Phase::Setup
    } else {
        person.begin_hold(0.0, rep);
        Phase::Hold
    };
    loop {
        let t = step as f64 * dt;
        let fp = person.force(t, dt, &x, &v, phase);
        let (f_robot, out) = match phase {
            Phase::Setup | Phase::Hold => (-fp, LawOutput::inactive(&line, &x, -fp)),
            Phase::Guided => {
                let out = law::robot_force(&x, &fp, &line, mode, config);
                (out.force, out)
            }
            Phase::Return | Phase::Done => (
                Vector3::zeros(),
                LawOutput::inactive(&line, &x, Vector3::zeros()),
            ),
        };
        sink.sample(&Sample {
            t,
            position: x,
            orientation: crate::UnitQuaternion::identity(),
            velocity: v,
            f_patient: fp,
            f_robot,
            phase,
            repetition: rep,
            law: out,
            joints: None,
        })?;
        if phase == Phase::Done {
            break;
        }
        step += 1;
        let t_next = step as f64 * dt;
        match phase {
            Phase::Setup => {
                if t_next >= config.setup_s() - 0.5 * dt {
                    sink.event(t_next, Phase::Setup, Phase::Hold, rep)?;
                    phase = Phase::Hold;
                    phase_start = t_next;
                    person.begin_hold(t_next, rep);
                }
            }
            Phase::Hold => {
                if t_next - phase_start > config.max_guided_s {
                    // The subject can no longer start a repetition: the session ends here.
                    sink.event(t_next, Phase::Hold, Phase::Done, rep)?;
                    phase = Phase::Done;
                    continue;
                }
                if fp.norm() > subject.threshold_n {
                    sink.event(t_next, Phase::Hold, Phase::Guided, rep)?;
                    phase = Phase::Guided;
                    phase_start = t_next;
                    person.begin_reach(t_next, x);
                }
            }
            Phase::Guided => {
                let a = (fp + f_robot - v * config.damping_n_s_per_m) / config.mass_kg;
                v += a * dt;
                x += v * dt;
                if !(x.iter().all(|c| c.is_finite()) && v.iter().all(|c| c.is_finite())) {
                    return Err(Error::NonFinite {
                        t: t_next,
                        what: "the handle's state".into(),
                    });
                }
                let arrived = (x - line.target).norm() < config.arrival_tolerance_m;
                let timed_out = t_next - phase_start >= config.max_guided_s;
                if arrived || timed_out {
                    outcomes.push(RepetitionOutcome {
                        duration_s: t_next - phase_start,
                        completed: arrived,
                    });
                    sink.event(t_next, Phase::Guided, Phase::Return, rep)?;
                    phase = Phase::Return;
                    phase_start = t_next;
                    return_from = x;
                }
            }
            Phase::Return => {
                let tau = ((t_next - phase_start) / config.return_duration_s).min(1.0);
                let (s, ds) = crate::subject::min_jerk(tau, config.return_duration_s);
                let span = line.start - return_from;
                x = return_from + span * s;
                v = span * ds;
                if tau >= 1.0 {
                    x = line.start;
                    v = Vector3::zeros();
                    if rep >= config.repetitions {
                        sink.event(t_next, Phase::Return, Phase::Done, rep)?;
                        phase = Phase::Done;
                    } else {
                        rep += 1;
                        sink.event(t_next, Phase::Return, Phase::Hold, rep)?;
                        phase = Phase::Hold;
                        person.begin_hold(t_next, rep);
                    }
                    phase_start = t_next;
                }
            }
            Phase::Done => unreachable!("left the loop"),
        }
    }
    Ok(SessionOutcome {
        repetitions: outcomes,
        steps: step + 1,
    })
}
