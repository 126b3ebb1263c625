//! An output folder held by one run at a time: an advisory lock (`flock`, through std's
//! `File::try_lock`) on the folder itself, taken for the whole run. A second run on the same
//! folder is refused at once, naming the holder's process where the system says it
//! (`/proc/locks` on Linux); the lock dies with its holder, so a killed run never blocks the
//! next one. `batch` holds its `--out` folder exclusively; `merge` holds each shard folder it
//! reads shared (a batch still writing one refuses the merge, and the merge refuses it).

use crate::error::{CliError, CliResult};
use std::fs::File;
use std::path::Path;

/// A held folder; the lock is released when this is dropped (or the process ends).
#[derive(Debug)]
pub(crate) struct FolderLock {
    _file: File,
}

/// How a folder is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Hold {
    /// One writer, no reader.
    Exclusive,
    /// Readers, no writer.
    Shared,
}

/// Takes the lock on `dir` (which must exist), or says who has it; `flag` names the option.
pub(crate) fn lock(dir: &Path, hold: Hold, flag: &str) -> CliResult<FolderLock> {
    let file =
        File::open(dir).map_err(|e| CliError::failure(format!("{flag} {}: {e}", dir.display())))?;
    let taken = match hold {
        Hold::Exclusive => file.try_lock(),
        Hold::Shared => file.try_lock_shared(),
    };
    match taken {
        Ok(()) => Ok(FolderLock { _file: file }),
        Err(std::fs::TryLockError::WouldBlock) => {
            let holder = holder_of(&file)
                .map_or_else(|| "another run".to_string(), |pid| format!("process {pid}"));
            Err(CliError::input(format!(
                "{flag} {}: {holder} is using this folder (a batch or merge on it has not finished); wait for it or choose another folder",
                dir.display()
            )))
        }
        Err(std::fs::TryLockError::Error(e)) => Err(CliError::failure(format!(
            "{flag} {}: cannot lock the folder: {e}",
            dir.display()
        ))),
    }
}

/// The process holding a lock on `file`'s inode, from `/proc/locks` (`None` where the system
/// does not say).
fn holder_of(file: &File) -> Option<u32> {
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::fs::MetadataExt;
        let inode = file.metadata().ok()?.ino();
        let locks = std::fs::read_to_string("/proc/locks").ok()?;
        // `1: FLOCK  ADVISORY  WRITE 12345 fd:00:1234567 0 EOF`
        locks.lines().find_map(|line| {
            let fields: Vec<&str> = line.split_whitespace().collect();
            let at = fields.iter().position(|f| *f == "FLOCK")?;
            let pid = fields.get(at + 3)?.parse().ok()?;
            let id = fields.get(at + 4)?;
            (id.rsplit(':').next()?.parse::<u64>().ok()? == inode).then_some(pid)
        })
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = file;
        None
    }
}
