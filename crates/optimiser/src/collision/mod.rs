//! Collision checking of a station (docs/models.md §10): the robot's link solids against the
//! seated patient, the furniture and the robot's own non-adjacent links, at every closed pose.
//!
//! * [`collider`] — solids prepared for parry3d distance queries, with bounding balls;
//! * [`body`] — the seated patient scaled from height.
//!
//! **Pairs checked** at a pose, each against its threshold:
//! * every robot solid against every patient solid and every obstacle: ≥ the clearance margin;
//! * robot solids on links at least two frames apart (non-adjacent): > 0 (no overlap; the
//!   robot's envelopes are generous, its own links are not the patient);
//!
//! and the **allowed contacts**, not checked: the patient's *hand* against the robot solids
//! marked [`hand_contact`](kinematics::geometry::LinkSolid::hand_contact) (the link that
//! carries the handle the patient holds); the handle (a `hand_contact` solid on the tool frame,
//! [`with_handle`]) against the hand and the *forearm* (the forearm ends at the wrist, 0.54 of
//! a hand length from the grip: closer to the handle's axis than any margin whatever the
//! station, so checking it would only declare every pose infeasible); the robot's links 0 and
//! 1 (the base, and the first link, which turns about the first joint's axis on the base)
//! against obstacles fixed to the base (`frame = "base"`: the table or pedestal it is bolted
//! to, or [`Collisions::mounting_surface`]); those obstacles must themselves not overlap the
//! patient or the other furniture (else the pose's clearance is 0, the pair named after the
//! mounted obstacle). The patient's own segments and the furniture are not checked against
//! each other (the patient's posture is the arm model's, not this check's).

pub mod body;
pub mod collider;

pub use body::PatientBody;
pub use collider::{segment_box_distance_squared, Collider, Placed};

use crate::{Error, Result};
use kinematics::geometry::Solid;
use kinematics::{Chain, Pose, Translation3};
use serde::Serialize;

/// The default clearance margin (m): 5 cm between the robot and the patient or furniture.
///
/// Chosen as the width of a hand between a moving link and the body: ISO/TS 15066 treats
/// quasi-static clamping against the body as the contact to avoid, and the envelopes already
/// include the links' housings, so the margin is the gap a hand or a sleeve needs, not a
/// braking distance (the robot moves slowly in guided exercise).
pub const DEFAULT_CLEARANCE_M: f64 = 0.05;

/// Radius of the handle the patient holds (m): a 4 cm grip.
pub const HANDLE_RADIUS_M: f64 = 0.02;

/// The longest handle a station may have (m).
pub const MAX_HANDLE_LENGTH_M: f64 = 0.5;

/// `robot` holding a straight handle of `length` (m) on its flange: the tool frame moves
/// `length` along the flange's z axis (so the robot's target, the patient's grip point, is the
/// handle's end) and the handle becomes a capsule solid the hand may touch. A length of 0
/// leaves the chain as it is (the thesis: the grip at the flange).
///
/// # Returns
/// [`Error::InvalidInput`] for a length outside [0, [`MAX_HANDLE_LENGTH_M`]].
///
/// # Examples
/// ```
/// let ur = kinematics::preset::load("ur5e").unwrap();
/// let held = optimiser::collision::with_handle(ur, 0.12).unwrap();
/// assert!(held.geometry().iter().any(|g| g.solid.name == "handle" && g.hand_contact));
/// ```
pub fn with_handle(mut robot: Chain, length: f64) -> Result<Chain> {
    if !(length.is_finite() && (0.0..=MAX_HANDLE_LENGTH_M).contains(&length)) {
        return Err(Error::InvalidInput {
            field: "robot.handle_length_m".into(),
            reason: format!("{length} m is not in [0, {MAX_HANDLE_LENGTH_M}] m"),
        });
    }
    if length == 0.0 {
        return Ok(robot);
    }
    let tool = *robot.tool() * Translation3::new(0.0, 0.0, length);
    robot.set_tool(tool);
    let mut geometry = robot.geometry().to_vec();
    geometry.push(kinematics::geometry::LinkSolid {
        link: robot.dof() + 1,
        hand_contact: true,
        solid: Solid {
            name: "handle".into(),
            pose: Pose::identity(),
            shape: kinematics::geometry::Shape::Capsule {
                // The back cap ends on the flange face.
                a: kinematics::geometry::Point3::new(0.0, 0.0, (HANDLE_RADIUS_M - length).min(0.0)),
                b: kinematics::geometry::Point3::origin(),
                radius: HANDLE_RADIUS_M,
            },
        },
    });
    robot.set_geometry(geometry)?;
    Ok(robot)
}

