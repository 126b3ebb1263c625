//! Closed-form inverse kinematics of the Universal Robots family.
//!
//! # Structure recognised
//! Six revolute joints in standard DH with `a1 = a4 = a5 = a6 = 0`, `α2 = α3 = α6 = 0` and
//! `|α1| = |α4| = |α5| = 90°`: three parallel middle axes and a spherical-free wrist, any
//! `d_i`, `a2`, `a3`, offsets and signs of the twists. This covers Universal Robots' published
//! tables (CB3 and e-Series) and the thesis's `UR5_definition` (`ur5e-thesis`, with
//! `d2`, `d3 ≠ 0`, `α5 = +90°` and offsets).
//!
//! # Method
//! With `θ_i = q_i + offset_i` and `T = A1⋯A6` the pose in the base frame:
//! 1. wrist centre `p5 = p − d6·z6`; the middle axes are parallel to `z1`, so
//!    `s1 (p5x sinθ1 − p5y cosθ1) = D`, `D = d2 + d3 + d4`: two shoulder solutions;
//! 2. `z6·z1 = −s4 s5 cosθ5`: two wrist solutions `±acos`;
//! 3. `R6ᵀ z1 = s4 (sinθ5 cosθ6, −sinθ5 sinθ6, −s5 cosθ5)` gives θ6;
//! 4. `A1⁻¹ T A6⁻¹ A5⁻¹ = A2 A3 A4` is a planar 2R problem in θ2, θ3 (two elbow
//!    solutions), and θ4 closes the sum θ2 + θ3 + θ4;
//!
//! where `s_i = sign(sin α_i)`. Up to 8 solutions.

use crate::{wrap_angle, Chain, DhConvention, DhRow, Error, JointKind, Pose, Result, Vector3};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};
use std::fmt;

/// Below this `|sin θ5|` the wrist is reported singular (θ4 and θ6 then act about one axis).
pub const WRIST_SINGULAR_EPS: f64 = 1e-9;

/// Which of the two shoulder solutions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Shoulder {
    /// Looking down the base z axis from the base axis towards the wrist centre, the shoulder
    /// offset (`D·z1`) points to the left.
    Left,
    /// … to the right.
    Right,
}

/// Which of the two elbow solutions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Elbow {
    /// The elbow lies above the shoulder–wrist line (towards the base's +z).
    Up,
    /// The elbow lies below it.
    Down,
}

/// Which of the two wrist solutions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Wrist {
    /// `sin q5 ≥ 0`.
    NoFlip,
    /// `sin q5 < 0`.
    Flip,
}

/// The branch of one closed-form solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct Branch {
    /// Shoulder side.
    pub shoulder: Shoulder,
    /// Elbow up or down.
    pub elbow: Elbow,
    /// Wrist flipped or not.
    pub wrist: Wrist,
}

impl fmt::Display for Branch {
    /// `left/up/noflip` style.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self.shoulder {
            Shoulder::Left => "left",
            Shoulder::Right => "right",
        };
        let e = match self.elbow {
            Elbow::Up => "up",
            Elbow::Down => "down",
        };
        let w = match self.wrist {
            Wrist::NoFlip => "noflip",
            Wrist::Flip => "flip",
        };
        write!(f, "{s}/{e}/{w}")
    }
}

/// One closed-form solution.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct UrSolution {
    /// Joint values (rad), each wrapped into (−π, π].
    pub q: [f64; 6],
    /// Its branch.
    pub branch: Branch,
    /// `|sin θ5| <` [`WRIST_SINGULAR_EPS`]: θ6 was set to make `q6 = 0` and θ4 absorbs the rest.
    pub wrist_singular: bool,
    /// `(sin θ_i, cos θ_i)` of each DH angle `θ_i = q_i + offset_i`, as the solver derived them
    /// (for [`crate::Chain::jacobian_from_sincos_into`]: the Jacobian without its own sine and
    /// cosine evaluations). Not serialised.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub sincos: [(f64, f64); 6],
}

