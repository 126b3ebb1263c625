//! Forward kinematics, the link frames and the world-frame Jacobian: one walk down the chain.

use super::steps::{apply_motion, apply_origin, Motion, SINCOS_BATCH};
use super::Chain;
use crate::{Error, JointKind, Matrix6xX, Pose, Result, Vector3};

impl Chain {
    /// Forward kinematics: the pose of the tool frame in the world frame.
    ///
    /// # Behavior
    /// `base · Π_i (origin_i · motion_i(q_i)) · flange · tool` (the toolbox's `fkine`).
    ///
    /// # Returns
    /// [`Error::JointCount`] when `q.len() != dof()`.
    ///
    /// # Performance
    /// No allocation; one `sin_cos`, one pose product and a two-column turn per joint.
    #[inline]
    pub fn fk(&self, q: &[f64]) -> Result<Pose> {
        if q.len() != self.joints.len() {
            return Err(Error::JointCount {
                expected: self.joints.len(),
                got: q.len(),
            });
        }
        Ok(self.end_pose(q))
    }

    /// The loop of [`Chain::fk`], for a `q` whose length has been checked.
    #[inline]
    fn end_pose(&self, q: &[f64]) -> Pose {
        self.with_tip(self.walk(q, None, |_, _| {}, |_, _| {}))
    }

    /// `last · flange · tool`, through the tip's [`OriginStep`].
    #[inline(always)]
    pub(crate) fn with_tip(&self, mut last: Pose) -> Pose {
        apply_origin(&mut last, &self.tip, self.tip_step);
        last
    }

    /// Walks the chain for a `q` whose length has been checked: for each joint `i`, its frame
    /// before its motion (`base · origin_1 · motion_1 ⋯ origin_i`: the joint's axis frame) goes
    /// to `at_axis(i, ·)`, the frame after it to `moved(i, ·)`; returns the last moved frame.
    ///
    /// The sines and cosines are taken [`SINCOS_BATCH`] joints at a time before the products
    /// (`libm::sincos`: one argument reduction for both), or from `known_sincos` when the caller
    /// has them (`(sin, cos)` of `q_i + offset_i` for each joint, checked in length).
    #[inline(always)]
    pub(crate) fn walk(
        &self,
        q: &[f64],
        known_sincos: Option<&[(f64, f64)]>,
        mut at_axis: impl FnMut(usize, &Pose),
        mut moved: impl FnMut(usize, &Pose),
    ) -> Pose {
        let n = q.len();
        let mut t = self.root;
        let mut start = 0;
        while start < n {
            let end = (start + SINCOS_BATCH).min(n);
            let mut sc = [(0.0, 1.0); SINCOS_BATCH];
            if known_sincos.is_none() {
                for i in start..end {
                    if self.steps[i].1 == Motion::AboutZ {
                        sc[i - start] = libm::sincos(q[i] + self.joints[i].offset);
                    }
                }
            }
            for i in start..end {
                let (origin, motion) = self.steps[i];
                let j = &self.joints[i];
                if i > 0 {
                    apply_origin(&mut t, &j.origin, origin);
                }
                at_axis(i, &t);
                // The caller's own (no copy of them into the batch).
                let sincos = match known_sincos {
                    Some(known) => known[i],
                    None => sc[i - start],
                };
                apply_motion(&mut t, j, motion, sincos, q[i]);
                moved(i, &t);
            }
            start = end;
        }
        t
    }

    /// Every frame along the chain, for drawing and collision checks.
    ///
    /// # Returns
    /// `dof() + 2` poses in the world frame: index 0 the base, index `i` (1 ≤ i ≤ n) the
    /// moving frame of joint `i` (its origin lies on joint `i`'s axis; for a standard-DH
    /// chain it is DH frame `i − 1` turned by θ_i), index `n + 1` the tool frame (equal to
    /// [`Chain::fk`]). Segments between consecutive origins are the links to draw.
    pub fn link_frames(&self, q: &[f64]) -> Result<Vec<Pose>> {
        self.check_len(q)?;
        let mut frames = Vec::with_capacity(self.joints.len() + 2);
        frames.push(self.base);
        let last = self.walk(q, None, |_, _| {}, |_, t| frames.push(*t));
        frames.push(self.with_tip(last));
        Ok(frames)
    }

    /// World-frame geometric Jacobian (the toolbox's `jacob0`), allocating the result.
    ///
    /// See [`Chain::jacobian_into`].
    pub fn jacobian(&self, q: &[f64]) -> Result<Matrix6xX> {
        let mut j = Matrix6xX::zeros(self.joints.len());
        self.jacobian_into(q, &mut j)?;
        Ok(j)
    }

