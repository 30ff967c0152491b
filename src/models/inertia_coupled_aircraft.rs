//! InertiaCoupledAircraft: the six-degree-of-freedom response of an airplane whose
//! rotation is inertia coupled (eq. 13.180, Table 13.11, Ex. 13.12).
//!
//! Nonlinear Euler equations of a body with one plane of symmetry (13.180), attitude
//! as a quaternion relative to the equilibrium body axes (13.133-13.134), and the
//! small-disturbance translation u, alpha, beta of eqs. 13.126-13.128 as Table 13.11
//! writes them, with gravity resolved through the attitude itself. Aerodynamics are
//! the linear stability derivatives at the current dynamic pressure. Defaults are the
//! F-94 of Ex. 13.12 at M = 0.797 at sea level with a 0.5 rad/s roll-rate disturbance.

use std::f64::consts::FRAC_PI_4;

use nalgebra::{Matrix3, Vector3};

use crate::environment::{EARTH_ROTATION_RATE, ZonalGravity, standard_atmosphere};
use crate::kinematics::{
    check_quaternion, dcm_from_euler321, dcm_from_quaternion, euler321_from_dcm, normalize_quaternion,
    quaternion_derivative,
};
use crate::model::{DefaultExperiment, ModeShape, Model, ParameterError, StateError, Variable};
use crate::models::shared::check_positive;
use crate::scalar::{Scalar, c};

/// The inertia-coupled aircraft: an airplane's six-degree-of-freedom rotation and
/// flight path with nonlinear Euler equations and quaternion attitude.
#[derive(Debug, Clone, Copy, Default)]
pub struct InertiaCoupledAircraft;

/// Speed of sound at sea level in the U.S. Standard Atmosphere 1976 [m/s].
pub const SEA_LEVEL_SPEED_OF_SOUND: f64 = 340.294_107_786_935_3;
/// Ex. 13.12's equilibrium speed, M = 0.797 at sea level [m/s].
const V_EX13_12: f64 = 0.797 * SEA_LEVEL_SPEED_OF_SOUND;
/// Ex. 13.12's mean aerodynamic chord [m].
const C_EX13_12: f64 = 1.95;
/// c / (2 v_e) of Ex. 13.12 [s]: the example gives its rate derivatives times this.
const CHORD_TIME_EX13_12: f64 = C_EX13_12 / (2.0 * V_EX13_12);

