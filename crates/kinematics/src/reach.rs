//! How far a chain can reach: bounds used to skip work that cannot succeed, and the Robotics
//! Toolbox's length scale of its IK cost.

use crate::{Chain, JointKind, Pose, Vector3};

impl Chain {
    /// The Robotics Toolbox's `reach` of the chain: `Σ|a| + Σ|d|` of its DH table, or, for a
    /// chain not built from DH, the sum of its joint-origin and flange offsets (m). It scales
    /// the position term of the toolbox's IK cost (docs/models.md §5).
    ///
    /// # Examples
    /// ```
    /// let ur5e = kinematics::preset::load("ur5e-thesis").unwrap();
    /// // Σ|d| = 0.60787 m, Σ|a| = 0.81725 m
    /// assert!((ur5e.toolbox_reach() - 1.42512).abs() < 1e-9);
    /// ```
    pub fn toolbox_reach(&self) -> f64 {
        match self.dh() {
            Some(t) => t.rows.iter().map(|r| r.a.abs() + r.d.abs()).sum(),
            None => {
                self.joints()
                    .iter()
                    .map(|j| j.origin.translation.vector.norm())
                    .sum::<f64>()
                    + self.flange().translation.vector.norm()
            }
        }
    }

    /// An upper bound on the distance from the base origin to the tool (m): the sum of every
    /// fixed offset along the chain (a prismatic joint adds its largest travel, infinite if
    /// unlimited). A target farther than this cannot be reached by any configuration.
    pub fn reach_bound(&self) -> f64 {
        let mut r = self.flange().translation.vector.norm() + self.tool().translation.vector.norm();
        for j in self.joints() {
            r += j.origin.translation.vector.norm();
            if j.kind == JointKind::Prismatic {
                r += j.limits.map_or(f64::INFINITY, |l| {
                    l.lower.abs().max(l.upper.abs()) + j.offset.abs()
                });
            }
        }
        r
    }

    /// Spheres `(centre, radius)` that bound the tool's position: around the base (radius
    /// [`Chain::reach_bound`]) and around each of the first joints' origins that no earlier
    /// joint moves (joint 2 of a Panda or a UR arm sits on joint 1's axis), with the sum of
    /// the offsets after it as radius. A point outside any sphere is unreachable whatever the
    /// configuration.
    pub fn reach_spheres(&self) -> Vec<(Vector3, f64)> {
        let mut out = vec![(self.base().translation.vector, self.reach_bound())];
        let n = self.dof();
        let tail = self.flange().translation.vector.norm() + self.tool().translation.vector.norm();
        if self.joints().iter().any(|j| j.kind == JointKind::Prismatic) {
            return out;
        }
        // A joint origin that stays put over a few spread configurations moves with no joint.
        let configs: Vec<Vec<f64>> = (0..6)
            .map(|k| {
                (0..n)
                    .map(|i| ((k * 31 + i * 7) as f64 * 0.61).sin() * 2.5)
                    .collect()
            })
            .collect();
        let frames: Vec<Vec<Pose>> = configs
            .iter()
            .filter_map(|q| self.link_frames(q).ok())
            .collect();
        if frames.len() != configs.len() {
            return out;
        }
        for k in 1..n.min(4) {
            let c = frames[0][k + 1].translation.vector;
            if frames
                .iter()
                .all(|f| (f[k + 1].translation.vector - c).norm() < 1e-12)
            {
                let r: f64 = self.joints()[k + 1..]
                    .iter()
                    .map(|j| j.origin.translation.vector.norm())
                    .sum::<f64>()
                    + tail;
                out.push((c, r + 1e-9));
            }
        }
        out
    }

    /// The origin of the last joint's moving frame when the tool is at `tool`. For a revolute
    /// last joint it does not depend on that joint's value (the joint turns the tool about an
    /// axis through this point), so a fixed tool pose fixes it: the wrist point of a map of
    /// fixed orientation.
    ///
    /// # Examples
    /// ```
    /// let panda = kinematics::preset::load("panda").unwrap();
    /// let q = [0.1, -0.3, 0.2, -2.0, 0.3, 1.5, 0.7];
    /// let frames = panda.link_frames(&q).unwrap();
    /// let w = panda.last_joint_origin(&panda.fk(&q).unwrap());
    /// assert!((w - frames[7].translation.vector).norm() < 1e-12);
    /// ```
    pub fn last_joint_origin(&self, tool: &Pose) -> Vector3 {
        (tool * (self.flange() * self.tool()).inverse())
            .translation
            .vector
    }

    /// Spheres `(centre, radius)` bounding [`Chain::last_joint_origin`]: those of
    /// [`Chain::reach_spheres`] without the flange and tool offsets (empty when the last joint
    /// is prismatic or the chain has a prismatic joint). A fixed tool pose whose last joint
    /// origin lies outside one of them is unreachable.
    pub fn last_joint_spheres(&self) -> Vec<(Vector3, f64)> {
        let revolute = self.joints().iter().all(|j| j.kind == JointKind::Revolute);
        if !revolute || self.dof() == 0 {
            return Vec::new();
        }
        let tail = self.flange().translation.vector.norm() + self.tool().translation.vector.norm();
        self.reach_spheres()
            .into_iter()
            .map(|(c, r)| (c, r - tail))
            .collect()
    }
}
