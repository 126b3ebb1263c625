//! `rehab-layout report`: per repetition and per mode, the clinical metrics of session logs
//! read back (`exercise::report`).

use crate::error::CliResult;
use clap::Args;
use exercise::log::read_session;
use exercise::report::{
    mode_summaries, session_metrics, ModeSummary, SessionMetrics, SessionReport,
};
use serde::Serialize;
use std::path::PathBuf;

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
    sessions: Vec<SessionReport>,
}

/// Runs `report`.
pub(crate) fn run(args: &ReportArgs) -> CliResult<()> {
    let mut all = Vec::new();
    for f in &args.files {
        let bytes = crate::files::read_bytes(f)?;
        let log = read_session(&bytes, &f.display().to_string())?;
        all.push((f.display().to_string(), session_metrics(&log)));
    }
    if args.json {
        let out = ReportOut {
            sessions: all
                .iter()
                .map(|(f, m)| SessionReport::new(f.clone(), m.clone()))
                .collect(),
        };
        return crate::output::print_json(&out);
    }
    for (f, m) in &all {
        println!("{f}: {} mode", m.mode.as_str());
        print_repetitions(m);
    }
    println!("per mode (each file with at least one repetition counts as one subject):");
    let sessions: Vec<&SessionMetrics> = all.iter().map(|(_, m)| m).collect();
    let summaries = mode_summaries(&sessions);
    print_cohort(&summaries);
    Ok(())
}

/// The repetitions of one session as a table.
pub(crate) fn print_repetitions(m: &SessionMetrics) {
    if let Some(f) = m.setup_max_force_n {
        println!("setup phase: maximum force {f:.2} N");
    }
    if m.repetitions.is_empty() {
        println!("no repetition in this log: the guided phase never started");
        return;
    }
    let torques = m.repetitions.iter().any(|r| r.peak_torque_share.is_some());
    println!(
        "rep  end        duration (s)  error mean/max (mm)  patient F∥ mean/min/max (N)  robot |F| mean/max (N)  saturated (s){}",
        if torques { "  peak |τ|/τ_max" } else { "" }
    );
    for r in &m.repetitions {
        let share = match (torques, r.peak_torque_share) {
            (false, _) => String::new(),
            (true, Some(v)) => format!("  {v:>14.3}"),
            (true, None) => format!("  {:>14}", "-"),
        };
        println!(
            "{:>3}  {:<9}  {:>12.2}  {:>8.2} / {:>7.2}  {:>8.2} / {:>6.2} / {:>6.2}    {:>8.2} / {:>6.2}        {:>6.3}{share}",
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

/// The per-mode aggregates as a table.
pub(crate) fn print_cohort(summary: &[ModeSummary]) {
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
