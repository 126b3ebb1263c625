//! A simulated cohort: `N` subjects drawn around a preset, each doing the session in every
//! requested mode, in parallel (rayon), summarised like Sensors 2023 Tables 2–4.

use crate::log::{LogOptions, McapSink};
use crate::report::{mode_summary, MetricsSink, ModeSummary, SessionMetrics, Tee};
use crate::session::simulate;
use crate::subject::{SubjectGroup, SubjectParams};
use crate::{Error, ExerciseConfig, Mode, Result};
use rand::SeedableRng;
use rayon::prelude::*;
use std::path::Path;

/// The seed of subject `index` in a cohort seeded `seed` (also the seed of its parameters).
pub fn subject_seed(seed: u64, index: usize) -> u64 {
    seed.wrapping_mul(1_000_003).wrapping_add(index as u64)
}

/// The seed of a subject's session in `mode`: `3·subject_seed + m` with m = 0, 1, 2 for EASY,
/// MEDIUM, HARD — fixed by the mode, so a mode's results do not depend on which other modes
/// a cohort runs.
pub fn session_seed(subject_seed: u64, mode: Mode) -> u64 {
    subject_seed
        .wrapping_mul(3)
        .wrapping_add(mode.index() as u64)
}

/// The place of `mode` in the published protocol, which ran EASY first, then MEDIUM, then
/// HARD: the sessions the subject did before it (0, 1, 2). A subject's first-trial behaviour
/// (`first_repetition_factor`, `first_repetition_duration_factor`) belongs to its EASY session,
/// whichever modes a cohort runs.
pub fn protocol_position(mode: Mode) -> u32 {
    mode.index() as u32
}

/// Most subjects in one cohort.
pub const MAX_SUBJECTS: usize = 100_000;
/// Most control steps a cohort may take in the worst case (subjects × modes × the session's
/// [`ExerciseConfig::worst_case_steps`]).
pub const MAX_COHORT_STEPS: f64 = 5e10;

/// The name of subject `index`'s log in mode `mode` (`subject-0001-easy.mcap`, 1-based).
pub fn log_name(index: usize, mode: Mode) -> String {
    format!("subject-{:04}-{}.mcap", index + 1, mode.as_str())
}

/// A drawn subject who cannot start the exercise: the between-subject spread drew a strength
/// that never exceeds the start threshold `F_t`, so the hold phase would never end. The cohort
/// runs the others and reports this one.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct UnableToStart {
    /// The subject's index (0-based; its logs would be `subject-(index+1)-…`).
    pub subject: usize,
    /// The drawn strength (N).
    pub strength_n: f64,
    /// The start threshold (N).
    pub threshold_n: f64,
}

/// A cohort's results: per mode the summary over the subjects who could start, and the
/// subjects who could not.
#[derive(Debug, Clone, PartialEq)]
pub struct Cohort {
    /// One summary per requested mode, in order.
    pub modes: Vec<ModeSummary>,
    /// The drawn subjects who could not start (no sessions, no logs).
    pub unable_to_start: Vec<UnableToStart>,
}

