//! What FMI 2.0 and FMI 3.0 share, written once over the [`Standard`] trait.
//!
//! A standard is its state machine ([`MachineState`]), its functions with the states
//! each is legal in ([`Function`], one [`Row`] each), its C status type and the few
//! words its messages spell differently. Everything an exported function does
//! besides reading its own C arguments is here: the frame around every call
//! ([`shell`]), the legality check ([`legality`]), reading and writing variables
//! ([`values`]), the six FMU-state functions ([`saving`]), the lifecycle
//! ([`lifecycle`]) and what a solver calls ([`solver`]). The standards' folders (`fmi2/`, `fmi3/`) hold only
//! their C types, their tables, their `extern "C"` functions and their XML writers.

pub mod c_types;
pub mod legality;
pub mod lifecycle;
pub mod saving;
pub mod shell;
pub mod solver;
pub mod values;

use attitude::ModelDescription;
use attitude::model::VariableType;

pub use legality::{Function, MachineState, Mask, Row};
pub use shell::Component;

use crate::interface::Interface;
use crate::variables::{Layout, Slot};

/// How a standard names things in its messages, where the two standards differ.
#[derive(Debug, Clone, Copy)]
pub struct Names {
    /// Its FMU-state type as its argument names spell it (`FMUstate`, `FMUState`).
    pub fmu_state: &'static str,
    /// What identifies a model in it (`GUID`, `token`).
    pub token: &'static str,
}

impl Names {
    /// The names, in the order of the fields.
    pub const fn new(fmu_state: &'static str, token: &'static str) -> Self {
        Names { fmu_state, token }
    }
}

/// One FMI standard: what the generic layer needs to know to run its functions,
/// besides its states ([`MachineState`]) and its functions ([`Function`]).
pub trait Standard: Sized + 'static {
    /// Its state-machine states.
    type State: MachineState<Standard = Self>;
    /// Its C status type.
    type Status: Copy + From<crate::status::Status> + 'static;
    /// The major version (2 or 3), as saved in FMU states.
    const VERSION: u32;
    /// Whether its variables end with the independent variable `time`.
    const WITH_TIME: bool;
    /// How its messages name things.
    const NAMES: Names;
    /// The states an FMU state may put an instance back in.
    const RESTORABLE: Mask;
    /// The states in which a variable of kind `slot` may be set.
    fn settable_in(slot: Slot) -> Mask;
    /// The refusal of a function that is legal in no state of `interface`.
    fn never_allowed(name: &str, interface: Interface) -> String;
    /// A variable type as a refusal names it ("Real", "of type Float64").
    fn type_phrase(ty: VariableType) -> String;
    /// The debug message of a successful instantiation.
    fn created(function: &str, instance: &crate::instance::Instance) -> String;
}

/// The value-reference layout of a model in standard `S`.
pub fn layout<S: Standard>(description: &'static ModelDescription) -> Layout {
    Layout {
        description,
        with_time: S::WITH_TIME,
    }
}
