//! The serial [`Chain`]: plain data, and forward kinematics and Jacobians as pure functions of it.

use crate::dh::{rot_x, rot_z, trans};
use crate::geometry::{LinkSolid, Point3, Shape, Solid};
use crate::{
    DhConvention, DhTable, Error, Joint, JointKind, JointLimits, Matrix3, Matrix6xX, Pose, Result,
    Rotation3, Translation3, Vector3,
};

/// Largest number of joints a chain may have (keeps the hot paths free of heap allocation).
pub const MAX_DOF: usize = 32;

/// A serial kinematic chain: base transform, joints, flange and tool.
///
/// The end pose for joint values `q` is
/// `base · Π_i (origin_i · motion_i(q_i + offset_i)) · flange · tool`,
/// expressed in the world frame (for a station: the patient frame, docs/models.md §1).
///
/// A `Chain` is plain data with no interior mutability: share it across threads
/// by reference, clone it to change it. All kinematics are pure functions of
/// `(&Chain, q)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    name: String,
    joints: Vec<Joint>,
    flange: Pose,
    base: Pose,
    tool: Pose,
    /// `flange · tool`, kept in step by every setter (one product less per FK).
    tip: Pose,
    /// How `tip` is applied (derived from it, see [`OriginStep`]).
    tip_step: OriginStep,
    /// `base · origin_1`, kept in step by every setter (one product less per FK).
    root: Pose,
    dh: Option<DhTable>,
    /// Collision solids attached to the link frames (empty unless set).
    geometry: Vec<LinkSolid>,
    /// How each joint's origin and motion are applied ([`OriginStep`], [`Motion`]; derived
    /// from `joints`).
    steps: Vec<(OriginStep, Motion)>,
}

/// How a joint moves, decided once per chain rather than once per FK.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Motion {
    /// Revolute about its local z axis (every DH joint): two columns turn by one sine/cosine.
    AboutZ,
    /// Revolute about another axis.
    Revolute,
    /// Prismatic along its axis.
    Prismatic,
}

impl Motion {
    fn of(j: &Joint) -> Self {
        let a = j.axis;
        match j.kind {
            JointKind::Revolute if a.x == 0.0 && a.y == 0.0 && a.z == 1.0 => Motion::AboutZ,
            JointKind::Revolute => Motion::Revolute,
            JointKind::Prismatic => Motion::Prismatic,
        }
    }
}

/// The sines and cosines of a walk along the chain are computed this many joints at a time,
/// ahead of the matrix products: no pose is spilled around a call in the products' loop.
const SINCOS_BATCH: usize = 8;

fn steps_of(joints: &[Joint]) -> Vec<(OriginStep, Motion)> {
    joints
        .iter()
        .map(|j| (OriginStep::of(&j.origin), Motion::of(j)))
        .collect()
}

/// How a joint's fixed origin transform is applied in the FK loop: a rotation about x (every
/// DH origin: `Rx(α)` with its translation) costs 12 flops for the rotation instead of a full
/// 3 × 3 product, a quarter turn about x (α = ±90°, the most common DH twist) or no rotation
/// (α = 0) none; any other origin takes the general product. Derived from the joints, never
/// set on its own. Its translation goes through a [`Shift`].
///
/// Plain data with a fixed layout and both numbers always set, on purpose: the compiler may
/// load `c` and `s` as one pair of lanes in any branch. As an enum with the numbers inside its
/// variants, a quarter turn's pair took in the tag of its `Shift` and padding, which reads as a
/// denormal number; multiplied in the unused lane, each such product cost a microcode assist
/// of ≈ 150 cycles (FK at 220 ns instead of 75 in builds that did it, the Jacobian walk of a
/// station evaluation 4 % slower; none with the processor set to flush denormals, which showed
/// the cause).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C)]
struct OriginStep {
    turn: Turn,
    shift: Shift,
    /// `cos α` of the turn about x (1 without one, 0 for a quarter turn).
    c: f64,
    /// `sin α` of the turn about x (0 without one, ±1 for a quarter turn).
    s: f64,
}

