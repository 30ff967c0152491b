//! The 34 functions of FMI 2.0 co-simulation, each a thin shell: NULL checks,
//! [`call`] (catch_unwind, legality guard, status), then one call into
//! [`Instance`]. All of them are exported, including the ones this FMU does not
//! support, because importers resolve every symbol when they load the binary.

#![allow(non_snake_case)]

use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use super::shell::{Outcome, call, input, non_null, output, panic_message};
use super::types::*;
use attitude::model::VariableType;
use crate::fmu_state::FmuState;
use crate::guid::guid;
use crate::instance::Instance;
use crate::legality::*;
use crate::log::{CATEGORIES, Logger};
use crate::snapshot;

use fmi2Status::{fmi2Discard, fmi2OK};

const OK: Outcome = Ok(fmi2OK);

/// A C string argument as text ("" for NULL, which callers check where it matters).
///
/// # Safety
/// A non-NULL `s` must be NUL-terminated.
unsafe fn text(s: fmi2String) -> String {
    if s.is_null() { String::new() } else { unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned() }
}

/// Checks that a model without variables of type `kind` is asked for none.
fn no_variables(vr: &[fmi2ValueReference], kind: &str) -> Outcome {
    match vr.first() {
        None => OK,
        Some(v) => Err(format!("expected no value references because the model has no {kind} variables but vr[0] was {v}.")),
    }
}

// ---------------------------------------------------------------- inquiry

/// `"default"`: the standard's type definitions are used.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `"2.0"`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// Turns debug logging on or off, for all categories (`nCategories` = 0) or the given ones.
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
        call(c, MASK_fmi2SetDebugLogging, "fmi2SetDebugLogging", |inst| {
            let given = input(categories, nCategories, "categories")?;
            let mut names = Vec::with_capacity(given.len());
            for (k, s) in given.iter().enumerate() {
                if s.is_null() {
                    return Err(format!("expected a category name in categories[{k}] but it was NULL."));
                }
                let name = text(*s);
                if !CATEGORIES.iter().any(|(c, _)| c.to_bytes() == name.as_bytes()) {
                    let known: Vec<_> = CATEGORIES.iter().map(|(c, _)| c.to_string_lossy()).collect();
                    return Err(format!("expected a category among {} but categories[{k}] was {name:?}.", known.join(", ")));
                }
                names.push(name);
            }
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            inst.log.set_debug_logging(loggingOn != fmi2False, (!names.is_empty()).then_some(names.as_slice()));
            OK
        })
    }
}

// ---------------------------------------------------------------- lifecycle

/// Creates an instance of the catalog model whose GUID is `fmuGUID`; NULL on failure,
/// after logging why (when there is a logger to log to).
///
/// # Safety
/// FMI 2.0 calling conventions: strings are NULL or NUL-terminated, `functions` is
/// NULL or points to a callbacks struct that outlives the instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    _fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    // Without the callbacks there is no logger to say why; NULL is all we can do.
    let Some(functions) = (unsafe { functions.as_ref() }) else { return ptr::null_mut() };
    let name = unsafe { text(instanceName) };
    let log = Logger::new(functions.logger, functions.componentEnvironment, &name, loggingOn != fmi2False);
    let made = catch_unwind(AssertUnwindSafe(|| -> Result<Instance, String> {
        if instanceName.is_null() || name.is_empty() {
            return Err("expected a non-empty instanceName but it was NULL or empty.".to_string());
        }
        if fmuType != fmi2CoSimulation {
            return Err(format!("expected fmuType = fmi2CoSimulation ({fmi2CoSimulation}) but it was {fmuType}: this FMU provides co-simulation only."));
        }
        if fmuGUID.is_null() {
            return Err("expected an fmuGUID but it was NULL.".to_string());
        }
        let wanted = unsafe { text(fmuGUID) };
        let catalog = attitude::models::CATALOG;
        let Some(entry) = catalog.iter().find(|e| guid(e.description) == wanted) else {
            let known: Vec<String> = catalog.iter().map(|e| format!("{} for {}", guid(e.description), e.description.name)).collect();
            return Err(format!("expected fmuGUID to be one of {} but it was {wanted}.", known.join(", ")));
        };
        Instance::new(*entry, wanted, Logger::new(functions.logger, functions.componentEnvironment, &name, loggingOn != fmi2False))
    }));
    match made {
        Ok(Ok(instance)) => {
            instance.log.debug(|| format!("fmi2Instantiate: instance of {} created.", instance.description().name));
            Box::into_raw(Box::new(instance)).cast()
        }
        Ok(Err(sentence)) => {
            log.error(&format!("fmi2Instantiate: {sentence}"));
            ptr::null_mut()
        }
        Err(payload) => {
            log.fatal(&format!("fmi2Instantiate panicked ({}).", panic_message(payload.as_ref()).replace(". ", "; ")));
            ptr::null_mut()
        }
    }
}

