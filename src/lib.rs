//! attitude: attitude-dynamics plants for spacecraft and aircraft.
//!
//! One model core ([`model`], [`models`]) and one stepping engine ([`simulator`]),
//! with thin adapters over them: the command line in this crate, the FMI 2.0 FMU in
//! `fmu/` and the iceoryx2 plant server in `ipc/`. SI units and radians throughout;
//! conventions are stated in [`kinematics`] and in each model's documentation.

pub mod closed_forms;
pub mod controllers;
pub mod csv;
pub mod declare;
pub mod docs;
pub mod energy_sink;
pub mod environment;
pub mod flight_modes;
pub mod format;
pub mod gravity_gradient;
pub mod inertia;
pub mod integrator;
pub mod jacobian;
pub mod kinematics;
pub mod model;
pub mod models;
pub mod modes;
pub mod plot;
pub mod plot_modes;
pub mod scalar;
pub mod scenario;
pub mod simulator;
pub mod units;

pub use model::{Model, ModelDescription, Variable};
pub use simulator::{Linearize, Plant, PlantError, PlantSnapshot, Simulator};
