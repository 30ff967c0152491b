//! S1 RigidSpacecraft: Euler's equations with external torque and a full inertia
//! tensor (eq. 13.17-13.20), quaternion kinematics (eq. 13.71-13.72).
//!
//! J dw/dt = M - w x (J w), with w the body rate relative to the (inertial) reference
//! frame in body axes and M the external torque in body axes. Defaults are Ex. 13.2.

use std::f64::consts::FRAC_1_SQRT_2;

use nalgebra::{Matrix3, Vector3};

use crate::inertia::{check_tensor, tensor};
use crate::kinematics::{dcm_from_quaternion, euler313_from_dcm, euler321_from_dcm, principal_angle, quaternion_derivative};
use crate::model::{DefaultExperiment, Model, ModelDescription, ParameterError, Variable};
use crate::scalar::{Scalar, c};

/// The rigid spacecraft model (S1 in MODELS.md).
#[derive(Debug, Clone, Copy, Default)]
pub struct RigidSpacecraft;

/// Inertia tensor and its inverse, derived once from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidSpacecraftData {
    /// Inertia tensor about the centre of mass, body axes [kg m^2].
    pub j: Matrix3<f64>,
    /// Its inverse [1/(kg m^2)].
    pub j_inv: Matrix3<f64>,
}

pub(super) static DESCRIPTION: ModelDescription = ModelDescription {
    name: "RigidSpacecraft",
    description: "Rigid spacecraft with a full inertia tensor under an external body-axis torque: \
                  Euler's equations (13.17-13.20) and quaternion kinematics (13.71-13.72). \
                  Defaults are Example 13.2.",
    parameters: &[
        Variable::new("J_xx", "kg.m2", 4000.0, "Inertia tensor entry (x, x) about the centre of mass, body axes"),
        Variable::new("J_yy", "kg.m2", 7500.0, "Inertia tensor entry (y, y) about the centre of mass, body axes"),
        Variable::new("J_zz", "kg.m2", 8500.0, "Inertia tensor entry (z, z) about the centre of mass, body axes"),
        Variable::new("J_xy", "kg.m2", 0.0, "Inertia tensor entry (x, y), as written in the matrix of eq. 13.16"),
        Variable::new("J_xz", "kg.m2", 0.0, "Inertia tensor entry (x, z), as written in the matrix of eq. 13.16"),
        Variable::new("J_yz", "kg.m2", 0.0, "Inertia tensor entry (y, z), as written in the matrix of eq. 13.16"),
    ],
    inputs: &[
        Variable::new("M_x", "N.m", 0.0, "External torque about the body x axis"),
        Variable::new("M_y", "N.m", 0.0, "External torque about the body y axis"),
        Variable::new("M_z", "N.m", 0.0, "External torque about the body z axis"),
    ],
    states: &[
        Variable::new("omega_x", "rad/s", 0.1, "Body rate relative to the reference frame, body x component"),
        Variable::new("omega_y", "rad/s", -0.2, "Body rate relative to the reference frame, body y component"),
        Variable::new("omega_z", "rad/s", 0.5, "Body rate relative to the reference frame, body z component"),
        Variable::new("q1", "1", FRAC_1_SQRT_2, "Attitude quaternion, vector part 1 (reference to body)"),
        Variable::new("q2", "1", 0.0, "Attitude quaternion, vector part 2 (reference to body)"),
        Variable::new("q3", "1", 0.0, "Attitude quaternion, vector part 3 (reference to body)"),
        Variable::new("q4", "1", FRAC_1_SQRT_2, "Attitude quaternion, scalar part (reference to body)"),
    ],
    outputs: &[
        Variable::new("psi_313", "rad", 0.0, "3-1-3 Euler angle psi (first rotation, about z), unwrapped").unwrapped(),
        Variable::new("theta_313", "rad", 0.0, "3-1-3 Euler angle theta (about the new x), in [0, pi]"),
        Variable::new("phi_313", "rad", 0.0, "3-1-3 Euler angle phi (last rotation, about z), unwrapped").unwrapped(),
        Variable::new("psi_321", "rad", 0.0, "3-2-1 Euler angle psi (yaw, about z), unwrapped").unwrapped(),
        Variable::new("theta_321", "rad", 0.0, "3-2-1 Euler angle theta (pitch, about the new y), in [-pi/2, pi/2]"),
        Variable::new("phi_321", "rad", 0.0, "3-2-1 Euler angle phi (roll, about the new x), unwrapped").unwrapped(),
        Variable::new("Phi_principal", "rad", 0.0, "Principal rotation angle 2 acos(q4), in [0, 2 pi]"),
        Variable::new("beta_z", "rad", 0.0, "Nutation angle acos(C33) between the body z axis and the reference Z axis (eq. 13.66)"),
        Variable::new("T_rot", "J", 0.0, "Rotational kinetic energy w.Jw/2 (eq. 13.25)"),
        Variable::new("H_x", "N.m.s", 0.0, "Angular momentum J w, body x component"),
        Variable::new("H_y", "N.m.s", 0.0, "Angular momentum J w, body y component"),
        Variable::new("H_z", "N.m.s", 0.0, "Angular momentum J w, body z component"),
        Variable::new("H_norm", "N.m.s", 0.0, "Magnitude of the angular momentum"),
        Variable::new("H_ref_x", "N.m.s", 0.0, "Angular momentum in reference-frame components, X (constant without torque)"),
        Variable::new("H_ref_y", "N.m.s", 0.0, "Angular momentum in reference-frame components, Y (constant without torque)"),
        Variable::new("H_ref_z", "N.m.s", 0.0, "Angular momentum in reference-frame components, Z (constant without torque)"),
    ],
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 40.0, step_size: 0.01, tolerance: 1e-10 },
};

