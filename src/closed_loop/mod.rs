//! A plant and a controller closing the loop by variable names, sampled and held at
//! a communication step: the one closed-loop stepper of the core.
//!
//! The controllers of the catalog ([`crate::controllers`]) are named so that every
//! controller input reads the plant state or output of the same name and every
//! controller output drives the plant input of the same name, as the SSP packages
//! connect them. [`Wiring`] finds those indices from the names alone, for any
//! controller that says what its inputs and outputs are called
//! ([`SampledController`]: a catalog law in process, [`CatalogLaw`], or one loaded
//! from elsewhere, an FMU say); [`ClosedLoop`] steps the pair:
//!
//! 1. at the communication point t_k the plant's states (and outputs, where the
//!    controller reads one) are sampled and handed to the controller, whose outputs
//!    for them are set on the plant's inputs;
//! 2. the plant advances to t_k + h with those inputs held; the controller advances
//!    over the same step with its inputs held.
//!
//! So a controller with direct feedthrough (every catalog law: no states, outputs a
//! function of the inputs) acts on the plant without a step of delay.
//! [`read_back`] reads a plant's parameter (as applied), input or state by name: what
//! a plant actually runs with, as opposed to what was meant to reach it.

mod catalog_law;
mod read_back;
mod stepper;
mod wiring;

pub use catalog_law::CatalogLaw;
pub use read_back::read_back;
pub use stepper::{ClosedLoop, LoopError};
pub use wiring::{Wiring, WiringError};

/// Why a controller refused a call: one sentence naming the controller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the controller {controller} {what}")]
pub struct ControllerError {
    /// The controller's name.
    pub controller: String,
    /// What went wrong, as the rest of a sentence ("refused its inputs: ...").
    pub what: String,
}

/// A controller as a closed loop drives it: named inputs and outputs, its outputs for
/// inputs sampled at a communication point, and its advance over a communication step
/// with those inputs held.
pub trait SampledController: Send {
    /// The controller's name, for sentences.
    fn name(&self) -> &str;
    /// Its inputs' names, in the order [`SampledController::sample`] takes them.
    fn input_names(&self) -> Vec<String>;
    /// Its outputs' names, in the order [`SampledController::sample`] writes them.
    fn output_names(&self) -> Vec<String>;
    /// Takes the inputs sampled at `time` \[s\] and writes the outputs they give at
    /// that time. Allocates nothing on success.
    fn sample(&mut self, time: f64, inputs: &[f64], outputs: &mut [f64]) -> Result<(), ControllerError>;
    /// Advances from `time` by `h` \[s\] with the inputs of the last sample held.
    fn advance(&mut self, time: f64, h: f64) -> Result<(), ControllerError>;
    /// The value it holds for the parameter or input called `name` (what it runs
    /// with, read back), if it has one.
    fn value(&mut self, name: &str) -> Option<f64>;
}
