//! LaunchVehicleTvc: the small-disturbance rotational motion of an axisymmetric
//! launch vehicle steered by thrust-vector deflection (eq. 13.174-13.179, Ex. 13.11).
//!
//! Linear about a non-rolling equilibrium climbing at pitch angle Theta_e: Euler's
//! equations of a body with Jyy = Jzz (13.174) under the thrust-vector torques
//! (13.175) and a roll control torque (13.176), 3-2-1 kinematics linearised about
//! Theta_e (13.163-13.164 with Theta' = Q), and the short-period angle-of-attack and
//! sideslip equations (13.177-13.178) with the sideslip's gravity term corrected (see
//! the documentation). Defaults are the Vanguard of Ex. 13.11 at maximum dynamic
//! pressure, at its equilibrium (the inputs zero).

use std::f64::consts::PI;

use crate::model::{DefaultExperiment, ModeShape, Model, ParameterError, Variable};
use crate::models::shared::check_positive;
use crate::scalar::{Scalar, c};

/// The launch vehicle steered by thrust-vector deflection: small rotations about a
/// non-rolling climb.
#[derive(Debug, Clone, Copy, Default)]
pub struct LaunchVehicleTvc;

/// Ex. 13.11's speed [m/s], which also defines the default Cm_q.
const V_EX13_11: f64 = 392.0;
/// Ex. 13.11's reference length (body diameter) [m].
const B_EX13_11: f64 = 1.1433;
/// Ex. 13.11's mass [kg], which also gives the estimated roll inertia.
const M_EX13_11: f64 = 6513.2;

crate::declare_model! {
    model: LaunchVehicleTvc,
    name: "LaunchVehicleTvc",
    description: "Axisymmetric launch vehicle with thrust-vector control, linearised about a non-rolling \
                  climb at pitch angle Theta_e: Euler's equations (13.174) under the thrust-deflection and \
                  roll torques (13.175-13.176), linearised 3-2-1 kinematics and the angle-of-attack and \
                  sideslip equations (13.177-13.178). Defaults are the Vanguard of Example 13.11 at maximum \
                  dynamic pressure (scenario ex13_11 adds its 1 deg steps in both thrust deflections).",
    documentation: include_str!("launch_vehicle_tvc.md"),
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 0.1, step_size: 0.001, tolerance: 1e-10 },
    parameters {
        q_bar: f64 = Variable::real("Pa", 28_035.0, "Dynamic pressure at the equilibrium").with_range(0.0, f64::INFINITY),
        v: f64 = Variable::real("m/s", V_EX13_11, "Airspeed at the equilibrium").with_range(0.0, f64::INFINITY),
        m: f64 = Variable::real("kg", M_EX13_11, "Mass").with_range(0.0, f64::INFINITY),
        b: f64 = Variable::real("m", B_EX13_11, "Reference length: the largest fin span, or the body diameter without fins")
            .with_range(0.0, f64::INFINITY),
        S: f64 = Variable::real("m2", 1.0262, "Reference area").with_range(0.0, f64::INFINITY),
        l_x: f64 = Variable::real("m", 8.2317, "Distance of the nozzle behind the centre of mass"),
        f_T: f64 = Variable::real("N", 133_202.86, "Thrust").with_range(0.0, f64::INFINITY),
        J_xx: f64 = Variable::real("kg.m2", M_EX13_11 * B_EX13_11 * B_EX13_11 / 8.0,
            "Roll moment of inertia (not given in Ex. 13.11: a uniform cylinder of diameter b, m b^2/8)")
            .with_range(0.0, f64::INFINITY),
        J_yy: f64 = Variable::real("kg.m2", 156_452.8, "Pitch (and yaw) moment of inertia, J_yy = J_zz").with_range(0.0, f64::INFINITY),
        g: f64 = Variable::real("m/s2", 9.80665 * (6_356_766.0 / 6_367_766.0) * (6_356_766.0 / 6_367_766.0),
            "Acceleration of gravity at the flight point (spherical Earth; default: 11 km altitude)")
            .with_range(0.0, f64::INFINITY),
        Theta_e: f64 = Variable::real("rad", 68.5 * PI / 180.0, "Equilibrium pitch angle of the climb (3-2-1, above the local horizon)")
            .with_range(-0.5 * PI, 0.5 * PI),
        Cz_alpha: f64 = Variable::real("1/rad", -3.13, "Normal-force derivative; by axisymmetry also Cy_beta"),
        Cm_alpha: f64 = Variable::real("1/rad", 11.27, "Pitching-moment derivative (> 0: statically unstable); Cn_beta = -Cm_alpha"),
        Cm_q: f64 = Variable::real("1/rad", -0.321 * 2.0 * V_EX13_11 / B_EX13_11,
            "Damping in pitch per nondimensional rate Q b/(2 v); Cn_r = Cm_q (Ex. 13.11: b/(2v) Cm_q = -0.321 s)"),
        Cm_alphadot: f64 = Variable::real("1/rad", 0.0, "Pitching moment per nondimensional alpha rate; Cn_betadot = -Cm_alphadot"),
        Cl_p: f64 = Variable::real("1/rad", 0.0, "Damping in roll per nondimensional rate P b/(2 v)"),
        Cl_delta: f64 = Variable::real("1/rad", 0.0, "Rolling moment per radian of roll control deflection"),
    }
    inputs {
        epsilon = Variable::real("rad", 0.0, "Thrust deflection in pitch: torque l_x f_T epsilon about body y (eq. 13.175)"),
        mu = Variable::real("rad", 0.0, "Thrust deflection in yaw: torque -l_x f_T mu about body z (eq. 13.175)"),
        delta_roll = Variable::real("rad", 0.0, "Roll control deflection (eq. 13.176)"),
    }
    states {
        P = Variable::real("rad/s", 0.0, "Roll rate, body x (the equilibrium does not roll)").with_nominal(1e-2),
        Q = Variable::real("rad/s", 0.0, "Pitch rate, body y").with_nominal(1e-2),
        R = Variable::real("rad/s", 0.0, "Yaw rate, body z").with_nominal(1e-2),
        Phi = Variable::real("rad", 0.0, "Roll angle disturbance (3-2-1)").with_nominal(1e-2),
        Theta = Variable::real("rad", 0.0, "Pitch angle disturbance from Theta_e (3-2-1)").with_nominal(1e-2),
        Psi = Variable::real("rad", 0.0, "Yaw angle disturbance (3-2-1)").with_nominal(1e-2),
        alpha = Variable::real("rad", 0.0, "Angle of attack").with_nominal(1e-2),
        beta = Variable::real("rad", 0.0, "Sideslip angle").with_nominal(1e-2),
    }
    outputs {
        Mc_x = Variable::real("N.m", 0.0, "Roll control torque q_bar S b Cl_delta delta_roll (eq. 13.176)"),
        Mc_y = Variable::real("N.m", 0.0, "Pitch control torque l_x f_T epsilon (eq. 13.175)"),
        Mc_z = Variable::real("N.m", 0.0, "Yaw control torque -l_x f_T mu (eq. 13.175)"),
    }
    view {
        reference_frame: "equilibrium attitude",
        reference_z: Down,
        attitude: Euler321(Phi, Theta, Psi),
        vectors {
            omega: Body(P, Q, R),
            M: Body(Mc_x, Mc_y, Mc_z),
        }
    }
}