/// Where an obstacle's pose is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ObstacleFrame {
    /// The patient frame (the desk, the chair, the wheelchair's back).
    Patient,
    /// The robot's base position, axes of the patient frame: moves with the base (the table
    /// or pedestal the robot stands on); the robot's base may touch it.
    Base,
}

/// A piece of furniture.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Its shape and pose (in `frame`).
    pub solid: Solid,
    /// The frame of the pose.
    pub frame: ObstacleFrame,
}

impl Obstacle {
    /// The obstacle an `[[obstacle]]` entry describes (`frame`: `patient`, the default, or
    /// `base`); `index` numbers it in errors.
    ///
    /// # Returns
    /// [`Error::InvalidInput`] naming `obstacle[index] ('name').field` and the reason.
    pub fn from_spec(spec: &kinematics::geometry::ShapeSpec, index: usize) -> Result<Self> {
        let bad = |field: &str, reason: String| Error::InvalidInput {
            field: format!("obstacle[{index}] ('{}').{field}", spec.name),
            reason,
        };
        let frame = match spec.frame.as_deref() {
            None | Some("patient") => ObstacleFrame::Patient,
            Some("base") => ObstacleFrame::Base,
            Some(other) => return Err(bad("frame", format!("'{other}' is not patient or base"))),
        };
        if spec.link.is_some() {
            return Err(bad("link", "obstacles are placed by 'frame'".into()));
        }
        let solid = spec.to_solid().map_err(|(f, r)| bad(f, r))?;
        Ok(Self { solid, frame })
    }
}

/// A station's collision setting: the patient's body, the furniture, the margin.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionSpec {
    /// The seated patient (`None` for a robot alone: workspace maps and placements).
    pub body: Option<PatientBody>,
    /// The furniture.
    pub obstacles: Vec<Obstacle>,
    /// The margin robot–patient and robot–furniture distances must keep (m).
    pub clearance_m: f64,
}

impl CollisionSpec {
    /// The furniture where it stands for a robot base at `base` (patient frame): obstacles of
    /// the patient frame as they are, obstacles of the base frame moved with the base — the
    /// solids a drawing or a viewer shows.
    pub fn furniture_at(&self, base: &kinematics::Vector3) -> Vec<kinematics::geometry::Solid> {
        let at_base =
            kinematics::Pose::from_parts((*base).into(), kinematics::Rotation3::identity());
        self.obstacles
            .iter()
            .map(|o| match o.frame {
                ObstacleFrame::Patient => o.solid.clone(),
                ObstacleFrame::Base => kinematics::geometry::Solid {
                    pose: at_base * o.solid.pose,
                    ..o.solid.clone()
                },
            })
            .collect()
    }
}

/// The nearest checked pair at a pose.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Clearance {
    /// Distance of the nearest checked robot–patient or robot–furniture pair (m; 0 when they
    /// touch or overlap).
    pub clearance_m: f64,
    /// The robot solid of that pair.
    pub robot: String,
    /// The patient segment or obstacle of that pair.
    pub other: String,
    /// The first overlapping pair of non-adjacent robot solids, if any.
    pub self_collision: Option<(String, String)>,
}

