//! A workspace map: its points on the lattice, slices, the best slice, CSV (CAD&A 2023 §2,
//! docs/models.md §8).

use super::{MapGeometry, MapSpec};
use crate::Result;
use kinematics::Chain;
use serde::{Deserialize, Serialize};

impl WorkspaceMap {
    /// The map's CSV header: `#` lines before the header row — robot, index, redundancy,
    /// flange rotation (rows, 12 decimals: the orthonormalised rotation's 0.9999999999999999
    /// reads 1), tool, lattice and what configurations were checked against.
    pub fn csv_metadata(&self, chain: &Chain, spec: &MapSpec, geometry: &MapGeometry) -> String {
        let num = |v: f64| {
            let r = (v * 1e12).round() / 1e12;
            format!("{}", if r == 0.0 { 0.0 } else { r })
        };
        let r = spec.rotation.matrix();
        let rows: Vec<String> = (0..3)
            .map(|i| (0..3).map(|j| num(r[(i, j)])).collect::<Vec<_>>().join(","))
            .collect();
        let t = chain.tool();
        let (roll, pitch, yaw) = t.rotation.euler_angles();
        let tv = t.translation.vector;
        let span = |v: &[f64]| match (v.first(), v.last()) {
            (Some(a), Some(b)) => format!("{}..{} ({})", num(*a), num(*b), v.len()),
            _ => "-".into(),
        };
        format!(
            "# rehab-layout map of {} ({} joints): index {}, redundancy {}\n\
             # flange rotation rows: {}\n\
             # tool from the flange: {},{},{} m, roll-pitch-yaw {},{},{} deg\n\
             # lattice: multiples of {} m, x {}, y {}, z {} m (robot base frame)\n\
             # obstacles: mounting surface {}, {} from --obstacles, margin {} m\n",
            chain.name(),
            chain.dof(),
            spec.index.name(),
            spec.redundancy.as_str(),
            rows.join("; "),
            num(tv.x),
            num(tv.y),
            num(tv.z),
            num(roll.to_degrees()),
            num(pitch.to_degrees()),
            num(yaw.to_degrees()),
            num(spec.step),
            span(&self.xs),
            span(&self.ys),
            span(&self.zs),
            if geometry.mount {
                "checked"
            } else {
                "not checked"
            },
            geometry.obstacles,
            num(geometry.clearance_m),
        )
    }

    /// Slice `k` along `axis` as a grid for a picture: the two other axes' values (u, v) and
    /// their names, and the index at every (u, v), u-major, `None` where unreachable or below
    /// `min_z`.
    pub fn slice_grid(&self, axis: Axis, k: usize, min_z: f64) -> SliceGrid<'_> {
        let (us, vs, labels) = match axis {
            Axis::X => (&self.ys, &self.zs, ["y (m)", "z (m)"]),
            Axis::Y => (&self.xs, &self.zs, ["x (m)", "z (m)"]),
            Axis::Z => (&self.xs, &self.ys, ["x (m)", "y (m)"]),
        };
        let values = (0..us.len())
            .flat_map(|iu| (0..vs.len()).map(move |iv| (iu, iv)))
            .map(|(iu, iv)| {
                let p = match axis {
                    Axis::X => self.at(k, iu, iv),
                    Axis::Y => self.at(iu, k, iv),
                    Axis::Z => self.at(iu, iv, k),
                };
                p.index.filter(|_| p.position[2] >= min_z)
            })
            .collect();
        SliceGrid {
            us,
            vs,
            labels,
            values,
        }
    }

    /// The map as CSV, `x,y,z,index,reachable,q1..qn`: positions in metres, joint values in
    /// the data files' units (degrees for revolute joints of `chain`, metres for prismatic
    /// ones); an unreachable point has `index` and the joints empty and `reachable` false.
    ///
    /// # Errors
    /// [`crate::Error::NonFinite`] for a non-finite value.
    pub fn to_csv(&self, chain: &Chain) -> Result<String> {
        let mut csv = String::from("x,y,z,index,reachable");
        for i in 1..=chain.dof() {
            csv.push_str(&format!(",q{i}"));
        }
        csv.push('\n');
        for (k, p) in self.points.iter().enumerate() {
            let what = format!("map point {k}");
            let num = |v: f64| crate::numerics::csv::number(v, &what);
            let mut cells: Vec<String> =
                p.position.iter().map(|v| num(*v)).collect::<Result<_>>()?;
            match (&p.index, &p.q) {
                (Some(m), Some(q)) => {
                    cells.push(num(*m)?);
                    cells.push("true".into());
                    for (j, v) in chain.joints().iter().zip(q) {
                        cells.push(num(match j.kind {
                            kinematics::JointKind::Revolute => v.to_degrees(),
                            kinematics::JointKind::Prismatic => *v,
                        })?);
                    }
                }
                _ => {
                    cells.push(String::new());
                    cells.push("false".into());
                    cells.extend(std::iter::repeat_n(String::new(), chain.dof()));
                }
            }
            csv.push_str(&cells.join(","));
            csv.push('\n');
        }
        Ok(csv)
    }
}