/// The coefficients of the linear model, derived once from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaunchVehicleTvcData {
    /// q_bar S b / J_xx [1/s^2].
    pub roll_moment: f64,
    /// q_bar S b / J_yy [1/s^2].
    pub pitch_moment: f64,
    /// b / (2 v): the time that makes a rate nondimensional \[s\].
    pub rate_time: f64,
    /// q_bar S Cz_alpha / (m v): the lift's rate of turning the flight path per radian [1/s].
    pub lift_rate: f64,
    /// g sin(Theta_e) / v: gravity's rate of turning a pitch disturbance [1/s].
    pub gravity_pitch: f64,
    /// g cos(Theta_e) / v: gravity's side force per radian of roll [1/s].
    pub gravity_roll: f64,
    /// tan(Theta_e) and 1/cos(Theta_e) of the linearised kinematics.
    pub tan_theta: f64,
    /// 1/cos(Theta_e).
    pub sec_theta: f64,
    /// l_x f_T / J_yy: angular acceleration per radian of thrust deflection [1/s^2].
    pub tvc_torque: f64,
    /// f_T / (m v): flight-path rate per radian of thrust deflection [1/s].
    pub tvc_force: f64,
    /// The parameters themselves.
    pub p: Parameters,
}

impl Model for LaunchVehicleTvc {
    type Data = LaunchVehicleTvcData;

    fn data(&self, p: &Parameters) -> Result<LaunchVehicleTvcData, ParameterError> {
        for (name, value) in [
            ("v", p.v),
            ("m", p.m),
            ("b", p.b),
            ("S", p.S),
            ("J_xx", p.J_xx),
            ("J_yy", p.J_yy),
        ] {
            check_positive(name, value)?;
        }
        let (sin_theta, cos_theta) = p.Theta_e.sin_cos();
        // The linearised 3-2-1 kinematics divide by cos(Theta_e): a vertical climb is singular.
        if cos_theta < 1e-3 {
            return Err(ParameterError::Singular(
                "Theta_e must be within 89.9 deg of the horizon: the 3-2-1 angles are singular at +-90 deg",
            ));
        }
        let q_s = p.q_bar * p.S;
        Ok(LaunchVehicleTvcData {
            roll_moment: q_s * p.b / p.J_xx,
            pitch_moment: q_s * p.b / p.J_yy,
            rate_time: p.b / (2.0 * p.v),
            lift_rate: q_s * p.Cz_alpha / (p.m * p.v),
            gravity_pitch: p.g * sin_theta / p.v,
            gravity_roll: p.g * cos_theta / p.v,
            tan_theta: sin_theta / cos_theta,
            sec_theta: 1.0 / cos_theta,
            tvc_torque: p.l_x * p.f_T / p.J_yy,
            tvc_force: p.f_T / (p.m * p.v),
            p: *p,
        })
    }