impl Clearance {
    /// Whether the pose keeps `margin` (and, whatever the margin, touches nothing: a
    /// distance of 0 is a contact) and the robot does not overlap itself.
    pub fn feasible(&self, margin: f64) -> bool {
        self.clearance_m >= margin && self.clearance_m > 0.0 && self.self_collision.is_none()
    }
}

/// One pair's distance at a pose (see [`Collisions::pair_distances`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairDistance {
    /// The robot solid.
    pub robot: String,
    /// The patient segment, obstacle or (for self pairs) other robot solid.
    pub other: String,
    /// Their distance (m; 0 when touching or overlapping).
    pub distance_m: f64,
    /// `margin` (checked against the clearance margin), `self` (must not overlap) or
    /// `allowed` (an allowed contact, not checked).
    pub check: &'static str,
}

/// A station's geometry, prepared once and checked at any number of poses (`&self` only).
#[derive(Debug, Clone)]
pub struct Collisions {
    /// Robot solids: link index, collider, what of the arm may touch it.
    robot: Vec<(usize, Collider, Touch)>,
    /// Pairs of robot solids (indices into `robot`) on non-adjacent links.
    self_pairs: Vec<(usize, usize)>,
    /// Patient solids and furniture fixed in the patient frame, placed once.
    fixed: Vec<(Placed, String)>,
    /// Furniture fixed to the base position.
    mounted: Vec<Collider>,
    body: Option<PatientBody>,
    clearance_m: f64,
}

impl Collisions {
    /// Prepares the geometry of `robot` (its [`Chain::geometry`]) and `spec`.
    ///
    /// # Returns
    /// [`Error::InvalidInput`] when the robot has no collision solids, the margin is not in
    /// [0, 1] m, or a mesh has no 3-D hull.
    pub fn new(robot: &Chain, spec: &CollisionSpec) -> Result<Self> {
        let bad = |field: &str, reason: String| Error::InvalidInput {
            field: field.into(),
            reason,
        };
        let m = spec.clearance_m;
        if !(m.is_finite() && (0.0..=1.0).contains(&m)) {
            return Err(bad(
                "clearance_m",
                format!("{m} m is not a margin in [0, 1] m"),
            ));
        }
        if robot.geometry().is_empty() {
            return Err(bad(
                "robot",
                format!(
                    "'{}' has no collision solids (a preset's [[collision]], a URDF's <collision>)",
                    robot.name()
                ),
            ));
        }
        let prepare = |s: &Solid, field: &str| Collider::new(s).map_err(|r| bad(field, r));
        let mut solids = Vec::with_capacity(robot.geometry().len());
        for g in robot.geometry() {
            let touch = match (g.hand_contact, g.link > robot.dof()) {
                (false, _) => Touch::Nothing,
                (true, false) => Touch::Hand,
                (true, true) => Touch::HandAndForearm,
            };
            solids.push((g.link, prepare(&g.solid, "robot")?, touch));
        }
        // The tool frame (dof + 1) is rigid with the last link: one link for adjacency.
        let rigid = |link: usize| link.min(robot.dof());
        let mut self_pairs = Vec::new();
        for i in 0..solids.len() {
            for j in i + 1..solids.len() {
                if rigid(solids[i].0).abs_diff(rigid(solids[j].0)) >= 2 {
                    self_pairs.push((i, j));
                }
            }
        }
        let id = Pose::identity();
        let mut fixed = Vec::new();
        for s in spec.body.iter().flat_map(|b| &b.fixed) {
            fixed.push((prepare(s, "patient")?.placed(&id), s.name.clone()));
        }
        let mut mounted = Vec::new();
        for o in &spec.obstacles {
            let c = prepare(&o.solid, "obstacle")?;
            match o.frame {
                ObstacleFrame::Patient => fixed.push((c.placed(&id), o.solid.name.clone())),
                ObstacleFrame::Base => mounted.push(c),
            }
        }
        Ok(Self {
            robot: solids,
            self_pairs,
            fixed,
            mounted,
            body: spec.body.clone(),
            clearance_m: m,
        })
    }

