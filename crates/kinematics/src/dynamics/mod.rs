//! Rigid-body dynamics of a [`Chain`] with link inertials: the joint torques that gravity, the
//! motion and a wrench at the tool ask of the joints, and the joint-space mass matrix.
//!
//! * [`Chain::gravity_torques`] — `g(q)`, the torques that hold the arm still;
//! * [`Chain::inverse_dynamics`] — `τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + J(q)ᵀ w`, by the recursive
//!   Newton–Euler algorithm;
//! * [`Chain::mass_matrix`] — `M(q)`, by the composite-rigid-body algorithm;
//! * [`Chain::potential_energy`], [`Chain::kinetic_energy`] — `V(q)` and `½ q̇ᵀ M q̇`;
//! * [`TorqueMargin`], [`Chain::torque_limits`] — how far torques stay from the joints' limits.
//!
//! **Frames and signs.** Everything is computed in the world frame of [`Chain::fk`]: the
//! gravity vector is given there (default [`GRAVITY`], 9.81 m/s² along −z), so an arm mounted
//! on a wall or turned by its [base](Chain::set_base) feels gravity where it is. Each link's
//! body ([`Chain::inertials`]) rides on link frame `i + 1` of [`Chain::link_frames`]; the
//! [payload](Chain::payload) rides on the tool frame and counts as part of the last link. The
//! [`Wrench`] is the one the robot *exerts on its environment* at the tool-frame origin (the
//! force it pushes a patient's hand with), so it adds `Jᵀ w` to the torques. τ is the torque
//! (N·m) or force (N) each joint's motor applies to the link it drives.
//!
//! **Model** (docs/models.md, "Dynamics"). Rigid links, ideal joints: no friction, no motor
//! (rotor) inertia, no elasticity, no limits of the controller itself. The formulas are those of
//! Featherstone, *Rigid Body Dynamics Algorithms* (2008), written with world-frame vectors:
//! a forward pass carries each link's angular velocity `ω`, angular acceleration `ω̇` and the
//! linear acceleration of a point; a backward pass sums the forces `mᵢ aᵢ` and moments
//! `Iᵢ ω̇ᵢ + ωᵢ × Iᵢ ωᵢ`; joint `i` takes the moment about its axis (the force along it for a
//! prismatic joint). Gravity enters as an upward acceleration of the base (`a₀ = −g`).
//!
//! **Cost.** No allocation in the `_into` forms: a few kilobytes of stack for a chain of at
//! most [`MAX_DOF`](crate::MAX_DOF) joints. One walk down the chain for the frames, then `O(n)`
//! for `τ` and `g`, `O(n²)` for `M`.
//!
//! # Examples
//! ```
//! use kinematics::{dynamics, preset};
//! let ur5e = preset::load("ur5e").unwrap();
//! let q = [0.0, 0.0, 0.0, -1.57, 0.0, 0.0];
//! let g = ur5e.gravity_torques(&q, &dynamics::GRAVITY).unwrap();
//! // The upper arm and the forearm stretched out horizontally: the shoulder holds the most.
//! assert!(g[1].abs() > g[2].abs() && g[1].abs() > 50.0);
//! // Still, the same torques come out of the full inverse dynamics.
//! let tau = ur5e
//!     .inverse_dynamics(&q, &[0.0; 6], &[0.0; 6], &dynamics::GRAVITY, &dynamics::Wrench::ZERO)
//!     .unwrap();
//! assert!(tau.iter().zip(&g).all(|(a, b)| (a - b).abs() < 1e-12));
//! ```

mod bodies;
mod crba;
mod margin;
mod rnea;

pub use margin::TorqueMargin;

use crate::{Chain, Error, Result, Vector3};

/// `$body` with `$b` the chain's [`bodies::Bodies`] at `q` (`masses` or `full`), in the compact
/// capacity when the chain fits it.
macro_rules! with_bodies {
    ($chain:expr, $q:expr, $make:ident, |$b:ident| $body:expr) => {
        if $chain.dof() <= bodies::SMALL {
            let $b = bodies::Bodies::<{ bodies::SMALL }>::$make($chain, $q);
            $body
        } else {
            let $b = bodies::Bodies::<{ crate::MAX_DOF }>::$make($chain, $q);
            $body
        }
    };
}

/// Gravity at the Earth's surface as the world frame sees it: 9.81 m/s² along −z (the value
/// and direction Pinocchio and most robot controllers use).
pub const GRAVITY: Vector3 = Vector3::new(0.0, 0.0, -9.81);

