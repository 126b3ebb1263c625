//! Small formatting helpers shared by the commands.

use kinematics::nalgebra::{Dim, Matrix, RawStorage};

/// A matrix as a list of rows (for JSON).
pub fn matrix_rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    m: &Matrix<f64, R, C, S>,
) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect())
        .collect()
}

/// Prints rows of numbers, aligned, with `decimals` decimals.
pub fn print_matrix(rows: &[Vec<f64>], decimals: usize) {
    for row in rows {
        let cells: Vec<String> = row
            .iter()
            .map(|v| format!("{:>w$.d$}", clean(*v), w = decimals + 4, d = decimals))
            .collect();
        println!("  [{}]", cells.join(" "));
    }
}

/// Joins numbers with commas at `decimals` decimals.
pub fn join(values: &[f64], decimals: usize) -> String {
    values
        .iter()
        .map(|v| format!("{:.d$}", clean(*v), d = decimals))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Turns −0.0 into 0.0 for display.
fn clean(v: f64) -> f64 {
    if v == 0.0 {
        0.0
    } else {
        v
    }
}

/// Prints `value` as pretty JSON on stdout (every command's `--json`).
pub fn print_json<T: serde::Serialize>(value: &T) {
    println!(
        "{}",
        serde_json::to_string_pretty(value).expect("output types serialise")
    );
}
