//! AircraftLateral: small-disturbance lateral motion in stability axes (sideslip,
//! roll, yaw; eq. 13.160-13.164) with aileron and rudder inputs, and the entry
//! trajectory of Table 13.10 (altitude and speed) that sets the dynamic pressure.
//!
//! The lateral equations are those of the equilibrium point (v_e, h_e, lat_e,
//! Theta_e, Psi_e; eq. 13.116) with the dynamic pressure of the current speed and
//! altitude (U.S. Standard Atmosphere 1976); `aircraft_lateral.md` derives every term
//! and lists where Table 13.10 differs. Defaults are Ex. 13.10, the re-entry vehicle.

use nalgebra::Matrix2;

use crate::analysis::flight_modes::LateralCoefficients;
use crate::environment::{EARTH_ROTATION_RATE, gravity, standard_atmosphere};
use crate::model::{DefaultExperiment, ModeShape, Model, ParameterError, StateError, Variable};
use crate::models::aircraft_longitudinal::check_altitude;
use crate::models::shared::{EARTH_RADIUS, check_positive};
use crate::scalar::{Scalar, c};

/// The lateral airplane and entry-vehicle model: sideslip, roll and yaw about an
/// entry trajectory, with aileron and rudder inputs.
#[derive(Debug, Clone, Copy, Default)]
pub struct AircraftLateral;

/// The equilibrium point's constants, derived once from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AircraftLateralData {
    /// The parameters.
    pub p: Parameters,
    /// Inverse of [[J_xx, -J_xz], [-J_xz, J_zz]] [1/(kg m^2)].
    pub j_inv: Matrix2<f64>,
    /// Axial acceleration of the equilibrium point (gravity, drag, centrifugal) [m/s^2].
    pub a_x: f64,
    /// d(dbeta/dt)/d(beta) of the rotating axes and the changing speed [1/s].
    pub beta_beta: f64,
    /// d(dbeta/dt)/d(Phi): gravity on the rolled axes, less the horizon's rotation [1/s].
    pub beta_phi: f64,
    /// d(dbeta/dt)/d(Psi): gravity and the horizon's rotation on the turned axes [1/s].
    pub beta_psi: f64,
    /// tan(Theta_e), sec(Theta_e) of the kinematics (13.163-13.164).
    pub tan_theta: f64,
    /// 1 / cos(Theta_e).
    pub sec_theta: f64,
}

