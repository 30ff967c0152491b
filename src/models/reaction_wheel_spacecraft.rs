//! ReactionWheelSpacecraft: a rigid spacecraft with up to four reaction wheels on
//! fixed axes (eq. 13.67-13.69 with fixed rotor axes), the plant attitude controllers
//! close loops on.
//!
//! Wheel i spins about the body-fixed unit vector a_i at Omega_i relative to the body;
//! its axial momentum is h_i = Jw_i (a_i . omega + Omega_i) and its motor torque u_i,
//! less viscous bearing friction c_i Omega_i, changes it: dh_i/dt = tau_i. With J the
//! spacecraft's inertia without the wheels' axial inertia (J of eq. 13.67):
//!
//! J domega/dt = M - omega x H - sum a_i tau_i,  H = J omega + sum a_i h_i,
//! dOmega_i/dt = tau_i/Jw_i - a_i . domega/dt.
//!
//! Only J is inverted, once. Wheel slots past `n_wheels` take no part at all.

use nalgebra::{Matrix3, Vector3};

use crate::inertia::{check_tensor, tensor};
use crate::kinematics::{
    check_quaternion, dcm_from_quaternion, euler321_from_dcm, normalize_quaternion, quaternion_derivative,
};
use crate::model::{DefaultExperiment, Model, ParameterError, StateError, Variable};
use crate::models::shared::{mat_vec, norm};
use crate::scalar::{Scalar, c};

/// The reaction-wheel spacecraft: a rigid body with up to four reaction wheels on
/// fixed axes.
#[derive(Debug, Clone, Copy, Default)]
pub struct ReactionWheelSpacecraft;

/// 1/sqrt(3), a component of the default skewed axis of wheel 4 (the constant in
/// `std` is not stable yet).
const ONE_OVER_SQRT_3: f64 = 0.577_350_269_189_625_8;

/// Number of wheel slots.
pub const WHEEL_SLOTS: usize = 4;

/// The numbers of wheels a plant can have, in words for messages.
const WHEEL_COUNTS: &str = "1 to 4";
const _: () = assert!(WHEEL_SLOTS == 4, "WHEEL_COUNTS names the slots");

/// Width of the band below a wheel's speed limit over which the motor loses the
/// ability to speed it up, as a fraction of the limit. The torque fades smoothly
/// (C1) from full at (1 - band) Omega_max to zero at Omega_max; see the model's
/// documentation for why it is not a hard cut.
pub const SATURATION_BAND: f64 = 0.01;

/// How far an axis may be from unit length before it is refused; within this it is
/// normalised.
pub const AXIS_TOLERANCE: f64 = 1e-6;

/// One wheel in use, as the physics needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheel {
    /// Spin axis, a unit vector in body axes.
    pub axis: Vector3<f64>,
    /// Axial inertia [kg m^2].
    pub inertia: f64,
    /// Viscous bearing friction [N m s/rad].
    pub friction: f64,
    /// Speed limit relative to the body [rad/s].
    pub speed_limit: f64,
}

/// The body inertia, its inverse and the wheels in use, derived once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReactionWheelData {
    /// Inertia tensor without the wheels' axial inertia, body axes [kg m^2].
    pub j: Matrix3<f64>,
    /// Its inverse [1/(kg m^2)].
    pub j_inv: Matrix3<f64>,
    /// The wheels; the first `count` are in use.
    pub wheels: [Wheel; WHEEL_SLOTS],
    /// Number of wheels in use (1-4).
    pub count: usize,
}

