//! A deterministic, balanced part of a study, and which part a cluster's task runs.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// A deterministic, balanced part of a study: shard `k` of `n` (1-based: `1..=n`) holds the
/// cases whose index `i` has `i mod n = k − 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which shard, 1 to `n`.
    pub k: usize,
    /// How many.
    pub n: usize,
}

impl Shard {
    /// Shard `k` of `n`.
    ///
    /// # Returns
    /// [`Error::InvalidInput`] unless `1 <= k <= n`.
    pub fn new(k: usize, n: usize) -> Result<Self> {
        if n == 0 || k == 0 || k > n {
            return Err(Error::InvalidInput {
                field: "shard".into(),
                reason: format!("{k}/{n}: K must be in 1..=N and N at least 1 (K is 1-based)"),
            });
        }
        Ok(Self { k, n })
    }

    /// Whether the case with index `i` belongs to the shard.
    pub fn holds(&self, i: usize) -> bool {
        i % self.n == self.k - 1
    }
}

/// The shard a run is asked for: `spec` `K/N`, or `auto` — from Slurm's
/// `SLURM_ARRAY_TASK_ID` with `SLURM_ARRAY_TASK_COUNT` or the array's `MIN`/`MAX`, or
/// Kubernetes' `JOB_COMPLETION_INDEX` (0-based) with `count`; `env` looks a variable up.
/// `None` (no spec) is the whole study.
///
/// # Errors
/// [`Error::InvalidInput`] naming `shard`, `shard auto` or `shard-count` and the reason: a
/// spec that is neither, a count without `auto`, an environment that names no task.
///
/// # Examples
/// ```
/// use optimiser::study::shard::{requested, Shard};
/// let none = |_: &str| None;
/// assert_eq!(requested(Some("2/4"), None, none).unwrap(), Some(Shard::new(2, 4).unwrap()));
/// let slurm = |v: &str| match v {
///     "SLURM_ARRAY_TASK_ID" => Some("3".to_string()),
///     "SLURM_ARRAY_TASK_COUNT" => Some("4".to_string()),
///     _ => None,
/// };
/// assert_eq!(requested(Some("auto"), None, slurm).unwrap(), Some(Shard::new(4, 4).unwrap()));
/// ```
pub fn requested(
    spec: Option<&str>,
    count: Option<usize>,
    env: impl Fn(&str) -> Option<String>,
) -> Result<Option<Shard>> {
    let bad = |field: &str, reason: String| Error::InvalidInput {
        field: field.into(),
        reason,
    };
    let Some(spec) = spec else {
        if count.is_some() {
            return Err(bad("shard-count", "only with --shard auto".into()));
        }
        return Ok(None);
    };
    let number = |name: &str| -> Result<Option<usize>> {
        match env(name) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse()
                .map(Some)
                .map_err(|_| bad("shard auto", format!("{name}={v:?} is not a whole number"))),
        }
    };
    if spec != "auto" {
        if count.is_some() {
            return Err(bad("shard-count", "only with --shard auto".into()));
        }
        let (k, n) = spec
            .split_once('/')
            .and_then(|(k, n)| Some((k.trim().parse().ok()?, n.trim().parse().ok()?)))
            .ok_or_else(|| bad("shard", format!("{spec:?} is not K/N or auto")))?;
        return Shard::new(k, n).map(Some);
    }
    if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
        let (min, total) = match (
            number("SLURM_ARRAY_TASK_COUNT")?,
            number("SLURM_ARRAY_TASK_MIN")?,
            number("SLURM_ARRAY_TASK_MAX")?,
        ) {
            (_, Some(lo), Some(hi)) if hi >= lo => (lo, hi - lo + 1),
            (Some(n), lo, _) => (lo.unwrap_or(0), n),
            _ => {
                return Err(bad(
                    "shard auto",
                    "SLURM_ARRAY_TASK_ID without SLURM_ARRAY_TASK_COUNT or MIN/MAX".into(),
                ))
            }
        };
        let k = id.checked_sub(min).map(|k| k + 1).ok_or_else(|| {
            bad(
                "shard auto",
                format!("SLURM_ARRAY_TASK_ID {id} is below the array's first {min}"),
            )
        })?;
        return Shard::new(k, count.unwrap_or(total)).map(Some);
    }
    if let Some(index) = number("JOB_COMPLETION_INDEX")? {
        let n = count.ok_or_else(|| {
            bad(
                "shard auto",
                "JOB_COMPLETION_INDEX needs --shard-count (the Job's completions)".into(),
            )
        })?;
        return Shard::new(index + 1, n).map(Some);
    }
    Err(bad(
        "shard auto",
        "neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX is set".into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_cases() {
        for n in 1..6 {
            for i in 0..40 {
                let owners = (1..=n)
                    .filter(|&k| Shard::new(k, n).unwrap().holds(i))
                    .count();
                assert_eq!(owners, 1);
            }
        }
        assert!(Shard::new(0, 3).is_err());
        assert!(Shard::new(4, 3).is_err());
        assert!(Shard::new(1, 0).is_err());
    }
}
