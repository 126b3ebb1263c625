//! An exercise trajectory in its own plane coordinates, with unit tangents: an abduction arc or
//! waypoints read from a file (CAD&A 2023 §3), before it is placed in a slice
//! ([`crate::workspace::placement`]).

use crate::{Error, Result};

/// Most samples of one trajectory.
pub const MAX_SAMPLES: usize = 10_000;
/// A trajectory in its own plane coordinates `(u, v)`, with unit tangents.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Sample points `(u, v)` (m).
    pub points: Vec<[f64; 2]>,
    /// Unit tangents `(u, v)` at the samples.
    pub tangents: Vec<[f64; 2]>,
}

impl Trajectory {
    /// The shoulder-abduction arc: centre at the origin, `radius` (the arm's length, m), from
    /// angle `start` to `end` (radians, from the slice's first axis), `samples` points,
    /// 2–[`MAX_SAMPLES`].
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming `arc` or `samples` for a radius that is not positive,
    /// equal or non-finite angles, or a sample count out of range.
    ///
    /// # Examples
    /// ```
    /// use std::f64::consts::FRAC_PI_2;
    /// let arc = optimiser::workspace::placement::Trajectory::arc(0.6, 0.0, FRAC_PI_2, 19).unwrap();
    /// assert_eq!(arc.points.len(), 19);
    /// assert!(optimiser::workspace::placement::Trajectory::arc(0.6, 0.0, 0.0, 19).is_err());
    /// ```
    pub fn arc(radius: f64, start: f64, end: f64, samples: usize) -> Result<Self> {
        let bad = |field: &str, reason: String| {
            Err(Error::InvalidInput {
                field: field.into(),
                reason,
            })
        };
        if !(radius.is_finite() && radius > 0.0) {
            return bad("arc", format!("radius {radius} must be a positive number"));
        }
        if !(start.is_finite() && end.is_finite() && start != end) {
            return bad(
                "arc",
                format!("start {start} rad and end {end} rad must be finite and differ"),
            );
        }
        if !(2..=MAX_SAMPLES).contains(&samples) {
            return bad("samples", format!("{samples} is outside 2–{MAX_SAMPLES}"));
        }
        let sign = (end - start).signum();
        let (mut points, mut tangents) = (Vec::new(), Vec::new());
        for k in 0..samples {
            let a = start + (end - start) * k as f64 / (samples - 1) as f64;
            points.push([radius * a.cos(), radius * a.sin()]);
            tangents.push([-sign * a.sin(), sign * a.cos()]);
        }
        Ok(Self { points, tangents })
    }

    /// Waypoints from CSV text: two columns `u,v` (m) per row; blank lines and lines starting
    /// with `#` are skipped, and the first other line may be a header (`u,v`). `origin` names
    /// the file in errors, with the line.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a row that does not hold exactly two finite numbers, more
    /// than [`MAX_SAMPLES`] rows, or fewer than two.
    pub fn from_csv(text: &str, origin: &str) -> Result<Self> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut points = Vec::new();
        let mut first = true;
        for (i, line) in text.lines().enumerate() {
            let l = line.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            let bad = |reason: String| Error::InvalidInput {
                field: format!("{origin}:{}", i + 1),
                reason,
            };
            let cells: Vec<&str> = l.split(',').map(str::trim).collect();
            let header = first
                && cells.iter().any(|c| c.parse::<f64>().is_err())
                && cells
                    .iter()
                    .all(|c| c.chars().next().is_some_and(char::is_alphabetic));
            first = false;
            if header {
                continue;
            }
            if cells.len() != 2 {
                return Err(bad(format!("expected 2 columns u,v, got {}", cells.len())));
            }
            let mut uv = [0.0; 2];
            for (k, c) in cells.iter().enumerate() {
                let v: f64 = c
                    .parse()
                    .map_err(|_| bad(format!("column {} ('{c}') is not a number", k + 1)))?;
                if !v.is_finite() {
                    return Err(bad(format!("column {} ('{c}') is not finite", k + 1)));
                }
                uv[k] = v;
            }
            if points.len() >= MAX_SAMPLES {
                return Err(bad(format!("more than {MAX_SAMPLES} waypoints")));
            }
            points.push(uv);
        }
        Self::waypoints(points).map_err(|e| match e {
            Error::InvalidInput { reason, .. } => Error::InvalidInput {
                field: origin.to_string(),
                reason,
            },
            other => other,
        })
    }

    /// A polyline through waypoints (plane coordinates), tangents by central differences.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for fewer than two or more than [`MAX_SAMPLES`] points, or a
    /// non-finite coordinate.
    pub fn waypoints(points: Vec<[f64; 2]>) -> Result<Self> {
        if points.len() < 2 || points.len() > MAX_SAMPLES {
            return Err(Error::InvalidInput {
                field: "waypoints".into(),
                reason: format!("{} points; 2–{MAX_SAMPLES} are needed", points.len()),
            });
        }
        if points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(Error::InvalidInput {
                field: "waypoints".into(),
                reason: "a coordinate is not finite".into(),
            });
        }
        if points.iter().all(|p| p == &points[0]) {
            return Err(Error::InvalidInput {
                field: "waypoints".into(),
                reason: format!(
                    "every point is ({}, {}): a trajectory of length 0 has nothing to place",
                    points[0][0], points[0][1]
                ),
            });
        }
        let n = points.len();
        let tangents = (0..n)
            .map(|k| {
                let (a, b) = (points[k.saturating_sub(1)], points[(k + 1).min(n - 1)]);
                let (du, dv) = (b[0] - a[0], b[1] - a[1]);
                let l = (du * du + dv * dv).sqrt();
                if l > 0.0 {
                    [du / l, dv / l]
                } else {
                    [1.0, 0.0]
                }
            })
            .collect();
        Ok(Self { points, tangents })
    }
}
