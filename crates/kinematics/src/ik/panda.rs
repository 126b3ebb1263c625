//! Closed-form inverse kinematics of Panda-like 7-joint arms, with the last joint as the
//! redundancy parameter.
//!
//! # Structure recognised
//! Seven revolute joints in modified (Craig) DH whose first three axes meet in one point, the
//! shoulder (`a1 = d2 = a2 = 0`, rows 2 and 3 holding `a_{i−1}`), and whose joints 5 and 6
//! meet in the wrist point (`a5 = d6 = 0`), with `|α1| = |α2| = |α5| = 90°` (α of rows 2, 3
//! and 6). Franka Emika's published Panda table has this structure (He & Liu 2021 solve the
//! same arm by geometry); any base, first row, last row and tool around it are allowed.
//!
//! # Method
//! Given the target and `θ7`, the pose of frame 6 is `T06 = T07 · A7(θ7)⁻¹`; its origin is
//! the wrist point `W`, which moves with none of joints 5 and 6. Then, in order:
//! 1. the shoulder–wrist distance depends on `θ4` alone:
//!    `|W − S|² = A + C cos θ4 + S' sin θ4` (the three coefficients from the table at
//!    `θ4 = 0, 90°, 180°`), two solutions `θ4 = atan2(S', C) ± acos(…)`;
//! 2. the shoulder–wrist vector seen from frame 3 (`w3`, known once `θ4` is) must equal the
//!    one seen from frame 6 turned back by joints 4–6: `Rz(−θ5) Rx(α4)ᵀ R34ᵀ w3 =
//!    Rx(α5) Rz(θ6) v6`, `v6 = R06ᵀ (W − S)`; the z components give two `θ6`, the x–y
//!    components `θ5`;
//! 3. `R03 = R06 R36ᵀ`, and `R03 = Rx(α0) Rz(θ1) Rx(α1) Rz(θ2) Rx(α2) Rz(θ3)` gives
//!    `cos θ2` from its (3, 3) entry (two solutions `±`), `θ1` from its third column and `θ3`
//!    from the rest.
//!
//! Up to 2 × 2 × 2 = 8 solutions per `θ7`; each is checked by forward kinematics and kept
//! within the joint limits (trying `q ± 2π` where a range is wider than a turn's half).
//!
//! Reference: Y. He, S. Liu, "Analytical inverse kinematics for Franka Emika Panda – a
//! geometrical solver for 7-DOF manipulators with unconventional design", ICCMA 2021 (the
//! same decomposition, written for Franka's frames; the steps above are written for any
//! table of this structure).

use crate::dh::{DhConvention, DhRow};
use crate::{Chain, Error, JointKind, Matrix3, Pose, Result, Vector3};

/// A solution's forward kinematics must reach the target to this (m, and rad per rotation
/// entry) to be returned.
pub const CHECK_TOLERANCE: f64 = 1e-9;

/// The step of the last joint in [`PandaSolver::reachable`]'s scan (rad).
pub const REACH_SCAN_STEP: f64 = 0.02;

/// Which root each step of the closed form took: an index 0–7, `elbow + 2·wrist + 4·shoulder`
/// (the `±acos` of `θ4`, the two `θ6`, the `±acos` of `θ2`). Along a self-motion curve the
/// branch stays the same away from singularities.
pub type PandaBranch = u8;

/// One closed-form solution at a given last-joint value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PandaSolution {
    /// Joint values (rad), within the joint limits.
    pub q: [f64; 7],
    /// Which roots were taken ([`PandaBranch`]).
    pub branch: PandaBranch,
    /// `(sin θᵢ, cos θᵢ)` of each DH angle `θᵢ = qᵢ + offsetᵢ`, as the solver derived them
    /// (for [`crate::Chain::jacobian_from_sincos_into`]: the Jacobian and the tool pose
    /// without sines and cosines of their own).
    pub sincos: [(f64, f64); 7],
}

