//! `rehab-layout simulate`, `report` and `import-rtde`: exercise sessions (Sensors 2023, docs/models.md §9).

use crate::commands::session_scene::{self, SessionSceneArgs};
use crate::error::{CliError, CliResult};
use crate::files::{check_output_file, write_atomic_with, OutputDir};
use crate::values;
use clap::Args;
use exercise::log::{read_session, LogOptions, McapSink};
use exercise::published::{cells, example_repetition_times, setup_force, statements};
use exercise::report::{mode_summary, session_metrics, ModeSummary, SessionMetrics};
use exercise::scene::{SceneSink, SessionScene, ToolOrientation};
use exercise::session::SampleSink;
use exercise::subject::SubjectGroup;
use exercise::{cohort, rtde, ExerciseConfig, Mode};
use serde::Serialize;
use std::io::Write;
use std::path::PathBuf;

/// Options of `simulate`.
#[derive(Debug, Args)]
pub(crate) struct SimulateArgs {
    /// Exercise mode (a cohort runs all three unless given).
    #[arg(long, value_parser = values::named::<Mode>)]
    mode: Option<Mode>,
    /// Repetitions.
    #[arg(long)]
    reps: Option<u32>,
    /// Simulated subject group (data/exercise/subjects.toml): a session's subject is the
    /// group's typical one; a cohort's are drawn around it.
    #[arg(long, value_parser = subject_group, default_value = "control")]
    subject: SubjectGroup,
    /// Start point P_i X,Y,Z (m).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    start: Option<String>,
    /// Target point P_f X,Y,Z (m).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    target: Option<String>,
    /// Random seed (the same seed and --start-time give the same log, byte for byte).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Exercise configuration (TOML; every field optional, see data/exercise/README.md).
    #[arg(long, value_name = "FILE.toml")]
    config: Option<PathBuf>,
    /// Simulate N subjects in parallel (without N: the published group size, 9) with the
    /// group's protocol (its repetitions and setup phase unless --reps or --config set them);
    /// --out is then a folder (optional).
    #[arg(long, value_name = "N")]
    cohort: Option<Option<usize>>,
    /// Worker threads for a cohort (default: one per core). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Log every K-th control step (default 1 for a session, 5 = 100 Hz for a cohort).
    #[arg(long, value_name = "K")]
    log_every: Option<u32>,
    /// The MCAP file to write (a folder with --cohort).
    #[arg(long, value_name = "PATH")]
    out: Option<PathBuf>,
    /// Chunk compression of the logs: zstd (default, small files) or none (about 2× faster
    /// to write, 2.7× larger).
    #[arg(long, value_name = "zstd|none", value_parser = crate::values::named::<exercise::log::LogCompression>, default_value = "zstd")]
    log_compression: exercise::log::LogCompression,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    scene: SessionSceneArgs,
}

/// A simulated subject group by name (`control`, `patient`).
fn subject_group(name: &str) -> Result<SubjectGroup, String> {
    SubjectGroup::preset(name)
        .ok_or_else(|| format!("unknown subject '{name}'; known: control, patient"))
}

/// The cohort's configuration: `cfg` with the group's protocol (repetitions, setup phase)
/// wherever neither `--reps` nor the `--config` file (whose top-level keys are `keys`) sets the
/// value.
fn cohort_config(
    args: &SimulateArgs,
    cfg: &ExerciseConfig,
    keys: &[String],
) -> CliResult<ExerciseConfig> {
    let set = |key: &str| keys.iter().any(|k| k == key);
    let protocol = args.subject.protocol(cfg);
    let mut out = cfg.clone();
    if args.reps.is_none() && !set("repetitions") {
        out.repetitions = protocol.repetitions;
    }
    if !set("setup_relaxed_s") && !set("setup_push_s") {
        out.setup_relaxed_s = protocol.setup_relaxed_s;
        out.setup_push_s = protocol.setup_push_s;
    }
    out.validate().map_err(|e| config_error(args, &e))?;
    Ok(out)
}

