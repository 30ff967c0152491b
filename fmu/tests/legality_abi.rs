//! Every function of both standards called in every state an importer can reach,
//! through the exported C functions, against the status the standard's state
//! machine expects: where the legality table (`fmi2/legality.rs`, `fmi3/legality.rs`)
//! forbids the call, Error with the one sentence "... is not allowed in state ...";
//! where it allows it, the function's own status (OK, or the Discard / Error of an
//! unsupported capability, with another sentence), never the legality refusal.
//!
//! Each call gets a fresh instance driven into the state by the standard's own
//! calls, and valid arguments (empty requests where a function takes arrays), so the
//! only thing that can refuse it is the state. The states no call sequence reaches
//! (an asynchronous step in progress or cancelled, configuration modes, a panic) are
//! covered by the tables' unit tests.

mod common;

use std::ffi::{CString, c_char, c_void};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

use attitude_fmu::fmi2::co_simulation::*;
use attitude_fmu::fmi2::common::*;
use attitude_fmu::fmi2::legality::{self as l2, Function as F2, State as S2};
use attitude_fmu::fmi2::model_exchange::*;
use attitude_fmu::fmi3::clocks::*;
use attitude_fmu::fmi3::co_simulation::*;
use attitude_fmu::fmi3::common::*;
use attitude_fmu::fmi3::legality::{self as l3, Function as F3, State as S3};
use attitude_fmu::fmi3::model_exchange::*;
use attitude_fmu::fmi3::types::*;
use attitude_fmu::fmi3::values::*;
use attitude_fmu::interface::Interface;
use common::*;

const MODEL_INDEX: usize = 0;

fn entry() -> &'static attitude::models::CatalogEntry {
    attitude_fmu::catalog::get(MODEL_INDEX).unwrap()
}

fn token() -> CString {
    CString::new(attitude_fmu::guid::guid(entry().description)).unwrap()
}

// ------------------------------------------------------------------ FMI 2.0

