//! Building blocks several models share (kept out of the model files so each of
//! them stays physics only).

use nalgebra::{Matrix3, Vector3};

use crate::model::ParameterError;
use crate::scalar::{Scalar, c};

/// m v for a constant matrix and a vector of any scalar, without first converting
/// the whole matrix (this is the hot path of every step).
#[inline(always)]
pub fn mat_vec<S: Scalar>(m: &Matrix3<f64>, v: &Vector3<S>) -> Vector3<S> {
    let row = |r: usize| c::<S>(m[(r, 0)]) * v.x + c::<S>(m[(r, 1)]) * v.y + c::<S>(m[(r, 2)]) * v.z;
    Vector3::new(row(0), row(1), row(2))
}

/// |v|, with the derivative at v = 0 taken as zero rather than 0/0: the norm has no
/// derivative there, and a dual-number sqrt(0) would give NaN to every Jacobian that
/// reads it (|H| of a spacecraft at rest, say); zero is what a central difference gives.
#[inline(always)]
pub fn norm<S: Scalar>(v: &Vector3<S>) -> S {
    if crate::scalar::re(v.norm_squared()) == 0.0 {
        S::zero()
    } else {
        v.norm()
    }
}

/// Radius of the sphere the aircraft models measure altitude from \[m\]: the EGM96
/// reference (equatorial) radius, 6 378 136.3 m (the chapter's `rm` is 6378.14 km).
pub const EARTH_RADIUS: f64 = crate::environment::ZonalGravity::EGM96.radius;

/// Says why a parameter that must be a positive length, mass, area or speed is not.
pub fn check_positive(name: &'static str, value: f64) -> Result<(), ParameterError> {
    if value > 0.0 {
        Ok(())
    } else {
        Err(ParameterError::NotPositive { name, value })
    }
}

/// Euler's equations about principal axes (eq. 13.32) with torque:
/// dω_x/dt = M_x / J_xx + (J_yy − J_zz)/J_xx ω_y ω_z, and cyclically.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrincipalForm {
    /// 1/J_xx, 1/J_yy, 1/J_zz [1/(kg m^2)].
    pub inverse: [f64; 3],
    /// (J_yy − J_zz)/J_xx, (J_zz − J_xx)/J_yy, (J_xx − J_yy)/J_zz \[1\].
    pub coupling: [f64; 3],
}

impl PrincipalForm {
    /// The principal form of a tensor whose body axes are principal axes (no products
    /// of inertia), which a step evaluates with a third of the arithmetic of the full
    /// tensor; `None` for any other tensor.
    pub fn of(j: &Matrix3<f64>) -> Option<Self> {
        let diagonal = j[(0, 1)] == 0.0 && j[(0, 2)] == 0.0 && j[(1, 2)] == 0.0;
        let (jx, jy, jz) = (j[(0, 0)], j[(1, 1)], j[(2, 2)]);
        diagonal.then(|| PrincipalForm {
            inverse: [1.0 / jx, 1.0 / jy, 1.0 / jz],
            coupling: [(jy - jz) / jx, (jz - jx) / jy, (jx - jy) / jz],
        })
    }
}

/// dω/dt = J⁻¹ (M − ω × J ω) of a rigid body with tensor `j` (inverse `j_inv`, principal
/// form `principal` where it has one) under the torque `m`, all in body axes.
#[inline(always)]
pub fn euler_rate<S: Scalar>(
    j: &Matrix3<f64>,
    j_inv: &Matrix3<f64>,
    principal: Option<&PrincipalForm>,
    m: &Vector3<S>,
    w: &Vector3<S>,
) -> Vector3<S> {
    match principal {
        Some(p) => {
            let (inv, k) = (p.inverse.map(c::<S>), p.coupling.map(c::<S>));
            Vector3::new(
                m.x * inv[0] + k[0] * w.y * w.z,
                m.y * inv[1] + k[1] * w.z * w.x,
                m.z * inv[2] + k[2] * w.x * w.y,
            )
        }
        None => mat_vec(j_inv, &(*m - w.cross(&mat_vec(j, w)))),
    }
}