/// The session's configuration (the `--config` file, then the flags over it) and the
/// top-level keys the file sets.
fn config_of(args: &SimulateArgs) -> CliResult<(ExerciseConfig, Vec<String>)> {
    let (mut cfg, keys) = match &args.config {
        Some(path) => {
            let text = crate::files::read_text(path)?;
            let cfg = ExerciseConfig::from_toml_str(&text, &path.display().to_string())
                .map_err(|e| CliError::input(e.to_string()))?;
            // The text parsed as a configuration, so it is a TOML table.
            let keys = text
                .parse::<toml::Table>()
                .map(|t| t.keys().cloned().collect())
                .unwrap_or_default();
            (cfg, keys)
        }
        None => (ExerciseConfig::default(), Vec::new()),
    };
    if let Some(m) = args.mode {
        cfg.mode = m;
    }
    if let Some(r) = args.reps {
        cfg.repetitions = r;
    }
    if let Some(s) = &args.start {
        cfg.start = values::exactly::<3>("--start", s)?;
    }
    if let Some(t) = &args.target {
        cfg.target = values::exactly::<3>("--target", t)?;
    }
    cfg.validate().map_err(|e| {
        // A value given on the command line is named by its flag.
        if let exercise::Error::InvalidConfig { field, reason } = &e {
            let flag = match field.as_str() {
                "repetitions" if args.reps.is_some() => Some("--reps"),
                "start" if args.start.is_some() => Some("--start"),
                "target" if args.target.is_some() => Some("--target"),
                _ => None,
            };
            if let Some(flag) = flag {
                return CliError::input(format!("{flag}: {reason}"));
            }
        }
        config_error(args, &e)
    })?;
    Ok((cfg, keys))
}

/// A configuration error, named by the --config file when one was given.
fn config_error(args: &SimulateArgs, e: &exercise::Error) -> CliError {
    CliError::input(match &args.config {
        Some(path) => format!("{}: {e}", path.display()),
        None => e.to_string(),
    })
}

/// The log options of `--log-every` (default `default_every`) and `--log-compression`.
fn log_options(args: &SimulateArgs, default_every: u32) -> CliResult<LogOptions> {
    let options = LogOptions::default()
        .with_every(args.log_every.unwrap_or(default_every))
        .with_compression(args.log_compression);
    options
        .validate()
        .map_err(|e| CliError::input(format!("--log-every: {e}")))?;
    Ok(options)
}

/// Writes one MCAP log at `path` atomically, filled by `fill` through an MCAP sink on a writer
/// thread, with the 3-D channels of `scene` when given. Returns `fill`'s value and the scene
/// steps at which the robot could not reach the handle.
fn write_log<T>(
    path: &std::path::Path,
    options: LogOptions,
    scene: Option<SessionScene>,
    fill: impl FnOnce(&mut dyn SampleSink) -> exercise::Result<T>,
) -> CliResult<(T, u64)> {
    write_atomic_with(path, |file| {
        let run = || -> exercise::Result<(T, u64)> {
            // Compressed and written on a thread of its own while the session runs (the
            // same bytes); the handle is a second one on the same open file.
            let handle = file.try_clone().map_err(|e| exercise::Error::Io {
                path: path.display().to_string(),
                source: e,
            })?;
            let sink = McapSink::on_writer_thread(std::io::BufWriter::new(handle), options)?;
            let (value, unreached, out) = match scene {
                Some(scene) => {
                    let mut sink = SceneSink::new(sink, scene)?;
                    let value = fill(&mut sink)?;
                    let unreached = sink.unreached_steps();
                    (value, unreached, sink.finish()?)
                }
                None => {
                    let mut sink = sink;
                    let value = fill(&mut sink)?;
                    (value, 0, sink.finish()?)
                }
            };
            let mut out = out;
            out.flush().map_err(|e| exercise::Error::Io {
                path: path.display().to_string(),
                source: e,
            })?;
            Ok((value, unreached))
        };
        run().map_err(|e| CliError::from(e.at(path)))
    })
}

/// A line on the robot's reach in the scene, when it missed the handle.
/// `recorded`: the rows carried the robot's joints.
fn print_unreached(unreached: u64, recorded: bool) {
    if unreached == 0 {
        return;
    }
    if recorded {
        println!(
            "3-D scene: at {unreached} scene step(s) the recorded joints put the robot's tool more than {} m from the recorded TCP (/robot/joints says reached: false): give the --robot that made the recording",
            exercise::scene::RECORDED_TCP_TOLERANCE_M
        );
    } else {
        println!(
            "3-D scene: the robot could not reach the handle pose at {unreached} scene step(s) (joints held; /robot/joints says reached: false; place it with --base or pick another --robot)"
        );
    }
}

