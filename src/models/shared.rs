//! Building blocks several models share (kept out of the model files so each of
//! them stays physics only).

use nalgebra::{Matrix3, Vector3};

use crate::scalar::{Scalar, c};

/// m v for a constant matrix and a vector of any scalar, without first converting
/// the whole matrix (this is the hot path of every step).
#[inline(always)]
pub fn mat_vec<S: Scalar>(m: &Matrix3<f64>, v: &Vector3<S>) -> Vector3<S> {
    let row = |r: usize| c::<S>(m[(r, 0)]) * v.x + c::<S>(m[(r, 1)]) * v.y + c::<S>(m[(r, 2)]) * v.z;
    Vector3::new(row(0), row(1), row(2))
}
