//! Manipulability ellipsoids from the translational Jacobian (thesis `ellissoidi_uomo`,
//! `ellissoidi_UR`).

use crate::{Matrix3, Matrix6xX, Vector3};
use nalgebra::{Dyn, Matrix, RawStorage, U3};
#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// Eigenvalues of `M = Jp·Jpᵀ` below `SINGULAR_RTOL · μ_max` count as zero.
///
/// A zero eigenvalue gives a zero semi-axis for both kinds of ellipsoid: `sqrt(0) = 0`, and
/// the pseudo-inverse's eigenvalue is 0 where the inverse would be infinite. The thesis
/// used `inv(M)`, which never met a singular `M` on its data.
pub const SINGULAR_RTOL: f64 = 1e-12;

/// Velocity or force ellipsoid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
pub enum EllipsoidKind {
    /// The "velocity" ellipsoid (under the chosen [`Convention`]).
    Velocity,
    /// The "force" ellipsoid (under the chosen [`Convention`]).
    Force,
}

/// Which semi-axes the names "velocity" and "force" carry (docs/models.md §6).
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
#[derive(strum::IntoStaticStr, strum::EnumString, strum::Display, strum::VariantArray)]
#[strum(serialize_all = "lowercase")]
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
        self.into()
    }
}

/// An ellipsoid centred on the end effector: unit axes and semi-axes, largest first.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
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
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
pub struct EllipsoidPair {
    /// Velocity ellipsoid under the convention used.
    pub velocity: Ellipsoid,
    /// Force ellipsoid under the convention used.
    pub force: Ellipsoid,
}

impl EllipsoidPair {
    /// From a 6 × n geometric Jacobian (its first three rows are used).
    pub fn from_jacobian(j: &Matrix6xX, convention: Convention) -> Self {
        Self::from_gram(&translational_gram(j), convention)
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
        Self::from_gram(&gram(jp), convention)
    }

    /// From `M = Jp·Jpᵀ` itself ([`translational_gram`] of a Jacobian), as
    /// [`EllipsoidPair::from_translational`] computes it.
    ///
    /// # Examples
    /// ```
    /// use manipulability::{translational_gram, Convention, EllipsoidPair};
    /// use manipulability::nalgebra::Matrix6xX;
    /// let j = Matrix6xX::from_fn(6, |r, c| if r == c { 1.0 + r as f64 } else { 0.0 });
    /// let m = translational_gram(&j);
    /// let pair = EllipsoidPair::from_gram(&m, Convention::Textbook);
    /// assert_eq!(pair, EllipsoidPair::from_jacobian(&j, Convention::Textbook));
    /// assert!((pair.velocity.semi_axes[0] - 3.0).abs() < 1e-12);
    /// ```
    pub fn from_gram(m: &Matrix3, convention: Convention) -> Self {
        let (mu, vecs) = sorted_eigen(m);
        Self::from_spectrum(mu, vecs, convention)
    }

    /// [`EllipsoidPair::from_gram`] of two matrices at once, bit for bit the same results.
    ///
    /// # Performance
    /// An eigen-decomposition is a chain of dependent square roots, divisions, an `acos` and a
    /// `sincos`; the two chains interleaved, the processor works on one while the other waits:
    /// less time than two calls (docs/performance.md has the figures, from `cargo bench -p
    /// optimiser --bench station`).
    ///
    /// # Examples
    /// ```
    /// use manipulability::{Convention, EllipsoidPair};
    /// use manipulability::nalgebra::Matrix3;
    /// let a = Matrix3::new(4.0, 1.0, 0.0, 1.0, 3.0, 0.5, 0.0, 0.5, 1.0);
    /// let b = Matrix3::from_diagonal_element(2.0);
    /// let [pa, pb] = EllipsoidPair::from_gram_pair([&a, &b], Convention::Thesis);
    /// assert_eq!(pa, EllipsoidPair::from_gram(&a, Convention::Thesis));
    /// assert_eq!(pb, EllipsoidPair::from_gram(&b, Convention::Thesis));
    /// ```
    pub fn from_gram_pair(m: [&Matrix3; 2], convention: Convention) -> [Self; 2] {
        let [(mu0, v0), (mu1, v1)] = sorted_eigen_pair(m);
        [
            Self::from_spectrum(mu0, v0, convention),
            Self::from_spectrum(mu1, v1, convention),
        ]
    }

