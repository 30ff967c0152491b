//! The 10 Model Exchange functions of FMI 2.0: the importer's solver integrates the
//! continuous states and asks for their derivatives. The models have no events, so
//! event mode only passes through.

#![allow(non_snake_case)]

use super::legality::Function as F;
use super::types::*;
use crate::ffi::{non_null, output};
use crate::standard::shell::call;
use crate::status::OK;

crate::model_exchange_functions! {
    fmi2Component => fmi2Status, fmi2Real, fmi2Boolean;
    fmi2EnterEventMode = F::EnterEventMode, fmi2EnterContinuousTimeMode = F::EnterContinuousTimeMode,
    fmi2CompletedIntegratorStep = F::CompletedIntegratorStep, fmi2SetTime = F::SetTime,
    fmi2SetContinuousStates("x") = F::SetContinuousStates, fmi2GetContinuousStates("x") = F::GetContinuousStates,
    fmi2GetDerivatives = F::GetDerivatives,
    fmi2GetNominalsOfContinuousStates("x_nominal") = F::GetNominalsOfContinuousStates,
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
