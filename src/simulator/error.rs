//! Why a plant refused a call: one variant per cause, each a lowercase phrase without
//! a final period (the adapters punctuate at their edge), numbers in [`Short`] form.

use super::SnapshotError;
use crate::format::Short;
use crate::integrator::IntegrationError;
use crate::model::{ParameterError, StateError, ValueError};

/// Why a plant refused a call. The plant is unchanged whenever one is returned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// A value given for a variable is NaN or infinite.
    #[error("the value {} for {name} is not finite", Short(*value))]
    NonFiniteValue {
        /// Variable name.
        name: String,
        /// The rejected value.
        value: f64,
    },
    /// A finite value the variable cannot take: a fraction for an Integer, 2 for a
    /// Boolean, a value outside the declared range.
    #[error("the value {} for {name} is {reason}", Short(*value))]
    InvalidValue {
        /// Variable name.
        name: String,
        /// The rejected value.
        value: f64,
        /// Why.
        reason: ValueError,
    },
    /// A slice had the wrong number of values.
    #[error("expected {expected} values for the {what} but got {got}")]
    WrongLength {
        /// Which group of values.
        what: &'static str,
        /// Length the model needs.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// An index past the end of a group of variables.
    #[error("there is no {what} number {index}; the model has {len}")]
    IndexOutOfRange {
        /// Which group.
        what: &'static str,
        /// The index asked for.
        index: usize,
        /// How many there are.
        len: usize,
    },
    /// The model has no variable of that name.
    #[error("the model {model} has no variable named {name}")]
    UnknownVariable {
        /// Model name.
        model: &'static str,
        /// The name asked for.
        name: String,
    },
    /// The variable exists but cannot be set.
    #[error("{name} is an output of {model} and cannot be set")]
    NotSettable {
        /// Model name.
        model: &'static str,
        /// Variable name.
        name: String,
    },
    /// The parameters are not physically admissible.
    #[error("{0}")]
    Parameter(#[from] ParameterError),
    /// The state is not admissible (a zero quaternion, say), or a snapshot holds
    /// one no plant of this model could have left.
    #[error("{0}")]
    InvalidState(InvalidState),
    /// The integration tolerance or step cannot be used.
    #[error("{0}")]
    InvalidMethod(MethodError),
    /// The target time is not after the current time.
    #[error("the step must end after the current time {} s, but it ends at {} s", Short(*time), Short(*end))]
    StepNotForward {
        /// Current time \[s\].
        time: f64,
        /// Requested end time \[s\].
        end: f64,
    },
    /// The integration failed.
    #[error("{0}")]
    Integration(#[from] IntegrationError),
    /// The model panicked while stepping or being evaluated.
    #[error("the model panicked at t = {} s: {message}", Short(*time))]
    ModelPanicked {
        /// Time at the start of the step \[s\].
        time: f64,
        /// The panic message.
        message: String,
    },
}

/// Why a state cannot be stepped from: the model refuses it, or it comes from a
/// snapshot no plant of this model could have left.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InvalidState {
    /// The model refuses the state ([`crate::model::Model::check_state`]).
    #[error("{0}")]
    Model(#[from] StateError),
    /// The snapshot being restored is refused.
    #[error("{0}")]
    Snapshot(#[from] SnapshotError),
}

impl From<StateError> for PlantError {
    fn from(e: StateError) -> Self {
        PlantError::InvalidState(e.into())
    }
}

impl From<SnapshotError> for PlantError {
    fn from(e: SnapshotError) -> Self {
        PlantError::InvalidState(e.into())
    }
}

/// Why an integrator setting cannot be used.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MethodError {
    /// A tolerance or step that is zero, negative or not finite.
    #[error("the integrator setting {} is not a positive finite number", Short(*.0))]
    NotPositive(f64),
    /// A relative tolerance below what double precision can resolve.
    #[error("the relative tolerance {} is below {}, so no step in double precision can meet it", Short(*rtol), Short(*min))]
    ToleranceTooSmall {
        /// The tolerance asked for.
        rtol: f64,
        /// The smallest one accepted ([`crate::integrator::MIN_RELATIVE_TOLERANCE`]).
        min: f64,
    },
    /// A relative tolerance above 1, which is no accuracy at all.
    #[error("the relative tolerance {} is above {}: a relative error that large is no accuracy at all", Short(*rtol), Short(*max))]
    ToleranceTooLarge {
        /// The tolerance asked for.
        rtol: f64,
        /// The largest one accepted ([`crate::integrator::MAX_RELATIVE_TOLERANCE`]).
        max: f64,
    },
}
