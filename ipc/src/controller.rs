//! Quaternion-feedback PD attitude control for a rigid spacecraft (the example
//! controller the plant server is tested with).
//!
//! M = -Kp J sign(q4e) q_e - Kd J omega, with q_e the vector part of the error
//! quaternion (the rotation from the reference attitude to the body) and omega the
//! body rate [rad/s], both in body axes; M is the body-axis torque [N.m]. For small
//! errors q_e ≈ theta/2, so each axis obeys theta'' + Kd theta' + (Kp/2) theta = 0:
//! Kp = 2 wn^2 and Kd = 2 zeta wn give natural frequency wn and damping zeta. The
//! sign(q4e) factor takes the short way round. Gyroscopic coupling is not cancelled.

use attitude::kinematics::{principal_angle, quaternion_conjugate, quaternion_multiply};

/// A PD law with gains scaled by the inertia tensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdController {
    /// Inertia tensor, body axes [kg.m2], row-major.
    pub j_kg_m2: [[f64; 3]; 3],
    /// Attitude gain Kp [1/s^2].
    pub kp_per_s2: f64,
    /// Rate gain Kd [1/s].
    pub kd_per_s: f64,
    /// Reference attitude quaternion [q1, q2, q3, q4] (reference frame to desired body).
    pub reference: [f64; 4],
}

impl PdController {
    /// Gains for natural frequency `wn_rad_s` [rad/s] and damping ratio `zeta` [1].
    pub fn new(j_kg_m2: [[f64; 3]; 3], wn_rad_s: f64, zeta: f64, reference: [f64; 4]) -> Self {
        PdController {
            j_kg_m2,
            kp_per_s2: 2.0 * wn_rad_s * wn_rad_s,
            kd_per_s: 2.0 * zeta * wn_rad_s,
            reference,
        }
    }

    /// Body-axis torque [N.m] for attitude `q` and body rate `omega_rad_s`.
    pub fn torque(&self, q: &[f64; 4], omega_rad_s: &[f64; 3]) -> [f64; 3] {
        let e = error_quaternion(&self.reference, q);
        let sign = if e[3] < 0.0 { -1.0 } else { 1.0 };
        let mut m = [0.0; 3];
        for (i, mi) in m.iter_mut().enumerate() {
            let row = &self.j_kg_m2[i];
            let jq = row[0] * e[0] + row[1] * e[1] + row[2] * e[2];
            let jw = row[0] * omega_rad_s[0] + row[1] * omega_rad_s[1] + row[2] * omega_rad_s[2];
            *mi = -self.kp_per_s2 * sign * jq - self.kd_per_s * jw;
        }
        m
    }
}

/// The rotation from the reference attitude `reference` to the body attitude `q`:
/// C(e) = C(q) C(reference)^T.
pub fn error_quaternion(reference: &[f64; 4], q: &[f64; 4]) -> [f64; 4] {
    quaternion_multiply(&quaternion_conjugate(reference), q)
}

/// The attitude error [rad]: the principal angle of the error quaternion taken the
/// short way, in [0, pi].
pub fn attitude_error_rad(reference: &[f64; 4], q: &[f64; 4]) -> f64 {
    let mut e = error_quaternion(reference, q);
    if e[3] < 0.0 {
        e.iter_mut().for_each(|v| *v = -*v);
    }
    // Normalise: the plant's quaternion is unit only to ~1e-13, and acos near 1 would
    // turn that into a spurious error of ~1e-6 rad.
    let norm = e.iter().map(|v| v * v).sum::<f64>().sqrt();
    e.iter_mut().for_each(|v| *v /= norm);
    // 2 acos(q4) is ill-conditioned near zero; 2 atan2(|q_vec|, q4) is not.
    let vec_norm = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
    let angle = 2.0 * vec_norm.atan2(e[3]);
    debug_assert!((angle - principal_angle(&e)).abs() < 1e-6);
    angle
}

#[cfg(test)]
mod tests {
    use super::*;
    use attitude::kinematics::quaternion_from_euler313;

    #[test]
    fn error_is_zero_at_reference_and_torque_opposes_error() {
        let r = quaternion_from_euler313(0.3, 0.2, 0.1);
        assert!(attitude_error_rad(&r, &r) < 1e-12);
        let c = PdController::new(
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            1.0,
            1.0,
            [0.0, 0.0, 0.0, 1.0],
        );
        let small = [0.01, 0.0, 0.0, (1.0f64 - 1e-4).sqrt()];
        assert!(c.torque(&small, &[0.0; 3])[0] < 0.0);
        assert!((attitude_error_rad(&[0.0, 0.0, 0.0, 1.0], &small) - 0.02).abs() < 1e-5);
    }
}
