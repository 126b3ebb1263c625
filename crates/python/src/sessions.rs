//! Exercise sessions: `rehab_layout.simulate` (one simulated session written as an MCAP
//! log), `rehab_layout.read_session` (a log's channels as numpy arrays) and
//! `rehab_layout.report` (the clinical metrics of logs).

use crate::errors::{field_error, value_error};
use exercise::log::{read_session as parse_session, LogOptions, McapSink, SessionLog};
use exercise::report::{mode_summaries, session_metrics, SessionMetrics, SessionReport};
use exercise::scene::{PatientArm, SceneSink, SessionScene, ToolOrientation, DEFAULT_SCENE_EVERY};
use exercise::subject::SubjectGroup;
use exercise::{ExerciseConfig, Mode};
use numpy::ndarray::Array1;
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLike1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The largest log `read_session` and `report` read (bytes).
const MAX_LOG_BYTES: u64 = 4 << 30;

/// Simulates one session of `subject` ("control" or "patient") in `mode` ("easy", "medium",
/// "hard"; default the configuration's) for `reps` repetitions (default the configuration's)
/// and writes its MCAP log at `out`, atomically (an existing regular file is replaced; any
/// other kind of file is refused). `config` is an exercise configuration file (TOML, the
/// CLI's `--config`). The 3-D scene (unless `scene` is false): `robot` (a preset, default
/// ur5e) following the handle or, with `base` (m, patient frame), the robot of `scenario` (a
/// scenario file, default the thesis scenario; `robot` overrides it) standing at `base`
/// beside the seated patient, whose arm follows the handle. `log_every` logs every k-th step;
/// `start_ns` stamps the log (default: now, whole seconds). Returns the session's report
/// (the dict of `rehab-layout simulate --json`).
#[pyfunction]
#[pyo3(signature = (out, mode=None, reps=None, subject="control", seed=1, config=None, robot=None, base=None, scenario=None, scene=true, log_every=1, start_ns=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    out: PathBuf,
    mode: Option<&str>,
    reps: Option<u32>,
    subject: &str,
    seed: u64,
    config: Option<PathBuf>,
    robot: Option<String>,
    base: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    scenario: Option<PathBuf>,
    scene: bool,
    log_every: u32,
    start_ns: Option<u64>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut cfg = match &config {
        Some(path) => {
            let text = kinematics::input::read_text(path, kinematics::input::MAX_TEXT_BYTES)
                .map_err(value_error)?;
            ExerciseConfig::from_toml_str(&text, &path.display().to_string())
                .map_err(value_error)?
        }
        None => ExerciseConfig::default(),
    };
    if let Some(m) = mode {
        cfg.mode = m
            .parse::<Mode>()
            .map_err(|_| field_error("mode", format!("{m:?} is not one of easy, medium, hard")))?;
    }
    if let Some(r) = reps {
        cfg.repetitions = r;
    }
    cfg.validate().map_err(value_error)?;
    let group = SubjectGroup::preset(subject).ok_or_else(|| {
        field_error(
            "subject",
            format!("{subject:?} is not one of control, patient"),
        )
    })?;
    let params = group.typical;
    exercise::session::check_stability(&cfg, &params).map_err(value_error)?;
    let start_ns = match start_ns {
        Some(s) => s,
        None => now_ns()?,
    };
    let options = LogOptions::default()
        .with_every(log_every)
        .with_start_ns(start_ns);
    options
        .validate()
        .map_err(|e| field_error("log_every", e))?;
    let base = match base {
        Some(b) => Some(crate::arrays::vector(&b, "base", 3)?),
        None => None,
    };
    if !scene && (robot.is_some() || base.is_some() || scenario.is_some()) {
        return Err(field_error(
            "scene",
            "robot, base and scenario draw the 3-D scene; scene=False leaves it out",
        ));
    }
    if scenario.is_some() && base.is_none() {
        return Err(field_error(
            "scenario",
            "the station's scenario needs a base",
        ));
    }
    let scene = if scene {
        Some(session_scene(robot, base, scenario, start_ns)?)
    } else {
        None
    };
    let bytes = py.detach(|| {
        write_atomically(&out, |file| {
            let sink = McapSink::new(std::io::BufWriter::new(file), options)?;
            let mut w = match scene {
                Some(scene) => {
                    let mut sink = SceneSink::new(sink, scene)?;
                    exercise::session::simulate(&cfg, &params, seed, &mut sink)?;
                    sink.finish()?
                }
                None => {
                    let mut sink = sink;
                    exercise::session::simulate(&cfg, &params, seed, &mut sink)?;
                    sink.finish()?
                }
            };
            w.flush().map_err(|e| exercise::Error::Io {
                path: out.display().to_string(),
                source: e,
            })
        })?;
        read_log_bytes(&out)
    })?;
    let log = parse_session(&bytes, &out.display().to_string()).map_err(value_error)?;
    let report = SessionReport::new(out.display().to_string(), session_metrics(&log));
    crate::dicts::json_dict(py, &report)
}

