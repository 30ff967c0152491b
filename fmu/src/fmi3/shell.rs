//! FMI 3.0 as the generic layer sees it ([`crate::standard`]): its [`Standard`]
//! implementation, and the instance type behind an `fmi3Instance`.

use attitude::model::VariableType;

use super::legality::{RESTORABLE, State, settable_in};
use super::types::fmi3Status;
use crate::instance::Instance;
use crate::interface::Interface;
use crate::standard::{self, Mask, Names, Standard};
use crate::variables::Slot;

/// FMI 3.0.
#[derive(Debug, Clone, Copy)]
pub struct Fmi3;

/// An FMI 3.0 instance: the shared instance and the state machine around it.
pub type Component = standard::Component<Fmi3>;

/// The FMI 3.0 type a variable is declared with.
pub fn fmi3_type(ty: VariableType) -> &'static str {
    match ty {
        VariableType::Real => "Float64",
        VariableType::Integer => "Int32",
        VariableType::Boolean => "Boolean",
    }
}

impl Standard for Fmi3 {
    type State = State;
    type Status = fmi3Status;
    const VERSION: u32 = 3;
    const WITH_TIME: bool = true;
    const NAMES: Names = Names::new("FMUState", "token");
    const RESTORABLE: Mask = RESTORABLE;

    fn settable_in(slot: Slot) -> Mask {
        settable_in(slot)
    }

    fn never_allowed(name: &str, interface: Interface) -> String {
        format!("{name} is never allowed in this FMU's {interface:?} instances")
    }

    fn type_phrase(ty: VariableType) -> String {
        format!("of type {}", fmi3_type(ty))
    }

    fn created(function: &str, instance: &Instance) -> String {
        let (name, resources) = (instance.description().name, instance.resources());
        format!("{function}: instance of {name} created; resources at {resources:?}")
    }
}
