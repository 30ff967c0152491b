//! The C types of `fmi2TypesPlatform.h` and `fmi2FunctionTypes.h`, written by hand
//! with the spec's names so the exported functions read like the header.
//!
//! Enumerations that arrive *from* the importer (`fmi2Type`, `fmi2StatusKind`) are
//! plain `c_int` with constants: an out-of-range value in a Rust enum would be
//! undefined behaviour, and a C caller can pass any int.

#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::ffi::{c_char, c_int, c_uint, c_void};

/// Opaque pointer to one FMU instance.
pub type fmi2Component = *mut c_void;
/// Opaque pointer the importer gives at instantiation and gets back in callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// Opaque pointer to a saved FMU state.
pub type fmi2FMUstate = *mut c_void;
// A value reference is an `unsigned int`, a Boolean an `int` (0 is false), a byte of
// a serialized FMU state a `char`.
crate::c_scalars! {
    fmi2ValueReference = c_uint, fmi2Real = f64, fmi2Integer = c_int, fmi2Boolean = c_int, fmi2Char = c_char,
    fmi2Byte = c_char,
}
/// NUL-terminated string.
pub type fmi2String = *const fmi2Char;

/// `fmi2True`.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2False`.
pub const fmi2False: fmi2Boolean = 0;

crate::c_status! {
    /// Return status of every function (a C `enum`, i.e. an `int`).
    fmi2Status: fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal,
    /// An asynchronous step is still running (never returned: no async support).
    fmi2Pending,
}

/// `fmi2Type`: which interface an instance is created for.
pub type fmi2Type = c_int;
/// Model exchange.
pub const fmi2ModelExchange: fmi2Type = 0;
/// Co-simulation.
pub const fmi2CoSimulation: fmi2Type = 1;

/// `fmi2StatusKind`: which status `fmi2Get*Status` asks for.
pub type fmi2StatusKind = c_int;
/// Status of an asynchronous `fmi2DoStep`.
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
/// Status message of a pending step.
pub const fmi2PendingStatus: fmi2StatusKind = 1;
/// Time \[s\] up to which the last step succeeded.
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
/// Whether the slave wants the simulation to end.
pub const fmi2Terminated: fmi2StatusKind = 3;

/// The logger: C-variadic and printf-like. It is always called with the format
/// `"%s"` and the message, so a `%` in a message is never interpreted.
pub type fmi2CallbackLoggerFn = unsafe extern "C" fn(
    componentEnvironment: fmi2ComponentEnvironment,
    instanceName: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
    ...
);
/// The logger as the callbacks struct holds it (NULL allowed).
pub type fmi2CallbackLogger = Option<fmi2CallbackLoggerFn>;
/// `calloc`-like allocator (unused: `canNotUseMemoryManagementFunctions="true"`).
pub type fmi2CallbackAllocateMemory = Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>;
/// `free`-like deallocator (unused).
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
/// Called when an asynchronous step ends (unused: no async support).
pub type fmi2StepFinished =
    Option<unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status)>;

/// The callbacks the importer passes to `fmi2Instantiate`; every member may be NULL.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// Logger; NULL means nothing is logged.
    pub logger: fmi2CallbackLogger,
    /// Allocator (unused).
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Deallocator (unused).
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Asynchronous step callback (unused).
    pub stepFinished: fmi2StepFinished,
    /// Passed back unchanged as the logger's first argument.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// What `fmi2NewDiscreteStates` reports about the event just handled.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct fmi2EventInfo {
    /// Another event iteration is needed.
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// The FMU asks to end the simulation.
    pub terminateSimulation: fmi2Boolean,
    /// The nominal values of the states changed.
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// The values of the states changed (re-initialised).
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// `nextEventTime` is defined.
    pub nextEventTimeDefined: fmi2Boolean,
    /// The next time event \[s\].
    pub nextEventTime: fmi2Real,
}