/// A fresh FMI 2.0 instance driven into `state`; None if no call sequence reaches it.
fn fmi2_in(state: S2, interface: Interface, log: &Capture) -> Option<fmi2Component> {
    let kind = if interface == Interface::CoSimulation {
        fmi2CoSimulation
    } else {
        fmi2ModelExchange
    };
    let c = unsafe {
        fmi2Instantiate(
            c"legality".as_ptr(),
            kind,
            token().as_ptr(),
            null(),
            &*log.callbacks,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    let ok = |s: fmi2Status| assert_eq!(s, OK, "driving into {state}: {:?}", log.take());
    unsafe {
        let init = || {
            ok(fmi2SetupExperiment(c, 1, 1e-10, 0.0, 0, 0.0));
            ok(fmi2EnterInitializationMode(c));
        };
        match (state, interface) {
            (S2::Instantiated, _) => {}
            (S2::InitializationMode, _) => init(),
            (S2::StepComplete, Interface::CoSimulation) | (S2::EventMode, Interface::ModelExchange) => {
                init();
                ok(fmi2ExitInitializationMode(c));
            }
            (S2::ContinuousTimeMode, Interface::ModelExchange) => {
                init();
                ok(fmi2ExitInitializationMode(c));
                ok(fmi2EnterContinuousTimeMode(c));
            }
            (S2::StepFailed, Interface::CoSimulation) => {
                init();
                ok(fmi2ExitInitializationMode(c));
                let d = entry().description;
                let l = attitude_fmu::fmi2::common::layout(d);
                let inputs: Vec<u32> = (0..d.inputs.len())
                    .map(|i| l.vr(attitude_fmu::variables::Slot::Input(i)))
                    .collect();
                ok(fmi2SetReal(
                    c,
                    inputs.as_ptr(),
                    inputs.len(),
                    vec![1e308; inputs.len()].as_ptr(),
                ));
                assert_eq!(
                    fmi2DoStep(c, 0.0, 0.01, 1),
                    DISCARD,
                    "an overflowing step is a Discard: {:?}",
                    log.take()
                );
            }
            (S2::Terminated, Interface::CoSimulation) | (S2::Terminated, Interface::ModelExchange) => {
                init();
                ok(fmi2ExitInitializationMode(c));
                ok(fmi2Terminate(c));
            }
            (S2::Error, _) => {
                assert_eq!(fmi2ExitInitializationMode(c), ERROR);
            }
            _ => {
                fmi2FreeInstance(c);
                return None;
            }
        }
    }
    log.take();
    Some(c)
}

/// Calls `f` with valid arguments; returns its status (FreeInstance: OK when freed).
unsafe fn fmi2_call(f: F2, c: fmi2Component, freed: &mut bool) -> fmi2Status {
    let d = entry().description;
    let nx = d.states.len();
    let mut x = vec![0.0; nx];
    let mut flags = [0i32; 2];
    let mut r = 0.0;
    let mut i = 0i32;
    let mut s: fmi2String = null();
    let mut st = OK;
    unsafe {
        match f {
            F2::SetDebugLogging => fmi2SetDebugLogging(c, 0, 0, null()),
            F2::FreeInstance => {
                fmi2FreeInstance(c);
                *freed = true;
                OK
            }
            F2::SetupExperiment => fmi2SetupExperiment(c, 1, 1e-10, 0.0, 0, 0.0),
            F2::EnterInitializationMode => fmi2EnterInitializationMode(c),
            F2::ExitInitializationMode => fmi2ExitInitializationMode(c),
            F2::Terminate => fmi2Terminate(c),
            F2::Reset => fmi2Reset(c),
            F2::GetReal => fmi2GetReal(c, null(), 0, null_mut()),
            F2::GetInteger => fmi2GetInteger(c, null(), 0, null_mut()),
            F2::GetBoolean => fmi2GetBoolean(c, null(), 0, null_mut()),
            F2::GetString => fmi2GetString(c, null(), 0, null_mut()),
            F2::SetReal => fmi2SetReal(c, null(), 0, null()),
            F2::SetInteger => fmi2SetInteger(c, null(), 0, null()),
            F2::SetBoolean => fmi2SetBoolean(c, null(), 0, null()),
            F2::SetString => fmi2SetString(c, null(), 0, null()),
            F2::GetFMUstate => {
                let mut state: fmi2FMUstate = null_mut();
                let status = fmi2GetFMUstate(c, &mut state);
                if !state.is_null() {
                    attitude_fmu::fmu_state::FmuState::free(state);
                }
                status
            }
            F2::SetFMUstate
            | F2::FreeFMUstate
            | F2::SerializedFMUstateSize
            | F2::SerializeFMUstate
            | F2::DeSerializeFMUstate => {
                // Legal in exactly the states fmi2GetFMUstate is, so the state to pass
                // is taken first only where it can be; elsewhere the guard refuses first.
                let mut state: fmi2FMUstate = null_mut();
                let legal = l2::guard(f, instance_interface(c), instance_state(c)).is_ok();
                if legal {
                    assert_eq!(fmi2GetFMUstate(c, &mut state), OK);
                }
                let mut size = 0usize;
                if legal {
                    assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), OK);
                }
                let mut bytes = vec![0u8; size];
                match f {
                    F2::SetFMUstate => fmi2SetFMUstate(c, state),
                    F2::FreeFMUstate => fmi2FreeFMUstate(c, &mut state),
                    F2::SerializedFMUstateSize => fmi2SerializedFMUstateSize(c, state, &mut size),
                    F2::SerializeFMUstate => fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr().cast(), size),
                    _ => {
                        if legal {
                            assert_eq!(fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr().cast(), size), OK);
                        }
                        let mut other: fmi2FMUstate = null_mut();
                        let status = fmi2DeSerializeFMUstate(c, bytes.as_ptr().cast(), size, &mut other);
                        if !other.is_null() {
                            attitude_fmu::fmu_state::FmuState::free(other);
                        }
                        status
                    }
                }
            }
            F2::GetDirectionalDerivative => fmi2GetDirectionalDerivative(c, null(), 0, null(), 0, null(), null_mut()),
            F2::EnterEventMode => fmi2EnterEventMode(c),
            F2::NewDiscreteStates => {
                let mut info = fmi2EventInfo::default();
                fmi2NewDiscreteStates(c, &mut info)
            }
            F2::EnterContinuousTimeMode => fmi2EnterContinuousTimeMode(c),
            F2::CompletedIntegratorStep => fmi2CompletedIntegratorStep(c, 1, &mut flags[0], &mut flags[1]),
            F2::SetTime => fmi2SetTime(c, 0.0),
            F2::SetContinuousStates => {
                let x0 = d.default_state();
                fmi2SetContinuousStates(c, x0.as_ptr(), nx)
            }
            F2::GetEventIndicators => fmi2GetEventIndicators(c, null_mut(), 0),
            F2::GetContinuousStates => fmi2GetContinuousStates(c, x.as_mut_ptr(), nx),
            F2::GetDerivatives => fmi2GetDerivatives(c, x.as_mut_ptr(), nx),
            F2::GetNominalsOfContinuousStates => fmi2GetNominalsOfContinuousStates(c, x.as_mut_ptr(), nx),
            F2::SetRealInputDerivatives => fmi2SetRealInputDerivatives(c, null(), 0, null(), null()),
            F2::GetRealOutputDerivatives => fmi2GetRealOutputDerivatives(c, null(), 0, null(), null_mut()),
            F2::DoStep => fmi2DoStep(c, 0.0, 0.01, 1),
            F2::CancelStep => fmi2CancelStep(c),
            F2::GetStatus => fmi2GetStatus(c, fmi2DoStepStatus, &mut st),
            F2::GetRealStatus => fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &mut r),
            F2::GetIntegerStatus => fmi2GetIntegerStatus(c, fmi2DoStepStatus, &mut i),
            F2::GetBooleanStatus => fmi2GetBooleanStatus(c, fmi2Terminated, &mut i),
            F2::GetStringStatus => fmi2GetStringStatus(c, fmi2PendingStatus, &mut s),
            F2::GetTypesPlatform | F2::GetVersion | F2::Instantiate => unreachable!("no instance argument"),
        }
    }
}

fn instance_state(c: fmi2Component) -> S2 {
    unsafe { &*c.cast::<attitude_fmu::fmi2::shell::Component>() }.state
}

fn instance_interface(c: fmi2Component) -> Interface {
    unsafe { &*c.cast::<attitude_fmu::fmi2::shell::Component>() }
        .instance
        .interface
}

/// The status a legal call returns: OK, except the capabilities not provided.
fn fmi2_legal_status(f: F2) -> fmi2Status {
    match f {
        F2::SetRealInputDerivatives | F2::GetRealOutputDerivatives => ERROR,
        F2::GetStatus | F2::GetIntegerStatus | F2::GetStringStatus => DISCARD,
        _ => OK,
    }
}