/// The rotation of an origin, as an [`OriginStep`] applies it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Turn {
    /// The identity: only the origin's translation moves the frame.
    None,
    /// `Rx(±90°)`: `s` = ±1 and `c` = 0 (`cos α` below 10⁻¹⁵: the rounding of cos(π/2) in
    /// floating point, 6·10⁻¹⁷, is taken as the exact zero it stands for).
    QuarterX,
    /// `Rx` with `cos α = c`, `sin α = s` (its first row and column are exactly `e_x`).
    AboutX,
    /// Any other origin: the full product.
    General,
}

/// Which components of an origin's translation `o` are non-zero: a DH origin's is `(a, 0, d)`,
/// and on most joints `a` or `d` is 0 too. `p += R·o` then takes the columns of `R` that a
/// non-zero component multiplies (3 products for one, 6 for two, instead of 9; the sum skips
/// only exact zeros, so it is the same number).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shift {
    /// `o = 0`.
    None,
    /// Only `o.x`.
    X,
    /// Only `o.z`.
    Z,
    /// `o.x` and `o.z`.
    Xz,
    /// Any other.
    Any,
}

impl Shift {
    fn of(o: &Vector3) -> Self {
        match (o.x != 0.0, o.y != 0.0, o.z != 0.0) {
            (false, false, false) => Shift::None,
            (true, false, false) => Shift::X,
            (false, false, true) => Shift::Z,
            (true, false, true) => Shift::Xz,
            _ => Shift::Any,
        }
    }
}

impl OriginStep {
    fn of(origin: &Pose) -> Self {
        let m = origin.rotation.matrix();
        let about_x = m[(0, 0)] == 1.0
            && m[(1, 0)] == 0.0
            && m[(2, 0)] == 0.0
            && m[(0, 1)] == 0.0
            && m[(0, 2)] == 0.0
            && m[(1, 1)] == m[(2, 2)]
            && m[(2, 1)] == -m[(1, 2)];
        let step = |turn, c, s| OriginStep {
            turn,
            shift: Shift::of(&origin.translation.vector),
            c,
            s,
        };
        if !about_x {
            return step(Turn::General, 1.0, 0.0);
        }
        let (c, s) = (m[(1, 1)], m[(2, 1)]);
        if c == 1.0 && s == 0.0 {
            step(Turn::None, 1.0, 0.0)
        } else if c.abs() < 1e-15 && (s.abs() - 1.0).abs() < 1e-15 {
            step(Turn::QuarterX, 0.0, s.signum())
        } else {
            step(Turn::AboutX, c, s)
        }
    }
}

/// `t ← t · origin`, through `step` (see [`OriginStep`]).
#[inline(always)]
fn apply_origin(t: &mut Pose, origin: &Pose, step: OriginStep) {
    let OriginStep { turn, shift, c, s } = step;
    if turn == Turn::General {
        *t *= *origin;
        return;
    }
    let o = origin.translation.vector;
    let m = t.rotation.matrix_mut_unchecked();
    let p = &mut t.translation.vector;
    match shift {
        Shift::None => {}
        Shift::X => {
            for r in 0..3 {
                p[r] += m[(r, 0)] * o.x;
            }
        }
        Shift::Z => {
            for r in 0..3 {
                p[r] += m[(r, 2)] * o.z;
            }
        }
        Shift::Xz => {
            for r in 0..3 {
                p[r] += m[(r, 0)] * o.x + m[(r, 2)] * o.z;
            }
        }
        Shift::Any => {
            for r in 0..3 {
                p[r] += m[(r, 0)] * o.x + m[(r, 1)] * o.y + m[(r, 2)] * o.z;
            }
        }
    }
    match turn {
        Turn::QuarterX => {
            for r in 0..3 {
                let (y, z) = (m[(r, 1)], m[(r, 2)]);
                m[(r, 1)] = z * s;
                m[(r, 2)] = -y * s;
            }
        }
        Turn::AboutX => {
            for r in 0..3 {
                let (y, z) = (m[(r, 1)], m[(r, 2)]);
                m[(r, 1)] = y * c + z * s;
                m[(r, 2)] = z * c - y * s;
            }
        }
        Turn::None | Turn::General => {}
    }
}

