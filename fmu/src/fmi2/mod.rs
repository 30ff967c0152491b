//! FMI 2.0: spec-named types, the state-machine tables, the 44 exported functions
//! (25 common, 9 Co-Simulation, 10 Model Exchange) and the XML writer; what it does
//! the same way as FMI 3.0 is in [`crate::standard`].

pub mod co_simulation;
pub mod common;
pub mod legality;
pub mod model_description;
pub mod model_exchange;
pub mod shell;
pub mod types;

/// The names of every exported FMI 2.0 function, in the order of the legality table.
pub fn function_names() -> impl Iterator<Item = &'static str> {
    legality::TABLE.iter().map(|r| r.name)
}
