//! Robot IK at each hand pose, under an explicit branch policy (docs/models.md §5.3).

use crate::numerics::fminunc::{self, FminuncOptions};
use crate::numerics::toolbox_cost::PoseCost;
use kinematics::ik::ur::{Branch, UrSolver};
use kinematics::{wrap_angle, Chain, Matrix6xX, Pose};
use serde::{Deserialize, Serialize};

/// The thesis's robot seed `q0_ur = [0, −90°, 0, 0, −90°, 0]` (elbow straight).
pub const Q0_UR_DEG: [f64; 6] = [0.0, -90.0, 0.0, 0.0, -90.0, 0.0];

/// How the robot's configuration at a hand pose is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IkPolicy {
    /// The thesis's behaviour: a local quasi-Newton solve of the toolbox pose cost from
    /// `q0_ur` at every pose ([`crate::numerics::fminunc`], imitating `ikunc`/`fminunc`), for a
    /// 6-joint arm; for other arms the bounded numerical IK from the seed
    /// ([`super::redundant::seeded`]).
    #[default]
    Seeded,
    /// The closed-form branch nearest `q0_ur` in joint space (fast, approximate; UR-family
    /// arms only).
    Nearest,
    /// The closed-form branch that maximises the pose's objective index: what the station can
    /// achieve when the robot controller chooses its configuration. For a robot without a
    /// closed form (a 7-joint arm): the best posture over the arm's whole self-motion, every
    /// curve found from the seed and [`super::redundant::BEST_STARTS`] spread starts traced
    /// ([`crate::numerics::self_motion::trace`]).
    Best,
    /// Like `Best`, among the branches inside the robot's joint limits only (the numerical
    /// solutions of `Best` always are: there the two are the same).
    Limits,
}

impl IkPolicy {
    /// Lower-case name for output.
    pub fn as_str(self) -> &'static str {
        match self {
            IkPolicy::Seeded => "seeded",
            IkPolicy::Nearest => "nearest",
            IkPolicy::Best => "best",
            IkPolicy::Limits => "limits",
        }
    }

    /// Whether the policy needs the closed-form solver (`nearest` only: a branch is a closed-form
    /// notion).
    pub fn needs_closed_form(self) -> bool {
        matches!(self, IkPolicy::Nearest)
    }
}

/// The seeded solve: `fminunc`-like BFGS on the toolbox cost from `seed`.
pub fn seeded(chain: &Chain, reach: f64, target: &Pose, seed: &[f64]) -> Vec<f64> {
    let cost = PoseCost::new(*target, reach);
    let mut jac = Matrix6xX::zeros(chain.dof());
    let f = |q: &[f64], g: &mut [f64]| {
        cost.value_and_gradient(chain, q, &mut jac, g)
            .unwrap_or(f64::INFINITY)
    };
    fminunc::minimise(f, seed, &FminuncOptions::default()).x
}

/// The closed-form branch whose solution is nearest `q` (wrapped joint distance), if within
/// `tol` radians on every joint.
pub fn label(solver: &UrSolver, target: &Pose, q: &[f64], tol: f64) -> Option<Branch> {
    solver
        .solve(target)
        .solutions
        .iter()
        .map(|s| {
            (
                s,
                s.q.iter()
                    .zip(q)
                    .fold(0.0f64, |m, (a, b)| m.max(wrap_angle(a - b).abs())),
            )
        })
        .filter(|(_, d)| *d <= tol)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(s, _)| s.branch)
}

/// Squared wrapped joint distance.
pub fn joint_distance2(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| wrap_angle(x - y).powi(2))
        .sum()
}
