//! The 10 Model Exchange functions of FMI 2.0: the importer's solver integrates the
//! continuous states and asks for their derivatives. The models have no events, so
//! event mode only passes through.

#![allow(non_snake_case)]

use super::legality::{Function as F, State};
use super::types::*;
use crate::ffi::{non_null, output};
use crate::standard::shell::call;
use crate::standard::solver;
use crate::status::OK;

/// Enters event mode (no event ever needs handling: the models have none).
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    unsafe { call(c, F::EnterEventMode, solver::enter_event_mode) }
}

/// Reports that the event is handled: no further iteration, no time event, nothing changed.
///
/// # Safety
/// `c` is NULL or a live instance; `fmi2eventInfo` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, fmi2eventInfo: *mut fmi2EventInfo) -> fmi2Status {
    unsafe {
        call(c, F::NewDiscreteStates, |_| {
            *non_null(fmi2eventInfo, "fmi2eventInfo pointer")? = fmi2EventInfo::default();
            OK
        })
    }
}

/// Enters continuous-time mode.
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(c, F::EnterContinuousTimeMode, |comp| {
            comp.enter(State::ContinuousTimeMode)
        })
    }
}

/// An accepted integrator step: the unwrapped angles continue from here. Never asks
/// for event mode or termination.
///
/// # Safety
/// `c` is NULL or a live instance; the two flags NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    let (enter, terminate) = (enterEventMode, terminateSimulation);
    unsafe {
        call(c, F::CompletedIntegratorStep, |comp| {
            solver::completed_integrator_step(comp, enter, terminate)
        })
    }
}

/// The independent variable \[s\].
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    unsafe { call(c, F::SetTime, |comp| solver::set_time(comp, time)) }
}

/// The continuous states, in the order of `<Derivatives>`; values the model cannot
/// use are fmi2Discard, so the solver can retry with others.
///
/// # Safety
/// `c` is NULL or a live instance; `x` holds `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    unsafe {
        call(c, F::SetContinuousStates, |comp| {
            solver::set_continuous_states(comp, (x, nx, "x"))
        })
    }
}

/// No event indicators: only an empty request succeeds.
///
/// # Safety
/// `c` is NULL or a live instance; `eventIndicators` holds `ni` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    unsafe {
        call(c, F::GetEventIndicators, |_| {
            output(eventIndicators, ni, "eventIndicators")?;
            if ni != 0 {
                let refusal = format!("expected 0 event indicators (numberOfEventIndicators=\"0\") but ni was {ni}");
                return Err(refusal.into());
            }
            OK
        })
    }
}

/// The continuous states now.
///
/// # Safety
/// `c` is NULL or a live instance; `x` holds `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    unsafe {
        call(c, F::GetContinuousStates, |comp| {
            solver::get_continuous_states(comp, (x, nx, "x"))
        })
    }
}

/// dx/dt at the current time, states and inputs; a derivative that is not finite is fmi2Discard.
///
/// # Safety
/// `c` is NULL or a live instance; `derivatives` holds `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status {
    unsafe {
        call(c, F::GetDerivatives, |comp| {
            solver::get_derivatives(comp, (derivatives, nx, "derivatives"))
        })
    }
}

/// The nominal magnitude of each state (the `nominal` of the XML).
///
/// # Safety
/// `c` is NULL or a live instance; `x_nominal` holds `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe {
        call(c, F::GetNominalsOfContinuousStates, |comp| {
            solver::get_nominals(comp, (x_nominal, nx, "x_nominal"))
        })
    }
}
