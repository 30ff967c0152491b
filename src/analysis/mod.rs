//! Closed forms of section 13.5-13.6 (S2 of the catalog): torque-free precession of an
//! axisymmetric body, the single-axis rest-to-rest maneuver, and the design of the
//! two-impulse spin-axis maneuver. SI units and radians; body axes are principal axes
//! with z the axis of symmetry (or of rotation).

mod axisymmetric_precession;
mod rest_to_rest;
mod spin_axis_maneuver;

pub use axisymmetric_precession::AxisymmetricSpin;
pub use rest_to_rest::RestToRest;
pub use spin_axis_maneuver::SpinAxisManeuver;