crate::declare_model! {
    model: InertiaCoupledAircraft,
    name: "InertiaCoupledAircraft",
    description: "Airplane with inertia-coupled rotation: nonlinear Euler equations with a plane of symmetry \
                  (13.180), quaternion attitude relative to the equilibrium axes, small-disturbance translation \
                  u, alpha, beta (13.126-13.128, Table 13.11) and linear stability derivatives at the current \
                  dynamic pressure; control torques as inputs. Defaults are the F-94 of Example 13.12 with a \
                  0.5 rad/s roll-rate disturbance.",
    documentation: include_str!("inertia_coupled_aircraft.md"),
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 180.0, step_size: 0.05, tolerance: 1e-10 },
    parameters {
        m: f64 = Variable::real("kg", 6178.15, "Mass").with_range(0.0, f64::INFINITY),
        J_xx: f64 = Variable::real("kg.m2", 15_004.5, "Roll moment of inertia, stability axes").with_range(0.0, f64::INFINITY),
        J_yy: f64 = Variable::real("kg.m2", 36_110.67, "Pitch moment of inertia").with_range(0.0, f64::INFINITY),
        J_zz: f64 = Variable::real("kg.m2", 50_066.26, "Yaw moment of inertia, stability axes").with_range(0.0, f64::INFINITY),
        J_xz: f64 = Variable::real("kg.m2", 455.75,
            "Product of inertia as in eq. 13.161 and 13.180 (J_xx P' - J_xz R' ...): the inertia tensor's (x, z) entry is -J_xz"),
        b: f64 = Variable::real("m", 11.37, "Wing span (lateral reference length)").with_range(0.0, f64::INFINITY),
        c: f64 = Variable::real("m", C_EX13_12, "Mean aerodynamic chord (longitudinal reference length)").with_range(0.0, f64::INFINITY),
        S: f64 = Variable::real("m2", 22.22, "Wing reference area").with_range(0.0, f64::INFINITY),
        v_e: f64 = Variable::real("m/s", V_EX13_12, "Equilibrium airspeed (Ex. 13.12: M = 0.797 at sea level)").with_range(0.0, f64::INFINITY),
        h_e: f64 = Variable::real("m", 0.0, "Equilibrium altitude (density of the U.S. Standard Atmosphere 1976)").with_range(-5000.0, 86_000.0),
        lat_e: f64 = Variable::real("rad", FRAC_PI_4, "Equilibrium latitude (gravity, Earth rate and curvature terms)")
            .with_range(-0.5 * std::f64::consts::PI, 0.5 * std::f64::consts::PI),
        Theta_e: f64 = Variable::real("rad", 0.0, "Equilibrium pitch (flight-path) angle, stability axes")
            .with_range(-0.5 * std::f64::consts::PI, 0.5 * std::f64::consts::PI),
        Psi_e: f64 = Variable::real("rad", FRAC_PI_4, "Equilibrium heading from north"),
        Cx_u: f64 = Variable::real("1", -0.0426, "Axial-force derivative with the speed ratio u"),
        Cx_alpha: f64 = Variable::real("1/rad", 0.0, "Axial-force derivative with alpha"),
        Cz_u: f64 = Variable::real("1", -0.185, "Normal-force derivative with the speed ratio u"),
        Cz_alpha: f64 = Variable::real("1/rad", -5.287, "Normal-force derivative with alpha"),
        Cz_alphadot: f64 = Variable::real("1/rad", -0.0055 / CHORD_TIME_EX13_12,
            "Normal force per nondimensional alpha rate alpha' c/(2v) (Ex. 13.12: c/(2v_e) Cz_alphadot = -0.0055 s)"),
        Cz_q: f64 = Variable::real("1/rad", -0.01055 / CHORD_TIME_EX13_12,
            "Normal force per nondimensional pitch rate Q c/(2v) (Ex. 13.12: c/(2v_e) Cz_q = -0.01055 s)"),
        Cm_alpha: f64 = Variable::real("1/rad", -0.44, "Pitching-moment derivative with alpha (static stability)"),
        Cm_alphadot: f64 = Variable::real("1/rad", -0.0159 / CHORD_TIME_EX13_12,
            "Pitching moment per nondimensional alpha rate (Ex. 13.12: c/(2v_e) Cm_alphadot = -0.0159 s)"),
        Cm_q: f64 = Variable::real("1/rad", -0.0305 / CHORD_TIME_EX13_12,
            "Damping in pitch per nondimensional rate Q c/(2v) (Ex. 13.12: c/(2v_e) Cm_q = -0.0305 s)"),
        Cy_beta: f64 = Variable::real("1/rad", -0.546, "Side-force derivative with sideslip"),
        Cy_p: f64 = Variable::real("1/rad", 0.0, "Side force per nondimensional roll rate P b/(2v)"),
        Cy_r: f64 = Variable::real("1/rad", 0.287, "Side force per nondimensional yaw rate R b/(2v)"),
        Cl_beta: f64 = Variable::real("1/rad", -0.0654, "Rolling moment with sideslip (dihedral effect)"),
        Cl_p: f64 = Variable::real("1/rad", -0.39, "Damping in roll per nondimensional rate P b/(2v)"),
        Cl_r: f64 = Variable::real("1/rad", 0.043, "Rolling moment per nondimensional yaw rate R b/(2v)"),
        Cn_beta: f64 = Variable::real("1/rad", 0.1, "Yawing moment with sideslip (directional stability)"),
        Cn_p: f64 = Variable::real("1/rad", 0.0, "Yawing moment per nondimensional roll rate P b/(2v)"),
        Cn_r: f64 = Variable::real("1/rad", -0.134, "Damping in yaw per nondimensional rate R b/(2v)"),
    }
    inputs {
        L_c = Variable::real("N.m", 0.0, "Control rolling moment, body x"),
        M_c = Variable::real("N.m", 0.0, "Control pitching moment, body y"),
        N_c = Variable::real("N.m", 0.0, "Control yawing moment, body z"),
    }
    states {
        P = Variable::real("rad/s", 0.5, "Roll rate, body x (Ex. 13.12's disturbance: 0.5 rad/s)").with_nominal(0.1),
        Q = Variable::real("rad/s", 0.0, "Pitch rate, body y").with_nominal(0.1),
        R = Variable::real("rad/s", 0.0, "Yaw rate, body z").with_nominal(0.1),
        q1 = Variable::real("1", 0.0, "Attitude quaternion relative to the equilibrium body axes, vector part 1"),
        q2 = Variable::real("1", 0.0, "Attitude quaternion relative to the equilibrium body axes, vector part 2"),
        q3 = Variable::real("1", 0.0, "Attitude quaternion relative to the equilibrium body axes, vector part 3"),
        q4 = Variable::real("1", 1.0, "Attitude quaternion relative to the equilibrium body axes, scalar part"),
        alpha = Variable::real("rad", 0.0, "Angle of attack disturbance").with_nominal(0.01),
        beta = Variable::real("rad", 0.0, "Sideslip angle").with_nominal(0.01),
        u = Variable::real("1", 0.0, "Speed disturbance as a fraction of v_e (v = v_e (1 + u))").with_nominal(0.01),
    }
    outputs {
        Phi = Variable::real("rad", 0.0, "Bank angle disturbance (3-2-1 roll from the local horizon), unwrapped").unwrapped(),
        Theta = Variable::real("rad", 0.0, "Pitch angle disturbance from Theta_e (3-2-1 pitch is within +-90 deg)"),
        Psi = Variable::real("rad", 0.0, "Heading disturbance from Psi_e (3-2-1 yaw), unwrapped").unwrapped(),
        v = Variable::real("m/s", 0.0, "Airspeed v_e (1 + u)"),
        mach = Variable::real("1", 0.0, "Mach number at the equilibrium altitude"),
        q_bar = Variable::real("Pa", 0.0, "Dynamic pressure rho(h_e) v^2 / 2"),
        T_rot = Variable::real("J", 0.0, "Rotational kinetic energy w.Jw/2"),
        H_x = Variable::real("N.m.s", 0.0, "Angular momentum J w, body x component (J_xx P - J_xz R)"),
        H_y = Variable::real("N.m.s", 0.0, "Angular momentum J w, body y component (J_yy Q)"),
        H_z = Variable::real("N.m.s", 0.0, "Angular momentum J w, body z component (J_zz R - J_xz P)"),
    }
    view {
        reference_frame: "equilibrium body axes",
        reference_z: Down,
        attitude: Quaternion(q1, q2, q3, q4),
        vectors {
            omega: Body(P, Q, R),
            H: Body(H_x, H_y, H_z),
            M: Body(L_c, M_c, N_c),
        }
    }
}