crate::declare_model! {
    model: AircraftLateral,
    name: "AircraftLateral",
    description: "Small-disturbance lateral motion (sideslip, roll, yaw) in stability axes (eq. 13.160-13.164) \
                  with aileron and rudder inputs, on the altitude and speed of Table 13.10's entry trajectory, \
                  dynamic pressure from the current speed and altitude (U.S. Standard Atmosphere 1976). \
                  Defaults are Example 13.10, the ballistic re-entry vehicle.",
    documentation: include_str!("aircraft_lateral.md"),
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 2.0, step_size: 0.001, tolerance: 1e-10 },
    parameters {
        m: f64 = Variable::real("kg", 92.0, "Mass"),
        J_xx: f64 = Variable::real("kg.m2", 0.972, "Roll moment of inertia about the centre of mass, stability axes"),
        J_zz: f64 = Variable::real("kg.m2", 9.32, "Yaw moment of inertia about the centre of mass, stability axes"),
        J_xz: f64 = Variable::real("kg.m2", 0.0, "Product of inertia, the integral of x z dm (eq. 13.161-13.162: J_xx dP/dt - J_xz dR/dt = L); the tensor's (x, z) entry is -J_xz"),
        b: f64 = Variable::real("m", 0.22, "Reference length of the lateral derivatives (wing span; Ex. 13.10: base radius)"),
        S: f64 = Variable::real("m2", 0.152, "Reference area (Ex. 13.10: base area)"),
        Cy_beta: f64 = Variable::real("1/rad", -2.15, "Side force per sideslip"),
        Cy_p: f64 = Variable::real("1/rad", 0.0, "Side force per nondimensional roll rate P b/(2 v_e)"),
        Cy_r: f64 = Variable::real("1/rad", -0.35, "Side force per nondimensional yaw rate R b/(2 v_e)"),
        Cl_beta: f64 = Variable::real("1/rad", 0.0, "Rolling moment per sideslip (dihedral effect)"),
        Cl_p: f64 = Variable::real("1/rad", -0.002, "Rolling moment per nondimensional roll rate (damping in roll)"),
        Cl_r: f64 = Variable::real("1/rad", 0.0, "Rolling moment per nondimensional yaw rate"),
        Cn_beta: f64 = Variable::real("1/rad", 0.52, "Yawing moment per sideslip (weathercock stability)"),
        Cn_p: f64 = Variable::real("1/rad", 0.0, "Yawing moment per nondimensional roll rate"),
        Cn_r: f64 = Variable::real("1/rad", -8.0, "Yawing moment per nondimensional yaw rate (damping in yaw)"),
        Cl_da: f64 = Variable::real("1/rad", 0.0, "Rolling moment per aileron deflection (the chapter's examples give none)"),
        Cn_da: f64 = Variable::real("1/rad", 0.0, "Yawing moment per aileron deflection"),
        Cy_dr: f64 = Variable::real("1/rad", 0.0, "Side force per rudder deflection"),
        Cl_dr: f64 = Variable::real("1/rad", 0.0, "Rolling moment per rudder deflection"),
        Cn_dr: f64 = Variable::real("1/rad", 0.0, "Yawing moment per rudder deflection"),
        CD: f64 = Variable::real("1", 0.1, "Drag coefficient not balanced by thrust (Ex. 13.10: 0.1; 0 for a thrust-trimmed airplane)"),
        v_e: f64 = Variable::real("m/s", 5000.0, "Equilibrium airspeed"),
        h_e: f64 = Variable::real("m", 25000.0, "Equilibrium altitude, where gravity, curvature and Earth rotation are taken").with_range(-5000.0, f64::INFINITY),
        lat_e: f64 = Variable::real("rad", std::f64::consts::FRAC_PI_4, "Equilibrium geocentric latitude (held)").with_range(-0.5 * std::f64::consts::PI, 0.5 * std::f64::consts::PI),
        Theta_e: f64 = Variable::real("rad", -1.483_529_864_195_180_2, "Equilibrium pitch = flight-path angle (Ex. 13.10: -85 deg)").with_range(-1.5, 1.5),
        Psi_e: f64 = Variable::real("rad", 3.316_125_578_789_226_3, "Equilibrium heading = velocity azimuth from north (Ex. 13.10: 190 deg)"),
    }
    inputs {
        delta_a = Variable::real("rad", 0.0, "Aileron deflection from trim"),
        delta_r = Variable::real("rad", 0.0, "Rudder deflection from trim"),
    }
    states {
        h = Variable::real("m", 25000.0, "Altitude above the sphere of radius 6378136.3 m").with_nominal(1000.0),
        v = Variable::real("m/s", 5000.0, "Airspeed along the entry trajectory").with_nominal(1000.0),
        beta = Variable::real("rad", 0.01, "Sideslip angle"),
        Phi = Variable::real("rad", 0.0, "Roll (bank) angle disturbance, 3-2-1 (Phi_e = 0)"),
        P = Variable::real("rad/s", -0.001, "Roll-rate disturbance, stability axes"),
        Psi = Variable::real("rad", 0.0, "Yaw (heading) angle disturbance from Psi_e, 3-2-1"),
        R = Variable::real("rad/s", 0.0, "Yaw-rate disturbance, stability axes"),
    }
    outputs {
        mach = Variable::real("1", 0.0, "Mach number"),
        q_bar = Variable::real("Pa", 0.0, "Dynamic pressure at the current speed and altitude"),
        heading = Variable::real("rad", 0.0, "Heading Psi_e + Psi, unwrapped").unwrapped(),
    }
    view {
        reference_frame: "local horizon",
        reference_z: Down,
        attitude: Euler321(Phi, Theta_e, heading),
        vectors {}
    }
}