/// Runs `simulate`.
pub(crate) fn simulate(args: &SimulateArgs) -> CliResult<()> {
    let (cfg, keys) = config_of(args)?;
    let subject = args.subject.typical.clone();
    cfg.check_stability(&subject)
        .map_err(|e| config_error(args, &e))?;
    if let Some(n) = args.cohort {
        let cfg = cohort_config(args, &cfg, &keys)?;
        return simulate_cohort(args, &cfg, n.unwrap_or(args.subject.subjects));
    }
    if args.threads.is_some() {
        return Err(CliError::input("--threads: only with --cohort"));
    }
    let Some(out) = &args.out else {
        return Err(CliError::input(
            "--out FILE.mcap is required (or --cohort N)",
        ));
    };
    check_output_file(out)?;
    let start_ns = args.scene.start_ns(crate::commands::scene::now_ns)?;
    let options = log_options(args, 1)?.with_start_ns(start_ns);
    let scene = args.scene.scene(ToolOrientation::FlangeDown, start_ns)?;
    let (outcome, unreached) = write_log(out, options, scene, |sink| {
        exercise::session::simulate(&cfg, &subject, args.seed, sink)
    })?;
    let bytes = std::fs::read(out)
        .map_err(|e| CliError::failure(format!("{}: cannot read back: {e}", out.display())))?;
    let log = read_session(&bytes, &out.display().to_string())
        .map_err(|e| CliError::failure(e.to_string()))?;
    let m = session_metrics(&log);
    if args.json {
        return crate::output::print_json(&session_json(&out.display().to_string(), &m));
    }
    println!(
        "session: {} subject, {} mode, {} repetitions, seed {}, P_i {:?} → P_f {:?} m; {} steps at {} Hz",
        subject.name,
        cfg.mode.as_str(),
        cfg.repetitions,
        args.seed,
        cfg.start,
        cfg.target,
        outcome.steps,
        cfg.rate_hz
    );
    print_repetitions(&m);
    print_unreached(unreached, false);
    println!(
        "wrote {} ({} bytes, {} messages)",
        out.display(),
        bytes.len(),
        log.messages
    );
    Ok(())
}

#[derive(Serialize)]
struct RepOut {
    /// `completed`, `timeout` or `aborted`.
    end: &'static str,
    duration_s: f64,
    mean_error_m: f64,
    max_error_m: f64,
    force_parallel_mean_n: f64,
    force_parallel_min_n: f64,
    force_parallel_max_n: f64,
    force_parallel_abs_mean_n: f64,
    robot_force_mean_n: f64,
    robot_force_max_n: f64,
    saturated_s: f64,
}

#[derive(Serialize)]
struct SessionOut {
    file: String,
    mode: &'static str,
    /// The setup phase's largest force (N), when the log has a setup phase.
    setup_max_force_n: Option<f64>,
    repetitions: Vec<RepOut>,
}

fn session_json(file: &str, m: &SessionMetrics) -> SessionOut {
    SessionOut {
        file: file.to_string(),
        mode: m.mode.as_str(),
        setup_max_force_n: m.setup_max_force_n,
        repetitions: m
            .repetitions
            .iter()
            .map(|r| RepOut {
                end: r.end.as_str(),
                duration_s: r.duration_s,
                mean_error_m: r.mean_error_m,
                max_error_m: r.max_error_m,
                force_parallel_mean_n: r.force_parallel_mean_n,
                force_parallel_min_n: r.force_parallel_min_n,
                force_parallel_max_n: r.force_parallel_max_n,
                force_parallel_abs_mean_n: r.force_parallel_abs_mean_n,
                robot_force_mean_n: r.robot_force_mean_n,
                robot_force_max_n: r.robot_force_max_n,
                saturated_s: r.saturated_s,
            })
            .collect(),
    }
}