impl Chain {
    /// Builds a chain from joints already in folded form.
    ///
    /// # Arguments
    /// * `joints` — base to tip; each origin relative to the previous joint's moving frame.
    /// * `flange` — fixed transform after the last joint.
    ///
    /// # Returns
    /// An error when there are no joints, more than [`MAX_DOF`], or a non-finite transform.
    pub fn from_joints(name: impl Into<String>, joints: Vec<Joint>, flange: Pose) -> Result<Self> {
        let name = name.into();
        if joints.is_empty() {
            return Err(Error::InvalidChain(format!("{name}: no movable joint")));
        }
        if joints.len() > MAX_DOF {
            return Err(Error::InvalidChain(format!(
                "{name}: {} joints, at most {MAX_DOF} supported",
                joints.len()
            )));
        }
        for j in &joints {
            if !pose_is_finite(&j.origin)
                || !j.offset.is_finite()
                || !j.axis.iter().all(|v| v.is_finite())
            {
                return Err(Error::InvalidChain(format!(
                    "{name}: joint '{}' has a non-finite origin, axis or offset",
                    j.name
                )));
            }
        }
        if !pose_is_finite(&flange) {
            return Err(Error::InvalidChain(format!(
                "{name}: non-finite flange transform"
            )));
        }
        Ok(Self {
            name,
            flange,
            base: Pose::identity(),
            tool: Pose::identity(),
            tip: flange,
            tip_step: OriginStep::of(&flange),
            root: joints[0].origin,
            steps: steps_of(&joints),
            joints,
            dh: None,
            geometry: Vec::new(),
        })
    }

    /// Builds a chain from a DH table (standard or modified convention, see [`crate::dh`]).
    ///
    /// Joints are named `q1 … qn`, unlimited; set names and limits with
    /// [`Chain::set_joint_name`] and [`Chain::set_limits`]. The table is kept, so that
    /// closed-form solvers can recognise the structure ([`Chain::dh`]).
    pub fn from_dh(name: impl Into<String>, table: DhTable) -> Result<Self> {
        let mut joints = Vec::with_capacity(table.rows.len());
        // `carry` is the fixed part of the previous row that comes after its motion.
        let mut carry = Pose::identity();
        for (i, row) in table.rows.iter().enumerate() {
            let (origin, offset, post) = match (table.convention, row.kind) {
                (DhConvention::Standard, JointKind::Revolute) => (
                    carry,
                    row.offset,
                    trans(0.0, 0.0, row.d) * trans(row.a, 0.0, 0.0) * rot_x(row.alpha),
                ),
                (DhConvention::Standard, JointKind::Prismatic) => (
                    carry * rot_z(row.theta) * trans(0.0, 0.0, row.d),
                    row.offset,
                    trans(row.a, 0.0, 0.0) * rot_x(row.alpha),
                ),
                (DhConvention::Modified, JointKind::Revolute) => (
                    carry * rot_x(row.alpha) * trans(row.a, 0.0, 0.0),
                    row.offset,
                    trans(0.0, 0.0, row.d),
                ),
                (DhConvention::Modified, JointKind::Prismatic) => (
                    carry
                        * rot_x(row.alpha)
                        * trans(row.a, 0.0, 0.0)
                        * rot_z(row.theta)
                        * trans(0.0, 0.0, row.d),
                    row.offset,
                    Pose::identity(),
                ),
            };
            joints.push(Joint {
                name: format!("q{}", i + 1),
                kind: row.kind,
                origin,
                axis: Vector3::z_axis(),
                offset,
                limits: None,
                max_effort: None,
            });
            carry = post;
        }
        let mut chain = Self::from_joints(name, joints, carry * table.flange)?;
        chain.dh = Some(table);
        Ok(chain)
    }

    /// The chain's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Number of joints (degrees of freedom).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joints, base to tip.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The DH table the chain was built from, if it was built from one.
    pub fn dh(&self) -> Option<&DhTable> {
        self.dh.as_ref()
    }

