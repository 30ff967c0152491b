//! FMI 3.0: spec-named types, the state-machine table, all 75 exported functions and
//! the XML writer.

pub mod clocks;
pub mod co_simulation;
pub mod common;
pub mod legality;
pub mod model_description;
pub mod model_exchange;
pub mod shell;
pub mod types;
pub mod values;

/// The names of every exported FMI 3.0 function, in the order of the legality table.
pub fn function_names() -> impl Iterator<Item = &'static str> {
    legality::TABLE.iter().map(|r| r.name)
}