    /// The margin in force (m).
    pub fn clearance_m(&self) -> f64 {
        self.clearance_m
    }

    /// The patient's body, if the check has one.
    pub fn body(&self) -> Option<&PatientBody> {
        self.body.as_ref()
    }

    /// The patient arm's three segments at a posture (none without a body, or for no frames).
    fn arm_solids(&self, arm_frames: &[Pose]) -> Vec<Solid> {
        match &self.body {
            Some(b) if !arm_frames.is_empty() => b.arm_solids(arm_frames).to_vec(),
            _ => Vec::new(),
        }
    }

    /// The mounting surface of a robot alone: the half-space below its base plane (a 10 m
    /// slab whose top is the base frame's z = 0), fixed to the base, which links 0 and 1 may
    /// touch (workspace maps offer no configuration that dips a link into the bench).
    pub fn mounting_surface() -> Obstacle {
        Obstacle {
            solid: Solid {
                name: "mounting_surface".into(),
                pose: Pose::from_parts(
                    Translation3::new(0.0, 0.0, -0.5),
                    kinematics::Rotation3::identity(),
                ),
                shape: kinematics::geometry::Shape::Cuboid {
                    size: kinematics::Vector3::new(10.0, 10.0, 1.0),
                },
            },
            frame: ObstacleFrame::Base,
        }
    }

    /// Every pair's distance at one pose, by brute force (no broad phase, no early exit): for
    /// reports and for checking [`Collisions::check`] against.
    pub fn pair_distances(
        &self,
        robot_frames: &[Pose],
        base: &Translation3,
        arm_frames: &[Pose],
    ) -> Vec<PairDistance> {
        let robot: Vec<Placed> = self
            .robot
            .iter()
            .map(|(link, c, _)| c.placed(&(base * robot_frames[*link])))
            .collect();
        let base_pose = Pose::from_parts(*base, kinematics::Rotation3::identity());
        let mut others: Vec<(Placed, String, Other)> = Vec::new();
        for ((p, name), kind) in self
            .placed_arm(arm_frames)
            .into_iter()
            .zip(body::ARM_SEGMENTS)
            .zip([Other::Plain, Other::Forearm, Other::Hand])
        {
            others.push((p, name.to_string(), kind));
        }
        for (p, n) in &self.fixed {
            others.push((p.clone(), n.clone(), Other::Plain));
        }
        for c in &self.mounted {
            others.push((c.placed(&base_pose), c.name.clone(), Other::Mount));
        }
        let mut out = Vec::new();
        for (i, (link, c, touch)) in self.robot.iter().enumerate() {
            for (o, name, kind) in &others {
                let allowed = may_touch(*link, *touch, *kind);
                out.push(PairDistance {
                    robot: c.name.clone(),
                    other: name.clone(),
                    distance_m: robot[i].distance(o),
                    check: if allowed { "allowed" } else { "margin" },
                });
            }
        }
        for &(i, j) in &self.self_pairs {
            out.push(PairDistance {
                robot: self.robot[i].1.name.clone(),
                other: self.robot[j].1.name.clone(),
                distance_m: robot[i].distance(&robot[j]),
                check: "self",
            });
        }
        out
    }

    /// The nearest checked pair at one pose (see [`Collisions::check_at`]; this prepares the
    /// base's share, [`Collisions::at_base`], on the way).
    ///
    /// # Arguments
    /// * `robot_frames` — the robot's [`Chain::link_frames`] for the base at the origin;
    /// * `base` — the base position (patient frame);
    /// * `arm_frames` — the patient arm's link frames at its posture (empty: no arm);
    /// * `exact` — `false` stops at the first pair closer than the margin (enough to tell
    ///   feasibility; the reported clearance is then that pair's, an upper bound of the
    ///   minimum), `true` finds the minimum.
    pub fn check(
        &self,
        robot_frames: &[Pose],
        base: &Translation3,
        arm_frames: &[Pose],
        exact: bool,
    ) -> Clearance {
        let at = self.at_base(base, &robot_frames[0]);
        let arm = self.placed_arm(arm_frames);
        self.check_at(&at, robot_frames, &arm, exact)
    }