/// Values derived once from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InertiaCoupledAircraftData {
    /// Air density at h_e [kg/m^3].
    pub density: f64,
    /// Speed of sound at h_e [m/s].
    pub speed_of_sound: f64,
    /// Gravity in the equilibrium body axes, g_e = C_e (g_delta, 0, g_c) [m/s^2].
    pub gravity_equilibrium: Vector3<f64>,
    /// C_e: local horizon (north, east, down) to equilibrium body axes.
    pub dcm_equilibrium: Matrix3<f64>,
    /// J_xx J_zz - J_xz^2 [kg^2 m^4].
    pub roll_yaw_determinant: f64,
    /// Coefficient of u in alpha' from Earth curvature and rotation,
    /// 2 v_e / r + 2 Omega cos(lat_e) sin(Psi_e) [1/s] (Table 13.11).
    pub alpha_per_u: f64,
    /// Coefficient of beta in beta' from Earth curvature and rotation,
    /// (v_e / r) cos^2(Theta_e) cos(Psi_e) tan(lat_e) + 2 Omega cos(lat_e) sin(Theta_e) sin(Psi_e) [1/s].
    pub beta_per_beta: f64,
    /// The parameters themselves.
    pub p: Parameters,
}

impl Model for InertiaCoupledAircraft {
    type Data = InertiaCoupledAircraftData;

    fn data(&self, p: &Parameters) -> Result<InertiaCoupledAircraftData, ParameterError> {
        for (name, value) in [
            ("m", p.m),
            ("J_xx", p.J_xx),
            ("J_yy", p.J_yy),
            ("J_zz", p.J_zz),
            ("b", p.b),
            ("c", p.c),
            ("S", p.S),
            ("v_e", p.v_e),
        ] {
            check_positive(name, value)?;
        }
        let determinant = p.J_xx * p.J_zz - p.J_xz * p.J_xz;
        if determinant <= 0.0 {
            return Err(ParameterError::Inconsistent(
                "the inertia tensor is not positive definite: J_xx J_zz must exceed J_xz^2".to_string(),
            ));
        }
        if p.Theta_e.cos() < 1e-3 || p.lat_e.cos() < 1e-3 {
            return Err(ParameterError::Singular(
                "Theta_e and lat_e must be within 89.9 deg of zero",
            ));
        }
        let air = standard_atmosphere(p.h_e);
        let earth = ZonalGravity::EGM96;
        let radius = earth.radius + p.h_e;
        let g = earth.gravity(radius, p.lat_e);
        let dcm_equilibrium = dcm_from_euler321(p.Psi_e, p.Theta_e, 0.0);
        let omega = EARTH_ROTATION_RATE;
        let (sin_lat, cos_lat) = p.lat_e.sin_cos();
        let (sin_theta, cos_theta) = p.Theta_e.sin_cos();
        let (sin_psi, cos_psi) = p.Psi_e.sin_cos();
        Ok(InertiaCoupledAircraftData {
            density: air.density,
            speed_of_sound: air.speed_of_sound,
            gravity_equilibrium: dcm_equilibrium * Vector3::new(g.g_delta, 0.0, g.g_c),
            dcm_equilibrium,
            roll_yaw_determinant: determinant,
            alpha_per_u: 2.0 * p.v_e / radius + 2.0 * omega * cos_lat * sin_psi,
            beta_per_beta: p.v_e / radius * cos_theta * cos_theta * cos_psi * sin_lat / cos_lat
                + 2.0 * omega * cos_lat * sin_theta * sin_psi,
            p: *p,
        })
    }

