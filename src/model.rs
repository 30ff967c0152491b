//! What a model is: a description the adapters read, and a derivative function.
//!
//! A model file holds physics only. The FMU, the plant server and the command line
//! read [`ModelDescription`] to name and document variables and drive the model
//! through [`crate::simulator::Simulator`]; none of them knows any model by name.

use crate::scalar::Scalar;

/// One named scalar of a model: a parameter, an input, a state or an output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    /// ASCII `snake_case` name, the one importers rely on (MODELS.md).
    pub name: &'static str,
    /// Unit in FMI/Modelica notation (`rad/s`, `N.m`, `kg.m2`); `"1"` for dimensionless.
    pub unit: &'static str,
    /// One sentence saying what the variable is, with its frame.
    pub description: &'static str,
    /// Default value: start value of a parameter, input or state; 0 for an output.
    pub start: f64,
    /// Typical magnitude, used to scale the absolute integration tolerance of a state.
    pub nominal: f64,
    /// The variable is an angle that is unwrapped continuously from one evaluation to the next.
    pub unwrapped_angle: bool,
}

impl Variable {
    /// A variable with nominal magnitude 1 that is not an unwrapped angle.
    pub const fn new(name: &'static str, unit: &'static str, start: f64, description: &'static str) -> Self {
        Variable { name, unit, description, start, nominal: 1.0, unwrapped_angle: false }
    }

    /// The same variable, unwrapped continuously instead of wrapped into (-pi, pi].
    pub const fn unwrapped(mut self) -> Self {
        self.unwrapped_angle = true;
        self
    }

    /// The same variable with another nominal magnitude.
    pub const fn with_nominal(mut self, nominal: f64) -> Self {
        self.nominal = nominal;
        self
    }
}

/// The experiment a model runs with when nobody sets anything.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    /// Start time [s].
    pub start_time: f64,
    /// Stop time [s].
    pub stop_time: f64,
    /// Preferred communication step [s].
    pub step_size: f64,
    /// Relative integration tolerance.
    pub tolerance: f64,
}

/// Everything an adapter needs to know about a model, as static data.
#[derive(Debug, Clone, Copy)]
pub struct ModelDescription {
    /// Model name, a C identifier (it becomes the FMU's `modelIdentifier`).
    pub name: &'static str,
    /// One paragraph saying what the model is, with the chapter's equation numbers.
    pub description: &'static str,
    /// Parameters, fixed for a run.
    pub parameters: &'static [Variable],
    /// Inputs, held constant over each communication step.
    pub inputs: &'static [Variable],
    /// Continuous states; also outputs with an exact initial value.
    pub states: &'static [Variable],
    /// Calculated outputs (invariants, angles).
    pub outputs: &'static [Variable],
    /// The experiment that reproduces the model's default example.
    pub default_experiment: DefaultExperiment,
}

/// Which group of a model's variables a name belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VariableGroup {
    /// A parameter.
    Parameter,
    /// An input.
    Input,
    /// A state.
    State,
    /// A calculated output.
    Output,
}

impl ModelDescription {
    /// Finds a variable by name in every group, returning its group and index in it.
    pub fn find(&self, name: &str) -> Option<(VariableGroup, usize)> {
        let groups = [
            (VariableGroup::Parameter, self.parameters),
            (VariableGroup::Input, self.inputs),
            (VariableGroup::State, self.states),
            (VariableGroup::Output, self.outputs),
        ];
        groups
            .iter()
            .find_map(|(group, vars)| vars.iter().position(|v| v.name == name).map(|i| (*group, i)))
    }

    /// The variables of one group.
    pub fn group(&self, group: VariableGroup) -> &'static [Variable] {
        match group {
            VariableGroup::Parameter => self.parameters,
            VariableGroup::Input => self.inputs,
            VariableGroup::State => self.states,
            VariableGroup::Output => self.outputs,
        }
    }

    /// Default parameter values, in description order.
    pub fn default_parameters(&self) -> Vec<f64> {
        self.parameters.iter().map(|v| v.start).collect()
    }

    /// Default initial state, in description order.
    pub fn default_state(&self) -> Vec<f64> {
        self.states.iter().map(|v| v.start).collect()
    }

    /// Default inputs, in description order.
    pub fn default_inputs(&self) -> Vec<f64> {
        self.inputs.iter().map(|v| v.start).collect()
    }

    /// A 64-bit fingerprint of everything an importer depends on (names, units,
    /// starts, order), so that a changed interface gets a new FMI GUID.
    pub fn fingerprint(&self) -> u64 {
        // FNV-1a: stable across platforms and Rust versions, unlike `DefaultHasher`.
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        let mut feed = |bytes: &[u8]| {
            for b in bytes {
                hash ^= u64::from(*b);
                hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
            }
            hash ^= 0xff;
            hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
        };
        feed(self.name.as_bytes());
        for vars in [self.parameters, self.inputs, self.states, self.outputs] {
            feed(b"|");
            for v in vars {
                feed(v.name.as_bytes());
                feed(v.unit.as_bytes());
                feed(&v.start.to_bits().to_le_bytes());
                feed(&[u8::from(v.unwrapped_angle)]);
            }
        }
        hash
    }
}

/// A parameter set the model cannot run with.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ParameterError(pub String);

/// Physics of one model: data derived from the parameters, a derivative function and
/// an output function, all written over a generic scalar.
///
/// Slices are laid out in the order of the model's [`ModelDescription`]. Implementations
/// must not allocate in `derivatives` or `outputs`: they run on the stepping hot path.
pub trait Model: Send + Sync + 'static {
    /// Values computed once from the parameters (an inverse inertia tensor, say).
    type Data: Clone + Send + Sync + 'static;

    /// The state vector, `[f64; N]` with N the number of states in the description.
    type State: crate::integrator::StateArray;

    /// The static description of this model.
    fn description(&self) -> &'static ModelDescription;

    /// Checks the parameters and derives the model's data from them.
    fn data(&self, parameters: &[f64]) -> Result<Self::Data, ParameterError>;

    /// Writes dx/dt at time `t` [s] for state `x` and inputs `u` held constant.
    fn derivatives<S: Scalar>(&self, data: &Self::Data, t: S, x: &[S], u: &[S], dx: &mut [S]);

    /// Writes the calculated outputs (not the states) at time `t` [s].
    fn outputs<S: Scalar>(&self, data: &Self::Data, t: S, x: &[S], u: &[S], y: &mut [S]);

    /// Projects a state back onto its manifold (a quaternion onto unit norm) after
    /// integration. Returns whether the state changed.
    fn project(&self, _x: &mut [f64]) -> bool {
        false
    }

    /// Says why a state cannot be used as an initial condition, if it cannot.
    fn check_state(&self, _x: &[f64]) -> Result<(), String> {
        Ok(())
    }
}
