//! What every calculated value of a model depends on: for each state derivative and
//! each calculated output, the parameters, inputs, states and the time it reads,
//! derived from the model itself (no model is described by hand), so both
//! standards' `<ModelStructure>` declare exact `dependencies` and a new model gets
//! them for free.
//!
//! The model is evaluated at random admissible points ([`Points`]): parameter sets
//! (the defaults, then sets with every parameter moved as far as the model accepts,
//! so a coefficient that is zero by default, or a unit axis along x, does not hide
//! what it couples; Integers and Booleans through all their values, so every number
//! of wheels is seen) and, for each, points of time, state and inputs spread over
//! four orders of magnitude about the defaults (so regimes such as a wheel at its
//! speed limit are visited). An unknown depends on a known when, at some point, the
//! exact dual-number Jacobian ([`attitude::Linearize`]) has an entry for the pair
//! above rounding, or moving that known alone changes the unknown by more than
//! rounding: the only witness for a parameter, the time, an Integer or Boolean
//! output, or a dependency without a derivative (a comparison). "Above rounding"
//! keeps out what cancels mathematically but not in the last bits (the orbit radius
//! that the gravity-gradient torque divides out, a damper torque that acts on the
//! platform and the rotor alike): a Jacobian term is compared with the largest term
//! of its row, a change with the value and the values of the same unit. Both
//! witnesses are proofs, so nothing is declared that is not there; what a sample
//! could miss is kept out of reach by the number and the spread of the points, and
//! the conformance test (`tests/dependencies.rs`) derives every model again from
//! other seeds and checks the Jacobian at fresh points against the declarations.
//!
//! The points are random but the same on every machine and in every run (a fixed
//! seed per model, a generator of our own), so one build's descriptions are
//! identical everywhere. Deriving the whole catalog takes a few tenths of a second,
//! once per process ([`of_model`] keeps the result).

mod points;
mod witness;

use std::sync::OnceLock;

use attitude::ModelDescription;
use attitude::models::CatalogEntry;

pub use points::{Draw, Points, scale};
pub use witness::{JacobianRow, jacobian_rows};

use crate::catalog;
use crate::variables::Slot;
use witness::Witness;

/// The seed of the derivation the descriptions declare.
pub const SEED: u64 = 0x6465_7065_6e64_7321; // "depends!"

/// The knowns each calculated value of one model reads.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Dependencies {
    /// Per state: the knowns its derivative reads.
    pub derivatives: Vec<Vec<Slot>>,
    /// Per calculated output: the knowns it reads.
    pub outputs: Vec<Vec<Slot>>,
}

impl Dependencies {
    /// The knowns `unknown` (a state derivative, a calculated output or a state) reads,
    /// in value-reference order: parameters, inputs, states, then the time. A state
    /// read as an output reads nothing (it is itself a known).
    pub fn of(&self, unknown: Slot) -> &[Slot] {
        match unknown {
            Slot::Derivative(i) => &self.derivatives[i],
            Slot::Output(i) => &self.outputs[i],
            _ => &[],
        }
    }

    pub(crate) fn mark(&mut self, unknown: Slot, known: Slot) {
        let list = match unknown {
            Slot::Derivative(i) => &mut self.derivatives[i],
            Slot::Output(i) => &mut self.outputs[i],
            _ => unreachable!("only derivatives and outputs are unknowns"),
        };
        if !list.contains(&known) {
            list.push(known);
        }
    }

    fn sort(&mut self) {
        for list in self.derivatives.iter_mut().chain(&mut self.outputs) {
            list.sort_by_key(|s| known_order(*s));
        }
    }
}

/// Knowns in value-reference order (the group order, then the index).
fn known_order(s: Slot) -> (u8, usize) {
    match s {
        Slot::Parameter(i) => (0, i),
        Slot::Input(i) => (1, i),
        Slot::State(i) => (2, i),
        Slot::Time => (3, 0),
        Slot::Output(i) => (4, i),
        Slot::Derivative(i) => (5, i),
    }
}

/// The dependencies of a catalog model, derived once per process with [`SEED`].
///
/// # Panics
/// If `description` is not a model of the catalog this binary serves.
pub fn of_model(description: &'static ModelDescription) -> &'static Dependencies {
    static DERIVED: OnceLock<Vec<OnceLock<Dependencies>>> = OnceLock::new();
    let slots = DERIVED.get_or_init(|| (0..catalog::count()).map(|_| OnceLock::new()).collect());
    let (index, entry) = catalog::entries()
        .enumerate()
        .find(|(_, e)| e.description.name == description.name)
        .unwrap_or_else(|| panic!("{} is not a model of the catalog", description.name));
    slots[index].get_or_init(|| derive(entry, SEED))
}

/// Derives the dependencies of `entry` from random admissible points drawn with `seed`.
///
/// # Panics
/// If the model cannot be created at its defaults, or no admissible point is found.
pub fn derive(entry: &'static CatalogEntry, seed: u64) -> Dependencies {
    let d = entry.description;
    let mut found = Dependencies {
        derivatives: vec![Vec::new(); d.states.len()],
        outputs: vec![Vec::new(); d.outputs.len()],
    };
    let mut points = Points::new(entry, seed);
    while points.advance() {
        let (plant, draw) = points.plant_and_draw();
        Witness::new(plant, d).record(draw, &mut found);
    }
    found.sort();
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_read_as_outputs_depend_on_nothing_and_lists_are_in_value_reference_order() {
        for e in catalog::entries() {
            let deps = of_model(e.description);
            for i in 0..e.description.states.len() {
                assert!(deps.of(Slot::State(i)).is_empty());
            }
            for list in deps.derivatives.iter().chain(&deps.outputs) {
                let keys: Vec<_> = list.iter().map(|s| known_order(*s)).collect();
                let mut sorted = keys.clone();
                sorted.sort();
                sorted.dedup();
                assert_eq!(keys, sorted, "{}", e.description.name);
            }
        }
    }
}
