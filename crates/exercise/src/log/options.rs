//! The session log's options.

use crate::{Error, Result};
use viewer::{Compression, WriteOptions};

/// Options of a session log (plain data; [`super::McapSink::new`] validates them).
///
/// # Examples
/// ```
/// use exercise::log::LogOptions;
/// let every_fifth = LogOptions::default().with_every(5);
/// assert_eq!(every_fifth.every, 5);
/// assert!(every_fifth.validate().is_ok());
/// assert!(LogOptions::default().with_every(0).validate().is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogOptions {
    /// Log every `every`-th control step (1 = every step, 500 Hz at the default rate); ≥ 1.
    pub every: u32,
    /// The log's start on the clock, nanoseconds since the Unix epoch (default 0): the time
    /// stamp of the session's `t = 0`. A session started now: the current time; a recording:
    /// when it was made. The writer never reads the clock itself (the same start gives the
    /// same bytes).
    pub start_ns: u64,
    /// The MCAP file's compression, zstd level (default 1: on session logs level 1 writes
    /// faster than level 3 and its files are no larger) and library name.
    pub mcap: WriteOptions,
}

impl Default for LogOptions {
    fn default() -> Self {
        Self {
            every: 1,
            start_ns: 0,
            mcap: WriteOptions::new()
                .with_library(concat!("rehab-layout exercise ", env!("CARGO_PKG_VERSION"))),
        }
    }
}

impl LogOptions {
    /// With a sample every `n`-th control step.
    pub fn with_every(mut self, n: u32) -> Self {
        self.every = n;
        self
    }

    /// With another start on the clock (ns since the Unix epoch).
    pub fn with_start_ns(mut self, ns: u64) -> Self {
        self.start_ns = ns;
        self
    }

    /// With another compression (default zstd; [`Compression::None`] writes faster and larger
    /// files, docs/performance.md).
    pub fn with_compression(mut self, compression: Compression) -> Self {
        self.mcap.compression = compression;
        self
    }

    /// With another zstd level (1–[`viewer::mcap::MAX_ZSTD_LEVEL`]).
    pub fn with_zstd_level(mut self, level: u32) -> Self {
        self.mcap.zstd_level = level;
        self
    }

    /// Checks the options: `every` ≥ 1 and the MCAP options' ranges.
    pub fn validate(&self) -> Result<()> {
        if self.every == 0 {
            return Err(Error::InvalidConfig {
                field: "log every".into(),
                reason: "must be at least 1 (every control step)".into(),
            });
        }
        self.mcap.validate().map_err(|e| Error::InvalidConfig {
            field: "log".into(),
            reason: e.to_string(),
        })
    }

    /// The log time (ns since the Unix epoch) of session time `t` (s).
    pub fn stamp_ns(&self, t: f64) -> u64 {
        self.start_ns + (t * 1e9).round() as u64
    }
}