    /// The patient arm's segments placed for [`Collisions::check_at`] (none without a body
    /// or for no frames): they depend on the posture only, so a station places them once.
    pub fn placed_arm(&self, arm_frames: &[Pose]) -> Vec<Placed> {
        self.arm_solids(arm_frames)
            .iter()
            .map(|s| {
                Collider::new(s)
                    .expect("capsules always prepare")
                    .placed(&Pose::identity())
            })
            .collect()
    }

    /// What does not change from pose to pose at one base: the base-fixed furniture placed,
    /// the nearest pair between the robot's base solids (link 0, which the joints do not
    /// move) and the patient's fixed solids and furniture, and whether the base-fixed
    /// furniture stands in the patient or the other furniture. `base_frame` is the robot's
    /// link frame 0 for the base at the origin (its mounting).
    pub fn at_base(&self, base: &Translation3, base_frame: &Pose) -> AtBase {
        let base_pose = Pose::from_parts(*base, kinematics::Rotation3::identity());
        let mounted: Vec<Placed> = self.mounted.iter().map(|c| c.placed(&base_pose)).collect();
        let frame = base * base_frame;
        let mut nearest = (f64::INFINITY, String::new(), String::new());
        let mut base_solids = Vec::new();
        for (_, c, _) in self.robot.iter().filter(|(link, _, _)| *link == 0) {
            let p = c.placed(&frame);
            base_solids.push(p.clone());
            for (o, name) in &self.fixed {
                if p.bound_at_least(o, nearest.0) {
                    continue;
                }
                let d = p.distance(o);
                if d < nearest.0 {
                    nearest = (d, c.name.clone(), name.clone());
                }
            }
        }
        let mut overlap = None;
        'mounts: for (m, c) in mounted.iter().zip(&self.mounted) {
            for (o, name) in &self.fixed {
                if !m.apart(o) && m.distance(o) <= 0.0 {
                    overlap = Some((c.name.clone(), name.clone()));
                    break 'mounts;
                }
            }
        }
        AtBase {
            base: *base,
            base_solids,
            mounted,
            nearest,
            overlap,
        }
    }

    /// The nearest checked pair at one pose, with the base's share `at` prepared by
    /// [`Collisions::at_base`] and the arm by [`Collisions::placed_arm`] (see
    /// [`Collisions::check`] for `exact`).
    pub fn check_at(
        &self,
        at: &AtBase,
        robot_frames: &[Pose],
        arm: &[Placed],
        exact: bool,
    ) -> Clearance {
        // The base's solids do not move with the joints: placed once in `at`.
        let mut fixed_base = at.base_solids.iter();
        let robot: Vec<Placed> = self
            .robot
            .iter()
            .map(
                |(link, c, _)| match (*link, (*link == 0).then(|| fixed_base.next())) {
                    (0, Some(Some(p))) => p.clone(),
                    _ => c.placed(&(at.base * robot_frames[*link])),
                },
            )
            .collect();
        let mut best = Clearance {
            clearance_m: at.nearest.0,
            robot: at.nearest.1.clone(),
            other: at.nearest.2.clone(),
            self_collision: None,
        };
        if let Some((m, o)) = &at.overlap {
            best.clearance_m = 0.0;
            best.robot.clone_from(m);
            best.other.clone_from(o);
        }
        let blocked =
            |best: &Clearance| best.clearance_m < self.clearance_m || best.clearance_m <= 0.0;
        if !exact && blocked(&best) {
            return best;
        }
        // Others, with the kind saying which robot solids may touch them: the arm's upper
        // arm, forearm and hand; the base-fixed furniture; the fixed solids (against which
        // the base's solids were measured in `at`).
        let arm_kinds = [Other::Plain, Other::Forearm, Other::Hand];
        let others = arm
            .iter()
            .zip(arm_kinds)
            .chain(at.mounted.iter().map(|p| (p, Other::Mount)))
            .chain(self.fixed.iter().map(|(p, _)| (p, Other::Fixed)));
        // With each, whether it is at least the best distance so far from a bound around the
        // whole robot: no pair with it can come nearer than that (the best only falls),
        // whichever test the loop would use, so it is left out whole.
        let around = collider::Bounds::around(&robot);
        let others: Vec<(&Placed, Other, bool)> = others
            .map(|(o, kind)| {
                let far = around.is_some_and(|b| b.at_least(o, best.clearance_m));
                (o, kind, far)
            })
            .collect();
        let name = |j: usize| -> String {
            let (na, nm) = (arm.len(), at.mounted.len());
            if j < na {
                body::ARM_SEGMENTS[j].to_string()
            } else if j < na + nm {
                self.mounted[j - na].name.clone()
            } else {
                self.fixed[j - na - nm].1.clone()
            }
        };
        let mut best_pair: Option<(usize, usize)> = None;
        'outer: for (i, (link, _, touch)) in self.robot.iter().enumerate() {
            for (j, (o, kind, far)) in others.iter().enumerate() {
                // The base's solids against the fixed ones were measured in `at`.
                let skip = *far
                    || may_touch(*link, *touch, *kind)
                    || (*kind == Other::Fixed && *link == 0);
                if skip {
                    continue;
                }
                // Broad phase: a pair whose bounds are farther apart than the best so far (or,
                // when only feasibility is asked, than the margin and apart) cannot matter.
                let skip = if exact {
                    robot[i].bound_at_least(o, best.clearance_m)
                } else {
                    let t = best.clearance_m.min(self.clearance_m);
                    if t > 0.0 {
                        robot[i].bound_at_least(o, t)
                    } else {
                        robot[i].apart(o)
                    }
                };
                if skip {
                    continue;
                }
                let d = robot[i].distance(o);
                if d < best.clearance_m {
                    best.clearance_m = d;
                    best_pair = Some((i, j));
                    if !exact && blocked(&best) {
                        break 'outer;
                    }
                }
            }
        }
        if let Some((i, j)) = best_pair {
            best.robot = self.robot[i].1.name.clone();
            best.other = name(j);
        }
        for &(i, j) in &self.self_pairs {
            if robot[i].apart(&robot[j]) {
                continue;
            }
            if robot[i].distance(&robot[j]) <= 0.0 {
                best.self_collision =
                    Some((self.robot[i].1.name.clone(), self.robot[j].1.name.clone()));
                break;
            }
        }
        best
    }
}

