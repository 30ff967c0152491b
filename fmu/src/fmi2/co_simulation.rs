//! The 9 Co-Simulation functions of FMI 2.0.

#![allow(non_snake_case)]

use super::legality::{Function, State};
use super::types::*;
use crate::ffi::{input, non_null, output};
use crate::standard::lifecycle;
use crate::standard::shell::call;
use crate::status::{Failure, OK, Status};

/// Not provided (`canInterpolateInputs="false"`): inputs are held over each step.
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, Function::SetRealInputDerivatives, |_| {
            input(vr, nvr, "vr")?;
            input(order, nvr, "order")?;
            input(value, nvr, "value")?;
            Err(
                "input derivatives are not supported (canInterpolateInputs=\"false\"): inputs are held over each step"
                    .into(),
            )
        })
    }
}

/// Not provided (`maxOutputDerivativeOrder="0"`).
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, Function::GetRealOutputDerivatives, |_| {
            input(vr, nvr, "vr")?;
            input(order, nvr, "order")?;
            output(value, nvr, "value")?;
            Err("output derivatives are not provided (maxOutputDerivativeOrder=\"0\")".into())
        })
    }
}

/// Integrates from `currentCommunicationPoint` (the instance time, to a few ulps)
/// exactly to `currentCommunicationPoint + communicationStepSize` \[s\]. A step that
/// cannot be taken returns fmi2Discard with the instance at its last successful
/// time (fmi2LastSuccessfulTime), in stepFailed.
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call(c, Function::DoStep, |comp| {
            let result = lifecycle::do_step(comp, currentCommunicationPoint, communicationStepSize);
            if let Err(Failure {
                status: Status::Discard,
                ..
            }) = &result
            {
                comp.state = State::StepFailed;
            }
            result?;
            OK
        })
    }
}

/// Steps are synchronous, so there is never one to cancel (legal in stepInProgress only).
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(c, Function::CancelStep, |_| {
            Err("asynchronous steps are not supported (canRunAsynchronuously=\"false\")".into())
        })
    }
}

/// No status of this kind can be provided: fmi2Discard.
///
/// # Safety
/// `c` is NULL or a live instance; `value` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    unsafe {
        call(c, Function::GetStatus, |_| {
            non_null(value, "value pointer")?;
            Err(Failure::discard(format!(
                "status kind {s} is not provided as an fmi2Status (steps are synchronous)"
            )))
        })
    }
}

/// fmi2LastSuccessfulTime: the instance time \[s\] (after a Discard, the start of the
/// step that was not taken); any other kind: fmi2Discard.
///
/// # Safety
/// `c` is NULL or a live instance; `value` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    unsafe {
        call(c, Function::GetRealStatus, |comp| {
            let value = non_null(value, "value pointer")?;
            if s != fmi2LastSuccessfulTime {
                return Err(Failure::discard(format!(
                    "status kind {s} is not provided as a Real; fmi2LastSuccessfulTime ({fmi2LastSuccessfulTime}) is"
                )));
            }
            *value = comp.instance.time();
            OK
        })
    }
}

/// No Integer status is provided: fmi2Discard.
///
/// # Safety
/// `c` is NULL or a live instance; `value` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        call(c, Function::GetIntegerStatus, |_| {
            non_null(value, "value pointer")?;
            Err(Failure::discard(format!(
                "status kind {s} is not provided as an Integer"
            )))
        })
    }
}

/// fmi2Terminated: true after a Discard (the instance cannot step on from
/// stepFailed without a restored state), false otherwise; any other kind: fmi2Discard.
///
/// # Safety
/// `c` is NULL or a live instance; `value` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call(c, Function::GetBooleanStatus, |comp| {
            let value = non_null(value, "value pointer")?;
            if s != fmi2Terminated {
                return Err(Failure::discard(format!(
                    "status kind {s} is not provided as a Boolean; fmi2Terminated ({fmi2Terminated}) is"
                )));
            }
            *value = if comp.state == State::StepFailed {
                fmi2True
            } else {
                fmi2False
            };
            OK
        })
    }
}

/// No String status is provided: fmi2Discard.
///
/// # Safety
/// `c` is NULL or a live instance; `value` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        call(c, Function::GetStringStatus, |_| {
            non_null(value, "value pointer")?;
            Err(Failure::discard(format!(
                "status kind {s} is not provided as a String (steps are synchronous)"
            )))
        })
    }
}
