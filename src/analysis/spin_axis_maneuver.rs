//! Design of the two-impulse spin-axis maneuver of a spin-stabilised axisymmetric body
//! (section 13.6.2, eq. 13.60-13.64, Ex. 13.3, Tables 13.2-13.4).
//!
//! The body (J_xx = J_yy transverse, J_zz axial) spins at n about +z. An impulse
//! Delta H = J_zz n tan(beta) about body y (eq. 13.60) tilts H by the nutation angle
//! beta from the spin axis, which then cones about H at the precession rate
//! psi_dot = H / J_xx while the lateral rate turns in the body frame at
//! k = n (J_zz - J_xx) / J_xx. After half an inertial spin, t_1/2 = pi / |k| =
//! pi J_xx / (n |J_xx - J_zz|) (eq. 13.63), the lateral angular momentum points along
//! body -y, so a second, identical impulse about +y cancels it (eq. 13.61-13.62) and the
//! body spins purely about its new axis.
//!
//! Over t_1/2 the spin axis sweeps the precession angle Psi = psi_dot t_1/2 =
//! pi c / cos(beta), c = J_zz / |J_xx - J_zz|, on a cone of half-angle beta about H, so it
//! ends deflected by theta_d with
//!
//! sin(theta_d / 2) = sin(beta) |sin(Psi / 2)|.
//!
//! The deflection is 2 beta exactly when Psi = pi, i.e. cos(beta) = c: that is eq. 13.64,
//! the chapter's design (theta_d / 2 = acos(J_zz / |J_xx - J_zz|), possible for
//! J_xx > 2 J_zz; Ex. 13.3 gives 60 deg). For any other desired deflection the chapter
//! notes only that the result is less than 2 beta; [`SpinAxisManeuver::design`] instead
//! solves the relation above for the smallest beta (the least impulse) that reaches the
//! desired deflection with the stop at t_1/2, which is the chapter's beta whenever the
//! desired deflection is eq. 13.64's.
//!
//! Finite pulses of width Delta t and torque Delta H / Delta t: the second starts exactly
//! t_1/2 after the first. The lateral rate obeys linear equations in which the body
//! frame turns it by exactly pi in t_1/2, so identical pulses t_1/2 apart cancel it
//! exactly whatever their width; on the attitude a short pulse acts as an impulse at its
//! centre. Table 13.4 (and the `ex13_3` scenario that reproduces it) starts the second
//! pulse Delta t later, at Delta t + t_1/2, which leaves about |k| Delta t of the lateral
//! rate uncancelled (0.7 % in Ex. 13.3).

use std::f64::consts::PI;

use super::positive::check_positive;
use crate::format::Short;

/// Largest nutation angle the design searches [rad] (89.9 deg: the impulse is already
/// 573 times the spin momentum J_zz n).
const MAX_NUTATION_ANGLE: f64 = 89.9 * PI / 180.0;

/// A designed two-impulse spin-axis maneuver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinAxisManeuver {
    /// Transverse principal moment J_xx = J_yy [kg m^2].
    pub j_transverse: f64,
    /// Axial principal moment J_zz [kg m^2].
    pub j_axial: f64,
    /// Spin rate n about +z before and after the maneuver [rad/s].
    pub spin_rate: f64,
    /// Angle theta_d between the spin axis before and after \[rad\].
    pub deflection: f64,
    /// Duration Delta t of each torque pulse \[s\].
    pub pulse_width: f64,
    /// Nutation angle beta between the spin axis and H during the precession \[rad\]
    /// (theta_d / 2 of eq. 13.64 when precession and inertial spin are synchronous).
    pub nutation_angle: f64,
}

impl SpinAxisManeuver {
    /// Designs the maneuver that deflects the spin axis by `deflection` \[rad\], in (0, pi),
    /// for moments `j_transverse`, `j_axial` [kg m^2], spin rate `spin_rate` > 0 [rad/s]
    /// about +z and torque pulses of `pulse_width` \[s\].
    pub fn design(
        j_transverse: f64,
        j_axial: f64,
        spin_rate: f64,
        deflection: f64,
        pulse_width: f64,
    ) -> Result<Self, String> {
        let j_t = check_positive("the transverse moment of inertia J_xx", j_transverse)?;
        let j_a = check_positive("the axial moment of inertia J_zz", j_axial)?;
        let n = check_positive("the spin rate n", spin_rate)?;
        let width = check_positive("the pulse width", pulse_width)?;
        if (j_t - j_a).abs() <= 1e-12 * j_t {
            return Err(format!(
                "J_xx = J_zz = {} kg m^2: the lateral rate does not turn in the body, so no second pulse about the same axis can stop the precession",
                Short(j_t)
            ));
        }
        if !(deflection.is_finite() && deflection > 0.0 && deflection < PI) {
            return Err(format!(
                "the deflection must be between 0 and 180 deg but is {} deg",
                Short(deflection.to_degrees())
            ));
        }
        let mut maneuver = SpinAxisManeuver {
            j_transverse: j_t,
            j_axial: j_a,
            spin_rate: n,
            deflection,
            pulse_width: width,
            nutation_angle: 0.0,
        };
        if !(maneuver.half_spin_time().is_finite() && maneuver.half_spin_time() > 0.0) {
            return Err(format!(
                "a spin of {} rad/s about moments of {} and {} kg m^2 has no representable half spin time",
                Short(n),
                Short(j_t),
                Short(j_a)
            ));
        }
        if width >= maneuver.half_spin_time() {
            return Err(format!(
                "the pulse width {} s must be shorter than half an inertial spin, t_1/2 = {} s",
                Short(width),
                Short(maneuver.half_spin_time())
            ));
        }
        maneuver.nutation_angle = maneuver.solve_nutation_angle()?;
        // Extreme ratios of the inputs overflow or underflow what is derived from them.
        let derived = [
            maneuver.half_spin_time(),
            maneuver.impulse(),
            maneuver.pulse_torque(),
            maneuver.second_pulse_start(),
            maneuver.lateral_rate(),
        ];
        if !derived.iter().all(|v| v.is_finite() && *v > 0.0) {
            return Err(format!(
                "moments of {} and {} kg m^2, a spin of {} rad/s and pulses of {} s give times or torques beyond floating point",
                Short(j_t),
                Short(j_a),
                Short(n),
                Short(width)
            ));
        }
        Ok(maneuver)
    }