/// The share of a collision check that is the same at every pose of one base (see
/// [`Collisions::at_base`]).
#[derive(Debug, Clone)]
pub struct AtBase {
    base: Translation3,
    /// The robot's link-0 solids placed, in the robot list's order.
    base_solids: Vec<Placed>,
    mounted: Vec<Placed>,
    /// Distance, robot solid and other of the nearest base-solid pair.
    nearest: (f64, String, String),
    /// Base-fixed furniture standing in the patient or other furniture.
    overlap: Option<(String, String)>,
}

/// The allowed contacts (see the module docs): whether a robot solid on `link` that may touch
/// `touch` may touch a solid of kind `other` without being checked.
fn may_touch(link: usize, touch: Touch, other: Other) -> bool {
    match other {
        Other::Hand => touch != Touch::Nothing,
        Other::Forearm => touch == Touch::HandAndForearm,
        Other::Mount => link <= 1,
        Other::Plain | Other::Fixed => false,
    }
}

/// What a robot solid may touch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Touch {
    Nothing,
    Hand,
    HandAndForearm,
}

/// What a non-robot solid is, for the allowed contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Other {
    /// The upper arm.
    Plain,
    Forearm,
    Hand,
    /// Furniture fixed to the base.
    Mount,
    /// The patient's fixed solids and the patient-frame furniture (measured against the
    /// robot's base solids once per base).
    Fixed,
}