/// Why a target has fewer than 8 solutions (none of these is an error).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Unreachable {
    /// The wrist centre is closer to the base axis than the shoulder offset `|D|`: no θ1.
    InsideShoulderCylinder,
    /// The wrist orientation cannot be met (|cos θ5| > 1, numerically).
    WristOrientation,
    /// The forearm cannot reach the wrist for any remaining branch (|cos θ3| > 1).
    BeyondElbowReach,
}

/// All closed-form solutions for one target.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct UrIkResult {
    /// The solutions found, up to 8.
    pub solutions: Vec<UrSolution>,
    /// Set when no solution exists, with the reason.
    pub unreachable: Option<Unreachable>,
    /// The wrist centre lies on the base axis with no shoulder offset: θ1 is free
    /// (solutions use θ1 = 0 and π).
    pub shoulder_singular: bool,
}

/// A closed-form solver prepared for one UR-family chain.
#[derive(Debug, Clone)]
pub struct UrSolver {
    rows: [DhRow; 6],
    base_inv: Pose,
    tip_inv: Pose,
    s1: f64,
    s4: f64,
    s5: f64,
    /// `(sin α, cos α)` of each row, exact (α is a multiple of 90°).
    alpha_sc: [(f64, f64); 6],
    /// `(sin, cos)` of joint 5's offset (for the wrist label).
    offset5_sc: (f64, f64),
    /// For a chain recognised from its joints ([`crate::dh_fit`]): `(sin δᵢ, cos δᵢ)` of the
    /// difference `δᵢ` between the chain's own joint offsets and the table's, which turns the
    /// solver's `(sin θᵢ, cos θᵢ)` into the chain's angle `θᵢ + δᵢ` by the angle-sum identity.
    offset_shift_sc: Option<[(f64, f64); 6]>,
}

impl UrSolver {
    /// Prepares the solver for `chain`, with its current base and tool.
    ///
    /// A chain built from a DH table is read from it; any other chain of revolute joints (a
    /// URDF's) is recognised when a standard DH table fitted to its joint axes reproduces its
    /// forward kinematics to [`crate::dh_fit::FIT_TOLERANCE`] and has the UR structure, with
    /// whatever fixed transforms around it ([`UrSolver::recognised_from_joints`]).
    ///
    /// # Returns
    /// [`Error::NotApplicable`] when the chain does not have the UR structure.
    pub fn new(chain: &Chain) -> Result<Self> {
        let na = |why: &str| Error::NotApplicable(format!("{}: {why}", chain.name()));
        if chain.dof() != 6 {
            return Err(na("needs exactly 6 joints"));
        }
        let fitted;
        let (dh, root) = match chain.dh() {
            Some(dh) => (dh, Pose::identity()),
            None => {
                fitted = crate::dh_fit::standard_dh(chain).ok_or_else(|| {
                    na("its joints match no standard DH table (a prismatic joint?)")
                })?;
                (&fitted.table, fitted.root)
            }
        };
        if dh.convention != DhConvention::Standard {
            return Err(na("needs a standard-DH table"));
        }
        let rows: [DhRow; 6] = dh
            .rows
            .as_slice()
            .try_into()
            .expect("a table has one row per joint: 6, checked above");
        const TOL: f64 = 1e-9;
        if rows.iter().any(|r| r.kind != JointKind::Revolute) {
            return Err(na("all joints must be revolute"));
        }
        if [0usize, 3, 4, 5].iter().any(|&i| rows[i].a.abs() > TOL) {
            return Err(na("a1, a4, a5 and a6 must be zero"));
        }
        if [1usize, 2, 5]
            .iter()
            .any(|&i| rows[i].alpha.sin().abs() > TOL)
        {
            return Err(na("α2, α3 and α6 must be 0 or 180°"));
        }
        if [1usize, 2, 5].iter().any(|&i| rows[i].alpha.cos() < 0.0) {
            return Err(na("α2, α3 and α6 must be 0"));
        }
        if [0usize, 3, 4]
            .iter()
            .any(|&i| (rows[i].alpha.sin().abs() - 1.0).abs() > TOL)
        {
            return Err(na("α1, α4 and α5 must be ±90°"));
        }
        if rows[1].a.abs() < TOL || rows[2].a.abs() < TOL {
            return Err(na("a2 and a3 must be non-zero"));
        }
        let sign = |a: f64| if a.sin() > 0.0 { 1.0 } else { -1.0 };
        Ok(Self {
            rows,
            base_inv: (chain.base() * root).inverse(),
            tip_inv: (dh.flange * chain.tool()).inverse(),
            s1: sign(rows[0].alpha),
            s4: sign(rows[3].alpha),
            s5: sign(rows[4].alpha),
            alpha_sc: rows.map(|r| (r.alpha.sin().round(), r.alpha.cos().round())),
            offset5_sc: rows[4].offset.sin_cos(),
            offset_shift_sc: chain.dh().is_none().then(|| {
                std::array::from_fn(|i| libm::sincos(chain.joints()[i].offset - rows[i].offset))
            }),
        })
    }

