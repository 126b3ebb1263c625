//! `rehab-layout batch` and `merge`: studies of many cases, streamed to files that a killed run
//! keeps, split into shards for a cluster and joined again (docs/batch.md, docs/cluster.md).
//!
//! A batch folder holds `study.json` (the study's name, hash, every case's id, the shard),
//! `cases.jsonl` (one finished case per line, the source of truth), `cases.csv` (the same rows
//! flattened) and `errors.jsonl` (one failed case per line). Rows are appended and flushed as
//! cases finish; `--resume` re-reads `cases.jsonl`, drops a torn last line (a row the kill
//! interrupted), rebuilds `cases.csv` from it and runs the cases not yet there.

use crate::error::{as_flag, CliError, CliResult};
use crate::folder_lock::Hold;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use optimiser::study::record::{self, CaseError, StudyRecord};
use optimiser::study::table::Columns;
use optimiser::study::{run_case, CaseResult, Shard, Study};
use serde::Serialize;
use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};

/// Options of `batch`.
#[derive(Debug, Args)]
pub(crate) struct BatchArgs {
    /// The study file (TOML, see docs/batch.md).
    study: PathBuf,
    /// The results folder (default: STUDY-NAME.batch in the current folder).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Run one shard, K/N with K from 1 to N; or `auto`: from SLURM_ARRAY_TASK_ID and
    /// SLURM_ARRAY_TASK_COUNT (or the array's MIN/MAX), or Kubernetes' JOB_COMPLETION_INDEX
    /// (0-based) with --shard-count.
    #[arg(long, value_name = "K/N|auto")]
    shard: Option<String>,
    /// The number of shards for --shard auto when the environment does not give it.
    #[arg(long, value_name = "N")]
    shard_count: Option<usize>,
    /// Continue a batch in --out: skip the cases already in its cases.jsonl.
    #[arg(long)]
    resume: bool,
    /// Worker threads for each case (results do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
    /// Print the run's summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct BatchSummary {
    study: String,
    name: String,
    shard: Option<String>,
    cases: usize,
    done_before: usize,
    finished: usize,
    failed: usize,
    out: PathBuf,
    elapsed_s: f64,
}

/// The folder's files.
struct Folder {
    dir: PathBuf,
}

impl Folder {
    fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Opens `name` for appending: a regular file or a new one, never anything else.
    fn append(&self, name: &str) -> CliResult<File> {
        let path = self.path(name);
        if let Ok(m) = fs::symlink_metadata(&path) {
            if !m.file_type().is_file() {
                return Err(CliError::input(format!(
                    "{}: not a regular file; nothing written",
                    path.display()
                )));
            }
        }
        OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| CliError::failure(format!("{}: {e}", path.display())))
    }
}

/// Appends one line and makes it durable before the next case starts.
fn append_line(file: &mut File, line: &str, what: &Path) -> CliResult<()> {
    file.write_all(line.as_bytes())
        .and_then(|()| file.write_all(b"\n"))
        .and_then(|()| file.sync_data())
        .map_err(|e| CliError::failure(format!("{}: {e}", what.display())))
}

/// The rows of the `cases.jsonl` at `path` (none when it does not exist), checked against
/// the study: `(rows, bytes of whole lines)`.
pub(crate) fn read_rows(path: &Path, record: &StudyRecord) -> CliResult<(Vec<CaseResult>, usize)> {
    let text = match fs::read(path) {
        Ok(b) => String::from_utf8(b)
            .map_err(|_| CliError::input(format!("{}: not UTF-8 text", path.display())))?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((Vec::new(), 0)),
        Err(e) => return Err(CliError::input(format!("{}: {e}", path.display()))),
    };
    Ok(record::parse_rows(
        &text,
        record,
        &path.display().to_string(),
    )?)
}

/// A shard in words: `shard 3 of 16`, or `the whole study`.
fn describe(shard: Option<Shard>) -> String {
    shard.map_or_else(
        || "the whole study".to_string(),
        |s| format!("shard {}/{}", s.k, s.n),
    )
}