    /// Both ellipsoids from `M`'s eigenvalues (descending) and unit eigenvectors.
    #[inline(always)]
    fn from_spectrum(mu: [f64; 3], vecs: [Vector3; 3], convention: Convention) -> Self {
        let cut = mu[0] * SINGULAR_RTOL;
        let mu = mu.map(|v| if v > cut && v > 0.0 { v } else { 0.0 });
        // μ descending → sqrt semi-axes descending.
        let sqrt = Ellipsoid {
            axes: vecs,
            semi_axes: mu.map(f64::sqrt),
        };
        // Inverse semi-axes: descending means μ ascending among the non-zero ones, zeros last.
        // The zeros are the smallest, at the end of `mu`: the non-zero ones reversed, then them.
        let order = match (mu[1] > 0.0, mu[2] > 0.0) {
            (_, true) => [2usize, 1, 0],
            (true, false) => [1, 0, 2],
            (false, _) => [0, 1, 2],
        };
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
///
/// Closed form (the trigonometric solution of the characteristic cubic, eigenvectors from
/// cross products of the rows of `M − λI`), faster than the iterative solver; when
/// two eigenvalues are closer than 1e-6 of the spectrum's scale (eigenvectors then poorly
/// determined by cross products) it falls back to nalgebra's `SymmetricEigen`.
fn sorted_eigen(m: &Matrix3) -> ([f64; 3], [Vector3; 3]) {
    closed_form_eigen(m).unwrap_or_else(|| iterative_eigen(m))
}

/// The closed form ([`Cubic`]); `None` where it falls back.
#[inline(always)]
fn closed_form_eigen(m: &Matrix3) -> Option<([f64; 3], [Vector3; 3])> {
    let cubic = Cubic::of(m);
    cubic.eigen(cubic.third_angle_sincos())
}

/// [`sorted_eigen`] of two matrices, each step of the closed form taken for both before the
/// next (the same operations on each, so the same bits).
fn sorted_eigen_pair(m: [&Matrix3; 2]) -> [([f64; 3], [Vector3; 3]); 2] {
    let cubic = [Cubic::of(m[0]), Cubic::of(m[1])];
    let angle = [cubic[0].third_angle_sincos(), cubic[1].third_angle_sincos()];
    let eigen = [cubic[0].eigen(angle[0]), cubic[1].eigen(angle[1])];
    [
        eigen[0].unwrap_or_else(|| iterative_eigen(m[0])),
        eigen[1].unwrap_or_else(|| iterative_eigen(m[1])),
    ]
}

/// The six distinct entries of a symmetric 3 × 3 matrix, `[m00, m11, m22, m01, m02, m12]`.
type Symmetric = [f64; 6];

/// `m`'s upper triangle (`m` symmetric, as a Gram matrix is to the bit: `xᵢxⱼ = xⱼxᵢ`).
fn upper(m: &Matrix3) -> Symmetric {
    [
        m[(0, 0)],
        m[(1, 1)],
        m[(2, 2)],
        m[(0, 1)],
        m[(0, 2)],
        m[(1, 2)],
    ]
}

/// The closed form on the six entries, up to its angle: the characteristic cubic of `M` in the
/// trigonometric form `λ = q + 2p·cos(φ + 2πk/3)`, `cos 3φ = r`. The formulas (and their
/// operand order) are those of nalgebra's `determinant`, `cross` and `norm_squared`, written
/// out for the symmetric case so that no 3 × 3 matrix is built for `M − λI`.
struct Cubic {
    entries: Symmetric,
    q: f64,
    p: f64,
    r: f64,
    /// The largest entry's magnitude.
    scale: f64,
}

impl Cubic {
    #[inline(always)]
    fn of(m: &Matrix3) -> Self {
        let u = upper(m);
        let [a, b, c, d, e, f] = u;
        let p1 = d.powi(2) + e.powi(2) + f.powi(2);
        let q = (a + b + c) / 3.0;
        let (a0, b0, c0) = (a - q, b - q, c - q);
        let p2 = a0.powi(2) + b0.powi(2) + c0.powi(2) + 2.0 * p1;
        let p = (p2 / 6.0).sqrt();
        let scale = u.iter().fold(0.0f64, |s, v| s.max(v.abs()));
        // r = det((M − qI)/p)/2, without dividing the six entries.
        let det = a0 * (b0 * c0 - f * f) - d * (d * c0 - e * f) + e * (d * f - e * b0);
        let r = (det / (2.0 * p * p * p)).clamp(-1.0, 1.0);
        Self {
            entries: u,
            q,
            p,
            r,
            scale,
        }
    }

    /// `(sin φ, cos φ)` for `φ = acos(r)/3`.
    #[inline(always)]
    fn third_angle_sincos(&self) -> (f64, f64) {
        libm::sincos(self.r.acos() / 3.0)
    }

    /// The eigenvalues (descending) and unit eigenvectors; `None` when the closed form does not
    /// determine them well (see [`sorted_eigen`]).
    #[inline(always)]
    fn eigen(&self, (sin_phi, cos_phi): (f64, f64)) -> Option<([f64; 3], [Vector3; 3])> {
        let Self {
            entries: u,
            q,
            p,
            scale,
            ..
        } = *self;
        if !p.is_finite() || p <= 1e-9 * scale {
            return None; // (nearly) a multiple of the identity
        }
        // cos(φ + 2π/3) = −(cos φ + √3·sin φ)/2: one sine-cosine pair for both roots.
        let l1 = q + 2.0 * p * cos_phi;
        let l3 = q - p * (cos_phi + 3f64.sqrt() * sin_phi);
        let l2 = 3.0 * q - l1 - l3;
        let gap = 1e-6 * scale.max(f64::MIN_POSITIVE);
        if (l1 - l2).abs() < gap || (l2 - l3).abs() < gap {
            return None;
        }
        // The eigenvector of the better isolated extreme eigenvalue first, then the middle one
        // orthogonalised against it; the third completes the right-handed frame.
        let (first, first_idx) = if l1 - l2 >= l2 - l3 { (l1, 0) } else { (l3, 2) };
        let v_first = null_vector(&u, first)?;
        let mut v2 = null_vector(&u, l2)?;
        v2 -= v_first * v2.dot(&v_first);
        let n2 = v2.norm();
        if n2 < 1e-6 {
            return None;
        }
        v2 /= n2;
        let v_other = v_first.cross(&v2);
        let vectors = if first_idx == 0 {
            [v_first, v2, v_other]
        } else {
            [v_other, v2, v_first]
        };
        Some(([l1, l2, l3], vectors))
    }
}

/// A unit vector spanning the null space of `M − λI` (assumed one-dimensional), `M` given by
/// its upper triangle: the longest cross product of two of the rows.
fn null_vector(m: &Symmetric, lambda: f64) -> Option<Vector3> {
    let [a, b, c, d, e, f] = *m;
    let (r0, r1, r2) = (
        Vector3::new(a - lambda, d, e),
        Vector3::new(d, b - lambda, f),
        Vector3::new(e, f, c - lambda),
    );
    let (c01, c02, c12) = (r0.cross(&r1), r0.cross(&r2), r1.cross(&r2));
    let (n01, n02, n12) = (c01.norm_squared(), c02.norm_squared(), c12.norm_squared());
    // The largest of the three (the last of equals, as `Iterator::max_by` picks).
    let (best, n2) = if n12 >= n02 && n12 >= n01 {
        (c12, n12)
    } else if n02 >= n01 {
        (c02, n02)
    } else {
        (c01, n01)
    };
    let n = n2.sqrt();
    (n > 0.0 && n.is_finite()).then(|| best / n)
}

fn iterative_eigen(m: &Matrix3) -> ([f64; 3], [Vector3; 3]) {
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

/// `J_p·J_pᵀ` of a 6 × n geometric Jacobian (its first three rows): the symmetric matrix whose
/// eigen-decomposition gives both ellipsoids ([`EllipsoidPair::from_gram`]).
///
/// # Examples
/// ```
/// use manipulability::translational_gram;
/// use manipulability::nalgebra::Matrix6xX;
/// let j = Matrix6xX::from_fn(2, |r, c| if r == c { 2.0 } else { 0.0 });
/// let m = translational_gram(&j);
/// assert_eq!((m[(0, 0)], m[(1, 1)], m[(2, 2)], m[(0, 1)]), (4.0, 4.0, 0.0, 0.0));
/// ```
pub fn translational_gram(j: &Matrix6xX) -> Matrix3 {
    gram(&j.fixed_rows::<3>(0))
}

/// `Jp·Jpᵀ` without allocating: the six distinct sums of `xᵢxⱼ` over the columns (in column
/// order, as `Σ c·cᵀ` adds them), mirrored.
pub(crate) fn gram<S: RawStorage<f64, U3, Dyn>>(jp: &Matrix<f64, U3, Dyn, S>) -> Matrix3 {
    let [mut xx, mut yy, mut zz, mut xy, mut xz, mut yz] = [0.0; 6];
    for c in jp.column_iter() {
        let (x, y, z) = (c[0], c[1], c[2]);
        xx += x * x;
        yy += y * y;
        zz += z * z;
        xy += x * y;
        xz += x * z;
        yz += y * z;
    }
    Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic uniform draws in [−1, 1) (a linear congruential generator).
    fn uniform_draws(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    /// The closed form agrees with the iterative solver (eigenvalues to 1e-12 relative,
    /// eigenvectors up to sign) on well-separated spectra.
    #[test]
    fn closed_form_eigen_agrees_with_the_iterative_solver() {
        let mut rnd = uniform_draws(1);
        let mut checked = 0;
        for _ in 0..2000 {
            let a = Matrix3::from_fn(|_, _| rnd());
            let m = a * a.transpose();
            let Some((l, v)) = closed_form_eigen(&m) else {
                continue;
            };
            let (li, vi) = iterative_eigen(&m);
            for k in 0..3 {
                assert!((l[k] - li[k]).abs() <= 1e-10 * li[0], "{l:?} {li:?}");
                if (l[0] - l[1]).abs() > 1e-3 * l[0] && (l[1] - l[2]).abs() > 1e-3 * l[0] {
                    assert!(
                        v[k].dot(&vi[k]).abs() > 1.0 - 1e-8,
                        "{k}: {} vs {}",
                        v[k],
                        vi[k]
                    );
                }
                assert!(((m * v[k]) - v[k] * l[k]).norm() < 1e-9 * (1.0 + l[0]));
            }
            checked += 1;
        }
        assert!(checked > 1900);
    }

    /// The pair form is two single decompositions to the bit: on random Gram matrices, and on
    /// pairs where one or both take the iterative fallback (a multiple of the identity, a
    /// double eigenvalue, rank one, zero).
    #[test]
    fn a_pair_of_decompositions_is_two_single_ones_to_the_bit() {
        let mut rnd = uniform_draws(3);
        let mut mats: Vec<Matrix3> = (0..400)
            .map(|_| {
                let a = crate::nalgebra::Matrix3x6::<f64>::from_fn(|_, _| rnd());
                a * a.transpose()
            })
            .collect();
        let u = Vector3::new(0.6, 0.0, 0.8);
        mats.extend([
            Matrix3::from_diagonal_element(2.5),
            Matrix3::from_diagonal(&Vector3::new(3.0, 1.0, 1.0)),
            u * u.transpose(),
            Matrix3::zeros(),
        ]);
        let bits = |p: &EllipsoidPair| {
            [p.velocity, p.force].map(|e| {
                let axes = e.axes.map(|a| a.map(f64::to_bits));
                (e.semi_axes.map(f64::to_bits), axes)
            })
        };
        let n = mats.len();
        for convention in [Convention::Thesis, Convention::Textbook] {
            for i in 0..n {
                // Each matrix beside its neighbour and beside each special one.
                for j in [(i + 1) % n, n - 4, n - 3, n - 2, n - 1] {
                    let pair = EllipsoidPair::from_gram_pair([&mats[i], &mats[j]], convention);
                    let single =
                        [&mats[i], &mats[j]].map(|m| EllipsoidPair::from_gram(m, convention));
                    assert_eq!(pair.map(|p| bits(&p)), single.map(|p| bits(&p)), "{i} {j}");
                }
            }
        }
    }
}
