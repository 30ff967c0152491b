//! The value-reference layout every FMU of the catalog shares, in both standards.
//!
//! Value reference = the variable's global index in the core's group order
//! (parameters, inputs, states, outputs), so an index means the same thing in the
//! FMU, the plant server and the CSV. After the model's own variables come what only
//! the FMU declares: the state derivatives `der(x)` (Model Exchange needs them; Co-
//! Simulation reads them too), and in FMI 3.0 the independent variable `time`. The
//! XML writers and the instance both read this module, so they cannot disagree.

use attitude::model::VariableType;
use attitude::{ModelDescription, Variable};

/// Which variable a value reference names, with its index in its group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// A parameter (`causality="parameter" variability="fixed"`).
    Parameter(usize),
    /// An input (`causality="input" variability="continuous"`).
    Input(usize),
    /// A continuous state: an output with `initial="exact"`.
    State(usize),
    /// A calculated output.
    Output(usize),
    /// The derivative of state i (`der(x_i)`, a calculated local).
    Derivative(usize),
    /// The independent variable `time` \[s\] (FMI 3.0 only).
    Time,
}

impl Slot {
    /// "a state", "an input" ...: for messages.
    pub fn kind_name(self) -> &'static str {
        match self {
            Slot::Parameter(_) => "a parameter",
            Slot::Input(_) => "an input",
            Slot::State(_) => "a state",
            Slot::Output(_) => "a calculated output",
            Slot::Derivative(_) => "a state derivative",
            Slot::Time => "the independent variable",
        }
    }
}

/// The layout of one model in one standard.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// The model.
    pub description: &'static ModelDescription,
    /// Whether `time` is declared (FMI 3.0).
    pub with_time: bool,
}

impl Layout {
    /// The model's own variables (parameters, inputs, states, outputs).
    pub fn model_count(&self) -> usize {
        let d = self.description;
        d.parameters.len() + d.inputs.len() + d.states.len() + d.outputs.len()
    }

    /// Every value reference: the model's variables, the derivatives, and `time`.
    pub fn count(&self) -> usize {
        self.model_count() + self.description.states.len() + usize::from(self.with_time)
    }

    /// The value reference of the first variable of the state derivatives.
    pub fn first_derivative(&self) -> u32 {
        self.model_count() as u32
    }

    /// The slot of value reference `vr`, if the layout has it. No allocation.
    pub fn slot(&self, vr: u32) -> Option<Slot> {
        let d = self.description;
        let mut i = vr as usize;
        for (len, make) in [
            (d.parameters.len(), Slot::Parameter as fn(usize) -> Slot),
            (d.inputs.len(), Slot::Input),
            (d.states.len(), Slot::State),
            (d.outputs.len(), Slot::Output),
            (d.states.len(), Slot::Derivative),
        ] {
            if i < len {
                return Some(make(i));
            }
            i -= len;
        }
        (i == 0 && self.with_time).then_some(Slot::Time)
    }

    /// The value reference of a slot.
    pub fn vr(&self, slot: Slot) -> u32 {
        let d = self.description;
        let (np, ni, ns, no) = (d.parameters.len(), d.inputs.len(), d.states.len(), d.outputs.len());
        (match slot {
            Slot::Parameter(i) => i,
            Slot::Input(i) => np + i,
            Slot::State(i) => np + ni + i,
            Slot::Output(i) => np + ni + ns + i,
            Slot::Derivative(i) => np + ni + ns + no + i,
            Slot::Time => np + ni + 2 * ns + no,
        }) as u32
    }

    /// The name of a slot's variable (`der(x)` for a derivative).
    pub fn name(&self, slot: Slot) -> String {
        match slot {
            Slot::Derivative(i) => format!("der({})", self.description.states[i].name),
            Slot::Time => "time".to_string(),
            s => self.variable(s).map(|v| v.name.to_string()).unwrap_or_default(),
        }
    }