/// Speed rate along a straight path of angle `theta` and azimuth `psi` at latitude
/// `lat`: gravity (g_c down, g_delta north), drag `drag` per mass and the Earth's
/// centrifugal acceleration at radius `r` (Table 13.10's `veldot`).
fn speed_rate<S: Scalar>(g_c: S, g_delta: S, drag: S, r: S, theta: f64, psi: f64, lat: f64) -> S {
    let (st, ct) = theta.sin_cos();
    let (sl, cl) = lat.sin_cos();
    let centrifugal = EARTH_ROTATION_RATE * EARTH_ROTATION_RATE * cl * (st * cl - ct * psi.cos() * sl);
    -g_c * c::<S>(st) + g_delta * c::<S>(ct * psi.cos()) - drag + r * c::<S>(centrifugal)
}

impl Model for AircraftLateral {
    type Data = AircraftLateralData;

    fn data(&self, p: &Parameters) -> Result<AircraftLateralData, ParameterError> {
        for (name, value) in [
            ("m", p.m),
            ("J_xx", p.J_xx),
            ("J_zz", p.J_zz),
            ("b", p.b),
            ("S", p.S),
            ("v_e", p.v_e),
        ] {
            check_positive(name, value)?;
        }
        let j_inv = Matrix2::new(p.J_xx, -p.J_xz, -p.J_xz, p.J_zz)
            .try_inverse()
            .filter(|_| p.J_xx * p.J_zz > p.J_xz * p.J_xz)
            .ok_or_else(|| {
                ParameterError::Inconsistent(
                    "J_xx J_zz must exceed J_xz^2 (a positive-definite roll-yaw inertia)".to_string(),
                )
            })?;
        // The lateral kinematics divide by cos(lat_e) (the heading rate of a great
        // circle): a trim at the pole is singular.
        if p.lat_e.cos() < 1e-3 {
            return Err(ParameterError::Singular(
                "lat_e must be within 89.9 deg of the equator: the heading kinematics are singular at the poles",
            ));
        }
        let r_e = EARTH_RADIUS + p.h_e;
        let g = gravity(r_e, p.lat_e);
        let drag = standard_atmosphere(p.h_e).dynamic_pressure(p.v_e) * p.S * p.CD / p.m;
        let a_x = speed_rate(g.g_c, g.g_delta, drag, r_e, p.Theta_e, p.Psi_e, p.lat_e);
        let (st, ct) = p.Theta_e.sin_cos();
        let (sp, cp) = p.Psi_e.sin_cos();
        let (sl, cl) = p.lat_e.sin_cos();
        let (v, two_omega) = (p.v_e, 2.0 * EARTH_ROTATION_RATE);
        Ok(AircraftLateralData {
            p: *p,
            j_inv,
            a_x,
            beta_beta: v / r_e * (ct * sl / cl * cp - st) - a_x / v,
            beta_phi: (g.g_c * ct + g.g_delta * st * cp) / v - v * ct / r_e - two_omega * cl * sp,
            beta_psi: -g.g_delta * cp / v + v / r_e * ct * ct * sl / cl * cp + two_omega * cl * st * sp,
            tan_theta: st / ct,
            sec_theta: 1.0 / ct,
        })
    }