crate::declare_model! {
    model: ReactionWheelSpacecraft,
    name: "ReactionWheelSpacecraft",
    description: "Rigid spacecraft with up to four reaction wheels on fixed body axes (13.67-13.69 with fixed \
                  rotor axes): wheel motor torques and an external torque as inputs, viscous bearing friction, \
                  a speed limit per wheel at which its motor can no longer speed it up (reported by a Boolean \
                  output), quaternion kinematics (13.71-13.72). Total inertial angular momentum is an output.",
    documentation: include_str!("reaction_wheel_spacecraft.md"),
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 240.0, step_size: 0.1, tolerance: 1e-10 },
    parameters {
        n_wheels: i32 = Variable::integer(3, "Number of wheels in use: slots 1 to n_wheels take part, the others have no effect").with_range(1.0, 4.0),
        J_xx: f64 = Variable::real("kg.m2", 4000.0, "Inertia tensor entry (x, x) without the wheels' axial inertia (J of eq. 13.67), body axes"),
        J_yy: f64 = Variable::real("kg.m2", 7500.0, "Inertia tensor entry (y, y) without the wheels' axial inertia, body axes"),
        J_zz: f64 = Variable::real("kg.m2", 8500.0, "Inertia tensor entry (z, z) without the wheels' axial inertia, body axes"),
        J_xy: f64 = Variable::real("kg.m2", 0.0, "Inertia tensor entry (x, y), as written in the matrix of eq. 13.16"),
        J_xz: f64 = Variable::real("kg.m2", 0.0, "Inertia tensor entry (x, z), as written in the matrix of eq. 13.16"),
        J_yz: f64 = Variable::real("kg.m2", 0.0, "Inertia tensor entry (y, z), as written in the matrix of eq. 13.16"),
        a1_x: f64 = Variable::real("1", 1.0, "Spin axis of wheel 1 (unit vector), body x component"),
        a1_y: f64 = Variable::real("1", 0.0, "Spin axis of wheel 1, body y component"),
        a1_z: f64 = Variable::real("1", 0.0, "Spin axis of wheel 1, body z component"),
        a2_x: f64 = Variable::real("1", 0.0, "Spin axis of wheel 2 (unit vector), body x component"),
        a2_y: f64 = Variable::real("1", 1.0, "Spin axis of wheel 2, body y component"),
        a2_z: f64 = Variable::real("1", 0.0, "Spin axis of wheel 2, body z component"),
        a3_x: f64 = Variable::real("1", 0.0, "Spin axis of wheel 3 (unit vector), body x component"),
        a3_y: f64 = Variable::real("1", 0.0, "Spin axis of wheel 3, body y component"),
        a3_z: f64 = Variable::real("1", 1.0, "Spin axis of wheel 3, body z component"),
        a4_x: f64 = Variable::real("1", ONE_OVER_SQRT_3, "Spin axis of wheel 4 (unit vector, skewed), body x component"),
        a4_y: f64 = Variable::real("1", ONE_OVER_SQRT_3, "Spin axis of wheel 4, body y component"),
        a4_z: f64 = Variable::real("1", ONE_OVER_SQRT_3, "Spin axis of wheel 4, body z component"),
        Jw_1: f64 = Variable::real("kg.m2", 0.05, "Axial inertia of wheel 1").with_range(0.0, f64::INFINITY),
        Jw_2: f64 = Variable::real("kg.m2", 0.05, "Axial inertia of wheel 2").with_range(0.0, f64::INFINITY),
        Jw_3: f64 = Variable::real("kg.m2", 0.05, "Axial inertia of wheel 3").with_range(0.0, f64::INFINITY),
        Jw_4: f64 = Variable::real("kg.m2", 0.05, "Axial inertia of wheel 4").with_range(0.0, f64::INFINITY),
        c_1: f64 = Variable::real("N.m.s/rad", 2e-5, "Viscous bearing friction of wheel 1 (torque per relative speed)").with_range(0.0, f64::INFINITY),
        c_2: f64 = Variable::real("N.m.s/rad", 2e-5, "Viscous bearing friction of wheel 2").with_range(0.0, f64::INFINITY),
        c_3: f64 = Variable::real("N.m.s/rad", 2e-5, "Viscous bearing friction of wheel 3").with_range(0.0, f64::INFINITY),
        c_4: f64 = Variable::real("N.m.s/rad", 2e-5, "Viscous bearing friction of wheel 4").with_range(0.0, f64::INFINITY),
        Omega_max_1: f64 = Variable::real("rad/s", 600.0, "Speed limit of wheel 1 relative to the body").with_range(0.0, f64::INFINITY),
        Omega_max_2: f64 = Variable::real("rad/s", 600.0, "Speed limit of wheel 2 relative to the body").with_range(0.0, f64::INFINITY),
        Omega_max_3: f64 = Variable::real("rad/s", 600.0, "Speed limit of wheel 3 relative to the body").with_range(0.0, f64::INFINITY),
        Omega_max_4: f64 = Variable::real("rad/s", 600.0, "Speed limit of wheel 4 relative to the body").with_range(0.0, f64::INFINITY),
    }
    inputs {
        u_1 = Variable::real("N.m", 0.0, "Motor torque on wheel 1 about its axis (the body takes the reaction)"),
        u_2 = Variable::real("N.m", 0.0, "Motor torque on wheel 2 about its axis"),
        u_3 = Variable::real("N.m", 0.0, "Motor torque on wheel 3 about its axis"),
        u_4 = Variable::real("N.m", 0.0, "Motor torque on wheel 4 about its axis"),
        M_x = Variable::real("N.m", 0.0, "External torque on the spacecraft, body x axis"),
        M_y = Variable::real("N.m", 0.0, "External torque on the spacecraft, body y axis"),
        M_z = Variable::real("N.m", 0.0, "External torque on the spacecraft, body z axis"),
    }
    states {
        omega_x = Variable::real("rad/s", 0.0, "Body rate relative to the reference (inertial) frame, body x component"),
        omega_y = Variable::real("rad/s", 0.0, "Body rate relative to the reference frame, body y component"),
        omega_z = Variable::real("rad/s", 0.0, "Body rate relative to the reference frame, body z component"),
        q1 = Variable::real("1", 0.0, "Attitude quaternion, vector part 1 (reference to body)"),
        q2 = Variable::real("1", 0.0, "Attitude quaternion, vector part 2 (reference to body)"),
        q3 = Variable::real("1", 0.0, "Attitude quaternion, vector part 3 (reference to body)"),
        q4 = Variable::real("1", 1.0, "Attitude quaternion, scalar part (reference to body)"),
        Omega_1 = Variable::real("rad/s", -300.0, "Speed of wheel 1 relative to the body, about its axis (rw_spinup's momentum bias)").with_nominal(100.0),
        Omega_2 = Variable::real("rad/s", 0.0, "Speed of wheel 2 relative to the body, about its axis").with_nominal(100.0),
        Omega_3 = Variable::real("rad/s", 0.0, "Speed of wheel 3 relative to the body, about its axis").with_nominal(100.0),
        Omega_4 = Variable::real("rad/s", 0.0, "Speed of wheel 4 relative to the body, about its axis (frozen when unused)").with_nominal(100.0),
    }
    outputs {
        psi_321 = Variable::real("rad", 0.0, "3-2-1 Euler angle psi (yaw, about z), unwrapped").unwrapped(),
        theta_321 = Variable::real("rad", 0.0, "3-2-1 Euler angle theta (pitch, about the new y), in [-pi/2, pi/2]"),
        phi_321 = Variable::real("rad", 0.0, "3-2-1 Euler angle phi (roll, about the new x), unwrapped").unwrapped(),
        h_1 = Variable::real("N.m.s", 0.0, "Axial angular momentum of wheel 1, Jw_1 (a_1.omega + Omega_1); 0 when unused"),
        h_2 = Variable::real("N.m.s", 0.0, "Axial angular momentum of wheel 2; 0 when unused"),
        h_3 = Variable::real("N.m.s", 0.0, "Axial angular momentum of wheel 3; 0 when unused"),
        h_4 = Variable::real("N.m.s", 0.0, "Axial angular momentum of wheel 4; 0 when unused"),
        u_applied_1 = Variable::real("N.m", 0.0, "Motor torque wheel 1 actually gets: u_1, faded to 0 at the speed limit when it speeds the wheel up"),
        u_applied_2 = Variable::real("N.m", 0.0, "Motor torque wheel 2 actually gets"),
        u_applied_3 = Variable::real("N.m", 0.0, "Motor torque wheel 3 actually gets"),
        u_applied_4 = Variable::real("N.m", 0.0, "Motor torque wheel 4 actually gets"),
        saturated_1 = Variable::boolean(false, "Wheel 1 is at its speed limit (|Omega_1| within the saturation band below Omega_max_1, or beyond)"),
        saturated_2 = Variable::boolean(false, "Wheel 2 is at its speed limit"),
        saturated_3 = Variable::boolean(false, "Wheel 3 is at its speed limit"),
        saturated_4 = Variable::boolean(false, "Wheel 4 is at its speed limit"),
        T_rot = Variable::real("J", 0.0, "Kinetic energy of body and wheels, omega.J omega/2 + sum h_i^2/(2 Jw_i)"),
        H_x = Variable::real("N.m.s", 0.0, "Total angular momentum J omega + sum a_i h_i, body x component"),
        H_y = Variable::real("N.m.s", 0.0, "Total angular momentum, body y component"),
        H_z = Variable::real("N.m.s", 0.0, "Total angular momentum, body z component"),
        H_norm = Variable::real("N.m.s", 0.0, "Magnitude of the total angular momentum"),
        H_ref_x = Variable::real("N.m.s", 0.0, "Total angular momentum in reference-frame components, X (constant without external torque)"),
        H_ref_y = Variable::real("N.m.s", 0.0, "Total angular momentum in reference-frame components, Y (constant without external torque)"),
        H_ref_z = Variable::real("N.m.s", 0.0, "Total angular momentum in reference-frame components, Z (constant without external torque)"),
    }
    view {
        reference_frame: "inertial frame",
        reference_z: Up,
        attitude: Quaternion(q1, q2, q3, q4),
        vectors {
            omega: Body(omega_x, omega_y, omega_z),
            wheel_1: Body(a1_x, a1_y, a1_z),
            wheel_2: Body(a2_x, a2_y, a2_z),
            wheel_3: Body(a3_x, a3_y, a3_z),
            wheel_4: Body(a4_x, a4_y, a4_z),
            M: Body(M_x, M_y, M_z),
        }
    }
}