    /// The model variable behind a slot (None for a derivative or `time`).
    pub fn variable(&self, slot: Slot) -> Option<&'static Variable> {
        let d = self.description;
        match slot {
            Slot::Parameter(i) => Some(&d.parameters[i]),
            Slot::Input(i) => Some(&d.inputs[i]),
            Slot::State(i) => Some(&d.states[i]),
            Slot::Output(i) => Some(&d.outputs[i]),
            Slot::Derivative(_) | Slot::Time => None,
        }
    }

    /// The type of a slot's variable (derivatives and `time` are Real).
    pub fn ty(&self, slot: Slot) -> VariableType {
        self.variable(slot).map_or(VariableType::Real, |v| v.ty)
    }

    /// Whether a slot's variable varies continuously (Real, not a parameter).
    pub fn continuous(&self, slot: Slot) -> bool {
        !matches!(slot, Slot::Parameter(_)) && self.ty(slot) == VariableType::Real
    }

    /// The unit of a slot's variable (`1` for dimensionless).
    pub fn unit(&self, slot: Slot) -> String {
        match slot {
            Slot::Derivative(i) => derivative_unit(self.description.states[i].unit),
            Slot::Time => "s".to_string(),
            s => self.variable(s).map(|v| v.unit.to_string()).unwrap_or_default(),
        }
    }

    /// Every slot in value-reference order, with its value reference.
    pub fn all(&self) -> impl Iterator<Item = (u32, Slot)> + '_ {
        (0..self.count() as u32).map(move |vr| (vr, self.slot(vr).expect("vr < count")))
    }
}

/// The unit of the time derivative of a quantity in `unit`: `rad/s` of `rad`,
/// `rad/s2` of `rad/s`, `1/s` of a dimensionless one.
pub fn derivative_unit(unit: &str) -> String {
    match unit {
        "1" => "1/s".to_string(),
        u if u.ends_with("/s") => format!("{u}2"),
        u if u.ends_with("/s2") => format!("{}3", &u[..u.len() - 1]),
        u => format!("{u}/s"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layouts() -> impl Iterator<Item = Layout> {
        crate::catalog::entries().flat_map(|e| {
            [false, true].map(|with_time| Layout {
                description: e.description,
                with_time,
            })
        })
    }

    #[test]
    fn value_references_are_dense_ordered_by_group_and_round_trip() {
        for l in layouts() {
            let d = l.description;
            let slots: Vec<Slot> = l.all().map(|(_, s)| s).collect();
            assert_eq!(slots.len(), l.count());
            let mut at = 0;
            for (len, first) in [
                (d.parameters.len(), Slot::Parameter(0)),
                (d.inputs.len(), Slot::Input(0)),
                (d.states.len(), Slot::State(0)),
                (d.outputs.len(), Slot::Output(0)),
                (d.states.len(), Slot::Derivative(0)),
            ] {
                if len > 0 {
                    assert_eq!(slots[at], first);
                }
                at += len;
            }
            assert_eq!(l.slot(at as u32), l.with_time.then_some(Slot::Time));
            assert_eq!(l.slot(l.count() as u32), None);
            assert_eq!(l.slot(u32::MAX), None);
            for (vr, s) in l.all() {
                assert_eq!(l.vr(s), vr, "{s:?}");
                // The model's own variables have the core's global index as value reference.
                if let Some(p) = d.locate(vr as usize) {
                    assert_eq!(l.variable(s).map(|v| v.name), Some(p.variable.name));
                }
                if let Some(v) = l.variable(s) {
                    assert!(d.find(v.name).is_some());
                }
            }
        }
    }

    #[test]
    fn derivative_units_follow_the_quantity() {
        assert_eq!(derivative_unit("rad/s"), "rad/s2");
        assert_eq!(derivative_unit("1"), "1/s");
        assert_eq!(derivative_unit("rad"), "rad/s");
        assert_eq!(derivative_unit("m/s2"), "m/s3");
    }
}
