//! Manipulability from Jacobians: ellipsoids, scalar measures and the alignment index of
//! two ellipsoids (the human–robot index of the thesis, thesis §3.5–3.6, Machines 2022 eq. 5).
//!
//! Pure mathematics on Jacobian matrices: nothing here knows about patients or stations.
//! No NaN leaves the crate: singular and near-singular matrices are handled explicitly
//! (see [`SINGULAR_RTOL`]).
//!
//! ```
//! use manipulability::{alignment_index, Convention, EllipsoidPair, Matrix3xX};
//! // A planar-ish arm: two joints moving the tip along x and y.
//! let jp = Matrix3xX::from_column_slice(&[1.0, 0.0, 0.0, 0.0, 0.5, 0.0]);
//! let pair = EllipsoidPair::from_translational(&jp, Convention::Thesis);
//! let v = pair.velocity.normalised();
//! assert!((alignment_index(&v, &v) - 1.0).abs() < 1e-12);
//! ```
#![warn(missing_docs)]

mod ellipsoid;
mod index;
mod measures;

pub use ellipsoid::{
    translational_gram, Convention, Ellipsoid, EllipsoidKind, EllipsoidPair, SINGULAR_RTOL,
};
pub use index::alignment_index;
pub use measures::{
    force_capacity, force_capacity_general, inverse_condition_number, torque_capacity,
    torque_capacity_any_direction, yoshikawa, yoshikawa_general, yoshikawa_translational,
    MeasureError,
};

pub use nalgebra;

/// 3 × n matrix, `f64` (translational Jacobian block).
pub type Matrix3xX = nalgebra::Matrix3xX<f64>;
/// 6 × n matrix, `f64` (geometric Jacobian, linear rows first).
pub type Matrix6xX = nalgebra::Matrix6xX<f64>;
/// 3-vector, `f64`.
pub type Vector3 = nalgebra::Vector3<f64>;
/// 3 × 3 matrix, `f64`.
pub type Matrix3 = nalgebra::Matrix3<f64>;
