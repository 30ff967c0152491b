//! The energy-sink stability criterion of a dual-spin spacecraft (section 13.7.2,
//! eq. 13.73-13.86): whether internal energy dissipation in the platform and in the
//! rotor shrinks or grows the nutation of a spin about their common axis.
//!
//! With the total angular momentum |H| fixed, the transverse (nutation) part of H
//! shrinks exactly when the axial momentum h_a = J_p omega_p + J_r (omega_p + omega_r)
//! grows in magnitude. Energy lost by a body that spins at omega_i about the axis
//! changes that spin by dT_i = J_i lambda_i d(omega_i) (eq. 13.79-13.80), where
//! lambda_i = omega_i - h_a / J_t is the rate at which the transverse angular velocity
//! turns as seen from that body (its nutation frequency). Hence
//! dh_a/dt = Tdot_p / lambda_p + Tdot_r / lambda_r, and the spin is stable when
//! h_a dh_a/dt > 0 (the chapter's eq. 13.83, whose dots the PDF text lost).
//! Dissipation is negative (Tdot <= 0), so a body stabilises where its lambda has the
//! sign opposite to h_a: a despun platform always, a rotor only if it is oblate
//! (J_r > J_t).

/// Axial moments of inertia and spin rates of a dual-spin spacecraft, in the
/// chapter's symbols. A body's inertia includes everything that spins with it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DualSpin {
    /// Transverse moment of inertia of the whole craft about its centre of mass, J_xy [kg m^2].
    pub j_t: f64,
    /// Platform moment of inertia about the spin axis, J_p [kg m^2].
    pub j_p: f64,
    /// Rotor moment of inertia about the spin axis, J_r [kg m^2].
    pub j_r: f64,
    /// Platform spin rate relative to inertial space, omega_p [rad/s].
    pub omega_p: f64,
    /// Rotor spin rate relative to the platform, omega_r [rad/s].
    pub omega_r: f64,
}

impl DualSpin {
    /// Axial angular momentum h_a = J_p omega_p + J_r (omega_p + omega_r) [N m s] (eq. 13.73).
    pub fn axial_momentum(&self) -> f64 {
        self.j_p * self.omega_p + self.j_r * (self.omega_p + self.omega_r)
    }

    /// lambda_p = omega_p - h_a / J_t: the platform's nutation frequency [rad/s].
    pub fn platform_nutation_frequency(&self) -> f64 {
        self.omega_p - self.axial_momentum() / self.j_t
    }

    /// lambda_r = omega_p + omega_r - h_a / J_t: the rotor's nutation frequency [rad/s].
    pub fn rotor_nutation_frequency(&self) -> f64 {
        self.omega_p + self.omega_r - self.axial_momentum() / self.j_t
    }

    /// dh_a/dt = Tdot_p / lambda_p + Tdot_r / lambda_r [N m] for the platform and rotor
    /// energy rates `t_dot_p`, `t_dot_r` \[W\] (eq. 13.79-13.80 solved for the spin rates).
    /// A body that loses no energy adds nothing, whatever its frequency.
    pub fn axial_momentum_rate(&self, t_dot_p: f64, t_dot_r: f64) -> f64 {
        let share = |t_dot: f64, lambda: f64| if t_dot == 0.0 { 0.0 } else { t_dot / lambda };
        share(t_dot_p, self.platform_nutation_frequency()) + share(t_dot_r, self.rotor_nutation_frequency())
    }

    /// Whether the nutation shrinks: h_a dh_a/dt > 0 (eq. 13.83).
    pub fn nutation_decays(&self, t_dot_p: f64, t_dot_r: f64) -> bool {
        self.axial_momentum() * self.axial_momentum_rate(t_dot_p, t_dot_r) > 0.0
    }

