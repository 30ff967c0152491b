//! AircraftLongitudinal: an airplane's small-disturbance longitudinal motion in
//! stability axes (eq. 13.139-13.147, Table 13.9) with an elevator input, the dynamic
//! pressure taken from the current speed and altitude (U.S. Standard Atmosphere 1976).
//!
//! The states are the altitude h, the relative speed change u = v / v_e - 1, the angle
//! of attack alpha, the pitch-angle disturbance Theta, the pitch-rate disturbance Q and
//! the latitude. Gravity, the Earth's curvature and its rotation enter at the
//! equilibrium point (h_e, lat_e), as eq. 13.116 assumes; `aircraft_longitudinal.md`
//! derives every term and lists where Table 13.9 differs. Defaults are Ex. 13.7 (a).

use std::f64::consts::FRAC_PI_4;

use crate::analysis::flight_modes::LongitudinalCoefficients;
use crate::environment::{EARTH_ROTATION_RATE, gravity, standard_atmosphere};
use crate::model::{DefaultExperiment, ModeShape, Model, ParameterError, StateError, Variable};
use crate::models::shared::{EARTH_RADIUS, check_positive};
use crate::scalar::{Scalar, c};

/// The longitudinal airplane model: small disturbances in speed, angle of attack,
/// pitch rate and pitch angle, with an elevator input.
#[derive(Debug, Clone, Copy, Default)]
pub struct AircraftLongitudinal;

/// The equilibrium point's constants, derived once from the parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AircraftLongitudinalData {
    /// The parameters.
    pub p: Parameters,
    /// Normal force per nondimensional pitch rate in use: `Cz_q`, or (c / lt) Cm_q with a tail arm.
    pub cz_q: f64,
    /// Normal force per nondimensional alpha rate in use: `Cz_alphadot`, or (c / lt) Cm_alphadot.
    pub cz_alphadot: f64,
    /// Radial gravity g_c at the equilibrium point [m/s^2].
    pub g_c: f64,
    /// Northward gravity g_delta at the equilibrium point [m/s^2].
    pub g_delta: f64,
    /// d(du/dt)/d(alpha) of the rotating axes: -(Q_e - v_e cos(gamma_e)/r_e - 2 Omega cos(lat_e) sin(heading_e)) [1/s].
    pub x_alpha: f64,
    /// d(du/dt)/d(Theta) of gravity: -(g_c cos(gamma_e) + g_delta sin(gamma_e) cos(heading_e)) / v_e [1/s].
    pub x_theta: f64,
    /// d(dalpha/dt)/du of the rotating axes: Q_e - 2 v_e cos(gamma_e)/r_e - 2 Omega cos(lat_e) sin(heading_e) [1/s].
    pub z_u: f64,
    /// d(dalpha/dt)/d(alpha) of the curvature: -(v_e / r_e) sin(gamma_e) [1/s].
    pub z_alpha: f64,
    /// d(dalpha/dt)/d(Theta) of curvature and gravity [1/s].
    pub z_theta: f64,
}