/// Continues the batch in `folder` (it holds `study.json`): the same study, the folder's shard
/// (`--shard auto` takes it from the folder; an explicit one must agree), its rows checked, a
/// torn last row dropped and the CSV rebuilt; returns the shard and the cases done.
fn continue_batch(
    args: &BatchArgs,
    folder: &Folder,
    study: &Study,
    requested: Option<Shard>,
    keys: &Columns,
) -> CliResult<(Option<Shard>, BTreeSet<String>)> {
    let dir = &folder.dir;
    let study_json = folder.path("study.json");
    let text = crate::files::read_text(&study_json)?;
    let old: StudyRecord = serde_json::from_str(&text).map_err(|e| {
        CliError::input(format!(
            "{}: not a batch record ({e})",
            study_json.display()
        ))
    })?;
    if !args.resume {
        return Err(CliError::input(format!(
            "--out {}: holds a batch (study {}, {}); --resume continues it, or choose another folder",
            dir.display(),
            old.study,
            describe(old.shard)
        )));
    }
    if old.study != study.hash || old.case_ids.len() != study.cases.len() {
        return Err(CliError::input(format!(
            "--resume: {} is study {}, this run is study {}",
            dir.display(),
            old.study,
            study.hash
        )));
    }
    let auto = args.shard.as_deref() == Some("auto");
    if auto && old.shard != requested {
        eprintln!(
            "note: {} holds {}: continuing as it (the environment says {})",
            dir.display(),
            describe(old.shard),
            describe(requested)
        );
    } else if old.shard != requested {
        return Err(CliError::input(format!(
            "--shard: {} holds {} of study {}, this run asks for {}; give --shard {} (or --shard auto) to continue it",
            dir.display(),
            describe(old.shard),
            old.study,
            describe(requested),
            old.shard.map_or_else(|| "none".to_string(), |s| format!("{}/{}", s.k, s.n))
        )));
    }
    let record = StudyRecord::of(study, old.shard);
    let cases = folder.path("cases.jsonl");
    let (rows, whole) = read_rows(&cases, &record)?;
    let mut seen = BTreeSet::new();
    if let Some(twice) = rows.iter().find(|r| !seen.insert(r.case_id.as_str())) {
        return Err(CliError::input(format!(
            "--resume: {} holds case {} (index {}) twice: two runs wrote this folder at once; keep one of each case (or start a new folder)",
            cases.display(),
            twice.case_id,
            twice.index
        )));
    }
    // Drop a torn last row, rebuild the CSV from the rows: both files agree again.
    let len = fs::metadata(&cases).map(|m| m.len()).unwrap_or(0);
    if len as usize > whole {
        OpenOptions::new()
            .write(true)
            .open(&cases)
            .and_then(|f| f.set_len(whole as u64))
            .map_err(|e| CliError::failure(format!("{}: {e}", cases.display())))?;
    }
    let keys = keys.widened(&rows);
    crate::files::write_atomic(&folder.path("cases.csv"), keys.text(&rows).as_bytes())?;
    // Failed cases are run again: their old errors go.
    crate::files::write_atomic(&folder.path("errors.jsonl"), b"")?;
    Ok((old.shard, rows.into_iter().map(|r| r.case_id).collect()))
}

