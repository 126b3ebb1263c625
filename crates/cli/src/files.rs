//! Output files that never destroy anything.
//!
//! * Only regular files are replaced: a folder, a device node, a pipe, a socket or a symbolic
//!   link under an output name is an error, and stays as it was.
//! * A file is written to a temporary file in the same folder and renamed over the output name
//!   only when complete, so a failed or interrupted run leaves the previous file as it was. A
//!   new file's permissions follow the umask; a replaced file's permissions are kept.
//! * A `--out DIR` run is staged in a sibling folder and published as a whole: `DIR` is either
//!   absent, empty, or a previous output of this tool (the marker file [`MARKER`] lists what it
//!   wrote; a folder holding anything else is refused).
//! * Temporary files and staging folders are removed on error, on SIGINT/SIGTERM/SIGHUP (exit
//!   code 130) and when standard output fails.

use crate::error::{CliError, CliResult};
use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};

/// The file in a `--out` folder that lists what the run wrote there.
pub(crate) const MARKER: &str = ".rehab-layout-output";

/// Exit code after an interrupting signal.
pub(crate) const EXIT_INTERRUPTED: i32 = 130;

/// Temporary files and staging folders of this run, removed if it does not finish.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static COUNTER: AtomicU64 = AtomicU64::new(0);

fn pending() -> MutexGuard<'static, Vec<PathBuf>> {
    PENDING
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Creates `path` through `create` and registers it for removal, both under the lock that the
/// signal handler takes: no signal can fall between the creation and the registration.
fn create_registered<T>(path: &Path, create: impl FnOnce() -> CliResult<T>) -> CliResult<T> {
    let mut list = pending();
    let made = create()?;
    list.push(path.to_path_buf());
    Ok(made)
}

fn unregister(list: &mut Vec<PathBuf>, path: &Path) {
    list.retain(|p| p != path);
}

fn remove_any(path: &Path) {
    match fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => {
            // Threads may still be creating files in the folder by its path: renamed first,
            // nothing new can appear in it, so removing it cannot race with them.
            let doomed = temp_name(path, "removed");
            let target = if fs::rename(path, &doomed).is_ok() {
                doomed
            } else {
                path.to_path_buf()
            };
            for _ in 0..8 {
                if fs::remove_dir_all(&target).is_ok() || !target.exists() {
                    break;
                }
            }
        }
        Ok(_) => {
            let _ = fs::remove_file(path);
        }
        Err(_) => {}
    }
}

/// Removes every temporary file and staging folder of the run (on a signal or a fatal error).
pub(crate) fn abandon_all() {
    drop(remove_pending());
}

/// Removes everything pending and returns the lock, still held.
fn remove_pending() -> MutexGuard<'static, Vec<PathBuf>> {
    let mut list = pending();
    for p in list.drain(..) {
        remove_any(&p);
    }
    list
}

/// Removes the run's temporary files on SIGINT, SIGTERM and SIGHUP, then exits with code 130.
pub(crate) fn install_signal_cleanup() {
    // A handler that cannot be installed (one is already set) leaves the default behaviour.
    let _ = ctrlc::set_handler(|| {
        // The lock is held until the process exits: a worker that fails because its folder
        // was just removed cannot report that failure, nor exit with another code, first.
        let _held = remove_pending();
        // Straight to standard error (a closed one is ignored: nowhere left to report it).
        let _ = std::io::Write::write_all(
            &mut std::io::stderr().lock(),
            b"interrupted: temporary files removed\n",
        );
        std::process::exit(EXIT_INTERRUPTED);
    });
}

fn folder_of(path: &Path) -> &Path {
    path.parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

fn temp_name(path: &Path, kind: &str) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    folder_of(path).join(format!(
        ".{name}.rehab-layout-{}-{n}.{kind}",
        std::process::id()
    ))
}

/// The permissions of the regular file at `path`, `None` when nothing is there; an error when
/// something that is not a regular file is there.
fn replaceable(path: &Path) -> CliResult<Option<fs::Permissions>> {
    match fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_file() => Ok(Some(m.permissions())),
        Ok(m) => Err(CliError::input(format!(
            "{}: exists and is not a regular file ({}); refusing to replace it",
            path.display(),
            kind_of(&m.file_type())
        ))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(CliError::failure(format!("{}: {e}", path.display()))),
    }
}

fn kind_of(t: &fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_block_device() || t.is_char_device() {
            return "a device";
        }
        if t.is_fifo() {
            return "a pipe";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a folder"
    } else if t.is_symlink() {
        "a symbolic link"
    } else if t.is_file() {
        "a file"
    } else {
        "not a regular file"
    }
}

