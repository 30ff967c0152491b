//! attitude: attitude-dynamics plants for spacecraft and aircraft.
//!
//! One model core ([`model`], [`declare`], the catalogs [`models`] and
//! [`controllers`]) and one stepping engine ([`simulator`], [`integrator`]) with its
//! closed loop of a plant and a controller by names ([`closed_loop`]), with
//! what is computed beside a run ([`analysis`]: the chapter's closed forms and
//! approximations, linear modes), the flight [`environment`] and the [`scenario`]
//! format. The adapters are crates of their own over this one: the command line
//! (`cli/`, `attitude-cli`), the FMI 2.0 and 3.0 FMUs (`fmu/`, `attitude-fmu`) and
//! the iceoryx2 plant server (`ipc/`, `attitude-ipc`). SI units and radians
//! throughout; conventions are stated in [`kinematics`] and in each model's
//! documentation.
//!
//! ```
//! use attitude::models::create_plant;
//!
//! // Ex. 13.2's tumbling spacecraft, one 10 ms communication step with no torque.
//! let mut plant = create_plant("RigidSpacecraft").expect("a catalog model")?;
//! plant.step(0.01)?;
//! assert_eq!(plant.time(), 0.01);
//! # Ok::<(), attitude::PlantError>(())
//! ```

#![warn(missing_docs)]

pub mod analysis;
pub mod closed_loop;
pub mod controllers;
pub mod declare;
pub mod environment;
pub mod format;
pub mod inertia;
pub mod integrator;
pub mod jacobian;
pub mod kinematics;
pub mod model;
pub mod models;
pub mod scalar;
pub mod scenario;
pub mod simulator;
pub mod units;
pub mod view;

pub use model::{Model, ModelDescription, Variable};
pub use simulator::{Linearize, Plant, PlantError, PlantSnapshot, Simulator};
