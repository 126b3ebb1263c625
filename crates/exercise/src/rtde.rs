//! Import of a recorded session from the cobot's RTDE CSV log.
//!
//! Columns used (others are ignored; the delimiter — comma, semicolon or blank — is detected
//! from the header, as UR's `record.py` writes it): `timestamp` (s), `actual_TCP_pose_0..2`
//! (tip position, m) and `_3..5` (its orientation as a rotation vector, logged as the handle's
//! orientation), `actual_TCP_force_0..5` (the wrench on the tool: the force, taken as the
//! patient's, N, and the torque, N·m), and where the recording has all six of a group,
//! `actual_q_0..5` (joint positions, rad: the 3-D scene's robot then moves as recorded,
//! [`crate::scene`]), `actual_qd_0..5` (joint velocities, rad/s), `actual_current_0..5` (joint
//! currents, A) and `target_moment_0..5` (joint torques, N·m). The whole wrench and the joint
//! groups are logged on `/robot/state` ([`RecordedRobot`]).
//!
//! The phases are recovered from the data with the exercise's own rules: HOLD until
//! `|F_p| > F_t`, GUIDED (the approach) until the tip is within the arrival tolerance of `P_f`,
//! RETURN until it is back within the same tolerance of `P_i`; a repetition is one approach
//! that reaches `P_f`, and the logged configuration's `repetitions` is the number the
//! recording holds. The robot force is the one the force law commands for the recorded
//! position and force (during HOLD, the holding force `−F_p`; during RETURN, not recorded: 0).

use crate::law::{self, Line};
use crate::session::{RecordedRobot, Sample, SampleSink};
use crate::subject::SubjectParams;
use crate::{Error, ExerciseConfig, Phase, Result, Vector3};

/// The columns the importer needs.
pub const REQUIRED_COLUMNS: [&str; 13] = [
    "timestamp",
    "actual_TCP_pose_0",
    "actual_TCP_pose_1",
    "actual_TCP_pose_2",
    "actual_TCP_pose_3",
    "actual_TCP_pose_4",
    "actual_TCP_pose_5",
    "actual_TCP_force_0",
    "actual_TCP_force_1",
    "actual_TCP_force_2",
    "actual_TCP_force_3",
    "actual_TCP_force_4",
    "actual_TCP_force_5",
];

/// A synthetic recording in the RTDE CSV layout (`data/rtde/sample-session.csv`: a simulated
/// control subject at 125 Hz with 0.2 N of force noise, written by the `make_rtde_sample`
/// example), to try the importer on.
pub const SAMPLE_SESSION: &str = include_str!("../data/rtde/sample-session.csv");

/// The most data rows an import takes (about 6 hours at 500 Hz).
pub const MAX_ROWS: usize = 10_000_000;

/// The joint-position columns, used when all six are present.
pub const JOINT_COLUMNS: [&str; 6] = [
    "actual_q_0",
    "actual_q_1",
    "actual_q_2",
    "actual_q_3",
    "actual_q_4",
    "actual_q_5",
];

/// The joint-velocity columns (rad/s).
pub const JOINT_VELOCITY_COLUMNS: [&str; 6] = [
    "actual_qd_0",
    "actual_qd_1",
    "actual_qd_2",
    "actual_qd_3",
    "actual_qd_4",
    "actual_qd_5",
];

/// The joint-current columns (A).
pub const JOINT_CURRENT_COLUMNS: [&str; 6] = [
    "actual_current_0",
    "actual_current_1",
    "actual_current_2",
    "actual_current_3",
    "actual_current_4",
    "actual_current_5",
];

/// The joint-torque columns (N·m; the controller's target moments).
pub const JOINT_TORQUE_COLUMNS: [&str; 6] = [
    "target_moment_0",
    "target_moment_1",
    "target_moment_2",
    "target_moment_3",
    "target_moment_4",
    "target_moment_5",
];

/// One recorded row: time (s), tip position and orientation, and the robot's recorded state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RtdeRow {
    /// Time since the start of the recording (s).
    pub t: f64,
    /// Tip position (m).
    pub position: Vector3,
    /// Tip orientation as UR's rotation vector (axis × angle, rad; `actual_TCP_pose_3..5`).
    pub rotation: Vector3,
    /// The tool wrench (`actual_TCP_force_0..5`; its force is the patient's) and the joints'
    /// groups where recorded (`actual_q`, `actual_qd`, `actual_current`, `target_moment`).
    pub robot: RecordedRobot,
}

