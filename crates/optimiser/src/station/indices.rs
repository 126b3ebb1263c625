//! The two alignment indices of a robot configuration at a hand pose: the robot's Jacobian or
//! `J_p J_pᵀ`, its ellipsoids, and their alignment with the patient's (two closed-form
//! solutions at a time where the policy scores branches).

use super::{HumanPose, Station};
use crate::Result;
use kinematics::ik::ur::UrSolution;
use kinematics::{Matrix6xX, Vector3};
use manipulability::{alignment_index, translational_gram, EllipsoidPair};

/// The tool position at a configuration and the velocity and force indices there (what
/// [`Station::indices_at`] computes, kept so that the pose picked is not walked again).
pub(super) type Scored = (Vector3, (f64, f64));

impl Station {
    /// The robot's ellipsoids at `q` under the station's convention (not normalised; the
    /// chain's Jacobian is in world axes, the base position only translating it).
    pub fn robot_ellipsoids(&self, q: &[f64]) -> Result<EllipsoidPair> {
        let mut jac = Matrix6xX::zeros(self.robot.dof());
        self.robot.jacobian_into(q, &mut jac)?;
        Ok(EllipsoidPair::from_jacobian(&jac, self.options.convention))
    }

    /// The robot's tool position at `q` and the pose's two alignment indices there.
    pub(super) fn indices_at(
        &self,
        hp: &HumanPose,
        q: &[f64],
        jac: &mut Matrix6xX,
    ) -> Result<Scored> {
        let tool = self.robot.jacobian_into(q, jac)?;
        Ok((tool.translation.vector, self.indices_of(hp, jac)))
    }

    /// [`Station::indices_at`] for a solution of the Panda's closed form, with the sines and
    /// cosines it derived; `None` when the tool misses `target` by more than
    /// [`kinematics::ik::panda::CHECK_TOLERANCE`] (m, and per rotation entry).
    pub(super) fn indices_at_solution(
        &self,
        hp: &HumanPose,
        target: &kinematics::Pose,
        s: &kinematics::ik::panda::PandaSolution,
        jac: &mut Matrix6xX,
    ) -> Result<Option<Scored>> {
        let tool = self.robot.jacobian_from_sincos_into(&s.q, &s.sincos, jac)?;
        let tol = kinematics::ik::panda::CHECK_TOLERANCE;
        let misses = (tool.translation.vector - target.translation.vector).amax() > tol
            || (tool.rotation.matrix() - target.rotation.matrix()).amax() > tol;
        Ok((!misses).then(|| (tool.translation.vector, self.indices_of(hp, jac))))
    }

    /// The tool position and `J_p J_pᵀ` of a closed-form solution, with the sines and cosines
    /// the solver derived (the Jacobian evaluates none of its own).
    pub(super) fn gram_at_branch(
        &self,
        s: &UrSolution,
        jac: &mut Matrix6xX,
    ) -> Result<(Vector3, kinematics::Matrix3)> {
        let tool = self.robot.jacobian_from_sincos_into(&s.q, &s.sincos, jac)?;
        Ok((tool.translation.vector, translational_gram(jac)))
    }

    /// [`Station::indices_at`] for two closed-form solutions at once: their ellipsoids come
    /// from one [`EllipsoidPair::from_gram_pair`] (the same numbers as one at a time, in about
    /// two thirds of the time).
    pub(super) fn indices_at_branches(
        &self,
        hp: &HumanPose,
        s: [&UrSolution; 2],
        jac: &mut Matrix6xX,
    ) -> Result<[Scored; 2]> {
        let (tool0, m0) = self.gram_at_branch(s[0], jac)?;
        let (tool1, m1) = self.gram_at_branch(s[1], jac)?;
        let [p0, p1] = EllipsoidPair::from_gram_pair([&m0, &m1], self.options.convention);
        Ok([
            (tool0, self.indices_of_pair(hp, &p0)),
            (tool1, self.indices_of_pair(hp, &p1)),
        ])
    }

    /// [`Station::indices_at`] for one closed-form solution.
    pub(super) fn indices_at_branch(
        &self,
        hp: &HumanPose,
        s: &UrSolution,
        jac: &mut Matrix6xX,
    ) -> Result<Scored> {
        let (tool, m) = self.gram_at_branch(s, jac)?;
        let pair = EllipsoidPair::from_gram(&m, self.options.convention);
        Ok((tool, self.indices_of_pair(hp, &pair)))
    }

    /// The pose's two alignment indices for the robot Jacobian in `jac`.
    pub(super) fn indices_of(&self, hp: &HumanPose, jac: &Matrix6xX) -> (f64, f64) {
        let pair = EllipsoidPair::from_jacobian(jac, self.options.convention);
        self.indices_of_pair(hp, &pair)
    }

    /// The pose's two alignment indices for the robot's ellipsoids. The thesis normalises both
    /// ellipsoids first; the index is a ratio of sums of `σᵢ·σ′ᵢ`, unchanged when either
    /// ellipsoid is scaled, so the robot's is used as it is.
    pub(super) fn indices_of_pair(&self, hp: &HumanPose, pair: &EllipsoidPair) -> (f64, f64) {
        (
            alignment_index(&hp.velocity, &pair.velocity),
            alignment_index(&hp.force, &pair.force),
        )
    }
}
