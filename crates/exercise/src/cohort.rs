//! A simulated cohort: `N` subjects drawn around a preset, each doing the session in every
//! requested mode, in parallel (rayon), summarised like seed 004 Tables 2–4.

use crate::log::{write_atomically, LogOptions, McapSink};
use crate::report::{mode_summary, MetricsSink, ModeSummary, SessionMetrics, Tee};
use crate::session::simulate;
use crate::subject::SubjectParams;
use crate::{ExerciseConfig, Mode, Result};
use rand::SeedableRng;
use rayon::prelude::*;
use std::io::Write;
use std::path::Path;

/// The seed of subject `index` in a cohort seeded `seed` (also the seed of its parameters).
pub fn subject_seed(seed: u64, index: usize) -> u64 {
    seed.wrapping_mul(1_000_003).wrapping_add(index as u64)
}

/// Simulates the cohort; with `out`, writes `subject-NNNN-MODE.mcap` logs there (atomically).
///
/// # Behavior
/// Subject `i` gets parameters [`SubjectParams::individual`] drawn with
/// [`subject_seed`]`(seed, i)`, and in mode `m` the session seed `3·subject_seed + m`.
/// Results are collected in subject order: the same for any number of threads.
pub fn run(
    n: usize,
    preset: &SubjectParams,
    modes: &[Mode],
    base: &ExerciseConfig,
    seed: u64,
    out: Option<&Path>,
    log: LogOptions,
) -> Result<Vec<ModeSummary>> {
    let sessions: Vec<Vec<SessionMetrics>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let s = subject_seed(seed, i);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(s);
            let person = preset.individual(&mut rng);
            modes
                .iter()
                .enumerate()
                .map(|(k, &mode)| {
                    let cfg = ExerciseConfig {
                        mode,
                        ..base.clone()
                    };
                    let session_seed = s.wrapping_mul(3).wrapping_add(k as u64);
                    let mut metrics = MetricsSink::default();
                    match out {
                        Some(dir) => {
                            let path =
                                dir.join(format!("subject-{:04}-{}.mcap", i + 1, mode.as_str()));
                            write_atomically(&path, |file| {
                                let mut mcap = McapSink::new(std::io::BufWriter::new(file), log)?;
                                simulate(
                                    &cfg,
                                    &person,
                                    session_seed,
                                    &mut Tee(&mut mcap, &mut metrics),
                                )?;
                                mcap.finish()?.flush().map_err(|e| crate::Error::Io {
                                    path: path.display().to_string(),
                                    source: e,
                                })
                            })?;
                        }
                        None => {
                            simulate(&cfg, &person, session_seed, &mut metrics)?;
                        }
                    }
                    Ok(metrics.metrics())
                })
                .collect::<Result<Vec<_>>>()
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(modes
        .iter()
        .enumerate()
        .map(|(k, &mode)| {
            let of_mode: Vec<&SessionMetrics> = sessions.iter().map(|s| &s[k]).collect();
            mode_summary(mode, &of_mode)
        })
        .collect())
}
