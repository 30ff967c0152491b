//! What a plant runs with, read back by name.

use crate::model::VariableGroup;
use crate::simulator::Plant;

/// The value the plant holds for the parameter, input or state called `name`: for a
/// parameter the value in effect once [`Plant::apply_parameters`] (or a step) has
/// accepted it. `None` for a calculated output or a name the model does not have.
///
/// What a dispersion meant to set and what the plant runs with can differ (a value
/// set on the wrong object, or overwritten later by an initial state or by a
/// controller driving the same input); reading it back from the plant says which.
pub fn read_back(plant: &dyn Plant, name: &str) -> Option<f64> {
    match plant.description().find(name)? {
        (VariableGroup::Parameter, i) => Some(plant.parameters()[i]),
        (VariableGroup::Input, i) => Some(plant.inputs()[i]),
        (VariableGroup::State, i) => Some(plant.state()[i]),
        (VariableGroup::Output, _) => None,
    }
}
