//! Shards of one study joined into one folder's contents: every case exactly once, rows in
//! case order, failures kept.

use super::record::{CaseError, StudyRecord};
use super::table::Columns;
use super::CaseResult;
use crate::{Error, Result};
use std::collections::BTreeMap;

/// One shard folder's contents, read by the caller.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardContents {
    /// The folder's name, for messages.
    pub origin: String,
    /// Its `study.json`.
    pub record: StudyRecord,
    /// Its `cases.jsonl` rows.
    pub rows: Vec<CaseResult>,
    /// Its `errors.jsonl` rows.
    pub errors: Vec<CaseError>,
}

/// The merged folder's contents.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// `study.json` (no shard).
    pub record: StudyRecord,
    /// Every finished case, in case order.
    pub rows: Vec<CaseResult>,
    /// Every failed case, in case order.
    pub errors: Vec<CaseError>,
    /// The CSV columns of the rows.
    pub columns: Columns,
}

/// Joins `shards` of one study.
///
/// # Errors
/// [`Error::InvalidInput`] for no shard, shards of different studies or of splits into
/// different numbers of shards, or a case that no shard holds or that two hold (every one
/// listed; nothing is to be written then).
pub fn merge(shards: Vec<ShardContents>) -> Result<Merged> {
    let bad = |reason: String| Error::InvalidInput {
        field: "merge".into(),
        reason,
    };
    let Some(first) = shards.first() else {
        return Err(bad("no folder to merge".into()));
    };
    let (record, first_origin) = (first.record.clone(), first.origin.clone());
    let mut rows: BTreeMap<String, (CaseResult, String)> = BTreeMap::new();
    let mut failures: BTreeMap<String, CaseError> = BTreeMap::new();
    let mut duplicates = Vec::new();
    let shard_count = |r: &StudyRecord| r.shard.map_or(1, |s| s.n);
    for s in shards {
        if s.record.study != record.study || s.record.case_ids != record.case_ids {
            return Err(Error::InvalidInput {
                field: format!("{}/study.json", s.origin),
                reason: format!(
                    "study {} differs from {first_origin}'s study {}; only shards of one study merge",
                    s.record.study, record.study
                ),
            });
        }
        if shard_count(&s.record) != shard_count(&record) {
            let of = |r: &StudyRecord| {
                r.shard.map_or_else(
                    || "the whole study".to_string(),
                    |s| format!("shard {}/{}", s.k, s.n),
                )
            };
            return Err(Error::InvalidInput {
                field: format!("{}/study.json", s.origin),
                reason: format!(
                    "{} of a split into {}, but {first_origin} is {} of a split into {}; only shards of one split merge",
                    of(&s.record),
                    shard_count(&s.record),
                    of(&record),
                    shard_count(&record)
                ),
            });
        }
        for row in s.rows {
            if let Some((_, other)) = rows.get(&row.case_id) {
                duplicates.push(format!("{} (in {other} and {})", row.case_id, s.origin));
                continue;
            }
            rows.insert(row.case_id.clone(), (row, s.origin.clone()));
        }
        for e in s.errors {
            if rows.contains_key(&e.case_id) || failures.contains_key(&e.case_id) {
                duplicates.push(format!("{} (failed in {})", e.case_id, s.origin));
                continue;
            }
            failures.insert(e.case_id.clone(), e);
        }
    }
    let missing: Vec<String> = record
        .case_ids
        .iter()
        .enumerate()
        .filter(|(_, id)| !rows.contains_key(*id) && !failures.contains_key(*id))
        .map(|(i, id)| format!("{id} (case {i})"))
        .collect();
    if !duplicates.is_empty() || !missing.is_empty() {
        let mut msg = Vec::new();
        if !missing.is_empty() {
            msg.push(format!(
                "{} case(s) missing: {}",
                missing.len(),
                missing.join(", ")
            ));
        }
        if !duplicates.is_empty() {
            msg.push(format!(
                "{} case(s) twice: {}",
                duplicates.len(),
                duplicates.join(", ")
            ));
        }
        return Err(bad(format!("{}; nothing written", msg.join("; "))));
    }
    let mut ordered: Vec<CaseResult> = rows.into_values().map(|(r, _)| r).collect();
    ordered.sort_by_key(|r| r.index);
    let mut errors: Vec<CaseError> = failures.into_values().collect();
    errors.sort_by_key(|e| e.index);
    Ok(Merged {
        columns: Columns::default().widened(&ordered),
        record: StudyRecord {
            shard: None,
            ..record
        },
        rows: ordered,
        errors,
    })
}