/// A force and a moment the robot exerts on its environment at the tool-frame origin, in
/// world axes (N, N·m).
///
/// # Examples
/// ```
/// use kinematics::{dynamics::Wrench, Vector3};
/// // Pushing 20 N forward (+x) with the handle.
/// let w = Wrench::force(Vector3::new(20.0, 0.0, 0.0));
/// assert_eq!(w.moment, Vector3::zeros());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Force (N), world axes.
    pub force: Vector3,
    /// Moment (N·m) about the tool-frame origin, world axes.
    pub moment: Vector3,
}

impl Wrench {
    /// No force and no moment.
    pub const ZERO: Wrench = Wrench {
        force: Vector3::new(0.0, 0.0, 0.0),
        moment: Vector3::new(0.0, 0.0, 0.0),
    };

    /// A pure force at the tool-frame origin.
    pub fn force(force: Vector3) -> Self {
        Self {
            force,
            moment: Vector3::zeros(),
        }
    }
}

/// The checks every entry point makes: a chain with inertials, one value per joint in each
/// joint vector, and outputs of the chain's size.
fn check(chain: &Chain, vectors: &[&[f64]], out: usize) -> Result<()> {
    if chain.inertials().is_none() {
        return Err(Error::MissingInertials {
            robot: chain.name().to_string(),
        });
    }
    let n = chain.dof();
    for got in vectors.iter().map(|v| v.len()).chain([out]) {
        if got != n {
            return Err(Error::JointCount { expected: n, got });
        }
    }
    Ok(())
}

