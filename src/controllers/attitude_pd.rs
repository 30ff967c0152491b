//! AttitudePdController: quaternion-feedback PD attitude control with gains scaled
//! by the spacecraft's inertia tensor.
//!
//! M = -J (Kp sign(e4) e + Kd omega), with e (vector part) and e4 (scalar part) the
//! error quaternion, the rotation from the reference attitude to the body attitude
//! (C(e) = C(q) C(q_ref)^T), omega the body rate [rad/s] and M the body-axis torque
//! [N.m], all in body axes. For small errors e ≈ theta/2 about each body axis, so
//! with Kp = 2 omega_n^2 and Kd = 2 zeta omega_n every axis obeys
//! theta'' + 2 zeta omega_n theta' + omega_n^2 theta = 0 (gyroscopic coupling is
//! not cancelled). The sign(e4) factor takes the short way round.
//!
//! Defaults: Ex. 13.2's inertia, omega_n = 0.3 rad/s and zeta = 0.9 (settling time
//! 4/(zeta omega_n) ≈ 15 s) and the identity reference, so Ex. 13.2's tumbling body
//! (90 deg away, 0.55 rad/s) comes to rest at the reference well within a minute.

use nalgebra::{Matrix3, Vector3};

use crate::inertia::tensor;
use crate::model::{Model, ParameterError, Variable};
use crate::models::shared::mat_vec;
use crate::scalar::{Scalar, c};

/// The PD attitude controller.
#[derive(Debug, Clone, Copy, Default)]
pub struct AttitudePdController;

/// Gains and reference derived from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudePdData {
    /// J Kp [N.m]: the torque per unit error-quaternion component.
    pub j_kp: Matrix3<f64>,
    /// J Kd [N.m.s]: the torque per unit body rate.
    pub j_kd: Matrix3<f64>,
    /// Conjugate of the unit reference quaternion [q1, q2, q3, q4].
    pub reference_conjugate: [f64; 4],
}

declare_pd_controller! {
    model: AttitudePdController,
    name: "AttitudePdController",
    description: "Quaternion-feedback PD attitude controller M = -J (Kp sign(e4) e + Kd omega) with the error quaternion \
                  e of the body relative to the reference attitude, Kp = 2 omega_n^2 and Kd = 2 zeta omega_n. \
                  Its inputs are the plant's body rates and quaternion; its outputs M_x M_y M_z are the plant's torque inputs.",
    documentation: include_str!("attitude_pd.md"),
    parameters {}
    outputs {
        M_x = Variable::real("N.m", 0.0, "Commanded torque about the body x axis"),
        M_y = Variable::real("N.m", 0.0, "Commanded torque about the body y axis"),
        M_z = Variable::real("N.m", 0.0, "Commanded torque about the body z axis"),
    }
}

impl Model for AttitudePdController {
    type Data = AttitudePdData;

    fn data(&self, p: &Parameters) -> Result<AttitudePdData, ParameterError> {
        gains(
            tensor(p.J_xx, p.J_yy, p.J_zz, p.J_xy, p.J_xz, p.J_yz),
            p.omega_n,
            p.zeta,
            [p.q1_ref, p.q2_ref, p.q3_ref, p.q4_ref],
        )
    }

    fn derivatives<S: Scalar>(&self, _d: &AttitudePdData, _t: S, _x: &[S], _u: &[S], _dx: &mut [S]) {}

    fn outputs<S: Scalar>(&self, d: &AttitudePdData, _t: S, _x: &[S], u: &[S], y: &mut [S]) {
        let w = Vector3::new(u[0], u[1], u[2]);
        let (e, e4) = error_quaternion(&d.reference_conjugate, &[u[3], u[4], u[5], u[6]]);
        let e = if e4 < S::zero() { -e } else { e };
        let m = -(mat_vec(&d.j_kp, &e) + mat_vec(&d.j_kd, &w));
        y[0] = m.x;
        y[1] = m.y;
        y[2] = m.z;
    }
}

/// The PD law's gains and unit reference from its parameters (shared with the
/// reaction-wheel controller).
pub(super) fn gains(j: Matrix3<f64>, omega_n: f64, zeta: f64, r: [f64; 4]) -> Result<AttitudePdData, ParameterError> {
    if !(omega_n > 0.0) {
        return Err(ParameterError::OutOfRange {
            name: "omega_n",
            range: "> 0 rad/s",
            value: omega_n,
        });
    }
    if !(zeta >= 0.0) {
        return Err(ParameterError::OutOfRange {
            name: "zeta",
            range: ">= 0",
            value: zeta,
        });
    }
    let norm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(norm > 1e-6) {
        return Err(ParameterError::NotARotation {
            name: "the reference quaternion",
            quaternion: r,
        });
    }
    let kp = 2.0 * omega_n * omega_n;
    let kd = 2.0 * zeta * omega_n;
    Ok(AttitudePdData {
        j_kp: j * kp,
        j_kd: j * kd,
        reference_conjugate: [-r[0] / norm, -r[1] / norm, -r[2] / norm, r[3] / norm],
    })
}

