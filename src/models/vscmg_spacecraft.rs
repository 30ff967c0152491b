//! VscmgSpacecraft: a rigid spacecraft carrying a fully gimballed rigid rotor (a
//! variable-speed control moment gyroscope) at its centre of mass, driven by a motor
//! torque on the rotor (eq. 13.67-13.72, Example 13.5).
//!
//! The motor torque is the only torque between the two bodies, so the spacecraft is a
//! rigid body under -M_r and the rotor a rigid body under +M_r; the total angular
//! momentum is constant. The rotor's inertia tensor turns with the rotor, so its
//! attitude relative to the spacecraft is a state too. Derivation and the differences
//! from the chapter's eq. 13.70 and Table 13.6 are in `vscmg_spacecraft.md`.

use std::f64::consts::FRAC_1_SQRT_2;

use nalgebra::{Matrix3, Vector3};

use crate::inertia::{check_tensor, tensor};
use crate::kinematics::{
    check_quaternion, dcm_from_quaternion, normalize_quaternion, principal_angle, quaternion_derivative,
};
use crate::model::{DefaultExperiment, Model, ParameterError, StateError, Variable};
use crate::models::shared::{PrincipalForm, euler_rate, mat_vec, norm};
use crate::scalar::{Scalar, c};

/// The spacecraft with a VSCMG: a rigid body carrying a fully gimballed rotor at
/// its centre of mass.
#[derive(Debug, Clone, Copy, Default)]
pub struct VscmgSpacecraft;

/// Inertia tensors and their inverses, derived once from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VscmgSpacecraftData {
    /// Spacecraft inertia tensor without the rotor, body axes [kg m^2].
    pub j: Matrix3<f64>,
    /// Its inverse [1/(kg m^2)].
    pub j_inv: Matrix3<f64>,
    /// Euler's equations of the spacecraft in principal form, where J is diagonal.
    pub principal: Option<PrincipalForm>,
    /// Rotor inertia tensor in rotor axes (= body axes when q_r is the identity) [kg m^2].
    pub j_r: Matrix3<f64>,
    /// Its inverse, zero when there is no rotor [1/(kg m^2)].
    pub j_r_inv: Matrix3<f64>,
    /// False when J_r = 0: no rotor, and omega_r is only carried along.
    pub has_rotor: bool,
}

