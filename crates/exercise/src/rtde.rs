//! Import of a recorded session from the cobot's RTDE CSV log.
//!
//! Columns used (others are ignored; the delimiter — comma, semicolon or blank — is detected
//! from the header): `timestamp` (s), `actual_TCP_pose_0..2` (tip position, m) and `_3..5` (its
//! orientation as a rotation vector, logged as the handle's orientation), `actual_TCP_force_0..2` (the force on the
//! tool, taken as the patient's force, N; `_3..5` torques unused), and where the recording has
//! them, `actual_q_0..5` (the joint positions, rad: the 3-D scene's robot then moves as
//! recorded, [`crate::scene`]).
//!
//! The phases are recovered with the exercise's own rules: HOLD until `|F_p| > F_t`, GUIDED until
//! the tip is within the arrival tolerance of `P_f`, RETURN until it is back within the same
//! tolerance of `P_i`. The robot force is the one the force law commands for the recorded
//! position and force (during HOLD, the holding force `−F_p`; during RETURN, not recorded: 0).

use crate::law::{self, Line};
use crate::session::{Sample, SampleSink};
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

/// One recorded row: time (s), tip position (m), force on the tool (N), joints (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RtdeRow {
    /// Time since the start of the recording (s).
    pub t: f64,
    /// Tip position (m).
    pub position: Vector3,
    /// Tip orientation as UR's rotation vector (axis × angle, rad; `actual_TCP_pose_3..5`).
    pub rotation: Vector3,
    /// Force on the tool (N).
    pub force: Vector3,
    /// Joint positions (rad), where the recording has `actual_q_0..5`.
    pub joints: Option<[f64; 6]>,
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
    let joint_idx: Option<Vec<usize>> = JOINT_COLUMNS
        .iter()
        .map(|col| names.iter().position(|n| n == col))
        .collect();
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
        let joints = match &joint_idx {
            Some(at) => {
                let mut q = [0.0; 6];
                for (j, &a) in at.iter().enumerate() {
                    q[j] = cell(a, JOINT_COLUMNS[j])?;
                }
                Some(q)
            }
            None => None,
        };
        let t = get(0)?;
        let start = *t0.get_or_insert(t);
        rows.push(RtdeRow {
            t: t - start,
            position: Vector3::new(get(1)?, get(2)?, get(3)?),
            rotation: Vector3::new(get(4)?, get(5)?, get(6)?),
            force: Vector3::new(get(7)?, get(8)?, get(9)?),
            joints,
        });
        for k in [10, 11, 12] {
            get(k)?;
        }
        if rows.len() > 1 && rows[rows.len() - 1].t <= rows[rows.len() - 2].t {
            return Err(bad(format!(
                "line {}: timestamp {t} is not after the previous row's (timestamps must increase)",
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

/// The sensor offset that [`remove_offset`] subtracts: the mean force over the rows `tare`
/// selects (zero for [`Tare::None`]).
///
/// # Errors
/// [`Error::BadInput`] when the window holds no row, or for [`Tare::Auto`] when the TCP moves
/// more than 1 mm within it (the recording does not start still: give a window).
pub fn sensor_offset(rows: &[RtdeRow], tare: Tare) -> Result<Vector3> {
    let bad = |reason: String| Error::BadInput {
        origin: "--tare".into(),
        reason,
    };
    let Some((start, end)) = tare.window()? else {
        return Ok(Vector3::zeros());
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
    Ok(window.iter().map(|r| r.force).sum::<Vector3>() / window.len() as f64)
}

/// `rows` with the sensor offset of `tare` subtracted from every force.
///
/// # Errors
/// [`sensor_offset`]'s.
pub fn remove_offset(rows: &[RtdeRow], tare: Tare) -> Result<(Vec<RtdeRow>, Vector3)> {
    let offset = sensor_offset(rows, tare)?;
    let out = rows
        .iter()
        .map(|r| RtdeRow {
            force: r.force - offset,
            ..*r
        })
        .collect();
    Ok((out, offset))
}

/// Replays recorded rows as a session into `sink` (phases recovered, the law's force computed).
///
/// `threshold_n` is the start threshold `F_t`. Returns the number of completed repetitions.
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
            && r.force.iter().all(|v| v.is_finite());
        if !finite {
            return Err(bad(format!("row {k}: non-finite value")));
        }
        if k > 0 && r.t <= rows[k - 1].t {
            return Err(bad(format!("row {k}: time does not increase")));
        }
    }
    let line = Line::new(config.start(), config.target())?;
    let subject = SubjectParams {
        name: "recorded (RTDE)".into(),
        threshold_n,
        ..SubjectParams::control()
    };
    sink.begin(config, &subject, 0)?;
    let mut phase = Phase::Hold;
    let mut rep = 1;
    let mut completed = 0;
    for (k, r) in rows.iter().enumerate() {
        let last = k + 1 == rows.len();
        let next = match phase {
            Phase::Hold if r.force.norm() > threshold_n => Phase::Guided,
            Phase::Guided if (r.position - line.target).norm() < config.arrival_tolerance_m => {
                completed += 1;
                Phase::Return
            }
            Phase::Return if (r.position - line.start).norm() < config.arrival_tolerance_m => {
                Phase::Hold
            }
            p => p,
        };
        if next != phase {
            if phase == Phase::Return {
                rep += 1;
            }
            sink.event(r.t, phase, next, rep)?;
            phase = next;
        }
        let (f_robot, out) = match phase {
            Phase::Guided => {
                let out = law::robot_force(&r.position, &r.force, &line, config.mode, config);
                (out.force, Some(out))
            }
            Phase::Hold => (-r.force, None),
            _ => (Vector3::zeros(), None),
        };
        let shown = if last { Phase::Done } else { phase };
        sink.sample(&Sample {
            t: r.t,
            position: r.position,
            orientation: crate::UnitQuaternion::from_scaled_axis(r.rotation),
            velocity: Vector3::zeros(),
            f_patient: r.force,
            f_robot,
            phase: shown,
            repetition: rep,
            law: out.unwrap_or_else(|| law::LawOutput::inactive(&line, &r.position, f_robot)),
            joints: r.joints,
        })?;
    }
    Ok(completed)
}