impl Model for RigidSpacecraft {
    type Data = RigidSpacecraftData;
    type State = [f64; 7];

    fn description(&self) -> &'static ModelDescription {
        &DESCRIPTION
    }

    fn data(&self, p: &[f64]) -> Result<RigidSpacecraftData, ParameterError> {
        let j = tensor(p[0], p[1], p[2], p[3], p[4], p[5]);
        check_tensor(&j).map_err(ParameterError)?;
        let j_inv = j.try_inverse().ok_or_else(|| ParameterError("the inertia tensor is singular".to_string()))?;
        Ok(RigidSpacecraftData { j, j_inv })
    }

    fn derivatives<S: Scalar>(&self, d: &RigidSpacecraftData, _t: S, x: &[S], u: &[S], dx: &mut [S]) {
        // Fixed-length views: one bounds check each instead of one per element.
        let (x, u, dx) = (&x[..7], &u[..3], &mut dx[..7]);
        let w = Vector3::new(x[0], x[1], x[2]);
        let m = Vector3::new(u[0], u[1], u[2]);
        let dw = mat_vec(&d.j_inv, &(m - w.cross(&mat_vec(&d.j, &w))));
        let dq = quaternion_derivative(&[x[3], x[4], x[5], x[6]], &w);
        dx[0] = dw.x;
        dx[1] = dw.y;
        dx[2] = dw.z;
        dx[3] = dq[0];
        dx[4] = dq[1];
        dx[5] = dq[2];
        dx[6] = dq[3];
    }

    fn outputs<S: Scalar>(&self, d: &RigidSpacecraftData, _t: S, x: &[S], _u: &[S], y: &mut [S]) {
        let j = d.j.map(c::<S>);
        let w = Vector3::new(x[0], x[1], x[2]);
        let q = [x[3], x[4], x[5], x[6]];
        let dcm = dcm_from_quaternion(&q);
        let e313 = euler313_from_dcm(&dcm);
        let e321 = euler321_from_dcm(&dcm);
        let h = j * w;
        let h_ref = dcm.transpose() * h;
        let one = S::one();
        y[..3].copy_from_slice(&e313);
        y[3..6].copy_from_slice(&e321);
        y[6] = principal_angle(&q);
        y[7] = dcm[(2, 2)].clamp(-one, one).acos();
        y[8] = w.dot(&h) * c::<S>(0.5);
        y[9..12].copy_from_slice(h.as_slice());
        y[12] = h.norm();
        y[13..16].copy_from_slice(h_ref.as_slice());
    }

    fn project(&self, x: &mut [f64]) -> bool {
        normalize_quaternion(&mut x[3..7])
    }

    fn check_state(&self, x: &[f64]) -> Result<(), String> {
        check_quaternion(&x[3..7])
    }
}

/// m v for a constant matrix and a vector of any scalar, without first converting
/// the whole matrix (this is the hot path of every step).
#[inline(always)]
fn mat_vec<S: Scalar>(m: &Matrix3<f64>, v: &Vector3<S>) -> Vector3<S> {
    let row = |r: usize| c::<S>(m[(r, 0)]) * v.x + c::<S>(m[(r, 1)]) * v.y + c::<S>(m[(r, 2)]) * v.z;
    Vector3::new(row(0), row(1), row(2))
}

/// Renormalises a quaternion whose norm has drifted by more than 1e-13; returns
/// whether it changed. The threshold keeps the first-same-as-last derivative valid
/// over most steps, where the drift is far below the integration error.
pub fn normalize_quaternion(q: &mut [f64]) -> bool {
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if (norm - 1.0).abs() > 1e-13 && norm > 0.0 {
        q.iter_mut().for_each(|v| *v /= norm);
        true
    } else {
        false
    }
}

/// A quaternion state must be finite and not near zero (it is renormalised on stepping).
pub fn check_quaternion(q: &[f64]) -> Result<(), String> {
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !norm.is_finite() || norm < 1e-6 {
        return Err(format!("the attitude quaternion ({}, {}, {}, {}) has norm {norm:e}; it must be a unit quaternion", q[0], q[1], q[2], q[3]));
    }
    Ok(())
}