fn print_repetitions(m: &SessionMetrics) {
    if let Some(f) = m.setup_max_force_n {
        println!("setup phase: maximum force {f:.2} N");
    }
    if m.repetitions.is_empty() {
        println!("no repetition in this log: the guided phase never started");
        return;
    }
    println!("rep  end        duration (s)  error mean/max (mm)  patient F∥ mean/min/max (N)  robot |F| mean/max (N)  saturated (s)");
    for r in &m.repetitions {
        println!(
            "{:>3}  {:<9}  {:>12.2}  {:>8.2} / {:>7.2}  {:>8.2} / {:>6.2} / {:>6.2}    {:>8.2} / {:>6.2}        {:>6.3}",
            r.repetition,
            r.end.as_str(),
            r.duration_s,
            r.mean_error_m * 1e3,
            r.max_error_m * 1e3,
            r.force_parallel_mean_n,
            r.force_parallel_min_n,
            r.force_parallel_max_n,
            r.robot_force_mean_n,
            r.robot_force_max_n,
            r.saturated_s
        );
    }
}

#[derive(Serialize)]
struct CohortOut<'a> {
    subject: &'a str,
    subjects: usize,
    seed: u64,
    repetitions: u32,
    modes: &'a [ModeSummary],
    /// Every Table 2–4 cell, simulated beside published.
    published: Vec<exercise::published::Cell>,
    /// The paper's qualitative statements and whether they hold.
    statements: Vec<exercise::published::Statement>,
}

fn simulate_cohort(args: &SimulateArgs, cfg: &ExerciseConfig, n: usize) -> CliResult<()> {
    let group = &args.subject;
    let name = group.typical.name.as_str();
    if !(1..=cohort::MAX_SUBJECTS).contains(&n) {
        return Err(CliError::input(format!(
            "--cohort: {n} is outside 1–{}",
            cohort::MAX_SUBJECTS
        )));
    }
    let modes: Vec<Mode> = match args.mode {
        Some(m) => vec![m],
        None => vec![Mode::Easy, Mode::Medium, Mode::Hard],
    };
    if args.scene.draws_a_scene() {
        return Err(CliError::input(
            "--robot/--base/--scenario/--scene-every: a cohort's logs carry the session channels only; draw one subject's session in 3-D without --cohort",
        ));
    }
    let start_ns = args.scene.start_ns(crate::commands::scene::now_ns)?;
    let log = log_options(args, 5)?.with_start_ns(start_ns);
    let pool = crate::threads::pool(args.threads)?;
    let staging = match &args.out {
        Some(dir) => Some(OutputDir::create(dir)?),
        None => None,
    };
    let start = std::time::Instant::now();
    let summary = pool
        .install(|| {
            cohort::run(
                n,
                group,
                &modes,
                cfg,
                args.seed,
                staging.as_ref().map(|d| d.staging()),
                &log,
            )
        })
        .map_err(|e| match e {
            exercise::Error::InvalidConfig { field, reason } if field == "cohort" => {
                CliError::input(format!("--cohort: {reason}"))
            }
            other => other.into(),
        })?;
    let cohort_json = CohortOut {
        subject: name,
        subjects: n,
        seed: args.seed,
        repetitions: cfg.repetitions,
        modes: &summary,
        published: cells(name, &summary),
        statements: statements(name, &summary),
    };
    // Refused before anything is published: a NaN in the summary is a wrong answer.
    let json = crate::output::to_json(&cohort_json, "cohort summary")?;
    if let Some(dir) = staging {
        dir.publish()?;
    }
    if args.json {
        println!("{json}");
        return Ok(());
    }
    println!(
        "cohort: {n} simulated {name} subjects × {} mode(s) × {} repetitions, setup {} s, seed {} ({:.2} s)",
        modes.len(),
        cfg.repetitions,
        cfg.setup_s(),
        args.seed,
        start.elapsed().as_secs_f64()
    );
    print_cohort(&summary);
    print_published(&cohort_json);
    if let Some(dir) = &args.out {
        println!("wrote {} MCAP logs to {}", n * modes.len(), dir.display());
    }
    Ok(())
}

fn print_cohort(summary: &[ModeSummary]) {
    println!("mode    trajectory error (m)   F∥ mean (N)      F∥ min (N)       F∥ max (N)       |F∥| mean (N)    rep. duration (s)");
    let pm = |(m, sd): (f64, f64), d: usize| format!("{m:.d$} ± {sd:.d$}");
    for s in summary {
        println!(
            "{:<7} {:<22} {:<16} {:<16} {:<16} {:<16} {}",
            s.mode.as_str(),
            pm(s.error_m, 4),
            pm(s.force_mean_n, 2),
            pm(s.force_min_n, 2),
            pm(s.force_max_n, 2),
            pm(s.force_abs_mean_n, 2),
            pm(s.duration_s, 2)
        );
    }
    for s in summary {
        let reps: Vec<String> = s.repetition_duration_s.iter().map(|&d| pm(d, 2)).collect();
        let setup = s.setup_force_n.map_or("no setup phase".to_string(), |f| {
            format!("setup-phase maximum force {} N", pm(f, 2))
        });
        println!(
            "{:<7} repetition durations (s): {}; {setup}",
            s.mode.as_str(),
            reps.join(", ")
        );
    }
}

