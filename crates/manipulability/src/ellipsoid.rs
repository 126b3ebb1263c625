//! Manipulability ellipsoids from the translational Jacobian (thesis `ellissoidi_uomo`,
//! `ellissoidi_UR`).

use crate::{Matrix3, Matrix6xX, Vector3};
use nalgebra::{Dyn, Matrix, RawStorage, U3};
use serde::{Deserialize, Serialize};

/// Eigenvalues of `M = Jp·Jpᵀ` below `SINGULAR_RTOL · μ_max` count as zero.
///
/// A zero eigenvalue gives a zero semi-axis for both kinds of ellipsoid: `sqrt(0) = 0`, and
/// the pseudo-inverse's eigenvalue is 0 where the inverse would be infinite. The thesis
/// used `inv(M)`, which never met a singular `M` on its data.
pub const SINGULAR_RTOL: f64 = 1e-12;

/// Velocity or force ellipsoid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EllipsoidKind {
    /// The "velocity" ellipsoid (under the chosen [`Convention`]).
    Velocity,
    /// The "force" ellipsoid (under the chosen [`Convention`]).
    Force,
}

/// Which semi-axes the names "velocity" and "force" carry (SPEC §6).
///
/// With `μ_i` the eigenvalues of `M = Jp·Jpᵀ`:
///
/// | convention | velocity | force |
/// |---|---|---|
/// | `Thesis` (default; the thesis's code) | `1/sqrt(μ_i)` (`sqrt(eig(inv(M)))`) | `sqrt(μ_i)` |
/// | `Textbook` (Yoshikawa) | `sqrt(μ_i)` | `1/sqrt(μ_i)` |
///
/// The thesis's two names are swapped relative to textbooks; outputs say which convention
/// they use so nobody is misled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Convention {
    /// The thesis's naming (reproduces its tables).
    #[default]
    Thesis,
    /// Yoshikawa's naming.
    Textbook,
}

impl Convention {
    /// Lower-case name for output.
    pub fn as_str(self) -> &'static str {
        match self {
            Convention::Thesis => "thesis",
            Convention::Textbook => "textbook",
        }
    }
}

/// An ellipsoid centred on the end effector: unit axes and semi-axes, largest first.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ellipsoid {
    /// Unit axis directions (world frame), in the order of `semi_axes`.
    pub axes: [Vector3; 3],
    /// Semi-axis lengths, largest to smallest, all ≥ 0 and finite.
    pub semi_axes: [f64; 3],
}

impl Ellipsoid {
    /// The same ellipsoid scaled so that its largest semi-axis is 1 (all zero stays zero).
    pub fn normalised(&self) -> Ellipsoid {
        let m = self.semi_axes[0];
        if m <= 0.0 {
            return *self;
        }
        Ellipsoid {
            axes: self.axes,
            semi_axes: self.semi_axes.map(|s| s / m),
        }
    }

    /// Axis `i` scaled by its semi-axis, `a_i = σ_i·u_i`.
    pub fn scaled_axis(&self, i: usize) -> Vector3 {
        self.axes[i] * self.semi_axes[i]
    }

    /// Smallest over largest semi-axis, in [0, 1] (the thesis's `cn`); 0 for a null ellipsoid.
    pub fn isotropy(&self) -> f64 {
        if self.semi_axes[0] <= 0.0 {
            0.0
        } else {
            self.semi_axes[2] / self.semi_axes[0]
        }
    }
}

/// The velocity and force ellipsoids of one Jacobian (one eigen-decomposition for both).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EllipsoidPair {
    /// Velocity ellipsoid under the convention used.
    pub velocity: Ellipsoid,
    /// Force ellipsoid under the convention used.
    pub force: Ellipsoid,
}

impl EllipsoidPair {
    /// From a 6 × n geometric Jacobian (its first three rows are used).
    pub fn from_jacobian(j: &Matrix6xX, convention: Convention) -> Self {
        Self::from_translational(&j.fixed_rows::<3>(0), convention)
    }

    /// From a 3 × n translational Jacobian `Jp`.
    ///
    /// # Behavior
    /// `M = Jp·Jpᵀ` is eigen-decomposed (symmetric); eigenvalues below
    /// [`SINGULAR_RTOL`]` · μ_max` (and negative round-off) are zero. "sqrt" semi-axes are
    /// `sqrt(μ_i)`, "inverse" semi-axes `1/sqrt(μ_i)` (0 for a zero `μ_i`, the pseudo-inverse);
    /// each set is ordered largest first, with its eigenvectors.
    pub fn from_translational<S: RawStorage<f64, U3, Dyn>>(
        jp: &Matrix<f64, U3, Dyn, S>,
        convention: Convention,
    ) -> Self {
        let m = gram(jp);
        let (mu, vecs) = sorted_eigen(&m);
        let cut = mu[0] * SINGULAR_RTOL;
        let mu = mu.map(|v| if v > cut && v > 0.0 { v } else { 0.0 });
        // μ descending → sqrt semi-axes descending.
        let sqrt = Ellipsoid {
            axes: vecs,
            semi_axes: mu.map(f64::sqrt),
        };
        // Inverse semi-axes: descending means μ ascending among the non-zero ones, zeros last.
        let mut order = [2usize, 1, 0];
        order.sort_by_key(|&i| mu[i] == 0.0); // stable: zeros move to the end
        let inverse = Ellipsoid {
            axes: order.map(|i| vecs[i]),
            semi_axes: order.map(|i| if mu[i] > 0.0 { 1.0 / mu[i].sqrt() } else { 0.0 }),
        };
        match convention {
            Convention::Thesis => Self {
                velocity: inverse,
                force: sqrt,
            },
            Convention::Textbook => Self {
                velocity: sqrt,
                force: inverse,
            },
        }
    }

    /// The ellipsoid of `kind`.
    pub fn get(&self, kind: EllipsoidKind) -> &Ellipsoid {
        match kind {
            EllipsoidKind::Velocity => &self.velocity,
            EllipsoidKind::Force => &self.force,
        }
    }
}

/// Eigenvalues (descending) and unit eigenvectors of a symmetric 3 × 3 matrix.
fn sorted_eigen(m: &Matrix3) -> ([f64; 3], [Vector3; 3]) {
    let eig = nalgebra::SymmetricEigen::new(*m);
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let values = idx.map(|i| {
        let v = eig.eigenvalues[i];
        if v.is_finite() {
            v
        } else {
            0.0
        }
    });
    let vectors = idx.map(|i| {
        let v: Vector3 = eig.eigenvectors.column(i).into_owned();
        let n = v.norm();
        if n > 0.0 && n.is_finite() {
            v / n
        } else {
            Vector3::zeros()
        }
    });
    (values, vectors)
}

/// `Jp·Jpᵀ` without allocating.
pub(crate) fn gram<S: RawStorage<f64, U3, Dyn>>(jp: &Matrix<f64, U3, Dyn, S>) -> Matrix3 {
    let mut m = Matrix3::zeros();
    for k in 0..jp.ncols() {
        let c = Vector3::new(jp[(0, k)], jp[(1, k)], jp[(2, k)]);
        m += c * c.transpose();
    }
    m
}
