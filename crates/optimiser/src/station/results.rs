//! What a station's evaluation gives: the patient at each hand pose, the robot's result at
//! each, both `I_av`, and the collision figures.

use super::human_ik;
use kinematics::ik::ur::Branch;
use kinematics::Pose;
use manipulability::Ellipsoid;
use serde::Serialize;

/// The patient at one hand pose (independent of the robot).
#[derive(Debug, Clone, PartialEq)]
pub struct HumanPose {
    /// Cloud label.
    pub label: &'static str,
    /// The target the posture was solved for.
    pub target: Pose,
    /// Arm joint values (rad).
    pub q: Vec<f64>,
    /// Hand pose `FK_human(q)`.
    pub hand: Pose,
    /// The robot's target pose (world frame).
    pub robot_target: Pose,
    /// Normalised velocity ellipsoid of the hand.
    pub velocity: Ellipsoid,
    /// Normalised force ellipsoid of the hand.
    pub force: Ellipsoid,
    /// Residuals of the human IK, when it was solved here.
    pub ik: Option<human_ik::HumanIkSolution>,
    /// The arm's link frames at `q` (for the collision check).
    pub frames: Vec<Pose>,
}

/// The robot's result at one hand pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PoseScore {
    /// Cloud label.
    pub label: &'static str,
    /// Whether the robot reached the hand within the closure tolerance.
    pub closed: bool,
    /// Distance robot tool – hand (m); for a hand beyond the robot's reach (not solved), the
    /// lower bound `distance − reach`.
    pub gap_m: f64,
    /// Velocity index (0 when not closed).
    pub velocity: f64,
    /// Force index (0 when not closed).
    pub force: f64,
    /// Robot joint values (rad); the seed for a hand beyond the robot's reach (not solved).
    pub robot_q: Vec<f64>,
    /// The closed-form branch the configuration lies on, when labelled and matched.
    pub branch: Option<Branch>,
    /// The redundancy of a 7-joint robot's configuration: its arm angle
    /// ([`kinematics::redundancy::arm_angle`], rad), from [`Station::evaluate`](crate::station::Station::evaluate) when the pose
    /// closes; `None` otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arm_angle: Option<f64>,
    /// Whether the pose passes every check in force — the clearance margin (collision check),
    /// the joint torques' limits (torque check) — where something was checked (a closed pose of
    /// a station with a check); `None` where nothing was. `Some(false)` also scores the pose 0.
    pub feasible: Option<bool>,
    /// The nearest robot–patient or robot–furniture pair, when collisions are checked and the
    /// chain closes. From [`Station::scores`](crate::station::Station::scores) (the grid search) it may be the first pair found
    /// inside the margin rather than the nearest; [`Station::evaluate`](crate::station::Station::evaluate) gives the nearest.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clearance: Option<crate::collision::Clearance>,
    /// The torque verdict, when torques are checked and the chain closes
    /// ([`crate::loads`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque: Option<crate::loads::TorqueVerdict>,
}

/// `I_av` of both kinds at one base.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Scores {
    /// Mean velocity index over the 18 poses (zeros included).
    pub velocity: f64,
    /// Mean force index over the 18 poses (zeros included).
    pub force: f64,
}

/// The collision figures of one base (see [`Station::cell`](crate::station::Station::cell)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CellClearance {
    /// Closed poses that pass every check in force (clearance, torques).
    pub feasible_poses: usize,
    /// Closed poses that do not (scored 0).
    pub infeasible_poses: usize,
    /// The smallest clearance over the closed poses (m); `None` when no pose closes or it was
    /// not measured ([`Station::cell`](crate::station::Station::cell)).
    pub min_clearance_m: Option<f64>,
}

/// The full evaluation at one base.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Both `I_av`.
    pub scores: Scores,
    /// Per-pose results, in cloud order.
    pub poses: Vec<PoseScore>,
}

impl Evaluation {
    /// Closed poses that keep the clearance margin.
    pub fn feasible_poses(&self) -> usize {
        self.poses
            .iter()
            .filter(|p| p.closed && p.feasible == Some(true))
            .count()
    }

    /// Closed poses that do not keep the margin (scored 0).
    pub fn infeasible_poses(&self) -> usize {
        self.poses
            .iter()
            .filter(|p| p.closed && p.feasible == Some(false))
            .count()
    }

    /// The closed pose with the smallest clearance and its nearest pair (the first of equals),
    /// when collisions are checked.
    pub fn nearest(&self) -> Option<(&PoseScore, &crate::collision::Clearance)> {
        self.poses
            .iter()
            .filter_map(|p| p.clearance.as_ref().map(|c| (p, c)))
            .min_by(|a, b| a.1.clearance_m.total_cmp(&b.1.clearance_m))
    }

    /// Whether collisions were checked, some poses closed, and every closed pose failed with
    /// the patient's hand in its nearest pair: the sign of a robot whose target is the grip
    /// point itself, with no handle between the flange and the hand (the fix is the handle's
    /// length: `robot.handle_length_m`, `--handle`).
    pub fn every_pose_blocked_by_the_hand(&self) -> bool {
        let closed: Vec<&PoseScore> = self.poses.iter().filter(|p| p.closed).collect();
        !closed.is_empty()
            && closed.iter().all(|p| {
                p.feasible == Some(false)
                    && p.clearance
                        .as_ref()
                        .is_some_and(|c| c.other == "hand" || c.robot == "hand")
            })
    }

    /// The closed pose with the smallest torque margin and its verdict (the first of equals),
    /// when torques are checked.
    pub fn least_torque_margin(&self) -> Option<(&PoseScore, &crate::loads::TorqueVerdict)> {
        self.poses
            .iter()
            .filter_map(|p| p.torque.as_ref().map(|t| (p, t)))
            .min_by(|a, b| a.1.margin.total_cmp(&b.1.margin))
    }

    /// Closed poses whose joint torques exceed a limit (scored 0), when torques are checked.
    pub fn torque_limited_poses(&self) -> usize {
        self.poses
            .iter()
            .filter(|p| p.torque.as_ref().is_some_and(|t| !t.within_limits))
            .count()
    }

    /// The smallest clearance over the closed poses (m), when collisions are checked.
    pub fn min_clearance(&self) -> Option<f64> {
        self.nearest().map(|(_, c)| c.clearance_m)
    }
}
