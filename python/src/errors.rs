//! The core's errors as Python exceptions, each carrying the core's one sentence
//! unchanged (a lowercase phrase without a final period, as Python's own messages).
//!
//! `ValueError` where a value cannot be used, `KeyError` where a name is unknown,
//! `IndexError` for an index past the end, `OSError` for a file that cannot be read,
//! and the package's own `IntegrationError` where a step cannot be taken (the
//! integrator fails, an output would not be finite, the model panics).

use attitude::PlantError;
use attitude::analysis::modes::ModesError;
use attitude::scenario::ScenarioError;
use pyo3::exceptions::{PyFileNotFoundError, PyIndexError, PyKeyError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    attitude,
    IntegrationError,
    PyRuntimeError,
    "A step could not be taken: the integrator failed, an output would not be finite, or the model panicked. The plant is as it was before the call."
);

pyo3::create_exception!(
    attitude,
    PlantServerError,
    PyRuntimeError,
    "The plant server refused a request, or no usable response came (its `status` names the server's status, None when the transport failed). The plant on the server is unchanged."
);

/// The exception for a plant's refusal.
pub fn plant_error(e: PlantError) -> PyErr {
    let message = e.to_string();
    match e {
        PlantError::UnknownVariable { .. } => PyKeyError::new_err(message),
        PlantError::IndexOutOfRange { .. } => PyIndexError::new_err(message),
        PlantError::Integration(_) | PlantError::ModelPanicked { .. } => IntegrationError::new_err(message),
        PlantError::NonFiniteValue { .. }
        | PlantError::InvalidValue { .. }
        | PlantError::WrongLength { .. }
        | PlantError::NotSettable { .. }
        | PlantError::Parameter(_)
        | PlantError::InvalidState(_)
        | PlantError::InvalidMethod(_)
        | PlantError::StepNotForward { .. } => PyValueError::new_err(message),
    }
}

/// The exception for a scenario that cannot be read or run.
pub fn scenario_error(e: ScenarioError) -> PyErr {
    match e {
        ScenarioError::Plant(e) => plant_error(e),
        ScenarioError::Io { ref source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(e.to_string())
        }
        ScenarioError::Io { .. } => PyOSError::new_err(e.to_string()),
        ScenarioError::Format(_) | ScenarioError::Invalid(_) => PyValueError::new_err(e.to_string()),
    }
}

/// The exception for a modal analysis that cannot be made, its sentence after
/// `context` (the CLI's "scenario: " prefix) where one is given.
pub fn modes_error(e: ModesError, context: Option<&str>) -> PyErr {
    let message = match context {
        Some(c) => format!("{c}: {e}"),
        None => e.to_string(),
    };
    match e {
        ModesError::Plant(PlantError::UnknownVariable { .. }) | ModesError::UnknownState { .. } => {
            PyKeyError::new_err(message)
        }
        ModesError::Plant(PlantError::Integration(_) | PlantError::ModelPanicked { .. }) => {
            IntegrationError::new_err(message)
        }
        ModesError::Plant(_) | ModesError::NotAnEquilibrium { .. } | ModesError::DuplicateState { .. } => {
            PyValueError::new_err(message)
        }
    }
}

/// A `KeyError` naming the catalog's models, for a name that is none of them.
pub fn unknown_model(name: &str) -> PyErr {
    let known: Vec<&str> = attitude::models::CATALOG
        .iter()
        .chain(attitude::controllers::CATALOG)
        .map(|e| e.description.name)
        .collect();
    PyKeyError::new_err(format!("unknown model {name}; the models are {}", known.join(", ")))
}

/// `err` again, of the same type, its message after `context: `.
pub fn with_context(py: Python<'_>, err: PyErr, context: &str) -> PyErr {
    let message = format!("{context}: {}", err.value(py));
    PyErr::from_type(err.get_type(py), message)
}
