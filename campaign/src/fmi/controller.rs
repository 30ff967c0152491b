//! A co-simulation FMU as the controller of a closed loop.

use std::sync::Arc;

use attitude::closed_loop::{ControllerError, SampledController};

use super::description::ValueType;
use super::{FmuError, FmuInstance, FmuUnit};

/// A controller FMU: its Real inputs read the plant, its Real outputs (other than
/// its states) drive it. Both standards forbid a Get right after a Set in the step
/// state, so at a communication point t its inputs are set, `fmi2DoStep` /
/// `fmi3DoStep` advances it over the step to t + h with them held, and the outputs it
/// then gives drive the plant over that step (co-simulation's sample and hold: a
/// memoryless law gives exactly its value for the inputs at t). The last sample, at
/// the stop time, steps it one step past the stop time, which it is initialised for.
pub struct FmuController {
    // Declared before `unit`, so the instance is freed before its library unloads.
    instance: FmuInstance,
    unit: Arc<FmuUnit>,
    inputs: Vec<u32>,
    outputs: Vec<u32>,
    /// The communication step \[s\]: each sample advances the FMU by it.
    step: f64,
}

impl FmuController {
    /// A new instance of `unit` with `parameters` set by name (each must be a
    /// variable of the FMU), initialised for a run over `(start, stop)` \[s\] sampled
    /// every `step` \[s\].
    pub fn new(
        unit: Arc<FmuUnit>,
        parameters: &[(String, f64)],
        (start, stop): (f64, f64),
        step: f64,
    ) -> Result<Self, FmuError> {
        let d = &unit.description;
        let mut instance = unit.instantiate("controller")?;
        for (name, value) in parameters {
            let v = d
                .variable(name)
                .ok_or_else(|| FmuError::Description(format!("{} has no variable named {name}", d.model_name)))?;
            instance
                .set(v.ty, &[v.value_reference], &[*value])
                .map_err(|e| FmuError::Call(format!("setting {name}: {e}")))?;
        }
        instance.initialise(start, stop + step)?;
        let of = |causality: &str| {
            d.variables
                .iter()
                .filter(|v| v.causality == causality && v.ty == ValueType::Real && !v.state)
                .map(|v| v.value_reference)
                .collect::<Vec<_>>()
        };
        Ok(FmuController {
            inputs: of("input"),
            outputs: of("output"),
            instance,
            unit,
            step,
        })
    }

    fn names(&self, vrs: &[u32]) -> Vec<String> {
        let d = &self.unit.description;
        vrs.iter()
            .filter_map(|vr| {
                d.variables
                    .iter()
                    .find(|v| v.value_reference == *vr && v.ty == ValueType::Real)
            })
            .map(|v| v.name.clone())
            .collect()
    }

    fn refused(&self, e: FmuError) -> ControllerError {
        let what = match e {
            FmuError::Call(why) => format!("failed in its FMU: {why}"),
            other => format!("failed: {other}"),
        };
        ControllerError {
            controller: self.unit.description.model_name.clone(),
            what,
        }
    }
}

impl SampledController for FmuController {
    fn name(&self) -> &str {
        &self.unit.description.model_name
    }

    fn input_names(&self) -> Vec<String> {
        self.names(&self.inputs)
    }

    fn output_names(&self) -> Vec<String> {
        self.names(&self.outputs)
    }

    fn sample(&mut self, time: f64, inputs: &[f64], outputs: &mut [f64]) -> Result<(), ControllerError> {
        let result = self
            .instance
            .set(ValueType::Real, &self.inputs, inputs)
            .and_then(|()| self.instance.do_step(time, self.step))
            .and_then(|()| self.instance.get_real(&self.outputs, outputs));
        result.map_err(|e| self.refused(e))
    }

    fn advance(&mut self, _time: f64, _h: f64) -> Result<(), ControllerError> {
        // The sample at the step's start advanced the FMU over it.
        Ok(())
    }

    fn value(&mut self, name: &str) -> Option<f64> {
        let v = self.unit.description.variable(name)?;
        if v.ty != ValueType::Real {
            return None;
        }
        let mut value = [0.0];
        self.instance.get_real(&[v.value_reference], &mut value).ok()?;
        Some(value[0])
    }
}
