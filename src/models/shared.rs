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

/// |v|, with the derivative at v = 0 taken as zero rather than 0/0: a magnitude output
/// (|H| of a spacecraft at rest) then has a finite Jacobian there, the one a central
/// difference gives.
pub fn norm<S: Scalar>(v: &Vector3<S>) -> S {
    if crate::scalar::re(v.norm_squared()) == 0.0 { S::zero() } else { v.norm() }
}

/// Radius of the sphere the aircraft models measure altitude from [m]: the EGM96
/// reference (equatorial) radius, 6 378 136.3 m (the chapter's `rm` is 6378.14 km).
pub const EARTH_RADIUS: f64 = crate::environment::ZonalGravity::EGM96.radius;

/// Says why a parameter that must be a positive length, mass, area or speed is not.
pub fn check_positive(name: &str, value: f64) -> Result<(), crate::model::ParameterError> {
    if value > 0.0 {
        Ok(())
    } else {
        Err(crate::model::ParameterError(format!("{name} must be positive but is {}", crate::format::Short(value))))
    }
}
