//! A rigid body's mass properties as plain data: mass, centre of mass and inertia tensor in the
//! frame of the link that carries it, checked to be physically possible.
//!
//! **The rule** ([`Inertial::new`]): a finite mass `m ≥ 0` and a finite centre of mass; a body of
//! mass 0 is massless (its tensor must be 0: a frame such as `tool0`); a body of mass `m > 0`
//! has a symmetric tensor whose principal moments `λ₁ ≤ λ₂ ≤ λ₃` are positive and satisfy the
//! triangle inequality `λ₃ ≤ λ₁ + λ₂` (10⁻⁹ of `λ₃` allowed for rounding): no mass
//! distribution has moments outside it (`λ₁ + λ₂ − λ₃ = 2∫x₃² dm ≥ 0` about the principal
//! axes), so a tensor that breaks it is a typing or identification error, not a body.

use crate::{Error, Matrix3, Pose, Result, Vector3};

/// Mass properties of one body, in the frame of the link that carries it.
///
/// # Examples
/// ```
/// use kinematics::inertial::Inertial;
/// use kinematics::{Matrix3, Vector3};
/// // A 2 kg solid cube of 0.1 m sides, centred 0.05 m along x.
/// let i = 2.0 * 0.1 * 0.1 / 6.0;
/// let cube = Inertial::new(2.0, Vector3::new(0.05, 0.0, 0.0), Matrix3::from_diagonal_element(i)).unwrap();
/// assert_eq!(cube.mass, 2.0);
/// // A rod's tensor breaks the triangle inequality if its long-axis moment is too large.
/// let bad = Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.03));
/// assert!(Inertial::new(1.0, Vector3::zeros(), bad).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Inertial {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (m), in the link frame.
    pub com: Vector3,
    /// Inertia tensor about the centre of mass (kg·m²), in the link frame's axes.
    pub inertia: Matrix3,
}

impl Inertial {
    /// Nothing: the mass properties of a frame.
    pub const ZERO: Inertial = Inertial {
        mass: 0.0,
        com: Vector3::new(0.0, 0.0, 0.0),
        inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// Checked mass properties (see the module's rule).
    ///
    /// # Errors
    /// [`Error::InvalidValue`] naming `mass`, `com` or `inertia` and the reason.
    pub fn new(mass: f64, com: Vector3, inertia: Matrix3) -> Result<Self> {
        let bad = |field: &str, reason: String| {
            Err(Error::InvalidValue {
                field: field.into(),
                reason,
            })
        };
        if !(mass.is_finite() && mass >= 0.0) {
            return bad("mass", format!("{mass} kg is not a finite mass ≥ 0"));
        }
        if !com.iter().all(|v| v.is_finite()) {
            return bad("com", "not three finite numbers".into());
        }
        if !inertia.iter().all(|v| v.is_finite()) {
            return bad("inertia", "not finite".into());
        }
        let asym = (inertia - inertia.transpose()).abs().max();
        if asym > 1e-12 * inertia.abs().max().max(1e-300) {
            return bad("inertia", "not symmetric".into());
        }
        if mass == 0.0 {
            if inertia.abs().max() > 0.0 {
                return bad(
                    "inertia",
                    "a body of mass 0 must have no inertia (a massless frame)".into(),
                );
            }
            return Ok(Self::ZERO);
        }
        let mut l: Vec<f64> = inertia.symmetric_eigenvalues().iter().copied().collect();
        l.sort_by(f64::total_cmp);
        if l[0] <= 0.0 {
            return bad(
                "inertia",
                format!(
                    "principal moments {:.6e}, {:.6e}, {:.6e} kg·m²: not positive definite",
                    l[0], l[1], l[2]
                ),
            );
        }
        if l[2] > (l[0] + l[1]) * (1.0 + 1e-9) {
            return bad(
                "inertia",
                format!(
                    "principal moments {:.6e}, {:.6e}, {:.6e} kg·m²: the largest exceeds the sum of the others (the triangle inequality), which no body has",
                    l[0], l[1], l[2]
                ),
            );
        }
        Ok(Self { mass, com, inertia })
    }

    /// A point mass at `com`.
    pub fn point(mass: f64, com: Vector3) -> Self {
        Self {
            mass,
            com,
            inertia: Matrix3::zeros(),
        }
    }

    /// The same body seen from another frame: `pose` places this body's frame in it
    /// (`com' = p + R·com`, `I' = R·I·Rᵀ`).
    pub fn transformed(&self, pose: &Pose) -> Self {
        let r = pose.rotation.matrix();
        Self {
            mass: self.mass,
            com: (pose * crate::geometry::Point3::from(self.com)).coords,
            inertia: r * self.inertia * r.transpose(),
        }
    }

    /// The body made of `self` and `other` (both in the same frame): masses added, the centre
    /// of mass their mean, the tensors moved to it by the parallel-axis theorem
    /// (`I + m·(‖d‖²E − d·dᵀ)`, `d` from the common centre).
    pub fn merged(&self, other: &Inertial) -> Self {
        let m = self.mass + other.mass;
        if m == 0.0 {
            return Self::ZERO;
        }
        let com = (self.com * self.mass + other.com * other.mass) / m;
        let shifted = |b: &Inertial| {
            let d = b.com - com;
            b.inertia + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * b.mass
        };
        Self {
            mass: m,
            com,
            inertia: shifted(self) + shifted(other),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_merged_body_has_the_moments_of_its_parts() {
        // Two 1 kg point masses 1 m apart, as two spheres of small radius: about their common
        // centre, 2 · 1 · 0.5² = 0.5 kg·m² on the axes across them.
        let r = 1e-3;
        let ball = |x: f64| {
            Inertial::new(
                1.0,
                Vector3::new(x, 0.0, 0.0),
                Matrix3::from_diagonal_element(0.4 * r * r),
            )
            .unwrap()
        };
        let both = ball(-0.5).merged(&ball(0.5));
        assert_eq!(both.mass, 2.0);
        assert!(both.com.norm() < 1e-15);
        assert!((both.inertia[(1, 1)] - (0.5 + 0.8 * r * r)).abs() < 1e-15);
        assert!((both.inertia[(0, 0)] - 0.8 * r * r).abs() < 1e-15);
        assert!(Inertial::new(both.mass, both.com, both.inertia).is_ok());
    }

    #[test]
    fn the_rule_refuses_what_no_body_has() {
        let i = Matrix3::from_diagonal_element(0.01);
        assert!(Inertial::new(-1.0, Vector3::zeros(), i).is_err());
        assert!(Inertial::new(f64::NAN, Vector3::zeros(), i).is_err());
        assert!(Inertial::new(1.0, Vector3::new(f64::INFINITY, 0.0, 0.0), i).is_err());
        assert!(Inertial::new(0.0, Vector3::zeros(), i).is_err());
        assert!(Inertial::new(0.0, Vector3::zeros(), Matrix3::zeros()).is_ok());
        let mut asym = i;
        asym[(0, 1)] = 0.001;
        assert!(Inertial::new(1.0, Vector3::zeros(), asym).is_err());
        assert!(Inertial::new(1.0, Vector3::zeros(), -i).is_err());
        // On the triangle's edge (a flat plate) is a body; past it is not.
        let plate = Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.03));
        assert!(Inertial::new(1.0, Vector3::zeros(), plate).is_ok());
        let past = Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.0301));
        assert!(Inertial::new(1.0, Vector3::zeros(), past).is_err());
    }
}