    /// c = J_zz / |J_xx - J_zz|, the cosine of eq. 13.64's synchronous nutation angle.
    fn synchrony_ratio(&self) -> f64 {
        self.j_axial / (self.j_transverse - self.j_axial).abs()
    }

    /// Deflection reached with nutation angle `beta` and the stop at t_1/2, as the
    /// residual sin(beta) |sin(Psi / 2)| - sin(theta_d / 2).
    fn deflection_residual(&self, beta: f64) -> f64 {
        let psi = PI * self.synchrony_ratio() / beta.cos();
        beta.sin() * (psi / 2.0).sin().abs() - (self.deflection / 2.0).sin()
    }

    /// The smallest beta >= theta_d / 2 (a deflection never exceeds 2 beta) whose
    /// residual is zero: a scan in steps of at most 0.05 rad of Psi, then bisection.
    fn solve_nutation_angle(&self) -> Result<f64, String> {
        let mut lo = self.deflection / 2.0;
        if self.deflection_residual(lo) >= -1e-14 {
            return Ok(lo);
        }
        let c = self.synchrony_ratio();
        loop {
            let dpsi_dbeta = PI * c * lo.sin() / (lo.cos() * lo.cos());
            let hi = (lo + (0.05 / dpsi_dbeta).min(1e-3)).min(MAX_NUTATION_ANGLE);
            if self.deflection_residual(hi) >= 0.0 {
                return Ok(self.bisect(lo, hi));
            }
            if hi >= MAX_NUTATION_ANGLE {
                return Err(format!(
                    "no nutation angle below {:.1} deg reaches a deflection of {} deg with the second pulse after half an inertial spin",
                    MAX_NUTATION_ANGLE.to_degrees(),
                    Short(self.deflection.to_degrees())
                ));
            }
            lo = hi;
        }
    }

    /// Bisection of the residual on [lo, hi] with residual(lo) < 0 <= residual(hi).
    fn bisect(&self, mut lo: f64, mut hi: f64) -> f64 {
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.deflection_residual(mid) >= 0.0 {
                hi = mid
            } else {
                lo = mid
            }
        }
        hi
    }

    /// Half an inertial spin t_1/2 = pi J_xx / (n |J_xx - J_zz|) \[s\] (eq. 13.63).
    pub fn half_spin_time(&self) -> f64 {
        PI * self.j_transverse / (self.spin_rate * (self.j_transverse - self.j_axial).abs())
    }

    /// Angular momentum change of each impulse about body y, J_zz n tan(beta) [N m s]
    /// (eq. 13.60).
    pub fn impulse(&self) -> f64 {
        self.j_axial * self.spin_rate * self.nutation_angle.tan()
    }

    /// Torque about body y during each pulse, Delta H / Delta t [N m] (Ex. 13.3).
    pub fn pulse_torque(&self) -> f64 {
        self.impulse() / self.pulse_width
    }

    /// Lateral rate omega_xy = Delta H / J_xx during the precession [rad/s].
    pub fn lateral_rate(&self) -> f64 {
        self.impulse() / self.j_transverse
    }

    /// Precession rate psi_dot = H / J_xx during the precession, H = J_zz n / cos(beta)
    /// [rad/s] (eq. 13.43).
    pub fn precession_rate(&self) -> f64 {
        self.j_axial * self.spin_rate / (self.nutation_angle.cos() * self.j_transverse)
    }

    /// Inertial spin rate phi_dot = n (1 - J_zz / J_xx) [rad/s] (eq. 13.43).
    pub fn inertial_spin_rate(&self) -> f64 {
        self.spin_rate * (1.0 - self.j_axial / self.j_transverse)
    }

    /// Precession angle Psi swept between the impulses \[rad\] (pi when synchronous).
    pub fn precession_angle(&self) -> f64 {
        self.precession_rate() * self.half_spin_time()
    }

    /// The largest deflection 2 acos(J_zz / |J_xx - J_zz|) of eq. 13.64 \[rad\], reached
    /// when precession and inertial spin are synchronous; `None` unless J_xx > 2 J_zz.
    pub fn synchronous_deflection(&self) -> Option<f64> {
        let c = self.synchrony_ratio();
        (c < 1.0).then(|| 2.0 * c.acos())
    }

    /// Start of the second pulse, t_1/2 after the start of the first \[s\].
    pub fn second_pulse_start(&self) -> f64 {
        self.half_spin_time()
    }

    /// The torque about body y as a piecewise-constant schedule: (time \[s\], M_y [N m])
    /// from which on the torque holds, in time order.
    pub fn torque_schedule(&self) -> [(f64, f64); 4] {
        let (m, dt, t2) = (self.pulse_torque(), self.pulse_width, self.second_pulse_start());
        [(0.0, m), (dt, 0.0), (t2, m), (t2 + dt, 0.0)]
    }
}