crate::declare_model! {
    model: VscmgSpacecraft,
    name: "VscmgSpacecraft",
    description: "Rigid spacecraft with a fully gimballed rigid rotor (variable-speed control moment gyroscope) \
                  at its centre of mass, driven by a body-axis motor torque on the rotor (13.67-13.72). \
                  Total angular momentum is conserved. Defaults are Example 13.5 as the chapter's call runs it, \
                  over its first torque phase (0-5 s).",
    documentation: include_str!("vscmg_spacecraft.md"),
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 5.0, step_size: 0.01, tolerance: 1e-10 },
    parameters {
        J_xx: f64 = Variable::real("kg.m2", 4000.0, "Spacecraft inertia tensor entry (x, x) without the rotor, body axes").with_range(0.0, f64::INFINITY),
        J_yy: f64 = Variable::real("kg.m2", 7500.0, "Spacecraft inertia tensor entry (y, y) without the rotor, body axes").with_range(0.0, f64::INFINITY),
        J_zz: f64 = Variable::real("kg.m2", 8500.0, "Spacecraft inertia tensor entry (z, z) without the rotor, body axes").with_range(0.0, f64::INFINITY),
        J_xy: f64 = Variable::real("kg.m2", 0.0, "Spacecraft inertia tensor entry (x, y) without the rotor, as written in eq. 13.16"),
        J_xz: f64 = Variable::real("kg.m2", 0.0, "Spacecraft inertia tensor entry (x, z) without the rotor, as written in eq. 13.16"),
        J_yz: f64 = Variable::real("kg.m2", 0.0, "Spacecraft inertia tensor entry (y, z) without the rotor, as written in eq. 13.16"),
        Jr_xx: f64 = Variable::real("kg.m2", 50.0, "Rotor inertia tensor entry (x, x) in rotor axes (body axes while q_r is the identity)").with_range(0.0, f64::INFINITY),
        Jr_yy: f64 = Variable::real("kg.m2", 100.0, "Rotor inertia tensor entry (y, y) in rotor axes (body axes while q_r is the identity)").with_range(0.0, f64::INFINITY),
        Jr_zz: f64 = Variable::real("kg.m2", 250.0, "Rotor inertia tensor entry (z, z) in rotor axes (body axes while q_r is the identity)").with_range(0.0, f64::INFINITY),
        Jr_xy: f64 = Variable::real("kg.m2", -10.0, "Rotor inertia tensor entry (x, y) in rotor axes, as written in Example 13.5"),
        Jr_xz: f64 = Variable::real("kg.m2", 0.0, "Rotor inertia tensor entry (x, z) in rotor axes, as written in Example 13.5"),
        Jr_yz: f64 = Variable::real("kg.m2", 15.0, "Rotor inertia tensor entry (y, z) in rotor axes, as written in Example 13.5"),
    }
    inputs {
        Mr_x = Variable::real("N.m", 7.0, "Motor torque on the rotor (its reaction on the spacecraft), body x component"),
        Mr_y = Variable::real("N.m", -10.0, "Motor torque on the rotor (its reaction on the spacecraft), body y component"),
        Mr_z = Variable::real("N.m", -200.0, "Motor torque on the rotor (its reaction on the spacecraft), body z component"),
    }
    states {
        omega_r_x = Variable::real("rad/s", 0.1, "Rotor angular velocity relative to the spacecraft, rotor x component"),
        omega_r_y = Variable::real("rad/s", -0.2, "Rotor angular velocity relative to the spacecraft, rotor y component"),
        omega_r_z = Variable::real("rad/s", 0.5, "Rotor angular velocity relative to the spacecraft, rotor z component"),
        omega_x = Variable::real("rad/s", 0.0, "Spacecraft angular velocity relative to the reference frame, body x component"),
        omega_y = Variable::real("rad/s", 0.0, "Spacecraft angular velocity relative to the reference frame, body y component"),
        omega_z = Variable::real("rad/s", 0.0, "Spacecraft angular velocity relative to the reference frame, body z component"),
        q1 = Variable::real("1", FRAC_1_SQRT_2, "Spacecraft attitude quaternion, vector part 1 (reference to body)"),
        q2 = Variable::real("1", 0.0, "Spacecraft attitude quaternion, vector part 2 (reference to body)"),
        q3 = Variable::real("1", 0.0, "Spacecraft attitude quaternion, vector part 3 (reference to body)"),
        q4 = Variable::real("1", FRAC_1_SQRT_2, "Spacecraft attitude quaternion, scalar part (reference to body)"),
        qr1 = Variable::real("1", 0.0, "Rotor attitude quaternion relative to the spacecraft, vector part 1 (body to rotor axes)"),
        qr2 = Variable::real("1", 0.0, "Rotor attitude quaternion relative to the spacecraft, vector part 2 (body to rotor axes)"),
        qr3 = Variable::real("1", 0.0, "Rotor attitude quaternion relative to the spacecraft, vector part 3 (body to rotor axes)"),
        qr4 = Variable::real("1", 1.0, "Rotor attitude quaternion relative to the spacecraft, scalar part (body to rotor axes)"),
    }
    outputs {
        omega_norm = Variable::real("rad/s", 0.0, "Spacecraft angular speed |omega| (Fig. 13.16)"),
        Phi_principal = Variable::real("rad", 0.0, "Spacecraft principal rotation angle 2 acos(q4), in [0, 2 pi] (Fig. 13.16)"),
        omega_r_body_x = Variable::real("rad/s", 0.0, "Rotor angular velocity relative to the spacecraft, body x component"),
        omega_r_body_y = Variable::real("rad/s", 0.0, "Rotor angular velocity relative to the spacecraft, body y component"),
        omega_r_body_z = Variable::real("rad/s", 0.0, "Rotor angular velocity relative to the spacecraft, body z component"),
        T_rot = Variable::real("J", 0.0, "Rotational kinetic energy of spacecraft and rotor"),
        H_x = Variable::real("N.m.s", 0.0, "Total angular momentum J omega + J_r (omega + omega_r) (eq. 13.67), body x component"),
        H_y = Variable::real("N.m.s", 0.0, "Total angular momentum (eq. 13.67), body y component"),
        H_z = Variable::real("N.m.s", 0.0, "Total angular momentum (eq. 13.67), body z component"),
        H_norm = Variable::real("N.m.s", 0.0, "Magnitude of the total angular momentum"),
        H_ref_x = Variable::real("N.m.s", 0.0, "Total angular momentum in reference-frame components, X (constant)"),
        H_ref_y = Variable::real("N.m.s", 0.0, "Total angular momentum in reference-frame components, Y (constant)"),
        H_ref_z = Variable::real("N.m.s", 0.0, "Total angular momentum in reference-frame components, Z (constant)"),
    }
    view {
        reference_frame: "inertial frame",
        reference_z: Up,
        attitude: Quaternion(q1, q2, q3, q4),
        vectors {
            omega: Body(omega_x, omega_y, omega_z),
            H: Reference(H_ref_x, H_ref_y, H_ref_z),
            omega_rotor: Body(omega_r_body_x, omega_r_body_y, omega_r_body_z),
            M_rotor: Body(Mr_x, Mr_y, Mr_z),
        }
    }
}