/// Frees an instance (NULL is ignored).
///
/// # Safety
/// `c` is NULL or a live instance, which is dangling afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let mut free = false;
    unsafe {
        call(c, MASK_fmi2FreeInstance, "fmi2FreeInstance", |_| {
            free = true;
            OK
        })
    };
    if free {
        // SAFETY: c is a live instance (call returned through the body) and nothing borrows it.
        let instance = unsafe { Box::from_raw(c.cast::<Instance>()) };
        let _ = catch_unwind(AssertUnwindSafe(move || drop(instance)));
    }
}

/// Tolerance (relative, for the integrator), start time [s] and stop time [s].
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
    unsafe {
        call(c, MASK_fmi2SetupExperiment, "fmi2SetupExperiment", |inst| {
            let tolerance = (toleranceDefined != fmi2False).then_some(tolerance);
            let stop = (stopTimeDefined != fmi2False).then_some(stopTime);
            inst.setup_experiment(tolerance, startTime, stop)?;
            inst.log.debug(|| format!("fmi2SetupExperiment: tolerance {tolerance:?}, start {startTime:?} s, stop {stop:?} s."));
            OK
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
        call(c, MASK_fmi2EnterInitializationMode, "fmi2EnterInitializationMode", |inst| {
            inst.state = State::InitializationMode;
            OK
        })
    }
}

/// Checks and applies the parameters and the initial state, then steps may begin.
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2ExitInitializationMode, "fmi2ExitInitializationMode", |inst| {
            inst.exit_initialization_mode()?;
            inst.state = State::StepComplete;
            inst.log.debug(|| format!("fmi2ExitInitializationMode: ready at t = {:?} s.", inst.time()));
            OK
        })
    }
}

/// Ends the simulation; only Get, state and Reset/Free calls remain.
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2Terminate, "fmi2Terminate", |inst| {
            inst.state = State::Terminated;
            OK
        })
    }
}

/// Back to the state right after fmi2Instantiate, with every variable at its default.
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    unsafe { call(c, MASK_fmi2Reset, "fmi2Reset", |inst| inst.reset().map(|()| fmi2OK)) }
}

// ---------------------------------------------------------------- get and set

/// Reads Real variables by value reference.
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2GetReal, "fmi2GetReal", |inst| {
            let vr = input(vr, nvr, "vr")?;
            let value = output(value, nvr, "value")?;
            inst.get_real(vr, value).map(|()| fmi2OK)
        })
    }
}

/// Reads Integer variables by value reference.
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2GetInteger, "fmi2GetInteger", |inst| {
            let vr = input(vr, nvr, "vr")?;
            let value = output(value, nvr, "value")?;
            inst.get(vr, VariableType::Integer, |k, v| value[k] = v as fmi2Integer).map(|()| fmi2OK)
        })
    }
}

/// Reads Boolean variables by value reference.
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2GetBoolean, "fmi2GetBoolean", |inst| {
            let vr = input(vr, nvr, "vr")?;
            let value = output(value, nvr, "value")?;
            inst.get(vr, VariableType::Boolean, |k, v| value[k] = if v != 0.0 { fmi2True } else { fmi2False }).map(|()| fmi2OK)
        })
    }
}

/// No String variables: only an empty request succeeds.
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2GetString, "fmi2GetString", |_| {
            output(value, nvr, "value")?;
            no_variables(input(vr, nvr, "vr")?, "String")
        })
    }
}

/// Writes Real variables by value reference, all or none; which ones may be set
/// depends on the state and the variable's causality ([`settable_in`]).
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2SetReal, "fmi2SetReal", |inst| {
            let vr = input(vr, nvr, "vr")?;
            let value = input(value, nvr, "value")?;
            inst.set_real(vr, value).map(|()| fmi2OK)
        })
    }
}

/// Writes Integer variables by value reference, all or none (see [`fmi2SetReal`]).
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2SetInteger, "fmi2SetInteger", |inst| {
            let vr = input(vr, nvr, "vr")?;
            let value = input(value, nvr, "value")?;
            inst.set(vr, VariableType::Integer, |k| f64::from(value[k])).map(|()| fmi2OK)
        })
    }
}