#[test]
fn fmi2_every_function_in_every_reachable_state() {
    let mut checked = 0;
    for interface in [Interface::CoSimulation, Interface::ModelExchange] {
        for state in l2::ALL_STATES {
            for row in l2::TABLE
                .iter()
                .filter(|r| !matches!(r.function, F2::GetTypesPlatform | F2::GetVersion | F2::Instantiate))
            {
                let log = Capture::new();
                let Some(c) = fmi2_in(state, interface, &log) else {
                    continue;
                };
                let mut freed = false;
                let status = unsafe { fmi2_call(row.function, c, &mut freed) };
                let records = log.take();
                let what = format!("{} in {state} ({interface:?})", row.name);
                let refusal = records.iter().any(|r| {
                    r.message.contains("is not allowed in state") || r.message.contains("function and this instance is")
                });
                if l2::guard(row.function, interface, state).is_ok() {
                    assert!(!refusal, "{what} is legal but was refused: {records:?}");
                    assert_eq!(status, fmi2_legal_status(row.function), "{what}: {records:?}");
                } else {
                    assert_eq!(status, ERROR, "{what} is illegal: {records:?}");
                    let m = one_error_sentence(&what, &records);
                    assert!(m.starts_with(row.name), "{what}: {m}");
                    assert_eq!(
                        instance_state(c),
                        S2::Error,
                        "{what}: an fmi2Error moves to the error state"
                    );
                }
                if !freed {
                    unsafe { fmi2FreeInstance(c) };
                }
                checked += 1;
            }
        }
    }
    // 41 functions with an instance, in 6 reachable states per interface.
    assert_eq!(checked, 2 * 6 * 41);
}

// ------------------------------------------------------------------ FMI 3.0