crate::declare_model! {
    model: AircraftLongitudinal,
    name: "AircraftLongitudinal",
    description: "Airplane small-disturbance longitudinal motion in stability axes (eq. 13.139-13.147, \
                  Table 13.9) with an elevator input, dynamic pressure from the current speed and altitude \
                  (U.S. Standard Atmosphere 1976), oblate-Earth gravity at the equilibrium point. \
                  Defaults are Example 13.7 (a), the delta-wing fighter.",
    documentation: include_str!("aircraft_longitudinal.md"),
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 150.0, step_size: 0.01, tolerance: 1e-10 },
    parameters {
        m: f64 = Variable::real("kg", 10455.0, "Mass"),
        J_yy: f64 = Variable::real("kg.m2", 121567.0, "Pitch moment of inertia about the centre of mass"),
        S: f64 = Variable::real("m2", 60.5, "Reference (wing planform) area"),
        c: f64 = Variable::real("m", 6.95, "Mean aerodynamic chord (the reference length of the pitch derivatives)"),
        lt: f64 = Variable::real("m", 0.0, "Tail arm; 0 uses Cz_q and Cz_alphadot as given, > 0 replaces them by the tail estimates (c/lt) Cm_q and (c/lt) Cm_alphadot (section 13.8.3)"),
        Cm_alpha: f64 = Variable::real("1/rad", -0.31, "Pitching moment per angle of attack (static stability)"),
        Cm_q: f64 = Variable::real("1/rad", -1.44, "Pitching moment per nondimensional pitch rate Q c/(2 v_e) (damping in pitch)"),
        Cm_alphadot: f64 = Variable::real("1/rad", -1.0, "Pitching moment per nondimensional rate of angle of attack"),
        Cz_alpha: f64 = Variable::real("1/rad", -2.85, "Normal (z, down) force per angle of attack"),
        Cz_q: f64 = Variable::real("1/rad", -2.0, "Normal force per nondimensional pitch rate"),
        Cz_alphadot: f64 = Variable::real("1/rad", -1.39, "Normal force per nondimensional rate of angle of attack"),
        Cz_u: f64 = Variable::real("1", -0.37, "Normal force per relative speed change u"),
        Cx_alpha: f64 = Variable::real("1/rad", -0.144, "Axial (x, forward) force per angle of attack, stability axes"),
        Cx_u: f64 = Variable::real("1", -0.048, "Axial force per relative speed change u"),
        Cz_de: f64 = Variable::real("1/rad", 0.0, "Normal force per elevator deflection (the chapter's examples give none)"),
        Cm_de: f64 = Variable::real("1/rad", 0.0, "Pitching moment per elevator deflection (the chapter's examples give none)"),
        v_e: f64 = Variable::real("m/s", 312.579_834_154_102_1, "Equilibrium airspeed (Ex. 13.7: Mach 0.94 at 2000 m)"),
        h_e: f64 = Variable::real("m", 2000.0, "Equilibrium altitude, where gravity, curvature and Earth rotation are taken").with_range(-5000.0, f64::INFINITY),
        lat_e: f64 = Variable::real("rad", FRAC_PI_4, "Equilibrium geocentric latitude").with_range(-0.5 * std::f64::consts::PI, 0.5 * std::f64::consts::PI),
        gamma_e: f64 = Variable::real("rad", 0.0, "Equilibrium flight-path angle (= equilibrium pitch in stability axes)").with_range(-1.5, 1.5),
        heading_e: f64 = Variable::real("rad", 0.0, "Equilibrium velocity azimuth from north (held)"),
        Q_e: f64 = Variable::real("rad/s", 0.0, "Equilibrium pitch rate (a steady pitch-up)"),
    }
    inputs {
        delta_e = Variable::real("rad", 0.0, "Elevator deflection from trim"),
    }
    states {
        h = Variable::real("m", 2000.0, "Altitude above the sphere of radius 6378136.3 m").with_nominal(1000.0),
        u = Variable::real("1", 0.0, "Relative speed change v / v_e - 1"),
        alpha = Variable::real("rad", 0.01, "Angle of attack (stability axes: 0 at equilibrium)"),
        Theta = Variable::real("rad", 0.0, "Pitch-angle disturbance from the equilibrium pitch gamma_e"),
        Q = Variable::real("rad/s", 0.0, "Pitch-rate disturbance from Q_e"),
        latitude = Variable::real("rad", FRAC_PI_4, "Geocentric latitude of the airplane"),
    }
    outputs {
        v = Variable::real("m/s", 0.0, "Airspeed v_e (1 + u)"),
        mach = Variable::real("1", 0.0, "Mach number"),
        q_bar = Variable::real("Pa", 0.0, "Dynamic pressure at the current speed and altitude"),
        gamma = Variable::real("rad", 0.0, "Flight-path angle gamma_e + Theta - alpha"),
        pitch = Variable::real("rad", 0.0, "Pitch angle gamma_e + Theta above the horizon"),
        pitch_rate = Variable::real("rad/s", 0.0, "Pitch rate Q_e + Q"),
        energy_height = Variable::real("m", 0.0, "Energy height h + v^2 / (2 g_c): nearly constant in a phugoid"),
    }
    view {
        reference_frame: "local horizon",
        reference_z: Down,
        attitude: Pitch(pitch),
        vectors {}
    }
}