/// The wheel-speed states, in slot order.
const WHEEL_SPEEDS: [usize; WHEEL_SLOTS] = [state::Omega_1, state::Omega_2, state::Omega_3, state::Omega_4];
/// The motor-torque inputs, in slot order.
const MOTOR_TORQUES: [usize; WHEEL_SLOTS] = [input::u_1, input::u_2, input::u_3, input::u_4];

impl Wheel {
    fn from_parameters(
        axis: [f64; 3],
        inertia: f64,
        friction: f64,
        speed_limit: f64,
        slot: usize,
    ) -> Result<Wheel, ParameterError> {
        let axis = Vector3::from(axis);
        let length = axis.norm();
        if (length - 1.0).abs() > AXIS_TOLERANCE {
            return Err(ParameterError::NotAUnitVector {
                name: format!("the spin axis of wheel {slot}"),
                length,
            });
        }
        if !(inertia > 0.0 && speed_limit > 0.0) {
            return Err(ParameterError::NotAllPositive(format!(
                "wheel {slot} needs a positive axial inertia and a positive speed limit"
            )));
        }
        Ok(Wheel {
            axis: axis / length,
            inertia,
            friction,
            speed_limit,
        })
    }

    /// The motor torque the wheel gets [N m]: all of `u` when it slows the wheel, and
    /// when it speeds it up, `u` faded smoothly to zero over the band below the limit.
    fn applied_torque<S: Scalar>(&self, u: S, speed: S) -> S {
        if u * speed <= S::zero() {
            return u;
        }
        let band = self.speed_limit * SATURATION_BAND;
        let into_band = ((speed.abs() - c::<S>(self.speed_limit - band)) / c::<S>(band)).clamp(S::zero(), S::one());
        // 1 - smoothstep: the torque and its slope are continuous at both band edges.
        u * (S::one() - into_band * into_band * (c::<S>(3.0) - into_band * c::<S>(2.0)))
    }

