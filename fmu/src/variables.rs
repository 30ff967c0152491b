//! The value-reference layout every FMU of the catalog shares: states first, then
//! calculated outputs, then inputs, then parameters, numbered from 0 without gaps.
//!
//! The ScalarVariables of the XML are written in the same order, so the XML index
//! (1-based) of value reference `vr` is `vr + 1`. The XML generator and the
//! instance both read this module, so they cannot disagree.

use attitude::{ModelDescription, Variable};

use crate::legality::SetKind;

/// Which group a value reference falls in, and its index in that group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// A state (an output with `initial="exact"`).
    State(usize),
    /// A calculated output.
    Output(usize),
    /// An input.
    Input(usize),
    /// A parameter (`variability="fixed"`).
    Parameter(usize),
}

impl Slot {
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
    d.states.len() + d.outputs.len() + d.inputs.len() + d.parameters.len()
}

/// The slot of value reference `vr`, if the model has it. No allocation.
pub fn slot(d: &ModelDescription, vr: u32) -> Option<Slot> {
    let mut i = vr as usize;
    for (len, make) in [
        (d.states.len(), Slot::State as fn(usize) -> Slot),
        (d.outputs.len(), Slot::Output),
        (d.inputs.len(), Slot::Input),
        (d.parameters.len(), Slot::Parameter),
    ] {
        if i < len {
            return Some(make(i));
        }
        i -= len;
    }
    None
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

/// Every variable in value-reference order, with its value reference and slot.
pub fn all(d: &ModelDescription) -> impl Iterator<Item = (u32, Slot, &'static Variable)> + '_ {
    (0..count(d) as u32).map(move |vr| {
        let s = slot(d, vr).expect("vr < count");
        (vr, s, variable(d, s))
    })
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
            let (ns, no, ni) = (d.states.len(), d.outputs.len(), d.inputs.len());
            assert_eq!(slots[0], Slot::State(0));
            assert_eq!(slots[ns], Slot::Output(0));
            assert_eq!(slots[ns + no], Slot::Input(0));
            assert_eq!(slots[ns + no + ni], Slot::Parameter(0));
            assert_eq!(slot(d, n as u32), None);
            assert_eq!(slot(d, u32::MAX), None);
            for (vr, s, v) in all(d) {
                assert!(d.find(v.name).is_some(), "vr {vr} {s:?}");
            }
        }
    }
}