/// One branch's solution at a given last-joint value, inside the limits or not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BranchSolution {
    /// The solution (its joints moved by whole turns towards their ranges).
    pub solution: PandaSolution,
    /// The smallest distance of a joint to its nearer limit (rad): ≥ 0 inside the limits,
    /// negative outside.
    pub margin: f64,
}

/// A closed-form solver prepared for one Panda-like chain (see the module docs).
#[derive(Debug, Clone)]
pub struct PandaSolver {
    rows: [DhRow; 7],
    base_inv: Pose,
    tip_inv: Pose,
    /// The shoulder point in the chain's base frame.
    shoulder: Vector3,
    /// The shoulder point in frame 3.
    shoulder_in3: Vector3,
    /// The wrist point in frame 4.
    wrist_in4: Vector3,
    /// `|w3|² = a + c cos θ4 + s sin θ4`.
    dist_coeffs: (f64, f64, f64),
    limits: [(f64, f64); 7],
    /// `Rx(αᵢ)` of each row.
    rot_x: [Matrix3; 7],
    /// `(sin αᵢ, cos αᵢ)` of each row.
    alpha_sc: [(f64, f64); 7],
    /// Each row's translation `Rx(αᵢ) (aᵢ, 0, dᵢ)`, the same for every joint value.
    translation: [Vector3; 7],
    chain: Chain,
}

impl PandaSolver {
    /// Prepares the solver for `chain`, with its current base and tool.
    ///
    /// # Errors
    /// [`Error::NotApplicable`] when the chain is not built from a modified-DH table of the
    /// structure in the module docs.
    ///
    /// # Examples
    /// ```
    /// use kinematics::ik::panda::PandaSolver;
    /// let panda = kinematics::preset::load("panda").unwrap();
    /// let solver = PandaSolver::new(&panda).unwrap();
    /// let q = [0.3, -0.5, 0.2, -2.0, 0.4, 1.8, 0.6];
    /// let target = panda.fk(&q).unwrap();
    /// let found = solver.solve(&target, q[6]);
    /// assert!(found.iter().any(|s| s.q.iter().zip(&q).all(|(a, b)| (a - b).abs() < 1e-9)));
    /// assert!(PandaSolver::new(&kinematics::preset::load("ur5e").unwrap()).is_err());
    /// ```
    pub fn new(chain: &Chain) -> Result<Self> {
        let na = |why: &str| Error::NotApplicable(format!("{}: {why}", chain.name()));
        if chain.dof() != 7 {
            return Err(na("needs exactly 7 joints"));
        }
        let dh = chain
            .dh()
            .ok_or_else(|| na("needs a modified-DH table (a chain from a URDF has none)"))?;
        if dh.convention != DhConvention::Modified {
            return Err(na("needs a modified-DH table"));
        }
        let rows: [DhRow; 7] = dh
            .rows
            .as_slice()
            .try_into()
            .map_err(|_| na("needs one DH row per joint"))?;
        const TOL: f64 = 1e-12;
        if rows.iter().any(|r| r.kind != JointKind::Revolute) {
            return Err(na("all joints must be revolute"));
        }
        if [rows[1].a, rows[1].d, rows[2].a, rows[5].a, rows[5].d]
            .iter()
            .any(|v| v.abs() > TOL)
        {
            return Err(na(
                "the first three axes must meet (a1 = d2 = a2 = 0) and joints 5 and 6 too (a5 = d6 = 0)",
            ));
        }
        if [1usize, 2, 5]
            .iter()
            .any(|&i| (rows[i].alpha.sin().abs() - 1.0).abs() > 1e-9)
        {
            return Err(na("α1, α2 and α5 must be ±90°"));
        }
        let at = |i: usize, theta: f64| {
            rows[i].transform(DhConvention::Modified, theta - rows[i].offset)
        };
        let shoulder = at(0, 0.0).translation.vector;
        let shoulder_in3 = at(2, 0.0).inverse().translation.vector;
        let wrist_in4 = at(4, 0.0).translation.vector;
        let d2 = |t4: f64| {
            ((at(3, t4) * nalgebra::Point3::from(wrist_in4)).coords - shoulder_in3).norm_squared()
        };
        let (f0, f90, f180) = (
            d2(0.0),
            d2(std::f64::consts::FRAC_PI_2),
            d2(std::f64::consts::PI),
        );
        let a = 0.5 * (f0 + f180);
        let limits = std::array::from_fn(|i| {
            chain.joints()[i]
                .limits
                .map_or((f64::NEG_INFINITY, f64::INFINITY), |l| (l.lower, l.upper))
        });
        Ok(Self {
            rows,
            base_inv: chain.base().inverse(),
            tip_inv: (dh.flange * chain.tool()).inverse(),
            shoulder,
            shoulder_in3,
            wrist_in4,
            dist_coeffs: (a, 0.5 * (f0 - f180), f90 - a),
            limits,
            rot_x: rows.map(|r| rot_x(r.alpha)),
            alpha_sc: rows.map(|r| libm::sincos(r.alpha)),
            translation: rows.map(|r| rot_x(r.alpha) * Vector3::new(r.a, 0.0, r.d)),
            chain: chain.clone(),
        })
    }