    /// Pose of the chain's base in the world frame.
    pub fn base(&self) -> &Pose {
        &self.base
    }

    /// Fixed transform after the last joint (flange), before the tool.
    pub fn flange(&self) -> &Pose {
        &self.flange
    }

    /// Tool transform, relative to the flange.
    pub fn tool(&self) -> &Pose {
        &self.tool
    }

    /// Sets the base pose.
    pub fn set_base(&mut self, base: Pose) {
        self.base = base;
        self.root = base * self.joints[0].origin;
    }

    /// Sets the tool transform.
    pub fn set_tool(&mut self, tool: Pose) {
        self.tool = tool;
        self.tip = self.flange * tool;
        self.tip_step = OriginStep::of(&self.tip);
    }

    /// The chain with another base pose.
    pub fn with_base(mut self, base: Pose) -> Self {
        self.set_base(base);
        self
    }

    /// The chain with another tool transform.
    pub fn with_tool(mut self, tool: Pose) -> Self {
        self.set_tool(tool);
        self
    }

    /// Renames the chain.
    pub fn set_name(&mut self, name: impl Into<String>) {
        self.name = name.into();
    }

    /// Renames joint `index`. Does nothing for an index out of range.
    pub fn set_joint_name(&mut self, index: usize, name: impl Into<String>) {
        if let Some(j) = self.joints.get_mut(index) {
            j.name = name.into();
        }
    }

    /// Sets the limits of joint `index`. Does nothing for an index out of range.
    pub fn set_limits(&mut self, index: usize, limits: Option<JointLimits>) {
        if let Some(j) = self.joints.get_mut(index) {
            j.limits = limits;
        }
    }

    /// Sets the effort (torque or force) limit of joint `index`. Does nothing for an index out of range.
    pub fn set_max_effort(&mut self, index: usize, effort: Option<f64>) {
        if let Some(j) = self.joints.get_mut(index) {
            j.max_effort = effort;
        }
    }

    /// Checks that `q` has one value per joint and that every value is finite.
    pub fn check_q(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.joints.len() {
            return Err(Error::JointCount {
                expected: self.joints.len(),
                got: q.len(),
            });
        }
        if let Some(i) = q.iter().position(|v| !v.is_finite()) {
            return Err(Error::InvalidValue {
                field: format!("joint {} ({})", i + 1, self.joints[i].name),
                reason: "not a finite number".into(),
            });
        }
        Ok(())
    }

    /// Whether every joint value lies within its limits (with tolerance `tol`).
    pub fn within_limits(&self, q: &[f64], tol: f64) -> bool {
        q.len() == self.joints.len()
            && self
                .joints
                .iter()
                .zip(q)
                .all(|(j, &v)| j.within_limits(v, tol))
    }

    /// Clamps every joint value into its limits, in place.
    pub fn clamp_to_limits(&self, q: &mut [f64]) {
        for (j, v) in self.joints.iter().zip(q.iter_mut()) {
            if let Some(l) = j.limits {
                *v = l.clamp(*v);
            }
        }
    }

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
    fn with_tip(&self, mut last: Pose) -> Pose {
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
    fn walk(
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

    /// The mirror image of the chain in the sagittal plane `x = 0` of its world frame.
    ///
    /// # Behavior
    /// Every transform `T` becomes `S·T·S` with `S = diag(−1, 1, 1)`; revolute axes become
    /// `−S·axis` so that the same joint values give the mirrored pose
    /// (`fk_mirrored(q) = S·fk(q)·S`), and joint limits keep their anatomical meaning.
    /// Used for the patient's left arm. The DH table is dropped (a mirrored chain is no
    /// longer a right-handed DH chain).
    pub fn mirrored(&self) -> Chain {
        let s = Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0));
        let mirror = |p: &Pose| -> Pose {
            let r = s * p.rotation.into_inner() * s;
            let rot = Rotation3::from_matrix_unchecked(r);
            Pose::from_parts(Translation3::from(s * p.translation.vector), rot)
        };
        let joints = self
            .joints
            .iter()
            .map(|j| {
                let a = s * j.axis.into_inner();
                let axis = match j.kind {
                    JointKind::Revolute => -a,
                    JointKind::Prismatic => a,
                };
                Joint {
                    origin: mirror(&j.origin),
                    axis: crate::UnitVector3::new_normalize(axis),
                    ..j.clone()
                }
            })
            .collect();
        let flange = mirror(&self.flange);
        let tool = mirror(&self.tool);
        let base = mirror(&self.base);
        let tip = flange * tool;
        let joints: Vec<Joint> = joints;
        Chain {
            name: self.name.clone(),
            root: base * joints[0].origin,
            steps: steps_of(&joints),
            joints,
            flange,
            base,
            tool,
            tip,
            tip_step: OriginStep::of(&tip),
            dh: None,
            geometry: self
                .geometry
                .iter()
                .map(|g| LinkSolid {
                    link: g.link,
                    hand_contact: g.hand_contact,
                    solid: Solid {
                        name: g.solid.name.clone(),
                        pose: mirror(&g.solid.pose),
                        shape: mirror_shape(&g.solid.shape, &s),
                    },
                })
                .collect(),
        }
    }