    #[inline(always)]
    fn derivatives<S: Scalar>(&self, d: &AircraftLateralData, _t: S, x: &[S], u: &[S], dx: &mut [S]) {
        let (x, u, dx) = (&x[..state::COUNT], &u[..input::COUNT], &mut dx[..state::COUNT]);
        let p = &d.p;
        let (h, v) = (x[state::h], x[state::v]);
        let (beta, phi, roll, psi, yaw) = (x[state::beta], x[state::Phi], x[state::P], x[state::Psi], x[state::R]);
        let (aileron, rudder) = (u[input::delta_a], u[input::delta_r]);
        let q_bar = standard_atmosphere(h).dynamic_pressure(v);
        // The trajectory at the current altitude and speed (Table 13.10).
        let r = c::<S>(EARTH_RADIUS) + h;
        let g = gravity(r, c::<S>(p.lat_e));
        let drag = q_bar * c::<S>(p.S * p.CD / p.m);
        dx[state::h] = v * c::<S>(p.Theta_e.sin());
        dx[state::v] = speed_rate(g.g_c, g.g_delta, drag, r, p.Theta_e, p.Psi_e, p.lat_e);
        // The small-disturbance forces and moments (eq. 13.160-13.162).
        let b2v = c::<S>(p.b / (2.0 * p.v_e));
        let side = q_bar
            * c::<S>(p.S / (p.m * p.v_e))
            * (c::<S>(p.Cy_beta) * beta
                + c::<S>(p.Cy_dr) * rudder
                + b2v * (c::<S>(p.Cy_p) * roll + c::<S>(p.Cy_r) * yaw));
        let moment = q_bar * c::<S>(p.S * p.b);
        let rolling = moment
            * (c::<S>(p.Cl_beta) * beta
                + c::<S>(p.Cl_da) * aileron
                + c::<S>(p.Cl_dr) * rudder
                + b2v * (c::<S>(p.Cl_p) * roll + c::<S>(p.Cl_r) * yaw));
        let yawing = moment
            * (c::<S>(p.Cn_beta) * beta
                + c::<S>(p.Cn_da) * aileron
                + c::<S>(p.Cn_dr) * rudder
                + b2v * (c::<S>(p.Cn_p) * roll + c::<S>(p.Cn_r) * yaw));
        let j = &d.j_inv;
        dx[state::beta] = side - yaw + c::<S>(d.beta_beta) * beta + c::<S>(d.beta_phi) * phi + c::<S>(d.beta_psi) * psi;
        dx[state::P] = c::<S>(j[(0, 0)]) * rolling + c::<S>(j[(0, 1)]) * yawing;
        dx[state::R] = c::<S>(j[(1, 0)]) * rolling + c::<S>(j[(1, 1)]) * yawing;
        dx[state::Phi] = roll + yaw * c::<S>(d.tan_theta);
        dx[state::Psi] = yaw * c::<S>(d.sec_theta);
    }

    fn outputs<S: Scalar>(&self, d: &AircraftLateralData, _t: S, x: &[S], _u: &[S], y: &mut [S]) {
        let (h, v) = (x[state::h], x[state::v]);
        let air = standard_atmosphere(h);
        y[output::mach] = air.mach_number(v);
        y[output::q_bar] = air.dynamic_pressure(v);
        y[output::heading] = c::<S>(d.p.Psi_e) + x[state::Psi];
    }

    fn check_state(&self, x: &[f64]) -> Result<(), StateError> {
        check_altitude(x[state::h])?;
        if x[state::v] <= 0.0 {
            return Err(StateError::SpeedNotPositive { speed: x[state::v] });
        }
        Ok(())
    }

    /// Dutch roll is the oscillation of sideslip and yaw; of the real lateral modes,
    /// roll subsidence moves the roll rate more than the yaw rate (eq. 13.165) and the
    /// spiral the yaw rate more (eq. 13.171-13.172). Modes without roll or yaw rate
    /// (the heading, the trajectory's altitude and speed) have no name.
    fn mode_name(&self, _d: &AircraftLateralData, mode: &ModeShape) -> Option<&'static str> {
        let w = mode.participation;
        let (roll, yaw) = (w[state::P], w[state::R]);
        if roll.max(yaw).max(w[state::beta]) <= 1e-9 {
            None
        } else if mode.im > 0.0 {
            Some("Dutch roll")
        } else if roll >= yaw {
            Some("roll subsidence")
        } else {
            Some("spiral")
        }
    }
}

impl AircraftLateralData {
    /// The coefficients of the chapter's approximations at the equilibrium point, with
    /// the dynamic pressure at (h_e, v_e).
    pub fn approximation_coefficients(&self) -> LateralCoefficients {
        let p = &self.p;
        LateralCoefficients {
            J_xx: p.J_xx,
            J_zz: p.J_zz,
            b: p.b,
            S: p.S,
            v_e: p.v_e,
            q_bar: standard_atmosphere(p.h_e).dynamic_pressure(p.v_e),
            Cl_beta: p.Cl_beta,
            Cl_p: p.Cl_p,
            Cl_r: p.Cl_r,
            Cn_beta: p.Cn_beta,
            Cn_r: p.Cn_r,
        }
    }
}
