//! The 25 functions FMI 2.0 shares between Model Exchange and Co-Simulation, each a
//! thin shell: its C arguments, then one call into the generic layer
//! ([`crate::standard`]).

#![allow(non_snake_case, non_upper_case_globals)]

use std::ptr;

use super::legality::{Function as F, State};
use super::shell::Fmi2;
use super::types::*;
use crate::ffi::{category_mask, text};
use crate::interface::Interface;
use crate::log::{self, Logger};
use crate::resources;
use crate::standard::shell::{call, free, instance_name, instantiate, model_of, new_instance};
use crate::standard::{layout as layout_of, lifecycle, solver, values};
use crate::status::{OK, Status};
use crate::variables::Layout;

/// The value-reference layout of a model in FMI 2.0 (no `time` variable).
pub fn layout(d: &'static attitude::ModelDescription) -> Layout {
    layout_of::<Fmi2>(d)
}

// ---------------------------------------------------------------- inquiry

/// `"default"`: the standard's type definitions are used.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const std::ffi::c_char {
    c"default".as_ptr()
}

/// `"2.0"`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const std::ffi::c_char {
    c"2.0".as_ptr()
}

/// Switches debug categories on or off: `nCategories` = 0 means all of them. The
/// status categories (Warning, Discard, Error, Fatal) start on; debug categories
/// (logEvents, logSteps) only ever come on here.
///
/// # Safety
/// FMI 2.0 calling conventions: `c` is NULL or live, `categories` holds `nCategories` strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call(c, F::SetDebugLogging, |comp| {
            let given = category_mask(categories, nCategories)?;
            let log = &mut comp.instance.log;
            let enabled = log.enabled();
            log.set_enabled(match (loggingOn != fmi2False, nCategories) {
                (true, 0) => log::ALL,
                (true, _) => (enabled & log::STATUS) | given,
                (false, 0) => enabled & log::STATUS,
                (false, _) => enabled & !given,
            });
            OK
        })
    }
}

// ---------------------------------------------------------------- lifecycle

/// The interface of an `fmuType`.
fn interface_of(fmuType: fmi2Type) -> Result<Interface, String> {
    match fmuType {
        fmi2ModelExchange => Ok(Interface::ModelExchange),
        fmi2CoSimulation => Ok(Interface::CoSimulation),
        other => Err(format!(
            "expected fmuType = fmi2ModelExchange (0) or fmi2CoSimulation (1) but it was {other}"
        )),
    }
}

/// Creates a Model Exchange or Co-Simulation instance of the model whose GUID is
/// `fmuGUID`; NULL on failure, after logging why (when there is a logger). The status
/// categories are on from the start, whatever `loggingOn` says.
///
/// # Safety
/// FMI 2.0 calling conventions: strings are NULL or NUL-terminated, `functions` is
/// NULL or points to a callbacks struct that outlives the instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    _loggingOn: fmi2Boolean,
) -> fmi2Component {
    // Without the callbacks there is no logger to say why; NULL is all we can do.
    let Some(functions) = (unsafe { functions.as_ref() }) else {
        return ptr::null_mut();
    };
    let name = unsafe { text(instanceName) }.unwrap_or_default();
    let logger = || Logger::fmi2(functions.logger, functions.componentEnvironment, &name, log::STATUS);
    instantiate::<Fmi2>("fmi2Instantiate", logger, || {
        instance_name(&name)?;
        let interface = interface_of(fmuType)?;
        let model = model_of("fmuGUID", unsafe { text(fmuGUID) })?;
        let log = logger();
        let location = unsafe { text(fmuResourceLocation) };
        let resources = resources::from_fmi2_uri(location.as_deref()).unwrap_or_else(|warning| {
            log.status(Status::Warning, &format!("fmi2Instantiate: {warning}"));
            None
        });
        new_instance::<Fmi2>(model, interface, log, resources)
    })
}

/// Frees an instance (NULL is ignored).
///
/// # Safety
/// `c` is NULL or a live instance, which is dangling afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    unsafe { free(c, F::FreeInstance) }
}

/// Tolerance (relative, for our integrator), start time \[s\] and stop time \[s\].
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    let tolerance = (toleranceDefined != fmi2False, tolerance);
    let stop = (stopTimeDefined != fmi2False, stopTime);
    unsafe {
        call(c, F::SetupExperiment, |comp| {
            lifecycle::setup_experiment(comp, tolerance, startTime, stop)
        })
    }
}