impl Model for AircraftLongitudinal {
    type Data = AircraftLongitudinalData;

    fn data(&self, p: &Parameters) -> Result<AircraftLongitudinalData, ParameterError> {
        for (name, value) in [("m", p.m), ("J_yy", p.J_yy), ("S", p.S), ("c", p.c), ("v_e", p.v_e)] {
            check_positive(name, value)?;
        }
        if p.lt < 0.0 {
            return Err(ParameterError::OutOfRange {
                name: "the tail arm lt",
                range: "0 (none) or positive",
                value: p.lt,
            });
        }
        let (cz_q, cz_alphadot) = if p.lt > 0.0 {
            (p.c / p.lt * p.Cm_q, p.c / p.lt * p.Cm_alphadot)
        } else {
            (p.Cz_q, p.Cz_alphadot)
        };
        let r_e = EARTH_RADIUS + p.h_e;
        let g = gravity(r_e, p.lat_e);
        let (sg, cg) = p.gamma_e.sin_cos();
        let coriolis = 2.0 * EARTH_ROTATION_RATE * p.lat_e.cos() * p.heading_e.sin();
        let curvature = p.v_e * cg / r_e;
        Ok(AircraftLongitudinalData {
            p: *p,
            cz_q,
            cz_alphadot,
            g_c: g.g_c,
            g_delta: g.g_delta,
            x_alpha: -(p.Q_e - curvature - coriolis),
            x_theta: -(g.g_c * cg + g.g_delta * sg * p.heading_e.cos()) / p.v_e,
            z_u: p.Q_e - 2.0 * curvature - coriolis,
            z_alpha: -p.v_e / r_e * sg,
            z_theta: p.v_e / r_e * sg - (g.g_c * sg - g.g_delta * cg * p.heading_e.cos()) / p.v_e,
        })
    }

    #[inline(always)]
    fn derivatives<S: Scalar>(&self, d: &AircraftLongitudinalData, _t: S, x: &[S], u: &[S], dx: &mut [S]) {
        let (x, u, dx) = (&x[..state::COUNT], &u[..input::COUNT], &mut dx[..state::COUNT]);
        let p = &d.p;
        let (h, du, alpha, theta, q) = (x[state::h], x[state::u], x[state::alpha], x[state::Theta], x[state::Q]);
        let elevator = u[input::delta_e];
        let v = c::<S>(p.v_e) * (S::one() + du);
        let q_bar = standard_atmosphere(h).dynamic_pressure(v);
        // q S / (m v_e) [1/s] and c / (2 v_e) [s]: the scales of eq. 13.139-13.141.
        let k = q_bar * c::<S>(p.S / (p.m * p.v_e));
        let c2v = c::<S>(p.c / (2.0 * p.v_e));
        let axial = k * (c::<S>(p.Cx_u) * du + c::<S>(p.Cx_alpha) * alpha);
        let du_dt = axial + c::<S>(d.x_alpha) * alpha + c::<S>(d.x_theta) * theta;
        let normal = k
            * (c::<S>(p.Cz_u) * du
                + c::<S>(p.Cz_alpha) * alpha
                + c::<S>(p.Cz_de) * elevator
                + c2v * c::<S>(d.cz_q) * q);
        let rotation = c::<S>(d.z_u) * du + c::<S>(d.z_alpha) * alpha + c::<S>(d.z_theta) * theta;
        // The alpha-rate derivative moves to the left side (the denominator of Table 13.9).
        let alpha_dt = (q + rotation + normal) / (S::one() - k * c2v * c::<S>(d.cz_alphadot));
        let moment = c::<S>(p.Cm_alpha) * alpha
            + c::<S>(p.Cm_de) * elevator
            + c2v * (c::<S>(p.Cm_alphadot) * alpha_dt + c::<S>(p.Cm_q) * q);
        let path = c::<S>(p.gamma_e) + theta - alpha;
        dx[state::h] = v * path.sin();
        dx[state::u] = du_dt;
        dx[state::alpha] = alpha_dt;
        dx[state::Theta] = q;
        dx[state::Q] = q_bar * c::<S>(p.S * p.c / p.J_yy) * moment;
        dx[state::latitude] = v * path.cos() * c::<S>(p.heading_e.cos()) / (c::<S>(EARTH_RADIUS) + h);
    }