    /// Whether the chain was recognised from its joints (a URDF) rather than read from the DH
    /// table it was built from.
    ///
    /// # Examples
    /// ```
    /// use kinematics::{ik::ur::UrSolver, preset, Chain};
    /// let ur5e = preset::load("ur5e").unwrap();
    /// assert!(!UrSolver::new(&ur5e).unwrap().recognised_from_joints());
    /// let plain = Chain::from_joints("ur5e", ur5e.joints().to_vec(), *ur5e.flange()).unwrap();
    /// assert!(UrSolver::new(&plain).unwrap().recognised_from_joints());
    /// ```
    pub fn recognised_from_joints(&self) -> bool {
        self.offset_shift_sc.is_some()
    }

    /// Every solution for a target tool pose in the world frame.
    ///
    /// # Performance
    /// About 25 inverse-trigonometric calls (`atan2`, `asin`, `acos`, one per angle found; the
    /// `libm` crate's, faster than the platform's: docs/performance.md);
    /// every sine and cosine follows from those by identities (`sin(acos c) = √((1−c)(1+c))`,
    /// angle sums; a `sin_cos` only for a singular wrist's offset). One allocation (the
    /// solution list).
    pub fn solve(&self, target: &Pose) -> UrIkResult {
        let t = self.base_inv * target * self.tip_inv;
        let r = t.rotation;
        let m = r.matrix();
        let p = t.translation.vector;
        let z6 = Vector3::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]);
        let [r1, r2, r3, r4, r5, r6] = &self.rows;
        let d6 = r6.d;
        let big_d = r2.d + r3.d + r4.d;
        let (a2, a3) = (r2.a, r3.a);
        let mut out = UrIkResult {
            solutions: Vec::with_capacity(8),
            unreachable: None,
            shoulder_singular: false,
        };

        // 1. Shoulder.
        let p5 = p - z6 * d6;
        let rxy = p5.x.hypot(p5.y);
        let psi = libm::atan2(p5.y, p5.x);
        // Each shoulder solution with its sine, cosine and cos(θ1 − ψ) (the shoulder label).
        let shoulders: [(f64, f64, f64, f64); 2] = if rxy < 1e-12 && big_d.abs() < 1e-12 {
            out.shoulder_singular = true;
            let side = |t: f64| (t - psi).cos();
            [
                (0.0, 0.0, 1.0, side(0.0)),
                (std::f64::consts::PI, 0.0, -1.0, side(std::f64::consts::PI)),
            ]
        } else {
            let ratio = self.s1 * big_d / rxy;
            if ratio.abs() > 1.0 + 1e-12 {
                out.unreachable = Some(Unreachable::InsideShoulderCylinder);
                return out;
            }
            let ratio = ratio.clamp(-1.0, 1.0);
            let asn = libm::asin(ratio);
            let (sp, cp) = (p5.y / rxy, p5.x / rxy);
            let (sa, ca) = (ratio, sin_of_acos(ratio));
            // θ1 = ψ + asn and ψ + π − asn, by the angle-sum identities.
            [
                (psi + asn, sp * ca + cp * sa, cp * ca - sp * sa, ca),
                (
                    psi + std::f64::consts::PI - asn,
                    cp * sa - sp * ca,
                    -(cp * ca + sp * sa),
                    -ca,
                ),
            ]
        };
        let mut wrist_failed = 0;
        for (theta1, st1, ct1, cos_from_psi) in shoulders {
            let z1 = Vector3::new(self.s1 * st1, -self.s1 * ct1, 0.0);
            let shoulder = {
                let side =
                    self.s1 * (if big_d == 0.0 { 1.0 } else { big_d.signum() }) * cos_from_psi;
                if side >= 0.0 {
                    Shoulder::Right
                } else {
                    Shoulder::Left
                }
            };
            // 2. Wrist 2.
            let c5 = -self.s4 * self.s5 * z6.dot(&z1);
            if c5.abs() > 1.0 + 1e-12 {
                wrist_failed += 1;
                continue;
            }
            let c5 = c5.clamp(-1.0, 1.0);
            let a5 = libm::acos(c5);
            let s5_abs = sin_of_acos(c5);
            // R6ᵀ z1, the shoulder axis seen from the tool.
            let w = r.transpose() * z1;
            let a1_inv = dh_standard(r1, (st1, ct1), self.alpha_sc[0]).inverse();
            for (theta5, s5v) in [(a5, s5_abs), (-a5, -s5_abs)] {
                let singular = s5v.abs() < WRIST_SINGULAR_EPS;
                let (theta6, sc6) = if singular {
                    (r6.offset, r6.offset.sin_cos())
                } else {
                    let sg = s5v.signum();
                    let (y, x) = (-self.s4 * w.y * sg, self.s4 * w.x * sg);
                    let h = (x * x + y * y).sqrt();
                    if h > 0.0 {
                        (libm::atan2(y, x), (y / h, x / h))
                    } else {
                        // |sin θ5| just above the threshold (acos's rounding near 1 gives
                        // 1.5·10⁻⁸ for an exactly singular wrist) and no direction left for
                        // θ6: it is free, as at the singularity.
                        (r6.offset, r6.offset.sin_cos())
                    }
                };
                let a56 = dh_standard(r5, (s5v, c5), self.alpha_sc[4])
                    * dh_standard(r6, sc6, self.alpha_sc[5]);
                let t14 = a1_inv * t * a56.inverse();
                let (px, py) = (t14.translation.x, t14.translation.y);
                let c3 = (px * px + py * py - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
                if c3.abs() > 1.0 + 1e-12 {
                    continue;
                }
                let c3 = c3.clamp(-1.0, 1.0);
                let a3v = libm::acos(c3);
                let s3_abs = sin_of_acos(c3);
                let r14 = t14.rotation;
                let theta234 = libm::atan2(r14[(1, 0)], r14[(0, 0)]);
                // The first column of a product of rotations: a unit vector to rounding.
                let (s234, c234) = (r14[(1, 0)], r14[(0, 0)]);
                let wrist_sine = {
                    // sin(θ5 − offset5): the sign of the wrist joint's value.
                    let (so, co) = self.offset5_sc;
                    s5v * co - c5 * so
                };
                let wrist = if wrist_sine >= 0.0 {
                    Wrist::NoFlip
                } else {
                    Wrist::Flip
                };
                let nu = (px * px + py * py).sqrt();
                for (theta3, s3) in [(a3v, s3_abs), (-a3v, -s3_abs)] {
                    // θ2 = atan2(py, px) − atan2(a3 s3, a2 + a3 c3): the angle from the
                    // direction v = (a2 + a3 c3, a3 s3) to p, one atan2 of their cross and dot
                    // products; its cosine and sine serve the elbow label.
                    let (vx, vy) = (a2 + a3 * c3, a3 * s3);
                    let (dot, cross) = (px * vx + py * vy, py * vx - px * vy);
                    let theta2 = libm::atan2(cross, dot);
                    let nv = (vx * vx + vy * vy).sqrt();
                    let (c2, s2) = (dot / (nu * nv), cross / (nu * nv));
                    let theta4 = theta234 - theta2 - theta3;
                    // sin and cos of θ4 = θ234 − (θ2 + θ3) by the angle identities.
                    let (s23, c23) = (s2 * c3 + c2 * s3, c2 * c3 - s2 * s3);
                    let (s4, c4) = (s234 * c23 - c234 * s23, c234 * c23 + s234 * s23);
                    let thetas = [theta1, theta2, theta3, theta4, theta5, theta6];
                    let mut q = [0.0; 6];
                    for i in 0..6 {
                        q[i] = wrap_angle(thetas[i] - self.rows[i].offset);
                    }
                    let elbow = elbow_label(c2, s2, a2, px, py, self.s1);
                    out.solutions.push(UrSolution {
                        q,
                        branch: Branch {
                            shoulder,
                            elbow,
                            wrist,
                        },
                        wrist_singular: singular,
                        sincos: [(st1, ct1), (s2, c2), (s3, c3), (s4, c4), (s5v, c5), sc6],
                    });
                    if a3v == 0.0 {
                        break; // elbow straight: both elbow solutions coincide
                    }
                }
            }
        }
        if let Some(shift) = &self.offset_shift_sc {
            for s in &mut out.solutions {
                for ((st, ct), (sd, cd)) in s.sincos.iter_mut().zip(shift) {
                    (*st, *ct) = (*st * cd + *ct * sd, *ct * cd - *st * sd);
                }
            }
        }
        if out.solutions.is_empty() {
            out.unreachable = Some(if wrist_failed == 2 {
                Unreachable::WristOrientation
            } else {
                Unreachable::BeyondElbowReach
            });
        }
        out
    }
}