    /// The range of the last joint (the redundancy parameter), rad.
    pub fn last_joint_range(&self) -> (f64, f64) {
        self.limits[6]
    }

    /// Every solution within the joint limits that holds the tool at `target` (world frame)
    /// with the last joint at `q7`, in branch order.
    ///
    /// # Performance
    /// About 20 inverse-trigonometric calls and one forward kinematics per solution returned;
    /// no allocation beyond the returned list (capacity 8).
    pub fn solve(&self, target: &Pose, q7: f64) -> Vec<PandaSolution> {
        let mut out = Vec::with_capacity(8);
        self.solve_into(target, q7, &mut out);
        out
    }

    /// [`PandaSolver::solve`] appending to `out` (which is not cleared).
    pub fn solve_into(&self, target: &Pose, q7: f64, out: &mut Vec<PandaSolution>) {
        let mut all = [None; 8];
        self.branches(target, q7, &mut all);
        out.extend(
            all.iter()
                .flatten()
                .filter(|b| b.margin >= 0.0 && self.reaches(&b.solution.q, target))
                .map(|b| b.solution),
        );
    }

    /// Every branch's solution at `q7`, inside the joint limits or not: entry `b` holds branch
    /// `b` ([`PandaBranch`]) where its closed form exists (not checked by forward kinematics:
    /// [`PandaSolver::reaches`]), with how far inside the limits it is ([`BranchSolution::margin`]). Where a limit is crossed along the
    /// last joint, the margin changes sign: a search along `q7` finds the boundary.
    pub fn branches(&self, target: &Pose, q7: f64, out: &mut [Option<BranchSolution>; 8]) {
        self.branches_in(target, q7, 0xff, out);
    }

    /// Branch `b`'s solution at `q7` alone ([`PandaSolver::branches`], the other roots not
    /// computed).
    pub fn branch(&self, target: &Pose, q7: f64, b: PandaBranch) -> Option<BranchSolution> {
        let mut out = [None; 8];
        self.branches_in(target, q7, 1 << (b & 7), &mut out);
        out[usize::from(b & 7)]
    }