    /// The collision solids attached to the links (see [`crate::geometry`]).
    pub fn geometry(&self) -> &[LinkSolid] {
        &self.geometry
    }

    /// Sets the collision solids.
    ///
    /// # Returns
    /// [`Error::InvalidChain`] when a solid's `link` is not an index of
    /// [`Chain::link_frames`] (0 ..= dof + 1).
    pub fn set_geometry(&mut self, geometry: Vec<LinkSolid>) -> Result<()> {
        let last = self.joints.len() + 1;
        if let Some(g) = geometry.iter().find(|g| g.link > last) {
            return Err(Error::InvalidChain(format!(
                "{}: solid '{}' is on link {}, the chain's frames run 0..={last}",
                self.name, g.solid.name, g.link
            )));
        }
        self.geometry = geometry;
        Ok(())
    }

    fn check_len(&self, q: &[f64]) -> Result<()> {
        if q.len() != self.joints.len() {
            return Err(Error::JointCount {
                expected: self.joints.len(),
                got: q.len(),
            });
        }
        Ok(())
    }
}

/// Applies joint `j`'s motion for value `v` to `t` in place: `t ← t · motion(v + offset)`,
/// `sc` the sine and cosine of `v + offset` for an [`Motion::AboutZ`] joint.
///
/// A revolute joint about its local z axis (every DH joint) turns two columns of the rotation
/// matrix (12 flops) instead of a full matrix product.
#[inline(always)]
fn apply_motion(t: &mut Pose, j: &Joint, motion: Motion, (s, c): (f64, f64), v: f64) {
    match motion {
        Motion::AboutZ => {
            let m = t.rotation.matrix_mut_unchecked();
            for r in 0..3 {
                let (x, y) = (m[(r, 0)], m[(r, 1)]);
                m[(r, 0)] = c * x + s * y;
                m[(r, 1)] = c * y - s * x;
            }
        }
        Motion::Revolute => t.rotation *= Rotation3::from_axis_angle(&j.axis, v + j.offset),
        Motion::Prismatic => {
            t.translation.vector += t.rotation * (j.axis.into_inner() * (v + j.offset));
        }
    }
}

/// A shape seen in a mirror `s` (`diag(−1, 1, 1)`): the points of capsules and hulls flip; balls,
/// z-axis cylinders and centred boxes are their own mirror images.
fn mirror_shape(shape: &Shape, s: &Matrix3) -> Shape {
    let flip = |p: &Point3| Point3::from(s * p.coords);
    match shape {
        Shape::Capsule { a, b, radius } => Shape::Capsule {
            a: flip(a),
            b: flip(b),
            radius: *radius,
        },
        Shape::ConvexHull { points } => Shape::ConvexHull {
            points: points.iter().map(flip).collect(),
        },
        other => other.clone(),
    }
}

fn pose_is_finite(p: &Pose) -> bool {
    p.translation.vector.iter().all(|v| v.is_finite())
        && p.rotation.matrix().iter().all(|v| v.is_finite())
}
