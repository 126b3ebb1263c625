//! A standard DH table equivalent to a chain of revolute joints given in any other form (a
//! URDF's joint origins and axes), so that a structure-specific solver — the UR closed form
//! ([`crate::ik::ur`]) — recognises an arm whatever file it came from.
//!
//! # Method
//! The joint axes at `q = 0` are lines in the world. Frame `k` of the table has its `z` axis on
//! joint `k + 1`'s axis, pointing the way the joint turns positively (so the table's joint
//! value is the chain's own, plus a constant offset), its origin where the common normal of
//! axes `k` and `k + 1` meets axis `k + 1`, and its `x` axis along that normal (Craig 2005
//! §3.4). Parallel axes have no unique normal: the one through the previous frame's origin is
//! taken (`d = 0`), and collinear or intersecting axes give `a = 0` with `x` along the axes'
//! cross product (or the previous `x`). Frame 0 has the same origin as joint 1's axis frame and
//! `x₀ = x₁`; the last frame follows the last axis with `d = a = α = 0`. What is left — the
//! chain's base to frame 0 (`root`), and the last frame to the flange (`table.flange`) — are
//! fixed transforms.
//!
//! Every fit is then checked: the table's forward kinematics must equal the chain's at 24
//! configurations spread over the joint ranges, to [`FIT_TOLERANCE`] in position (m) and in
//! each rotation entry. A chain that fails (a prismatic joint, a numerical slip) has no fit.

use crate::dh::{DhConvention, DhRow, DhTable};
use crate::joint::JointKind;
use crate::{Chain, Pose, Vector3};

/// How closely the fitted table must reproduce the chain's forward kinematics (m, and per
/// rotation-matrix entry).
pub const FIT_TOLERANCE: f64 = 1e-9;

/// Below this, two axes are parallel (|z₁ × z₂|) or a distance is zero (m).
const GEOMETRY_EPS: f64 = 1e-9;

/// A chain as a standard DH table between two fixed transforms:
/// `chain.fk(q) = chain.base() · root · T_dh(q) · table.flange · chain.tool()`.
#[derive(Debug, Clone, PartialEq)]
pub struct DhFit {
    /// From the chain's base frame to the table's frame 0.
    pub root: Pose,
    /// The table (standard convention; its `flange` ends at the chain's flange).
    pub table: DhTable,
}

/// The standard DH table of `chain`, checked against its forward kinematics; `None` for a
/// chain with a prismatic joint or whose fit does not reproduce it.
///
/// # Examples
/// ```
/// use kinematics::{dh_fit, preset, Chain};
/// // The UR5e preset rebuilt from its joints alone (no table attached), then fitted.
/// let ur5e = preset::load("ur5e").unwrap();
/// let plain = Chain::from_joints("ur5e", ur5e.joints().to_vec(), *ur5e.flange()).unwrap();
/// assert!(plain.dh().is_none());
/// let fit = dh_fit::standard_dh(&plain).unwrap();
/// let a: Vec<f64> = fit.table.rows.iter().map(|r| r.a.abs()).collect();
/// assert!((a[1] - 0.425).abs() < 1e-12 && (a[2] - 0.3922).abs() < 1e-12);
/// ```
pub fn standard_dh(chain: &Chain) -> Option<DhFit> {
    let n = chain.dof();
    if chain.joints().iter().any(|j| j.kind != JointKind::Revolute) {
        return None;
    }
    let zero = vec![0.0; n];
    // Joint axes at q = 0, world frame: a point and the positive turning direction.
    let mut lines: Vec<(Vector3, Vector3)> = Vec::with_capacity(n);
    let joints = chain.joints();
    chain.walk(
        &zero,
        None,
        |i, frame| {
            lines.push((
                frame.translation.vector,
                frame.rotation * joints[i].axis.into_inner(),
            ));
        },
        |_, _| {},
    );
    let end = chain.fk(&zero).ok()? * chain.tool().inverse();
    let (frame0, rows, last) = fit_lines(&lines)?;
    let fit = DhFit {
        root: chain.base().inverse() * frame0,
        table: DhTable {
            convention: DhConvention::Standard,
            rows,
            flange: last.inverse() * end,
        },
    };
    reproduces(chain, &fit).then_some(fit)
}