static LOG3: Mutex<Vec<(i32, String, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn logger3(env: *mut c_void, status: fmi3Status, category: *const c_char, message: *const c_char) {
    assert_eq!(
        env as usize, 0x5eed,
        "the instance environment is passed back unchanged"
    );
    let text = |p: *const c_char| unsafe { std::ffi::CStr::from_ptr(p) }.to_string_lossy().into_owned();
    LOG3.lock()
        .unwrap()
        .push((status as i32, text(category), text(message)));
}

fn take3() -> Vec<(i32, String, String)> {
    std::mem::take(&mut *LOG3.lock().unwrap())
}

fn fmi3_instantiate(interface: Interface) -> fmi3Instance {
    let env = 0x5eed as *mut c_void;
    let t = token();
    unsafe {
        match interface {
            Interface::CoSimulation => fmi3InstantiateCoSimulation(
                c"legality".as_ptr(),
                t.as_ptr(),
                null(),
                0,
                1,
                0,
                0,
                null(),
                0,
                env,
                Some(logger3),
                None,
            ),
            Interface::ModelExchange => {
                fmi3InstantiateModelExchange(c"legality".as_ptr(), t.as_ptr(), null(), 0, 1, env, Some(logger3))
            }
        }
    }
}

/// A fresh FMI 3.0 instance driven into `state`; None if no call sequence reaches it.
fn fmi3_in(state: S3, interface: Interface) -> Option<fmi3Instance> {
    let c = fmi3_instantiate(interface);
    assert!(!c.is_null(), "{:?}", take3());
    let ok = |s: fmi3Status| assert_eq!(s, fmi3Status::fmi3OK, "driving into {state}: {:?}", take3());
    unsafe {
        let init = || ok(fmi3EnterInitializationMode(c, 1, 1e-10, 0.0, 0, 0.0));
        match (state, interface) {
            (S3::Instantiated, _) => {}
            (S3::InitializationMode, _) => init(),
            (S3::StepMode, Interface::CoSimulation) | (S3::EventMode, Interface::ModelExchange) => {
                init();
                ok(fmi3ExitInitializationMode(c));
            }
            (S3::ContinuousTimeMode, Interface::ModelExchange) => {
                init();
                ok(fmi3ExitInitializationMode(c));
                ok(fmi3EnterContinuousTimeMode(c));
            }
            (S3::Terminated, _) => {
                init();
                ok(fmi3ExitInitializationMode(c));
                ok(fmi3Terminate(c));
            }
            _ => {
                fmi3FreeInstance(c);
                return None;
            }
        }
    }
    take3();
    Some(c)
}

fn state3(c: fmi3Instance) -> S3 {
    unsafe { &*c.cast::<attitude_fmu::fmi3::shell::Component>() }.state
}

unsafe fn fmi3_call(f: F3, c: fmi3Instance, freed: &mut bool) -> fmi3Status {
    let d = entry().description;
    let nx = d.states.len();
    let mut x = vec![0.0; nx];
    let mut b = [0u8; 5];
    let mut r = 0.0;
    let mut n = 0usize;
    let output_vr = attitude_fmu::fmi3::common::layout(d).vr(attitude_fmu::variables::Slot::Output(0));
    let interface = unsafe { &*c.cast::<attitude_fmu::fmi3::shell::Component>() }
        .instance
        .interface;
    let legal = l3::guard(f, interface, state3(c)).is_ok();
    unsafe {
        match f {
            F3::SetDebugLogging => fmi3SetDebugLogging(c, 1, 0, null()),
            F3::FreeInstance => {
                fmi3FreeInstance(c);
                *freed = true;
                fmi3Status::fmi3OK
            }
            F3::EnterInitializationMode => fmi3EnterInitializationMode(c, 1, 1e-10, 0.0, 0, 0.0),
            F3::ExitInitializationMode => fmi3ExitInitializationMode(c),
            F3::EnterEventMode => fmi3EnterEventMode(c),
            F3::Terminate => fmi3Terminate(c),
            F3::Reset => fmi3Reset(c),
            F3::GetFloat32 => fmi3GetFloat32(c, null(), 0, null_mut(), 0),
            F3::GetFloat64 => fmi3GetFloat64(c, null(), 0, null_mut(), 0),
            F3::GetInt8 => fmi3GetInt8(c, null(), 0, null_mut(), 0),
            F3::GetUInt8 => fmi3GetUInt8(c, null(), 0, null_mut(), 0),
            F3::GetInt16 => fmi3GetInt16(c, null(), 0, null_mut(), 0),
            F3::GetUInt16 => fmi3GetUInt16(c, null(), 0, null_mut(), 0),
            F3::GetInt32 => fmi3GetInt32(c, null(), 0, null_mut(), 0),
            F3::GetUInt32 => fmi3GetUInt32(c, null(), 0, null_mut(), 0),
            F3::GetInt64 => fmi3GetInt64(c, null(), 0, null_mut(), 0),
            F3::GetUInt64 => fmi3GetUInt64(c, null(), 0, null_mut(), 0),
            F3::GetBoolean => fmi3GetBoolean(c, null(), 0, null_mut(), 0),
            F3::GetString => fmi3GetString(c, null(), 0, null_mut(), 0),
            F3::GetBinary => fmi3GetBinary(c, null(), 0, null_mut(), null_mut(), 0),
            F3::GetClock => fmi3GetClock(c, null(), 0, null_mut()),
            F3::SetFloat32 => fmi3SetFloat32(c, null(), 0, null(), 0),
            F3::SetFloat64 => fmi3SetFloat64(c, null(), 0, null(), 0),
            F3::SetInt8 => fmi3SetInt8(c, null(), 0, null(), 0),
            F3::SetUInt8 => fmi3SetUInt8(c, null(), 0, null(), 0),
            F3::SetInt16 => fmi3SetInt16(c, null(), 0, null(), 0),
            F3::SetUInt16 => fmi3SetUInt16(c, null(), 0, null(), 0),
            F3::SetInt32 => fmi3SetInt32(c, null(), 0, null(), 0),
            F3::SetUInt32 => fmi3SetUInt32(c, null(), 0, null(), 0),
            F3::SetInt64 => fmi3SetInt64(c, null(), 0, null(), 0),
            F3::SetUInt64 => fmi3SetUInt64(c, null(), 0, null(), 0),
            F3::SetBoolean => fmi3SetBoolean(c, null(), 0, null(), 0),
            F3::SetString => fmi3SetString(c, null(), 0, null(), 0),
            F3::SetBinary => fmi3SetBinary(c, null(), 0, null(), null(), 0),
            F3::SetClock => fmi3SetClock(c, null(), 0, null()),
            F3::GetNumberOfVariableDependencies => fmi3GetNumberOfVariableDependencies(c, output_vr, &mut n),
            F3::GetVariableDependencies => {
                if legal {
                    assert_eq!(
                        fmi3GetNumberOfVariableDependencies(c, output_vr, &mut n),
                        fmi3Status::fmi3OK
                    );
                }
                let (mut e1, mut ind, mut e2, mut k) = (vec![0usize; n], vec![0u32; n], vec![0usize; n], vec![0i32; n]);
                fmi3GetVariableDependencies(
                    c,
                    output_vr,
                    e1.as_mut_ptr(),
                    ind.as_mut_ptr(),
                    e2.as_mut_ptr(),
                    k.as_mut_ptr(),
                    n,
                )
            }
            F3::GetFMUState => {
                let mut s: fmi3FMUState = null_mut();
                let status = fmi3GetFMUState(c, &mut s);
                if !s.is_null() {
                    attitude_fmu::fmu_state::FmuState::free(s);
                }
                status
            }
            F3::SetFMUState
            | F3::FreeFMUState
            | F3::SerializedFMUStateSize
            | F3::SerializeFMUState
            | F3::DeserializeFMUState => {
                let mut s: fmi3FMUState = null_mut();
                let mut size = 0usize;
                if legal {
                    assert_eq!(fmi3GetFMUState(c, &mut s), fmi3Status::fmi3OK);
                    assert_eq!(fmi3SerializedFMUStateSize(c, s, &mut size), fmi3Status::fmi3OK);
                }
                let mut bytes = vec![0u8; size];
                match f {
                    F3::SetFMUState => fmi3SetFMUState(c, s),
                    F3::FreeFMUState => fmi3FreeFMUState(c, &mut s),
                    F3::SerializedFMUStateSize => fmi3SerializedFMUStateSize(c, s, &mut size),
                    F3::SerializeFMUState => fmi3SerializeFMUState(c, s, bytes.as_mut_ptr(), size),
                    _ => {
                        if legal {
                            assert_eq!(
                                fmi3SerializeFMUState(c, s, bytes.as_mut_ptr(), size),
                                fmi3Status::fmi3OK
                            );
                        }
                        let mut other: fmi3FMUState = null_mut();
                        let status = fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut other);
                        if !other.is_null() {
                            attitude_fmu::fmu_state::FmuState::free(other);
                        }
                        status
                    }
                }
            }
            F3::GetDirectionalDerivative => {
                fmi3GetDirectionalDerivative(c, null(), 0, null(), 0, null(), 0, null_mut(), 0)
            }
            F3::GetAdjointDerivative => fmi3GetAdjointDerivative(c, null(), 0, null(), 0, null(), 0, null_mut(), 0),
            F3::EnterConfigurationMode => fmi3EnterConfigurationMode(c),
            F3::ExitConfigurationMode => fmi3ExitConfigurationMode(c),
            F3::GetIntervalDecimal => fmi3GetIntervalDecimal(c, null(), 0, null_mut(), null_mut()),
            F3::GetIntervalFraction => fmi3GetIntervalFraction(c, null(), 0, null_mut(), null_mut(), null_mut()),
            F3::GetShiftDecimal => fmi3GetShiftDecimal(c, null(), 0, null_mut()),
            F3::GetShiftFraction => fmi3GetShiftFraction(c, null(), 0, null_mut(), null_mut()),
            F3::SetIntervalDecimal => fmi3SetIntervalDecimal(c, null(), 0, null()),
            F3::SetIntervalFraction => fmi3SetIntervalFraction(c, null(), 0, null(), null()),
            F3::SetShiftDecimal => fmi3SetShiftDecimal(c, null(), 0, null()),
            F3::SetShiftFraction => fmi3SetShiftFraction(c, null(), 0, null(), null()),
            F3::EvaluateDiscreteStates => fmi3EvaluateDiscreteStates(c),
            F3::UpdateDiscreteStates => {
                let [a, bb, cc, dd, e] = &mut b;
                fmi3UpdateDiscreteStates(c, a, bb, cc, dd, e, &mut r)
            }
            F3::EnterContinuousTimeMode => fmi3EnterContinuousTimeMode(c),
            F3::CompletedIntegratorStep => {
                let [a, bb, ..] = &mut b;
                fmi3CompletedIntegratorStep(c, 1, a, bb)
            }
            F3::SetTime => fmi3SetTime(c, 0.0),
            F3::SetContinuousStates => {
                let x0 = d.default_state();
                fmi3SetContinuousStates(c, x0.as_ptr(), nx)
            }
            F3::GetContinuousStateDerivatives => fmi3GetContinuousStateDerivatives(c, x.as_mut_ptr(), nx),
            F3::GetEventIndicators => fmi3GetEventIndicators(c, null_mut(), 0),
            F3::GetContinuousStates => fmi3GetContinuousStates(c, x.as_mut_ptr(), nx),
            F3::GetNominalsOfContinuousStates => fmi3GetNominalsOfContinuousStates(c, x.as_mut_ptr(), nx),
            F3::GetNumberOfEventIndicators => fmi3GetNumberOfEventIndicators(c, &mut n),
            F3::GetNumberOfContinuousStates => fmi3GetNumberOfContinuousStates(c, &mut n),
            F3::EnterStepMode => fmi3EnterStepMode(c),
            F3::GetOutputDerivatives => fmi3GetOutputDerivatives(c, null(), 0, null(), null_mut(), 0),
            F3::DoStep => {
                let [a, bb, cc, ..] = &mut b;
                fmi3DoStep(c, 0.0, 0.01, 1, a, bb, cc, &mut r)
            }
            F3::ActivateModelPartition => fmi3ActivateModelPartition(c, 0, 0.0),
            F3::GetVersion
            | F3::InstantiateModelExchange
            | F3::InstantiateCoSimulation
            | F3::InstantiateScheduledExecution => {
                unreachable!("no instance argument")
            }
        }
    }
}

