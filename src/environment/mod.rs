//! The flight environment the aircraft models need: the U.S. Standard Atmosphere 1976
//! ([`atmosphere`]) and the gravity of an oblate Earth with zonal harmonics J2, J3, J4
//! ([`mod@gravity`]), with the Earth's rotation rate.
//!
//! Every function is generic over the model scalar `S: Scalar`, allocates nothing and
//! is smooth wherever the physics is, so that a model's derivative function can call it
//! on dual numbers for exact Jacobians. Branches (atmosphere layers) are chosen by
//! comparing values, which for a dual number compares its real part.

pub mod atmosphere;
pub mod gravity;

pub use atmosphere::{AtmosphereState, geopotential_altitude, mach_number, standard_atmosphere};
pub use gravity::{EARTH_ROTATION_RATE, Gravity, ZonalGravity, gravity};