/// Every Table 2–4 cell of the cohort's group beside the published value, the setup force, the
/// example repetition times, the EASY absolute force and the paper's statements.
fn print_published(cohort: &CohortOut<'_>) {
    let (group, summary, all) = (cohort.subject, cohort.modes, &cohort.published);
    if all.is_empty() {
        return;
    }
    println!("against Sensors 2023 (mean ± between-subject std):");
    println!("table  mode    quantity               simulated           published           |Δ|/std  std ratio");
    for c in all {
        let d = if c.table == 2 { 4 } else { 2 };
        let pm = |(m, sd): (f64, f64)| format!("{m:.d$} ± {sd:.d$}");
        println!(
            "{:<6} {:<7} {:<22} {:<19} {:<19} {:>6.2}  {:>8.2}",
            c.table,
            c.mode.as_str(),
            c.quantity.as_str(),
            pm(c.simulated),
            pm(c.published),
            c.mean_in_sds(),
            c.sd_ratio()
        );
    }
    let within = all.iter().filter(|c| c.mean_within_one_sd()).count();
    let sd_ok = all.iter().filter(|c| c.sd_within_factor_two()).count();
    println!(
        "means within one published std: {within} of {}; stds within a factor 2: {sd_ok} of {}",
        all.len(),
        all.len()
    );
    if let (Some((pm_, ps)), Some((sm, ss))) = (
        setup_force(group),
        summary.iter().find_map(|s| s.setup_force_n),
    ) {
        println!("setup-phase maximum force: {sm:.2} ± {ss:.2} N (published {pm_} ± {ps} N)");
    }
    if let (Some(t), Some(easy)) = (
        example_repetition_times(group),
        summary.iter().find(|s| s.mode == Mode::Easy),
    ) {
        let sim: Vec<String> = easy
            .repetition_duration_s
            .iter()
            .map(|(m, sd)| format!("{m:.2} ± {sd:.2}"))
            .collect();
        println!(
            "EASY repetition times: {} s (the paper's one {group}: {} s)",
            sim.join(", "),
            t.map(|x| format!("{x}")).join(", ")
        );
        println!(
            "EASY mean |F∥|: {:.2} ± {:.2} N (published ≈ {} N)",
            easy.force_abs_mean_n.0,
            easy.force_abs_mean_n.1,
            exercise::published::EASY_ABSOLUTE_FORCE_N
        );
    }
    for st in &cohort.statements {
        println!(
            "{} {}",
            if st.holds { "holds:    " } else { "not held: " },
            st.text
        );
    }
}

/// Options of `report`.
#[derive(Debug, Args)]
pub(crate) struct ReportArgs {
    /// MCAP session logs.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Print JSON instead of tables.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct ReportOut {
    sessions: Vec<SessionOut>,
}

/// Runs `report`.
pub(crate) fn report(args: &ReportArgs) -> CliResult<()> {
    let mut all = Vec::new();
    for f in &args.files {
        let bytes = crate::files::read_bytes(f)?;
        let log = read_session(&bytes, &f.display().to_string())
            .map_err(|e| CliError::input(e.to_string()))?;
        all.push((f.display().to_string(), session_metrics(&log)));
    }
    if args.json {
        let out = ReportOut {
            sessions: all.iter().map(|(f, m)| session_json(f, m)).collect(),
        };
        return crate::output::print_json(&out);
    }
    for (f, m) in &all {
        println!("{f}: {} mode", m.mode.as_str());
        print_repetitions(m);
    }
    println!("per mode (each file with at least one repetition counts as one subject):");
    let mut summaries = Vec::new();
    for mode in [Mode::Easy, Mode::Medium, Mode::Hard] {
        let of: Vec<&SessionMetrics> = all
            .iter()
            .map(|(_, m)| m)
            .filter(|m| m.mode == mode && !m.repetitions.is_empty())
            .collect();
        if !of.is_empty() {
            summaries.push(mode_summary(mode, &of));
        }
    }
    print_cohort(&summaries);
    Ok(())
}

