//! Newton's law for a vehicle flying over the rotating, oblate Earth, in body axes, for
//! checking the aircraft models' small coefficients of gravity, curvature and Earth
//! rotation by numerical differentiation (an independent route to eq. 13.139-13.140
//! and 13.160).
//!
//! dv/dt|body = f + C g_NED - (w + C (w_t + 2 W)) x v, with C the 3-2-1 rotation from
//! north-east-down to body axes, w the body rate relative to the local horizon, w_t the
//! horizon's rotation (v_E/r, -v_N/r, -v_E tan(lat)/r) and W the Earth's rate
//! (cos lat, 0, -sin lat) Omega; f, the aerodynamic and thrust force per mass, is held
//! in body axes (the stability derivatives add to it).

use attitude::environment::EARTH_ROTATION_RATE;
use nalgebra::{Matrix3, Vector3};

/// The place and attitude of the law's evaluation.
#[derive(Debug, Clone, Copy)]
pub struct Frame {
    /// Distance from the Earth's centre [m].
    pub r: f64,
    /// Geocentric latitude [rad].
    pub lat: f64,
    /// Radial gravity, down [m/s^2].
    pub g_c: f64,
    /// Gravity north [m/s^2].
    pub g_delta: f64,
}

/// NED to body, 3-2-1 angles (psi, theta, phi).
pub fn ned_to_body(psi: f64, theta: f64, phi: f64) -> Matrix3<f64> {
    let c1 = |a: f64| Matrix3::new(1.0, 0.0, 0.0, 0.0, a.cos(), a.sin(), 0.0, -a.sin(), a.cos());
    let c2 = |a: f64| Matrix3::new(a.cos(), 0.0, -a.sin(), 0.0, 1.0, 0.0, a.sin(), 0.0, a.cos());
    let c3 = |a: f64| Matrix3::new(a.cos(), a.sin(), 0.0, -a.sin(), a.cos(), 0.0, 0.0, 0.0, 1.0);
    c1(phi) * c2(theta) * c3(psi)
}

/// Body-axis acceleration dv/dt for body velocity `v`, rate `w` relative to the
/// horizon, attitude `c` and force per mass `f`.
pub fn body_acceleration(
    frame: &Frame,
    v: &Vector3<f64>,
    w: &Vector3<f64>,
    c: &Matrix3<f64>,
    f: &Vector3<f64>,
) -> Vector3<f64> {
    let v_ned = c.transpose() * v;
    let horizon = Vector3::new(
        v_ned.y / frame.r,
        -v_ned.x / frame.r,
        -v_ned.y * frame.lat.tan() / frame.r,
    );
    let earth = EARTH_ROTATION_RATE * Vector3::new(frame.lat.cos(), 0.0, -frame.lat.sin());
    let gravity = c * Vector3::new(frame.g_delta, 0.0, frame.g_c);
    f + gravity - (w + c * (horizon + 2.0 * earth)).cross(v)
}

/// Central difference of `g` at 0 in each of `n` directions.
pub fn jacobian_at_zero(n: usize, g: impl Fn(&[f64]) -> Vec<f64>) -> Vec<Vec<f64>> {
    let h = 1e-6;
    (0..n)
        .map(|k| {
            let mut plus = vec![0.0; n];
            let mut minus = vec![0.0; n];
            plus[k] = h;
            minus[k] = -h;
            g(&plus)
                .iter()
                .zip(g(&minus))
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        })
        .collect()
}