/// Enters initialization mode.
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(c, F::EnterInitializationMode, |comp| {
            comp.enter(State::InitializationMode)
        })
    }
}

/// Checks and applies the parameters and the initial state; Co-Simulation goes on
/// to stepComplete, Model Exchange to event mode.
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(c, F::ExitInitializationMode, |comp| {
            lifecycle::exit_initialization_mode(comp)?;
            comp.instance.log.debug(log::Category::Events, || {
                format!("fmi2ExitInitializationMode: ready at t = {:?} s", comp.instance.time())
            });
            OK
        })
    }
}

/// Ends the simulation; values stay readable.
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe { call(c, F::Terminate, |comp| comp.enter(State::Terminated)) }
}

/// Back to the state right after fmi2Instantiate, with every variable at its default.
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe { call(c, F::Reset, lifecycle::reset) }
}

// ---------------------------------------------------------------- get and set

/// Reads Real variables by value reference.
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, F::GetReal, |comp| {
            values::get_real(comp, (vr, nvr, "vr"), (value, nvr, "value"))
        })
    }
}

/// Reads Integer variables by value reference.
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        call(c, F::GetInteger, |comp| {
            values::get_integer(comp, (vr, nvr, "vr"), (value, nvr, "value"))
        })
    }
}

/// Reads Boolean variables by value reference (fmi2True or fmi2False).
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call(c, F::GetBoolean, |comp| {
            values::get_boolean(comp, (vr, nvr, "vr"), (value, nvr, "value"))
        })
    }
}

/// String variables: none, so only an empty request succeeds.
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    unsafe {
        call(c, F::GetString, |comp| {
            values::get_none(comp, (vr, nvr, "vr"), (value, nvr, "value"), "String")
        })
    }
}

/// Writes Real variables by value reference, all or none; which ones may be set
/// depends on the state and the variable ([`super::legality::settable_in`]).
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, F::SetReal, |comp| {
            values::set_real(comp, (vr, nvr, "vr"), (value, nvr, "value"))
        })
    }
}

/// Writes Integer variables by value reference, all or none.
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    unsafe {
        call(c, F::SetInteger, |comp| {
            values::set_integer(comp, (vr, nvr, "vr"), (value, nvr, "value"))
        })
    }
}

/// Writes Boolean variables by value reference, all or none (any nonzero is true).
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    unsafe {
        call(c, F::SetBoolean, |comp| {
            values::set_boolean(comp, (vr, nvr, "vr"), (value, nvr, "value"))
        })
    }
}

/// String variables: none, so only an empty request succeeds.
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    unsafe {
        call(c, F::SetString, |comp| {
            values::set_none(comp, (vr, nvr, "vr"), (value, nvr, "value"), "String")
        })
    }
}

// ---------------------------------------------------------------- FMU state

crate::fmu_state_functions! {
    fmi2Component => fmi2Status, fmi2Byte;
    fmi2GetFMUstate = F::GetFMUstate, fmi2SetFMUstate = F::SetFMUstate, fmi2FreeFMUstate = F::FreeFMUstate,
    fmi2SerializedFMUstateSize = F::SerializedFMUstateSize, fmi2SerializeFMUstate = F::SerializeFMUstate,
    fmi2DeSerializeFMUstate = F::DeSerializeFMUstate,
}

// ---------------------------------------------------------------- derivatives

/// dvUnknown = J dvKnown, with J the exact Jacobian (dual numbers) of the unknowns
/// (state derivatives, outputs, states) with respect to the knowns (states, inputs).
///
/// # Safety
/// `c` is NULL or a live instance; the arrays hold `nUnknown` and `nKnown` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let (unknowns, knowns) = (
        (vUnknown_ref, nUnknown, "vUnknown_ref"),
        (vKnown_ref, nKnown, "vKnown_ref"),
    );
    let (seed, sensitivity) = ((dvKnown, nKnown, "dvKnown"), (dvUnknown, nUnknown, "dvUnknown"));
    unsafe {
        call(c, F::GetDirectionalDerivative, |comp| {
            solver::partial_derivatives(comp, unknowns, knowns, seed, sensitivity, false)
        })
    }
}