/// Frame 0, the rows, and the last frame at `q = 0` (world) of the axis lines.
fn fit_lines(lines: &[(Vector3, Vector3)]) -> Option<(Pose, Vec<DhRow>, Pose)> {
    let n = lines.len();
    let z: Vec<Vector3> = lines.iter().map(|(_, d)| d.normalize()).collect();
    // Origins and x axes of frames 0..n-1 (frame k on axis k, 0-based: joint k+1's axis).
    let mut origin = vec![lines[0].0; n];
    let mut x = vec![Vector3::zeros(); n];
    // The foot, on axis k-1, of the normal that frame k's x axis runs along.
    let mut foot = vec![Vector3::zeros(); n];
    for k in 1..n {
        let (p_prev, z_prev) = (origin[k - 1], z[k - 1]);
        let (p, zk) = (lines[k].0, z[k]);
        let cross = z_prev.cross(&zk);
        let (on_prev, on_k) = if cross.norm() > GEOMETRY_EPS {
            closest_points(p_prev, z_prev, p, zk)
        } else {
            // Parallel: the normal through the previous origin.
            (p_prev, p + zk * (p_prev - p).dot(&zk))
        };
        let normal = on_k - on_prev;
        // Collinear with the previous axis: no normal at all; x is the previous one (below).
        if normal.norm() > GEOMETRY_EPS {
            x[k] = normal.normalize();
        } else if cross.norm() > GEOMETRY_EPS {
            x[k] = cross.normalize();
        }
        origin[k] = on_k;
        foot[k] = on_prev;
    }
    // Frame 0: x₀ = x₁ (zero offset for joint 1), or any normal to z₀ for a one-joint chain.
    x[0] = if n > 1 && x[1] != Vector3::zeros() {
        x[1]
    } else {
        any_normal(&z[0])
    };
    for k in 1..n {
        if x[k] == Vector3::zeros() {
            x[k] = x[k - 1];
        }
    }
    let frame = |k: usize| frame_of(origin[k], x[k], z[k]);
    let mut rows = Vec::with_capacity(n);
    for k in 1..n {
        let (zp, xp, xk) = (z[k - 1], x[k - 1], x[k]);
        rows.push(DhRow::revolute(
            (foot[k] - origin[k - 1]).dot(&zp),
            (origin[k] - foot[k]).dot(&xk),
            zp.cross(&z[k]).dot(&xk).atan2(zp.dot(&z[k])),
            xp.cross(&xk).dot(&zp).atan2(xp.dot(&xk)),
        ));
    }
    // The last joint: its frame follows the axis, d = a = α = 0.
    rows.push(DhRow::revolute(0.0, 0.0, 0.0, 0.0));
    Some((frame(0), rows, frame(n - 1)))
}

/// The points of two skew lines `p₁ + s z₁` and `p₂ + t z₂` closest to each other.
fn closest_points(p1: Vector3, z1: Vector3, p2: Vector3, z2: Vector3) -> (Vector3, Vector3) {
    let w = p1 - p2;
    let (b, d, e) = (z1.dot(&z2), z1.dot(&w), z2.dot(&w));
    let denom = 1.0 - b * b;
    let s = (b * e - d) / denom;
    let t = (e - b * d) / denom;
    (p1 + z1 * s, p2 + z2 * t)
}

/// A unit vector normal to `z`.
fn any_normal(z: &Vector3) -> Vector3 {
    let other = if z.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    z.cross(&other).normalize()
}

/// The frame with origin `o` and axes `x`, `z × x`, `z` (re-orthogonalised).
fn frame_of(o: Vector3, x: Vector3, z: Vector3) -> Pose {
    let x = (x - z * x.dot(&z)).normalize();
    let y = z.cross(&x);
    let r = crate::Matrix3::from_columns(&[x, y, z]);
    Pose::from_parts(o.into(), crate::Rotation3::from_matrix_unchecked(r))
}

/// Whether the fitted table's FK equals the chain's at configurations spread over the joints'
/// ranges (a fixed sequence: the same answer every time).
fn reproduces(chain: &Chain, fit: &DhFit) -> bool {
    let Ok(table) = Chain::from_dh("fit", fit.table.clone()) else {
        return false;
    };
    let table = table
        .with_base(*chain.base() * fit.root)
        .with_tool(*chain.tool());
    let n = chain.dof();
    (0..24).all(|k| {
        let q: Vec<f64> = (0..n)
            .map(|i| {
                let u = ((k * 7 + i * 13 + 3) % 24) as f64 / 23.0;
                let (lo, hi) = chain.joints()[i]
                    .limits
                    .map_or((-std::f64::consts::PI, std::f64::consts::PI), |l| {
                        (l.lower.max(-6.3), l.upper.min(6.3))
                    });
                lo + u * (hi - lo)
            })
            .collect();
        match (chain.fk(&q), table.fk(&q)) {
            (Ok(a), Ok(b)) => {
                (a.translation.vector - b.translation.vector).amax() <= FIT_TOLERANCE
                    && (a.rotation.matrix() - b.rotation.matrix()).amax() <= FIT_TOLERANCE
            }
            _ => false,
        }
    })
}
