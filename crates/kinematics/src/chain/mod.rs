//! The serial [`Chain`]: plain data, and forward kinematics and Jacobians as pure functions of it.
//!
//! * this module — the chain's data, its constructors and accessors;
//! * `steps` — how each joint's origin and motion are applied, decided once per chain;
//! * `walk` — forward kinematics, the link frames and the world-frame Jacobian;
//! * `mirror` — the chain's mirror image (the patient's left arm).

use crate::dh::{rot_x, rot_z, trans};
use crate::geometry::LinkSolid;
use crate::inertial::Inertial;
use crate::{DhConvention, DhTable, Error, Joint, JointKind, JointLimits, Pose, Result, Vector3};

mod mirror;
mod steps;
mod walk;

use steps::{steps_of, Motion, OriginStep};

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
    /// Mass properties of the moving links: index `i` is link frame `i + 1` (the body moved
    /// by joint `i + 1`), in that frame; empty when the chain has none.
    inertials: Vec<Inertial>,
    /// A payload at the tool (the handle, what it holds), in the tool frame.
    payload: Inertial,
    /// How each joint's origin and motion are applied ([`OriginStep`], [`Motion`]; derived
    /// from `joints`).
    steps: Vec<(OriginStep, Motion)>,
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
            inertials: Vec::new(),
            payload: Inertial::ZERO,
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
    /// The moving links' mass properties (index `i`: link frame `i + 1`), `None` when the
    /// chain has none (dynamics then cannot be computed).
    pub fn inertials(&self) -> Option<&[Inertial]> {
        (!self.inertials.is_empty()).then_some(&self.inertials[..])
    }

    /// Sets the moving links' mass properties, one per joint (index `i`: link frame `i + 1`, in
    /// that frame); an empty list removes them.
    ///
    /// # Errors
    /// [`Error::InvalidChain`] for a list whose length is neither 0 nor the number of joints.
    pub fn set_inertials(&mut self, inertials: Vec<Inertial>) -> Result<()> {
        if !inertials.is_empty() && inertials.len() != self.joints.len() {
            return Err(Error::InvalidChain(format!(
                "{}: {} inertials for {} joints",
                self.name,
                inertials.len(),
                self.joints.len()
            )));
        }
        self.inertials = inertials;
        Ok(())
    }

    /// The payload at the tool (in the tool frame; [`Inertial::ZERO`] by default).
    pub fn payload(&self) -> &Inertial {
        &self.payload
    }

    /// Sets the payload at the tool (in the tool frame).
    pub fn set_payload(&mut self, payload: Inertial) {
        self.payload = payload;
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

fn pose_is_finite(p: &Pose) -> bool {
    p.translation.vector.iter().all(|v| v.is_finite())
        && p.rotation.matrix().iter().all(|v| v.is_finite())
}
