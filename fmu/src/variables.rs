//! The value-reference layout every FMU of the catalog shares: the model's variables
//! in the one group order of the core ([`VariableGroup::ORDER`]: parameters, inputs,
//! states, calculated outputs), numbered from 0 without gaps, so a value reference is
//! the variable's index over all groups, the same index the plant server and the
//! reference pages use.
//!
//! The ScalarVariables of the XML are written in the same order, so the XML index
//! (1-based) of value reference `vr` is `vr + 1`. The XML generator and the
//! instance both read this module, so they cannot disagree.

use attitude::model::{ModelDescription, Placed, Variable, VariableGroup, VariableType};

use crate::legality::SetKind;

/// Which group a value reference falls in, and its index in that group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// A parameter (`variability="fixed"`).
    Parameter(usize),
    /// An input.
    Input(usize),
    /// A state (an output with `initial="exact"`).
    State(usize),
    /// A calculated output.
    Output(usize),
}

impl Slot {
    fn of(p: &Placed) -> Slot {
        match p.group {
            VariableGroup::Parameter => Slot::Parameter(p.index_in_group),
            VariableGroup::Input => Slot::Input(p.index_in_group),
            VariableGroup::State => Slot::State(p.index_in_group),
            VariableGroup::Output => Slot::Output(p.index_in_group),
        }
    }

    /// How the Set rules treat this kind of variable.
    pub fn set_kind(self) -> SetKind {
        match self {
            Slot::State(_) => SetKind::ExactOutput,
            Slot::Output(_) => SetKind::CalculatedOutput,
            Slot::Input(_) => SetKind::Input,
            Slot::Parameter(_) => SetKind::Parameter,
        }
    }

    /// "a state", "an input" ...: for messages.
    pub fn kind_name(self) -> &'static str {
        match self {
            Slot::State(_) => "a state",
            Slot::Output(_) => "a calculated output",
            Slot::Input(_) => "an input",
            Slot::Parameter(_) => "a parameter",
        }
    }
}

/// How many value references the model has.
pub fn count(d: &ModelDescription) -> usize {
    d.variable_count()
}

/// The slot of value reference `vr`, if the model has it. No allocation.
pub fn slot(d: &ModelDescription, vr: u32) -> Option<Slot> {
    d.locate(vr as usize).map(|p| Slot::of(&p))
}

/// The variable behind a slot.
pub fn variable(d: &ModelDescription, slot: Slot) -> &'static Variable {
    match slot {
        Slot::State(i) => &d.states[i],
        Slot::Output(i) => &d.outputs[i],
        Slot::Input(i) => &d.inputs[i],
        Slot::Parameter(i) => &d.parameters[i],
    }
}

/// The value reference of a slot.
pub fn value_reference(d: &ModelDescription, slot: Slot) -> u32 {
    let (group, i) = match slot {
        Slot::Parameter(i) => (VariableGroup::Parameter, i),
        Slot::Input(i) => (VariableGroup::Input, i),
        Slot::State(i) => (VariableGroup::State, i),
        Slot::Output(i) => (VariableGroup::Output, i),
    };
    d.index_of(group, i) as u32
}

/// Every variable in value-reference order, with its value reference and slot.
pub fn all(d: &ModelDescription) -> impl Iterator<Item = (u32, Slot, &'static Variable)> + '_ {
    d.variables().map(|p| (p.index as u32, Slot::of(&p), p.variable))
}

/// The FMI type a value reference must be accessed with.
pub fn type_of(d: &ModelDescription, slot: Slot) -> VariableType {
    variable(d, slot).ty
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_are_dense_and_ordered_by_group() {
        for e in attitude::models::CATALOG {
            let d = e.description;
            let n = count(d);
            let slots: Vec<Slot> = all(d).map(|(_, s, _)| s).collect();
            assert_eq!(slots.len(), n);
            let (np, ni, ns) = (d.parameters.len(), d.inputs.len(), d.states.len());
            assert_eq!(slots[0], Slot::Parameter(0));
            if ni > 0 {
                assert_eq!(slots[np], Slot::Input(0));
            }
            assert_eq!(slots[np + ni], Slot::State(0));
            assert_eq!(slots[np + ni + ns], Slot::Output(0));
            assert_eq!(slot(d, n as u32), None);
            assert_eq!(slot(d, u32::MAX), None);
            for (vr, s, v) in all(d) {
                assert!(d.find(v.name).is_some(), "vr {vr} {s:?}");
                assert_eq!(value_reference(d, s), vr);
            }
        }
    }
}