    /// [`PandaSolver::branches`] for the branches whose bit is set in `mask` (the others
    /// `None`).
    fn branches_in(&self, target: &Pose, q7: f64, mask: u8, out: &mut [Option<BranchSolution>; 8]) {
        *out = [None; 8];
        // Whether any branch wanted has these low bits (elbow; elbow and wrist).
        let wanted = |bits: usize, width: usize| {
            (0..8).any(|b| mask & (1 << b) != 0 && b & ((1 << width) - 1) == bits)
        };
        if !(q7 >= self.limits[6].0 - 1e-12 && q7 <= self.limits[6].1 + 1e-12) {
            return;
        }
        let rows = &self.rows;
        let rx = &self.rot_x;
        let t07 = self.base_inv * target * self.tip_inv;
        let theta7 = q7 + rows[6].offset;
        // A7 = (Rx(α6) Rz(θ7), t7): its inverse applied on the right.
        let sc7 = libm::sincos(theta7);
        let r7 = rx[6] * rot_z(sc7);
        let r06 = t07.rotation.matrix() * r7.transpose();
        let p6 = t07.translation.vector - r06 * self.translation[6];
        let sw = p6 - self.shoulder;
        // 1. θ4 from the shoulder–wrist distance.
        let (a, c, s) = self.dist_coeffs;
        let amp = c.hypot(s);
        if amp < 1e-12 {
            return;
        }
        let k4 = (sw.norm_squared() - a) / amp;
        if k4.abs() > 1.0 + 1e-12 {
            return;
        }
        let k4 = k4.clamp(-1.0, 1.0);
        let phi4 = libm::atan2(s, c);
        let acos4 = libm::acos(k4);
        let (sphi4, cphi4) = (s / amp, c / amp);
        let sacos4 = sin_of_cos(k4);
        let v6 = r06.transpose() * sw;
        let (sa5, ca5) = self.alpha_sc[5];
        let (sa1, ca1) = self.alpha_sc[1];
        let (sa2, ca2) = self.alpha_sc[2];
        let rho6 = (v6.x * v6.x + v6.y * v6.y).sqrt();
        if rho6 < 1e-12 {
            return;
        }
        let phi6 = libm::atan2(v6.y, v6.x);
        let phi6_sc = (v6.y / rho6, v6.x / rho6);
        let r03_left = rx[0].transpose() * r06;
        let elbows = [
            (phi4 + acos4, add((sphi4, cphi4), (sacos4, k4))),
            (phi4 - acos4, add((sphi4, cphi4), (-sacos4, k4))),
        ];
        for (elbow, (theta4, sc4)) in elbows.into_iter().enumerate() {
            if elbow == 1 && acos4 == 0.0 {
                break;
            }
            if !wanted(elbow, 1) {
                continue;
            }
            let r34 = rx[3] * rot_z(sc4);
            let w3 = r34 * self.wrist_in4 + self.translation[3] - self.shoulder_in3;
            let av = self.rot_x[4].transpose() * (r34.transpose() * w3);
            // 2. θ6, then θ5.
            let k6 = (av.z - ca5 * v6.z) / (sa5 * rho6);
            if k6.abs() > 1.0 + 1e-12 {
                continue;
            }
            let k6 = k6.clamp(-1.0, 1.0);
            let asin6 = libm::asin(k6);
            let casin6 = sin_of_cos(k6);
            let alpha_a = libm::atan2(av.y, av.x);
            let alpha_sc = unit(av.y, av.x);
            let wrists = [
                (asin6 - phi6, sub((k6, casin6), phi6_sc)),
                (
                    std::f64::consts::PI - asin6 - phi6,
                    sub((k6, -casin6), phi6_sc),
                ),
            ];
            for (wrist, (theta6, sc6)) in wrists.into_iter().enumerate() {
                if !wanted(elbow + 2 * wrist, 2) {
                    continue;
                }
                let r56 = rx[5] * rot_z(sc6);
                let cv = r56 * v6;
                let beta_sc = unit(cv.y, cv.x);
                let theta5 = alpha_a - libm::atan2(cv.y, cv.x);
                let sc5 = sub(alpha_sc, beta_sc);
                let r36 = r34 * rx[4] * rot_z(sc5) * r56;
                // 3. θ1, θ2, θ3 from R03.
                let r03 = r03_left * r36.transpose();
                let c2 = (ca2 * ca1 - r03[(2, 2)]) / (sa2 * sa1);
                if c2.abs() > 1.0 + 1e-9 {
                    continue;
                }
                let c2 = c2.clamp(-1.0, 1.0);
                let acos2 = libm::acos(c2);
                let sin2 = sin_of_cos(c2);
                let phi1 = libm::atan2(r03[(1, 2)], r03[(0, 2)]);
                let phi1_sc = unit(r03[(1, 2)], r03[(0, 2)]);
                for (shoulder, (theta2, s2)) in
                    [(acos2, sin2), (-acos2, -sin2)].into_iter().enumerate()
                {
                    if mask & (1 << (elbow + 2 * wrist + 4 * shoulder)) == 0 {
                        continue;
                    }
                    // The third column of R03 gives θ1, its third row θ3:
                    // e_zᵀ R03 = [g0 c3 + g1 s3, −g0 s3 + g1 c3, ·].
                    let ux = sa2 * s2;
                    let uy = -sa2 * c2 * ca1 - ca2 * sa1;
                    let theta1 = phi1 - libm::atan2(uy, ux);
                    let sc1 = sub(phi1_sc, unit(uy, ux));
                    let g0 = sa1 * s2;
                    let g1 = sa1 * c2 * ca2 + ca1 * sa2;
                    let (r20, r21) = (r03[(2, 0)], r03[(2, 1)]);
                    let (y3, x3) = (g1 * r20 - g0 * r21, g0 * r20 + g1 * r21);
                    let theta3 = libm::atan2(y3, x3);
                    let sincos = [sc1, (s2, c2), unit(y3, x3), sc4, sc5, sc6, sc7];
                    let thetas = [theta1, theta2, theta3, theta4, theta5, theta6, theta7];
                    let (q, margin) = self.nearest_limits(thetas);
                    let branch = elbow + 2 * wrist + 4 * shoulder;
                    out[branch] = Some(BranchSolution {
                        solution: PandaSolution {
                            q,
                            branch: branch as PandaBranch,
                            sincos,
                        },
                        margin,
                    });
                }
            }
        }
    }

