//! Evenly spaced values `lo, lo + step, …` up to `hi` (Matlab's `lo:step:hi`), counted before
//! anything is allocated so that a tiny step is an error, not an exhausted memory.

use crate::{Error, Result};

/// The values `lo + i·step` (a value within 10⁻¹² of a multiple of 10⁻¹² taken as it), `i = 0 … n`
/// with `n = ⌊(hi − lo)/step + 10⁻⁹⌋`; `field` names
/// the range and `step_field` the step in errors.
///
/// # Errors
/// [`Error::InvalidInput`] when `lo`/`hi` are not finite or reversed, `step` is not a positive
/// finite number, or the axis would have more than `max_points` values.
///
/// # Examples
/// ```
/// use optimiser::numerics::steps::axis;
/// assert_eq!(axis(("x", "step"), 0.0, 0.3, 0.1, 100).unwrap().len(), 4);
/// assert!(axis(("x", "step"), 0.0, 1.0, 1e-300, 1_000_000).is_err());
/// assert!(axis(("x", "step"), 1.0, 0.0, 0.1, 100).is_err());
/// // Round numbers stay round: not −0.19999999999999996.
/// assert_eq!(axis(("x", "step"), -0.7, 0.4, 0.1, 100).unwrap()[5], -0.2);
/// ```
pub fn axis(
    fields: (&str, &str),
    lo: f64,
    hi: f64,
    step: f64,
    max_points: usize,
) -> Result<Vec<f64>> {
    let n = count(fields, lo, hi, step, max_points)?;
    Ok((0..n).map(|i| snapped(lo + i as f64 * step)).collect())
}

/// The number of values [`axis`] would return, with the same checks.
pub fn count(
    (field, step_field): (&str, &str),
    lo: f64,
    hi: f64,
    step: f64,
    max_points: usize,
) -> Result<usize> {
    let bad = |field: &str, reason: String| {
        Err(Error::InvalidInput {
            field: field.to_string(),
            reason,
        })
    };
    if !(step.is_finite() && step > 0.0) {
        return bad(step_field, format!("{step:?} must be a positive number"));
    }
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return bad(
            field,
            format!("range [{lo:?}, {hi:?}] must be finite with min <= max"),
        );
    }
    // In floating point: the quotient of a tiny step is huge or infinite, never wrapped.
    let n = ((hi - lo) / step + 1e-9).floor() + 1.0;
    if n.is_nan() || n > max_points as f64 {
        return bad(
            step_field,
            format!("{step:?} over {field} [{lo:?}, {hi:?}] gives {n:.3e} values, more than {max_points}"),
        );
    }
    Ok(n as usize)
}

/// The product of axis lengths, or an error naming `field` when it exceeds `max_points`
/// (overflow-safe).
pub fn product(field: &str, lengths: &[usize], max_points: usize) -> Result<usize> {
    let total = lengths
        .iter()
        .try_fold(1usize, |acc, &n| acc.checked_mul(n))
        .filter(|&t| t <= max_points);
    total.ok_or_else(|| Error::InvalidInput {
        field: field.to_string(),
        reason: format!(
            "{} points in all, more than {max_points}",
            lengths
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(" × ")
        ),
    })
}

/// The multiples of `step` within `[lo, hi]`, `k·step` for `k = ⌈lo/step⌉ … ⌊hi/step⌋` (a
/// 10⁻⁹ step's slack at both ends): the first `k` (as a float) and how many there are. Their
/// values ([`lattice_value`]) make a round-number grid whose points do not depend on the range
/// they are listed for — the point 0.35 of a 5 cm lattice is the same number in `[0, 1]` and
/// in `[0.3, 0.4]`.
///
/// # Errors
/// [`Error::InvalidInput`] as for [`count`], and when the range holds no multiple of the step.
///
/// # Examples
/// ```
/// use optimiser::numerics::steps::{lattice_span, lattice_value};
/// let values = |lo: f64, hi: f64| -> Vec<f64> {
///     let (first, n) = lattice_span(("x", "step"), lo, hi, 0.05, 100).unwrap();
///     (0..n).map(|i| lattice_value(first + i as f64, 0.05)).collect()
/// };
/// let wide = values(-0.93, 0.93);
/// assert_eq!((wide.len(), wide[0], wide[36]), (37, -0.9, 0.9));
/// assert_eq!(wide[35], 0.85); // not 0.8500000000000001
/// assert_eq!(values(0.31, 0.36), vec![wide[25]]);
/// assert!(lattice_span(("x", "step"), 0.31, 0.34, 0.05, 100).is_err());
/// ```
pub fn lattice_span(
    fields: (&str, &str),
    lo: f64,
    hi: f64,
    step: f64,
    max_points: usize,
) -> Result<(f64, usize)> {
    count(fields, lo, hi, step, max_points)?;
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    if last < first {
        return Err(Error::InvalidInput {
            field: fields.0.to_string(),
            reason: format!("[{lo:?}, {hi:?}] holds no multiple of the step {step:?}"),
        });
    }
    let n = (last - first) as usize + 1;
    if n > max_points {
        return Err(Error::InvalidInput {
            field: fields.1.to_string(),
            reason: format!("{n} values over {}, more than {max_points}", fields.0),
        });
    }
    Ok((first, n))
}

/// The lattice point `k·step`, snapped to 12 decimals where that is within rounding (19 × 0.05
/// is 0.9500000000000001 in floating point; the lattice's point is 0.95).
pub fn lattice_value(k: f64, step: f64) -> f64 {
    snapped(k * step)
}

/// `v` on the nearest multiple of 10⁻¹² when it is within 10⁻¹² (relative, at least
/// absolute) of it: a value a step sum left a few ulps off a round number (−0.7 + 5 · 0.1 =
/// −0.19999999999999996) reads as that number (−0.2); any other value is kept.
fn snapped(v: f64) -> f64 {
    let s = (v * 1e12).round() / 1e12;
    if (s - v).abs() <= 1e-12 * v.abs().max(1.0) {
        s
    } else {
        v
    }
}
