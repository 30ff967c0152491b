//! The client's view of plants: their layout of variables by name, their latest
//! outputs, what they are created with, and what a save or a Describe returns.

use crate::client_error::TransportError;
use crate::payload::{ControlResponse, MAX_INPUTS, MAX_OUTPUTS, decode_name};

/// The variables of a plant's model by name, in the one group order of the catalog
/// (parameters, inputs, states, outputs), as the create reply carried them.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantLayout {
    names: Vec<String>,
    types: Vec<u8>,
    counts: [usize; 4],
}

impl PlantLayout {
    /// Every variable name: parameters, inputs, states, outputs.
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// Every variable's type code in layout order ([`crate::payload::VARIABLE_REAL`],
    /// `VARIABLE_INTEGER`, `VARIABLE_BOOLEAN`): every value travels as f64, an
    /// Integer holding an integral value and a Boolean 0 or 1.
    pub fn types(&self) -> &[u8] {
        &self.types
    }
    /// Number of parameters.
    pub fn n_parameters(&self) -> usize {
        self.counts[0]
    }
    /// Number of inputs (a step takes this many).
    pub fn n_inputs(&self) -> usize {
        self.counts[1]
    }
    /// Number of states (the first outputs of a step).
    pub fn n_states(&self) -> usize {
        self.counts[2]
    }
    /// Number of calculated outputs (after the states).
    pub fn n_calculated_outputs(&self) -> usize {
        self.counts[3]
    }
    /// Number of values a step returns: states, then calculated outputs.
    pub fn n_outputs(&self) -> usize {
        self.counts[2] + self.counts[3]
    }
    fn group(&self, g: usize) -> &[String] {
        let start: usize = self.counts[..g].iter().sum();
        &self.names[start..start + self.counts[g]]
    }
    /// The index of parameter `name` among the parameters.
    pub fn parameter_index(&self, name: &str) -> Option<usize> {
        self.group(0).iter().position(|n| n == name)
    }
    /// The index of input `name` in a step's inputs.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.group(1).iter().position(|n| n == name)
    }
    /// The index of state or output `name` in a step's outputs.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.group(2)
            .iter()
            .position(|n| n == name)
            .or_else(|| self.group(3).iter().position(|n| n == name).map(|i| self.counts[2] + i))
    }
    /// The names of a step's outputs: states, then calculated outputs.
    pub fn output_names(&self) -> &[String] {
        let start = self.counts[0] + self.counts[1];
        &self.names[start..start + self.n_outputs()]
    }
    /// The names of a step's inputs.
    pub fn input_names(&self) -> &[String] {
        self.group(1)
    }
}

/// One plant on the server, with its latest outputs.
#[derive(Debug, Clone)]
pub struct PlantHandle {
    handle: u64,
    model: String,
    layout: PlantLayout,
    start_values: Vec<f64>,
    time_s: f64,
    outputs: [f64; MAX_OUTPUTS],
    work_budget_steps: u32,
}

impl PlantHandle {
    /// The server's handle of this plant (unguessable; it is the capability to drive it).
    pub fn handle(&self) -> u64 {
        self.handle
    }
    /// The model name.
    pub fn model(&self) -> &str {
        &self.model
    }
    /// The variables by name.
    pub fn layout(&self) -> &PlantLayout {
        &self.layout
    }
    /// Every variable's value when the plant was created (or last reset), in layout
    /// order; for a handle of [`crate::Client::attach`], the model's start values.
    pub fn start_values(&self) -> &[f64] {
        &self.start_values
    }
    /// The most internal integrator steps one step request may take on its server,
    /// as the create (or reset) reply said: a longer step is refused unstepped.
    pub fn work_budget_steps(&self) -> u32 {
        self.work_budget_steps
    }
    /// Plant time of the latest outputs \[s\]: the time the next step starts from.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    /// The latest outputs: states, then calculated outputs, in their units.
    pub fn outputs(&self) -> &[f64] {
        &self.outputs[..self.layout.n_outputs()]
    }
    /// The latest value of state or output `name`.
    pub fn output(&self, name: &str) -> Option<f64> {
        self.layout.output_index(name).map(|i| self.outputs[i])
    }

