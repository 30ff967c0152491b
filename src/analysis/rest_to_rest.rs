//! Single-axis rest-to-rest maneuver by two equal and opposite torque pulses
//! (section 13.6.1, eq. 13.53-13.59, Fig. 13.4).
//!
//! About a principal axis with moment J, a torque M for Delta t starts the rotation and
//! -M for Delta t, starting tau later, stops it. Whatever the pulse width (as long as the
//! pulses do not overlap, Delta t <= tau), the body turns by
//!
//! theta_d = (M Delta t / J) tau,
//!
//! which is eq. 13.59 with the impulse M_z(0) = M Delta t: the pulses act as impulses at
//! their centres, tau apart. The time-optimal (bang-bang) maneuver for a torque bounded by
//! M has adjacent pulses, Delta t = tau = sqrt(theta_d J / M): full torque for the first
//! half, full reverse torque for the second.

use super::positive::check_positive;
use crate::format::Short;

/// A designed rest-to-rest maneuver about one principal axis, starting at t = 0 at rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestToRest {
    /// Moment of inertia about the rotation axis J [kg m^2].
    pub inertia: f64,
    /// Rotation angle theta_d, signed \[rad\].
    pub angle: f64,
    /// Torque of the first pulse, signed like the angle; the second is its opposite [N m].
    pub torque: f64,
    /// Duration Delta t of each pulse \[s\].
    pub pulse_width: f64,
    /// Start tau of the braking pulse, the switching time of bang-bang control \[s\].
    pub switch_time: f64,
}

fn check_angle(angle: f64) -> Result<f64, String> {
    if angle.is_finite() && angle != 0.0 {
        Ok(angle)
    } else {
        Err(format!(
            "the rotation angle must be finite and not zero but is {}",
            Short(angle)
        ))
    }
}

impl RestToRest {
    /// The time-optimal maneuver by `angle` \[rad\] with torque magnitude `torque` [N m]
    /// about an axis of moment `inertia` [kg m^2]: switch at tau = sqrt(|theta_d| J / M).
    pub fn bang_bang(inertia: f64, angle: f64, torque: f64) -> Result<Self, String> {
        let (j, m) = (
            check_positive("the moment of inertia", inertia)?,
            check_positive("the torque", torque)?,
        );
        let angle = check_angle(angle)?;
        let tau = (angle.abs() * j / m).sqrt();
        RestToRest {
            inertia: j,
            angle,
            torque: m.copysign(angle),
            pulse_width: tau,
            switch_time: tau,
        }
        .representable()
    }

    /// The time-optimal maneuver by `angle` \[rad\] that takes `total_time` \[s\]: torque
    /// magnitude 4 |theta_d| J / T^2.
    pub fn bang_bang_in_time(inertia: f64, angle: f64, total_time: f64) -> Result<Self, String> {
        let j = check_positive("the moment of inertia", inertia)?;
        let t = check_positive("the maneuver time", total_time)?;
        let angle = check_angle(angle)?;
        let torque = 4.0 * angle.abs() * j / (t * t);
        if !(torque.is_finite() && torque > 0.0) {
            return Err(format!(
                "a maneuver by {} rad in {} s about {} kg m^2 needs a torque of {} N m, beyond floating point",
                Short(angle),
                Short(t),
                Short(j),
                Short(torque)
            ));
        }
        Self::bang_bang(j, angle, torque)
    }

    /// The maneuver, if its times, rate and impulse are all positive finite numbers
    /// (extreme ratios of inertia to torque overflow or underflow them).
    fn representable(self) -> Result<Self, String> {
        let derived = [
            self.pulse_width,
            self.switch_time,
            self.total_time(),
            self.peak_rate().abs(),
            self.impulse().abs(),
        ];
        if derived.iter().all(|v| v.is_finite() && *v > 0.0) {
            Ok(self)
        } else {
            Err(format!(
                "a moment of inertia of {} kg m^2 and a torque of {} N m give maneuver times or rates beyond floating point",
                Short(self.inertia),
                Short(self.torque.abs())
            ))
        }
    }

    /// Two pulses of `torque` [N m] magnitude and `pulse_width` \[s\] each: the braking
    /// pulse starts at tau = |theta_d| J / (M Delta t) (eq. 13.59). The pulse width can be
    /// at most the bang-bang switching time sqrt(|theta_d| J / M).
    pub fn with_pulses(inertia: f64, angle: f64, torque: f64, pulse_width: f64) -> Result<Self, String> {
        let (j, m) = (
            check_positive("the moment of inertia", inertia)?,
            check_positive("the torque", torque)?,
        );
        let width = check_positive("the pulse width", pulse_width)?;
        let angle = check_angle(angle)?;
        let tau = angle.abs() * j / (m * width);
        if width > tau * (1.0 + 1e-12) {
            let longest = (angle.abs() * j / m).sqrt();
            return Err(format!(
                "a pulse width of {} s overlaps the pulses; at this torque it can be at most the bang-bang switching time {} s",
                Short(width),
                Short(longest)
            ));
        }
        RestToRest {
            inertia: j,
            angle,
            torque: m.copysign(angle),
            pulse_width: width,
            switch_time: tau.max(width),
        }
        .representable()
    }

    /// Time at which the body is at rest at the target angle, tau + Delta t \[s\].
    pub fn total_time(&self) -> f64 {
        self.switch_time + self.pulse_width
    }

    /// Angular momentum change of each pulse M Delta t [N m s].
    pub fn impulse(&self) -> f64 {
        self.torque * self.pulse_width
    }

    /// Largest rate, reached between the pulses, M Delta t / J [rad/s].
    pub fn peak_rate(&self) -> f64 {
        self.impulse() / self.inertia
    }

    /// The applied torque at time `t` \[s\] [N m].
    pub fn torque_at(&self, t: f64) -> f64 {
        if (0.0..self.pulse_width).contains(&t) {
            self.torque
        } else if (self.switch_time..self.total_time()).contains(&t) {
            -self.torque
        } else {
            0.0
        }
    }

    /// Rate about the axis at time `t` \[s\] [rad/s] (eq. 13.56 for each pulse).
    pub fn rate_at(&self, t: f64) -> f64 {
        let a = self.torque / self.inertia;
        let (dt, tau) = (self.pulse_width, self.switch_time);
        a * (t.clamp(0.0, dt) - (t - tau).clamp(0.0, dt))
    }

    /// Rotation angle at time `t` \[s\] \[rad\]: the integral of [`Self::rate_at`].
    pub fn angle_at(&self, t: f64) -> f64 {
        let a = self.torque / self.inertia;
        let (dt, tau) = (self.pulse_width, self.switch_time);
        // Integral of clamp(s, 0, dt) from 0 to t, for the ramp of each pulse.
        let ramp = |s: f64| {
            if s <= 0.0 {
                0.0
            } else if s <= dt {
                s * s / 2.0
            } else {
                dt * dt / 2.0 + dt * (s - dt)
            }
        };
        a * (ramp(t) - ramp(t - tau))
    }

    /// The torque as a piecewise-constant schedule: (time \[s\], torque [N m]) from which
    /// on the torque holds, in time order (for bang-bang the second and third entries
    /// share a time and the later one holds).
    pub fn torque_schedule(&self) -> [(f64, f64); 4] {
        [
            (0.0, self.torque),
            (self.pulse_width, 0.0),
            (self.switch_time, -self.torque),
            (self.total_time(), 0.0),
        ]
    }
}
