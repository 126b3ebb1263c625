//! The frame tree's names as typed values.
//!
//! ```text
//! world ─┬─ robot_base ── robot_link_1 ── … ── robot_link_n ── robot_tool
//!        ├─ arm_base ──── arm_link_1 ──── … ── arm_link_7 ──── arm_hand
//!        └─ exercise
//! ```
//!
//! `world` is the patient frame (the station's) or the robot's world frame (a session without
//! a station). `robot_base` is the robot chain's base frame (a preset's mounting rotation and
//! the base position applied); link frame `i` of a chain of `n` joints is the frame after joint
//! `i`, the last one (`n + 1`) the tool. `exercise` is the frame a session's handle pose, forces
//! and exercise line are given in: the robot chain's world frame, before its mounting.
//!
//! Every solid drawn on a link and every transform that moves the link name it through the
//! same [`FrameId`], so the two cannot drift apart.

use serde::{Serialize, Serializer};
use std::fmt;

/// A frame of the tree, named as Foxglove's messages name it ([`FrameId`]'s `Display`).
///
/// # Examples
/// ```
/// use viewer::FrameId;
/// assert_eq!(FrameId::RobotLink(3).to_string(), "robot_link_3");
/// assert_eq!(FrameId::robot_frame(0, 6), FrameId::RobotBase);
/// assert_eq!(FrameId::robot_frame(7, 6), FrameId::RobotTool);
/// assert_eq!(FrameId::arm_frame(8, 7).to_string(), "arm_hand");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum FrameId {
    /// The root: the patient frame of a station, the robot's world frame of a session.
    World,
    /// The robot chain's base frame.
    RobotBase,
    /// The robot's frame after joint `i` (1-based).
    RobotLink(u16),
    /// The robot's tool frame (after the flange and the tool offset).
    RobotTool,
    /// The patient arm chain's base frame (at the shoulder).
    ArmBase,
    /// The patient arm's frame after joint `i` (1-based).
    ArmLink(u16),
    /// The patient's hand (the arm chain's tool frame).
    ArmHand,
    /// The frame of a session's handle pose, forces and exercise line: the robot chain's world
    /// frame (before the chain's mounting), placed in `world` where the robot stands.
    Exercise,
}

impl FrameId {
    /// Frame `i` of a robot chain of `dof` joints: the base for 0, the tool for `dof + 1`
    /// (the indices of `Chain::link_frames`).
    pub fn robot_frame(i: usize, dof: usize) -> Self {
        match i {
            0 => Self::RobotBase,
            i if i > dof => Self::RobotTool,
            i => Self::RobotLink(link_number(i)),
        }
    }

    /// Frame `i` of the patient's arm chain of `dof` joints: the base for 0, the hand for
    /// `dof + 1`.
    pub fn arm_frame(i: usize, dof: usize) -> Self {
        match i {
            0 => Self::ArmBase,
            i if i > dof => Self::ArmHand,
            i => Self::ArmLink(link_number(i)),
        }
    }

    /// The frames of a robot chain of `dof` joints, base to tool (`dof + 2` of them).
    pub fn robot_chain(dof: usize) -> Vec<Self> {
        (0..=dof + 1).map(|i| Self::robot_frame(i, dof)).collect()
    }

    /// The frames of a patient arm chain of `dof` joints, base to hand (`dof + 2` of them).
    pub fn arm_chain(dof: usize) -> Vec<Self> {
        (0..=dof + 1).map(|i| Self::arm_frame(i, dof)).collect()
    }
}

/// A chain's link number as the frame holds it (chains have at most a few dozen joints).
fn link_number(i: usize) -> u16 {
    u16::try_from(i).unwrap_or(u16::MAX)
}

impl fmt::Display for FrameId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.stem())?;
        match self.number() {
            Some(i) => write!(f, "{i}"),
            None => Ok(()),
        }
    }
}

impl FrameId {
    /// The name of a fixed frame, or the prefix of a numbered one.
    fn stem(self) -> &'static str {
        match self {
            Self::World => "world",
            Self::RobotBase => "robot_base",
            Self::RobotLink(_) => "robot_link_",
            Self::RobotTool => "robot_tool",
            Self::ArmBase => "arm_base",
            Self::ArmLink(_) => "arm_link_",
            Self::ArmHand => "arm_hand",
            Self::Exercise => "exercise",
        }
    }

    fn number(self) -> Option<u16> {
        match self {
            Self::RobotLink(i) | Self::ArmLink(i) => Some(i),
            _ => None,
        }
    }
}

impl Serialize for FrameId {
    /// The name as a string, built on the stack (frame names are written many times a
    /// second in a session's `/tf`).
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let stem = self.stem();
        let Some(i) = self.number() else {
            return s.serialize_str(stem);
        };
        let mut buf = [0u8; 24];
        let mut n = stem.len();
        buf[..n].copy_from_slice(stem.as_bytes());
        let mut digits = [0u8; 5];
        let mut k = digits.len();
        let mut v = i;
        loop {
            k -= 1;
            digits[k] = b'0' + (v % 10) as u8;
            v /= 10;
            if v == 0 {
                break;
            }
        }
        let d = &digits[k..];
        buf[n..n + d.len()].copy_from_slice(d);
        n += d.len();
        s.serialize_str(std::str::from_utf8(&buf[..n]).unwrap_or(stem))
    }
}

#[cfg(test)]
mod tests {
    use super::FrameId;

    #[test]
    fn a_chains_frames_run_from_base_to_tool_with_distinct_names() {
        let names: Vec<String> = FrameId::robot_chain(6)
            .iter()
            .map(|f| f.to_string())
            .collect();
        assert_eq!(names.first().map(String::as_str), Some("robot_base"));
        assert_eq!(names[3], "robot_link_3");
        assert_eq!(names.last().map(String::as_str), Some("robot_tool"));
        let mut unique = names.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), 8);
        let arm: Vec<String> = FrameId::arm_chain(7)
            .iter()
            .map(|f| f.to_string())
            .collect();
        assert_eq!((arm[0].as_str(), arm[8].as_str()), ("arm_base", "arm_hand"));
    }

    #[test]
    fn a_frame_serialises_as_its_name() {
        for f in [
            FrameId::RobotLink(2),
            FrameId::ArmLink(65535),
            FrameId::World,
        ] {
            assert_eq!(serde_json::to_string(&f).unwrap(), format!("\"{f}\""));
        }
        assert_eq!(FrameId::RobotLink(12).to_string(), "robot_link_12");
    }
}
