//! The FMI 3.0 functions every interface has: inquiry, logging, instantiation,
//! lifecycle, FMU state, partial derivatives and dependencies, configuration.

#![allow(non_snake_case)]

use std::ffi::c_char;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use super::legality::{Function, State};
use super::shell::{Component, call, panic_message};
use super::types::*;
use crate::catalog;
use crate::ffi::{category_mask, input, non_null, output, text};
use crate::fmu_state::{FmuState, Saved};
use crate::instance::Instance;
use crate::interface::Interface;
use crate::log::{self, Category, Logger};
use crate::resources;
use crate::snapshot;
use crate::status::{OK, Status};
use crate::variables::{Layout, Slot};

/// The standard's number in saved FMU states.
pub const STANDARD: u32 = 3;

/// The value-reference layout of a model in FMI 3.0 (with `time` last).
pub fn layout(d: &'static attitude::ModelDescription) -> Layout {
    Layout {
        description: d,
        with_time: true,
    }
}

/// `"3.0"`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// Enables (`loggingOn`) or disables the given categories, or all of them for
/// `nCategories` = 0. Debug categories (logEvents, logSteps) log only once enabled
/// here; `loggingOn` at instantiation enables the status categories.
///
/// # Safety
/// `instance` is NULL or live; `categories` holds `nCategories` strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    unsafe {
        call(instance, Function::SetDebugLogging, |comp| {
            let given = if nCategories == 0 {
                log::ALL
            } else {
                category_mask(categories, nCategories)?
            };
            let log = &mut comp.instance.log;
            let enabled = log.enabled();
            log.set_enabled(if loggingOn != fmi3False {
                enabled | given
            } else {
                enabled & !given
            });
            OK
        })
    }
}

/// What the three instantiation functions share. `extra` is the interface's own
/// argument check.
#[allow(clippy::too_many_arguments)] // the standard's own arguments, passed on as it names them
unsafe fn instantiate(
    function: &str,
    interface: Interface,
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    extra: impl FnOnce() -> Result<(), String>,
) -> fmi3Instance {
    let name = unsafe { text(instanceName) }.unwrap_or_default();
    let enabled = if loggingOn != fmi3False { log::STATUS } else { 0 };
    let logger = || Logger::fmi3(logMessage, instanceEnvironment, &name, enabled);
    let made = catch_unwind(AssertUnwindSafe(|| -> Result<Component, String> {
        if name.trim().is_empty() {
            return Err("expected a non-empty instanceName but it was NULL or blank.".to_string());
        }
        let token = unsafe { text(instantiationToken) }.ok_or("expected an instantiationToken but it was NULL.")?;
        let entry = catalog::find_by_token(&token).ok_or_else(|| {
            format!(
                "expected instantiationToken to be {} but it was {token}.",
                catalog::known_tokens()
            )
        })?;
        extra()?;
        let resources = resources::from_fmi3_path(unsafe { text(resourcePath) }.as_deref());
        let instance = Instance::new(entry, layout(entry.description), token, interface, logger(), resources)?;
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
                    "{function}: instance of {} created; resources at {:?}.",
                    comp.instance.description().name,
                    comp.instance.resources()
                )
            });
            Box::into_raw(Box::new(comp)).cast()
        }
        Ok(Err(sentence)) => {
            logger().status(Status::Error, &format!("{function}: {sentence}"));
            ptr::null_mut()
        }
        Err(payload) => {
            logger().status(
                Status::Fatal,
                &format!(
                    "{function} panicked ({}).",
                    panic_message(payload.as_ref()).replace(". ", "; ")
                ),
            );
            ptr::null_mut()
        }
    }
}

/// A Model Exchange instance of the model whose token is `instantiationToken`;
/// NULL on failure, after logging why.
///
/// # Safety
/// Strings are NULL or NUL-terminated; the callback and environment are the importer's.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    unsafe {
        instantiate(
            "fmi3InstantiateModelExchange",
            Interface::ModelExchange,
            instanceName,
            instantiationToken,
            resourcePath,
            loggingOn,
            instanceEnvironment,
            logMessage,
            || Ok(()),
        )
    }
}