    /// Whether some configuration within the joint limits holds the tool at `target`, to the
    /// resolution of a scan of the last joint every [`REACH_SCAN_STEP`] (both ends included):
    /// the first sample with a solution inside the limits that reaches the target answers.
    /// A set of feasible last-joint values narrower than the step can be missed.
    ///
    /// # Examples
    /// ```
    /// use kinematics::ik::panda::PandaSolver;
    /// let panda = kinematics::preset::load("panda").unwrap();
    /// let solver = PandaSolver::new(&panda).unwrap();
    /// let near = panda.fk(&[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]).unwrap();
    /// assert!(solver.reachable(&near));
    /// let mut far = near;
    /// far.translation.vector.x += 2.0;
    /// assert!(!solver.reachable(&far));
    /// ```
    pub fn reachable(&self, target: &Pose) -> bool {
        let (lo, hi) = self.limits[6];
        let steps = ((hi - lo) / REACH_SCAN_STEP).ceil().max(1.0) as usize;
        let mut out = [None; 8];
        (0..=steps).any(|k| {
            let q7 = if k == steps {
                hi
            } else {
                lo + (hi - lo) * k as f64 / steps as f64
            };
            self.branches(target, q7, &mut out);
            out.iter()
                .flatten()
                .any(|b| b.margin >= 0.0 && self.reaches(&b.solution.q, target))
        })
    }

    /// The joint values `θᵢ − offsetᵢ`, each moved by a whole turn where that brings it
    /// deeper inside its limits, and the smallest margin to a limit (negative: outside by
    /// that much); a value within 1e-12 outside is set on its limit.
    fn nearest_limits(&self, thetas: [f64; 7]) -> ([f64; 7], f64) {
        let mut q = [0.0; 7];
        let mut margin = f64::INFINITY;
        let tau = std::f64::consts::TAU;
        for i in 0..7 {
            let (lo, hi) = self.limits[i];
            let v = crate::wrap_angle(thetas[i] - self.rows[i].offset);
            let inside = |x: f64| (x - lo).min(hi - x);
            let (x, m) = [v, v + tau, v - tau]
                .into_iter()
                .map(|x| (x, inside(x)))
                .fold((v, inside(v)), |a, b| if b.1 > a.1 { b } else { a });
            q[i] = if m > -1e-12 && m < 0.0 {
                x.clamp(lo, hi)
            } else {
                x
            };
            margin = margin.min(if m > -1e-12 { m.max(0.0) } else { m });
        }
        (q, margin)
    }

