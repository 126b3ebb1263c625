//! How far joint torques stay from their limits.

use crate::{Chain, Error, Result};

/// The smallest torque margin over the joints, `min_i 1 − |τᵢ| / τ_limit,i`, and the joint
/// that has it: 1 with no load, 0 at a limit, negative beyond it (−0.2 asks 20 % more than
/// the joint may give).
///
/// # Examples
/// ```
/// use kinematics::dynamics::TorqueMargin;
/// let m = TorqueMargin::of(&[30.0, -120.0, 5.0], &[150.0, 150.0, 28.0]).unwrap();
/// assert_eq!(m.joint, 1);
/// assert!((m.margin - 0.2).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueMargin {
    /// `min_i 1 − |τᵢ| / τ_limit,i`.
    pub margin: f64,
    /// The index of the joint with the smallest margin (the first of equals).
    pub joint: usize,
}

impl TorqueMargin {
    /// The margin of torques `tau` under positive `limits` (one per joint, the same units);
    /// `None` for no joints or vectors of different lengths.
    pub fn of(tau: &[f64], limits: &[f64]) -> Option<Self> {
        if tau.is_empty() || tau.len() != limits.len() {
            return None;
        }
        let mut best = TorqueMargin {
            margin: f64::INFINITY,
            joint: 0,
        };
        for (i, (t, l)) in tau.iter().zip(limits).enumerate() {
            let margin = 1.0 - t.abs() / l;
            if margin < best.margin {
                best = TorqueMargin { margin, joint: i };
            }
        }
        Some(best)
    }

    /// Whether every joint stays within its limit (`margin ≥ 0`).
    pub fn within_limits(&self) -> bool {
        self.margin >= 0.0
    }
}

impl Chain {
    /// Each joint's largest torque (N·m; N for a prismatic joint): the presets'
    /// `max_torque_nm`, a URDF's `<limit effort>`.
    ///
    /// # Errors
    /// [`Error::InvalidValue`] naming the first joint without one.
    ///
    /// # Examples
    /// ```
    /// let ur5e = kinematics::preset::load("ur5e").unwrap();
    /// assert_eq!(ur5e.torque_limits().unwrap(), vec![150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
    /// ```
    pub fn torque_limits(&self) -> Result<Vec<f64>> {
        self.joints()
            .iter()
            .map(|j| {
                j.max_effort.ok_or_else(|| Error::InvalidValue {
                    field: format!("joint '{}' max_torque_nm", j.name),
                    reason: format!("robot '{}' gives no torque limit for it", self.name()),
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_margin_is_the_worst_joints_share_left() {
        let m = TorqueMargin::of(&[0.0, 0.0], &[10.0, 20.0]).unwrap();
        assert_eq!((m.margin, m.joint), (1.0, 0));
        let m = TorqueMargin::of(&[-12.0, 10.0], &[10.0, 20.0]).unwrap();
        assert!((m.margin + 0.2).abs() < 1e-12 && m.joint == 0 && !m.within_limits());
        assert!(TorqueMargin::of(&[1.0], &[1.0, 2.0]).is_none());
        assert!(TorqueMargin::of(&[], &[]).is_none());
    }
}