/// Writes Boolean variables by value reference, all or none (see [`fmi2SetReal`]);
/// any nonzero fmi2Boolean is true.
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2SetBoolean, "fmi2SetBoolean", |inst| {
            let vr = input(vr, nvr, "vr")?;
            let value = input(value, nvr, "value")?;
            inst.set(vr, VariableType::Boolean, |k| if value[k] != fmi2False { 1.0 } else { 0.0 }).map(|()| fmi2OK)
        })
    }
}

/// No String variables: only an empty request succeeds.
///
/// # Safety
/// `c` is NULL or a live instance; `vr` and `value` hold `nvr` elements each.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2SetString, "fmi2SetString", |_| {
            input(value, nvr, "value")?;
            no_variables(input(vr, nvr, "vr")?, "String")
        })
    }
}

// ---------------------------------------------------------------- FMU state

/// Saves the instance into `*FMUstate` (a new state if it is NULL, else overwriting it).
///
/// # Safety
/// `c` is NULL or a live instance; `FMUstate` is NULL or valid, `*FMUstate` NULL or ours.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2GetFMUstate, "fmi2GetFMUstate", |inst| {
            let slot = non_null(FMUstate, "FMUstate pointer")?;
            let saved = inst.save();
            if slot.is_null() {
                *slot = FmuState::into_raw(inst.guid().to_string(), saved);
            } else {
                let state = FmuState::from_raw(*slot).ok_or("expected *FMUstate to be NULL or a state from this FMU but it was neither.")?;
                state.guid = inst.guid().to_string();
                state.saved = saved;
            }
            OK
        })
    }
}

/// Restores a state saved by fmi2GetFMUstate or fmi2DeSerializeFMUstate.
///
/// # Safety
/// `c` is NULL or a live instance; `FMUstate` is NULL or ours.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2SetFMUstate, "fmi2SetFMUstate", |inst| {
            let state = FmuState::from_raw(FMUstate).ok_or("expected an FMUstate from this FMU but it was NULL or foreign.")?;
            if state.guid != inst.guid() {
                return Err(format!("expected an FMUstate of the model with GUID {} but it is of {}.", inst.guid(), state.guid));
            }
            inst.restore(&state.saved).map(|()| fmi2OK)
        })
    }
}

/// Frees `*FMUstate` and sets it to NULL (a NULL `*FMUstate` is ignored).
///
/// # Safety
/// `c` is NULL or a live instance; `FMUstate` is NULL or valid, `*FMUstate` NULL or ours.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2FreeFMUstate, "fmi2FreeFMUstate", |_| {
            let slot = non_null(FMUstate, "FMUstate pointer")?;
            if slot.is_null() {
                return OK;
            }
            FmuState::from_raw(*slot).ok_or("expected *FMUstate to be NULL or a state from this FMU but it was neither.")?;
            FmuState::free(*slot);
            *slot = ptr::null_mut();
            OK
        })
    }
}

/// Size [bytes] of the serialized form of `FMUstate`.
///
/// # Safety
/// `c` is NULL or a live instance; `FMUstate` NULL or ours; `size` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: fmi2Component, FMUstate: fmi2FMUstate, size: *mut usize) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2SerializedFMUstateSize, "fmi2SerializedFMUstateSize", |_| {
            let state = FmuState::from_raw(FMUstate).ok_or("expected an FMUstate from this FMU but it was NULL or foreign.")?;
            let size = non_null(size, "size pointer")?;
            *size = snapshot::serialize(&state.guid, &state.saved)?.len();
            OK
        })
    }
}

/// Writes the serialized form of `FMUstate`; `size` must be what
/// fmi2SerializedFMUstateSize returned.
///
/// # Safety
/// `c` is NULL or a live instance; `FMUstate` NULL or ours; `serializedState` holds `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate, serializedState: *mut fmi2Byte, size: usize) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2SerializeFMUstate, "fmi2SerializeFMUstate", |_| {
            let state = FmuState::from_raw(FMUstate).ok_or("expected an FMUstate from this FMU but it was NULL or foreign.")?;
            let bytes = snapshot::serialize(&state.guid, &state.saved)?;
            if size != bytes.len() {
                return Err(format!("expected size = {} bytes (fmi2SerializedFMUstateSize) but it was {size}.", bytes.len()));
            }
            let out = output(serializedState.cast::<u8>(), size, "serializedState")?;
            out.copy_from_slice(&bytes);
            OK
        })
    }
}

