//! The chapter's approximations of an airplane's linear modes (section 13.8.4 and
//! 13.8.6): phugoid (eq. 13.155-13.156), short period (13.159), roll subsidence
//! (13.166), Dutch roll (13.169-13.170) and the spiral criterion (13.173).
//!
//! Each is derived again in the models' documentation (`aircraft_longitudinal.md`,
//! `aircraft_lateral.md`), where the PDF text's misprints are listed; the functions
//! implement the derived forms. The full linearised models (`Plant::linearize` of
//! `AircraftLongitudinal` and `AircraftLateral`) contain these modes, and the tests
//! compare both.
//!
//! Nondimensional stability derivatives are per radian of angle and per radian of the
//! nondimensional rates q c / (2 v_e) and p b / (2 v_e), as in eq. 13.136-13.137.

use nalgebra::Matrix3;

/// A mode of the form s^2 + 2 zeta omega s + omega^2 = 0 (eq. 13.154).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondOrderMode {
    /// Natural frequency omega [rad/s].
    pub omega: f64,
    /// Damping ratio zeta.
    pub zeta: f64,
}

impl SecondOrderMode {
    /// The mode of an eigenvalue re + i im: omega = |lambda|, zeta = -re / |lambda|.
    pub fn from_eigenvalue(re: f64, im: f64) -> Self {
        let omega = re.hypot(im);
        SecondOrderMode {
            omega,
            zeta: -re / omega,
        }
    }

    /// Period 2 pi / omega \[s\], as the chapter defines it (Ex. 13.8: 82.38 s).
    pub fn period(&self) -> f64 {
        std::f64::consts::TAU / self.omega
    }

    /// Settling time 4 / (zeta omega) \[s\] (to 2 %, chapter 14's definition).
    pub fn settling_time(&self) -> f64 {
        4.0 / (self.zeta * self.omega)
    }

    /// The eigenvalue with the non-negative imaginary part (re, im) [1/s].
    pub fn eigenvalue(&self) -> (f64, f64) {
        let re = -self.zeta * self.omega;
        (re, (self.omega * self.omega - re * re).max(0.0).sqrt())
    }
}

/// What the longitudinal approximations need: an airplane in straight and level
/// flight (eq. 13.148-13.159).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LongitudinalCoefficients {
    /// Mass \[kg\].
    pub m: f64,
    /// Pitch moment of inertia [kg m^2].
    pub J_yy: f64,
    /// Reference (wing) area [m^2].
    pub S: f64,
    /// Mean aerodynamic chord \[m\].
    pub c: f64,
    /// Equilibrium speed [m/s].
    pub v_e: f64,
    /// Equilibrium dynamic pressure \[Pa\].
    pub q_bar: f64,
    /// Equilibrium lift coefficient m g_c / (q S) (eq. 13.152).
    pub CL: f64,
    /// The oblate-gravity term a = cos(Psi_e) m g_delta / (q S) (eq. 13.153).
    pub a: f64,
    /// Pitching moment per angle of attack [1/rad].
    pub Cm_alpha: f64,
    /// Pitching moment per nondimensional pitch rate [1/rad].
    pub Cm_q: f64,
    /// Pitching moment per nondimensional rate of angle of attack [1/rad].
    pub Cm_alphadot: f64,
    /// Normal (z) force per angle of attack [1/rad].
    pub Cz_alpha: f64,
    /// Normal force per nondimensional pitch rate [1/rad].
    pub Cz_q: f64,
    /// Normal force per nondimensional rate of angle of attack [1/rad].
    pub Cz_alphadot: f64,
    /// Normal force per relative speed change u = v / v_e.
    pub Cz_u: f64,
    /// Axial (x) force per relative speed change.
    pub Cx_u: f64,
}

impl LongitudinalCoefficients {
    /// m v_e / (q S) [s], the time the chapter's equations are scaled by.
    fn mass_time(&self) -> f64 {
        self.m * self.v_e / (self.q_bar * self.S)
    }
}

/// The phugoid approximation (eq. 13.150-13.156): angle of attack held at zero, no
/// planetary rotation or curvature. With mu = m v_e / (q S) and
/// K = mu + c Cz_q / (2 v_e), the pitch angle obeys
/// mu K Theta'' + (mu a - Cx_u K) Theta' - (CL Cz_u + a Cx_u) Theta = 0, so
/// omega^2 = -(CL Cz_u + a Cx_u) / (mu K) and zeta = (mu a - Cx_u K) / (2 omega mu K).
pub fn phugoid(k: &LongitudinalCoefficients) -> SecondOrderMode {
    let mu = k.mass_time();
    let kq = mu + k.c * k.Cz_q / (2.0 * k.v_e);
    let omega = (-(k.CL * k.Cz_u + k.a * k.Cx_u) / (mu * kq)).sqrt();
    SecondOrderMode {
        omega,
        zeta: (mu * k.a - k.Cx_u * kq) / (2.0 * omega * mu * kq),
    }
}