    /// World-frame geometric Jacobian written into `out`, which must be 6 × dof.
    ///
    /// # Behavior
    /// Column `i` is `[z_i × (p_e − p_i); z_i]` for a revolute joint and `[z_i; 0]` for a
    /// prismatic one, where `z_i` is joint `i`'s axis and `p_i` its origin in the world frame
    /// and `p_e` the tool-frame origin. Linear rows first (docs/models.md §1).
    ///
    /// # Returns
    /// The tool pose (the same as [`Chain::fk`]), computed in the same pass.
    ///
    /// # Performance
    /// One pass over the joints, no allocation.
    pub fn jacobian_into(&self, q: &[f64], out: &mut Matrix6xX) -> Result<Pose> {
        self.jacobian_walk(q, None, out)
    }

    /// [`Chain::jacobian_into`] with the sines and cosines of the joint angles already known:
    /// `sincos[i]` is `(sin, cos)` of `q[i] + offset_i` (what a closed-form solver such as
    /// [`crate::ik::ur::UrSolver`] derives on its way, [`crate::ik::ur::UrSolution::sincos`]);
    /// the entries of joints that do not turn about their z axis are not read. The same
    /// Jacobian, without its sine/cosine evaluations.
    ///
    /// # Returns
    /// The tool pose; [`Error::JointCount`] when `q`, `sincos` or `out` does not have `dof()`
    /// entries.
    ///
    /// # Examples
    /// ```
    /// use kinematics::{preset, Matrix6xX};
    /// let ur5e = preset::load("ur5e").unwrap();
    /// let q = [0.3, -1.2, 1.4, -0.9, 1.1, 0.4];
    /// let offsets: Vec<f64> = ur5e.joints().iter().map(|j| j.offset).collect();
    /// let sc: Vec<(f64, f64)> = q.iter().zip(&offsets).map(|(v, o)| (v + o).sin_cos()).collect();
    /// let (mut a, mut b) = (Matrix6xX::zeros(6), Matrix6xX::zeros(6));
    /// ur5e.jacobian_into(&q, &mut a).unwrap();
    /// ur5e.jacobian_from_sincos_into(&q, &sc, &mut b).unwrap();
    /// assert!((a - b).norm() < 1e-14);
    /// ```
    pub fn jacobian_from_sincos_into(
        &self,
        q: &[f64],
        sincos: &[(f64, f64)],
        out: &mut Matrix6xX,
    ) -> Result<Pose> {
        if sincos.len() != self.joints.len() {
            return Err(Error::JointCount {
                expected: self.joints.len(),
                got: sincos.len(),
            });
        }
        self.jacobian_walk(q, Some(sincos), out)
    }

    #[inline(always)]
    fn jacobian_walk(
        &self,
        q: &[f64],
        known_sincos: Option<&[(f64, f64)]>,
        out: &mut Matrix6xX,
    ) -> Result<Pose> {
        self.check_len(q)?;
        if out.ncols() != self.joints.len() {
            return Err(Error::JointCount {
                expected: self.joints.len(),
                got: out.ncols(),
            });
        }
        // Column-major 6 × n: joint i's column is `data[6i..6i + 6]`.
        let data = out.as_mut_slice();
        let last = self.walk(
            q,
            known_sincos,
            |i, t| {
                let m = t.rotation.matrix();
                // A joint about its local z: the axis is the frame's third column (what the
                // product with e_z gives, to the bit).
                let z = if self.steps[i].1 == Motion::AboutZ {
                    Vector3::new(m[(0, 2)], m[(1, 2)], m[(2, 2)])
                } else {
                    t.rotation * self.joints[i].axis.into_inner()
                };
                let p = t.translation.vector;
                // Store joint origin (linear rows) and axis (angular rows); fixed up below.
                let col = &mut data[6 * i..6 * i + 6];
                col[..3].copy_from_slice(p.as_slice());
                col[3..].copy_from_slice(z.as_slice());
            },
            |_, _| {},
        );
        let end = self.with_tip(last);
        let pe = end.translation.vector;
        for (col, j) in data.chunks_exact_mut(6).zip(&self.joints) {
            let z = Vector3::new(col[3], col[4], col[5]);
            match j.kind {
                JointKind::Revolute => {
                    let p = Vector3::new(col[0], col[1], col[2]);
                    col[..3].copy_from_slice(z.cross(&(pe - p)).as_slice());
                }
                JointKind::Prismatic => {
                    col[..3].copy_from_slice(z.as_slice());
                    col[3..].fill(0.0);
                }
            }
        }
        Ok(end)
    }
}