    /// d theta/dt [rad/s] of the nutation angle theta \[rad\] between the axis and H, for
    /// |H| = `h_norm` [N m s]: h_a = |H| cos theta, so d theta/dt = -dh_a/dt / (|H| sin theta).
    pub fn nutation_angle_rate(&self, h_norm: f64, theta: f64, t_dot_p: f64, t_dot_r: f64) -> f64 {
        -self.axial_momentum_rate(t_dot_p, t_dot_r) / (h_norm * theta.sin())
    }
}

/// The chapter's eq. 13.86 for a slowly spinning platform (omega_p << omega_r): a
/// prolate rotor (J_r < J_t) is stable if -Tdot_p > -Tdot_r J_r / (J_t - J_r), that is
/// if the platform loses energy fast enough; an oblate rotor (J_r > J_t) always is.
pub fn chapter_criterion(j_t: f64, j_r: f64, t_dot_p: f64, t_dot_r: f64) -> bool {
    if j_r > j_t {
        true
    } else {
        -t_dot_p > -t_dot_r * j_r / (j_t - j_r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_body_is_stable_only_about_its_major_axis() {
        // No rotor: lambda = omega (1 - J_z / J_t); dissipation stabilises iff J_z > J_t.
        let prolate = DualSpin {
            j_t: 1000.0,
            j_p: 400.0,
            j_r: 0.0,
            omega_p: 3.0,
            omega_r: 0.0,
        };
        assert!((prolate.platform_nutation_frequency() - 1.8).abs() < 1e-12);
        assert!(!prolate.nutation_decays(-1.0, 0.0));
        let oblate = DualSpin { j_p: 1400.0, ..prolate };
        assert!(oblate.nutation_decays(-1.0, 0.0));
    }

    #[test]
    fn the_general_criterion_reduces_to_eq_13_86_for_a_despun_platform() {
        // omega_p = 0: lambda_p = -J_r omega_r / J_t, lambda_r = omega_r (1 - J_r / J_t).
        for j_r in [400.0, 1200.0] {
            let s = DualSpin {
                j_t: 1000.0,
                j_p: 200.0,
                j_r,
                omega_p: 0.0,
                omega_r: 5.0,
            };
            assert!((s.platform_nutation_frequency() + j_r * 5.0 / 1000.0).abs() < 1e-12);
            assert!((s.rotor_nutation_frequency() - 5.0 * (1.0 - j_r / 1000.0)).abs() < 1e-12);
            for (tp, tr) in [
                (-1.0, -0.1),
                (-1.0, -1.0),
                (-0.1, -1.0),
                (0.0, -1.0),
                (-1.0, 0.0),
                (-0.6, -1.0),
                (-0.7, -1.0),
            ] {
                assert_eq!(
                    s.nutation_decays(tp, tr),
                    chapter_criterion(1000.0, j_r, tp, tr),
                    "J_r {j_r}, Tdot ({tp}, {tr})"
                );
            }
        }
        // The threshold of a prolate rotor: -Tdot_p = -Tdot_r J_r / (J_t - J_r) = 2/3 here.
        let s = DualSpin {
            j_t: 1000.0,
            j_p: 200.0,
            j_r: 400.0,
            omega_p: 0.0,
            omega_r: 5.0,
        };
        assert!(s.axial_momentum_rate(-2.0 / 3.0, -1.0).abs() < 1e-15);
    }

    #[test]
    fn the_nutation_rate_follows_from_the_axial_momentum_rate() {
        let s = DualSpin {
            j_t: 1000.0,
            j_p: 200.0,
            j_r: 400.0,
            omega_p: 0.0,
            omega_r: 5.0,
        };
        let (h, theta) = (2000.0 / 0.01_f64.cos(), 0.01);
        let rate = s.nutation_angle_rate(h, theta, -0.5, 0.0);
        // Platform dissipation of 0.5 W: dh_a/dt = -0.5 / -2 = 0.25 N m, so theta falls.
        assert!((rate + 0.25 / (h * theta.sin())).abs() < 1e-15);
    }
}