/// A Co-Simulation instance; `eventModeUsed` must be false (`hasEventMode="false"`)
/// and no intermediate variables can be required (`providesIntermediateUpdate="false"`).
///
/// # Safety
/// Strings are NULL or NUL-terminated; the callbacks and environment are the importer's.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    _earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let extra = || {
        if eventModeUsed != fmi3False {
            return Err("expected eventModeUsed = false because the FMU has no event mode in Co-Simulation (hasEventMode=\"false\") but it was true.".to_string());
        }
        if nRequiredIntermediateVariables != 0 {
            return Err(format!(
                "expected no required intermediate variables (providesIntermediateUpdate=\"false\") but there were {nRequiredIntermediateVariables}."
            ));
        }
        Ok(())
    };
    unsafe {
        instantiate(
            "fmi3InstantiateCoSimulation",
            Interface::CoSimulation,
            instanceName,
            instantiationToken,
            resourcePath,
            loggingOn,
            instanceEnvironment,
            logMessage,
            extra,
        )
    }
}

/// Not offered (no `<ScheduledExecution>` element): NULL, after logging why.
///
/// # Safety
/// Strings are NULL or NUL-terminated; the callbacks and environment are the importer's.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let name = unsafe { text(instanceName) }.unwrap_or_default();
        let enabled = if loggingOn != fmi3False { log::STATUS } else { 0 };
        Logger::fmi3(logMessage, instanceEnvironment, &name, enabled).status(
            Status::Error,
            "fmi3InstantiateScheduledExecution: Scheduled Execution is not offered (the model description has no <ScheduledExecution> element).",
        );
    }));
    ptr::null_mut()
}

/// Frees an instance (NULL is ignored).
///
/// # Safety
/// `instance` is NULL or live, and dangling afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    let mut free = false;
    unsafe {
        call(instance, Function::FreeInstance, |_| {
            free = true;
            OK
        })
    };
    if free {
        // SAFETY: a live instance (call ran the body) that nothing borrows.
        let comp = unsafe { Box::from_raw(instance.cast::<Component>()) };
        let _ = catch_unwind(AssertUnwindSafe(move || drop(comp)));
    }
}

/// Tolerance, start time [s] and stop time [s]; enters Initialization Mode.
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    unsafe {
        call(instance, Function::EnterInitializationMode, |comp| {
            let tolerance = (toleranceDefined != fmi3False).then_some(tolerance);
            let stop = (stopTimeDefined != fmi3False).then_some(stopTime);
            comp.instance.setup_experiment(tolerance, startTime, stop)?;
            comp.state = State::InitializationMode;
            comp.instance.log.debug(Category::Events, || {
                format!("fmi3EnterInitializationMode: tolerance {tolerance:?}, start {startTime:?} s, stop {stop:?} s.")
            });
            OK
        })
    }
}

/// Checks and applies the parameters and the initial state; Co-Simulation goes on
/// to Step Mode, Model Exchange to Event Mode.
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    unsafe {
        call(instance, Function::ExitInitializationMode, |comp| {
            comp.instance.exit_initialization_mode()?;
            comp.state = match comp.instance.interface {
                Interface::CoSimulation => State::StepMode,
                Interface::ModelExchange => State::EventMode,
            };
            comp.set_since_step = false;
            OK
        })
    }
}

/// Ends the simulation; values stay readable.
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    unsafe {
        call(instance, Function::Terminate, |comp| {
            comp.state = State::Terminated;
            OK
        })
    }
}

/// Back to just instantiated, every variable at its default.
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    unsafe {
        call(instance, Function::Reset, |comp| {
            comp.instance.reset()?;
            comp.state = State::Instantiated;
            comp.set_since_step = false;
            OK
        })
    }
}

// ---------------------------------------------------------------- FMU state

const RESTORABLE: u32 = State::Instantiated as u32
    | State::InitializationMode as u32
    | State::EventMode as u32
    | State::ContinuousTimeMode as u32
    | State::StepMode as u32
    | State::Terminated as u32;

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

