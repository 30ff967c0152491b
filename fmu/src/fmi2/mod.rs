//! The FMI 2.0 co-simulation C API: spec-named types and the 34 exported functions.

pub mod functions;
mod shell;
pub mod types;
