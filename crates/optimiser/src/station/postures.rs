//! Arm postures from a CSV file: `label,q1,…,q7` in degrees, one row per cloud point.
//!
//! Lines starting with `#` are comments; a header line starting with `label` is skipped.
//! Rows may come in any order; every cloud label must appear exactly once.

use super::cloud::LABELS;
use crate::{Error, Result};
use kinematics::Chain;
use std::path::Path;

/// The thesis's Table 12 (`data/thesis/table12.csv`): the patient's postures for the 18 cloud
/// points at h = 1.70 m, rounded to 1°, each row under the cloud point it reaches (see the
/// file's header and docs/models.md §5).
pub const THESIS_TABLE_12: &str = include_str!("../../data/thesis/table12.csv");

/// Reads postures (radians) from CSV text; `origin` names the file in errors.
///
/// # Returns
/// `(label, q)` pairs, or an error naming the file, the line and the reason: wrong column
/// count, a value that is not a finite number, an unknown or repeated label, a missing label,
/// or an angle outside the arm's limits (the joint is named).
pub fn parse_csv(text: &str, origin: &str, arm: &Chain) -> Result<Vec<(String, Vec<f64>)>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let bad = |line: usize, reason: String| Error::InvalidInput {
        field: format!("{origin}:{line}"),
        reason,
    };
    let n = arm.dof();
    let mut out: Vec<(String, Vec<f64>)> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let l = raw.trim();
        if l.is_empty() || l.starts_with('#') || l.to_ascii_lowercase().starts_with("label") {
            continue;
        }
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        if cells.len() != n + 1 {
            return Err(bad(
                line,
                format!(
                    "expected {} columns (label and {n} angles), got {}",
                    n + 1,
                    cells.len()
                ),
            ));
        }
        let label = cells[0].replace('′', "'");
        if !LABELS.contains(&label.as_str()) {
            return Err(bad(
                line,
                format!("unknown cloud label '{}' (expected A…I, A'…I')", cells[0]),
            ));
        }
        if out.iter().any(|(l, _)| *l == label) {
            return Err(bad(line, format!("label {label} appears twice")));
        }
        let mut q = Vec::with_capacity(n);
        for (k, c) in cells[1..].iter().enumerate() {
            let v: f64 = c
                .parse()
                .map_err(|_| bad(line, format!("q{} = '{c}' is not a number", k + 1)))?;
            if !v.is_finite() {
                return Err(bad(line, format!("q{} = '{c}' is not finite", k + 1)));
            }
            let r = v.to_radians();
            let j = &arm.joints()[k];
            if !j.within_limits(r, 1e-9) {
                let lim = j.limits.expect("outside implies limited");
                return Err(bad(
                    line,
                    format!(
                        "q{} ({}) = {v}° is outside the arm's limits [{}°, {}°]",
                        k + 1,
                        j.name,
                        lim.lower.to_degrees().round(),
                        lim.upper.to_degrees().round()
                    ),
                ));
            }
            q.push(r);
        }
        out.push((label, q));
    }
    if let Some(missing) = LABELS.iter().find(|l| !out.iter().any(|(x, _)| x == *l)) {
        return Err(Error::InvalidInput {
            field: origin.to_string(),
            reason: format!(
                "no row for cloud point {missing} (18 rows, A…I and A'…I', are needed)"
            ),
        });
    }
    Ok(out)
}

/// Reads postures from a CSV file (see [`parse_csv`]).
pub fn read_csv(path: impl AsRef<Path>, arm: &Chain) -> Result<Vec<(String, Vec<f64>)>> {
    let path = path.as_ref();
    let text = kinematics::input::read_text(path, kinematics::input::MAX_TEXT_BYTES)?;
    parse_csv(&text, &path.display().to_string(), arm)
}
