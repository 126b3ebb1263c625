//! `rehab-layout batch` and `merge`: studies of many cases, streamed to files that a killed run
//! keeps, split into shards for a cluster and joined again (docs/batch.md, docs/cluster.md).
//!
//! A batch folder holds `study.json` (the study's name, hash, every case's id, the shard),
//! `cases.jsonl` (one finished case per line, the source of truth), `cases.csv` (the same rows
//! flattened) and `errors.jsonl` (one failed case per line). Rows are appended and flushed as
//! cases finish; `--resume` re-reads `cases.jsonl`, drops a torn last line (a row the kill
//! interrupted), rebuilds `cases.csv` from it and runs the cases not yet there.

use crate::error::{CliError, CliResult};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use optimiser::study::{run_case, CaseResult, Shard, Study};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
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

/// `study.json` of a batch folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct StudyRecord {
    name: String,
    study: String,
    /// Every case of the study, in order (not only the shard's).
    case_ids: Vec<String>,
    /// The shard this folder runs (`None`: the whole study, or a merged folder).
    shard: Option<Shard>,
}

/// One line of `errors.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct CaseError {
    study: String,
    case_id: String,
    index: usize,
    error: String,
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

/// The shard of `--shard`, `None` for the whole study.
fn shard_of(args: &BatchArgs) -> CliResult<Option<Shard>> {
    let Some(spec) = &args.shard else {
        if args.shard_count.is_some() {
            return Err(CliError::input("--shard-count: only with --shard auto"));
        }
        return Ok(None);
    };
    let env = |name: &str| -> CliResult<Option<usize>> {
        match std::env::var(name) {
            Err(_) => Ok(None),
            Ok(v) => v.trim().parse().map(Some).map_err(|_| {
                CliError::input(format!("--shard auto: {name}={v:?} is not a whole number"))
            }),
        }
    };
    let shard = if spec == "auto" {
        if let Some(id) = env("SLURM_ARRAY_TASK_ID")? {
            let (min, count) = match (
                env("SLURM_ARRAY_TASK_COUNT")?,
                env("SLURM_ARRAY_TASK_MIN")?,
                env("SLURM_ARRAY_TASK_MAX")?,
            ) {
                (_, Some(lo), Some(hi)) if hi >= lo => (lo, hi - lo + 1),
                (Some(n), _, _) => (env("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0), n),
                _ => return Err(CliError::input(
                    "--shard auto: SLURM_ARRAY_TASK_ID without SLURM_ARRAY_TASK_COUNT or MIN/MAX",
                )),
            };
            let k = id.checked_sub(min).map(|k| k + 1).ok_or_else(|| {
                CliError::input(format!(
                    "--shard auto: SLURM_ARRAY_TASK_ID {id} is below the array's first {min}"
                ))
            })?;
            Shard::new(k, args.shard_count.unwrap_or(count))
        } else if let Some(index) = env("JOB_COMPLETION_INDEX")? {
            let n = args.shard_count.ok_or_else(|| {
                CliError::input(
                    "--shard auto: JOB_COMPLETION_INDEX needs --shard-count (the Job's completions)",
                )
            })?;
            Shard::new(index + 1, n)
        } else {
            return Err(CliError::input(
                "--shard auto: neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX is set",
            ));
        }
    } else {
        if args.shard_count.is_some() {
            return Err(CliError::input("--shard-count: only with --shard auto"));
        }
        let (k, n) = spec
            .split_once('/')
            .and_then(|(k, n)| Some((k.trim().parse().ok()?, n.trim().parse().ok()?)))
            .ok_or_else(|| CliError::input(format!("--shard: {spec:?} is not K/N or auto")))?;
        Shard::new(k, n)
    };
    shard
        .map(Some)
        .map_err(|e| CliError::input(format!("--{e}")))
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

/// The rows of a `cases.jsonl`, checked against the study: `(rows, bytes of whole lines)`.
/// A last line without its newline (a row a kill interrupted) is left out.
fn read_rows(path: &Path, record: &StudyRecord) -> CliResult<(Vec<CaseResult>, usize)> {
    let text = match fs::read(path) {
        Ok(b) => String::from_utf8(b)
            .map_err(|_| CliError::input(format!("{}: not UTF-8 text", path.display())))?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((Vec::new(), 0)),
        Err(e) => return Err(CliError::input(format!("{}: {e}", path.display()))),
    };
    let whole = text.rfind('\n').map_or(0, |i| i + 1);
    let ids: BTreeSet<&str> = record.case_ids.iter().map(String::as_str).collect();
    let mut rows = Vec::new();
    for (n, line) in text[..whole].lines().enumerate() {
        let at = |reason: String| {
            CliError::input(format!("{}: line {}: {reason}", path.display(), n + 1))
        };
        let row: CaseResult =
            serde_json::from_str(line).map_err(|e| at(format!("not a case row ({e})")))?;
        if row.study != record.study {
            return Err(at(format!(
                "a row of study {}, this folder's study is {}",
                row.study, record.study
            )));
        }
        if !ids.contains(row.case_id.as_str()) {
            return Err(at(format!("case {} is not in the study", row.case_id)));
        }
        rows.push(row);
    }
    Ok((rows, whole))
}

/// The CSV columns: the optima of planes × objectives `keys`, or the evaluations at `bases`
/// bases (a study that gives bases).
#[derive(Debug, Clone, PartialEq)]
struct Columns {
    keys: Vec<(String, String)>,
    bases: usize,
}

/// The CSV header for rows of planes × objectives `keys` and `bases` evaluated bases.
fn csv_header(cols: &Columns) -> String {
    let keys = &cols.keys;
    let mut h = String::from(
        "case_id,index,scenario,robot,side,height,arm_lengths,ik_policy,human_ik,clearance_m",
    );
    for (plane, objective) in keys {
        let p = format!("{plane}_{objective}");
        for col in [
            "x",
            "y",
            "z",
            "iav",
            "grid_iav",
            "feasible_poses",
            "min_clearance_m",
        ] {
            h.push_str(&format!(",{}_{col}", csv_field(&p)));
        }
    }
    for k in 0..cols.bases {
        for col in [
            "x",
            "y",
            "z",
            "velocity",
            "force",
            "closed_poses",
            "feasible_poses",
            "min_clearance_m",
        ] {
            h.push_str(&format!(",base{k}_{col}"));
        }
    }
    h.push_str(",time_s");
    h
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One row of `cases.csv` (the columns of [`csv_header`]).
fn csv_row(r: &CaseResult, cols: &Columns) -> String {
    let keys = &cols.keys;
    let p = &r.params;
    let opt = |v: Option<String>| v.unwrap_or_default();
    let mut cells = vec![
        r.case_id.clone(),
        r.index.to_string(),
        csv_field(&opt(p.scenario.as_ref().map(|s| s.display().to_string()))),
        csv_field(&opt(p.robot.clone())),
        opt(p.side.map(|s| s.as_str().to_string())),
        opt(p.height.map(|h| h.to_string())),
        csv_field(&opt(p
            .arm_lengths
            .map(|l| format!("{} {} {}", l[0], l[1], l[2])))),
        opt(p.ik_policy.map(|k| k.as_str().to_string())),
        opt(p.human_ik.map(|m| m.as_str().to_string())),
        opt(p.clearance_m.map(|c| c.to_string())),
    ];
    for (plane, objective) in keys {
        match r
            .optima
            .iter()
            .find(|o| &o.plane == plane && &o.objective == objective)
        {
            Some(o) => {
                cells.extend(o.base.iter().map(|v| v.to_string()));
                cells.push(o.value.to_string());
                cells.push(o.grid_value.to_string());
                cells.push(opt(o.feasible_poses.map(|f| f.to_string())));
                cells.push(opt(o.min_clearance_m.map(|c| c.to_string())));
            }
            None => cells.extend(std::iter::repeat_n(String::new(), 7)),
        }
    }
    for k in 0..cols.bases {
        match r.evaluations.get(k) {
            Some(e) => {
                cells.extend(e.base.iter().map(|v| v.to_string()));
                cells.push(e.velocity.to_string());
                cells.push(e.force.to_string());
                cells.push(e.closed_poses.to_string());
                cells.push(opt(e.feasible_poses.map(|f| f.to_string())));
                cells.push(opt(e.min_clearance_m.map(|c| c.to_string())));
            }
            None => cells.extend(std::iter::repeat_n(String::new(), 8)),
        }
    }
    cells.push(r.time_s.to_string());
    cells.join(",")
}

/// `cols` widened to hold every row's planes × objectives and evaluations.
fn row_columns(rows: &[CaseResult], cols: &Columns) -> Columns {
    let mut out = cols.clone();
    for r in rows {
        for o in &r.optima {
            let k = (o.plane.clone(), o.objective.clone());
            if !out.keys.contains(&k) {
                out.keys.push(k);
            }
        }
        out.bases = out.bases.max(r.evaluations.len());
    }
    out
}

/// The study's columns: the first case's planes × objectives, or its bases.
fn study_columns(study: &Study) -> CliResult<Columns> {
    if let Some(b) = &study.bases {
        return Ok(Columns {
            keys: Vec::new(),
            bases: b.len(),
        });
    }
    let s = study
        .case_scenario(&study.cases[0])
        .map_err(|e| CliError::input(e.to_string()))?;
    Ok(Columns {
        keys: s
            .planes
            .iter()
            .flat_map(|p| {
                s.objectives
                    .iter()
                    .map(move |o| (p.name.clone(), o.kind.clone()))
            })
            .collect(),
        bases: 0,
    })
}

/// The whole `cases.csv` for `rows`.
fn csv_text(rows: &[CaseResult], cols: &Columns) -> String {
    let mut text = csv_header(cols);
    text.push('\n');
    for r in rows {
        text.push_str(&csv_row(r, cols));
        text.push('\n');
    }
    text
}

/// Runs `batch`.
pub(crate) fn run(args: &BatchArgs) -> CliResult<()> {
    let start = std::time::Instant::now();
    let study = Study::from_file(&args.study).map_err(|e| CliError::input(e.to_string()))?;
    if study.cases.is_empty() {
        return Err(CliError::input(format!(
            "{}: the study has no case",
            args.study.display()
        )));
    }
    let shard = shard_of(args)?;
    let pool = crate::threads::pool(args.threads)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("{}.batch", study.name)));
    let record = StudyRecord {
        name: study.name.clone(),
        study: study.hash.clone(),
        case_ids: study.cases.iter().map(|c| c.id.clone()).collect(),
        shard,
    };
    let folder = Folder { dir: dir.clone() };
    let keys = study_columns(&study)?;
    let study_json = folder.path("study.json");
    let mut done: BTreeSet<String> = BTreeSet::new();
    match fs::symlink_metadata(&dir) {
        Ok(m) if !m.is_dir() => {
            return Err(CliError::input(format!(
                "--out {}: not a folder",
                dir.display()
            )))
        }
        Ok(_) if study_json.exists() => {
            let text = crate::files::read_text(&study_json)?;
            let old: StudyRecord = serde_json::from_str(&text).map_err(|e| {
                CliError::input(format!(
                    "{}: not a batch record ({e})",
                    study_json.display()
                ))
            })?;
            if !args.resume {
                return Err(CliError::input(format!(
                    "--out {}: holds a batch (study {}); --resume continues it, or choose another folder",
                    dir.display(),
                    old.study
                )));
            }
            if old != record {
                return Err(CliError::input(format!(
                    "--resume: {} is study {} shard {:?}, this run is study {} shard {:?}",
                    dir.display(),
                    old.study,
                    old.shard,
                    record.study,
                    record.shard
                )));
            }
            let cases = folder.path("cases.jsonl");
            let (rows, whole) = read_rows(&cases, &record)?;
            // Drop a torn last row, rebuild the CSV from the rows: both files agree again.
            let len = fs::metadata(&cases).map(|m| m.len()).unwrap_or(0);
            if len as usize > whole {
                OpenOptions::new()
                    .write(true)
                    .open(&cases)
                    .and_then(|f| f.set_len(whole as u64))
                    .map_err(|e| CliError::failure(format!("{}: {e}", cases.display())))?;
            }
            let keys = row_columns(&rows, &keys);
            crate::files::write_atomic(
                &folder.path("cases.csv"),
                csv_text(&rows, &keys).as_bytes(),
            )?;
            // Failed cases are run again: their old errors go.
            crate::files::write_atomic(&folder.path("errors.jsonl"), b"")?;
            done = rows.into_iter().map(|r| r.case_id).collect();
        }
        Ok(_)
            if fs::read_dir(&dir)
                .map(|mut d| d.next().is_some())
                .unwrap_or(true) =>
        {
            return Err(CliError::input(format!(
                "--out {}: a folder with other files; a batch needs an empty or new folder",
                dir.display()
            )))
        }
        _ => {
            if args.resume {
                return Err(CliError::input(format!(
                    "--resume: {} holds no batch to continue",
                    dir.display()
                )));
            }
            fs::create_dir_all(&dir)
                .map_err(|e| CliError::failure(format!("--out {}: {e}", dir.display())))?;
            let json = crate::output::to_json(&record, "study.json")?;
            crate::files::write_atomic(&study_json, json.as_bytes())?;
            crate::files::write_atomic(
                &folder.path("cases.csv"),
                format!("{}\n", csv_header(&keys)).as_bytes(),
            )?;
            crate::files::write_atomic(&folder.path("errors.jsonl"), b"")?;
        }
    }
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
                append_line(&mut csv, &csv_row(&row, &keys), &folder.path("cases.csv"))?;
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

/// Options of `merge`.
#[derive(Debug, Args)]
pub(crate) struct MergeArgs {
    /// Batch folders of the same study (its shards).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// The merged folder (written whole, atomically).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// Runs `merge`.
pub(crate) fn merge(args: &MergeArgs) -> CliResult<()> {
    crate::files::check_output_dir(&args.out)?;
    let mut record: Option<(StudyRecord, PathBuf)> = None;
    let mut rows: BTreeMap<String, (CaseResult, PathBuf)> = BTreeMap::new();
    let mut failures: BTreeMap<String, (CaseError, PathBuf)> = BTreeMap::new();
    let mut duplicates = Vec::new();
    for dir in &args.dirs {
        let path = dir.join("study.json");
        let text = crate::files::read_text(&path)?;
        let r: StudyRecord = serde_json::from_str(&text).map_err(|e| {
            CliError::input(format!("{}: not a batch record ({e})", path.display()))
        })?;
        match &record {
            Some((first, from)) if first.study != r.study || first.case_ids != r.case_ids => {
                return Err(CliError::input(format!(
                    "{}: study {} differs from {}'s study {}; only shards of one study merge",
                    path.display(),
                    r.study,
                    from.display(),
                    first.study
                )))
            }
            Some(_) => {}
            None => record = Some((r.clone(), dir.clone())),
        }
        let (found, _) = read_rows(&dir.join("cases.jsonl"), &r)?;
        for row in found {
            if let Some((_, other)) = rows.get(&row.case_id) {
                duplicates.push(format!(
                    "{} (in {} and {})",
                    row.case_id,
                    other.display(),
                    dir.display()
                ));
                continue;
            }
            rows.insert(row.case_id.clone(), (row, dir.clone()));
        }
        let errors_path = dir.join("errors.jsonl");
        if errors_path.exists() {
            let text = crate::files::read_text(&errors_path)?;
            for (n, line) in text
                .lines()
                .enumerate()
                .filter(|(_, l)| !l.trim().is_empty())
            {
                let e: CaseError = serde_json::from_str(line).map_err(|e| {
                    CliError::input(format!(
                        "{}: line {}: not an error row ({e})",
                        errors_path.display(),
                        n + 1
                    ))
                })?;
                if rows.contains_key(&e.case_id) || failures.contains_key(&e.case_id) {
                    duplicates.push(format!("{} (failed in {})", e.case_id, dir.display()));
                    continue;
                }
                failures.insert(e.case_id.clone(), (e, dir.clone()));
            }
        }
    }
    let (record, _) = record.expect("at least one folder (clap requires it)");
    let missing: Vec<String> = record
        .case_ids
        .iter()
        .enumerate()
        .filter(|(_, id)| !rows.contains_key(*id) && !failures.contains_key(*id))
        .map(|(i, id)| format!("{id} (case {i})"))
        .collect();
    if !duplicates.is_empty() || !missing.is_empty() {
        let mut msg = String::new();
        if !missing.is_empty() {
            msg.push_str(&format!(
                "{} case(s) missing: {}",
                missing.len(),
                missing.join(", ")
            ));
        }
        if !duplicates.is_empty() {
            if !msg.is_empty() {
                msg.push_str("; ");
            }
            msg.push_str(&format!(
                "{} case(s) twice: {}",
                duplicates.len(),
                duplicates.join(", ")
            ));
        }
        return Err(CliError::input(format!("merge: {msg}; nothing written")));
    }
    let mut ordered: Vec<CaseResult> = rows.into_values().map(|(r, _)| r).collect();
    ordered.sort_by_key(|r| r.index);
    let keys = row_columns(
        &ordered,
        &Columns {
            keys: Vec::new(),
            bases: 0,
        },
    );
    let mut jsonl = String::new();
    for r in &ordered {
        jsonl.push_str(&serde_json::to_string(r).map_err(|e| CliError::failure(e.to_string()))?);
        jsonl.push('\n');
    }
    let mut errs: Vec<CaseError> = failures.into_values().map(|(e, _)| e).collect();
    errs.sort_by_key(|e| e.index);
    let mut errors = String::new();
    for e in &errs {
        errors.push_str(&serde_json::to_string(e).map_err(|e| CliError::failure(e.to_string()))?);
        errors.push('\n');
    }
    let merged = StudyRecord {
        shard: None,
        ..record
    };
    let mut out = crate::files::OutputDir::create(&args.out)?;
    out.write(
        "study.json",
        crate::output::to_json(&merged, "study.json")?.as_bytes(),
    )?;
    out.write("cases.jsonl", jsonl.as_bytes())?;
    out.write("cases.csv", csv_text(&ordered, &keys).as_bytes())?;
    out.write("errors.jsonl", errors.as_bytes())?;
    out.publish()?;
    println!(
        "merged {} folder(s): {} cases, {} failed; wrote {}",
        args.dirs.len(),
        ordered.len(),
        errs.len(),
        args.out.display()
    );
    Ok(())
}