impl Chain {
    /// The gravity torques `g(q)`: what each joint must apply to hold the arm still at `q`
    /// (with its payload) under `gravity` (world frame, m/s²; usually [`GRAVITY`]).
    ///
    /// `gᵢ = −zᵢ · ((Hᵢ − Mᵢ pᵢ) × gravity)` for a revolute joint `i` with axis `zᵢ` through
    /// `pᵢ`, and `−zᵢ · Mᵢ gravity` for a prismatic one, where `Mᵢ` and `Hᵢ = Σ mₖ cₖ` are the
    /// mass and first moment of the links it carries (`k ≥ i`); the same numbers as
    /// [`Chain::inverse_dynamics`] at rest, in one pass without the inertia tensors.
    ///
    /// # Errors
    /// [`Error::MissingInertials`] for a chain without inertials; [`Error::JointCount`].
    ///
    /// # Examples
    /// ```
    /// use kinematics::{dynamics::GRAVITY, preset};
    /// let panda = preset::load("panda").unwrap();
    /// let g = panda.gravity_torques(&[0.0; 7], &GRAVITY).unwrap();
    /// // The first axis stands vertical: gravity never turns it.
    /// assert!(g[0].abs() < 1e-12);
    /// ```
    pub fn gravity_torques(&self, q: &[f64], gravity: &Vector3) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.dof()];
        self.gravity_torques_into(q, gravity, &mut out)?;
        Ok(out)
    }

    /// [`Chain::gravity_torques`] into `out` (one entry per joint), without allocating.
    ///
    /// # Errors
    /// As [`Chain::gravity_torques`]; [`Error::JointCount`] when `out` has the wrong length.
    pub fn gravity_torques_into(
        &self,
        q: &[f64],
        gravity: &Vector3,
        out: &mut [f64],
    ) -> Result<()> {
        check(self, &[q], out.len())?;
        with_bodies!(self, q, masses, |b| rnea::gravity(&b, gravity, out));
        Ok(())
    }

    /// Inverse dynamics by the recursive Newton–Euler algorithm: the joint torques that give
    /// the joints the accelerations `qdd` at positions `q` and rates `qd` (rad, rad/s, rad/s²;
    /// m… for prismatic joints) under `gravity`, while the tool exerts `wrench` on the
    /// environment:
    /// `τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + J(q)ᵀ w` (module docs for the frames and the model).
    ///
    /// # Errors
    /// [`Error::MissingInertials`]; [`Error::JointCount`] for a vector of the wrong length.
    ///
    /// # Examples
    /// ```
    /// use kinematics::{dynamics::{Wrench, GRAVITY}, preset, Vector3};
    /// let ur5e = preset::load("ur5e").unwrap();
    /// let q = [0.2, -1.0, 1.2, -1.8, -1.5, 0.3];
    /// let zero = [0.0; 6];
    /// // Pushing down 50 N at the tool in zero gravity is Jᵀ w.
    /// let w = Wrench::force(Vector3::new(0.0, 0.0, -50.0));
    /// let tau = ur5e.inverse_dynamics(&q, &zero, &zero, &Vector3::zeros(), &w).unwrap();
    /// let j = ur5e.jacobian(&q).unwrap();
    /// let jt_w = j.fixed_rows::<3>(0).transpose() * w.force;
    /// assert!(tau.iter().zip(jt_w.iter()).all(|(a, b)| (a - b).abs() < 1e-12));
    /// ```
    pub fn inverse_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        gravity: &Vector3,
        wrench: &Wrench,
    ) -> Result<Vec<f64>> {
        let mut out = vec![0.0; self.dof()];
        self.inverse_dynamics_into(q, qd, qdd, gravity, wrench, &mut out)?;
        Ok(out)
    }

    /// [`Chain::inverse_dynamics`] into `out` (one entry per joint), without allocating.
    ///
    /// # Errors
    /// As [`Chain::inverse_dynamics`]; [`Error::JointCount`] when `out` has the wrong length.
    pub fn inverse_dynamics_into(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        gravity: &Vector3,
        wrench: &Wrench,
        out: &mut [f64],
    ) -> Result<()> {
        check(self, &[q, qd, qdd], out.len())?;
        with_bodies!(self, q, full, |b| rnea::rnea(
            &b, qd, qdd, gravity, wrench, out
        ));
        Ok(())
    }

    /// The joint-space mass matrix `M(q)` (n × n, symmetric positive definite for a chain
    /// whose every joint moves some mass), by the composite-rigid-body algorithm:
    /// `Mᵢⱼ = Sᵢᵀ I꜀ⱼ Sⱼ` for `i ≤ j`, where `Sᵢ` is joint `i`'s motion axis as a spatial
    /// vector and `I꜀ⱼ` the spatial inertia of the links `k ≥ j` (with the payload).
    ///
    /// # Errors
    /// [`Error::MissingInertials`]; [`Error::JointCount`].
    ///
    /// # Examples
    /// ```
    /// use kinematics::preset;
    /// let ur5e = preset::load("ur5e").unwrap();
    /// let m = ur5e.mass_matrix(&[0.1, -1.2, 1.0, -1.4, -1.5, 0.0]).unwrap();
    /// assert!((m.clone() - m.transpose()).amax() < 1e-15);
    /// assert!(m.cholesky().is_some()); // positive definite
    /// ```
    pub fn mass_matrix(&self, q: &[f64]) -> Result<nalgebra::DMatrix<f64>> {
        let n = self.dof();
        let mut out = nalgebra::DMatrix::zeros(n, n);
        self.mass_matrix_into(q, &mut out)?;
        Ok(out)
    }

    /// [`Chain::mass_matrix`] into `out`, which must be n × n, without allocating.
    ///
    /// # Errors
    /// As [`Chain::mass_matrix`]; [`Error::JointCount`] when `out` is not n × n.
    pub fn mass_matrix_into(&self, q: &[f64], out: &mut nalgebra::DMatrix<f64>) -> Result<()> {
        let n = self.dof();
        let size = if out.nrows() == n {
            out.ncols()
        } else {
            out.nrows()
        };
        check(self, &[q], size)?;
        with_bodies!(self, q, full, |b| crba::mass_matrix(&b, out));
        Ok(())
    }

    /// The potential energy `V(q) = −Σₖ mₖ cₖ(q) · gravity` (J), zero with every centre of
    /// mass at the world origin; `g(q) = ∂V/∂q`.
    ///
    /// # Errors
    /// [`Error::MissingInertials`]; [`Error::JointCount`].
    pub fn potential_energy(&self, q: &[f64], gravity: &Vector3) -> Result<f64> {
        check(self, &[q], q.len())?;
        Ok(with_bodies!(self, q, masses, |b| -(0..b.n)
            .map(|k| b.mass[k] * (b.com[k] + b.origin).dot(gravity))
            .sum::<f64>()))
    }

    /// The kinetic energy `½ q̇ᵀ M(q) q̇` (J), summed link by link
    /// (`½ mₖ ‖vₖ‖² + ½ ωₖᵀ Iₖ ωₖ` at the centres of mass, independently of [`Chain::mass_matrix`]).
    ///
    /// # Errors
    /// [`Error::MissingInertials`]; [`Error::JointCount`].
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> Result<f64> {
        check(self, &[q, qd], q.len())?;
        Ok(with_bodies!(self, q, full, |b| rnea::kinetic_energy(
            &b, qd
        )))
    }
}
