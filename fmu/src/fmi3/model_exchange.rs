//! The Model Exchange functions of FMI 3.0 (and the event-mode ones it uses): the
//! importer's solver integrates the continuous states. The models have no events,
//! so event mode only passes through.

#![allow(non_snake_case)]

use super::legality::{Function, State};
use super::types::*;
use crate::ffi::{non_null, output};
use crate::standard::shell::call;
use crate::standard::solver;
use crate::status::OK;

/// Enters Event Mode (no event ever needs handling).
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    unsafe { call(instance, Function::EnterEventMode, solver::enter_event_mode) }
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

/// Enters Continuous-Time Mode.
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    unsafe {
        call(instance, Function::EnterContinuousTimeMode, |comp| {
            comp.enter(State::ContinuousTimeMode)
        })
    }
}

/// An accepted integrator step: the unwrapped angles continue from here.
///
/// # Safety
/// `instance` is NULL or live; the flags NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    let (enter, terminate) = (enterEventMode, terminateSimulation);
    unsafe {
        call(instance, Function::CompletedIntegratorStep, |comp| {
            solver::completed_integrator_step(comp, enter, terminate)
        })
    }
}

/// The independent variable \[s\].
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    unsafe { call(instance, Function::SetTime, |comp| solver::set_time(comp, time)) }
}

/// The continuous states, in `<ContinuousStateDerivative>` order; values the model
/// cannot use are fmi3Discard.
///
/// # Safety
/// `instance` is NULL or live; `continuousStates` holds `nContinuousStates` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let x = (continuousStates, nContinuousStates, "continuousStates");
    unsafe {
        call(instance, Function::SetContinuousStates, |comp| {
            solver::set_continuous_states(comp, x)
        })
    }
}

/// dx/dt now; a derivative that is not finite is fmi3Discard.
///
/// # Safety
/// `instance` is NULL or live; `derivatives` holds `nContinuousStates` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let dx = (derivatives, nContinuousStates, "derivatives");
    unsafe {
        call(instance, Function::GetContinuousStateDerivatives, |comp| {
            solver::get_derivatives(comp, dx)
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

/// The continuous states now.
///
/// # Safety
/// `instance` is NULL or live; `continuousStates` holds `nContinuousStates` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let x = (continuousStates, nContinuousStates, "continuousStates");
    unsafe {
        call(instance, Function::GetContinuousStates, |comp| {
            solver::get_continuous_states(comp, x)
        })
    }
}

/// The nominal magnitude of each state.
///
/// # Safety
/// `instance` is NULL or live; `nominals` holds `nContinuousStates` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let x = (nominals, nContinuousStates, "nominals");
    unsafe {
        call(instance, Function::GetNominalsOfContinuousStates, |comp| {
            solver::get_nominals(comp, x)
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