    fn outputs<S: Scalar>(&self, d: &AircraftLongitudinalData, _t: S, x: &[S], _u: &[S], y: &mut [S]) {
        let p = &d.p;
        let (h, theta) = (x[state::h], x[state::Theta]);
        let v = c::<S>(p.v_e) * (S::one() + x[state::u]);
        let air = standard_atmosphere(h);
        y[output::v] = v;
        y[output::mach] = air.mach_number(v);
        y[output::q_bar] = air.dynamic_pressure(v);
        y[output::gamma] = c::<S>(p.gamma_e) + theta - x[state::alpha];
        y[output::pitch] = c::<S>(p.gamma_e) + theta;
        y[output::pitch_rate] = c::<S>(p.Q_e) + x[state::Q];
        y[output::energy_height] = h + v * v * c::<S>(0.5 / d.g_c);
    }

    fn check_state(&self, x: &[f64]) -> Result<(), StateError> {
        check_altitude(x[state::h])?;
        if x[state::u] <= -1.0 {
            return Err(StateError::NoForwardSpeed {
                name: "relative speed change",
                u: x[state::u],
            });
        }
        Ok(())
    }

    /// Phugoid and short period, told apart by the speed change: the short period
    /// keeps the speed (|u| << |alpha|, eq. 13.157), the phugoid the angle of attack
    /// (|alpha| << |u|, eq. 13.148). Modes of h and latitude alone have no name.
    fn mode_name(&self, _d: &AircraftLongitudinalData, mode: &ModeShape) -> Option<&'static str> {
        let w = mode.participation;
        let (speed, incidence) = (w[state::u], w[state::alpha]);
        if speed.max(incidence) <= 1e-9 {
            None
        } else if incidence > speed {
            Some("short period")
        } else {
            Some("phugoid")
        }
    }
}

/// Says why an altitude is outside the atmosphere model's domain (below the standard's -5 km).
pub(crate) fn check_altitude(h: f64) -> Result<(), StateError> {
    if h >= -5000.0 {
        Ok(())
    } else {
        Err(StateError::BelowAtmosphere { altitude: h })
    }
}

impl AircraftLongitudinalData {
    /// The coefficients of the chapter's approximations at the equilibrium point: the
    /// dynamic pressure at (h_e, v_e), CL = m g_c / (q S), a = cos(heading_e) m g_delta / (q S).
    pub fn approximation_coefficients(&self) -> LongitudinalCoefficients {
        let p = &self.p;
        let q_bar = standard_atmosphere(p.h_e).dynamic_pressure(p.v_e);
        let weight_coefficient = p.m / (q_bar * p.S);
        LongitudinalCoefficients {
            m: p.m,
            J_yy: p.J_yy,
            S: p.S,
            c: p.c,
            v_e: p.v_e,
            q_bar,
            CL: weight_coefficient * self.g_c,
            a: weight_coefficient * self.g_delta * p.heading_e.cos(),
            Cm_alpha: p.Cm_alpha,
            Cm_q: p.Cm_q,
            Cm_alphadot: p.Cm_alphadot,
            Cz_alpha: p.Cz_alpha,
            Cz_q: self.cz_q,
            Cz_alphadot: self.cz_alphadot,
            Cz_u: p.Cz_u,
            Cx_u: p.Cx_u,
        }
    }
}
