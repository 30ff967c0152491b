//! The FMI 3.0 functions every interface has: inquiry, logging, instantiation,
//! lifecycle, FMU state, partial derivatives and dependencies, configuration.

#![allow(non_snake_case)]

use std::ffi::c_char;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use super::legality::{Function, State};
use super::model_description::is_known;
use super::shell::{Component, Fmi3};
use super::types::*;
use crate::ffi::{category_mask, non_null, output, text};
use crate::interface::Interface;
use crate::log::{self, Logger};
use crate::resources;
use crate::standard::shell::{call, free, instance_name, instantiate, model_of, new_instance};
use crate::standard::{layout as layout_of, lifecycle, solver};
use crate::status::{OK, Status};
use crate::variables::{Layout, Slot};

/// The value-reference layout of a model in FMI 3.0 (with `time` last).
pub fn layout(d: &'static attitude::ModelDescription) -> Layout {
    layout_of::<Fmi3>(d)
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

/// The logger of an instance: the status categories are on if `loggingOn` is.
fn logger(
    log_message: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
    name: &str,
    logging_on: fmi3Boolean,
) -> Logger {
    let enabled = if logging_on != fmi3False { log::STATUS } else { 0 };
    Logger::fmi3(log_message, environment, name, enabled)
}

/// What the three instantiation functions share. `extra` is the interface's own
/// argument check.
#[allow(clippy::too_many_arguments)] // the standard's own arguments, passed on as it names them
unsafe fn instantiate3(
    function: &'static str,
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
    let logger = || logger(logMessage, instanceEnvironment, &name, loggingOn);
    instantiate::<Fmi3>(function, logger, || {
        instance_name(&name)?;
        let model = model_of("instantiationToken", unsafe { text(instantiationToken) })?;
        extra()?;
        let resources = resources::from_fmi3_path(unsafe { text(resourcePath) }.as_deref());
        new_instance::<Fmi3>(model, interface, logger(), resources)
    })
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
        instantiate3(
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
            return Err("expected eventModeUsed = false because the FMU has no event mode in Co-Simulation (hasEventMode=\"false\") but it was true".to_string());
        }
        if nRequiredIntermediateVariables != 0 {
            return Err(format!(
                "expected no required intermediate variables (providesIntermediateUpdate=\"false\") but there were {nRequiredIntermediateVariables}"
            ));
        }
        Ok(())
    };
    unsafe {
        instantiate3(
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
        logger(logMessage, instanceEnvironment, &name, loggingOn).status(
            Status::Error,
            "fmi3InstantiateScheduledExecution: Scheduled Execution is not offered (the model description has no <ScheduledExecution> element)",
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
    unsafe { free(instance, Function::FreeInstance) }
}

/// Tolerance, start time \[s\] and stop time \[s\]; enters Initialization Mode.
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
    let tolerance = (toleranceDefined != fmi3False, tolerance);
    let stop = (stopTimeDefined != fmi3False, stopTime);
    unsafe {
        call(instance, Function::EnterInitializationMode, |comp| {
            lifecycle::setup_experiment(comp, tolerance, startTime, stop)?;
            comp.enter(State::InitializationMode)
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
        call(
            instance,
            Function::ExitInitializationMode,
            lifecycle::exit_initialization_mode,
        )
    }
}

/// Ends the simulation; values stay readable.
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    unsafe { call(instance, Function::Terminate, |comp| comp.enter(State::Terminated)) }
}

/// Back to just instantiated, every variable at its default.
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    unsafe { call(instance, Function::Reset, lifecycle::reset) }
}

// ---------------------------------------------------------------- FMU state

crate::fmu_state_functions! {
    fmi3Instance => fmi3Status, fmi3Byte;
    fmi3GetFMUState = Function::GetFMUState, fmi3SetFMUState = Function::SetFMUState,
    fmi3FreeFMUState = Function::FreeFMUState, fmi3SerializedFMUStateSize = Function::SerializedFMUStateSize,
    fmi3SerializeFMUState = Function::SerializeFMUState, fmi3DeserializeFMUState = Function::DeserializeFMUState,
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
    let (unknowns, knowns) = ((unknowns, nUnknowns, "unknowns"), (knowns, nKnowns, "knowns"));
    let (seed, sensitivity) = ((seed, nSeed, "seed"), (sensitivity, nSensitivity, "sensitivity"));
    unsafe {
        call(instance, Function::GetDirectionalDerivative, |comp| {
            solver::partial_derivatives(comp, unknowns, knowns, seed, sensitivity, false)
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
    let (unknowns, knowns) = ((unknowns, nUnknowns, "unknowns"), (knowns, nKnowns, "knowns"));
    let (seed, sensitivity) = ((seed, nSeed, "seed"), (sensitivity, nSensitivity, "sensitivity"));
    unsafe {
        call(instance, Function::GetAdjointDerivative, |comp| {
            solver::partial_derivatives(comp, unknowns, knowns, seed, sensitivity, true)
        })
    }
}

/// How many knowns `valueReference` (an output, a state or a state derivative)
/// depends on: those its `<ModelStructure>` entry lists (none for a state).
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

/// The knowns `dependent` depends on, as its `<ModelStructure>` entry lists them,
/// each `fmi3Dependent`.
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
                    "expected nDependencies = {} (fmi3GetNumberOfVariableDependencies) but it was {nDependencies}",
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
        .ok_or_else(|| format!("expected a value reference below {} but it was {vr}", l.count()))?;
    if !matches!(slot, Slot::Output(_) | Slot::State(_) | Slot::Derivative(_)) {
        return Err(format!(
            "expected an output, a state or a state derivative but {} (vr {vr}) is {}",
            l.name(slot),
            slot.kind_name()
        ));
    }
    let knowns = crate::dependencies::of_model(l.description).of(slot);
    Ok(knowns.iter().filter(|s| is_known(**s)).map(|s| l.vr(*s)).collect())
}

/// There are no structural parameters, so there is nothing to configure.
///
/// # Safety
/// `instance` is NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    unsafe {
        call(instance, Function::EnterConfigurationMode, |_| {
            Err("there are no structural parameters to configure".into())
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
            Err("Configuration Mode is never entered".into())
        })
    }
}
