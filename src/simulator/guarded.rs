//! The calls into model code: each catches a panic of the model and turns it into a
//! [`PlantError::ModelPanicked`], so that no panic crosses an adapter (a panic across
//! the C ABI aborts the importer) and a failed call leaves the plant unchanged.

use std::panic::{AssertUnwindSafe, catch_unwind};

use super::PlantError;
use crate::integrator::{IntegrationError, StateArray};
use crate::model::{Model, ParameterSet};

/// The message of a caught panic's payload (`&str` or `String`), for error sentences.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_string()
    }
}

/// Runs one evaluation of the model at `time` [s], turning a panic into an error.
///
/// Inlined into every caller: the step's call, left out of line, cost a
/// RigidSpacecraft step 35 instructions (2%) of moving its result (callgrind).
#[inline(always)]
pub(super) fn guarded<T>(time: f64, f: impl FnOnce() -> T) -> Result<T, PlantError> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| PlantError::ModelPanicked {
        time,
        message: panic_message(payload.as_ref()),
    })
}

/// The model's data for `parameters`, its panic (at `time` [s]) an error.
pub(super) fn model_data<M: Model>(model: &M, parameters: &[f64], time: f64) -> Result<M::Data, PlantError> {
    Ok(guarded(time, || model.data(&M::Parameters::from_values(parameters)))??)
}

/// The model's verdict on state `x`, its panic (at `time` [s]) an error.
pub(super) fn model_check_state<M: Model>(model: &M, x: &[f64], time: f64) -> Result<(), PlantError> {
    Ok(guarded(time, || model.check_state(x))??)
}

/// Says why a point cannot be stepped from or read: the model refuses the state, or
/// a derivative or an output there is not finite (or panics). Allocates the outputs'
/// scratch, so it is for set-up, not for a step.
pub(super) fn check_point<M: Model>(
    model: &M,
    data: &M::Data,
    time: f64,
    x: &[f64],
    u: &[f64],
) -> Result<(), PlantError> {
    let d = model.description();
    model_check_state(model, x, time)?;
    let mut dx = M::State::zeros();
    guarded(time, || model.derivatives(data, time, x, u, dx.as_mut()))?;
    if let Some(i) = dx.as_ref().iter().position(|v| !v.is_finite()) {
        return Err(IntegrationError::NonFiniteRate {
            name: d.states[i].name,
            time,
        }
        .into());
    }
    let mut y = vec![0.0; d.outputs.len()];
    guarded(time, || model.outputs(data, time, x, u, &mut y))?;
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return Err(IntegrationError::NonFiniteOutput {
            name: d.outputs[i].name,
            time,
        }
        .into());
    }
    Ok(())
}