/// `sin(acos c)` for `c` in [−1, 1]: `√((1 − c)(1 + c))`, accurate near `c = ±1` too.
#[inline]
fn sin_of_acos(c: f64) -> f64 {
    ((1.0 - c) * (1.0 + c)).max(0.0).sqrt()
}

/// The standard-DH matrix `Rz(θ) Tz(d) Tx(a) Rx(α)` of a row for the full angle θ given its
/// sine and cosine, written out (α is a multiple of 90° here, `(sin α, cos α)` exact).
#[inline]
fn dh_standard(row: &DhRow, (st, ct): (f64, f64), (sa, ca): (f64, f64)) -> Pose {
    let m = crate::Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca);
    Pose::from_parts(
        crate::Translation3::new(row.a * ct, row.a * st, row.d),
        crate::Rotation3::from_matrix_unchecked(m),
    )
}

/// Elbow up when the elbow (origin of frame 2, `(a2 cosθ2, a2 sinθ2)` in frame 1) lies on the
/// side of the shoulder–wrist line towards the base's +z, which in frame 1 is `s1·y1`.
fn elbow_label(c2: f64, s2: f64, a2: f64, wx: f64, wy: f64, s1: f64) -> Elbow {
    let (ex, ey) = (a2 * c2, a2 * s2);
    // Normal to the shoulder–wrist line, oriented towards s1·y1.
    let (mut nx, mut ny) = (-wy, wx);
    if ny * s1 < 0.0 || (ny == 0.0 && nx < 0.0) {
        nx = -nx;
        ny = -ny;
    }
    if ex * nx + ey * ny >= 0.0 {
        Elbow::Up
    } else {
        Elbow::Down
    }
}

/// Convenience: all closed-form solutions of `chain` for `target`.
pub fn solve_all(chain: &Chain, target: &Pose) -> Result<UrIkResult> {
    Ok(UrSolver::new(chain)?.solve(target))
}
