//! What a batch folder holds, as data: `study.json` (the study's record), the rows of
//! `cases.jsonl` and of `errors.jsonl`, read back and checked against the study.

use super::{CaseResult, Shard, Study};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// `study.json` of a batch folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyRecord {
    /// The study's name.
    pub name: String,
    /// The study's hash.
    pub study: String,
    /// Every case of the study, in order (not only the shard's).
    pub case_ids: Vec<String>,
    /// The shard this folder runs (`None`: the whole study, or a merged folder).
    pub shard: Option<Shard>,
}

impl StudyRecord {
    /// The record of a folder running `shard` of `study` (`None`: all of it).
    pub fn of(study: &Study, shard: Option<Shard>) -> Self {
        Self {
            name: study.name.clone(),
            study: study.hash.clone(),
            case_ids: study.cases.iter().map(|c| c.id.clone()).collect(),
            shard,
        }
    }
}

/// One line of `errors.jsonl`: a case that failed and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseError {
    /// The study's hash.
    pub study: String,
    /// The case's id.
    pub case_id: String,
    /// Its index in the study.
    pub index: usize,
    /// The error's message.
    pub error: String,
}

/// The rows of a `cases.jsonl`'s text, checked against `record`: `(rows, bytes of whole
/// lines)`. A last line without its newline (a row a kill interrupted) is left out; `origin`
/// names the file in errors.
///
/// # Errors
/// [`Error::InvalidInput`] naming the file and line of a row that does not parse, belongs to
/// another study or names a case the study does not have.
pub fn parse_rows(
    text: &str,
    record: &StudyRecord,
    origin: &str,
) -> Result<(Vec<CaseResult>, usize)> {
    let whole = text.rfind('\n').map_or(0, |i| i + 1);
    let ids: BTreeSet<&str> = record.case_ids.iter().map(String::as_str).collect();
    let mut rows = Vec::new();
    for (n, line) in text[..whole].lines().enumerate() {
        let at = |reason: String| Error::InvalidInput {
            field: format!("{origin}: line {}", n + 1),
            reason,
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

/// The rows of an `errors.jsonl`'s text (blank lines skipped); `origin` names the file.
///
/// # Errors
/// [`Error::InvalidInput`] naming the file and line of a row that does not parse.
pub fn parse_errors(text: &str, origin: &str) -> Result<Vec<CaseError>> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(n, line)| {
            serde_json::from_str(line).map_err(|e| Error::InvalidInput {
                field: format!("{origin}: line {}", n + 1),
                reason: format!("not an error row ({e})"),
            })
        })
        .collect()
}