/// The 3-D scene of a session: `robot` (default ur5e) alone, or standing at `base` in the
/// station of `scenario`.
fn session_scene(
    robot: Option<String>,
    base: Option<Vec<f64>>,
    scenario: Option<PathBuf>,
    start_ns: u64,
) -> PyResult<SessionScene> {
    let scene = match base {
        None => {
            let name = robot.as_deref().unwrap_or("ur5e");
            let chain = kinematics::preset::load(name).map_err(value_error)?;
            let entities =
                viewer::draw::robot_entities(&chain, viewer::message::Time::from_ns(start_ns));
            SessionScene::new(chain).entities(entities)
        }
        Some(b) => {
            let mut scenario = crate::scenario::load(scenario, None)?;
            if let Some(name) = robot {
                let change = [("robot".to_string(), Some(toml::Value::String(name)))];
                scenario = scenario.with_overrides(&change).map_err(value_error)?;
            }
            let s = scenario
                .session_station(&kinematics::Vector3::new(b[0], b[1], b[2]), start_ns)
                .map_err(value_error)?;
            let mut scene = SessionScene::new(s.robot)
                .placed(s.placement)
                .entities(s.entities)
                .patient_arm(PatientArm {
                    chain: s.arm,
                    seed: s.arm_seed,
                    drawn_frames: s.arm_drawn_frames,
                });
            if let Some(q) = s.robot_start {
                scene = scene.initial_joints(q);
            }
            scene
        }
    };
    let scene = scene
        .tool(ToolOrientation::FlangeDown)
        .every(DEFAULT_SCENE_EVERY);
    scene.validate().map_err(value_error)?;
    Ok(scene)
}

/// Now, whole seconds since the Unix epoch, in nanoseconds.
fn now_ns() -> PyResult<u64> {
    let d = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_err(value_error)?;
    Ok(d.as_secs() * 1_000_000_000)
}

/// Writes `path` through `fill` into a temporary file beside it, renamed over `path` only
/// when complete: a failed or interrupted write leaves what was there.
fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut std::fs::File) -> exercise::Result<()>,
) -> PyResult<()> {
    let name = path.display().to_string();
    if path.as_os_str().is_empty() {
        return Err(field_error("out", "empty path"));
    }
    if let Ok(meta) = std::fs::symlink_metadata(path) {
        if !meta.is_file() {
            return Err(field_error(
                "out",
                format!("{name} exists and is not a regular file; refusing to replace it"),
            ));
        }
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".rehab-layout-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| {
            field_error(
                "out",
                format!("{name}: cannot write in {}: {e}", dir.display()),
            )
        })?;
    fill(tmp.as_file_mut()).map_err(|e| value_error(e.at(path)))?;
    tmp.as_file()
        .sync_all()
        .map_err(|e| field_error("out", format!("{name}: {e}")))?;
    tmp.persist(path)
        .map_err(|e| field_error("out", format!("{name}: cannot write: {}", e.error)))?;
    Ok(())
}

/// A log file's bytes, at most [`MAX_LOG_BYTES`].
fn read_log_bytes(path: &Path) -> PyResult<Vec<u8>> {
    kinematics::input::read_bytes(path, MAX_LOG_BYTES).map_err(value_error)
}

/// A session log read and parsed.
fn read_log(path: &Path) -> PyResult<SessionLog> {
    let bytes = read_log_bytes(path)?;
    parse_session(&bytes, &path.display().to_string()).map_err(value_error)
}