/// Simulates the cohort; with `out`, writes [`log_name`] logs into that folder.
///
/// The logs are created new (`create_new`): an existing file of the same name is an error and
/// is left as it was. For an all-or-nothing folder, pass a fresh staging folder and rename it
/// when this returns (the `rehab-layout` CLI does).
///
/// # Errors
/// [`Error::InvalidConfig`] for `n` = 0 or above [`MAX_SUBJECTS`], no mode, a cohort whose
/// worst case exceeds [`MAX_COHORT_STEPS`], or one whose every subject is unable to start;
/// any session's error. A subject drawn too weak to start ([`UnableToStart`]) is no error: the
/// others run.
///
/// # Behavior
/// Subject `i` gets parameters [`SubjectGroup::individual`] drawn with
/// [`subject_seed`]`(seed, i)`, and in each mode the session seed [`session_seed`] and the
/// experience [`protocol_position`] (both fixed by the mode, whatever other modes run). The
/// statistics are computed from exactly the samples an MCAP log decimated by `log` keeps
/// (whether or not logs are written), so `report` on the logs gives the same figures. Results are collected in subject order: the same for any
/// number of threads.
pub fn run(
    n: usize,
    group: &SubjectGroup,
    modes: &[Mode],
    base: &ExerciseConfig,
    seed: u64,
    out: Option<&Path>,
    log: &LogOptions,
) -> Result<Cohort> {
    let bad = |field: &str, reason: String| {
        Err(Error::InvalidConfig {
            field: field.into(),
            reason,
        })
    };
    if n == 0 || n > MAX_SUBJECTS {
        return bad(
            "cohort",
            format!("{n} subjects is outside 1–{MAX_SUBJECTS}"),
        );
    }
    if modes.is_empty() {
        return bad("modes", "at least one mode is needed".into());
    }
    base.validate()?;
    let worst = n as f64 * modes.len() as f64 * base.worst_case_steps();
    if worst > MAX_COHORT_STEPS {
        return bad(
            "cohort",
            format!(
                "{n} subjects may take {worst:.3e} control steps, more than {MAX_COHORT_STEPS:.0e}"
            ),
        );
    }
    let sessions: Vec<std::result::Result<Vec<SessionMetrics>, UnableToStart>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let s = subject_seed(seed, i);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(s);
            let individual = group.individual(&mut rng);
            if !individual.can_start() {
                return Ok(Err(UnableToStart {
                    subject: i,
                    strength_n: individual.strength_n,
                    threshold_n: individual.threshold_n,
                }));
            }
            modes
                .iter()
                .map(|&mode| {
                    let cfg = ExerciseConfig {
                        mode,
                        ..base.clone()
                    };
                    let session_seed = session_seed(s, mode);
                    let person = SubjectParams {
                        prior_sessions: protocol_position(mode),
                        ..individual.clone()
                    };
                    let mut metrics = MetricsSink::decimated(log.every);
                    match out {
                        Some(dir) => {
                            let path = dir.join(log_name(i, mode));
                            let io = |e: std::io::Error| Error::Io {
                                path: path.display().to_string(),
                                source: e,
                            };
                            let file = std::fs::OpenOptions::new()
                                .write(true)
                                .create_new(true)
                                .open(&path)
                                .map_err(io)?;
                            let mut mcap =
                                McapSink::new(std::io::BufWriter::new(file), log.clone())?;
                            simulate(
                                &cfg,
                                &person,
                                session_seed,
                                &mut Tee(&mut mcap, &mut metrics),
                            )
                            .and_then(|_| mcap.finish())
                            .map_err(|e| e.at(&path))?
                            .into_inner()
                            .map_err(|e| io(e.into_error()))?
                            .sync_all()
                            .map_err(io)?;
                        }
                        None => {
                            simulate(&cfg, &person, session_seed, &mut metrics)?;
                        }
                    }
                    Ok(metrics.metrics())
                })
                .collect::<Result<Vec<_>>>()
                .map(Ok)
        })
        .collect::<Result<Vec<_>>>()?;
    let unable_to_start: Vec<UnableToStart> = sessions
        .iter()
        .filter_map(|s| s.as_ref().err().copied())
        .collect();
    let started: Vec<&Vec<SessionMetrics>> =
        sessions.iter().filter_map(|s| s.as_ref().ok()).collect();
    if started.is_empty() {
        return bad(
            "cohort",
            format!(
                "none of the {n} subjects drawn can push past the start threshold: the exercise never starts"
            ),
        );
    }
    let modes = modes
        .iter()
        .enumerate()
        .map(|(k, &mode)| {
            let of_mode: Vec<&SessionMetrics> = started.iter().map(|s| &s[k]).collect();
            mode_summary(mode, &of_mode)
        })
        .collect();
    Ok(Cohort {
        modes,
        unable_to_start,
    })
}