/// Options of `import-rtde`.
#[derive(Debug, Args)]
pub(crate) struct ImportArgs {
    /// The RTDE CSV log (columns timestamp, actual_TCP_pose_0..5, actual_TCP_force_0..5).
    file: PathBuf,
    /// Start point P_i X,Y,Z (m).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    start: String,
    /// Target point P_f X,Y,Z (m).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    target: String,
    /// Mode the session was run in.
    #[arg(long, value_parser = values::named::<Mode>, default_value = "easy")]
    mode: Mode,
    /// How the force sensor's offset is removed: auto (the mean reading over the first 0.05 s,
    /// which must be still), START,END (the mean over that stretch, s from the first row), or
    /// none.
    #[arg(long, value_name = "auto|START,END|none", default_value = "auto")]
    tare: String,
    /// Start threshold F_t (N).
    #[arg(long, default_value_t = 5.0)]
    threshold: f64,
    /// The MCAP file to write.
    #[arg(long, value_name = "FILE.mcap")]
    out: PathBuf,
    #[command(flatten)]
    scene: SessionSceneArgs,
}

/// Runs `import-rtde`.
pub(crate) fn import_rtde(args: &ImportArgs) -> CliResult<()> {
    let cfg = ExerciseConfig {
        start: values::exactly::<3>("--start", &args.start)?,
        target: values::exactly::<3>("--target", &args.target)?,
        mode: args.mode,
        ..ExerciseConfig::default()
    };
    cfg.validate()
        .map_err(|e| CliError::input(format!("--start/--target: {e}")))?;
    if !(args.threshold.is_finite() && args.threshold > 0.0) {
        return Err(CliError::input("--threshold: must be a positive number"));
    }
    check_output_file(&args.out)?;
    let tare = match args.tare.as_str() {
        "auto" => rtde::Tare::Auto,
        "none" => rtde::Tare::None,
        window => {
            let [a, b] = values::exactly::<2>("--tare", window)?;
            rtde::Tare::Window(a, b)
        }
    };
    // Checked before the file is read.
    tare.window().map_err(|e| CliError::input(e.to_string()))?;
    let text = crate::files::read_text(&args.file)?;
    let rows = rtde::parse_csv(&text, &args.file.display().to_string())
        .map_err(|e| CliError::input(e.to_string()))?;
    let (rows, offset) = rtde::remove_offset(&rows, tare)
        .map_err(|e| CliError::input(format!("{}: {e}", args.file.display())))?;
    let duration = rows[rows.len() - 1].t;
    let start_ns = args
        .scene
        .start_ns(|| session_scene::recording_start_ns(&args.file, duration))?;
    let scene = args.scene.scene(ToolOrientation::Recorded, start_ns)?;
    let (completed, unreached) = write_log(
        &args.out,
        LogOptions::default().with_start_ns(start_ns),
        scene,
        |sink| rtde::replay(&rows, &cfg, args.threshold, sink),
    )?;
    print_unreached(unreached, rows.iter().any(|r| r.robot.joints.is_some()));
    let kept: Vec<&str> = [
        ("joint positions", rows[0].robot.joints.is_some()),
        ("joint velocities", rows[0].robot.joint_velocities.is_some()),
        ("joint currents", rows[0].robot.joint_currents.is_some()),
        ("joint torques", rows[0].robot.joint_torques.is_some()),
    ]
    .iter()
    .filter(|(_, has)| *has)
    .map(|(name, _)| *name)
    .collect();
    let (f, m) = (offset.force, offset.torque);
    println!(
        "imported {} rows ({:.1} s) from {} (sensor offset removed: force {:.2}, {:.2}, {:.2} N, torque {:.3}, {:.3}, {:.3} N·m): {completed} completed repetition(s); /robot/state keeps the tool wrench{}{}; wrote {}",
        rows.len(),
        rows[rows.len() - 1].t,
        args.file.display(),
        f.x,
        f.y,
        f.z,
        m.x,
        m.y,
        m.z,
        if kept.is_empty() { "" } else { " and " },
        kept.join(", "),
        args.out.display()
    );
    Ok(())
}