    /// The wheel is in the band below its limit or beyond it (a comparison of real
    /// parts for dual numbers).
    fn saturated<S: Scalar>(&self, speed: S) -> bool {
        speed.abs() >= c::<S>(self.speed_limit * (1.0 - SATURATION_BAND))
    }
}

/// Body rate, wheel momenta, applied torques and total momentum of a state, which the
/// derivative and output functions share.
struct Motion<S: Scalar> {
    omega: Vector3<S>,
    /// Axial momenta h_i [N m s]; 0 for unused slots.
    h: [S; WHEEL_SLOTS],
    /// Applied motor torques [N m]; 0 for unused slots.
    applied: [S; WHEEL_SLOTS],
    /// Total angular momentum in body axes [N m s].
    total: Vector3<S>,
}

impl<S: Scalar> Motion<S> {
    fn new(d: &ReactionWheelData, x: &[S], u: &[S]) -> Self {
        let omega = Vector3::new(x[state::omega_x], x[state::omega_y], x[state::omega_z]);
        let mut h = [S::zero(); WHEEL_SLOTS];
        let mut applied = [S::zero(); WHEEL_SLOTS];
        let mut total = mat_vec(&d.j, &omega);
        for (i, w) in d.wheels.iter().enumerate().take(d.count) {
            let axis = w.axis.map(c::<S>);
            let speed = x[WHEEL_SPEEDS[i]];
            h[i] = (axis.dot(&omega) + speed) * c::<S>(w.inertia);
            applied[i] = w.applied_torque(u[MOTOR_TORQUES[i]], speed);
            total += axis * h[i];
        }
        Motion {
            omega,
            h,
            applied,
            total,
        }
    }
}