/// Checks before any work that `path` can be written: its folder exists and nothing but a
/// regular file is at `path`.
pub(crate) fn check_output_file(path: &Path) -> CliResult<()> {
    if path.as_os_str().is_empty() {
        return Err(CliError::input("--out: empty path"));
    }
    let dir = folder_of(path);
    if !dir.is_dir() {
        return Err(CliError::input(format!(
            "{}: folder {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    replaceable(path).map(|_| ())
}

/// Writes the file at `path` through `fill`, atomically (see the module docs).
pub(crate) fn write_atomic_with<T>(
    path: &Path,
    fill: impl FnOnce(&mut fs::File) -> CliResult<T>,
) -> CliResult<T> {
    check_output_file(path)?;
    let tmp = temp_name(path, "tmp");
    let fail =
        |e: std::io::Error| CliError::failure(format!("{}: cannot write: {e}", path.display()));
    let mut file = create_registered(&tmp, || {
        fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
            .map_err(fail)
    })?;
    let result = fill(&mut file).and_then(|value| {
        file.sync_all().map_err(fail)?;
        drop(file);
        let mut list = pending();
        // Checked again just before the rename: something may have appeared meanwhile.
        let keep = replaceable(path)?;
        if let Some(perms) = keep {
            fs::set_permissions(&tmp, perms).map_err(fail)?;
        }
        fs::rename(&tmp, path).map_err(fail)?;
        unregister(&mut list, &tmp);
        Ok(value)
    });
    if result.is_err() {
        let mut list = pending();
        let _ = fs::remove_file(&tmp);
        unregister(&mut list, &tmp);
    }
    result
}

/// Writes `bytes` to `path` atomically.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> CliResult<()> {
    use std::io::Write;
    write_atomic_with(path, |f| {
        f.write_all(bytes)
            .map_err(|e| CliError::failure(format!("{}: cannot write: {e}", path.display())))
    })
}

/// The largest MCAP log `report` reads: 2 GiB.
pub(crate) const MAX_LOG_BYTES: u64 = 2 << 30;

/// Reads a text input file (regular file, at most 64 MiB, UTF-8, byte-order mark dropped).
pub(crate) fn read_text(path: &Path) -> CliResult<String> {
    kinematics::input::read_text(path, kinematics::input::MAX_TEXT_BYTES)
        .map_err(|e| read_error(&e))
}

/// Reads a binary input file (regular file, at most [`MAX_LOG_BYTES`]).
pub(crate) fn read_bytes(path: &Path) -> CliResult<Vec<u8>> {
    kinematics::input::read_bytes(path, MAX_LOG_BYTES).map_err(|e| read_error(&e))
}

fn read_error(e: &kinematics::Error) -> CliError {
    CliError::input(e.to_string())
}

/// A `--out DIR` folder being written: files go to a staging folder beside it, published as a
/// whole by [`OutputDir::publish`]; dropped unpublished, the staging folder is removed.
#[derive(Debug)]
pub(crate) struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    names: BTreeSet<String>,
    published: bool,
}

impl OutputDir {
    /// Checks `dir` (absent, empty, or a previous output of this tool) and creates the staging
    /// folder beside it (and `dir`'s parent folders if missing).
    pub(crate) fn create(dir: &Path) -> CliResult<Self> {
        if dir.as_os_str().is_empty() {
            return Err(CliError::input("--out: empty path"));
        }
        check_output_dir(dir)?;
        let parent = folder_of(dir);
        fs::create_dir_all(parent).map_err(|e| {
            CliError::failure(format!("{}: cannot create folder: {e}", parent.display()))
        })?;
        let staging = temp_name(dir, "staging");
        create_registered(&staging, || {
            fs::create_dir(&staging).map_err(|e| {
                CliError::failure(format!(
                    "{}: cannot create a staging folder beside it: {e}",
                    dir.display()
                ))
            })
        })?;
        Ok(Self {
            target: dir.to_path_buf(),
            staging,
            names: BTreeSet::new(),
            published: false,
        })
    }

    /// The staging folder (for a library call that writes files itself).
    pub(crate) fn staging(&self) -> &Path {
        &self.staging
    }

    /// Writes the file `name` into the folder; two outputs of one run under the same name are
    /// an error (they would overwrite each other).
    pub(crate) fn write(&mut self, name: &str, bytes: &[u8]) -> CliResult<()> {
        if name == MARKER || !self.names.insert(name.to_string()) {
            return Err(CliError::input(format!(
                "{}: two outputs of this run are both named '{name}'",
                self.target.display()
            )));
        }
        let path = self.staging.join(name);
        fs::write(&path, bytes).map_err(|e| {
            CliError::failure(format!(
                "{}: cannot write: {e}",
                self.target.join(name).display()
            ))
        })
    }

    /// Publishes the folder: the staging folder takes `dir`'s name; a previous output there is
    /// removed once the new one is in place.
    pub(crate) fn publish(mut self) -> CliResult<()> {
        let fail = |e: std::io::Error| {
            CliError::failure(format!("{}: cannot publish: {e}", self.target.display()))
        };
        let mut listing = String::from(
            "# written by rehab-layout; the next run with --out here replaces this folder whole\n",
        );
        let mut names: Vec<String> = fs::read_dir(&self.staging)
            .map_err(fail)?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        for n in &names {
            listing.push_str(n);
            listing.push('\n');
        }
        fs::write(self.staging.join(MARKER), listing).map_err(fail)?;
        let mut list = pending();
        check_output_dir(&self.target)?;
        let old = if self.target.exists() {
            let old = temp_name(&self.target, "old");
            fs::rename(&self.target, &old).map_err(fail)?;
            Some(old)
        } else {
            None
        };
        if let Err(e) = fs::rename(&self.staging, &self.target) {
            if let Some(old) = &old {
                let _ = fs::rename(old, &self.target);
            }
            return Err(fail(e));
        }
        unregister(&mut list, &self.staging);
        self.published = true;
        // The previous output is pending until removed: a signal now removes it too.
        if let Some(old) = &old {
            list.push(old.clone());
        }
        drop(list);
        if let Some(old) = old {
            remove_any(&old);
            unregister(&mut pending(), &old);
        }
        Ok(())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.published {
            let mut list = pending();
            remove_any(&self.staging);
            unregister(&mut list, &self.staging);
        }
    }
}

/// `dir` may be replaced: absent, an empty folder, or a folder holding only what a previous
/// run listed in its marker.
pub(crate) fn check_output_dir(dir: &Path) -> CliResult<()> {
    let meta = match fs::symlink_metadata(dir) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(CliError::failure(format!("{}: {e}", dir.display()))),
    };
    if !meta.is_dir() {
        return Err(CliError::input(format!(
            "{}: exists and is not a folder ({}); refusing to replace it",
            dir.display(),
            kind_of(&meta.file_type())
        )));
    }
    let read = |e: std::io::Error| CliError::failure(format!("{}: {e}", dir.display()));
    let entries: Vec<String> = fs::read_dir(dir)
        .map_err(read)?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    if entries.is_empty() {
        return Ok(());
    }
    let listed: BTreeSet<String> = match fs::read_to_string(dir.join(MARKER)) {
        Ok(text) => text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.is_empty())
            .map(str::to_string)
            .collect(),
        Err(_) => {
            return Err(CliError::input(format!(
            "{}: exists, is not empty and is not an output of rehab-layout; choose another folder",
            dir.display()
        )))
        }
    };
    if let Some(other) = entries
        .iter()
        .find(|n| n.as_str() != MARKER && !listed.contains(*n))
    {
        return Err(CliError::input(format!(
            "{}: holds '{other}', which rehab-layout did not write; move it or choose another folder",
            dir.display()
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_the_previous_file_and_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("keep.txt");
        fs::write(&path, "good").unwrap();
        let r: CliResult<()> =
            write_atomic_with(&path, |_| Err(CliError::failure("simulated failure")));
        assert!(r.is_err());
        assert_eq!(fs::read_to_string(&path).unwrap(), "good");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn a_replaced_file_keeps_its_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.txt");
        fs::write(&path, "old").unwrap();
        fs::set_permissions(&path, fs::Permissions::from_mode(0o640)).unwrap();
        write_atomic(&path, b"new").unwrap();
        let mode = fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640);
        assert_eq!(fs::read_to_string(&path).unwrap(), "new");
    }

    #[test]
    fn a_folder_under_the_output_name_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub");
        fs::create_dir(&path).unwrap();
        assert!(write_atomic(&path, b"x").is_err());
        assert!(path.is_dir());
    }

    #[test]
    fn an_output_folder_is_published_whole_and_replaces_only_its_own_outputs() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let mut d = OutputDir::create(&out).unwrap();
        d.write("a.csv", b"1").unwrap();
        assert!(!out.exists(), "nothing visible before publishing");
        d.publish().unwrap();
        assert_eq!(fs::read_to_string(out.join("a.csv")).unwrap(), "1");
        // A second run replaces the first run's files.
        let mut d = OutputDir::create(&out).unwrap();
        d.write("b.csv", b"2").unwrap();
        d.publish().unwrap();
        assert!(!out.join("a.csv").exists());
        assert!(out.join("b.csv").exists());
        // A file the tool did not write protects the folder.
        fs::write(out.join("notes.txt"), "mine").unwrap();
        assert!(OutputDir::create(&out).is_err());
        assert_eq!(fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
        // Only the output folder is left beside it: no staging or old folders.
        assert_eq!(fs::read_dir(root.path()).unwrap().count(), 1);
    }

    #[test]
    fn two_outputs_with_one_name_are_refused() {
        let root = tempfile::tempdir().unwrap();
        let mut d = OutputDir::create(&root.path().join("o")).unwrap();
        d.write("plane-I.csv", b"1").unwrap();
        assert!(d.write("plane-I.csv", b"2").is_err());
    }

    #[test]
    fn an_unpublished_output_folder_leaves_nothing_behind() {
        let root = tempfile::tempdir().unwrap();
        {
            let mut d = OutputDir::create(&root.path().join("o")).unwrap();
            d.write("x", b"1").unwrap();
        }
        assert_eq!(fs::read_dir(root.path()).unwrap().count(), 0);
    }
}
