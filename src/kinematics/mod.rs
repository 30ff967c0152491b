//! Attitude kinematics, in the one convention every model uses.
//!
//! The quaternion is stored `[q1, q2, q3, q4]` with q4 the scalar part; it rotates the
//! reference frame into the body frame, so the direction-cosine matrix
//! C = (q4^2 - q.q) I + 2 q q^T - 2 q4 S(q) maps reference-frame components to body
//! components: v_body = C v_ref. Angles are in radians.

mod euler;
mod quaternion;

pub use euler::{
    dcm_from_euler313, dcm_from_euler321, euler313_from_dcm, euler313_rates, euler321_from_dcm, euler321_rates,
    quaternion_from_euler313, quaternion_from_euler321,
};
pub use quaternion::{
    check_quaternion, dcm_from_quaternion, normalize_quaternion, principal_angle, quaternion_conjugate,
    quaternion_derivative, quaternion_from_dcm, quaternion_multiply, skew,
};

use std::f64::consts::{PI, TAU};

/// Wraps an angle into (-pi, pi] \[rad\].
pub fn wrap_to_pi(angle: f64) -> f64 {
    let wrapped = angle - TAU * ((angle + PI) / TAU).floor();
    // floor() puts exactly +pi at -pi; keep the half-open interval (-pi, pi].
    if wrapped <= -PI { wrapped + TAU } else { wrapped }
}

/// Continues `raw` (an angle known modulo 2 pi) from `previous`: returns the value
/// congruent to `raw` nearest to `previous` \[rad\].
pub fn unwrap_angle(previous: f64, raw: f64) -> f64 {
    previous + wrap_to_pi(raw - previous)
}