/// Saves the instance into `*FMUState` (new if NULL, else overwritten).
///
/// # Safety
/// `instance` is NULL or live; `FMUState` NULL or valid, `*FMUState` NULL or ours.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    unsafe {
        call(instance, Function::GetFMUState, |comp| {
            let slot = non_null(FMUState, "FMUState pointer")?;
            let saved = comp.instance.save(STANDARD, comp.state as u32, comp.set_since_step);
            FmuState::store(slot, comp.instance.guid(), saved)?;
            OK
        })
    }
}

/// Restores a state saved by fmi3GetFMUState or fmi3DeserializeFMUState.
///
/// # Safety
/// `instance` is NULL or live; `FMUState` NULL or ours.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    unsafe {
        call(instance, Function::SetFMUState, |comp| {
            let state =
                FmuState::from_raw(FMUState).ok_or("expected an FMUState of this FMU but it was NULL or foreign.")?;
            if state.guid != comp.instance.guid() {
                return Err(format!(
                    "expected an FMUState of the model with token {} but it is of {}.",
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

/// Frees `*FMUState` and sets it to NULL (NULL is ignored).
///
/// # Safety
/// `instance` is NULL or live; `FMUState` NULL or valid, `*FMUState` NULL or ours.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    unsafe {
        call(instance, Function::FreeFMUState, |_| {
            let slot = non_null(FMUState, "FMUState pointer")?;
            if slot.is_null() {
                return OK;
            }
            FmuState::from_raw(*slot)
                .ok_or("expected *FMUState to be NULL or a state of this FMU but it was neither.")?;
            FmuState::free(*slot);
            *slot = ptr::null_mut();
            OK
        })
    }
}

/// Size [bytes] of the serialized form of `FMUState`.
///
/// # Safety
/// `instance` is NULL or live; `FMUState` NULL or ours; `size` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    unsafe {
        call(instance, Function::SerializedFMUStateSize, |_| {
            let state =
                FmuState::from_raw(FMUState).ok_or("expected an FMUState of this FMU but it was NULL or foreign.")?;
            *non_null(size, "size pointer")? = snapshot::serialize(&state.guid, &state.saved)?.len();
            OK
        })
    }
}

/// Writes the serialized form of `FMUState`; `size` must be what
/// fmi3SerializedFMUStateSize returned.
///
/// # Safety
/// `instance` is NULL or live; `FMUState` NULL or ours; `serializedState` holds `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    unsafe {
        call(instance, Function::SerializeFMUState, |_| {
            let state =
                FmuState::from_raw(FMUState).ok_or("expected an FMUState of this FMU but it was NULL or foreign.")?;
            let bytes = snapshot::serialize(&state.guid, &state.saved)?;
            if size != bytes.len() {
                return Err(format!(
                    "expected size = {} bytes (fmi3SerializedFMUStateSize) but it was {size}.",
                    bytes.len()
                )
                .into());
            }
            output(serializedState, size, "serializedState")?.copy_from_slice(&bytes);
            OK
        })
    }
}

/// Reads a serialized state into `*FMUState` after checking every field of it.
///
/// # Safety
/// `instance` is NULL or live; `serializedState` holds `size` bytes; `FMUState` NULL
/// or valid, `*FMUState` NULL or ours.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    unsafe {
        call(instance, Function::DeserializeFMUState, |comp| {
            let bytes = input(serializedState, size, "serializedState")?;
            let slot = non_null(FMUState, "FMUState pointer")?;
            let saved = snapshot::deserialize(comp.instance.guid(), bytes)?;
            check(comp, &saved)?;
            FmuState::store(slot, comp.instance.guid(), saved)?;
            OK
        })
    }
}

// ---------------------------------------------------------------- derivatives

/// sensitivity = J seed, J the exact Jacobian of the unknowns (state derivatives,
/// outputs, states) with respect to the knowns (states, inputs).
///
/// # Safety
/// `instance` is NULL or live; the arrays hold the given numbers of elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    unsafe {
        call(instance, Function::GetDirectionalDerivative, |comp| {
            partial(
                comp,
                unknowns,
                nUnknowns,
                knowns,
                nKnowns,
                seed,
                nSeed,
                sensitivity,
                nSensitivity,
                false,
            )
        })
    }
}