    /// A plant another client created, with the layout Describe gave (see
    /// [`crate::Client::attach`]); its time and outputs are set by the GetOutputs after.
    pub(crate) fn attached(
        handle: u64,
        model: &str,
        names: Vec<String>,
        types: Vec<u8>,
        counts: [usize; 4],
        start_values: Vec<f64>,
    ) -> Result<PlantHandle, TransportError> {
        if counts[1] > MAX_INPUTS || counts[2] + counts[3] > MAX_OUTPUTS {
            return Err(TransportError::Malformed);
        }
        Ok(PlantHandle {
            handle,
            model: model.to_string(),
            layout: PlantLayout { names, types, counts },
            start_values,
            time_s: 0.0,
            outputs: [0.0; MAX_OUTPUTS],
            work_budget_steps: 0,
        })
    }

    /// Takes the work budget a reply states.
    pub(crate) fn set_work_budget_steps(&mut self, steps: u32) {
        self.work_budget_steps = steps;
    }

    /// Takes the outputs and time a reply carries; refuses a count that is not the
    /// layout's (the plant then stays as it was).
    pub(crate) fn set_outputs(&mut self, time_s: f64, outputs: &[f64]) -> Result<(), TransportError> {
        let n = self.layout.n_outputs();
        if outputs.len() != n {
            return Err(TransportError::Malformed);
        }
        self.outputs[..n].copy_from_slice(outputs);
        self.time_s = time_s;
        Ok(())
    }
}

/// What a plant is created with.
#[derive(Debug, Clone, Default)]
pub struct PlantSpec<'a> {
    /// Catalog name of the model.
    pub model: &'a str,
    /// Parameters, initial states and initial inputs by name, applied in order.
    pub overrides: Vec<(&'a str, f64)>,
    /// A full initial state in description order, applied after the overrides.
    pub initial_state: Option<&'a [f64]>,
    /// Relative integration tolerance; `None` keeps the model's default.
    pub rtol: Option<f64>,
}

impl<'a> PlantSpec<'a> {
    /// A plant of `model` at its defaults.
    pub fn model(model: &'a str) -> Self {
        PlantSpec {
            model,
            ..PlantSpec::default()
        }
    }
    /// The same with `name` set to `value`.
    pub fn with(mut self, name: &'a str, value: f64) -> Self {
        self.overrides.push((name, value));
        self
    }
}

/// A saved plant state: opaque words to keep and send back ([`crate::snapshot`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// The model it was saved from.
    pub model: String,
    /// Plant time when saved \[s\].
    pub time_s: f64,
    /// The words.
    pub words: Vec<f64>,
}

/// What a Describe request told about one variable.
#[derive(Debug, Clone, PartialEq)]
pub struct VariableInfo {
    /// Name.
    pub name: String,
    /// Unit.
    pub unit: String,
    /// `parameter`, `input`, `state` or `output`.
    pub group: String,
    /// `Real`, `Integer` or `Boolean`.
    pub ty: String,
    /// Smallest admissible value (-inf when unbounded).
    pub min: f64,
    /// Largest admissible value (+inf when unbounded).
    pub max: f64,
    /// One sentence (cut if `truncated`).
    pub description: String,
    /// Start value.
    pub start: f64,
    /// The description was cut to fit the message.
    pub truncated: bool,
}

impl PlantHandle {
    /// The plant a Create (or Reset) reply of `model` describes.
    pub(crate) fn from_layout_reply(resp: &ControlResponse, model: &str) -> Result<PlantHandle, TransportError> {
        let counts = [resp.n_parameters, resp.n_inputs, resp.n_states, resp.n_outputs].map(|n| n as usize);
        let n = resp.n_variables();
        if n != resp.n_values as usize
            || n > resp.names.len()
            || counts[1] > MAX_INPUTS
            || counts[2] + counts[3] > MAX_OUTPUTS
        {
            return Err(TransportError::Malformed);
        }
        let names = resp.names[..n]
            .iter()
            .map(|b| decode_name(b).map(str::to_string))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|_| TransportError::Malformed)?;
        let layout = PlantLayout {
            names,
            types: resp.types[..n].to_vec(),
            counts,
        };
        let mut outputs = [0.0; MAX_OUTPUTS];
        let first_output = counts[0] + counts[1];
        outputs[..layout.n_outputs()].copy_from_slice(&resp.values[first_output..first_output + layout.n_outputs()]);
        Ok(PlantHandle {
            handle: resp.handle,
            model: model.to_string(),
            layout,
            start_values: resp.values().to_vec(),
            time_s: resp.t_s,
            outputs,
            work_budget_steps: resp.work_budget_steps,
        })
    }
}