impl Model for ReactionWheelSpacecraft {
    type Data = ReactionWheelData;

    fn data(&self, p: &Parameters) -> Result<ReactionWheelData, ParameterError> {
        let j = tensor(p.J_xx, p.J_yy, p.J_zz, p.J_xy, p.J_xz, p.J_yz);
        check_tensor(&j)?;
        let j_inv = j.try_inverse().ok_or(ParameterError::SingularInertia {
            tensor: "the inertia tensor",
        })?;
        let count = usize::try_from(p.n_wheels)
            .ok()
            .filter(|n| (1..=WHEEL_SLOTS).contains(n));
        let count = count.ok_or(ParameterError::OutOfRange {
            name: "n_wheels",
            range: WHEEL_COUNTS,
            value: f64::from(p.n_wheels),
        })?;
        let slots = [
            ([p.a1_x, p.a1_y, p.a1_z], p.Jw_1, p.c_1, p.Omega_max_1),
            ([p.a2_x, p.a2_y, p.a2_z], p.Jw_2, p.c_2, p.Omega_max_2),
            ([p.a3_x, p.a3_y, p.a3_z], p.Jw_3, p.c_3, p.Omega_max_3),
            ([p.a4_x, p.a4_y, p.a4_z], p.Jw_4, p.c_4, p.Omega_max_4),
        ];
        // Unused slots are neither checked nor used: their parameters have no effect.
        let unused = Wheel {
            axis: Vector3::zeros(),
            inertia: 0.0,
            friction: 0.0,
            speed_limit: 0.0,
        };
        let mut wheels = [unused; WHEEL_SLOTS];
        for (i, (axis, inertia, friction, limit)) in slots.into_iter().enumerate().take(count) {
            wheels[i] = Wheel::from_parameters(axis, inertia, friction, limit, i + 1)?;
        }
        Ok(ReactionWheelData {
            j,
            j_inv,
            wheels,
            count,
        })
    }