/// Reads a serialized state into `*FMUstate` (new if NULL, else overwritten); it can
/// then be restored with fmi2SetFMUstate, also into a freshly instantiated instance.
///
/// # Safety
/// `c` is NULL or a live instance; `serializedState` holds `size` bytes; `FMUstate`
/// is NULL or valid, `*FMUstate` NULL or ours.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2DeSerializeFMUstate, "fmi2DeSerializeFMUstate", |inst| {
            let bytes = input(serializedState.cast::<u8>(), size, "serializedState")?;
            let slot = non_null(FMUstate, "FMUstate pointer")?;
            let saved = snapshot::deserialize(inst.guid(), bytes)?;
            inst.check_saved(&saved)?;
            if slot.is_null() {
                *slot = FmuState::into_raw(inst.guid().to_string(), saved);
            } else {
                let state = FmuState::from_raw(*slot).ok_or("expected *FMUstate to be NULL or a state from this FMU but it was neither.")?;
                state.guid = inst.guid().to_string();
                state.saved = saved;
            }
            OK
        })
    }
}

// ---------------------------------------------------------------- not provided

/// Not provided (`providesDirectionalDerivative="false"`).
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2GetDirectionalDerivative, "fmi2GetDirectionalDerivative", |_| {
            Err("directional derivatives are not provided (providesDirectionalDerivative=\"false\").".to_string())
        })
    }
}

/// Not provided (`canInterpolateInputs="false"`).
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2SetRealInputDerivatives, "fmi2SetRealInputDerivatives", |_| {
            Err("input derivatives are not supported (canInterpolateInputs=\"false\"): inputs are held over each step.".to_string())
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
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives", |_| {
            Err("output derivatives are not provided (maxOutputDerivativeOrder=\"0\").".to_string())
        })
    }
}

// ---------------------------------------------------------------- stepping

/// Integrates from `currentCommunicationPoint` (which must be the instance time)
/// exactly to `currentCommunicationPoint + communicationStepSize` [s].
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
        call(c, MASK_fmi2DoStep, "fmi2DoStep", |inst| {
            inst.do_step(currentCommunicationPoint, communicationStepSize).map(|()| fmi2OK)
        })
    }
}

/// Steps are synchronous, so there is never one to cancel (legal in StepInProgress only).
///
/// # Safety
/// `c` is NULL or a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2CancelStep, "fmi2CancelStep", |_| {
            Err("asynchronous steps are not supported (canRunAsynchronuously=\"false\").".to_string())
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
        call(c, MASK_fmi2GetStatus, "fmi2GetStatus", |inst| {
            non_null(value, "value pointer")?;
            inst.log.debug(|| format!("fmi2GetStatus: status kind {s} is not provided."));
            Ok(fmi2Discard)
        })
    }
}

/// fmi2LastSuccessfulTime: the instance time [s]; any other kind: fmi2Discard.
///
/// # Safety
/// `c` is NULL or a live instance; `value` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2GetRealStatus, "fmi2GetRealStatus", |inst| {
            let value = non_null(value, "value pointer")?;
            if s == fmi2LastSuccessfulTime {
                *value = inst.time();
                OK
            } else {
                inst.log.debug(|| format!("fmi2GetRealStatus: status kind {s} is not provided."));
                Ok(fmi2Discard)
            }
        })
    }
}

/// No Integer status is provided: fmi2Discard.
///
/// # Safety
/// `c` is NULL or a live instance; `value` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2GetIntegerStatus, "fmi2GetIntegerStatus", |inst| {
            non_null(value, "value pointer")?;
            inst.log.debug(|| format!("fmi2GetIntegerStatus: status kind {s} is not provided."));
            Ok(fmi2Discard)
        })
    }
}

/// fmi2Terminated: false (the slave never asks to stop); any other kind: fmi2Discard.
///
/// # Safety
/// `c` is NULL or a live instance; `value` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2GetBooleanStatus, "fmi2GetBooleanStatus", |inst| {
            let value = non_null(value, "value pointer")?;
            if s == fmi2Terminated {
                *value = fmi2False;
                OK
            } else {
                inst.log.debug(|| format!("fmi2GetBooleanStatus: status kind {s} is not provided."));
                Ok(fmi2Discard)
            }
        })
    }
}

/// No String status is provided: fmi2Discard.
///
/// # Safety
/// `c` is NULL or a live instance; `value` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status {
    unsafe {
        call(c, MASK_fmi2GetStringStatus, "fmi2GetStringStatus", |inst| {
            non_null(value, "value pointer")?;
            inst.log.debug(|| format!("fmi2GetStringStatus: status kind {s} is not provided."));
            Ok(fmi2Discard)
        })
    }
}

/// The names of every exported FMI 2.0 co-simulation function (34), for tests and tools.
pub const FUNCTION_NAMES: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];