    #[inline(always)]
    fn derivatives<S: Scalar>(&self, d: &InertiaCoupledAircraftData, _t: S, x: &[S], u: &[S], dx: &mut [S]) {
        let (x, u, dx) = (&x[..state::COUNT], &u[..input::COUNT], &mut dx[..state::COUNT]);
        let k = |v: f64| c::<S>(v);
        let p = &d.p;
        let (roll, pitch, yaw) = (x[state::P], x[state::Q], x[state::R]);
        let (alpha, beta, speed) = (x[state::alpha], x[state::beta], x[state::u]);
        let v = k(p.v_e) * (S::one() + speed);
        let q_s = k(0.5 * d.density * p.S) * v * v;
        let (rate_b, rate_c) = (k(0.5 * p.b) / v, k(0.5 * p.c) / v);
        let m_v = k(p.m * p.v_e);
        // Gravity's change in body axes since the equilibrium, exact in the attitude.
        let g_e = d.gravity_equilibrium.map(c::<S>);
        let dg = relative_dcm(x) * g_e - g_e;
        // Small-disturbance translation (13.139, 13.140, 13.160 as Table 13.11).
        let alpha_dot = (q_s * (k(p.Cz_u) * speed + k(p.Cz_alpha) * alpha + rate_c * k(p.Cz_q) * pitch)
            + k(p.m) * dg.z
            + m_v * (pitch + k(d.alpha_per_u) * speed))
            / (m_v - q_s * rate_c * k(p.Cz_alphadot));
        let speed_dot = (q_s * (k(p.Cx_u) * speed + k(p.Cx_alpha) * alpha) + k(p.m) * dg.x) / m_v;
        let beta_dot = -yaw
            + k(d.beta_per_beta) * beta
            + (q_s * (k(p.Cy_beta) * beta + rate_b * (k(p.Cy_p) * roll + k(p.Cy_r) * yaw)) + k(p.m) * dg.y) / m_v;
        // Aerodynamic and control torques.
        let l = q_s * k(p.b) * (k(p.Cl_beta) * beta + rate_b * (k(p.Cl_p) * roll + k(p.Cl_r) * yaw)) + u[input::L_c];
        let m = q_s * k(p.c) * (k(p.Cm_alpha) * alpha + rate_c * (k(p.Cm_q) * pitch + k(p.Cm_alphadot) * alpha_dot))
            + u[input::M_c];
        let n = q_s * k(p.b) * (k(p.Cn_beta) * beta + rate_b * (k(p.Cn_p) * roll + k(p.Cn_r) * yaw)) + u[input::N_c];
        // Eq. 13.180.
        let (jxx, jyy, jzz, jxz) = (k(p.J_xx), k(p.J_yy), k(p.J_zz), k(p.J_xz));
        let roll_dot = (jxz * (jzz + jxx - jyy) * roll * pitch - (jxz * jxz + jzz * (jzz - jyy)) * pitch * yaw
            + jxz * n
            + jzz * l)
            / k(d.roll_yaw_determinant);
        let pitch_dot = (jxz * (yaw * yaw - roll * roll) + (jzz - jxx) * roll * yaw + m) / jyy;
        let yaw_dot = (jxz * (roll_dot - pitch * yaw) + (jxx - jyy) * roll * pitch + n) / jzz;
        let dq = quaternion_derivative(&quaternion(x), &Vector3::new(roll, pitch, yaw));
        dx[state::P] = roll_dot;
        dx[state::Q] = pitch_dot;
        dx[state::R] = yaw_dot;
        dx[state::q1..=state::q4].copy_from_slice(&dq);
        dx[state::alpha] = alpha_dot;
        dx[state::beta] = beta_dot;
        dx[state::u] = speed_dot;
    }