/// A slice of a map as a grid ([`WorkspaceMap::slice_grid`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SliceGrid<'a> {
    /// The first in-slice axis's values (m).
    pub us: &'a [f64],
    /// The second's.
    pub vs: &'a [f64],
    /// Their names with units (`x (m)`).
    pub labels: [&'static str; 2],
    /// The index at `(us[i], vs[j])`, index `i·vs.len() + j`.
    pub values: Vec<Option<f64>>,
}

/// One grid point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapPoint {
    /// Position (m).
    pub position: [f64; 3],
    /// The index, `None` where the pose is unreachable.
    pub index: Option<f64>,
    /// The configuration found (rad), `None` where unreachable.
    pub q: Option<Vec<f64>>,
}

/// A map: points in x-major, then y, then z order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorkspaceMap {
    /// x values.
    pub xs: Vec<f64>,
    /// y values.
    pub ys: Vec<f64>,
    /// z values.
    pub zs: Vec<f64>,
    /// `xs.len()·ys.len()·zs.len()` points, index `(ix·ny + iy)·nz + iz`.
    pub points: Vec<MapPoint>,
}

/// An axis of the map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
pub enum Axis {
    /// Slices at constant x.
    X,
    /// Slices at constant y.
    Y,
    /// Slices at constant z.
    Z,
}

impl Axis {
    /// The axis's name: `x`, `y` or `z`.
    pub fn as_str(self) -> &'static str {
        self.into()
    }
}

impl WorkspaceMap {
    /// The point at grid indices `(ix, iy, iz)`.
    pub fn at(&self, ix: usize, iy: usize, iz: usize) -> &MapPoint {
        &self.points[(ix * self.ys.len() + iy) * self.zs.len() + iz]
    }

    /// Reachable points.
    pub fn reachable(&self) -> usize {
        self.points.iter().filter(|p| p.index.is_some()).count()
    }

    /// The largest index and its point.
    pub fn best(&self) -> Option<&MapPoint> {
        self.points
            .iter()
            .filter(|p| p.index.is_some())
            .max_by(|a, b| a.index.unwrap_or(0.0).total_cmp(&b.index.unwrap_or(0.0)))
    }

    /// Values of `axis`.
    pub fn axis_values(&self, axis: Axis) -> &[f64] {
        match axis {
            Axis::X => &self.xs,
            Axis::Y => &self.ys,
            Axis::Z => &self.zs,
        }
    }

    /// The points of slice `k` along `axis`.
    pub fn slice(&self, axis: Axis, k: usize) -> Vec<&MapPoint> {
        let (nx, ny, nz) = (self.xs.len(), self.ys.len(), self.zs.len());
        let mut out = Vec::new();
        for ix in 0..nx {
            for iy in 0..ny {
                for iz in 0..nz {
                    let keep = match axis {
                        Axis::X => ix == k,
                        Axis::Y => iy == k,
                        Axis::Z => iz == k,
                    };
                    if keep {
                        out.push(self.at(ix, iy, iz));
                    }
                }
            }
        }
        out
    }

    /// The slice along `axis` holding the most points whose index is at least
    /// `fraction` of the map's largest (CAD&A 2023's sub-zones). Returns `(k, value, count)`.
    pub fn best_slice(&self, axis: Axis, fraction: f64) -> Option<(usize, f64, usize)> {
        self.best_slice_above(axis, fraction, f64::NEG_INFINITY)
    }

    /// [`WorkspaceMap::best_slice`] counting only points at or above `min_z` (m): where the
    /// patient can work, above the robot's mounting surface. A z slice below `min_z` is never
    /// chosen; `None` when no point above it reaches the fraction.
    ///
    /// # Examples
    /// ```
    /// use optimiser::workspace::{build_map, MapSpec, Axis};
    /// let ur = kinematics::preset::load("ur5e").unwrap();
    /// let spec = MapSpec { x: (0.2, 0.6), y: (-0.3, 0.3), z: (-0.3, 0.3), step: 0.1,
    ///                      ..MapSpec::panda_5cm() };
    /// let map = build_map(&ur, &spec).unwrap();
    /// let (_, z, _) = map.best_slice_above(Axis::Z, 0.5, 0.0).unwrap();
    /// assert!(z >= 0.0);
    /// ```
    pub fn best_slice_above(
        &self,
        axis: Axis,
        fraction: f64,
        min_z: f64,
    ) -> Option<(usize, f64, usize)> {
        let top = self
            .points
            .iter()
            .filter(|p| p.position[2] >= min_z)
            .filter_map(|p| p.index)
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))))?;
        let values = self.axis_values(axis);
        (0..values.len())
            .map(|k| {
                let n = self
                    .slice(axis, k)
                    .iter()
                    .filter(|p| p.position[2] >= min_z)
                    .filter(|p| p.index.is_some_and(|m| m >= fraction * top))
                    .count();
                (k, values[k], n)
            })
            .filter(|(_, _, n)| *n > 0)
            .max_by(|a, b| a.2.cmp(&b.2).then(b.0.cmp(&a.0)))
    }
}
