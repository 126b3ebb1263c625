//! What an exercise session's 3-D scene takes from a station (docs/scenes.md): the scenario's
//! robot standing at a base beside its seated patient, the patient's body and furniture, and
//! the patient's arm with the start of its inverse kinematics. `rehab-layout simulate --base`
//! and the Python package's `simulate(base=…)` build their scene from it
//! (`exercise::scene::SessionScene`).

use crate::layout::Scenario;
use crate::{Error, Result};
use kinematics::{Chain, Pose, Rotation3, Vector3};
use viewer::message::{SceneEntity, Time};

/// A station drawn for a session: every part a session scene places.
#[derive(Debug, Clone)]
pub struct SessionStation {
    /// The scenario's robot (its preset mounting and tool, without the handle).
    pub robot: Chain,
    /// The robot base in the patient frame: at the base position, unrotated.
    pub placement: Pose,
    /// The solids drawn once: the robot's links, the patient's body and the furniture.
    pub entities: Vec<SceneEntity>,
    /// The patient's arm (shoulder to hand), which follows the handle.
    pub arm: Chain,
    /// The arm's IK start: the thesis's `q0` (radians).
    pub arm_seed: Vec<f64>,
    /// The arm frames drawn on `/tf`: shoulder, elbow, wrist and hand.
    pub arm_drawn_frames: Vec<usize>,
    /// The robot's joints before the first step: the station's seed, when it has one per
    /// joint.
    pub robot_start: Option<Vec<f64>>,
}

impl Scenario {
    /// The station of this scenario with the robot base at `base` (m, patient frame), drawn for a
    /// session whose log starts at `start_ns`.
    ///
    /// # Errors
    /// The scenario's robot, patient and collision errors ([`Scenario::robot_chain`],
    /// [`Scenario::collision_spec`], [`Scenario::arm`]); [`Error::InvalidInput`] for a
    /// non-finite base.
    ///
    /// # Examples
    /// ```
    /// use optimiser::layout::Scenario;
    /// let s = Scenario::thesis()
    ///     .session_station(&kinematics::Vector3::new(-0.2, 1.1, 0.0), 0)
    ///     .unwrap();
    /// assert_eq!(s.arm.dof(), 7);
    /// assert_eq!(s.placement.translation.vector.y, 1.1);
    /// ```
    pub fn session_station(&self, base: &Vector3, start_ns: u64) -> Result<SessionStation> {
        if !base.iter().all(|v| v.is_finite()) {
            return Err(Error::InvalidInput {
                field: "base".into(),
                reason: format!("{:?} is not a finite position", base.as_slice()),
            });
        }
        let robot = self.robot_chain()?;
        let spec = self.collision_spec()?;
        let body = spec.body.clone().ok_or_else(|| Error::InvalidInput {
            field: "station.collision".into(),
            reason: "the scenario's collision setting has no patient body".into(),
        })?;
        let furniture = spec.furniture_at(base);
        let arm = self.arm()?.chain()?;
        let time = Time::from_ns(start_ns);
        let mut entities = viewer::draw::robot_entities(&robot, time);
        entities.extend(viewer::draw::patient_and_furniture(
            time,
            &body.fixed,
            &furniture,
        ));
        let seed = self
            .station_options()
            .robot_seed
            .unwrap_or_else(|| crate::station::redundant::default_seed(&robot));
        let robot_start = (robot.dof() == seed.len()).then_some(seed);
        let tip = arm.dof() + 1;
        Ok(SessionStation {
            placement: Pose::from_parts((*base).into(), Rotation3::identity()),
            robot,
            entities,
            arm,
            arm_seed: crate::station::human_ik::Q0_DEG
                .map(f64::to_radians)
                .to_vec(),
            arm_drawn_frames: vec![0, 4, 6, tip],
            robot_start,
        })
    }
}
