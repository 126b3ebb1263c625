//! The published figures of the clinical study (Sensors 2023 §3: Tables 2–4 and the text), and
//! a simulated cohort's comparison with them, cell by cell.
//!
//! # Examples
//! ```
//! use exercise::published::{cells, statements};
//! use exercise::{cohort, log::LogOptions, subject::SubjectGroup, ExerciseConfig, Mode};
//!
//! let group = SubjectGroup::control();
//! let cfg = group.protocol(&ExerciseConfig::default());
//! let modes = [Mode::Easy, Mode::Medium, Mode::Hard];
//! let summary = cohort::run(4, &group, &modes, &cfg, 1, None, &LogOptions::default())
//!     .unwrap()
//!     .modes;
//! for cell in cells("control", &summary) {
//!     println!("Table {} {} {}: {:?} vs {:?}", cell.table, cell.mode.as_str(),
//!         cell.quantity.as_str(), cell.simulated, cell.published);
//! }
//! assert!(!statements("control", &summary).is_empty());
//! ```

use crate::report::ModeSummary;
use crate::Mode;
use serde::Serialize;

/// `(mean, std)`.
pub type MeanStd = (f64, f64);

/// Published figures of one mode: trajectory error (Table 2) and the `[mean, min, max]`
/// longitudinal force (Table 3 for patients, Table 4 for controls), each `(mean, std)` across
/// subjects.
pub type Published = (MeanStd, [MeanStd; 3]);

/// The published figures for a subject group (`patient`, `control`) and mode; `None` for
/// another group.
pub fn published(group: &str, mode: Mode) -> Option<Published> {
    let i = mode.index();
    match group {
        "patient" => Some((
            [(0.016, 0.010), (0.012, 0.004), (0.012, 0.004)][i],
            [
                [(7.68, 7.33), (-8.83, 8.49), (22.01, 8.18)],
                [(4.82, 9.56), (-11.38, 7.78), (20.18, 11.26)],
                [(7.08, 9.42), (-13.45, 5.73), (24.88, 12.49)],
            ][i],
        )),
        "control" => Some((
            [(0.008, 0.004), (0.007, 0.001), (0.008, 0.002)][i],
            [
                [(5.19, 4.17), (-5.46, 5.63), (16.50, 9.31)],
                [(5.45, 4.80), (-6.46, 4.75), (16.46, 10.59)],
                [(8.46, 6.43), (-9.51, 5.54), (22.75, 17.62)],
            ][i],
        )),
        _ => None,
    }
}

/// The setup phase's maximum force (N, mean (std) over the group): patients 43.45 (21.98),
/// controls 50.2 (33).
pub fn setup_force(group: &str) -> Option<MeanStd> {
    match group {
        "patient" => Some((43.45, 21.98)),
        "control" => Some((50.2, 33.0)),
        _ => None,
    }
}

/// The three EASY repetitions' durations (s) of the one subject of each group that the paper
/// shows (its Figure 7): a patient 26.82, 5.4, 6.04 s; a control 8.35, 4.13, 3.99 s. One
/// subject each, so they show the shape (a long first trial), not a group mean.
pub fn example_repetition_times(group: &str) -> Option<[f64; 3]> {
    match group {
        "patient" => Some([26.82, 5.4, 6.04]),
        "control" => Some([8.35, 4.13, 3.99]),
        _ => None,
    }
}

/// "The average value of absolute force required for the user to perform the exercise … is
/// ∼6 N" (EASY mode, both groups).
pub const EASY_ABSOLUTE_FORCE_N: f64 = 6.0;

/// A quantity of Tables 2–4.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "snake_case")]
pub enum Quantity {
    /// Mean distance of the tip from the line (m), Table 2.
    TrajectoryError,
    /// Mean longitudinal force (N).
    ForceMean,
    /// Minimum longitudinal force (N).
    ForceMin,
    /// Maximum longitudinal force (N).
    ForceMax,
}

impl Quantity {
    /// Name for output.
    pub fn as_str(self) -> &'static str {
        self.into()
    }
}