impl Model for VscmgSpacecraft {
    type Data = VscmgSpacecraftData;

    fn data(&self, p: &Parameters) -> Result<VscmgSpacecraftData, ParameterError> {
        let j = tensor(p.J_xx, p.J_yy, p.J_zz, p.J_xy, p.J_xz, p.J_yz);
        check_tensor(&j).map_err(|error| ParameterError::PartInertia {
            part: "spacecraft",
            error,
        })?;
        let j_inv = j.try_inverse().ok_or(ParameterError::SingularInertia {
            tensor: "the spacecraft inertia tensor",
        })?;
        let j_r = tensor(p.Jr_xx, p.Jr_yy, p.Jr_zz, p.Jr_xy, p.Jr_xz, p.Jr_yz);
        let has_rotor = j_r != Matrix3::zeros();
        let j_r_inv = if has_rotor {
            check_tensor(&j_r).map_err(|error| ParameterError::OptionalPartInertia { part: "rotor", error })?;
            j_r.try_inverse().ok_or(ParameterError::SingularInertia {
                tensor: "the rotor inertia tensor",
            })?
        } else {
            Matrix3::zeros()
        };
        Ok(VscmgSpacecraftData {
            j,
            j_inv,
            principal: PrincipalForm::of(&j),
            j_r,
            j_r_inv,
            has_rotor,
        })
    }

    #[inline(always)]
    fn derivatives<S: Scalar>(&self, d: &VscmgSpacecraftData, _t: S, x: &[S], u: &[S], dx: &mut [S]) {
        let (x, u, dx) = (&x[..state::COUNT], &u[..input::COUNT], &mut dx[..state::COUNT]);
        let w_r = relative_rate(x);
        let w = body_rate(x);
        let m_r = Vector3::new(u[input::Mr_x], u[input::Mr_y], u[input::Mr_z]);
        let to_rotor = dcm_from_quaternion(&rotor_quaternion(x));
        // The spacecraft: Euler's equations under the motor's reaction -M_r.
        let dw = euler_rate(&d.j, &d.j_inv, d.principal.as_ref(), &(-m_r), &w);
        let dw_r = if d.has_rotor {
            // The rotor: Euler's equations in its own axes, where its tensor is constant,
            // for its absolute rate Omega = C_r omega + omega_r under +M_r ...
            let w_in_rotor_axes = to_rotor * w;
            let big_omega = w_in_rotor_axes + w_r;
            let d_big_omega = mat_vec(
                &d.j_r_inv,
                &(to_rotor * m_r - big_omega.cross(&mat_vec(&d.j_r, &big_omega))),
            );
            // ... less the rate of the spacecraft's omega seen from the rotor axes, which
            // turn at omega_r relative to the spacecraft.
            d_big_omega - to_rotor * dw + w_r.cross(&w_in_rotor_axes)
        } else {
            Vector3::zeros()
        };
        let dq = quaternion_derivative(&quaternion(x), &w);
        let dq_r = quaternion_derivative(&rotor_quaternion(x), &w_r);
        dx[state::omega_r_x] = dw_r.x;
        dx[state::omega_r_y] = dw_r.y;
        dx[state::omega_r_z] = dw_r.z;
        dx[state::omega_x] = dw.x;
        dx[state::omega_y] = dw.y;
        dx[state::omega_z] = dw.z;
        dx[state::q1..=state::q4].copy_from_slice(&dq);
        dx[state::qr1..=state::qr4].copy_from_slice(&dq_r);
    }

