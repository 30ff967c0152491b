//! The closed-loop stepper: sample the plant, command it, advance both.

use super::{ControllerError, SampledController, Wiring, WiringError};
use crate::integrator::IntegrationError;
use crate::simulator::{Plant, PlantError};

/// Why a closed loop could not take a step.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LoopError {
    /// The plant refused the controller's command or could not take the step.
    #[error("{0}")]
    Plant(#[from] PlantError),
    /// The controller refused the plant's values or could not take the step.
    #[error("{0}")]
    Controller(#[from] ControllerError),
}

/// A plant and a controller closing the loop by names, sampled and held at each
/// communication step (see [`crate::closed_loop`]).
pub struct ClosedLoop {
    plant: Box<dyn Plant>,
    controller: Box<dyn SampledController>,
    wiring: Wiring,
    evaluate_outputs: bool,
    /// The plant's states, then its calculated outputs, at the last sample.
    measured: Vec<f64>,
    controller_inputs: Vec<f64>,
    controller_outputs: Vec<f64>,
}

impl ClosedLoop {
    /// The loop of `plant` and `controller`, wired by names ([`Wiring::by_name`]).
    pub fn new(plant: Box<dyn Plant>, controller: Box<dyn SampledController>) -> Result<ClosedLoop, WiringError> {
        let d = plant.description();
        let wiring = Wiring::by_name(
            d,
            controller.name(),
            &controller.input_names(),
            &controller.output_names(),
        )?;
        Ok(ClosedLoop {
            measured: vec![0.0; d.states.len() + d.outputs.len()],
            controller_inputs: vec![0.0; wiring.reads.len()],
            controller_outputs: vec![0.0; wiring.drives.len()],
            evaluate_outputs: wiring.reads_outputs,
            plant,
            controller,
            wiring,
        })
    }

    /// Also evaluates the plant's calculated outputs at every sample, for a caller
    /// that reads them from [`ClosedLoop::measured`] (they cost more than the step
    /// of some models, so by default only a controller that reads one pays for them).
    pub fn evaluate_outputs(&mut self) {
        self.evaluate_outputs = true;
    }

    /// The plant.
    pub fn plant(&self) -> &dyn Plant {
        self.plant.as_ref()
    }

    /// The plant, to set an input the controller does not drive (a scheduled
    /// disturbance torque, say) between steps.
    pub fn plant_mut(&mut self) -> &mut dyn Plant {
        self.plant.as_mut()
    }

    /// The controller.
    pub fn controller(&self) -> &dyn SampledController {
        self.controller.as_ref()
    }

    /// The controller, to read back what it runs with.
    pub fn controller_mut(&mut self) -> &mut dyn SampledController {
        self.controller.as_mut()
    }

    /// The wiring by names.
    pub fn wiring(&self) -> &Wiring {
        &self.wiring
    }

    /// The plant's states and then its calculated outputs at the last sample (the
    /// outputs only where they are evaluated: see [`ClosedLoop::evaluate_outputs`]).
    pub fn measured(&self) -> &[f64] {
        &self.measured
    }

    /// The controller's outputs at the last command.
    pub fn commands(&self) -> &[f64] {
        &self.controller_outputs
    }

    /// Samples the plant at its current time into [`ClosedLoop::measured`]. Where
    /// the outputs are evaluated, one that is not finite is refused: the engine
    /// checks the outputs only at the first step after a value was set from outside,
    /// so an output that overflows while the state stays finite is caught here, as
    /// the scenario runner catches it at each row.
    pub fn sample(&mut self) -> Result<(), LoopError> {
        let d = self.plant.description();
        let n = d.states.len();
        if !self.evaluate_outputs {
            self.measured[..n].copy_from_slice(self.plant.state());
            return Ok(());
        }
        self.plant.all_outputs(&mut self.measured);
        match self.measured[n..].iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => Err(PlantError::from(IntegrationError::NonFiniteOutput {
                name: d.outputs[i].name,
                time: self.plant.time(),
            })
            .into()),
        }
    }

    /// Samples the plant and sets the controller's outputs for those values on the
    /// plant inputs they drive: what happens at each communication point before the
    /// step. Allocates nothing.
    pub fn command(&mut self) -> Result<(), LoopError> {
        self.sample()?;
        for (u, &i) in self.controller_inputs.iter_mut().zip(&self.wiring.reads) {
            *u = self.measured[i];
        }
        let time = self.plant.time();
        self.controller
            .sample(time, &self.controller_inputs, &mut self.controller_outputs)?;
        for (y, &i) in self.controller_outputs.iter().zip(&self.wiring.drives) {
            self.plant.set_input(i, *y)?;
        }
        Ok(())
    }

    /// Advances the plant by `h` \[s\] with its inputs held, then the controller over
    /// the same step.
    pub fn advance(&mut self, h: f64) -> Result<(), LoopError> {
        self.advance_to(self.plant.time() + h)
    }

    /// Advances the plant to `t_end` \[s\] with its inputs held, then the controller
    /// over the same step (a caller that keeps its communication points as k h,
    /// multiplied rather than summed, steps to each with this).
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), LoopError> {
        let time = self.plant.time();
        self.plant.advance_to(t_end)?;
        self.controller.advance(time, t_end - time)?;
        Ok(())
    }

    /// One communication step: [`ClosedLoop::command`], then [`ClosedLoop::advance`].
    pub fn step(&mut self, h: f64) -> Result<(), LoopError> {
        self.command()?;
        self.advance(h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closed_loop::CatalogLaw;
    use crate::controllers;

    /// Every designed pair: the loop's commands are the law's outputs for the plant's
    /// values by name, computed by hand, at every step.
    #[test]
    fn the_loop_commands_what_the_law_gives_for_the_plants_values() {
        for (name, plants) in controllers::DESIGNED_FOR {
            for model in *plants {
                let entry = crate::models::find(model).unwrap();
                let plant = (entry.create)().unwrap();
                let parameters = plant.parameters().to_vec();
                let law = CatalogLaw::for_plant(name, entry.description, &parameters, &[]).unwrap();
                let mut by_hand = CatalogLaw::for_plant(name, entry.description, &parameters, &[]).unwrap();
                let mut lp = ClosedLoop::new(plant, Box::new(law)).unwrap();
                lp.evaluate_outputs();
                let h = entry.description.default_experiment.step_size;
                for _ in 0..20 {
                    lp.command().unwrap();
                    let d = entry.description;
                    let measured: Vec<_> = d.states.iter().chain(d.outputs).map(|v| v.name).collect();
                    let u: Vec<f64> = by_hand
                        .input_names()
                        .iter()
                        .map(|n| lp.measured()[measured.iter().position(|m| m == n).unwrap()])
                        .collect();
                    let mut y = vec![0.0; lp.commands().len()];
                    by_hand.sample(lp.plant().time(), &u, &mut y).unwrap();
                    for (name, y) in by_hand.output_names().iter().zip(&y) {
                        let i = d.inputs.iter().position(|v| v.name == name).unwrap();
                        assert_eq!(lp.plant().inputs()[i].to_bits(), y.to_bits(), "{model}.{name}");
                    }
                    by_hand.advance(lp.plant().time(), h).unwrap();
                    lp.advance(h).unwrap();
                }
            }
        }
    }
}