    /// Whether the chain's forward kinematics at `q` is `target` to [`CHECK_TOLERANCE`]
    /// ([`PandaSolver::solve`] returns only such solutions; [`PandaSolver::branches`] leaves
    /// the check to its caller).
    pub fn reaches(&self, q: &[f64; 7], target: &Pose) -> bool {
        let Ok(reached) = self.chain.fk(q) else {
            return false;
        };
        let dp = (reached.translation.vector - target.translation.vector).amax();
        let dr = (reached.rotation.matrix() - target.rotation.matrix()).amax();
        dp <= CHECK_TOLERANCE && dr <= CHECK_TOLERANCE
    }
}

fn rot_x(a: f64) -> Matrix3 {
    let (s, c) = libm::sincos(a);
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// `Rz(θ)` from `(sin θ, cos θ)`.
fn rot_z((s, c): (f64, f64)) -> Matrix3 {
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// `(sin, cos)` of `a + b`.
fn add((sa, ca): (f64, f64), (sb, cb): (f64, f64)) -> (f64, f64) {
    (sa * cb + ca * sb, ca * cb - sa * sb)
}

/// `(sin, cos)` of `a − b`.
fn sub((sa, ca): (f64, f64), (sb, cb): (f64, f64)) -> (f64, f64) {
    (sa * cb - ca * sb, ca * cb + sa * sb)
}

/// `(sin, cos)` of `atan2(y, x)` (`(0, 1)` at the origin).
fn unit(y: f64, x: f64) -> (f64, f64) {
    let r = (x * x + y * y).sqrt();
    if r > 0.0 {
        (y / r, x / r)
    } else {
        (0.0, 1.0)
    }
}

/// `sin(acos c)` (= `cos(asin c)`) for `c` in [−1, 1].
fn sin_of_cos(c: f64) -> f64 {
    ((1.0 - c) * (1.0 + c)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_q(chain: &Chain, k: u64) -> Vec<f64> {
        let mut state = 0x9e37_79b9_7f4a_7c15u64.wrapping_mul(k + 1);
        chain
            .joints()
            .iter()
            .map(|j| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let u = (state >> 11) as f64 / (1u64 << 53) as f64;
                let l = j.limits.unwrap();
                l.lower + u * (l.upper - l.lower)
            })
            .collect()
    }

    /// From 500 random configurations: every solution reaches the target (checked inside,
    /// and again here), and the configuration the target came from is among them.
    #[test]
    fn recovers_the_source_configuration() {
        let panda = crate::preset::load("panda").unwrap();
        let solver = PandaSolver::new(&panda).unwrap();
        let mut counts = 0;
        for k in 0..500 {
            let q = random_q(&panda, k);
            let target = panda.fk(&q).unwrap();
            let found = solver.solve(&target, q[6]);
            counts += found.len();
            let mut all = [None; 8];
            solver.branches(&target, q[6], &mut all);
            for b in 0..8u8 {
                assert_eq!(solver.branch(&target, q[6], b), all[usize::from(b)]);
            }
            for s in &found {
                for (i, (sn, cs)) in s.sincos.iter().enumerate() {
                    let theta = s.q[i] + panda.joints()[i].offset;
                    assert!((sn - theta.sin()).abs() < 1e-9 && (cs - theta.cos()).abs() < 1e-9);
                }
                let (dp, dr) = crate::ik::pose_error(&target, &panda.fk(&s.q).unwrap());
                assert!(dp < 1e-8 && dr < 1e-8, "{dp} {dr}");
                assert!(panda.within_limits(&s.q, 0.0));
            }
            let nearest = found
                .iter()
                .map(|s| {
                    s.q.iter()
                        .zip(&q)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max)
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-7,
                "config {k}: {q:?} not recovered ({nearest}), {found:?}"
            );
        }
        assert!(counts > 500);
    }

    /// With a base and a tool around the table, and at the singular configurations of the
    /// structure (θ2 = 0: joints 1 and 3 aligned; θ6 = 0; the elbow stretched, θ4 at its
    /// upper limit): every solution returned reaches the target, none is NaN, and away from
    /// the aligned shoulder the source configuration is among them.
    #[test]
    fn base_tool_and_singular_configurations() {
        let base = Pose::from_parts(
            nalgebra::Translation3::new(0.3, -0.2, 0.7),
            nalgebra::Rotation3::from_euler_angles(0.2, -0.1, 1.0),
        );
        let tool = Pose::from_parts(
            nalgebra::Translation3::new(0.0, 0.05, 0.12),
            nalgebra::Rotation3::from_euler_angles(0.0, 0.3, -0.785),
        );
        let panda = crate::preset::load("panda")
            .unwrap()
            .with_base(base)
            .with_tool(tool);
        let solver = PandaSolver::new(&panda).unwrap();
        let limits: Vec<_> = panda.joints().iter().map(|j| j.limits.unwrap()).collect();
        let cases = [
            ([0.3, -0.5, 0.2, -2.0, 0.4, 1.8, 0.6], true),
            ([0.3, 0.0, 0.2, -2.0, 0.4, 1.8, 0.6], false),
            ([0.3, -0.5, 0.2, -2.0, 0.4, 0.0, 0.6], true),
            ([0.3, -0.5, 0.2, limits[3].upper, 0.4, 1.8, 0.6], true),
            ([-2.8, 1.7, 2.8, -3.0, -2.8, 3.7, 2.8], true),
        ];
        for (q, recovered) in cases {
            let target = panda.fk(&q).unwrap();
            let found = solver.solve(&target, q[6]);
            for s in &found {
                assert!(s.q.iter().all(|v| v.is_finite()));
                let (dp, dr) = crate::ik::pose_error(&target, &panda.fk(&s.q).unwrap());
                assert!(dp < 1e-8 && dr < 1e-8, "{q:?}: {dp} {dr}");
            }
            if recovered {
                let nearest = found
                    .iter()
                    .map(|s| {
                        s.q.iter()
                            .zip(&q)
                            .map(|(a, b)| (a - b).abs())
                            .fold(0.0, f64::max)
                    })
                    .fold(f64::INFINITY, f64::min);
                assert!(nearest < 1e-6, "{q:?} not recovered ({nearest}): {found:?}");
            }
        }
    }

    /// Chains without the structure are refused with the reason: a UR, a Panda read from its
    /// URDF (no DH table to read), a Panda whose shoulder axes do not meet.
    #[test]
    fn other_chains_are_refused() {
        let ur = crate::preset::load("ur5e").unwrap();
        assert!(PandaSolver::new(&ur)
            .unwrap_err()
            .to_string()
            .contains("7 joints"));
        let (xml, root, tip) = crate::preset::urdf("panda").unwrap();
        let from_urdf = crate::urdf::parse(xml, "panda.urdf", root, tip).unwrap();
        assert!(PandaSolver::new(&from_urdf)
            .unwrap_err()
            .to_string()
            .contains("modified-DH"));
        let panda = crate::preset::load("panda").unwrap();
        let mut table = panda.dh().unwrap().clone();
        table.rows[2].a = 0.01;
        let moved = Chain::from_dh("moved", table).unwrap();
        assert!(PandaSolver::new(&moved)
            .unwrap_err()
            .to_string()
            .contains("meet"));
    }
}
