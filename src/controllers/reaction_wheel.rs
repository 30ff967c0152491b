//! ReactionWheelController: the quaternion-feedback PD law of
//! [`super::attitude_pd`], commanded through up to four reaction wheels instead of an
//! external torque.
//!
//! The desired body torque M_d = -J (Kp sign(e4) e + Kd omega) is produced by the
//! wheels' reaction: a motor torque u_i on wheel i (about its spin axis a_i) acts on
//! the body as -u_i a_i, so the body torque is -A u with A = [a_1 .. a_n] (3 x n, body
//! axes). The commands are the least-squares (minimum-norm) solution
//! u = -A^T (A A^T)^-1 M_d, zero for the wheels beyond `n_wheels`. Wheel momentum is
//! not fed back and gyroscopic coupling is not cancelled, as in the PD law.
//!
//! Defaults: Ex. 13.2's inertia, the PD law's gains and reference, three wheels along
//! the body axes (a fourth, skewed along (1, 1, 1)/sqrt 3, when `n_wheels` = 4). Its
//! outputs `u_1..u_4` are the wheel-torque inputs of a reaction-wheel plant of the same
//! names, its inputs the plant's body rates and quaternion.

use nalgebra::{Matrix3, SMatrix, Vector3};

use super::attitude_pd::error_quaternion;
use crate::inertia::tensor;
use crate::model::{Model, ParameterError, Variable};
use crate::models::shared::mat_vec;
use crate::scalar::{Scalar, c};

/// The reaction-wheel attitude controller.
#[derive(Debug, Clone, Copy, Default)]
pub struct ReactionWheelController;

/// Gains, reference and the wheel-command map derived from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReactionWheelData {
    /// J Kp [N.m].
    pub j_kp: Matrix3<f64>,
    /// J Kd [N.m.s].
    pub j_kd: Matrix3<f64>,
    /// Conjugate of the unit reference quaternion.
    pub reference_conjugate: [f64; 4],
    /// u = command M_d: -A^T (A A^T)^-1, rows beyond n_wheels zero \[1\].
    pub command: SMatrix<f64, 4, 3>,
}

const S3: f64 = 0.577_350_269_189_625_8; // 1/sqrt(3)

declare_pd_controller! {
    model: ReactionWheelController,
    name: "ReactionWheelController",
    description: "Quaternion-feedback PD attitude controller commanding up to four reaction wheels: the desired body torque \\
                  M_d = -J (Kp sign(e4) e + Kd omega) becomes wheel motor torques u = -A^T (A A^T)^-1 M_d, A the wheel axes. \\
                  Its inputs are the plant's body rates and quaternion; its outputs u_1..u_4 are the plant's wheel-torque inputs.",
    documentation: include_str!("reaction_wheel.md"),
    parameters {
        n_wheels: i32 = Variable::integer(3, "Number of wheels in use, 3 or 4 (the first n_wheels axes)").with_range(3.0, 4.0),
        a1_x: f64 = Variable::real("1", 1.0, "Spin axis of wheel 1, body x component"),
        a1_y: f64 = Variable::real("1", 0.0, "Spin axis of wheel 1, body y component"),
        a1_z: f64 = Variable::real("1", 0.0, "Spin axis of wheel 1, body z component"),
        a2_x: f64 = Variable::real("1", 0.0, "Spin axis of wheel 2, body x component"),
        a2_y: f64 = Variable::real("1", 1.0, "Spin axis of wheel 2, body y component"),
        a2_z: f64 = Variable::real("1", 0.0, "Spin axis of wheel 2, body z component"),
        a3_x: f64 = Variable::real("1", 0.0, "Spin axis of wheel 3, body x component"),
        a3_y: f64 = Variable::real("1", 0.0, "Spin axis of wheel 3, body y component"),
        a3_z: f64 = Variable::real("1", 1.0, "Spin axis of wheel 3, body z component"),
        a4_x: f64 = Variable::real("1", S3, "Spin axis of wheel 4, body x component"),
        a4_y: f64 = Variable::real("1", S3, "Spin axis of wheel 4, body y component"),
        a4_z: f64 = Variable::real("1", S3, "Spin axis of wheel 4, body z component"),
    }
    outputs {
        u_1 = Variable::real("N.m", 0.0, "Commanded motor torque on wheel 1, about its spin axis"),
        u_2 = Variable::real("N.m", 0.0, "Commanded motor torque on wheel 2, about its spin axis"),
        u_3 = Variable::real("N.m", 0.0, "Commanded motor torque on wheel 3, about its spin axis"),
        u_4 = Variable::real("N.m", 0.0, "Commanded motor torque on wheel 4, about its spin axis (0 with three wheels)"),
    }
}

impl Model for ReactionWheelController {
    type Data = ReactionWheelData;