fn fmi3_legal_status(f: F3) -> fmi3Status {
    match f {
        // No structural parameters: legal in Instantiated, refused for that reason.
        F3::EnterConfigurationMode => fmi3Status::fmi3Error,
        _ => fmi3Status::fmi3OK,
    }
}

#[test]
fn fmi3_every_function_in_every_reachable_state() {
    let mut checked = 0;
    for interface in [Interface::CoSimulation, Interface::ModelExchange] {
        for state in l3::ALL_STATES {
            for row in l3::TABLE.iter().filter(|r| {
                !matches!(
                    r.function,
                    F3::GetVersion
                        | F3::InstantiateModelExchange
                        | F3::InstantiateCoSimulation
                        | F3::InstantiateScheduledExecution
                )
            }) {
                let Some(c) = fmi3_in(state, interface) else { continue };
                let mut freed = false;
                let status = unsafe { fmi3_call(row.function, c, &mut freed) };
                let records = take3();
                let what = format!("{} in {state} ({interface:?})", row.name);
                let refusal = records
                    .iter()
                    .any(|r| r.2.contains("is not allowed in state") || r.2.contains("is never allowed"));
                if l3::guard(row.function, interface, state).is_ok() {
                    assert!(!refusal, "{what} is legal but was refused: {records:?}");
                    assert_eq!(status, fmi3_legal_status(row.function), "{what}: {records:?}");
                } else {
                    assert_eq!(status, fmi3Status::fmi3Error, "{what} is illegal: {records:?}");
                    assert_eq!(records.len(), 1, "{what}: one sentence: {records:?}");
                    assert_eq!((records[0].0, records[0].1.as_str()), (3, "logStatusError"), "{what}");
                    assert!(records[0].2.starts_with(row.name), "{what}: {:?}", records[0]);
                    assert_eq!(state3(c), S3::Terminated, "{what}: an fmi3Error moves to Terminated");
                }
                if !freed {
                    unsafe { fmi3FreeInstance(c) };
                }
                checked += 1;
            }
        }
    }
    // 71 functions with an instance; CS reaches 4 states, ME 5.
    assert_eq!(checked, 9 * 71);
}

// ------------------------------------------------ every Discard, then every Get

/// The value references of every parameter, input and state (values that are always
/// finite, whatever a Discard was about) of `ty`, in one standard's layout.
fn readable(l: &attitude_fmu::variables::Layout, ty: attitude::model::VariableType) -> Vec<u32> {
    use attitude_fmu::variables::Slot;
    l.all()
        .filter(|(_, s)| matches!(s, Slot::Parameter(_) | Slot::Input(_) | Slot::State(_)) && l.ty(*s) == ty)
        .map(|(vr, _)| vr)
        .collect()
}

/// The value references of `kind` slots in a layout.
fn slots(l: &attitude_fmu::variables::Layout, kind: fn(attitude_fmu::variables::Slot) -> bool) -> Vec<u32> {
    l.all().filter(|(_, s)| kind(*s)).map(|(vr, _)| vr).collect()
}

fn is_state(s: attitude_fmu::variables::Slot) -> bool {
    matches!(s, attitude_fmu::variables::Slot::State(_))
}

fn is_input(s: attitude_fmu::variables::Slot) -> bool {
    matches!(s, attitude_fmu::variables::Slot::Input(_))
}

fn is_unknown(s: attitude_fmu::variables::Slot) -> bool {
    use attitude_fmu::variables::Slot;
    matches!(s, Slot::Output(_) | Slot::Derivative(_))
}

fn is_real_unknown(l: &attitude_fmu::variables::Layout) -> impl Fn(&u32) -> bool + '_ {
    move |vr| l.ty(l.slot(*vr).unwrap()) == attitude::model::VariableType::Real
}