/// A session log's channels as numpy arrays, one dict per topic, each with `t` (s from the
/// log's start) and one array per field: `/handle/pose` `x`, `y`, `z` (m);
/// `/patient/force` and `/robot/force` `x`, `y`, `z` (N); `/exercise/state` `phase` (names),
/// `repetition`, `saturated`; `/robot/joints` `effort_share` when the log's scene has it.
/// Also `config` (the exercise configuration), `start_ns` and `messages`. CDR (ROS 2) and
/// JSON encodings of the channels read alike.
#[pyfunction]
pub(crate) fn read_session<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let log = py.detach(|| read_log(&path))?;
    let s = &log.samples;
    let column = |f: &dyn Fn(usize) -> f64| Array1::from_shape_fn(s.len(), f).into_pyarray(py);
    let t = || column(&|i| s[i].t);
    let d = PyDict::new(py);
    let vector_topic = |topic: &str, v: &dyn Fn(usize) -> kinematics::Vector3| -> PyResult<()> {
        let one = PyDict::new(py);
        one.set_item("t", t())?;
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            one.set_item(*name, column(&|i| v(i)[k]))?;
        }
        d.set_item(topic, one)
    };
    vector_topic(exercise::log::TOPIC_POSE, &|i| s[i].position)?;
    vector_topic(exercise::log::TOPIC_PATIENT_FORCE, &|i| s[i].f_patient)?;
    vector_topic(exercise::log::TOPIC_ROBOT_FORCE, &|i| s[i].f_robot)?;
    let state = PyDict::new(py);
    state.set_item("t", t())?;
    let phases: Vec<&str> = s.iter().map(|x| x.phase.as_str()).collect();
    state.set_item("phase", phases)?;
    let reps = Array1::from_shape_fn(s.len(), |i| i64::from(s[i].repetition));
    state.set_item("repetition", reps.into_pyarray(py))?;
    let sat = Array1::from_shape_fn(s.len(), |i| s[i].saturated);
    state.set_item("saturated", sat.into_pyarray(py))?;
    d.set_item(exercise::log::TOPIC_STATE, state)?;
    let with_share: Vec<usize> = (0..s.len())
        .filter(|&i| s[i].effort_share.is_some())
        .collect();
    if !with_share.is_empty() {
        let joints = PyDict::new(py);
        let n = with_share.len();
        joints.set_item(
            "t",
            Array1::from_shape_fn(n, |k| s[with_share[k]].t).into_pyarray(py),
        )?;
        let share = Array1::from_shape_fn(n, |k| s[with_share[k]].effort_share.unwrap_or(f64::NAN));
        joints.set_item("effort_share", share.into_pyarray(py))?;
        d.set_item(exercise::log::TOPIC_JOINTS, joints)?;
    }
    d.set_item("config", crate::dicts::json_dict(py, &log.config)?)?;
    d.set_item("start_ns", log.start_ns)?;
    d.set_item("messages", log.messages)?;
    Ok(d)
}

/// The clinical metrics of session logs: `{"sessions": [...]}` as
/// `rehab-layout report --json`, plus `modes`, the per-mode summary over the files.
#[pyfunction]
pub(crate) fn report<'py>(py: Python<'py>, paths: Vec<PathBuf>) -> PyResult<Bound<'py, PyDict>> {
    if paths.is_empty() {
        return Err(field_error("paths", "no session logs given"));
    }
    let all = py.detach(|| -> PyResult<Vec<(String, SessionMetrics)>> {
        paths
            .iter()
            .map(|p| Ok((p.display().to_string(), session_metrics(&read_log(p)?))))
            .collect()
    })?;
    let sessions: Vec<SessionReport> = all
        .iter()
        .map(|(f, m)| SessionReport::new(f.clone(), m.clone()))
        .collect();
    let metrics: Vec<&SessionMetrics> = all.iter().map(|(_, m)| m).collect();
    let modes = mode_summaries(&metrics);
    let d = PyDict::new(py);
    d.set_item("sessions", crate::dicts::json_dict(py, &sessions)?)?;
    d.set_item("modes", crate::dicts::json_dict(py, &modes)?)?;
    Ok(d)
}