    fn data(&self, p: &Parameters) -> Result<ReactionWheelData, ParameterError> {
        let pd = super::attitude_pd::gains(
            tensor(p.J_xx, p.J_yy, p.J_zz, p.J_xy, p.J_xz, p.J_yz),
            p.omega_n,
            p.zeta,
            [p.q1_ref, p.q2_ref, p.q3_ref, p.q4_ref],
        )?;
        let axes = [
            [p.a1_x, p.a1_y, p.a1_z],
            [p.a2_x, p.a2_y, p.a2_z],
            [p.a3_x, p.a3_y, p.a3_z],
            [p.a4_x, p.a4_y, p.a4_z],
        ];
        let n = p.n_wheels as usize;
        let mut a = SMatrix::<f64, 3, 4>::zeros();
        for (k, axis) in axes.iter().enumerate().take(n) {
            let v = Vector3::from(*axis);
            if !(v.norm() > 1e-6) {
                return Err(ParameterError::NotADirection {
                    name: format!("the spin axis of wheel {}", k + 1),
                });
            }
            a.set_column(k, &v.normalize());
        }
        let gram = a * a.transpose();
        let inverse = gram
            .try_inverse()
            .filter(|_| gram.determinant().abs() > 1e-9)
            .ok_or_else(|| {
                ParameterError::Inconsistent(format!(
                    "the axes of the {n} wheels do not span three dimensions, so no wheel torques give every body torque"
                ))
            })?;
        Ok(ReactionWheelData {
            j_kp: pd.j_kp,
            j_kd: pd.j_kd,
            reference_conjugate: pd.reference_conjugate,
            command: -(a.transpose() * inverse),
        })
    }

    fn derivatives<S: Scalar>(&self, _d: &ReactionWheelData, _t: S, _x: &[S], _u: &[S], _dx: &mut [S]) {}

    fn outputs<S: Scalar>(&self, d: &ReactionWheelData, _t: S, _x: &[S], u: &[S], y: &mut [S]) {
        let w = Vector3::new(u[0], u[1], u[2]);
        let (e, e4) = error_quaternion(&d.reference_conjugate, &[u[3], u[4], u[5], u[6]]);
        let e = if e4 < S::zero() { -e } else { e };
        let m = -(mat_vec(&d.j_kp, &e) + mat_vec(&d.j_kd, &w));
        for (i, yi) in y.iter_mut().enumerate().take(4) {
            *yi = c::<S>(d.command[(i, 0)]) * m.x + c::<S>(d.command[(i, 1)]) * m.y + c::<S>(d.command[(i, 2)]) * m.z;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ParameterSet;

    fn data(p: &[f64]) -> Result<ReactionWheelData, ParameterError> {
        ReactionWheelController.data(&Parameters::from_values(p))
    }

    #[test]
    fn the_wheels_reaction_is_the_pd_torque() {
        // For any error and rate, -A u equals the PD law's body torque.
        for n in [3.0, 4.0] {
            let mut p = DESCRIPTION.default_parameters();
            p[parameter::n_wheels] = n;
            let d = data(&p).unwrap();
            let pd = super::super::attitude_pd::AttitudePdController;
            let pd_data = pd
                .data(&super::super::attitude_pd::Parameters::from_values(
                    &super::super::attitude_pd::DESCRIPTION.default_parameters(),
                ))
                .unwrap();
            let u = [0.03, -0.02, 0.05, 0.1, -0.2, 0.3, 0.9];
            let (mut cmd, mut m) = ([0.0; 4], [0.0; 3]);
            ReactionWheelController.outputs(&d, 0.0, &[], &u, &mut cmd);
            pd.outputs(&pd_data, 0.0, &[], &u, &mut m);
            let a = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [S3, S3, S3]];
            for axis in 0..3 {
                let reaction: f64 = (0..n as usize).map(|k| -cmd[k] * a[k][axis]).sum();
                assert!(
                    (reaction - m[axis]).abs() < 1e-9 * m[axis].abs().max(1.0),
                    "n = {n}, axis {axis}: {reaction} vs {}",
                    m[axis]
                );
            }
            if n == 3.0 {
                assert_eq!(cmd[3], 0.0, "a wheel not in use gets no command");
            }
        }
    }

    #[test]
    fn axes_that_do_not_span_space_are_refused() {
        let mut p = DESCRIPTION.default_parameters();
        p[parameter::a3_x] = 1.0;
        p[parameter::a3_z] = 0.0;
        assert!(matches!(data(&p), Err(ParameterError::Inconsistent(why)) if why.contains("do not span")));
        let mut p = DESCRIPTION.default_parameters();
        p[parameter::a2_y] = 0.0;
        assert!(data(&p).unwrap_err().to_string().contains("wheel 2"));
    }
}
