//! `rehab-layout merge`: a study's shard folders joined into one, every case exactly once
//! (`optimiser::study::merge`; docs/cluster.md).

use crate::commands::batch::read_rows;
use crate::error::{CliError, CliResult};
use crate::folder_lock::Hold;
use clap::Args;
use optimiser::study::merge::ShardContents;
use optimiser::study::record::{self, StudyRecord};
use std::path::PathBuf;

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
pub(crate) fn run(args: &MergeArgs) -> CliResult<()> {
    crate::files::check_output_dir(&args.out)?;
    let mut shards = Vec::new();
    // Each folder held (shared) while it is read: a batch still writing one refuses the merge.
    let mut held = Vec::new();
    for dir in &args.dirs {
        if dir.is_dir() {
            held.push(crate::folder_lock::lock(dir, Hold::Shared, "merge")?);
        }
        let path = dir.join("study.json");
        let text = crate::files::read_text(&path)?;
        let record: StudyRecord = serde_json::from_str(&text).map_err(|e| {
            CliError::input(format!("{}: not a batch record ({e})", path.display()))
        })?;
        let (rows, _) = read_rows(&dir.join("cases.jsonl"), &record)?;
        let errors_path = dir.join("errors.jsonl");
        let errors = if errors_path.exists() {
            let text = crate::files::read_text(&errors_path)?;
            record::parse_errors(&text, &errors_path.display().to_string())?
        } else {
            Vec::new()
        };
        shards.push(ShardContents {
            origin: dir.display().to_string(),
            record,
            rows,
            errors,
        });
    }
    let merged = optimiser::study::merge::merge(shards)?;
    let mut jsonl = String::new();
    for r in &merged.rows {
        jsonl.push_str(&crate::output::to_json_line(r, "cases.jsonl")?);
        jsonl.push('\n');
    }
    let mut errors = String::new();
    for e in &merged.errors {
        errors.push_str(&crate::output::to_json_line(e, "errors.jsonl")?);
        errors.push('\n');
    }
    let mut out = crate::files::OutputDir::create(&args.out)?;
    out.write(
        "study.json",
        crate::output::to_json(&merged.record, "study.json")?.as_bytes(),
    )?;
    out.write("cases.jsonl", jsonl.as_bytes())?;
    out.write("cases.csv", merged.columns.text(&merged.rows).as_bytes())?;
    out.write("errors.jsonl", errors.as_bytes())?;
    out.publish()?;
    println!(
        "merged {} folder(s): {} cases, {} failed; wrote {}",
        args.dirs.len(),
        merged.rows.len(),
        merged.errors.len(),
        args.out.display()
    );
    Ok(())
}
