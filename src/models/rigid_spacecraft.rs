//! RigidSpacecraft: Euler's equations with external torque and a full inertia
//! tensor (eq. 13.17-13.20), quaternion kinematics (eq. 13.71-13.72).
//!
//! J dw/dt = M - w x (J w), with w the body rate relative to the (inertial) reference
//! frame in body axes and M the external torque in body axes. Defaults are Ex. 13.2.

use std::f64::consts::FRAC_1_SQRT_2;

use nalgebra::{Matrix3, Vector3};

use crate::inertia::{check_tensor, tensor};
use crate::kinematics::{
    check_quaternion, dcm_from_quaternion, euler313_from_dcm, euler321_from_dcm, normalize_quaternion, principal_angle,
    quaternion_derivative,
};
use crate::model::{DefaultExperiment, ModeShape, Model, ParameterError, StateError, Variable};
use crate::models::shared::{PrincipalForm, euler_rate, norm};
use crate::scalar::{Scalar, c};

/// The rigid spacecraft: Euler's equations with external torque and a full inertia
/// tensor, quaternion attitude.
#[derive(Debug, Clone, Copy, Default)]
pub struct RigidSpacecraft;

/// Inertia tensor and its inverse, derived once from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidSpacecraftData {
    /// Inertia tensor about the centre of mass, body axes [kg m^2].
    pub j: Matrix3<f64>,
    /// Its inverse [1/(kg m^2)].
    pub j_inv: Matrix3<f64>,
    /// The coefficients of Euler's equations in principal form when the tensor is
    /// diagonal (the body axes are principal axes), which a step evaluates with a
    /// third of the arithmetic of the full tensor.
    pub principal: Option<PrincipalForm>,
}

crate::declare_model! {
    model: RigidSpacecraft,
    name: "RigidSpacecraft",
    description: "Rigid spacecraft with a full inertia tensor under an external body-axis torque: \
                  Euler's equations (13.17-13.20) and quaternion kinematics (13.71-13.72). \
                  Defaults are Example 13.2.",
    documentation: include_str!("rigid_spacecraft.md"),
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 40.0, step_size: 0.01, tolerance: 1e-10 },
    parameters {
        J_xx: f64 = Variable::real("kg.m2", 4000.0, "Inertia tensor entry (x, x) about the centre of mass, body axes"),
        J_yy: f64 = Variable::real("kg.m2", 7500.0, "Inertia tensor entry (y, y) about the centre of mass, body axes"),
        J_zz: f64 = Variable::real("kg.m2", 8500.0, "Inertia tensor entry (z, z) about the centre of mass, body axes"),
        J_xy: f64 = Variable::real("kg.m2", 0.0, "Inertia tensor entry (x, y), as written in the matrix of eq. 13.16"),
        J_xz: f64 = Variable::real("kg.m2", 0.0, "Inertia tensor entry (x, z), as written in the matrix of eq. 13.16"),
        J_yz: f64 = Variable::real("kg.m2", 0.0, "Inertia tensor entry (y, z), as written in the matrix of eq. 13.16"),
    }
    inputs {
        M_x = Variable::real("N.m", 0.0, "External torque about the body x axis"),
        M_y = Variable::real("N.m", 0.0, "External torque about the body y axis"),
        M_z = Variable::real("N.m", 0.0, "External torque about the body z axis"),
    }
    states {
        omega_x = Variable::real("rad/s", 0.1, "Body rate relative to the reference frame, body x component"),
        omega_y = Variable::real("rad/s", -0.2, "Body rate relative to the reference frame, body y component"),
        omega_z = Variable::real("rad/s", 0.5, "Body rate relative to the reference frame, body z component"),
        q1 = Variable::real("1", FRAC_1_SQRT_2, "Attitude quaternion, vector part 1 (reference to body)"),
        q2 = Variable::real("1", 0.0, "Attitude quaternion, vector part 2 (reference to body)"),
        q3 = Variable::real("1", 0.0, "Attitude quaternion, vector part 3 (reference to body)"),
        q4 = Variable::real("1", FRAC_1_SQRT_2, "Attitude quaternion, scalar part (reference to body)"),
    }
    outputs {
        psi_313 = Variable::real("rad", 0.0, "3-1-3 Euler angle psi (first rotation, about z), unwrapped").unwrapped(),
        theta_313 = Variable::real("rad", 0.0, "3-1-3 Euler angle theta (about the new x), in [0, pi]"),
        phi_313 = Variable::real("rad", 0.0, "3-1-3 Euler angle phi (last rotation, about z), unwrapped").unwrapped(),
        psi_321 = Variable::real("rad", 0.0, "3-2-1 Euler angle psi (yaw, about z), unwrapped").unwrapped(),
        theta_321 = Variable::real("rad", 0.0, "3-2-1 Euler angle theta (pitch, about the new y), in [-pi/2, pi/2]"),
        phi_321 = Variable::real("rad", 0.0, "3-2-1 Euler angle phi (roll, about the new x), unwrapped").unwrapped(),
        Phi_principal = Variable::real("rad", 0.0, "Principal rotation angle 2 acos(q4), in [0, 2 pi]"),
        beta_z = Variable::real("rad", 0.0, "Nutation angle acos(C33) between the body z axis and the reference Z axis (eq. 13.66)"),
        T_rot = Variable::real("J", 0.0, "Rotational kinetic energy w.Jw/2 (eq. 13.25)"),
        H_x = Variable::real("N.m.s", 0.0, "Angular momentum J w, body x component"),
        H_y = Variable::real("N.m.s", 0.0, "Angular momentum J w, body y component"),
        H_z = Variable::real("N.m.s", 0.0, "Angular momentum J w, body z component"),
        H_norm = Variable::real("N.m.s", 0.0, "Magnitude of the angular momentum"),
        omega_xy = Variable::real("rad/s", 0.0, "Transverse body rate sqrt(omega_x^2 + omega_y^2): the precession rate of Figs. 13.6 and 13.8"),
        H_ref_x = Variable::real("N.m.s", 0.0, "Angular momentum in reference-frame components, X (constant without torque)"),
        H_ref_y = Variable::real("N.m.s", 0.0, "Angular momentum in reference-frame components, Y (constant without torque)"),
        H_ref_z = Variable::real("N.m.s", 0.0, "Angular momentum in reference-frame components, Z (constant without torque)"),
    }
    view {
        reference_frame: "inertial frame",
        reference_z: Up,
        attitude: Quaternion(q1, q2, q3, q4),
        vectors {
            omega: Body(omega_x, omega_y, omega_z),
            H: Reference(H_ref_x, H_ref_y, H_ref_z),
            M: Body(M_x, M_y, M_z),
        }
    }
}