/// The short-period state matrix of eq. 13.159 for (alpha, Theta, Q): speed held,
/// gravity, planetary rotation and curvature left out.
pub fn short_period_matrix(k: &LongitudinalCoefficients) -> Matrix3<f64> {
    let mu = k.mass_time();
    let c2v = k.c / (2.0 * k.v_e);
    let delta = mu - c2v * k.Cz_alphadot;
    let plunge = (mu + c2v * k.Cz_q) / delta;
    let pitch = k.q_bar * k.S * k.c / k.J_yy;
    Matrix3::new(
        k.Cz_alpha / delta,
        0.0,
        plunge,
        0.0,
        0.0,
        1.0,
        pitch * (k.Cm_alpha + c2v * k.Cm_alphadot * k.Cz_alpha / delta),
        0.0,
        pitch * c2v * (k.Cm_q + k.Cm_alphadot * plunge),
    )
}

/// The short-period mode: the complex pair of [`short_period_matrix`], from its
/// (alpha, Q) block s^2 - (A11 + A33) s + (A11 A33 - A13 A31) = 0 (Theta adds the
/// zero eigenvalue). An overdamped pair gives zeta >= 1.
pub fn short_period(k: &LongitudinalCoefficients) -> SecondOrderMode {
    let a = short_period_matrix(k);
    let omega = (a[(0, 0)] * a[(2, 2)] - a[(0, 2)] * a[(2, 0)]).sqrt();
    SecondOrderMode {
        omega,
        zeta: -(a[(0, 0)] + a[(2, 2)]) / (2.0 * omega),
    }
}

/// What the lateral approximations need (eq. 13.165-13.173).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralCoefficients {
    /// Roll moment of inertia [kg m^2].
    pub J_xx: f64,
    /// Yaw moment of inertia [kg m^2].
    pub J_zz: f64,
    /// Span (reference length) \[m\].
    pub b: f64,
    /// Reference area [m^2].
    pub S: f64,
    /// Equilibrium speed [m/s].
    pub v_e: f64,
    /// Dynamic pressure \[Pa\].
    pub q_bar: f64,
    /// Rolling moment per sideslip (dihedral effect) [1/rad].
    pub Cl_beta: f64,
    /// Rolling moment per nondimensional roll rate (roll damping) [1/rad].
    pub Cl_p: f64,
    /// Rolling moment per nondimensional yaw rate [1/rad].
    pub Cl_r: f64,
    /// Yawing moment per sideslip (weathercock stability) [1/rad].
    pub Cn_beta: f64,
    /// Yawing moment per nondimensional yaw rate (yaw damping) [1/rad].
    pub Cn_r: f64,
}

/// The roll-subsidence eigenvalue q S b^2 Cl_p / (2 v_e J_xx) [1/s] (eq. 13.165-13.166):
/// P(t) = P(0) exp(lambda t).
pub fn roll_subsidence(k: &LateralCoefficients) -> f64 {
    k.q_bar * k.S * k.b * k.b * k.Cl_p / (2.0 * k.v_e * k.J_xx)
}

/// The Dutch-roll approximation (eq. 13.168-13.170): yaw and sideslip with beta = -Psi,
/// (J_zz / (q S b)) beta'' - (b / 2 v_e) Cn_r beta' + Cn_beta beta = 0, so
/// omega = sqrt(q S b Cn_beta / J_zz) and zeta = -(Cn_r / (4 v_e)) sqrt(q S b^3 / (J_zz Cn_beta)).
pub fn dutch_roll(k: &LateralCoefficients) -> SecondOrderMode {
    let omega = (k.q_bar * k.S * k.b * k.Cn_beta / k.J_zz).sqrt();
    let zeta = -k.Cn_r / (4.0 * k.v_e) * (k.q_bar * k.S * k.b.powi(3) / (k.J_zz * k.Cn_beta)).sqrt();
    SecondOrderMode { omega, zeta }
}

/// The spiral criterion Cl_beta Cn_r - Cn_beta Cl_r (eq. 13.173): the constant term of
/// the lateral characteristic equation up to a positive factor; the spiral mode is
/// stable when it is positive.
pub fn spiral_criterion(k: &LateralCoefficients) -> f64 {
    k.Cl_beta * k.Cn_r - k.Cn_beta * k.Cl_r
}
