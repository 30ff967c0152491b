//! Torque-free precession of an axisymmetric rigid body (section 13.5, eq. 13.33-13.44).
//!
//! Principal axes with J_xx = J_yy (the transverse moment) and J_zz (the axial moment);
//! the body spins at the constant rate omega_z = n and a lateral rate (omega_x, omega_y)
//! turns in the body frame at k = n (J_zz - J_xx) / J_xx (eq. 13.34). The angular momentum
//! H is fixed in inertial space; with the reference Z axis along H (Fig. 13.2) the 3-1-3
//! Euler angles of the body are psi = precession angle, theta = nutation angle (constant),
//! phi = inertial spin angle, all rates constant (eq. 13.43-13.44).
//!
//! Eq. 13.40's PDF text lost the squares: H = sqrt(J_xx^2 omega_xy^2 + J_zz^2 n^2), so
//! the precession rate of eq. 13.43 is H / J_xx.

use crate::format::Short;

/// An axisymmetric body in torque-free motion, given at t = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisymmetricSpin {
    /// Transverse principal moment J_xx = J_yy [kg m^2].
    pub j_transverse: f64,
    /// Axial principal moment J_zz [kg m^2].
    pub j_axial: f64,
    /// Spin rate n = omega_z about the symmetry axis, constant [rad/s].
    pub spin_rate: f64,
    /// Lateral body rates (omega_x, omega_y) at t = 0, body axes [rad/s].
    pub lateral_rate: [f64; 2],
}

impl AxisymmetricSpin {
    /// The motion with these moments [kg m^2] and initial body rates [rad/s]; the moments
    /// must be positive and everything finite.
    pub fn new(j_transverse: f64, j_axial: f64, spin_rate: f64, lateral_rate: [f64; 2]) -> Result<Self, String> {
        for (name, value) in [("J_xx", j_transverse), ("J_zz", j_axial)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!(
                    "the moment of inertia {name} must be a positive finite number but is {}",
                    Short(value)
                ));
            }
        }
        if !(spin_rate.is_finite() && lateral_rate.iter().all(|w| w.is_finite())) {
            return Err("the body rates must be finite".to_string());
        }
        Ok(AxisymmetricSpin {
            j_transverse,
            j_axial,
            spin_rate,
            lateral_rate,
        })
    }

    /// Rate k = n (J_zz - J_xx) / J_xx [rad/s] at which (omega_x, omega_y) turns in the
    /// body frame (eq. 13.34).
    pub fn body_nutation_rate(&self) -> f64 {
        self.spin_rate * (self.j_axial - self.j_transverse) / self.j_transverse
    }

    /// Body rates (omega_x, omega_y, omega_z) at time `t` \[s\] (eq. 13.38).
    pub fn rates(&self, t: f64) -> [f64; 3] {
        let (s, c) = (self.body_nutation_rate() * t).sin_cos();
        let [wx, wy] = self.lateral_rate;
        [wx * c - wy * s, wx * s + wy * c, self.spin_rate]
    }

    /// Magnitude omega_xy of the lateral rate, constant [rad/s] (eq. 13.39).
    pub fn lateral_rate_magnitude(&self) -> f64 {
        self.lateral_rate[0].hypot(self.lateral_rate[1])
    }

    /// Magnitude of the angular momentum H = sqrt(J_xx^2 omega_xy^2 + J_zz^2 n^2) [N m s].
    pub fn angular_momentum(&self) -> f64 {
        (self.j_transverse * self.lateral_rate_magnitude()).hypot(self.j_axial * self.spin_rate)
    }

    /// Nutation angle theta = beta between the symmetry axis and H, in [0, pi] \[rad\]:
    /// sin theta = J_xx omega_xy / H, cos theta = J_zz n / H (eq. 13.40).
    pub fn nutation_angle(&self) -> f64 {
        (self.j_transverse * self.lateral_rate_magnitude()).atan2(self.j_axial * self.spin_rate)
    }

    /// Semi-vertex angle alpha of the body cone, between the symmetry axis and omega
    /// \[rad\]: tan alpha = omega_xy / n (section 13.5).
    pub fn body_cone_angle(&self) -> f64 {
        self.lateral_rate_magnitude().atan2(self.spin_rate)
    }

    /// Precession rate psi_dot = H / J_xx [rad/s] (eq. 13.43).
    pub fn precession_rate(&self) -> f64 {
        self.angular_momentum() / self.j_transverse
    }

    /// Inertial spin rate phi_dot = n (1 - J_zz / J_xx) = -k [rad/s] (eq. 13.43).
    pub fn inertial_spin_rate(&self) -> f64 {
        -self.body_nutation_rate()
    }

    /// 3-1-3 angles (psi, theta, phi) \[rad\] at t = 0 relative to a reference frame whose
    /// Z axis is along H, with the precession angle starting at `psi0`: the body-frame
    /// components of H, (J_xx omega_x, J_xx omega_y, J_zz n), are
    /// H (sin phi sin theta, cos phi sin theta, cos theta), so phi(0) = atan2(omega_x, omega_y).
    pub fn initial_euler313(&self, psi0: f64) -> [f64; 3] {
        [
            psi0,
            self.nutation_angle(),
            self.lateral_rate[0].atan2(self.lateral_rate[1]),
        ]
    }

    /// 3-1-3 angles (psi, theta, phi) \[rad\] at time `t` \[s\], continuous in t (not
    /// wrapped), from [`Self::initial_euler313`] at t = 0 (eq. 13.44).
    pub fn euler313(&self, psi0: f64, t: f64) -> [f64; 3] {
        let [psi, theta, phi] = self.initial_euler313(psi0);
        [
            psi + self.precession_rate() * t,
            theta,
            phi + self.inertial_spin_rate() * t,
        ]
    }
}
