//! Analysis beside simulation: the chapter's closed forms and approximations, and the
//! linear modes of any plant of the catalog. SI units and radians throughout.
//!
//! - Closed forms of section 13.5-13.6, with principal body axes and z the axis of
//!   symmetry (or of rotation): torque-free precession of an axisymmetric body
//!   ([`AxisymmetricSpin`]), the single-axis rest-to-rest maneuver ([`RestToRest`]) and
//!   the design of the two-impulse spin-axis maneuver ([`SpinAxisManeuver`]).
//! - Stability and mode approximations: the energy-sink criterion of a dual-spin
//!   spacecraft ([`energy_sink`], section 13.7.2), gravity-gradient librations in a
//!   circular orbit ([`gravity_gradient`], section 13.7.3) and an airplane's phugoid,
//!   short period, roll subsidence, Dutch roll and spiral ([`flight_modes`], section
//!   13.8).
//! - The linear modes of a plant about an equilibrium from its exact Jacobian
//!   ([`modes`], section 13.9), against which the tests hold the approximations.

mod axisymmetric_precession;
pub mod energy_sink;
pub mod flight_modes;
pub mod gravity_gradient;
pub mod modes;
mod positive;
mod rest_to_rest;
mod spin_axis_maneuver;

pub use axisymmetric_precession::AxisymmetricSpin;
pub use rest_to_rest::RestToRest;
pub use spin_axis_maneuver::SpinAxisManeuver;