/// Vector and scalar part of conj(q_ref) ⊗ q/|q|, with `a` = conj(q_ref), in the
/// product convention of [`crate::kinematics::quaternion_multiply`] (C(a ⊗ b) = C(b) C(a)),
/// here C(e) = C(q) C(q_ref)^T. The measured quaternion is normalised (it is the
/// attitude it points along, as the reference is), so the torque does not scale with
/// its norm. A (near-)zero one carries no attitude: its error is taken as zero, so only
/// the rate term acts. (Refusing it broke importers whose first step runs before the
/// plant's outputs reach the controller: FMPy's SSP simulation steps it with zeros.)
pub(super) fn error_quaternion<S: Scalar>(a: &[f64; 4], q: &[S; 4]) -> (Vector3<S>, S) {
    let norm = q.iter().fold(S::zero(), |sum, v| sum + *v * *v).sqrt();
    let scale = if norm > c::<S>(MIN_MEASURED_NORM) {
        S::one() / norm
    } else {
        S::zero()
    };
    let va = Vector3::new(c::<S>(a[0]), c::<S>(a[1]), c::<S>(a[2]));
    let vq = Vector3::new(q[0], q[1], q[2]) * scale;
    let q4 = q[3] * scale;
    let a4 = c::<S>(a[3]);
    let v = va * q4 + vq * a4 - vq.cross(&va);
    (v, a4 * q4 - va.dot(&vq))
}

/// The smallest norm of a measured quaternion taken as a rotation: the reference
/// quaternion's bound.
const MIN_MEASURED_NORM: f64 = 1e-6;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::{quaternion_conjugate, quaternion_from_euler313, quaternion_multiply};
    use crate::model::ParameterSet;

    #[test]
    fn error_quaternion_matches_the_kinematics_product() {
        let r = quaternion_from_euler313(0.3, 1.1, -0.4);
        let q = quaternion_from_euler313(-0.2, 0.7, 2.0);
        let (v, s) = error_quaternion(&quaternion_conjugate(&r), &q);
        let expected = quaternion_multiply(&quaternion_conjugate(&r), &q);
        for (a, b) in [v.x, v.y, v.z, s].iter().zip(expected) {
            assert!((a - b).abs() < 1e-15);
        }
    }

    #[test]
    fn torque_is_zero_at_rest_at_the_reference_and_opposes_a_small_error() {
        let ctl = AttitudePdController;
        let d = ctl
            .data(&Parameters::from_values(&DESCRIPTION.default_parameters()))
            .unwrap();
        let mut y = [0.0; 3];
        ctl.outputs(&d, 0.0, &[], &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], &mut y);
        assert_eq!(y, [0.0; 3]);
        // A small rotation about body x (theta = 0.01 rad), at rest: M_x = -J_xx Kp theta/2.
        let theta: f64 = 0.01;
        let u = [0.0, 0.0, 0.0, (theta / 2.0).sin(), 0.0, 0.0, (theta / 2.0).cos()];
        ctl.outputs(&d, 0.0, &[], &u, &mut y);
        let kp = 2.0 * 0.3 * 0.3;
        assert!((y[0] + 4000.0 * kp * (theta / 2.0).sin()).abs() < 1e-9, "{y:?}");
        assert!(y[1].abs() < 1e-12 && y[2].abs() < 1e-12);
        // The same error with the quaternion's sign flipped gives the same torque.
        let flipped = u.map(|v| -v);
        let mut y2 = [0.0; 3];
        ctl.outputs(
            &d,
            0.0,
            &[],
            &[0.0, 0.0, 0.0, flipped[3], flipped[4], flipped[5], flipped[6]],
            &mut y2,
        );
        assert_eq!(y, y2);
    }

    #[test]
    fn the_measured_quaternion_is_normalised_and_a_zero_one_gives_no_attitude_torque() {
        let ctl = AttitudePdController;
        let d = ctl
            .data(&Parameters::from_values(&DESCRIPTION.default_parameters()))
            .unwrap();
        let torque = |q: [f64; 4]| {
            let mut y = [0.0; 3];
            ctl.outputs(&d, 0.0, &[], &[0.01, -0.02, 0.03, q[0], q[1], q[2], q[3]], &mut y);
            y
        };
        let unit = torque([0.5, 0.5, 0.5, 0.5]);
        for (k, y) in torque([5.0, 5.0, 5.0, 5.0]).iter().enumerate() {
            assert!((y - unit[k]).abs() <= 1e-12 * unit[k].abs(), "{y} vs {}", unit[k]);
        }
        // No attitude term: the rate term alone, as at the reference attitude.
        let rate_only = torque([0.0, 0.0, 0.0, 1.0]);
        for q in [[0.0; 4], [1e-9, 0.0, 0.0, 0.0]] {
            assert_eq!(torque(q), rate_only, "{q:?}");
        }
    }

    #[test]
    fn inadmissible_gains_and_references_are_refused() {
        let ctl = AttitudePdController;
        let mut p = DESCRIPTION.default_parameters();
        p[parameter::omega_n] = 0.0;
        let err = ctl.data(&Parameters::from_values(&p)).unwrap_err();
        assert!(
            matches!(err, ParameterError::OutOfRange { name: "omega_n", .. }),
            "{err}"
        );
        assert_eq!(err.to_string(), "omega_n must be > 0 rad/s but is 0");
        let mut p = DESCRIPTION.default_parameters();
        p[parameter::q1_ref..=parameter::q4_ref].copy_from_slice(&[0.0; 4]);
        let err = ctl.data(&Parameters::from_values(&p)).unwrap_err();
        assert!(matches!(err, ParameterError::NotARotation { .. }), "{err}");
        assert_eq!(
            err.to_string(),
            "the reference quaternion (0, 0, 0, 0) is not a rotation"
        );
    }
}