/// One way a call of FMI 2.0 returns Discard: its name, the interface and state it
/// starts from, and the call (on an instance in that state) that must return Discard.
type Discard2 = (&'static str, Interface, S2, unsafe fn(fmi2Component));

unsafe fn fmi2_overflowing_step(c: fmi2Component) {
    let l = attitude_fmu::fmi2::common::layout(entry().description);
    let inputs = slots(&l, is_input);
    unsafe {
        assert_eq!(
            fmi2SetReal(c, inputs.as_ptr(), inputs.len(), vec![1e308; inputs.len()].as_ptr()),
            OK
        );
        assert_eq!(fmi2DoStep(c, 0.0, 0.01, 1), DISCARD);
    }
}

/// States so large that the calculated values overflow, then a Get of those.
unsafe fn fmi2_get_of_an_overflow(c: fmi2Component) {
    let l = attitude_fmu::fmi2::common::layout(entry().description);
    let states = slots(&l, is_state);
    let unknowns: Vec<u32> = slots(&l, is_unknown).into_iter().filter(is_real_unknown(&l)).collect();
    let mut v = vec![0.0; unknowns.len()];
    unsafe {
        assert_eq!(
            fmi2SetReal(c, states.as_ptr(), states.len(), vec![1e300; states.len()].as_ptr()),
            OK
        );
        assert_eq!(
            fmi2GetReal(c, unknowns.as_ptr(), unknowns.len(), v.as_mut_ptr()),
            DISCARD
        );
    }
}

unsafe fn fmi2_states_not_finite(c: fmi2Component) {
    let nx = entry().description.states.len();
    assert_eq!(
        unsafe { fmi2SetContinuousStates(c, vec![f64::NAN; nx].as_ptr(), nx) },
        DISCARD
    );
}

/// States so large that the derivatives overflow (set one by one: fmi2SetContinuousStates
/// would refuse them as a whole), then the derivatives.
unsafe fn fmi2_derivatives_overflow(c: fmi2Component) {
    let l = attitude_fmu::fmi2::common::layout(entry().description);
    let states = slots(&l, is_state);
    let mut dx = vec![0.0; states.len()];
    unsafe {
        assert_eq!(
            fmi2SetReal(c, states.as_ptr(), states.len(), vec![1e300; states.len()].as_ptr()),
            OK
        );
        assert_eq!(fmi2GetDerivatives(c, dx.as_mut_ptr(), dx.len()), DISCARD);
    }
}

/// A finite seed so large that the directional derivative overflows.
unsafe fn fmi2_derivative_overflows(c: fmi2Component) {
    let l = attitude_fmu::fmi2::common::layout(entry().description);
    let unknowns: Vec<u32> = slots(&l, is_unknown).into_iter().filter(is_real_unknown(&l)).collect();
    let knowns: Vec<u32> = slots(&l, |s| is_state(s) || is_input(s));
    let seed = vec![f64::MAX; knowns.len()];
    let mut out = vec![0.0; unknowns.len()];
    let status = unsafe {
        fmi2GetDirectionalDerivative(
            c,
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            seed.as_ptr(),
            out.as_mut_ptr(),
        )
    };
    assert_eq!(status, DISCARD);
}

unsafe fn fmi2_status_not_provided(c: fmi2Component) {
    let (mut st, mut r, mut i, mut s) = (OK, 0.0, 0, null());
    unsafe {
        assert_eq!(fmi2GetStatus(c, fmi2DoStepStatus, &mut st), DISCARD);
        assert_eq!(fmi2GetRealStatus(c, fmi2DoStepStatus, &mut r), DISCARD);
        assert_eq!(fmi2GetIntegerStatus(c, fmi2DoStepStatus, &mut i), DISCARD);
        assert_eq!(fmi2GetBooleanStatus(c, fmi2DoStepStatus, &mut i), DISCARD);
        assert_eq!(fmi2GetStringStatus(c, fmi2PendingStatus, &mut s), DISCARD);
    }
}

/// Every FMI 2.0 Get the table allows in `state`, each with a request of every
/// variable of its type that a Discard leaves finite; each must return OK and log
/// nothing. Returns how many were called.
unsafe fn fmi2_every_get(c: fmi2Component, interface: Interface, state: S2, log: &Capture, what: &str) -> usize {
    use attitude::model::VariableType::{Boolean, Integer, Real};
    let l = attitude_fmu::fmi2::common::layout(entry().description);
    let mut called = 0;
    for f in [F2::GetReal, F2::GetInteger, F2::GetBoolean, F2::GetString] {
        if l2::guard(f, interface, state).is_err() {
            continue;
        }
        let status = unsafe {
            match f {
                F2::GetReal => {
                    let vrs = readable(&l, Real);
                    fmi2GetReal(c, vrs.as_ptr(), vrs.len(), vec![0.0; vrs.len()].as_mut_ptr())
                }
                F2::GetInteger => {
                    let vrs = readable(&l, Integer);
                    fmi2GetInteger(c, vrs.as_ptr(), vrs.len(), vec![0; vrs.len()].as_mut_ptr())
                }
                F2::GetBoolean => {
                    let vrs = readable(&l, Boolean);
                    fmi2GetBoolean(c, vrs.as_ptr(), vrs.len(), vec![0; vrs.len()].as_mut_ptr())
                }
                _ => fmi2GetString(c, null(), 0, null_mut()),
            }
        };
        let records = log.take();
        assert_eq!(status, OK, "{what}, then {f:?}: {records:?}");
        assert!(records.is_empty(), "{what}, then {f:?} logs nothing: {records:?}");
        assert_eq!(instance_state(c), state, "{what}, then {f:?} leaves the state");
        called += 1;
    }
    called
}

#[test]
fn fmi2_every_discard_is_followed_by_every_get() {
    use Interface::{CoSimulation as Cs, ModelExchange as Me};
    let discards: [Discard2; 9] = [
        ("an overflowing fmi2DoStep", Cs, S2::StepComplete, fmi2_overflowing_step),
        (
            "fmi2GetReal of an overflow (CS)",
            Cs,
            S2::InitializationMode,
            fmi2_get_of_an_overflow,
        ),
        (
            "fmi2GetReal of an overflow (ME)",
            Me,
            S2::InitializationMode,
            fmi2_get_of_an_overflow,
        ),
        (
            "fmi2SetContinuousStates of NaN",
            Me,
            S2::ContinuousTimeMode,
            fmi2_states_not_finite,
        ),
        (
            "fmi2GetDerivatives of an overflow",
            Me,
            S2::ContinuousTimeMode,
            fmi2_derivatives_overflow,
        ),
        (
            "an overflowing fmi2GetDirectionalDerivative (CS)",
            Cs,
            S2::StepComplete,
            fmi2_derivative_overflows,
        ),
        (
            "an overflowing fmi2GetDirectionalDerivative (ME)",
            Me,
            S2::EventMode,
            fmi2_derivative_overflows,
        ),
        (
            "fmi2Get*Status of what is not provided",
            Cs,
            S2::StepComplete,
            fmi2_status_not_provided,
        ),
        (
            "fmi2Get*Status after a Discarded step",
            Cs,
            S2::StepFailed,
            fmi2_status_not_provided,
        ),
    ];
    let mut gets = 0;
    for (what, interface, start, discard) in discards {
        let log = Capture::new();
        let c = fmi2_in(start, interface, &log).expect("a reachable state");
        unsafe { discard(c) };
        let records = log.take();
        assert!(
            !records.is_empty() && records.iter().all(|r| r.category == "logStatusDiscard"),
            "{what}: each Discard says why, as a Discard: {records:?}"
        );
        // A Discard moves the state machine only where the standard says: a step
        // that was not taken leaves Co-Simulation in stepFailed.
        let state = instance_state(c);
        let expected = if what.contains("fmi2DoStep") {
            S2::StepFailed
        } else {
            start
        };
        assert_eq!(state, expected, "{what}");
        gets += unsafe { fmi2_every_get(c, interface, state, &log, what) };
        unsafe { fmi2FreeInstance(c) };
    }
    // Every discard is followed by the four Gets (each legal in every state a
    // discard leaves).
    assert_eq!(gets, 4 * 9);
}

/// One way a call of FMI 3.0 returns Discard (as [`Discard2`]).
type Discard3 = (&'static str, Interface, S3, unsafe fn(fmi3Instance));

const DISCARD3: fmi3Status = fmi3Status::fmi3Discard;
const OK3: fmi3Status = fmi3Status::fmi3OK;

unsafe fn fmi3_overflowing_step(c: fmi3Instance) {
    let l = attitude_fmu::fmi3::common::layout(entry().description);
    let inputs = slots(&l, is_input);
    let n = inputs.len();
    let (mut a, mut b, mut e, mut last) = (0, 0, 0, 0.0);
    unsafe {
        assert_eq!(fmi3SetFloat64(c, inputs.as_ptr(), n, vec![1e308; n].as_ptr(), n), OK3);
        let status = fmi3DoStep(c, 0.0, 0.01, 1, &mut a, &mut b, &mut e, &mut last);
        assert_eq!(status, DISCARD3);
    }
    assert_eq!(last, 0.0, "the last successful time is the start of the step");
}

unsafe fn fmi3_get_of_an_overflow(c: fmi3Instance) {
    let l = attitude_fmu::fmi3::common::layout(entry().description);
    let states = slots(&l, is_state);
    let unknowns: Vec<u32> = slots(&l, is_unknown).into_iter().filter(is_real_unknown(&l)).collect();
    let (ns, nu) = (states.len(), unknowns.len());
    let mut v = vec![0.0; nu];
    unsafe {
        assert_eq!(
            fmi3SetFloat64(c, states.as_ptr(), ns, vec![1e300; ns].as_ptr(), ns),
            OK3
        );
        assert_eq!(fmi3GetFloat64(c, unknowns.as_ptr(), nu, v.as_mut_ptr(), nu), DISCARD3);
    }
}

unsafe fn fmi3_states_not_finite(c: fmi3Instance) {
    let nx = entry().description.states.len();
    assert_eq!(
        unsafe { fmi3SetContinuousStates(c, vec![f64::NAN; nx].as_ptr(), nx) },
        DISCARD3
    );
}

/// As [`fmi2_derivatives_overflow`].
unsafe fn fmi3_derivatives_overflow(c: fmi3Instance) {
    let l = attitude_fmu::fmi3::common::layout(entry().description);
    let states = slots(&l, is_state);
    let n = states.len();
    let mut dx = vec![0.0; n];
    unsafe {
        assert_eq!(fmi3SetFloat64(c, states.as_ptr(), n, vec![1e300; n].as_ptr(), n), OK3);
        assert_eq!(fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), n), DISCARD3);
    }
}

