//! `rehab-layout simulate`: one exercise session with a simulated subject, or a cohort of
//! them with the published group's protocol (Sensors 2023, docs/models.md §9).

use crate::commands::report::{print_cohort, print_repetitions};
use crate::commands::session_log::{print_unreached, write_log};
use crate::commands::session_scene::SessionSceneArgs;
use crate::error::{CliError, CliResult};
use crate::files::{check_output_file, OutputDir};
use crate::values;
use clap::Args;
use exercise::log::{read_session, LogOptions};
use exercise::published::{cells, example_repetition_times, setup_force, statements};
use exercise::report::{session_metrics, ModeSummary, SessionReport};
use exercise::scene::ToolOrientation;
use exercise::subject::SubjectGroup;
use exercise::{cohort, ExerciseConfig, Mode};
use serde::Serialize;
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
    /// Chunk compression of the logs: zstd (default, small files) or none (faster to
    /// write, larger files).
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
            let cfg = ExerciseConfig::from_toml_str(&text, &path.display().to_string())?;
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

/// Runs `simulate`.
pub(crate) fn run(args: &SimulateArgs) -> CliResult<()> {
    let (cfg, keys) = config_of(args)?;
    let subject = args.subject.typical.clone();
    exercise::session::check_stability(&cfg, &subject).map_err(|e| config_error(args, &e))?;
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
    let start_ns = args.scene.start_ns(crate::clock::now_ns)?;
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
        return crate::output::print_json(&SessionReport::new(out.display().to_string(), m));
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
struct CohortOut<'a> {
    subject: &'a str,
    subjects: usize,
    /// Drawn subjects too weak to start the exercise (left out of every figure).
    unable_to_start: &'a [cohort::UnableToStart],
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
    let start_ns = args.scene.start_ns(crate::clock::now_ns)?;
    let log = log_options(args, 5)?.with_start_ns(start_ns);
    let pool = crate::threads::pool(args.threads)?;
    let staging = match &args.out {
        Some(dir) => Some(OutputDir::create(dir)?),
        None => None,
    };
    let start = std::time::Instant::now();
    let cohort = pool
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
    let summary = &cohort.modes;
    let cohort_json = CohortOut {
        subject: name,
        subjects: n,
        unable_to_start: &cohort.unable_to_start,
        seed: args.seed,
        repetitions: cfg.repetitions,
        modes: summary,
        published: cells(name, summary),
        statements: statements(name, summary),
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
    for u in &cohort.unable_to_start {
        println!(
            "subject {}: drawn with a strength of {:.2} N, at or below the start threshold {:.2} N: it cannot start the exercise and is left out",
            u.subject + 1,
            u.strength_n,
            u.threshold_n
        );
    }
    print_cohort(summary);
    print_published(&cohort_json);
    if let Some(dir) = &args.out {
        println!(
            "wrote {} MCAP logs to {}",
            (n - cohort.unable_to_start.len()) * modes.len(),
            dir.display()
        );
    }
    Ok(())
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
