//! A scenario checked against its model: what a run starts from, what it adds, how
//! long it runs and how it is drawn; and the overrides of the command line (`--set`,
//! `--stop-time` ...), each checked as the file's values are.

use super::error::ScenarioError;
use super::plot_panel::PlotPanel;
use crate::format::Short;
use crate::integrator::Method;
use crate::model::{ModelDescription, VariableGroup};
use crate::models::{self, CatalogEntry};

/// A breakpoint of the input schedule: from `time` on, input `index` is `value`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InputChange {
    /// Time of the edge \[s\].
    pub time: f64,
    /// Input index in the model's description.
    pub index: usize,
    /// New value, in the input's unit.
    pub value: f64,
}

/// A scenario checked against its model, ready to run.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Short name (`ex13_2`).
    pub name: String,
    /// One-line title.
    pub title: String,
    /// Longer description.
    pub description: String,
    /// The model.
    pub model: CatalogEntry,
    /// Parameter values by index, over the model defaults.
    pub parameters: Vec<f64>,
    /// The equilibrium (trim) state of `[initial]`, complete: where `attitude modes`
    /// linearises.
    pub equilibrium_state: Vec<f64>,
    /// The disturbance added to the equilibrium at t = 0, one entry per state.
    pub disturbance: Vec<f64>,
    /// Input schedule, sorted by time (stable for equal times): the forcing of a
    /// run, not part of the equilibrium.
    pub schedule: Vec<InputChange>,
    /// Inputs held at a value for the whole run and at the equilibrium (`set`).
    pub held_inputs: Vec<(usize, f64)>,
    /// Stop time \[s\]; the run starts at 0.
    pub stop_time: f64,
    /// Output interval \[s\].
    pub output_interval: f64,
    /// Integrator.
    pub method: Method,
    /// Figure panels.
    pub plot: Vec<PlotPanel>,
    /// The states `attitude modes` linearises when it is given none (all when empty):
    /// the others, such as a position that moves in steady flight, are held.
    pub mode_states: Vec<String>,
}

/// The catalog model called `name`, or a sentence naming the models there are.
pub(super) fn catalog_model(name: &str) -> Result<CatalogEntry, ScenarioError> {
    models::find(name).ok_or_else(|| {
        let known: Vec<_> = models::CATALOG.iter().map(|e| e.description.name).collect();
        ScenarioError::Invalid(format!("unknown model {name}; the models are {}", known.join(", ")))
    })
}

/// Refuses a time of the input schedule that is not finite and >= 0 [s].
pub(super) fn check_input_time(time: f64) -> Result<(), ScenarioError> {
    if time.is_finite() && time >= 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::Invalid(format!(
            "an input entry has at = {}, which is not a time >= 0",
            Short(time)
        )))
    }
}

/// The change of input `name` of `d` to `value` at `time` [s], the value checked
/// against the input.
pub(super) fn input_change(
    d: &ModelDescription,
    time: f64,
    name: &str,
    value: f64,
) -> Result<InputChange, ScenarioError> {
    match d.find(name) {
        Some((VariableGroup::Input, index)) => Ok(InputChange {
            time,
            index,
            value: checked(d, VariableGroup::Input, index, value)?,
        }),
        _ => Err(ScenarioError::Invalid(format!("{} has no input named {name}", d.name))),
    }
}

/// `value` checked against variable `index` of `group` of `d`: a sentence if it
/// cannot take it.
pub(super) fn checked(
    d: &ModelDescription,
    group: VariableGroup,
    index: usize,
    value: f64,
) -> Result<f64, ScenarioError> {
    let v = &d.group(group)[index];
    v.check_value(value)
        .map(|()| value)
        .map_err(|e| ScenarioError::Invalid(format!("the value {} for {} is {e}", Short(value), v.name)))
}

/// `value` if it is positive and finite, else a sentence naming `name`.
pub(super) fn positive(name: &str, value: f64) -> Result<f64, ScenarioError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ScenarioError::Invalid(format!(
            "{name} must be a positive finite number but is {}",
            Short(value)
        )))
    }
}