/// One table cell: simulated beside published.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cell {
    /// Table number (2, 3 or 4).
    pub table: u8,
    /// Mode.
    pub mode: Mode,
    /// Quantity.
    pub quantity: Quantity,
    /// Simulated mean and between-subject std.
    pub simulated: MeanStd,
    /// Published mean and between-subject std.
    pub published: MeanStd,
}

impl Cell {
    /// `|simulated mean − published mean| / published std`: within one published std when ≤ 1.
    pub fn mean_in_sds(&self) -> f64 {
        (self.simulated.0 - self.published.0).abs() / self.published.1
    }

    /// Simulated std over published std (within a factor 2 when in [0.5, 2]).
    pub fn sd_ratio(&self) -> f64 {
        self.simulated.1 / self.published.1
    }

    /// The simulated mean lies within one published std of the published mean.
    pub fn mean_within_one_sd(&self) -> bool {
        self.mean_in_sds() <= 1.0
    }

    /// The simulated std is within a factor 2 of the published one.
    pub fn sd_within_factor_two(&self) -> bool {
        (0.5..=2.0).contains(&self.sd_ratio())
    }
}

/// Every Table 2–4 cell of `group` for the modes in `summary`.
pub fn cells(group: &str, summary: &[ModeSummary]) -> Vec<Cell> {
    let force_table = if group == "patient" { 3 } else { 4 };
    let mut out = Vec::new();
    for s in summary {
        let Some((error, forces)) = published(group, s.mode) else {
            continue;
        };
        out.push(Cell {
            table: 2,
            mode: s.mode,
            quantity: Quantity::TrajectoryError,
            simulated: s.error_m,
            published: error,
        });
        for (quantity, simulated, published) in [
            (Quantity::ForceMean, s.force_mean_n, forces[0]),
            (Quantity::ForceMin, s.force_min_n, forces[1]),
            (Quantity::ForceMax, s.force_max_n, forces[2]),
        ] {
            out.push(Cell {
                table: force_table,
                mode: s.mode,
                quantity,
                simulated,
                published,
            });
        }
    }
    out
}

/// One of the paper's qualitative statements, and whether the simulated cohort bears it out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Statement {
    /// The statement.
    pub text: &'static str,
    /// Whether it holds in the simulation.
    pub holds: bool,
}

/// The paper's statements about `group` that `summary` (all three modes) can check: the
/// largest trajectory error in EASY (patients), the patients' lowest mean force in MEDIUM, the
/// controls' mean force rising with difficulty, the highest maxima in HARD, and negative
/// minima (braking). Empty when a mode is missing.
pub fn statements(group: &str, summary: &[ModeSummary]) -> Vec<Statement> {
    let of = |m: Mode| summary.iter().find(|s| s.mode == m);
    let (Some(e), Some(m), Some(h)) = (of(Mode::Easy), of(Mode::Medium), of(Mode::Hard)) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    if group == "patient" {
        out.push(Statement {
            text: "patients: the largest mean trajectory error is in EASY",
            holds: e.error_m.0 > m.error_m.0 && e.error_m.0 > h.error_m.0,
        });
        out.push(Statement {
            text: "patients: the lowest mean force is in MEDIUM",
            holds: m.force_mean_n.0 < e.force_mean_n.0 && m.force_mean_n.0 < h.force_mean_n.0,
        });
    } else {
        out.push(Statement {
            text: "controls: the mean force rises with difficulty",
            holds: e.force_mean_n.0 < m.force_mean_n.0 && m.force_mean_n.0 < h.force_mean_n.0,
        });
    }
    out.push(Statement {
        text: "the highest maxima are in HARD",
        holds: h.force_max_n.0 > e.force_max_n.0 && h.force_max_n.0 > m.force_max_n.0,
    });
    out.push(Statement {
        text: "the minima are negative in every mode (the subject brakes)",
        holds: [e, m, h].iter().all(|s| s.force_min_n.0 < 0.0),
    });
    out
}