/// Parses RTDE CSV text; `origin` names the file in errors (with the line and column).
pub fn parse_csv(text: &str, origin: &str) -> Result<Vec<RtdeRow>> {
    let bad = |reason: String| Error::BadInput {
        origin: origin.to_string(),
        reason,
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (_, header) = lines
        .next()
        .ok_or_else(|| bad("empty file: no header line".into()))?;
    let delim: Option<char> = if header.contains(',') {
        Some(',')
    } else if header.contains(';') {
        Some(';')
    } else {
        None
    };
    let split = |l: &str| -> Vec<String> {
        match delim {
            Some(d) => l.split(d).map(|c| c.trim().to_string()).collect(),
            None => l.split_whitespace().map(str::to_string).collect(),
        }
    };
    let names = split(header);
    let mut idx = [0usize; 13];
    for (k, col) in REQUIRED_COLUMNS.iter().enumerate() {
        idx[k] = names.iter().position(|n| n == col).ok_or_else(|| {
            bad(format!(
                "missing column '{col}' (needs {})",
                REQUIRED_COLUMNS.join(", ")
            ))
        })?;
    }
    let group = |cols: &[&str; 6]| -> Option<Vec<usize>> {
        cols.iter()
            .map(|col| names.iter().position(|n| n == col))
            .collect()
    };
    let groups = [
        (group(&JOINT_COLUMNS), &JOINT_COLUMNS),
        (group(&JOINT_VELOCITY_COLUMNS), &JOINT_VELOCITY_COLUMNS),
        (group(&JOINT_CURRENT_COLUMNS), &JOINT_CURRENT_COLUMNS),
        (group(&JOINT_TORQUE_COLUMNS), &JOINT_TORQUE_COLUMNS),
    ];
    let mut rows = Vec::new();
    let mut t0 = None;
    for (i, line) in lines {
        let cells = split(line);
        let cell = |at: usize, name: &str| -> Result<f64> {
            let c = cells
                .get(at)
                .ok_or_else(|| bad(format!("line {}: too few columns", i + 1)))?;
            let v: f64 = c.parse().map_err(|_| {
                bad(format!(
                    "line {}: column '{name}' = '{c}' is not a number",
                    i + 1
                ))
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(bad(format!(
                    "line {}: column '{name}' is not finite",
                    i + 1
                )))
            }
        };
        let get = |k: usize| cell(idx[k], REQUIRED_COLUMNS[k]);
        let mut six = [None; 4];
        for (g, (at, cols)) in groups.iter().enumerate() {
            if let Some(at) = at {
                let mut q = [0.0; 6];
                for (j, &a) in at.iter().enumerate() {
                    q[j] = cell(a, cols[j])?;
                }
                six[g] = Some(q);
            }
        }
        let t = get(0)?;
        let start = *t0.get_or_insert(t);
        rows.push(RtdeRow {
            t: t - start,
            position: Vector3::new(get(1)?, get(2)?, get(3)?),
            rotation: Vector3::new(get(4)?, get(5)?, get(6)?),
            robot: RecordedRobot {
                force: Vector3::new(get(7)?, get(8)?, get(9)?),
                torque: Vector3::new(get(10)?, get(11)?, get(12)?),
                joints: six[0],
                joint_velocities: six[1],
                joint_currents: six[2],
                joint_torques: six[3],
            },
        });
        if rows.len() > 1 && rows[rows.len() - 1].t <= rows[rows.len() - 2].t {
            let what = if rows[rows.len() - 1].t == rows[rows.len() - 2].t {
                "repeats the previous row's (a duplicate sample: remove it)"
            } else {
                "is before the previous row's (rows out of order, or a clock jump)"
            };
            return Err(bad(format!(
                "line {}: timestamp {t} {what}; timestamps must increase",
                i + 1
            )));
        }
        if rows.len() > MAX_ROWS {
            return Err(bad(format!("more than {MAX_ROWS} data rows")));
        }
    }
    if rows.len() < 2 {
        return Err(bad("fewer than two data rows".into()));
    }
    Ok(rows)
}

/// How the force sensor's offset is removed before a replay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tare {
    /// The mean reading over the first [`AUTO_TARE_S`] of the recording, which must be still
    /// (the TCP within 1 mm of its first position): the sensor before the patient pushes.
    Auto,
    /// The mean reading over the rows with `start ≤ t ≤ end` (s from the first row).
    Window(f64, f64),
    /// No offset removed.
    None,
}

impl Tare {
    /// The stretch of recording time (s from the first row) the tare averages over; `None`
    /// for [`Tare::None`].
    ///
    /// # Errors
    /// [`Error::BadInput`] naming `--tare` for a window that is not finite or ends before it
    /// starts.
    pub fn window(&self) -> Result<Option<(f64, f64)>> {
        match *self {
            Tare::None => Ok(None),
            Tare::Auto => Ok(Some((0.0, AUTO_TARE_S))),
            Tare::Window(a, b) if a.is_finite() && b.is_finite() && a <= b => Ok(Some((a, b))),
            Tare::Window(a, b) => Err(Error::BadInput {
                origin: "--tare".into(),
                reason: format!("window [{a}, {b}] s must be finite with start <= end"),
            }),
        }
    }
}

/// The length of the automatic tare window (s).
pub const AUTO_TARE_S: f64 = 0.05;

/// The sensor's offset: the mean wrench over a still stretch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorOffset {
    /// Force offset (N).
    pub force: Vector3,
    /// Torque offset (N·m).
    pub torque: Vector3,
}