/// Directional and adjoint derivatives with seeds so large that they overflow.
unsafe fn fmi3_derivatives_of_outputs_overflow(c: fmi3Instance) {
    let l = attitude_fmu::fmi3::common::layout(entry().description);
    let unknowns: Vec<u32> = slots(&l, is_unknown).into_iter().filter(is_real_unknown(&l)).collect();
    let knowns: Vec<u32> = slots(&l, |s| is_state(s) || is_input(s));
    let (nu, nk) = (unknowns.len(), knowns.len());
    let (u, k) = (unknowns.as_ptr(), knowns.as_ptr());
    let (mut out_u, mut out_k) = (vec![0.0; nu], vec![0.0; nk]);
    let (seed_k, seed_u) = (vec![f64::MAX; nk], vec![f64::MAX; nu]);
    unsafe {
        let directional = fmi3GetDirectionalDerivative(c, u, nu, k, nk, seed_k.as_ptr(), nk, out_u.as_mut_ptr(), nu);
        assert_eq!(directional, DISCARD3);
        let adjoint = fmi3GetAdjointDerivative(c, u, nu, k, nk, seed_u.as_ptr(), nu, out_k.as_mut_ptr(), nk);
        assert_eq!(adjoint, DISCARD3);
    }
}

/// Every FMI 3.0 Get the table allows in `state` (as [`fmi2_every_get`]).
unsafe fn fmi3_every_get(c: fmi3Instance, interface: Interface, state: S3, what: &str) -> usize {
    use attitude::model::VariableType::{Boolean, Integer, Real};
    let l = attitude_fmu::fmi3::common::layout(entry().description);
    let mut called = 0;
    let gets = l3::TABLE.iter().filter(|r| {
        matches!(
            r.function,
            F3::GetFloat32
                | F3::GetFloat64
                | F3::GetInt8
                | F3::GetUInt8
                | F3::GetInt16
                | F3::GetUInt16
                | F3::GetInt32
                | F3::GetUInt32
                | F3::GetInt64
                | F3::GetUInt64
                | F3::GetBoolean
                | F3::GetString
                | F3::GetBinary
                | F3::GetClock
        )
    });
    for row in gets {
        if l3::guard(row.function, interface, state).is_err() {
            continue;
        }
        let (f64s, i32s, bools) = (readable(&l, Real), readable(&l, Integer), readable(&l, Boolean));
        let mut real = vec![0.0; f64s.len()];
        let mut int = vec![0i32; i32s.len()];
        let mut boolean = vec![fmi3False; bools.len()];
        let status = unsafe {
            match row.function {
                F3::GetFloat64 => fmi3GetFloat64(c, f64s.as_ptr(), f64s.len(), real.as_mut_ptr(), real.len()),
                F3::GetInt32 => fmi3GetInt32(c, i32s.as_ptr(), i32s.len(), int.as_mut_ptr(), int.len()),
                F3::GetBoolean => fmi3GetBoolean(c, bools.as_ptr(), bools.len(), boolean.as_mut_ptr(), boolean.len()),
                F3::GetFloat32 => fmi3GetFloat32(c, null(), 0, null_mut(), 0),
                F3::GetInt8 => fmi3GetInt8(c, null(), 0, null_mut(), 0),
                F3::GetUInt8 => fmi3GetUInt8(c, null(), 0, null_mut(), 0),
                F3::GetInt16 => fmi3GetInt16(c, null(), 0, null_mut(), 0),
                F3::GetUInt16 => fmi3GetUInt16(c, null(), 0, null_mut(), 0),
                F3::GetUInt32 => fmi3GetUInt32(c, null(), 0, null_mut(), 0),
                F3::GetInt64 => fmi3GetInt64(c, null(), 0, null_mut(), 0),
                F3::GetUInt64 => fmi3GetUInt64(c, null(), 0, null_mut(), 0),
                F3::GetString => fmi3GetString(c, null(), 0, null_mut(), 0),
                F3::GetBinary => fmi3GetBinary(c, null(), 0, null_mut(), null_mut(), 0),
                F3::GetClock => fmi3GetClock(c, null(), 0, null_mut()),
                f => unreachable!("{f:?} is not a Get of variables"),
            }
        };
        let records = take3();
        assert_eq!(status, OK3, "{what}, then {}: {records:?}", row.name);
        assert!(
            records.is_empty(),
            "{what}, then {} logs nothing: {records:?}",
            row.name
        );
        assert_eq!(state3(c), state, "{what}, then {} leaves the state", row.name);
        called += 1;
    }
    called
}

