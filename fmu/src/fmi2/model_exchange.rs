//! The 10 Model Exchange functions of FMI 2.0: the importer's solver integrates the
//! continuous states and asks for their derivatives. The models have no events, so
//! event mode only passes through.

#![allow(non_snake_case)]

use super::legality::{Function, State};
use super::shell::{call, non_null, output};
use super::types::*;
use crate::ffi::input;
use crate::log::Category;
use crate::status::OK;

/// Enters event mode (no event ever needs handling: the models have none).
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(c, Function::EnterEventMode, |comp| {
            comp.state = State::EventMode;
            comp.instance.log.debug(Category::Events, || {
                format!("fmi2EnterEventMode at t = {:?} s.", comp.instance.time())
            });
            OK
        })
    }
}

/// Reports that the event is handled: no further iteration, no time event, nothing changed.
///
/// # Safety
/// `c` is NULL or a live instance; `fmi2eventInfo` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, fmi2eventInfo: *mut fmi2EventInfo) -> fmi2Status {
    unsafe {
        call(c, Function::NewDiscreteStates, |_| {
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
        call(c, Function::EnterContinuousTimeMode, |comp| {
            comp.state = State::ContinuousTimeMode;
            OK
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
    unsafe {
        call(c, Function::CompletedIntegratorStep, |comp| {
            let enter = non_null(enterEventMode, "enterEventMode pointer")?;
            let terminate = non_null(terminateSimulation, "terminateSimulation pointer")?;
            comp.instance.completed_integrator_step()?;
            (*enter, *terminate) = (fmi2False, fmi2False);
            comp.instance.log.debug(Category::Steps, || {
                format!("fmi2CompletedIntegratorStep at t = {:?} s.", comp.instance.time())
            });
            OK
        })
    }
}

/// The independent variable [s].
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    unsafe {
        call(c, Function::SetTime, |comp| {
            comp.instance
                .set_time(time)
                .map(|()| crate::status::Status::Ok)
                .map_err(Into::into)
        })
    }
}

/// The continuous states, in the order of `<Derivatives>`; values the model cannot
/// use are fmi2Discard, so the solver can retry with others.
///
/// # Safety
/// `c` is NULL or a live instance; `x` holds `nx` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    unsafe {
        call(c, Function::SetContinuousStates, |comp| {
            comp.instance.set_continuous_states(input(x, nx, "x")?)?;
            OK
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
        call(c, Function::GetEventIndicators, |_| {
            output(eventIndicators, ni, "eventIndicators")?;
            if ni != 0 {
                return Err(
                    format!("expected 0 event indicators (numberOfEventIndicators=\"0\") but ni was {ni}.").into(),
                );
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
        call(c, Function::GetContinuousStates, |comp| {
            comp.instance.get_continuous_states(output(x, nx, "x")?)?;
            OK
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
        call(c, Function::GetDerivatives, |comp| {
            comp.instance.get_derivatives(output(derivatives, nx, "derivatives")?)?;
            OK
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
        call(c, Function::GetNominalsOfContinuousStates, |comp| {
            comp.instance.nominals(output(x_nominal, nx, "x_nominal")?)?;
            OK
        })
    }
}