    #[inline(always)]
    fn derivatives<S: Scalar>(&self, d: &ReactionWheelData, _t: S, x: &[S], u: &[S], dx: &mut [S]) {
        let (x, u, dx) = (&x[..state::COUNT], &u[..input::COUNT], &mut dx[..state::COUNT]);
        let motion = Motion::new(d, x, u);
        let mut net = [S::zero(); WHEEL_SLOTS];
        let mut reaction = Vector3::zeros();
        for (i, w) in d.wheels.iter().enumerate().take(d.count) {
            // Motor torque less bearing friction: internal, so the body takes it back.
            net[i] = motion.applied[i] - x[WHEEL_SPEEDS[i]] * c::<S>(w.friction);
            reaction += w.axis.map(c::<S>) * net[i];
        }
        let m = Vector3::new(u[input::M_x], u[input::M_y], u[input::M_z]);
        let dw = mat_vec(&d.j_inv, &(m - motion.omega.cross(&motion.total) - reaction));
        for (i, slot) in WHEEL_SPEEDS.iter().enumerate() {
            dx[*slot] = if i < d.count {
                net[i] / c::<S>(d.wheels[i].inertia) - d.wheels[i].axis.map(c::<S>).dot(&dw)
            } else {
                S::zero()
            };
        }
        dx[state::omega_x] = dw.x;
        dx[state::omega_y] = dw.y;
        dx[state::omega_z] = dw.z;
        dx[state::q1..=state::q4].copy_from_slice(&quaternion_derivative(&quaternion(x), &motion.omega));
    }

    fn outputs<S: Scalar>(&self, d: &ReactionWheelData, _t: S, x: &[S], u: &[S], y: &mut [S]) {
        let motion = Motion::new(d, x, u);
        let dcm = dcm_from_quaternion(&quaternion(x));
        let half = c::<S>(0.5);
        let mut energy = motion.omega.dot(&mat_vec(&d.j, &motion.omega)) * half;
        for (i, w) in d.wheels.iter().enumerate() {
            let in_use = i < d.count;
            if in_use {
                energy += motion.h[i] * motion.h[i] * half / c::<S>(w.inertia);
            }
            y[output::h_1 + i] = motion.h[i];
            y[output::u_applied_1 + i] = motion.applied[i];
            let saturated = in_use && w.saturated(x[WHEEL_SPEEDS[i]]);
            y[output::saturated_1 + i] = if saturated { S::one() } else { S::zero() };
        }
        let [psi, theta, phi] = euler321_from_dcm(&dcm);
        y[output::psi_321] = psi;
        y[output::theta_321] = theta;
        y[output::phi_321] = phi;
        y[output::T_rot] = energy;
        y[output::H_x..=output::H_z].copy_from_slice(motion.total.as_slice());
        y[output::H_norm] = norm(&motion.total);
        y[output::H_ref_x..=output::H_ref_z].copy_from_slice((dcm.transpose() * motion.total).as_slice());
    }

    fn project(&self, x: &mut [f64]) -> bool {
        normalize_quaternion(&mut x[state::q1..=state::q4])
    }

    fn check_state(&self, x: &[f64]) -> Result<(), StateError> {
        check_quaternion(&x[state::q1..=state::q4])
    }
}

/// The attitude quaternion [q1, q2, q3, q4] of a state.
fn quaternion<S: Scalar>(x: &[S]) -> [S; 4] {
    [x[state::q1], x[state::q2], x[state::q3], x[state::q4]]
}
