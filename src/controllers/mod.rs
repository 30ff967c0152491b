//! The controller catalog: attitude control laws declared as models, so the FMU
//! layer packages them exactly as it packages plants.
//!
//! A controller is a [`crate::Model`] without states whose calculated outputs are
//! its commands and whose inputs are the plant signals it measures. Each is named
//! so that connecting every controller output to the plant input of the same name,
//! and every plant output to the controller input of the same name, closes a loop
//! (`attitude fmu --system` writes such loops as SSP packages).

pub mod attitude_pd;
pub mod reaction_wheel;

pub use attitude_pd::{AttitudePdController, AttitudePdData};
pub use reaction_wheel::{ReactionWheelController, ReactionWheelData};

use crate::models::{CatalogEntry, entry};

/// Every controller, in a fixed order.
pub static CATALOG: &[CatalogEntry] = &[entry::<AttitudePdController>(), entry::<ReactionWheelController>()];

/// The plants each controller is designed for: its law assumes their attitude is
/// relative to an inertial frame (GravityGradientSpacecraft's quaternion is relative
/// to the orbiting frame, so although its names match, the PD law is not for it).
/// For each pair the names close the loop (tested).
pub static DESIGNED_FOR: &[(&str, &[&str])] = &[
    ("AttitudePdController", &["RigidSpacecraft", "ReactionWheelSpacecraft"]),
    ("ReactionWheelController", &["ReactionWheelSpacecraft"]),
];

/// Whether the controller called `controller` is designed for the plant called `plant`.
pub fn designed_for(controller: &str, plant: &str) -> bool {
    DESIGNED_FOR
        .iter()
        .any(|(c, plants)| *c == controller && plants.contains(&plant))
}

/// The controller called `name`.
pub fn find(name: &str) -> Option<CatalogEntry> {
    CATALOG.iter().find(|e| e.description.name == name).copied()
}
