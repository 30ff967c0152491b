//! The Co-Simulation functions of FMI 3.0.

#![allow(non_snake_case)]

use super::legality::Function;
use super::types::*;
use crate::ffi::{input, non_null, output};
use crate::standard::lifecycle;
use crate::standard::shell::call;
use crate::status::OK;

/// Integrates from `currentCommunicationPoint` (the instance time, to a few ulps)
/// exactly to `currentCommunicationPoint + communicationStepSize` \[s\], never
/// returning early. A step that cannot be taken is fmi3Discard with the instance,
/// and `lastSuccessfulTime`, at the start of the step; the importer may go on with
/// another step size.
///
/// # Safety
/// `instance` is NULL or live; the four output pointers NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    unsafe {
        call(instance, Function::DoStep, |comp| {
            let event = non_null(eventHandlingNeeded, "eventHandlingNeeded pointer")?;
            let terminate = non_null(terminateSimulation, "terminateSimulation pointer")?;
            let early = non_null(earlyReturn, "earlyReturn pointer")?;
            let last = non_null(lastSuccessfulTime, "lastSuccessfulTime pointer")?;
            let result = lifecycle::do_step(comp, currentCommunicationPoint, communicationStepSize);
            (*event, *terminate, *early) = (fmi3False, fmi3False, fmi3False);
            *last = comp.instance.time();
            result?;
            OK
        })
    }
}

/// Not provided (`maxOutputDerivativeOrder="0"`).
///
/// # Safety
/// `instance` is NULL or live; the arrays hold the given numbers of elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    unsafe {
        call(instance, Function::GetOutputDerivatives, |_| {
            input(valueReferences, nValueReferences, "valueReferences")?;
            input(orders, nValueReferences, "orders")?;
            output(values, nValues, "values")?;
            if nValueReferences == 0 {
                OK
            } else {
                Err("output derivatives are not provided (maxOutputDerivativeOrder=\"0\")".into())
            }
        })
    }
}

/// Never legal: this Co-Simulation has no event mode (`hasEventMode="false"`).
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    unsafe {
        call(instance, Function::EnterStepMode, |_| {
            Err("Step Mode is entered from initialization directly (no event mode)".into())
        })
    }
}