/// The sensor offset that [`remove_offset`] subtracts: the mean wrench (force and torque) over
/// the rows `tare` selects (zero for [`Tare::None`]).
///
/// # Errors
/// [`Error::BadInput`] when the window holds no row, or for [`Tare::Auto`] when the TCP moves
/// more than 1 mm within it (the recording does not start still: give a window).
pub fn sensor_offset(rows: &[RtdeRow], tare: Tare) -> Result<SensorOffset> {
    let bad = |reason: String| Error::BadInput {
        origin: "--tare".into(),
        reason,
    };
    let Some((start, end)) = tare.window()? else {
        return Ok(SensorOffset {
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
        });
    };
    let window: Vec<&RtdeRow> = rows.iter().filter(|r| r.t >= start && r.t <= end).collect();
    if window.is_empty() {
        return Err(bad(format!(
            "no recorded row between {start} s and {end} s"
        )));
    }
    if tare == Tare::Auto {
        let first = window[0].position;
        if window.iter().any(|r| (r.position - first).norm() > 1e-3) {
            return Err(bad(format!(
                "the TCP moves within the first {AUTO_TARE_S} s, so the sensor cannot be tared there; give --tare START,END (a still stretch, s) or --tare none"
            )));
        }
    }
    let n = window.len() as f64;
    Ok(SensorOffset {
        force: window.iter().map(|r| r.robot.force).sum::<Vector3>() / n,
        torque: window.iter().map(|r| r.robot.torque).sum::<Vector3>() / n,
    })
}

/// `rows` with the sensor offset of `tare` subtracted from every force.
///
/// # Errors
/// [`sensor_offset`]'s.
pub fn remove_offset(rows: &[RtdeRow], tare: Tare) -> Result<(Vec<RtdeRow>, SensorOffset)> {
    let offset = sensor_offset(rows, tare)?;
    let out = rows
        .iter()
        .map(|r| RtdeRow {
            robot: RecordedRobot {
                force: r.robot.force - offset.force,
                torque: r.robot.torque - offset.torque,
                ..r.robot
            },
            ..*r
        })
        .collect();
    Ok((out, offset))
}

/// The phase and repetition of every row, from the data: HOLD until `|F_p| > F_t`, GUIDED (the
/// approach) until the tip is within the arrival tolerance of `P_f` — or, when it turns back
/// short of it, once it has come at least half-way ([`TURN_BACK_FROM`]) and then fallen back by
/// [`TURN_BACK_BY`] of the line's length from the farthest it reached (the robot taking the hand
/// back, or the subject giving up: the repetition is then reported unfinished) — RETURN until it
/// is back within the tolerance of `P_i`, then HOLD of the next repetition.
pub fn recover_phases(
    rows: &[RtdeRow],
    config: &ExerciseConfig,
    line: &Line,
    threshold_n: f64,
) -> Vec<(u32, Phase)> {
    let mut phase = Phase::Hold;
    let mut rep = 1;
    let mut farthest = 0.0f64;
    rows.iter()
        .map(|r| {
            let progress = (r.position - line.start).dot(&line.dir) / line.length;
            let next = match phase {
                Phase::Hold if r.robot.force.norm() > threshold_n => Phase::Guided,
                Phase::Guided
                    if (r.position - line.target).norm() < config.arrival_tolerance_m
                        || (farthest >= TURN_BACK_FROM && progress < farthest - TURN_BACK_BY) =>
                {
                    Phase::Return
                }
                Phase::Return if (r.position - line.start).norm() < config.arrival_tolerance_m => {
                    Phase::Hold
                }
                p => p,
            };
            if phase == Phase::Return && next == Phase::Hold {
                rep += 1;
            }
            farthest = if next == Phase::Guided {
                farthest.max(progress)
            } else {
                0.0
            };
            phase = next;
            (rep, phase)
        })
        .collect()
}

