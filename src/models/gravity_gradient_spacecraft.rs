//! GravityGradientSpacecraft: a rigid spacecraft in a circular orbit under the
//! gravity-gradient torque (eq. 13.87-13.91), its attitude taken relative to the
//! orbiting local-vertical frame (eq. 13.92-13.93).
//!
//! Orbit frame O: o1 along the orbital velocity, o2 along the orbit normal (the
//! orbital angular momentum), o3 = o1 x o2 along the local vertical, away from the
//! planet. O turns at n about o2. The quaternion q rotates O into the body frame, so
//! the body components of o2 and o3 are the second and third columns of C(q). Body
//! rates omega are inertial. Defaults are Example 13.6 (the ISS in its principal
//! axes, as Table 13.8 simulates it).

use std::f64::consts::TAU;

use nalgebra::{Matrix3, Vector3};

use crate::inertia::{check_tensor, tensor};
use crate::kinematics::{
    check_quaternion, dcm_from_quaternion, euler321_from_dcm, normalize_quaternion, quaternion_derivative,
};
use crate::model::{DefaultExperiment, ModeShape, Model, ParameterError, StateError, Variable};
use crate::models::shared::{mat_vec, norm};
use crate::scalar::{Scalar, c};

/// The gravity-gradient spacecraft: a rigid body in a circular orbit, its attitude
/// relative to the orbiting local-vertical frame.
#[derive(Debug, Clone, Copy, Default)]
pub struct GravityGradientSpacecraft;

/// The orbit rate of Example 13.6: a 93-minute circular orbit [rad/s].
pub const EX13_6_ORBIT_RATE: f64 = TAU / (93.0 * 60.0);

/// Inertia, orbit rate and torque coefficient, derived once from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GravityGradientData {
    /// Inertia tensor about the centre of mass, body axes [kg m^2].
    pub j: Matrix3<f64>,
    /// Its inverse [1/(kg m^2)].
    pub j_inv: Matrix3<f64>,
    /// Orbit rate n [rad/s].
    pub n: f64,
    /// Orbit radius r = (mu/n^2)^(1/3) \[m\].
    pub r: f64,
    /// Gravity-gradient coefficient 3 mu/r^3 [1/s^2] (equal to 3 n^2).
    pub k: f64,
}

