//! Euler angles 3-1-3 and 3-2-1 to and from the direction-cosine matrix.
//!
//! Both sequences are written (psi, theta, phi): psi about the first axis, theta about
//! the second, phi about the third, each a rotation of the frame, as the kinematics module states.

use nalgebra::{Matrix3, Vector3};

use super::quaternion::quaternion_from_dcm;
use crate::scalar::{Scalar, atan2};

/// Frame rotation about axis 1 by `a` [rad].
fn c1(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c)
}

/// Frame rotation about axis 2 by `a` [rad].
fn c2(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)
}

/// Frame rotation about axis 3 by `a` [rad].
fn c3(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

/// C = C3(phi) C1(theta) C3(psi).
pub fn dcm_from_euler313(psi: f64, theta: f64, phi: f64) -> Matrix3<f64> {
    c3(phi) * c1(theta) * c3(psi)
}

/// C = C1(phi) C2(theta) C3(psi).
pub fn dcm_from_euler321(psi: f64, theta: f64, phi: f64) -> Matrix3<f64> {
    c1(phi) * c2(theta) * c3(psi)
}

/// Quaternion (q4 >= 0) of the 3-1-3 angles (psi, theta, phi) \[rad\].
pub fn quaternion_from_euler313(psi: f64, theta: f64, phi: f64) -> [f64; 4] {
    quaternion_from_dcm(&dcm_from_euler313(psi, theta, phi))
}

/// Quaternion (q4 >= 0) of the 3-2-1 angles (psi, theta, phi) \[rad\].
pub fn quaternion_from_euler321(psi: f64, theta: f64, phi: f64) -> [f64; 4] {
    quaternion_from_dcm(&dcm_from_euler321(psi, theta, phi))
}

/// 3-1-3 angles (psi, theta, phi) of C, theta in [0, pi], psi and phi in (-pi, pi].
/// From C13 = sin(phi) sin(theta), C23 = cos(phi) sin(theta), C33 = cos(theta),
/// C31 = sin(theta) sin(psi), C32 = -sin(theta) cos(psi).
pub fn euler313_from_dcm<S: Scalar>(m: &Matrix3<S>) -> [S; 3] {
    let one = S::one();
    let theta = m[(2, 2)].clamp(-one, one).acos();
    let psi = atan2(m[(2, 0)], -m[(2, 1)]);
    let phi = atan2(m[(0, 2)], m[(1, 2)]);
    [psi, theta, phi]
}

/// 3-2-1 angles (psi, theta, phi) of C, theta in [-pi/2, pi/2].
/// From C11 = cos(theta) cos(psi), C12 = cos(theta) sin(psi), C13 = -sin(theta),
/// C23 = sin(phi) cos(theta), C33 = cos(phi) cos(theta).
pub fn euler321_from_dcm<S: Scalar>(m: &Matrix3<S>) -> [S; 3] {
    let one = S::one();
    let theta = -(m[(0, 2)].clamp(-one, one)).asin();
    let psi = atan2(m[(0, 1)], m[(0, 0)]);
    let phi = atan2(m[(1, 2)], m[(2, 2)]);
    [psi, theta, phi]
}

/// Rates of the 3-1-3 angles from body rates, eq. 13.41 (singular at theta = 0, pi).
pub fn euler313_rates(angles: [f64; 3], w: &Vector3<f64>) -> [f64; 3] {
    let [_, theta, phi] = angles;
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    [
        (sp * w.x + cp * w.y) / st,
        cp * w.x - sp * w.y,
        w.z - (sp * ct * w.x + cp * ct * w.y) / st,
    ]
}

/// Rates of the 3-2-1 angles from body rates, eq. 13.65 (singular at theta = +-pi/2).
pub fn euler321_rates(angles: [f64; 3], w: &Vector3<f64>) -> [f64; 3] {
    let [_, theta, phi] = angles;
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = phi.sin_cos();
    [
        (sp * w.y + cp * w.z) / ct,
        cp * w.y - sp * w.z,
        w.x + (sp * w.y + cp * w.z) * st / ct,
    ]
}