impl Scenario {
    /// A scenario built in code: the catalog model called `model` at its defaults,
    /// from t = 0 over its default experiment (to its stop time, a row every
    /// communication step, DP5(4) at its tolerance), undisturbed, with no input
    /// schedule and no figure. Change it with [`Scenario::set`],
    /// [`Scenario::schedule_input`], [`Scenario::set_stop_time`] and the fields.
    pub fn new(model: &str) -> Result<Self, ScenarioError> {
        let model = catalog_model(model)?;
        let d = model.description;
        let experiment = d.default_experiment;
        Ok(Scenario {
            name: d.name.to_string(),
            title: String::new(),
            description: String::new(),
            model,
            parameters: d.default_parameters(),
            equilibrium_state: d.default_state(),
            disturbance: vec![0.0; d.states.len()],
            schedule: Vec::new(),
            held_inputs: Vec::new(),
            stop_time: experiment.stop_time,
            output_interval: experiment.step_size,
            method: Method::Dopri5 {
                rtol: experiment.tolerance,
            },
            plot: Vec::new(),
            mode_states: Vec::new(),
        })
    }

    /// From `time` \[s\] on, input `name` takes `value` (until a later change of it):
    /// an entry of the schedule, as `[[inputs]]` writes it, kept in time order.
    pub fn schedule_input(&mut self, time: f64, name: &str, value: f64) -> Result<(), ScenarioError> {
        check_input_time(time)?;
        let change = input_change(self.model.description, time, name, value)?;
        self.schedule.push(change);
        // Stable: of two changes at one time, the later one wins, as in a file.
        self.schedule.sort_by(|a, b| a.time.total_cmp(&b.time));
        Ok(())
    }

    /// The state at t = 0: the equilibrium plus the disturbance.
    pub fn initial_state(&self) -> Vec<f64> {
        self.equilibrium_state
            .iter()
            .zip(&self.disturbance)
            .map(|(x, dx)| x + dx)
            .collect()
    }

    /// Overrides a parameter, an equilibrium state (the disturbance is still added)
    /// or (for the whole run) an input by name; the value must be one the variable
    /// can take (an integer for an Integer, 0 or 1 for a Boolean).
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ScenarioError> {
        let d = self.model.description;
        match d.find(name) {
            Some((VariableGroup::Parameter, i)) => self.parameters[i] = checked(d, VariableGroup::Parameter, i, value)?,
            Some((VariableGroup::State, i)) => self.equilibrium_state[i] = checked(d, VariableGroup::State, i, value)?,
            Some((VariableGroup::Input, index)) => {
                let value = checked(d, VariableGroup::Input, index, value)?;
                self.schedule.retain(|c| c.index != index);
                self.held_inputs.retain(|(i, _)| *i != index);
                self.held_inputs.push((index, value));
            }
            Some((VariableGroup::Output, _)) => {
                return Err(ScenarioError::Invalid(format!(
                    "{name} is an output of {} and cannot be set",
                    d.name
                )));
            }
            None => {
                return Err(ScenarioError::Invalid(format!(
                    "{} has no variable named {name}",
                    d.name
                )));
            }
        }
        Ok(())
    }

    /// Sets the relative tolerance (switching to DP5(4)).
    pub fn set_tolerance(&mut self, rtol: f64) -> Result<(), ScenarioError> {
        self.method = Method::Dopri5 {
            rtol: positive("tolerance", rtol)?,
        };
        Ok(())
    }

    /// Sets the stop time \[s\].
    pub fn set_stop_time(&mut self, t: f64) -> Result<(), ScenarioError> {
        self.stop_time = positive("stop time", t)?;
        Ok(())
    }

    /// Sets the output interval \[s\].
    pub fn set_output_interval(&mut self, dt: f64) -> Result<(), ScenarioError> {
        self.output_interval = positive("output interval", dt)?;
        Ok(())
    }
}