/// An approach counts as turned back only after reaching this fraction of the line.
pub const TURN_BACK_FROM: f64 = 0.5;
/// … and then falling back by this fraction of its length (5 %: 1.5 cm on a 0.3 m line, well
/// above a hand's tremor).
pub const TURN_BACK_BY: f64 = 0.05;

/// Replays recorded rows as a session into `sink` (phases recovered, the law's force computed).
///
/// `threshold_n` is the start threshold `F_t`. Returns the number of completed repetitions (the
/// approaches that reached `P_f`; [`recover_phases`] finds them, and those turned back short).
///
/// # Errors
/// [`Error::BadInput`] for fewer than two rows, times that do not increase or non-finite
/// values; [`Error::InvalidConfig`] for a bad configuration or threshold.
pub fn replay(
    rows: &[RtdeRow],
    config: &ExerciseConfig,
    threshold_n: f64,
    sink: &mut dyn SampleSink,
) -> Result<u32> {
    config.validate()?;
    if !(threshold_n.is_finite() && threshold_n > 0.0) {
        return Err(Error::InvalidConfig {
            field: "threshold".into(),
            reason: format!("{threshold_n} must be a positive number"),
        });
    }
    let bad = |reason: String| Error::BadInput {
        origin: "RTDE rows".into(),
        reason,
    };
    if rows.len() < 2 {
        return Err(bad(format!("{} rows; at least two are needed", rows.len())));
    }
    for (k, r) in rows.iter().enumerate() {
        let finite = r.t.is_finite()
            && r.position.iter().all(|v| v.is_finite())
            && r.rotation.iter().all(|v| v.is_finite())
            && r.robot.force.iter().all(|v| v.is_finite());
        if !finite {
            return Err(bad(format!("row {k}: non-finite value")));
        }
        if k > 0 && r.t <= rows[k - 1].t {
            return Err(bad(format!("row {k}: time does not increase")));
        }
    }
    let line = Line::new(config.start(), config.target())?;
    let phases = recover_phases(rows, config, &line, threshold_n);
    // Completed: the approaches that ended at P_f (not those that turned back short of it).
    let completed = (1..rows.len())
        .filter(|&k| {
            phases[k - 1].1 == Phase::Guided
                && phases[k].1 == Phase::Return
                && (rows[k].position - line.target).norm() < config.arrival_tolerance_m
        })
        .count() as u32;
    // The repetitions the recording holds: those whose approach began.
    let started = phases
        .iter()
        .filter(|p| p.1 == Phase::Guided)
        .map(|p| p.0)
        .max()
        .unwrap_or(0);
    let logged = ExerciseConfig {
        repetitions: started.max(1),
        ..config.clone()
    };
    let subject = SubjectParams {
        name: "recorded (RTDE)".into(),
        threshold_n,
        ..SubjectParams::control()
    };
    sink.begin(&logged, &subject, 0)?;
    for (k, (r, &(rep, phase))) in rows.iter().zip(&phases).enumerate() {
        let last = k + 1 == rows.len();
        if k > 0 && phases[k - 1].1 != phase {
            sink.event(r.t, phases[k - 1].1, phase, rep)?;
        }
        let (f_robot, out) = match phase {
            Phase::Guided => {
                let out = law::robot_force(&r.position, &r.robot.force, &line, config.mode, config);
                (out.force, Some(out))
            }
            Phase::Hold => (-r.robot.force, None),
            _ => (Vector3::zeros(), None),
        };
        let shown = if last { Phase::Done } else { phase };
        sink.sample(&Sample {
            t: r.t,
            position: r.position,
            orientation: crate::UnitQuaternion::from_scaled_axis(r.rotation),
            velocity: Vector3::zeros(),
            f_patient: r.robot.force,
            f_robot,
            phase: shown,
            repetition: rep,
            law: out.unwrap_or_else(|| law::LawOutput::inactive(&line, &r.position, f_robot)),
            joints: r.robot.joints,
        })?;
        sink.recorded(r.t, &r.robot)?;
    }
    Ok(completed)
}