impl Model for RigidSpacecraft {
    type Data = RigidSpacecraftData;

    fn data(&self, p: &Parameters) -> Result<RigidSpacecraftData, ParameterError> {
        let j = tensor(p.J_xx, p.J_yy, p.J_zz, p.J_xy, p.J_xz, p.J_yz);
        check_tensor(&j)?;
        let j_inv = j.try_inverse().ok_or(ParameterError::SingularInertia {
            tensor: "the inertia tensor",
        })?;
        Ok(RigidSpacecraftData {
            j,
            j_inv,
            principal: PrincipalForm::of(&j),
        })
    }

    #[inline(always)]
    fn derivatives<S: Scalar>(&self, d: &RigidSpacecraftData, _t: S, x: &[S], u: &[S], dx: &mut [S]) {
        // Fixed-length views: one bounds check each instead of one per element.
        let (x, u, dx) = (&x[..state::COUNT], &u[..input::COUNT], &mut dx[..state::COUNT]);
        let w = Vector3::new(x[state::omega_x], x[state::omega_y], x[state::omega_z]);
        let m = Vector3::new(u[input::M_x], u[input::M_y], u[input::M_z]);
        let dw = euler_rate(&d.j, &d.j_inv, d.principal.as_ref(), &m, &w);
        let dq = quaternion_derivative(&quaternion(x), &w);
        dx[state::omega_x] = dw.x;
        dx[state::omega_y] = dw.y;
        dx[state::omega_z] = dw.z;
        dx[state::q1..=state::q4].copy_from_slice(&dq);
    }

    fn outputs<S: Scalar>(&self, d: &RigidSpacecraftData, _t: S, x: &[S], _u: &[S], y: &mut [S]) {
        let j = d.j.map(c::<S>);
        let w = Vector3::new(x[state::omega_x], x[state::omega_y], x[state::omega_z]);
        let q = quaternion(x);
        let dcm = dcm_from_quaternion(&q);
        let e313 = euler313_from_dcm(&dcm);
        let e321 = euler321_from_dcm(&dcm);
        let h = j * w;
        let h_ref = dcm.transpose() * h;
        let one = S::one();
        y[output::psi_313..=output::phi_313].copy_from_slice(&e313);
        y[output::psi_321..=output::phi_321].copy_from_slice(&e321);
        y[output::Phi_principal] = principal_angle(&q);
        y[output::beta_z] = dcm[(2, 2)].clamp(-one, one).acos();
        y[output::T_rot] = w.dot(&h) * c::<S>(0.5);
        y[output::H_x..=output::H_z].copy_from_slice(h.as_slice());
        y[output::H_norm] = norm(&h);
        y[output::omega_xy] = norm(&Vector3::new(w.x, w.y, S::zero()));
        y[output::H_ref_x..=output::H_ref_z].copy_from_slice(h_ref.as_slice());
    }

    fn project(&self, x: &mut [f64]) -> bool {
        normalize_quaternion(&mut x[state::q1..=state::q4])
    }

    fn check_state(&self, x: &[f64]) -> Result<(), StateError> {
        check_quaternion(&x[state::q1..=state::q4])
    }

    /// "nutation" for an oscillatory mode carried by the body rates: about a steady
    /// spin the rates, linearised alone (the attitude held), have one such pair at
    /// the nutation frequency (a real pair instead for a spin about the intermediate
    /// axis, which is left unnamed, as is the zero eigenvalue along the spin axis).
    fn mode_name(&self, _data: &RigidSpacecraftData, mode: &ModeShape) -> Option<&'static str> {
        let oscillatory = mode.im > 1e-9 * mode.re.abs().max(mode.im);
        let rates = mode
            .participation
            .get(state::omega_x..=state::omega_z)?
            .iter()
            .fold(0.0_f64, |a, v| a.max(*v));
        (oscillatory && rates >= 1.0 - 1e-12).then_some("nutation")
    }
}

/// The attitude quaternion [q1, q2, q3, q4] of a state.
fn quaternion<S: Scalar>(x: &[S]) -> [S; 4] {
    [x[state::q1], x[state::q2], x[state::q3], x[state::q4]]
}