    fn outputs<S: Scalar>(&self, d: &InertiaCoupledAircraftData, _t: S, x: &[S], _u: &[S], y: &mut [S]) {
        let p = &d.p;
        let k = |v: f64| c::<S>(v);
        let full = relative_dcm(x) * d.dcm_equilibrium.map(c::<S>);
        let [psi, theta, phi] = euler321_from_dcm(&full);
        let w = Vector3::new(x[state::P], x[state::Q], x[state::R]);
        let h = Vector3::new(
            k(p.J_xx) * w.x - k(p.J_xz) * w.z,
            k(p.J_yy) * w.y,
            k(p.J_zz) * w.z - k(p.J_xz) * w.x,
        );
        let v = k(p.v_e) * (S::one() + x[state::u]);
        y[output::Phi] = phi;
        y[output::Theta] = theta - k(p.Theta_e);
        y[output::Psi] = psi - k(p.Psi_e);
        y[output::v] = v;
        y[output::mach] = v / k(d.speed_of_sound);
        y[output::q_bar] = k(0.5 * d.density) * v * v;
        y[output::T_rot] = w.dot(&h) * k(0.5);
        y[output::H_x..=output::H_z].copy_from_slice(h.as_slice());
    }

    fn project(&self, x: &mut [f64]) -> bool {
        normalize_quaternion(&mut x[state::q1..=state::q4])
    }

    fn check_state(&self, x: &[f64]) -> Result<(), StateError> {
        check_quaternion(&x[state::q1..=state::q4])?;
        // As AircraftLongitudinal: v = v_e (1 + u) must stay a forward speed (the
        // aerodynamic rate terms divide by it; u = -2 flew backwards, accepted).
        if x[state::u] <= -1.0 {
            return Err(StateError::NoForwardSpeed {
                name: "speed disturbance",
                u: x[state::u],
            });
        }
        Ok(())
    }

    fn mode_name(&self, _d: &InertiaCoupledAircraftData, mode: &ModeShape) -> Option<&'static str> {
        name_mode(mode)
    }
}

/// The attitude quaternion [q1, q2, q3, q4] of a state.
fn quaternion<S: Scalar>(x: &[S]) -> [S; 4] {
    [x[state::q1], x[state::q2], x[state::q3], x[state::q4]]
}

/// Direction cosines from the equilibrium body axes to the body axes, of the
/// quaternion scaled to unit norm (C is quadratic in q), so that nothing depends on
/// the norm, which the integration only approximately keeps.
fn relative_dcm<S: Scalar>(x: &[S]) -> Matrix3<S> {
    let q = quaternion(x);
    let norm2 = q.iter().fold(S::zero(), |acc, v| acc + *v * *v);
    dcm_from_quaternion(&q) / norm2
}

/// Names a linear mode of the airplane from its eigenvalue and the states that take
/// part: longitudinal modes move Q, q2 (pitch), alpha and u; lateral ones P, R, q1
/// (bank), q3 (heading) and beta.
fn name_mode(mode: &ModeShape) -> Option<&'static str> {
    let w = |i: usize| mode.participation.get(i).copied().unwrap_or(0.0);
    let longitudinal = w(state::Q).max(w(state::q2)).max(w(state::alpha)).max(w(state::u));
    let lateral = w(state::P)
        .max(w(state::R))
        .max(w(state::q1))
        .max(w(state::q3))
        .max(w(state::beta));
    if longitudinal.max(lateral) < 1e-6 {
        // Only q4 moves: the quaternion's norm, which no physics acts on.
        return None;
    }
    if longitudinal > lateral {
        // The phugoid trades speed for pitch at nearly constant alpha; the short
        // period moves alpha and pitch at nearly constant speed.
        return Some(if w(state::u) > w(state::alpha) {
            "phugoid"
        } else {
            "short period"
        });
    }
    if mode.im > 0.0 {
        return Some("Dutch roll");
    }
    // Real lateral modes: a turn about the gravity vector changes nothing, so heading
    // is neutral (lambda = 0); roll subsidence is fast, so its roll rate exceeds its
    // bank angle (|lambda| > 1/2 1/s with q1 = Phi/2); the spiral is slow, a bank and
    // heading motion with little rate.
    if mode.re.abs() < 1e-9 {
        return Some("heading");
    }
    Some(if w(state::P) > w(state::q1) {
        "roll subsidence"
    } else {
        "spiral"
    })
}