#[test]
fn fmi3_every_discard_is_followed_by_every_get() {
    use Interface::{CoSimulation as Cs, ModelExchange as Me};
    let discards: [Discard3; 7] = [
        ("an overflowing fmi3DoStep", Cs, S3::StepMode, fmi3_overflowing_step),
        (
            "fmi3GetFloat64 of an overflow (CS)",
            Cs,
            S3::InitializationMode,
            fmi3_get_of_an_overflow,
        ),
        (
            "fmi3GetFloat64 of an overflow (ME)",
            Me,
            S3::InitializationMode,
            fmi3_get_of_an_overflow,
        ),
        (
            "fmi3SetContinuousStates of NaN",
            Me,
            S3::ContinuousTimeMode,
            fmi3_states_not_finite,
        ),
        (
            "fmi3GetContinuousStateDerivatives of an overflow",
            Me,
            S3::ContinuousTimeMode,
            fmi3_derivatives_overflow,
        ),
        (
            "overflowing partial derivatives (CS)",
            Cs,
            S3::StepMode,
            fmi3_derivatives_of_outputs_overflow,
        ),
        (
            "overflowing partial derivatives (ME)",
            Me,
            S3::EventMode,
            fmi3_derivatives_of_outputs_overflow,
        ),
    ];
    let mut gets = Vec::new();
    for (what, interface, start, discard) in discards {
        let c = fmi3_in(start, interface).expect("a reachable state");
        unsafe { discard(c) };
        let records = take3();
        assert!(
            !records.is_empty() && records.iter().all(|r| r.1 == "logStatusDiscard"),
            "{what}: each Discard says why, as a Discard: {records:?}"
        );
        // A Discard leaves FMI 3.0 where it was (the step can be retried from there).
        assert_eq!(state3(c), start, "{what}");
        gets.push(unsafe { fmi3_every_get(c, interface, start, what) });
        unsafe { fmi3FreeInstance(c) };
    }
    // The thirteen Gets of variables in every state; fmi3GetClock in Event Mode too.
    assert_eq!(gets, [13, 13, 13, 13, 13, 13, 14]);
}
