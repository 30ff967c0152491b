//! attitude-fmu: one FMI 2.0 and FMI 3.0 binary for every model and controller of the
//! catalog, each offering Model Exchange and Co-Simulation.
//!
//! Instantiation picks the model whose GUID / instantiation token ([`guid::guid`],
//! derived from the description's fingerprint and this crate's version) equals the
//! one passed in, so the same library is copied into every FMU, named for the
//! platform it was built on (`binaries/linux64/<Model>.so` in FMI 2.0,
//! `binaries/x86_64-linux/<Model>.so` in FMI 3.0, `darwin64`/`.dylib`,
//! `win64`/`.dll` ... : the packager's `platform` module). The XML comes from each
//! standard's writer, with the dependencies of [`dependencies`], exposed to the
//! packager by the [`metadata`] symbols.
//!
//! Layout: the instance both standards drive ([`instance`], [`variables`],
//! [`snapshot`], [`guid`], [`log`], [`resources`]); the generic layer that runs any
//! standard's functions over it ([`standard`]: the frame around every call, the
//! legality check, values, saved states, lifecycle); and one module per standard
//! ([`fmi2`], [`fmi3`]) with only what differs: its C types, its state machine and
//! table rows, its `extern "C"` functions and its XML writer. No module knows any
//! model by name.
//!
//! Conduct, as Reference-FMUs: the legality of every call per state is a table;
//! every refused call logs exactly one sentence with the expected and actual values
//! and leaves the model exactly as it was, while the state machine moves as the
//! standard says (FMI 2.0: to the error state; FMI 3.0: to Terminated). A step that
//! cannot be taken is a Discard at the last successful time, never OK with NaN. A
//! panic never crosses the C ABI: it becomes Fatal. There is no mutable global
//! state. Units are SI with radians; times are in seconds.

#![warn(missing_docs)]

pub mod catalog;
pub mod dependencies;
pub mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod fmu_state;
pub mod guid;
pub mod instance;
pub mod interface;
pub mod log;
pub mod metadata;
pub mod resources;
pub mod snapshot;
pub mod standard;
pub mod status;
pub mod variables;
pub mod xml;
