//! attitude-fmu: one FMI 2.0 co-simulation binary for every model of the catalog.
//!
//! `fmi2Instantiate` picks the model whose GUID ([`guid::guid`], derived from the
//! description's fingerprint and this crate's version) equals `fmuGUID`, so the same
//! `.so` is copied into each FMU as `binaries/linux64/<ModelName>.so`. The XML comes
//! from [`model_description::model_description_xml`], exposed to the packager by the
//! [`metadata`] symbols.
//!
//! Conduct, as Reference-FMUs: the legality of every call per state is a table of
//! masks ([`legality`]); every refused call returns fmi2Error, logs exactly one
//! sentence with the expected and actual values, and leaves the instance exactly as
//! it was (plant and state machine), so the instance stays usable. A panic never
//! crosses the C ABI: it becomes fmi2Fatal. There is no mutable global state.
//! Units are SI with radians; times are in seconds.

pub mod fmi2;
pub mod fmu_state;
pub mod guid;
pub mod instance;
pub mod legality;
pub mod log;
pub mod metadata;
pub mod model_description;
pub mod snapshot;

pub mod variables;