    #[inline(always)]
    fn derivatives<S: Scalar>(&self, d: &LaunchVehicleTvcData, _t: S, x: &[S], u: &[S], dx: &mut [S]) {
        let (x, u, dx) = (&x[..state::COUNT], &u[..input::COUNT], &mut dx[..state::COUNT]);
        let k = |v: f64| c::<S>(v);
        let p = &d.p;
        let (roll, pitch, yaw) = (x[state::P], x[state::Q], x[state::R]);
        let (alpha, beta) = (x[state::alpha], x[state::beta]);
        // eq. 13.177-13.178: the flight path turns under lift, thrust and gravity;
        // alpha and beta are the body's lead over it.
        let alpha_dot =
            pitch - k(d.gravity_pitch) * x[state::Theta] + k(d.lift_rate) * alpha + k(d.tvc_force) * u[input::epsilon];
        let beta_dot = -yaw + k(d.gravity_roll) * x[state::Phi] + k(d.lift_rate) * beta + k(d.tvc_force) * u[input::mu];
        // eq. 13.174 with Cn_r = Cm_q, Cn_beta = -Cm_alpha, Cn_betadot = -Cm_alphadot.
        let rate = k(d.rate_time);
        dx[state::P] = k(d.roll_moment) * (rate * k(p.Cl_p) * roll + k(p.Cl_delta) * u[input::delta_roll]);
        dx[state::Q] = k(d.pitch_moment)
            * (rate * (k(p.Cm_q) * pitch + k(p.Cm_alphadot) * alpha_dot) + k(p.Cm_alpha) * alpha)
            + k(d.tvc_torque) * u[input::epsilon];
        dx[state::R] = k(d.pitch_moment)
            * (rate * (k(p.Cm_q) * yaw - k(p.Cm_alphadot) * beta_dot) - k(p.Cm_alpha) * beta)
            - k(d.tvc_torque) * u[input::mu];
        // eq. 13.163-13.164 and Theta' = Q, linearised about (0, Theta_e, 0).
        dx[state::Phi] = roll + yaw * k(d.tan_theta);
        dx[state::Theta] = pitch;
        dx[state::Psi] = yaw * k(d.sec_theta);
        dx[state::alpha] = alpha_dot;
        dx[state::beta] = beta_dot;
    }

    fn outputs<S: Scalar>(&self, d: &LaunchVehicleTvcData, _t: S, _x: &[S], u: &[S], y: &mut [S]) {
        let p = &d.p;
        y[output::Mc_x] = c::<S>(p.q_bar * p.S * p.b * p.Cl_delta) * u[input::delta_roll];
        y[output::Mc_y] = c::<S>(p.l_x * p.f_T) * u[input::epsilon];
        y[output::Mc_z] = -c::<S>(p.l_x * p.f_T) * u[input::mu];
    }

    fn mode_name(&self, _d: &LaunchVehicleTvcData, mode: &ModeShape) -> Option<&'static str> {
        name_mode(mode)
    }
}

/// Names a linear mode of the launch vehicle from its eigenvalue and the states that
/// take part. The pitch plane (Q, Theta, alpha) and the yaw plane (R, Phi, Psi, beta)
/// have the same eigenvalues (axisymmetry), so the names do not say which plane.
fn name_mode(mode: &ModeShape) -> Option<&'static str> {
    let w = |i: usize| mode.participation.get(i).copied().unwrap_or(0.0);
    let aero = w(state::alpha).max(w(state::beta));
    let rates = w(state::Q).max(w(state::R));
    let attitude = w(state::Theta).max(w(state::Phi)).max(w(state::Psi));
    // The roll rate takes no part in the pitch and yaw planes' modes (nothing drives
    // P but P itself), so any mode it shows in is the roll mode.
    if w(state::P) > 1e-3 {
        return Some(if mode.re < 0.0 {
            "roll subsidence"
        } else {
            "roll (neutral)"
        });
    }
    // A heading change alone: nothing acts on Psi in the linear model.
    if w(state::Psi) >= 0.999 && aero.max(rates).max(w(state::P)) < 1e-6 {
        return Some("heading (neutral)");
    }
    if mode.im > 0.0 {
        return Some("weathercock oscillation");
    }
    // Real roots of the pitch/yaw planes: the aerodynamic pair has rates comparable to
    // the angles; the slow gravity root turns the flight path with little rate.
    if rates >= 0.1 * attitude {
        Some(if mode.re > 0.0 {
            "static divergence"
        } else {
            "pitch/yaw subsidence"
        })
    } else {
        Some(if mode.re > 0.0 {
            "gravity turn divergence"
        } else {
            "gravity turn"
        })
    }
}
