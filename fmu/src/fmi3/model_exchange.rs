//! The Model Exchange functions of FMI 3.0 (and the event-mode ones it uses): the
//! importer's solver integrates the continuous states. The models have no events,
//! so event mode only passes through.

#![allow(non_snake_case)]

use super::legality::Function;
use super::types::*;
use crate::ffi::{non_null, output};
use crate::standard::shell::call;
use crate::status::OK;

crate::model_exchange_functions! {
    fmi3Instance => fmi3Status, fmi3Float64, fmi3Boolean;
    fmi3EnterEventMode = Function::EnterEventMode, fmi3EnterContinuousTimeMode = Function::EnterContinuousTimeMode,
    fmi3CompletedIntegratorStep = Function::CompletedIntegratorStep, fmi3SetTime = Function::SetTime,
    fmi3SetContinuousStates("continuousStates") = Function::SetContinuousStates,
    fmi3GetContinuousStates("continuousStates") = Function::GetContinuousStates,
    fmi3GetContinuousStateDerivatives = Function::GetContinuousStateDerivatives,
    fmi3GetNominalsOfContinuousStates("nominals") = Function::GetNominalsOfContinuousStates,
}

/// The event is handled: no further iteration, no time event, nothing changed.
///
/// # Safety
/// `instance` is NULL or live; every pointer NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    unsafe {
        call(instance, Function::UpdateDiscreteStates, |_| {
            let flags = [
                non_null(discreteStatesNeedUpdate, "discreteStatesNeedUpdate pointer")?,
                non_null(terminateSimulation, "terminateSimulation pointer")?,
                non_null(
                    nominalsOfContinuousStatesChanged,
                    "nominalsOfContinuousStatesChanged pointer",
                )?,
                non_null(
                    valuesOfContinuousStatesChanged,
                    "valuesOfContinuousStatesChanged pointer",
                )?,
                non_null(nextEventTimeDefined, "nextEventTimeDefined pointer")?,
            ];
            let next = non_null(nextEventTime, "nextEventTime pointer")?;
            for f in flags {
                *f = fmi3False;
            }
            *next = 0.0;
            OK
        })
    }
}

/// No event indicators: only an empty request succeeds.
///
/// # Safety
/// `instance` is NULL or live; `eventIndicators` holds `nEventIndicators` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status {
    unsafe {
        call(instance, Function::GetEventIndicators, |_| {
            output(eventIndicators, nEventIndicators, "eventIndicators")?;
            if nEventIndicators != 0 {
                return Err(format!("expected 0 event indicators but nEventIndicators was {nEventIndicators}").into());
            }
            OK
        })
    }
}

/// 0: the models have no event indicators.
///
/// # Safety
/// `instance` is NULL or live; `nEventIndicators` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    unsafe {
        call(instance, Function::GetNumberOfEventIndicators, |_| {
            *non_null(nEventIndicators, "nEventIndicators pointer")? = 0;
            OK
        })
    }
}

/// The number of continuous states.
///
/// # Safety
/// `instance` is NULL or live; `nContinuousStates` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    unsafe {
        call(instance, Function::GetNumberOfContinuousStates, |comp| {
            *non_null(nContinuousStates, "nContinuousStates pointer")? = comp.instance.description().states.len();
            OK
        })
    }
}