crate::declare_model! {
    model: GravityGradientSpacecraft,
    name: "GravityGradientSpacecraft",
    description: "Rigid spacecraft in a circular orbit under the gravity-gradient torque 3 mu/r^3 (r_hat x J r_hat) \
                  (13.87-13.91), attitude relative to the orbiting local-vertical frame (13.92-13.93) as a quaternion, \
                  3-2-1 roll, pitch and yaw as outputs. Equilibrium omega = (0, n, 0) with body axes on the orbit frame; \
                  linear librations 13.94-13.98, stability 13.100. Defaults are Example 13.6 (ISS).",
    documentation: include_str!("gravity_gradient_spacecraft.md"),
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 2.0 * 93.0 * 60.0, step_size: 10.0, tolerance: 1e-10 },
    parameters {
        J_xx: f64 = Variable::real("kg.m2", 127_538_483.852694, "Inertia tensor entry (x, x), body axes; x is along the orbital velocity at equilibrium"),
        J_yy: f64 = Variable::real("kg.m2", 201_272_329.171876, "Inertia tensor entry (y, y), body axes; y is along the orbit normal at equilibrium"),
        J_zz: f64 = Variable::real("kg.m2", 106_892_554.975429, "Inertia tensor entry (z, z), body axes; z is along the local vertical at equilibrium"),
        J_xy: f64 = Variable::real("kg.m2", 0.0, "Inertia tensor entry (x, y), as written in the matrix of eq. 13.16"),
        J_xz: f64 = Variable::real("kg.m2", 0.0, "Inertia tensor entry (x, z), as written in the matrix of eq. 13.16"),
        J_yz: f64 = Variable::real("kg.m2", 0.0, "Inertia tensor entry (y, z), as written in the matrix of eq. 13.16"),
        n: f64 = Variable::real("rad/s", EX13_6_ORBIT_RATE, "Orbit rate of the circular orbit (2 pi over the period)").with_range(0.0, f64::INFINITY),
        mu: f64 = Variable::real("m3/s2", 3.986004e14, "Gravitational parameter of the planet (Earth, as Table 13.8)").with_range(0.0, f64::INFINITY),
    }
    inputs {
        M_x = Variable::real("N.m", 0.0, "External torque besides the gravity gradient (control, disturbance), body x axis"),
        M_y = Variable::real("N.m", 0.0, "External torque besides the gravity gradient (control, disturbance), body y axis"),
        M_z = Variable::real("N.m", 0.0, "External torque besides the gravity gradient (control, disturbance), body z axis"),
    }
    states {
        omega_x = Variable::real("rad/s", 0.0, "Inertial body rate, body x component").with_nominal(1e-3),
        omega_y = Variable::real("rad/s", EX13_6_ORBIT_RATE, "Inertial body rate, body y component (n at equilibrium)").with_nominal(1e-3),
        omega_z = Variable::real("rad/s", 1e-5, "Inertial body rate, body z component (Ex. 13.6 starts with a 1e-5 rad/s yaw-rate disturbance)").with_nominal(1e-3),
        q1 = Variable::real("1", 0.0, "Attitude quaternion relative to the orbit frame, vector part 1 (orbit to body)"),
        q2 = Variable::real("1", 0.0, "Attitude quaternion relative to the orbit frame, vector part 2 (orbit to body)"),
        q3 = Variable::real("1", 0.0, "Attitude quaternion relative to the orbit frame, vector part 3 (orbit to body)"),
        q4 = Variable::real("1", 1.0, "Attitude quaternion relative to the orbit frame, scalar part (orbit to body)"),
    }
    outputs {
        roll = Variable::real("rad", 0.0, "3-2-1 roll angle phi of the body relative to the orbit frame (about x, last), unwrapped").unwrapped(),
        pitch = Variable::real("rad", 0.0, "3-2-1 pitch angle theta of the body relative to the orbit frame (about y), in [-pi/2, pi/2]"),
        yaw = Variable::real("rad", 0.0, "3-2-1 yaw angle psi of the body relative to the orbit frame (about z, first), unwrapped").unwrapped(),
        omega_rel_x = Variable::real("rad/s", 0.0, "Body rate relative to the orbit frame, omega - n o2, body x component"),
        omega_rel_y = Variable::real("rad/s", 0.0, "Body rate relative to the orbit frame, omega - n o2, body y component"),
        omega_rel_z = Variable::real("rad/s", 0.0, "Body rate relative to the orbit frame, omega - n o2, body z component"),
        M_gg_x = Variable::real("N.m", 0.0, "Gravity-gradient torque 3 mu/r^3 (r_hat x J r_hat), body x component (eq. 13.90)"),
        M_gg_y = Variable::real("N.m", 0.0, "Gravity-gradient torque, body y component (eq. 13.90)"),
        M_gg_z = Variable::real("N.m", 0.0, "Gravity-gradient torque, body z component (eq. 13.90)"),
        T_rot = Variable::real("J", 0.0, "Rotational kinetic energy omega.J omega/2 with the inertial rates"),
        H_x = Variable::real("N.m.s", 0.0, "Angular momentum J omega, body x component"),
        H_y = Variable::real("N.m.s", 0.0, "Angular momentum J omega, body y component"),
        H_z = Variable::real("N.m.s", 0.0, "Angular momentum J omega, body z component"),
        H_norm = Variable::real("N.m.s", 0.0, "Magnitude of the angular momentum"),
        E_jacobi = Variable::real("J", 0.0, "Jacobi integral w.Jw/2 - n^2 o2.J o2/2 + (3 mu/2 r^3) o3.J o3, w = omega_rel: constant without external torque"),
    }
    view {
        reference_frame: "orbit frame",
        reference_z: Up,
        attitude: Quaternion(q1, q2, q3, q4),
        vectors {
            omega: Body(omega_x, omega_y, omega_z),
            omega_rel: Body(omega_rel_x, omega_rel_y, omega_rel_z),
            H: Body(H_x, H_y, H_z),
            M_gg: Body(M_gg_x, M_gg_y, M_gg_z),
            M: Body(M_x, M_y, M_z),
        }
    }
}

/// What the derivative and output functions share: the attitude and the vectors the
/// torque and the kinematics need, all in body components.
struct Frame<S: Scalar> {
    /// Orbit-to-body direction cosines of the normalised quaternion.
    dcm: Matrix3<S>,
    /// Inertial body rate [rad/s].
    omega: Vector3<S>,
    /// Body rate relative to the orbit frame [rad/s].
    omega_rel: Vector3<S>,
    /// Orbit normal o2.
    normal: Vector3<S>,
    /// Local vertical o3 (r_hat).
    vertical: Vector3<S>,
    /// Gravity-gradient torque [N m].
    torque: Vector3<S>,
}

impl<S: Scalar> Frame<S> {
    fn new(d: &GravityGradientData, x: &[S]) -> Self {
        let q = quaternion(x);
        // C(q) is quadratic in q: dividing by |q|^2 gives the rotation of q/|q|, so the
        // physics depends on the attitude only, never on the quaternion's norm.
        let norm2 = q.iter().fold(S::zero(), |a, v| a + *v * *v);
        let dcm = dcm_from_quaternion(&q) / norm2;
        let omega = Vector3::new(x[state::omega_x], x[state::omega_y], x[state::omega_z]);
        let normal: Vector3<S> = dcm.column(1).into_owned();
        let vertical: Vector3<S> = dcm.column(2).into_owned();
        let omega_rel = omega - normal * c::<S>(d.n);
        let torque = vertical.cross(&mat_vec(&d.j, &vertical)) * c::<S>(d.k);
        Frame {
            dcm,
            omega,
            omega_rel,
            normal,
            vertical,
            torque,
        }
    }
}

