//! A plant's snapshot: everything that determines its future, as plain data, and
//! the checks a snapshot passes before it is restored, so that a corrupted saved
//! state is refused with a clear error and the plant stays as it was.

use super::checks::{check_finite, check_length, check_method, check_value};
use super::engine::Simulator;
use super::guarded::{check_point, model_data};
use super::{Plant, PlantError};
use crate::format::Short;
use crate::integrator::{Dopri5Memory, MemoryError, Method};
use crate::model::{Model, ModelDescription};

/// The largest magnitude a saved unwrapped angle may have [rad]: 2^50, where the
/// spacing of f64 values is 0.25 rad.
const MAX_UNWRAPPED_ANGLE: f64 = 1_125_899_906_842_624.0;

/// Everything that determines a plant's future, as plain data (for FMU states and
/// the plant server's save and restore). Values are in their variables' units.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PlantSnapshot {
    /// Model name, checked on restore.
    pub model: String,
    /// Time \[s\].
    pub time: f64,
    /// State, in description order.
    pub state: Vec<f64>,
    /// Inputs, in description order.
    pub inputs: Vec<f64>,
    /// Parameters, in description order.
    pub parameters: Vec<f64>,
    /// Integrator and its settings.
    pub method: Method,
    /// DP5(4) controller memory.
    pub dopri5: Dopri5Memory,
    /// Every calculated output as last read, angles unwrapped \[rad\] (None before the
    /// first read): the reference the next read unwraps from.
    pub angle_reference: Option<Vec<f64>>,
}

/// Why a snapshot cannot be restored into a plant, beyond a value that is not
/// finite or not one its variable can take (those are [`PlantError::NonFiniteValue`]
/// and [`PlantError::InvalidValue`], naming the variable).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SnapshotError {
    /// The snapshot is of another model.
    #[error("the snapshot is of model {snapshot} but this plant is {plant}")]
    WrongModel {
        /// The snapshot's model.
        snapshot: String,
        /// The plant's model.
        plant: &'static str,
    },
    /// A saved unwrapped angle larger than any read from one half turn to the next
    /// reaches (2^50 rad, where the spacing of f64 values is a quarter radian).
    #[error("the saved value {} rad of {name} is beyond what an unwrapped angle can reach", Short(*value))]
    AngleBeyondReach {
        /// The output.
        name: &'static str,
        /// Its saved value \[rad\].
        value: f64,
    },
    /// The saved next step size is negative or not finite \[s\].
    #[error("the snapshot's next step size {} s is not a finite number >= 0", Short(*.0))]
    NextStep(f64),
    /// The integrator's saved memory is not one an advance can leave.
    #[error("{0}")]
    Integrator(MemoryError),
}

/// Every number of a snapshot is finite and the step-size memory is one DP5(4) can
/// continue from; the error names the first field that is not.
fn check_snapshot_values(d: &ModelDescription, s: &PlantSnapshot) -> Result<(), PlantError> {
    check_finite("the snapshot's time", s.time)?;
    let groups = [
        (d.states, &s.state),
        (d.inputs, &s.inputs),
        (d.parameters, &s.parameters),
    ];
    for (vars, values) in groups {
        for (v, x) in vars.iter().zip(values.iter()) {
            check_finite(v.name, *x)?;
        }
    }
    if let Some(reference) = &s.angle_reference {
        for (v, x) in d.outputs.iter().zip(reference) {
            check_finite(&format!("the angle reference of {}", v.name), *x)?;
            // Beyond 2^50 rad an f64 cannot tell a quarter turn from the next, so no
            // angle unwrapped from one read to the next gets there.
            if v.unwrapped_angle && x.abs() > MAX_UNWRAPPED_ANGLE {
                return Err(SnapshotError::AngleBeyondReach {
                    name: v.name,
                    value: *x,
                }
                .into());
            }
        }
    }
    let m = s.dopri5;
    if !(m.next_step.is_finite() && m.next_step >= 0.0) {
        return Err(SnapshotError::NextStep(m.next_step).into());
    }
    check_finite("the snapshot's step-size controller memory", m.ln_previous_error)?;
    Ok(())
}

impl<M: Model> Simulator<M> {
    /// Everything that determines the future of this plant ([`Plant::snapshot`]).
    pub(super) fn take_snapshot(&self) -> PlantSnapshot {
        PlantSnapshot {
            model: self.model.description().name.to_string(),
            time: self.time,
            state: self.state.as_ref().to_vec(),
            inputs: self.inputs.clone(),
            parameters: self.parameters.clone(),
            method: self.method,
            // A paused advance has moved the controller's memory on; the snapshot is of
            // the point it started from.
            dopri5: self.paused.as_ref().map_or_else(|| self.memory(), |p| p.memory_before),
            angle_reference: self.fresh.has_angle_reference().then(|| self.angle_reference.clone()),
        }
    }

    /// Restores `s` after checking every field of it ([`Plant::restore`]).
    pub(super) fn restore_snapshot(&mut self, s: &PlantSnapshot) -> Result<(), PlantError> {
        let d = self.model.description();
        if s.model != d.name {
            return Err(SnapshotError::WrongModel {
                snapshot: s.model.clone(),
                plant: d.name,
            }
            .into());
        }
        check_length("states", d.states.len(), s.state.len())?;
        check_length("inputs", d.inputs.len(), s.inputs.len())?;
        check_length("parameters", d.parameters.len(), s.parameters.len())?;
        check_length(
            "outputs",
            d.outputs.len(),
            s.angle_reference.as_ref().map_or(d.outputs.len(), Vec::len),
        )?;
        check_snapshot_values(d, s)?;
        for (v, p) in d
            .parameters
            .iter()
            .zip(&s.parameters)
            .chain(d.inputs.iter().zip(&s.inputs))
        {
            check_value(v, *p)?;
        }
        check_method(s.method)?;
        s.dopri5.check().map_err(SnapshotError::Integrator)?;
        let data = model_data(&self.model, &s.parameters, s.time)?;
        // A snapshot that passes every check above can still describe a point the
        // plant could never have reached (outputs that overflow); refuse it now
        // rather than at the next step.
        check_point(&self.model, &data, s.time, &s.state, &s.inputs)?;
        self.data = data;
        self.parameters.copy_from_slice(&s.parameters);
        self.set_method(s.method)?;
        self.set_memory(s.dopri5);
        self.time = s.time;
        self.state.as_mut().copy_from_slice(&s.state);
        self.inputs.copy_from_slice(&s.inputs);
        if let Some(r) = &s.angle_reference {
            self.angle_reference.copy_from_slice(r);
        }
        self.fresh.restored(s.angle_reference.is_some());
        Ok(())
    }
}
