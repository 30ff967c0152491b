//! Quaternion algebra and the direction-cosine matrix (eq. 13.71-13.72).

use nalgebra::{Matrix3, Vector3};

use crate::model::StateError;
use crate::scalar::{Scalar, c};

/// The skew-symmetric cross-product matrix S(v) of eq. 13.20: S(a) b = a x b.
pub fn skew<S: Scalar>(v: &Vector3<S>) -> Matrix3<S> {
    let z = S::zero();
    Matrix3::new(z, -v.z, v.y, v.z, z, -v.x, -v.y, v.x, z)
}

/// C = (q4^2 - q.q) I + 2 q q^T - 2 q4 S(q): reference-to-body direction cosines.
pub fn dcm_from_quaternion<S: Scalar>(q: &[S; 4]) -> Matrix3<S> {
    let v = Vector3::new(q[0], q[1], q[2]);
    let s = q[3];
    let two = c::<S>(2.0);
    Matrix3::identity() * (s * s - v.dot(&v)) + v * v.transpose() * two - skew(&v) * (two * s)
}

/// The unit quaternion of a direction-cosine matrix, with q4 >= 0 (Shepperd's method,
/// which divides by the largest of the four candidates and so never loses precision).
pub fn quaternion_from_dcm(m: &Matrix3<f64>) -> [f64; 4] {
    let tr = m.trace();
    let candidates = [m[(0, 0)], m[(1, 1)], m[(2, 2)], tr];
    let (imax, _) = candidates
        .iter()
        .enumerate()
        .fold((0, f64::MIN), |best, (i, &v)| if v > best.1 { (i, v) } else { best });
    // With C = (q4^2 - q.q) I + 2 q q^T - 2 q4 S(q): C12 - C21 = 4 q4 q3, etc.
    let mut q = match imax {
        0 => {
            let q1 = 0.5 * (1.0 + 2.0 * m[(0, 0)] - tr).sqrt();
            let f = 0.25 / q1;
            [
                q1,
                f * (m[(0, 1)] + m[(1, 0)]),
                f * (m[(0, 2)] + m[(2, 0)]),
                f * (m[(1, 2)] - m[(2, 1)]),
            ]
        }
        1 => {
            let q2 = 0.5 * (1.0 + 2.0 * m[(1, 1)] - tr).sqrt();
            let f = 0.25 / q2;
            [
                f * (m[(0, 1)] + m[(1, 0)]),
                q2,
                f * (m[(1, 2)] + m[(2, 1)]),
                f * (m[(2, 0)] - m[(0, 2)]),
            ]
        }
        2 => {
            let q3 = 0.5 * (1.0 + 2.0 * m[(2, 2)] - tr).sqrt();
            let f = 0.25 / q3;
            [
                f * (m[(0, 2)] + m[(2, 0)]),
                f * (m[(1, 2)] + m[(2, 1)]),
                q3,
                f * (m[(0, 1)] - m[(1, 0)]),
            ]
        }
        _ => {
            let q4 = 0.5 * (1.0 + tr).sqrt();
            let f = 0.25 / q4;
            [
                f * (m[(1, 2)] - m[(2, 1)]),
                f * (m[(2, 0)] - m[(0, 2)]),
                f * (m[(0, 1)] - m[(1, 0)]),
                q4,
            ]
        }
    };
    if q[3] < 0.0 {
        q.iter_mut().for_each(|v| *v = -*v);
    }
    q
}

/// dq/dt = (1/2) Omega(omega) q of eq. 13.71-13.72, with omega the body rate relative
/// to the reference frame in body axes [rad/s]: dq/dt = (q4 omega - omega x q)/2,
/// dq4/dt = -(omega . q)/2.
pub fn quaternion_derivative<S: Scalar>(q: &[S; 4], w: &Vector3<S>) -> [S; 4] {
    let half = c::<S>(0.5);
    let v = Vector3::new(q[0], q[1], q[2]);
    let dv = (w * q[3] - w.cross(&v)) * half;
    [dv.x, dv.y, dv.z, -w.dot(&v) * half]
}

/// The quaternion of the rotation "first a, then b" in this convention, so that
/// C(quaternion_multiply(a, b)) = C(b) C(a).
pub fn quaternion_multiply(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    let va = Vector3::new(a[0], a[1], a[2]);
    let vb = Vector3::new(b[0], b[1], b[2]);
    let v = va * b[3] + vb * a[3] - vb.cross(&va);
    [v.x, v.y, v.z, a[3] * b[3] - va.dot(&vb)]
}

/// The inverse rotation of a unit quaternion.
pub fn quaternion_conjugate(q: &[f64; 4]) -> [f64; 4] {
    [-q[0], -q[1], -q[2], q[3]]
}

/// Principal rotation angle Phi = 2 acos(q4) in [0, 2 pi] \[rad\].
pub fn principal_angle<S: Scalar>(q: &[S; 4]) -> S {
    let one = S::one();
    c::<S>(2.0) * q[3].clamp(-one, one).acos()
}

/// Renormalises a quaternion whose norm has drifted by more than 1e-13; returns
/// whether it changed. The threshold keeps the first-same-as-last derivative valid
/// over most steps, where the drift is far below the integration error.
pub fn normalize_quaternion(q: &mut [f64]) -> bool {
    // Decided on the squared norm (|q|^2 - 1 = 2 (|q| - 1) to first order), so the
    // step that needs no renormalisation, the usual one, waits for no square root.
    let norm_squared = q.iter().map(|v| v * v).sum::<f64>();
    if (norm_squared - 1.0).abs() > 2e-13 && norm_squared > 0.0 {
        // Entries beyond 1.3e154 overflow the squared norm: scale by the largest first
        // (dividing by an infinite norm made the zero quaternion).
        let norm = if norm_squared.is_finite() {
            norm_squared.sqrt()
        } else {
            let largest = q.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            largest * q.iter().map(|v| (v / largest) * (v / largest)).sum::<f64>().sqrt()
        };
        q.iter_mut().for_each(|v| *v /= norm);
        true
    } else {
        false
    }
}

/// An attitude quaternion [q1, q2, q3, q4] as a state must be finite and not near
/// zero (a run normalises it at its start and on stepping, so it need not be of unit norm).
pub fn check_quaternion(q: &[f64]) -> Result<(), StateError> {
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !norm.is_finite() || norm < 1e-6 {
        return Err(StateError::NotARotation {
            quaternion: [q[0], q[1], q[2], q[3]],
            norm,
        });
    }
    Ok(())
}
