//! The controller catalog: attitude control laws declared as models, so the FMU
//! layer packages them exactly as it packages plants.
//!
//! A controller is a [`crate::Model`] without states whose calculated outputs are
//! its commands and whose inputs are the plant signals it measures. Each is named
//! so that connecting every controller output to the plant input of the same name,
//! and every plant output to the controller input of the same name, closes a loop
//! (`attitude fmu --system` writes such loops as SSP packages).

/// Declares a controller of the quaternion-feedback PD law ([`attitude_pd`]) with
/// [`crate::declare_model!`], writing once what every such controller shares: the
/// law's parameters first (the controlled body's inertia tensor, which scales the
/// gains, omega_n, zeta and the reference quaternion), the plant's body rates and
/// quaternion as its inputs, no states, and the law's default experiment. A
/// controller adds its own parameters after the law's, and its outputs.
macro_rules! declare_pd_controller {
    (
        model: $model:ty,
        name: $name:literal,
        description: $description:expr,
        documentation: $documentation:expr,
        parameters { $($parameters:tt)* }
        outputs { $($outputs:tt)* }
    ) => {
        $crate::declare_model! {
            model: $model,
            name: $name,
            description: $description,
            documentation: $documentation,
            default_experiment: $crate::model::DefaultExperiment { start_time: 0.0, stop_time: 60.0, step_size: 0.01, tolerance: 1e-10 },
            parameters {
                J_xx: f64 = $crate::model::Variable::real("kg.m2", 4000.0, "Inertia tensor entry (x, x) of the controlled body, which scales the gains"),
                J_yy: f64 = $crate::model::Variable::real("kg.m2", 7500.0, "Inertia tensor entry (y, y) of the controlled body"),
                J_zz: f64 = $crate::model::Variable::real("kg.m2", 8500.0, "Inertia tensor entry (z, z) of the controlled body"),
                J_xy: f64 = $crate::model::Variable::real("kg.m2", 0.0, "Inertia tensor entry (x, y) of the controlled body, as in eq. 13.16"),
                J_xz: f64 = $crate::model::Variable::real("kg.m2", 0.0, "Inertia tensor entry (x, z) of the controlled body, as in eq. 13.16"),
                J_yz: f64 = $crate::model::Variable::real("kg.m2", 0.0, "Inertia tensor entry (y, z) of the controlled body, as in eq. 13.16"),
                omega_n: f64 = $crate::model::Variable::real("rad/s", 0.3, "Natural frequency of each axis' linearised closed loop").with_range(0.0, f64::INFINITY),
                zeta: f64 = $crate::model::Variable::real("1", 0.9, "Damping ratio of each axis' linearised closed loop").with_range(0.0, f64::INFINITY),
                q1_ref: f64 = $crate::model::Variable::real("1", 0.0, "Reference attitude quaternion, vector part 1 (reference frame to desired body)"),
                q2_ref: f64 = $crate::model::Variable::real("1", 0.0, "Reference attitude quaternion, vector part 2"),
                q3_ref: f64 = $crate::model::Variable::real("1", 0.0, "Reference attitude quaternion, vector part 3"),
                q4_ref: f64 = $crate::model::Variable::real("1", 1.0, "Reference attitude quaternion, scalar part"),
                $($parameters)*
            }
            inputs {
                omega_x = $crate::model::Variable::real("rad/s", 0.0, "Measured body rate relative to the reference frame, body x component"),
                omega_y = $crate::model::Variable::real("rad/s", 0.0, "Measured body rate, body y component"),
                omega_z = $crate::model::Variable::real("rad/s", 0.0, "Measured body rate, body z component"),
                q1 = $crate::model::Variable::real("1", 0.0, "Measured attitude quaternion, vector part 1 (reference to body)"),
                q2 = $crate::model::Variable::real("1", 0.0, "Measured attitude quaternion, vector part 2"),
                q3 = $crate::model::Variable::real("1", 0.0, "Measured attitude quaternion, vector part 3"),
                q4 = $crate::model::Variable::real("1", 1.0, "Measured attitude quaternion, scalar part"),
            }
            states {}
            outputs { $($outputs)* }
        }
    };
}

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
