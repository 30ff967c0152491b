//! The C types of `fmi3PlatformTypes.h` and `fmi3FunctionTypes.h`, written by hand
//! with the spec's names and in its order, so the exported functions read like the
//! header.
//!
//! `fmi3Boolean` is C `bool`. It is received here as a byte (`u8`, the same ABI):
//! a C caller can pass any byte, and a Rust `bool` holding anything but 0 or 1 would
//! be undefined behaviour; nonzero reads as true, and 0 or 1 is written back.
//! Enumerations that arrive from the importer are plain integers for the same reason.

#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::ffi::{c_char, c_void};

// `fmi3Boolean` is a byte (see the module docs), as are `fmi3Byte` and `fmi3Clock`.
crate::c_scalars! {
    fmi3Float32 = f32, fmi3Float64 = f64, fmi3Int8 = i8, fmi3UInt8 = u8, fmi3Int16 = i16, fmi3UInt16 = u16,
    fmi3Int32 = i32, fmi3UInt32 = u32, fmi3Int64 = i64, fmi3UInt64 = u64, fmi3Boolean = u8, fmi3Char = c_char,
}
/// NUL-terminated string.
pub type fmi3String = *const fmi3Char;
crate::c_scalars! { fmi3Byte = u8, fmi3Clock = u8 }
/// Binary value.
pub type fmi3Binary = *const fmi3Byte;
/// Opaque pointer to one FMU instance.
pub type fmi3Instance = *mut c_void;
/// Opaque pointer the importer gives at instantiation and gets back in callbacks.
pub type fmi3InstanceEnvironment = *mut c_void;
/// Opaque pointer to a saved FMU state.
pub type fmi3FMUState = *mut c_void;
/// Value reference of a variable.
pub type fmi3ValueReference = u32;

/// `fmi3True`.
pub const fmi3True: fmi3Boolean = 1;
/// `fmi3False`.
pub const fmi3False: fmi3Boolean = 0;

crate::c_status! {
    /// Return status of every function (a C `enum`).
    fmi3Status: fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal
}

/// `fmi3DependencyKind` (an output of fmi3GetVariableDependencies, never filled here).
pub type fmi3DependencyKind = i32;
/// `fmi3IntervalQualifier` (an output of the clock functions, never filled here).
pub type fmi3IntervalQualifier = i32;

/// The logger: not variadic; category and message are plain strings.
pub type fmi3LogMessageCallbackFn = unsafe extern "C" fn(
    instanceEnvironment: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
);
/// The logger as passed to instantiation (NULL allowed).
pub type fmi3LogMessageCallback = Option<fmi3LogMessageCallbackFn>;
/// Intermediate-update callback (never called: providesIntermediateUpdate="false").
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        intermediateUpdateTime: fmi3Float64,
        intermediateVariableSetRequested: fmi3Boolean,
        intermediateVariableGetAllowed: fmi3Boolean,
        intermediateStepFinished: fmi3Boolean,
        canReturnEarly: fmi3Boolean,
        earlyReturnRequested: *mut fmi3Boolean,
        earlyReturnTime: *mut fmi3Float64,
    ),
>;
/// Clock-update callback (Scheduled Execution, not provided).
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(instanceEnvironment: fmi3InstanceEnvironment)>;
/// Preemption lock callback (Scheduled Execution, not provided).
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// Preemption unlock callback (Scheduled Execution, not provided).
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