/// sensitivity = J^T seed (the adjoint), J as for fmi3GetDirectionalDerivative.
///
/// # Safety
/// `instance` is NULL or live; the arrays hold the given numbers of elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    unsafe {
        call(instance, Function::GetAdjointDerivative, |comp| {
            partial(
                comp,
                unknowns,
                nUnknowns,
                knowns,
                nKnowns,
                seed,
                nSeed,
                sensitivity,
                nSensitivity,
                true,
            )
        })
    }
}

#[allow(clippy::too_many_arguments)]
unsafe fn partial(
    comp: &mut Component,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize,
    adjoint: bool,
) -> crate::status::Outcome {
    let (seed_len, out_len) = if adjoint {
        (n_unknowns, n_knowns)
    } else {
        (n_knowns, n_unknowns)
    };
    if n_seed != seed_len || n_sensitivity != out_len {
        return Err(format!(
            "expected nSeed = {seed_len} and nSensitivity = {out_len} but they were {n_seed} and {n_sensitivity}."
        )
        .into());
    }
    unsafe {
        let unknowns = input(unknowns, n_unknowns, "unknowns")?;
        let knowns = input(knowns, n_knowns, "knowns")?;
        let seed = input(seed, n_seed, "seed")?;
        let out = output(sensitivity, n_sensitivity, "sensitivity")?;
        comp.instance
            .partial_derivatives(unknowns, knowns, seed, out, adjoint)?;
    }
    OK
}

/// How many knowns `valueReference` depends on: every state and input, for an
/// output, a state or a state derivative (the XML gives no `dependencies`, which
/// means exactly that).
///
/// # Safety
/// `instance` is NULL or live; `nDependencies` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    unsafe {
        call(instance, Function::GetNumberOfVariableDependencies, |comp| {
            let n = non_null(nDependencies, "nDependencies pointer")?;
            *n = knowns_of(comp, valueReference)?.len();
            OK
        })
    }
}

/// The knowns `dependent` depends on (every state and input), each `fmi3Dependent`.
///
/// # Safety
/// `instance` is NULL or live; the arrays hold `nDependencies` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    unsafe {
        call(instance, Function::GetVariableDependencies, |comp| {
            let knowns = knowns_of(comp, dependent)?;
            if nDependencies != knowns.len() {
                return Err(format!(
                    "expected nDependencies = {} (fmi3GetNumberOfVariableDependencies) but it was {nDependencies}.",
                    knowns.len()
                )
                .into());
            }
            let e1 = output(elementIndicesOfDependent, nDependencies, "elementIndicesOfDependent")?;
            let ind = output(independents, nDependencies, "independents")?;
            let e2 = output(
                elementIndicesOfIndependents,
                nDependencies,
                "elementIndicesOfIndependents",
            )?;
            let kinds = output(dependencyKinds, nDependencies, "dependencyKinds")?;
            for (k, vr) in knowns.iter().enumerate() {
                (e1[k], ind[k], e2[k], kinds[k]) = (0, *vr, 0, 5);
            }
            OK
        })
    }
}

fn knowns_of(comp: &Component, vr: fmi3ValueReference) -> Result<Vec<u32>, String> {
    let l = comp.instance.layout();
    let slot = l
        .slot(vr)
        .ok_or_else(|| format!("expected a value reference below {} but it was {vr}.", l.count()))?;
    if !matches!(slot, Slot::Output(_) | Slot::State(_) | Slot::Derivative(_)) {
        return Err(format!(
            "expected an output, a state or a state derivative but {} (vr {vr}) is {}.",
            l.name(slot),
            slot.kind_name()
        ));
    }
    let d = l.description;
    Ok((0..d.states.len())
        .map(|i| l.vr(Slot::State(i)))
        .chain((0..d.inputs.len()).map(|i| l.vr(Slot::Input(i))))
        .collect())
}

/// There are no structural parameters, so there is nothing to configure.
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    unsafe {
        call(instance, Function::EnterConfigurationMode, |_| {
            Err("there are no structural parameters to configure.".into())
        })
    }
}

/// Never legal: Configuration Mode is never entered.
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    unsafe {
        call(instance, Function::ExitConfigurationMode, |_| {
            Err("Configuration Mode is never entered.".into())
        })
    }
}