/// Runs `batch`.
pub(crate) fn run(args: &BatchArgs) -> CliResult<()> {
    let start = std::time::Instant::now();
    let study = Study::from_file(&args.study)?;
    if study.cases.is_empty() {
        return Err(CliError::input(format!(
            "{}: the study has no case",
            args.study.display()
        )));
    }
    let requested =
        optimiser::study::shard::requested(args.shard.as_deref(), args.shard_count, |name| {
            std::env::var(name).ok()
        })
        .map_err(as_flag)?;
    let pool = crate::threads::pool(args.threads)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.batch", study.name)));
    let folder = Folder { dir: dir.clone() };
    let keys = Columns::of_study(&study)?;
    let study_json = folder.path("study.json");
    match fs::symlink_metadata(&dir) {
        Ok(m) if !m.is_dir() => {
            return Err(CliError::input(format!(
                "--out {}: not a folder",
                dir.display()
            )))
        }
        Ok(_) => {}
        Err(_) if args.resume => {
            return Err(CliError::input(format!(
                "--resume: {} holds no batch to continue",
                dir.display()
            )))
        }
        Err(_) => fs::create_dir_all(&dir)
            .map_err(|e| CliError::failure(format!("--out {}: {e}", dir.display())))?,
    }
    // Held until the run ends: a second batch on this folder is refused at once.
    let _held = crate::folder_lock::lock(&dir, Hold::Exclusive, "--out")?;
    let (shard, done) = if study_json.exists() {
        continue_batch(args, &folder, &study, requested, &keys)?
    } else {
        if args.resume {
            return Err(CliError::input(format!(
                "--resume: {} holds no batch to continue",
                dir.display()
            )));
        }
        let empty = fs::read_dir(&dir)
            .map(|mut d| d.next().is_none())
            .unwrap_or(false);
        if !empty {
            return Err(CliError::input(format!(
                "--out {}: a folder with other files; a batch needs an empty or new folder",
                dir.display()
            )));
        }
        let record = StudyRecord::of(&study, requested);
        let json = crate::output::to_json(&record, "study.json")?;
        crate::files::write_atomic(&study_json, json.as_bytes())?;
        crate::files::write_atomic(
            &folder.path("cases.csv"),
            format!("{}\n", keys.header()).as_bytes(),
        )?;
        crate::files::write_atomic(&folder.path("errors.jsonl"), b"")?;
        (requested, BTreeSet::new())
    };
    let todo: Vec<&optimiser::study::Case> = study
        .cases
        .iter()
        .filter(|c| shard.is_none_or(|s| s.holds(c.index)) && !done.contains(&c.id))
        .collect();
    let mut jsonl = folder.append("cases.jsonl")?;
    let mut csv = folder.append("cases.csv")?;
    let mut errors = folder.append("errors.jsonl")?;
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(todo.len() as u64);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} cases, {elapsed} (ETA {eta})")
                .expect("valid template"),
        );
        b
    } else {
        ProgressBar::hidden()
    };
    let (mut finished, mut failed) = (0usize, 0usize);
    for case in &todo {
        match pool.install(|| run_case(&study, case)) {
            Ok(row) => {
                let line = serde_json::to_string(&row)
                    .map_err(|e| CliError::failure(format!("case {}: {e}", case.id)))?;
                viewer::finite::check(&row).map_err(|p| {
                    CliError::failure(format!("case {}: a non-finite number at {p}", case.id))
                })?;
                append_line(&mut jsonl, &line, &folder.path("cases.jsonl"))?;
                append_line(&mut csv, &keys.row(&row), &folder.path("cases.csv"))?;
                finished += 1;
            }
            Err(e) => {
                let line = serde_json::to_string(&CaseError {
                    study: study.hash.clone(),
                    case_id: case.id.clone(),
                    index: case.index,
                    error: e.to_string(),
                })
                .map_err(|e| CliError::failure(e.to_string()))?;
                append_line(&mut errors, &line, &folder.path("errors.jsonl"))?;
                failed += 1;
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let summary = BatchSummary {
        study: study.hash.clone(),
        name: study.name.clone(),
        shard: shard.map(|s| format!("{}/{}", s.k, s.n)),
        cases: study
            .cases
            .iter()
            .filter(|c| shard.is_none_or(|s| s.holds(c.index)))
            .count(),
        done_before: done.len(),
        finished,
        failed,
        out: dir.clone(),
        elapsed_s: start.elapsed().as_secs_f64(),
    };
    if args.json {
        crate::output::print_json(&summary)?;
    } else {
        println!(
            "study {} ({}){}: {} cases, {} done before, {} finished, {} failed, {:.1} s; results in {}",
            summary.name,
            summary.study,
            summary
                .shard
                .as_ref()
                .map_or(String::new(), |s| format!(", shard {s}")),
            summary.cases,
            summary.done_before,
            summary.finished,
            summary.failed,
            summary.elapsed_s,
            dir.display()
        );
    }
    if failed > 0 {
        return Err(CliError::failure(format!(
            "{failed} case(s) failed; see {}",
            folder.path("errors.jsonl").display()
        )));
    }
    Ok(())
}
