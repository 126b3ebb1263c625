//! A station's evaluation at one base as a report: what `rehab-layout index --json` prints and
//! what a notebook gets for one base. Angles in degrees (the data files' units, as the CLI's
//! and the CSV writers'), lengths in metres.

use super::{Evaluation, Station};
use serde::Serialize;

/// One hand pose of a [`StationReport`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseReport {
    /// Cloud label.
    pub label: &'static str,
    /// Whether the robot reaches the hand within the closure tolerance.
    pub closed: bool,
    /// Distance robot tool – hand (m).
    pub gap_m: f64,
    /// Velocity index (0 when not closed or not feasible).
    pub velocity: f64,
    /// Force index.
    pub force: f64,
    /// The patient's posture (degrees).
    pub human_q_deg: Vec<f64>,
    /// The robot's configuration (degrees).
    pub robot_q_deg: Vec<f64>,
    /// The closed-form branch, when labelled.
    pub branch: Option<String>,
    /// A 7-joint robot's arm angle (degrees; `kinematics::redundancy::arm_angle`), when closed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arm_angle_deg: Option<f64>,
    /// Whether the pose keeps the margin, where that was checked (collisions checked and the
    /// pose closed); `null` otherwise.
    pub feasible: Option<bool>,
    /// Distance of the nearest checked pair (m), when collisions are checked and the pose
    /// closes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clearance_m: Option<f64>,
    /// The nearest pair: robot solid, patient segment or obstacle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nearest: Option<[String; 2]>,
    /// Overlapping non-adjacent robot solids, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub self_collision: Option<[String; 2]>,
    /// The torque verdict, when torques are checked and the pose closes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque: Option<crate::loads::TorqueVerdict>,
}

/// A station's evaluation at one base.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StationReport {
    /// Velocity `I_av`.
    pub velocity: f64,
    /// Force `I_av`.
    pub force: f64,
    /// The ellipsoid names.
    pub convention: &'static str,
    /// The robot's IK policy.
    pub ik_policy: &'static str,
    /// `thesis`, `reach`, or `postures` (given, not solved).
    pub human_ik: &'static str,
    /// The base (m, patient frame).
    pub base: [f64; 3],
    /// `off` or `check`.
    pub collision: &'static str,
    /// The margin, when checked (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clearance_margin_m: Option<f64>,
    /// Closed poses passing every check in force (clearance, torques), when one is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feasible_poses: Option<usize>,
    /// The smallest clearance over the closed poses (m), when checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_clearance_m: Option<f64>,
    /// `check` or `off`: whether the joint torques were checked (docs/loads.md).
    pub torque: &'static str,
    /// The smallest torque margin over the closed poses, when checked.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_torque_margin: Option<f64>,
    /// Every hand pose, in cloud order.
    pub poses: Vec<PoseReport>,
    /// What to change when the figures point at a setting rather than the base (every pose
    /// lost to the patient's hand: give the handle its length).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// The note of a station whose every closed pose collides with the patient's hand.
pub const HAND_NOTE: &str = "every closed pose collides with the patient's hand: the robot's target is the grip point itself; give the handle its length (robot.handle_length_m in the scenario, --handle at the command line; 0.12 m in the clinic scenario)";

impl StationReport {
    /// The report of `eval`, `station`'s evaluation at `base`; `postures_given` when the
    /// patient's postures were read rather than solved.
    ///
    /// # Examples
    /// ```
    /// use optimiser::layout::Scenario;
    /// use optimiser::station::report::StationReport;
    /// let station = Scenario::thesis().station().unwrap();
    /// let base = kinematics::Vector3::new(-0.2, 1.1, 0.0);
    /// let report = StationReport::new(&station, &station.evaluate(&base).unwrap(), &base, false);
    /// assert_eq!(report.poses.len(), 18);
    /// assert_eq!(report.collision, "off");
    /// ```
    pub fn new(
        station: &Station,
        eval: &Evaluation,
        base: &kinematics::Vector3,
        postures_given: bool,
    ) -> Self {
        let options = station.options();
        let checked = station.collisions().map(|c| c.clearance_m());
        let degrees = |q: &[f64]| q.iter().map(|v| v.to_degrees()).collect();
        Self {
            velocity: eval.scores.velocity,
            force: eval.scores.force,
            convention: options.convention.as_str(),
            ik_policy: options.ik_policy.as_str(),
            human_ik: if postures_given {
                "postures"
            } else {
                options.human_ik.as_str()
            },
            base: [base.x, base.y, base.z],
            collision: if checked.is_some() { "check" } else { "off" },
            clearance_margin_m: checked,
            feasible_poses: (checked.is_some() || station.torques().is_some())
                .then(|| eval.feasible_poses()),
            min_clearance_m: eval.min_clearance(),
            torque: if station.torques().is_some() {
                "check"
            } else {
                "off"
            },
            min_torque_margin: eval.least_torque_margin().map(|(_, t)| t.margin),
            poses: eval
                .poses
                .iter()
                .zip(station.human_poses())
                .map(|(p, h)| PoseReport {
                    label: p.label,
                    closed: p.closed,
                    gap_m: p.gap_m,
                    velocity: p.velocity,
                    force: p.force,
                    human_q_deg: degrees(&h.q),
                    robot_q_deg: degrees(&p.robot_q),
                    branch: p.branch.map(|b| b.to_string()),
                    arm_angle_deg: p.arm_angle.map(f64::to_degrees),
                    feasible: p.feasible,
                    clearance_m: p.clearance.as_ref().map(|c| c.clearance_m),
                    nearest: p
                        .clearance
                        .as_ref()
                        .map(|c| [c.robot.clone(), c.other.clone()]),
                    self_collision: p
                        .clearance
                        .as_ref()
                        .and_then(|c| c.self_collision.clone())
                        .map(|(a, b)| [a, b]),
                    torque: p.torque.clone(),
                })
                .collect(),
            note: eval
                .every_pose_blocked_by_the_hand()
                .then(|| HAND_NOTE.to_string()),
        }
    }
}
