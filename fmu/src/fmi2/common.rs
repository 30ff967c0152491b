//! The 25 functions FMI 2.0 shares between Model Exchange and Co-Simulation, each a
//! thin shell: NULL checks, [`call`] (catch_unwind, legality guard, status), then
//! one call into the instance.

#![allow(non_snake_case, non_upper_case_globals)]

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use attitude::model::VariableType;

use super::legality::{Function, State, may_set};
use super::shell::{Component, call, input, non_null, output, panic_message};
use super::types::*;
use crate::catalog;
use crate::ffi::{category_mask, text};
use crate::fmu_state::{FmuState, Saved};
use crate::instance::Instance;
use crate::interface::Interface;
use crate::log::{self, Category, Logger};
use crate::resources;
use crate::snapshot;
use crate::status::{Failure, OK, Outcome, Status};
use crate::variables::Layout;

/// The standard's number in saved FMU states.
pub const STANDARD: u32 = 2;

/// The value-reference layout of a model in FMI 2.0 (no `time` variable).
pub fn layout(d: &'static attitude::ModelDescription) -> Layout {
    Layout {
        description: d,
        with_time: false,
    }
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
        call(c, Function::SetDebugLogging, |comp| {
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

/// Creates a Model Exchange or Co-Simulation instance of the model whose GUID is
/// `fmuGUID`; NULL on failure, after logging why (when there is a logger).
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
    let made = catch_unwind(AssertUnwindSafe(|| -> Result<Component, String> {
        if name.trim().is_empty() {
            return Err("expected a non-empty instanceName but it was NULL or blank.".to_string());
        }
        let interface = match fmuType {
            fmi2ModelExchange => Interface::ModelExchange,
            fmi2CoSimulation => Interface::CoSimulation,
            other => {
                return Err(format!(
                    "expected fmuType = fmi2ModelExchange (0) or fmi2CoSimulation (1) but it was {other}."
                ));
            }
        };
        let wanted = unsafe { text(fmuGUID) }.ok_or("expected an fmuGUID but it was NULL.")?;
        let entry = catalog::find_by_token(&wanted).ok_or_else(|| {
            format!(
                "expected fmuGUID to be {} but it was {wanted}.",
                catalog::known_tokens()
            )
        })?;
        let log = logger();
        let location = unsafe { text(fmuResourceLocation) };
        let resources = resources::from_fmi2_uri(location.as_deref()).unwrap_or_else(|warning| {
            log.status(Status::Warning, &format!("fmi2Instantiate: {warning}"));
            None
        });
        let instance = Instance::new(entry, layout(entry.description), wanted, interface, log, resources)?;
        Ok(Component {
            state: State::Instantiated,
            set_since_step: false,
            instance,
        })
    }));
    match made {
        Ok(Ok(comp)) => {
            comp.instance.log.debug(Category::Events, || {
                format!(
                    "fmi2Instantiate: {:?} instance of {} created; resources at {:?}.",
                    comp.instance.interface,
                    comp.instance.description().name,
                    comp.instance.resources()
                )
            });
            Box::into_raw(Box::new(comp)).cast()
        }
        Ok(Err(sentence)) => {
            logger().status(Status::Error, &format!("fmi2Instantiate: {sentence}"));
            ptr::null_mut()
        }
        Err(payload) => {
            logger().status(
                Status::Fatal,
                &format!(
                    "fmi2Instantiate panicked ({}).",
                    panic_message(payload.as_ref()).replace(". ", "; ")
                ),
            );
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
        call(c, Function::FreeInstance, |_| {
            free = true;
            OK
        })
    };
    if free {
        // SAFETY: c is a live instance (call ran the body) and nothing borrows it.
        let comp = unsafe { Box::from_raw(c.cast::<Component>()) };
        let _ = catch_unwind(AssertUnwindSafe(move || drop(comp)));
    }
}

/// Tolerance (relative, for our integrator), start time [s] and stop time [s].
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
        call(c, Function::SetupExperiment, |comp| {
            let tolerance = (toleranceDefined != fmi2False).then_some(tolerance);
            let stop = (stopTimeDefined != fmi2False).then_some(stopTime);
            comp.instance.setup_experiment(tolerance, startTime, stop)?;
            comp.instance.log.debug(Category::Events, || {
                format!("fmi2SetupExperiment: tolerance {tolerance:?}, start {startTime:?} s, stop {stop:?} s.")
            });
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
        call(c, Function::EnterInitializationMode, |comp| {
            comp.state = State::InitializationMode;
            OK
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
        call(c, Function::ExitInitializationMode, |comp| {
            comp.instance.exit_initialization_mode()?;
            comp.state = match comp.instance.interface {
                Interface::CoSimulation => State::StepComplete,
                Interface::ModelExchange => State::EventMode,
            };
            comp.set_since_step = false;
            comp.instance.log.debug(Category::Events, || {
                format!("fmi2ExitInitializationMode: ready at t = {:?} s.", comp.instance.time())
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
    unsafe {
        call(c, Function::Terminate, |comp| {
            comp.state = State::Terminated;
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
    unsafe {
        call(c, Function::Reset, |comp| {
            comp.instance.reset()?;
            comp.state = State::Instantiated;
            comp.set_since_step = false;
            OK
        })
    }
}

// ---------------------------------------------------------------- get and set

/// In stepComplete a Get directly after a Set (without fmi2DoStep) is illegal.
fn check_get_after_set(comp: &Component, function: &str) -> Result<(), String> {
    if comp.state == State::StepComplete && comp.set_since_step {
        return Err(format!(
            "{function} right after a Set is not allowed in state StepComplete; expected an fmi2DoStep in between."
        ));
    }
    Ok(())
}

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
        call(c, Function::GetReal, |comp| {
            let vr = input(vr, nvr, "vr")?;
            let value = output(value, nvr, "value")?;
            check_get_after_set(comp, "fmi2GetReal")?;
            comp.instance.get(vr, VariableType::Real, |k, v| value[k] = v)?;
            OK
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
        call(c, Function::GetInteger, |comp| {
            let vr = input(vr, nvr, "vr")?;
            let value = output(value, nvr, "value")?;
            check_get_after_set(comp, "fmi2GetInteger")?;
            // An Integer variable holds an integral value within i32 (checked when set).
            comp.instance
                .get(vr, VariableType::Integer, |k, v| value[k] = v as fmi2Integer)?;
            OK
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
        call(c, Function::GetBoolean, |comp| {
            let vr = input(vr, nvr, "vr")?;
            let value = output(value, nvr, "value")?;
            check_get_after_set(comp, "fmi2GetBoolean")?;
            comp.instance.get(vr, VariableType::Boolean, |k, v| {
                value[k] = if v != 0.0 { fmi2True } else { fmi2False }
            })?;
            OK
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
        call(c, Function::GetString, |comp| {
            output(value, nvr, "value")?;
            check_get_after_set(comp, "fmi2GetString")?;
            no_strings(comp, input(vr, nvr, "vr")?)
        })
    }
}

/// Writes variables of type `ty`, all or none, by the rules of the current state.
fn set(comp: &mut Component, vr: &[fmi2ValueReference], ty: VariableType, value: impl Fn(usize) -> f64) -> Outcome {
    let (state, layout) = (comp.state, *comp.instance.layout());
    comp.instance
        .set(vr, ty, value, |slot| may_set(slot, layout.continuous(slot), state))?;
    comp.set_since_step |= state == State::StepComplete && !vr.is_empty();
    OK
}

/// Writes Real variables by value reference, all or none; which ones may be set
/// depends on the state and the variable ([`may_set`]).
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
        call(c, Function::SetReal, |comp| {
            let vr = input(vr, nvr, "vr")?;
            let value = input(value, nvr, "value")?;
            set(comp, vr, VariableType::Real, |k| value[k])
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
        call(c, Function::SetInteger, |comp| {
            let vr = input(vr, nvr, "vr")?;
            let value = input(value, nvr, "value")?;
            set(comp, vr, VariableType::Integer, |k| f64::from(value[k]))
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
        call(c, Function::SetBoolean, |comp| {
            let vr = input(vr, nvr, "vr")?;
            let value = input(value, nvr, "value")?;
            set(comp, vr, VariableType::Boolean, |k| {
                if value[k] != fmi2False { 1.0 } else { 0.0 }
            })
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
        call(c, Function::SetString, |comp| {
            input(value, nvr, "value")?;
            no_strings(comp, input(vr, nvr, "vr")?)
        })
    }
}

/// No variable is a String: a non-empty request is refused with the variable it names.
fn no_strings(comp: &Component, vr: &[fmi2ValueReference]) -> Outcome {
    let Some(k) = (0..vr.len()).next() else { return OK };
    let slot = comp.instance.slot(vr, k)?;
    let l = comp.instance.layout();
    Err(Failure::error(format!(
        "expected a String variable but {} (vr {}) is {}.",
        l.name(slot),
        vr[k],
        l.ty(slot).name()
    )))
}

// ---------------------------------------------------------------- FMU state

/// The states a saved FMU state may put an instance back in: every state where
/// fmi2GetFMUstate may be called (one saved in the error state restores into it).
const RESTORABLE: u32 = State::Error as u32
    | State::Instantiated as u32
    | State::InitializationMode as u32
    | State::EventMode as u32
    | State::ContinuousTimeMode as u32
    | State::StepComplete as u32
    | State::StepFailed as u32
    | State::Terminated as u32;

fn save(comp: &Component) -> Saved {
    comp.instance.save(STANDARD, comp.state as u32, comp.set_since_step)
}

/// Checks every field of a saved state against this instance; returns its state.
fn check(comp: &Component, saved: &Saved) -> Result<State, String> {
    let state = State::from_bits(saved.machine_state)
        .filter(|s| *s as u32 & RESTORABLE != 0)
        .ok_or_else(|| {
            format!(
                "expected an FMU state saved in {} but its state bits were {:#x}.",
                super::legality::describe(RESTORABLE),
                saved.machine_state
            )
        })?;
    comp.instance.check_saved(saved, STANDARD)?;
    Ok(state)
}

/// Saves the instance into `*FMUstate` (a new state if it is NULL, else overwriting it).
///
/// # Safety
/// `c` is NULL or a live instance; `FMUstate` is NULL or valid, `*FMUstate` NULL or ours.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        call(c, Function::GetFMUstate, |comp| {
            let slot = non_null(FMUstate, "FMUstate pointer")?;
            FmuState::store(slot, comp.instance.guid(), save(comp))?;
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
        call(c, Function::SetFMUstate, |comp| {
            let state =
                FmuState::from_raw(FMUstate).ok_or("expected an FMUstate of this FMU but it was NULL or foreign.")?;
            if state.guid != comp.instance.guid() {
                return Err(format!(
                    "expected an FMUstate of the model with GUID {} but it is of {}.",
                    comp.instance.guid(),
                    state.guid
                )
                .into());
            }
            let machine = check(comp, &state.saved)?;
            comp.instance.restore(&state.saved, STANDARD)?;
            comp.state = machine;
            comp.set_since_step = state.saved.set_since_step;
            OK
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
        call(c, Function::FreeFMUstate, |_| {
            let slot = non_null(FMUstate, "FMUstate pointer")?;
            if slot.is_null() {
                return OK;
            }
            FmuState::from_raw(*slot)
                .ok_or("expected *FMUstate to be NULL or a state of this FMU but it was neither.")?;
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
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe {
        call(c, Function::SerializedFMUstateSize, |_| {
            let state =
                FmuState::from_raw(FMUstate).ok_or("expected an FMUstate of this FMU but it was NULL or foreign.")?;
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
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe {
        call(c, Function::SerializeFMUstate, |_| {
            let state =
                FmuState::from_raw(FMUstate).ok_or("expected an FMUstate of this FMU but it was NULL or foreign.")?;
            let bytes = snapshot::serialize(&state.guid, &state.saved)?;
            if size != bytes.len() {
                return Err(format!(
                    "expected size = {} bytes (fmi2SerializedFMUstateSize) but it was {size}.",
                    bytes.len()
                )
                .into());
            }
            output(serializedState.cast::<u8>(), size, "serializedState")?.copy_from_slice(&bytes);
            OK
        })
    }
}

/// Reads a serialized state into `*FMUstate` (new if NULL, else overwritten), after
/// checking every field of it; it can then be restored with fmi2SetFMUstate, also
/// into a freshly instantiated instance.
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
        call(c, Function::DeSerializeFMUstate, |comp| {
            let bytes = input(serializedState.cast::<u8>(), size, "serializedState")?;
            let slot = non_null(FMUstate, "FMUstate pointer")?;
            let saved = snapshot::deserialize(comp.instance.guid(), bytes)?;
            check(comp, &saved)?;
            FmuState::store(slot, comp.instance.guid(), saved)?;
            OK
        })
    }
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
    unsafe {
        call(c, Function::GetDirectionalDerivative, |comp| {
            let unknowns = input(vUnknown_ref, nUnknown, "vUnknown_ref")?;
            let knowns = input(vKnown_ref, nKnown, "vKnown_ref")?;
            let seed = input(dvKnown, nKnown, "dvKnown")?;
            let out = output(dvUnknown, nUnknown, "dvUnknown")?;
            comp.instance.partial_derivatives(unknowns, knowns, seed, out, false)?;
            OK
        })
    }
}