impl Model for GravityGradientSpacecraft {
    type Data = GravityGradientData;

    fn data(&self, p: &Parameters) -> Result<GravityGradientData, ParameterError> {
        let j = tensor(p.J_xx, p.J_yy, p.J_zz, p.J_xy, p.J_xz, p.J_yz);
        check_tensor(&j)?;
        let j_inv = j.try_inverse().ok_or(ParameterError::SingularInertia {
            tensor: "the inertia tensor",
        })?;
        if !(p.n > 0.0 && p.mu > 0.0) {
            return Err(ParameterError::NotAllPositive(
                "the orbit rate n and the gravitational parameter mu must be positive".to_string(),
            ));
        }
        let r = (p.mu / (p.n * p.n)).cbrt();
        Ok(GravityGradientData {
            j,
            j_inv,
            n: p.n,
            r,
            k: 3.0 * p.mu / (r * r * r),
        })
    }

    #[inline(always)]
    fn derivatives<S: Scalar>(&self, d: &GravityGradientData, _t: S, x: &[S], u: &[S], dx: &mut [S]) {
        let (x, u, dx) = (&x[..state::COUNT], &u[..input::COUNT], &mut dx[..state::COUNT]);
        let f = Frame::new(d, x);
        let m = Vector3::new(u[input::M_x], u[input::M_y], u[input::M_z]);
        // Euler's equations with the inertial rate (13.91 for a full tensor).
        let dw = mat_vec(&d.j_inv, &(m + f.torque - f.omega.cross(&mat_vec(&d.j, &f.omega))));
        // The attitude relative to the orbit frame turns at the relative rate.
        let dq = quaternion_derivative(&quaternion(x), &f.omega_rel);
        dx[state::omega_x] = dw.x;
        dx[state::omega_y] = dw.y;
        dx[state::omega_z] = dw.z;
        dx[state::q1..=state::q4].copy_from_slice(&dq);
    }

    fn outputs<S: Scalar>(&self, d: &GravityGradientData, _t: S, x: &[S], _u: &[S], y: &mut [S]) {
        let f = Frame::new(d, x);
        let [yaw, pitch, roll] = euler321_from_dcm(&f.dcm);
        let h = mat_vec(&d.j, &f.omega);
        let half = c::<S>(0.5);
        let n2 = c::<S>(d.n * d.n);
        let jacobi = f.omega_rel.dot(&mat_vec(&d.j, &f.omega_rel)) * half
            - f.normal.dot(&mat_vec(&d.j, &f.normal)) * n2 * half
            + f.vertical.dot(&mat_vec(&d.j, &f.vertical)) * c::<S>(d.k) * half;
        y[output::roll] = roll;
        y[output::pitch] = pitch;
        y[output::yaw] = yaw;
        y[output::omega_rel_x..=output::omega_rel_z].copy_from_slice(f.omega_rel.as_slice());
        y[output::M_gg_x..=output::M_gg_z].copy_from_slice(f.torque.as_slice());
        y[output::T_rot] = f.omega.dot(&h) * half;
        y[output::H_x..=output::H_z].copy_from_slice(h.as_slice());
        y[output::H_norm] = norm(&h);
        y[output::E_jacobi] = jacobi;
    }

    fn project(&self, x: &mut [f64]) -> bool {
        normalize_quaternion(&mut x[state::q1..=state::q4])
    }

    fn check_state(&self, x: &[f64]) -> Result<(), StateError> {
        check_quaternion(&x[state::q1..=state::q4])
    }

    /// Names the librations about the equilibrium the chapter analyses, with the body
    /// axes on the orbit frame: "pitch libration" for a mode carried by the pitch states
    /// (omega_y, q2), "roll-yaw" for one carried by the roll and yaw states (omega_x,
    /// omega_z, q1, q3). A mode that both groups carry comparably (a body whose
    /// principal axes are far from its body axes) and non-oscillatory modes (the
    /// quaternion-norm direction, a divergence) stay unnamed.
    fn mode_name(&self, _data: &GravityGradientData, mode: &ModeShape) -> Option<&'static str> {
        let p = mode.participation;
        if p.len() != state::COUNT || mode.im <= 1e-9 * mode.re.abs().max(mode.im) {
            return None;
        }
        let largest = |indices: &[usize]| indices.iter().fold(0.0_f64, |a, i| a.max(p[*i]));
        let pitch = largest(&[state::omega_y, state::q2]);
        let roll_yaw = largest(&[state::omega_x, state::omega_z, state::q1, state::q3]);
        const DOMINANT: f64 = 10.0;
        if pitch > DOMINANT * roll_yaw {
            Some("pitch libration")
        } else if roll_yaw > DOMINANT * pitch {
            Some("roll-yaw")
        } else {
            None
        }
    }
}

/// The attitude quaternion [q1, q2, q3, q4] of a state.
fn quaternion<S: Scalar>(x: &[S]) -> [S; 4] {
    [x[state::q1], x[state::q2], x[state::q3], x[state::q4]]
}