    fn outputs<S: Scalar>(&self, d: &VscmgSpacecraftData, _t: S, x: &[S], _u: &[S], y: &mut [S]) {
        let w_r = relative_rate(x);
        let w = body_rate(x);
        let q = quaternion(x);
        let to_rotor = dcm_from_quaternion(&rotor_quaternion(x));
        let big_omega = to_rotor * w + w_r;
        let h_rotor = to_rotor.transpose() * mat_vec(&d.j_r, &big_omega);
        let h_body = mat_vec(&d.j, &w);
        let h = h_body + h_rotor;
        let h_ref = dcm_from_quaternion(&q).transpose() * h;
        let w_r_body = to_rotor.transpose() * w_r;
        let half = c::<S>(0.5);
        y[output::omega_norm] = norm(&w);
        y[output::Phi_principal] = principal_angle(&q);
        y[output::omega_r_body_x..=output::omega_r_body_z].copy_from_slice(w_r_body.as_slice());
        y[output::T_rot] = w.dot(&h_body) * half + big_omega.dot(&mat_vec(&d.j_r, &big_omega)) * half;
        y[output::H_x..=output::H_z].copy_from_slice(h.as_slice());
        y[output::H_norm] = h.norm();
        y[output::H_ref_x..=output::H_ref_z].copy_from_slice(h_ref.as_slice());
    }

    fn project(&self, x: &mut [f64]) -> bool {
        let body = normalize_quaternion(&mut x[state::q1..=state::q4]);
        let rotor = normalize_quaternion(&mut x[state::qr1..=state::qr4]);
        body || rotor
    }

    fn check_state(&self, x: &[f64]) -> Result<(), StateError> {
        check_quaternion(&x[state::q1..=state::q4])?;
        check_quaternion(&x[state::qr1..=state::qr4]).map_err(|e| StateError::Part {
            part: "rotor",
            error: Box::new(e),
        })
    }
}

/// The rotor rate relative to the spacecraft, rotor axes [rad/s].
fn relative_rate<S: Scalar>(x: &[S]) -> Vector3<S> {
    Vector3::new(x[state::omega_r_x], x[state::omega_r_y], x[state::omega_r_z])
}

/// The spacecraft rate relative to the reference frame, body axes [rad/s].
fn body_rate<S: Scalar>(x: &[S]) -> Vector3<S> {
    Vector3::new(x[state::omega_x], x[state::omega_y], x[state::omega_z])
}

/// The spacecraft attitude quaternion [q1, q2, q3, q4] (reference to body).
fn quaternion<S: Scalar>(x: &[S]) -> [S; 4] {
    [x[state::q1], x[state::q2], x[state::q3], x[state::q4]]
}

/// The rotor attitude quaternion relative to the spacecraft (body to rotor axes).
fn rotor_quaternion<S: Scalar>(x: &[S]) -> [S; 4] {
    [x[state::qr1], x[state::qr2], x[state::qr3], x[state::qr4]]
}
