//! Which call is legal in which state: the two state-machine tables of FMI 2.0.5
//! (section 3.2.3 for Model Exchange, 4.2.4 for Co-Simulation), held as data.
//!
//! Every state is one bit; each row of [`TABLE`] gives a function's states in Model
//! Exchange and in Co-Simulation (0 where the function belongs to the other
//! interface); one [`guard`] checks it. The per-variable footnotes of the `fmi2Set*`
//! rows are [`may_set`]. Reading a row here and a row of the standard's table side
//! by side is the review; the tests spell every row out state by state.
//!
//! Two rules of the text, not of the table, are kept too: a Get directly after a Set
//! without a DoStep in between is illegal in stepComplete (section 4.2.4), which the
//! instance tracks; and an fmi2Error puts the instance in the error state, fmi2Fatal
//! in the fatal one. Footnote 2 (which variables may be *read* in initialization
//! mode) is not enforced: every value is defined then, and importers such as libcosim
//! read every variable they observe.

#![allow(non_upper_case_globals)]

use std::fmt;

use crate::interface::Interface;
use crate::variables::Slot;

/// A state of the FMI 2.0 state machines (Model Exchange and Co-Simulation together).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum State {
    /// No instance (before fmi2Instantiate, after fmi2FreeInstance).
    StartAndEnd = 1 << 0,
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 1 << 1,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 1 << 2,
    /// Model Exchange: after initialization or fmi2EnterEventMode.
    EventMode = 1 << 3,
    /// Model Exchange: the importer integrates.
    ContinuousTimeMode = 1 << 4,
    /// Co-Simulation: ready for the next fmi2DoStep.
    StepComplete = 1 << 5,
    /// Co-Simulation: an asynchronous step runs (never entered: steps are synchronous).
    StepInProgress = 1 << 6,
    /// Co-Simulation: fmi2DoStep returned fmi2Discard.
    StepFailed = 1 << 7,
    /// Co-Simulation: an asynchronous step was cancelled (never entered).
    StepCanceled = 1 << 8,
    /// After fmi2Terminate.
    Terminated = 1 << 9,
    /// After a call returned fmi2Error.
    Error = 1 << 10,
    /// After a call returned fmi2Fatal (a panic).
    Fatal = 1 << 11,
}

/// Every state, in bit order.
pub const ALL_STATES: [State; 12] = [
    State::StartAndEnd,
    State::Instantiated,
    State::InitializationMode,
    State::EventMode,
    State::ContinuousTimeMode,
    State::StepComplete,
    State::StepInProgress,
    State::StepFailed,
    State::StepCanceled,
    State::Terminated,
    State::Error,
    State::Fatal,
];

/// A set of states.
pub type Mask = u32;

const S: Mask = State::StartAndEnd as Mask;
const I: Mask = State::Instantiated as Mask;
const N: Mask = State::InitializationMode as Mask;
const E: Mask = State::EventMode as Mask;
const C: Mask = State::ContinuousTimeMode as Mask;
const P: Mask = State::StepComplete as Mask;
const G: Mask = State::StepInProgress as Mask;
const F: Mask = State::StepFailed as Mask;
const K: Mask = State::StepCanceled as Mask;
const T: Mask = State::Terminated as Mask;
const X: Mask = State::Error as Mask;

/// The functions of FMI 2.0, in the order of [`TABLE`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(clippy::enum_variant_names)]
pub enum Function {
    GetTypesPlatform,
    GetVersion,
    SetDebugLogging,
    Instantiate,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetEventIndicators,
    GetContinuousStates,
    GetDerivatives,
    GetNominalsOfContinuousStates,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

/// One row of the tables: the states a function is legal in, per interface.
#[derive(Debug, Clone, Copy)]
pub struct Row {
    /// The function.
    pub function: Function,
    /// Its C name.
    pub name: &'static str,
    /// States in Model Exchange (0: not a Model Exchange function).
    pub me: Mask,
    /// States in Co-Simulation (0: not a Co-Simulation function).
    pub cs: Mask,
}

const fn row(function: Function, name: &'static str, me: Mask, cs: Mask) -> Row {
    Row { function, name, me, cs }
}

use Function as Fn;

/// The two tables of the standard, one row per function (x and numbered cells alike).
#[rustfmt::skip]
pub const TABLE: [Row; 44] = [
    row(Fn::GetTypesPlatform,          "fmi2GetTypesPlatform",          S|I|N|E|C|T|X, S|I|N|P|G|F|K|T|X),
    row(Fn::GetVersion,                "fmi2GetVersion",                S|I|N|E|C|T|X, S|I|N|P|G|F|K|T|X),
    row(Fn::SetDebugLogging,           "fmi2SetDebugLogging",           I|N|E|C|T|X,   I|N|P|G|F|K|T|X),
    row(Fn::Instantiate,               "fmi2Instantiate",               S,             S),
    row(Fn::FreeInstance,              "fmi2FreeInstance",              I|N|E|C|T|X,   I|N|P|F|K|T|X),
    row(Fn::SetupExperiment,           "fmi2SetupExperiment",           I,             I),
    row(Fn::EnterInitializationMode,   "fmi2EnterInitializationMode",   I,             I),
    row(Fn::ExitInitializationMode,    "fmi2ExitInitializationMode",    N,             N),
    row(Fn::Terminate,                 "fmi2Terminate",                 E|C,           P|F),
    row(Fn::Reset,                     "fmi2Reset",                     I|N|E|C|T|X,   I|N|P|F|K|T|X),
    row(Fn::GetReal,                   "fmi2GetReal",                   N|E|C|T|X,     N|P|F|K|T|X),
    row(Fn::GetInteger,                "fmi2GetInteger",                N|E|C|T|X,     N|P|F|K|T|X),
    row(Fn::GetBoolean,                "fmi2GetBoolean",                N|E|C|T|X,     N|P|F|K|T|X),
    row(Fn::GetString,                 "fmi2GetString",                 N|E|C|T|X,     N|P|F|K|T|X),
    row(Fn::SetReal,                   "fmi2SetReal",                   I|N|E|C,       I|N|P),
    row(Fn::SetInteger,                "fmi2SetInteger",                I|N|E,         I|N|P),
    row(Fn::SetBoolean,                "fmi2SetBoolean",                I|N|E,         I|N|P),
    row(Fn::SetString,                 "fmi2SetString",                 I|N|E,         I|N|P),
    row(Fn::GetFMUstate,               "fmi2GetFMUstate",               I|N|E|C|T|X,   I|N|P|F|K|T|X),
    row(Fn::SetFMUstate,               "fmi2SetFMUstate",               I|N|E|C|T|X,   I|N|P|F|K|T|X),
    row(Fn::FreeFMUstate,              "fmi2FreeFMUstate",              I|N|E|C|T|X,   I|N|P|F|K|T|X),
    row(Fn::SerializedFMUstateSize,    "fmi2SerializedFMUstateSize",    I|N|E|C|T|X,   I|N|P|F|K|T|X),
    row(Fn::SerializeFMUstate,         "fmi2SerializeFMUstate",         I|N|E|C|T|X,   I|N|P|F|K|T|X),
    row(Fn::DeSerializeFMUstate,       "fmi2DeSerializeFMUstate",       I|N|E|C|T|X,   I|N|P|F|K|T|X),
    row(Fn::GetDirectionalDerivative,  "fmi2GetDirectionalDerivative",  N|E|C|T|X,     N|P|F|K|T|X),
    row(Fn::EnterEventMode,            "fmi2EnterEventMode",            E|C,           0),
    row(Fn::NewDiscreteStates,         "fmi2NewDiscreteStates",         E,             0),
    row(Fn::EnterContinuousTimeMode,   "fmi2EnterContinuousTimeMode",   E,             0),
    row(Fn::CompletedIntegratorStep,   "fmi2CompletedIntegratorStep",   C,             0),
    // Event mode only for a pure discrete-time FMU (footnote 8); these have states.
    row(Fn::SetTime,                   "fmi2SetTime",                   C,             0),
    row(Fn::SetContinuousStates,       "fmi2SetContinuousStates",       C,             0),
    row(Fn::GetEventIndicators,        "fmi2GetEventIndicators",        N|E|C|T|X,     0),
    row(Fn::GetContinuousStates,       "fmi2GetContinuousStates",       N|E|C|T|X,     0),
    row(Fn::GetDerivatives,            "fmi2GetDerivatives",            N|E|C|T|X,     0),
    row(Fn::GetNominalsOfContinuousStates, "fmi2GetNominalsOfContinuousStates", I|N|E|C|T|X, 0),
    row(Fn::SetRealInputDerivatives,   "fmi2SetRealInputDerivatives",   0,             I|N|P),
    row(Fn::GetRealOutputDerivatives,  "fmi2GetRealOutputDerivatives",  0,             P|F|K|T|X),
    row(Fn::DoStep,                    "fmi2DoStep",                    0,             P),
    row(Fn::CancelStep,                "fmi2CancelStep",                0,             G),
    row(Fn::GetStatus,                 "fmi2GetStatus",                 0,             P|G|F|T),
    row(Fn::GetRealStatus,             "fmi2GetRealStatus",             0,             P|G|F|T),
    row(Fn::GetIntegerStatus,          "fmi2GetIntegerStatus",          0,             P|G|F|T),
    row(Fn::GetBooleanStatus,          "fmi2GetBooleanStatus",          0,             P|G|F|T),
    row(Fn::GetStringStatus,           "fmi2GetStringStatus",           0,             P|G|F|T),
];

/// The row of a function.
pub fn row_of(f: Function) -> &'static Row {
    &TABLE[f as usize]
}

/// The states `f` is legal in for an instance of `interface`.
pub fn states(f: Function, interface: Interface) -> Mask {
    let r = row_of(f);
    match interface {
        Interface::ModelExchange => r.me,
        Interface::CoSimulation => r.cs,
    }
}

/// The footnotes of the fmi2Set* rows, by kind of variable: (1) instantiated: initial
/// exact or approx (parameters, states); (3) initialization: initial exact, or
/// inputs; (4) event mode: inputs (no parameter is tunable); (5) continuous-time
/// mode: continuous inputs and continuous-time states; (6) stepComplete: inputs.
pub const fn settable_in(slot: Slot) -> Mask {
    match slot {
        Slot::Parameter(_) => I | N,
        Slot::State(_) => I | N | C,
        Slot::Input(_) => N | E | C | P,
        Slot::Output(_) | Slot::Derivative(_) | Slot::Time => 0,
    }
}

/// Whether a variable may be set in `state`; the error completes the sentence
/// "X (vr n) is a ... and ". Only continuous (Real) inputs may be set in
/// Continuous-Time Mode; Integer and Boolean inputs are discrete.
pub fn may_set(slot: Slot, continuous: bool, state: State) -> Result<(), String> {
    let allowed = if continuous {
        settable_in(slot)
    } else {
        settable_in(slot) & !C
    };
    if state as Mask & allowed != 0 {
        Ok(())
    } else {
        Err(format!(
            "cannot be set in state {state}; expected {}.",
            describe(allowed)
        ))
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

impl State {
    /// The state whose bit this is, if `bits` is exactly one state.
    pub fn from_bits(bits: u32) -> Option<State> {
        ALL_STATES.iter().copied().find(|s| *s as u32 == bits)
    }
}

/// The states of a mask, as "A, B or C" (or "no state").
pub fn describe(mask: Mask) -> String {
    crate::state_names::describe(&ALL_STATES, |s| s as Mask, mask)
}

/// Checks that `f` may be called in `state` by an instance of `interface`; the
/// error is the sentence to log.
pub fn guard(f: Function, interface: Interface, state: State) -> Result<(), String> {
    let allowed = states(f, interface);
    let name = row_of(f).name;
    if allowed == 0 {
        let other = match interface {
            Interface::ModelExchange => "Co-Simulation",
            Interface::CoSimulation => "Model Exchange",
        };
        return Err(format!(
            "{name} is a {other} function and this instance is {interface:?}."
        ));
    }
    if state as Mask & allowed != 0 {
        Ok(())
    } else {
        Err(format!(
            "{name} is not allowed in state {state}; expected {}.",
            describe(allowed)
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Interface::{CoSimulation as Cs, ModelExchange as Me};
    use State::{
        ContinuousTimeMode as Cont, Error as Err, EventMode as Ev, Fatal as Fat, InitializationMode as Init,
        Instantiated as Inst, StartAndEnd as Start, StepCanceled as Canc, StepComplete as Comp, StepFailed as Fail,
        StepInProgress as Prog, Terminated as Term,
    };

    fn allowed(f: Function, i: Interface) -> Vec<State> {
        ALL_STATES.iter().copied().filter(|s| guard(f, i, *s).is_ok()).collect()
    }

    #[test]
    fn the_table_is_in_function_order_and_names_match() {
        for (k, r) in TABLE.iter().enumerate() {
            assert_eq!(r.function as usize, k, "{}", r.name);
            assert_eq!(r.name, format!("fmi2{:?}", r.function));
            // No row allows the fatal state; the ME and CS masks use their own states.
            assert_eq!((r.me | r.cs) & State::Fatal as Mask, 0, "{}", r.name);
            assert_eq!(r.me & (P | G | F | K), 0, "{}", r.name);
            assert_eq!(r.cs & (E | C), 0, "{}", r.name);
        }
    }

    // The columns of the standard's Model Exchange table, written out state by state.
    #[test]
    fn model_exchange_rows_match_the_standard() {
        let all_but_start = vec![Inst, Init, Ev, Cont, Term, Err];
        assert_eq!(
            allowed(Fn::GetTypesPlatform, Me),
            [Start, Inst, Init, Ev, Cont, Term, Err]
        );
        assert_eq!(allowed(Fn::SetDebugLogging, Me), all_but_start);
        assert_eq!(allowed(Fn::Instantiate, Me), [Start]);
        assert_eq!(allowed(Fn::FreeInstance, Me), all_but_start);
        assert_eq!(allowed(Fn::Reset, Me), all_but_start);
        assert_eq!(allowed(Fn::SetupExperiment, Me), [Inst]);
        assert_eq!(allowed(Fn::EnterInitializationMode, Me), [Inst]);
        assert_eq!(allowed(Fn::ExitInitializationMode, Me), [Init]);
        assert_eq!(allowed(Fn::Terminate, Me), [Ev, Cont]);
        for f in [
            Fn::GetReal,
            Fn::GetInteger,
            Fn::GetBoolean,
            Fn::GetString,
            Fn::GetDirectionalDerivative,
        ] {
            assert_eq!(allowed(f, Me), [Init, Ev, Cont, Term, Err], "{f:?}");
        }
        assert_eq!(allowed(Fn::SetReal, Me), [Inst, Init, Ev, Cont]);
        for f in [Fn::SetInteger, Fn::SetBoolean, Fn::SetString] {
            assert_eq!(allowed(f, Me), [Inst, Init, Ev], "{f:?}");
        }
        for f in [
            Fn::GetFMUstate,
            Fn::SetFMUstate,
            Fn::FreeFMUstate,
            Fn::SerializedFMUstateSize,
            Fn::SerializeFMUstate,
            Fn::DeSerializeFMUstate,
        ] {
            assert_eq!(allowed(f, Me), all_but_start, "{f:?}");
        }
        assert_eq!(allowed(Fn::EnterEventMode, Me), [Ev, Cont]);
        assert_eq!(allowed(Fn::NewDiscreteStates, Me), [Ev]);
        assert_eq!(allowed(Fn::EnterContinuousTimeMode, Me), [Ev]);
        assert_eq!(allowed(Fn::CompletedIntegratorStep, Me), [Cont]);
        assert_eq!(allowed(Fn::SetTime, Me), [Cont]);
        assert_eq!(allowed(Fn::SetContinuousStates, Me), [Cont]);
        for f in [Fn::GetEventIndicators, Fn::GetContinuousStates, Fn::GetDerivatives] {
            assert_eq!(allowed(f, Me), [Init, Ev, Cont, Term, Err], "{f:?}");
        }
        assert_eq!(allowed(Fn::GetNominalsOfContinuousStates, Me), all_but_start);
        for f in [
            Fn::DoStep,
            Fn::CancelStep,
            Fn::GetStatus,
            Fn::SetRealInputDerivatives,
            Fn::GetRealOutputDerivatives,
        ] {
            assert!(allowed(f, Me).is_empty(), "{f:?} is Co-Simulation only");
        }
    }

    // The columns of the standard's Co-Simulation table, written out state by state.
    #[test]
    fn co_simulation_rows_match_the_standard() {
        let alive = vec![Inst, Init, Comp, Fail, Canc, Term, Err];
        assert_eq!(
            allowed(Fn::GetVersion, Cs),
            [Start, Inst, Init, Comp, Prog, Fail, Canc, Term, Err]
        );
        assert_eq!(
            allowed(Fn::SetDebugLogging, Cs),
            [Inst, Init, Comp, Prog, Fail, Canc, Term, Err]
        );
        assert_eq!(allowed(Fn::Instantiate, Cs), [Start]);
        assert_eq!(allowed(Fn::FreeInstance, Cs), alive);
        assert_eq!(allowed(Fn::Reset, Cs), alive);
        assert_eq!(allowed(Fn::SetupExperiment, Cs), [Inst]);
        assert_eq!(allowed(Fn::ExitInitializationMode, Cs), [Init]);
        assert_eq!(allowed(Fn::Terminate, Cs), [Comp, Fail]);
        for f in [
            Fn::GetReal,
            Fn::GetInteger,
            Fn::GetBoolean,
            Fn::GetString,
            Fn::GetDirectionalDerivative,
        ] {
            assert_eq!(allowed(f, Cs), [Init, Comp, Fail, Canc, Term, Err], "{f:?}");
        }
        for f in [
            Fn::SetReal,
            Fn::SetInteger,
            Fn::SetBoolean,
            Fn::SetString,
            Fn::SetRealInputDerivatives,
        ] {
            assert_eq!(allowed(f, Cs), [Inst, Init, Comp], "{f:?}");
        }
        for f in [
            Fn::GetFMUstate,
            Fn::SetFMUstate,
            Fn::FreeFMUstate,
            Fn::SerializedFMUstateSize,
            Fn::SerializeFMUstate,
            Fn::DeSerializeFMUstate,
        ] {
            assert_eq!(allowed(f, Cs), alive, "{f:?}");
        }
        assert_eq!(allowed(Fn::GetRealOutputDerivatives, Cs), [Comp, Fail, Canc, Term, Err]);
        assert_eq!(allowed(Fn::DoStep, Cs), [Comp]);
        assert_eq!(allowed(Fn::CancelStep, Cs), [Prog]);
        for f in [
            Fn::GetStatus,
            Fn::GetRealStatus,
            Fn::GetIntegerStatus,
            Fn::GetBooleanStatus,
            Fn::GetStringStatus,
        ] {
            assert_eq!(allowed(f, Cs), [Comp, Prog, Fail, Term], "{f:?}");
        }
        for f in [
            Fn::EnterEventMode,
            Fn::NewDiscreteStates,
            Fn::SetTime,
            Fn::GetDerivatives,
            Fn::GetNominalsOfContinuousStates,
        ] {
            assert!(allowed(f, Cs).is_empty(), "{f:?} is Model Exchange only");
        }
        assert!(allowed(Fn::Terminate, Cs).iter().all(|s| *s != Fat));
    }

    #[test]
    fn set_footnotes_by_kind_of_variable() {
        let kinds = |s: Slot| {
            ALL_STATES
                .iter()
                .copied()
                .filter(|st| may_set(s, true, *st).is_ok())
                .collect::<Vec<_>>()
        };
        let discrete = |s: Slot| {
            ALL_STATES
                .iter()
                .copied()
                .filter(|st| may_set(s, false, *st).is_ok())
                .collect::<Vec<_>>()
        };
        assert_eq!(kinds(Slot::Parameter(0)), [Inst, Init]);
        assert_eq!(kinds(Slot::State(0)), [Inst, Init, Cont]);
        assert_eq!(kinds(Slot::Input(0)), [Init, Ev, Cont, Comp]);
        assert_eq!(
            discrete(Slot::Input(0)),
            [Init, Ev, Comp],
            "footnote 5: continuous inputs only"
        );
        assert!(kinds(Slot::Output(0)).is_empty() && kinds(Slot::Derivative(0)).is_empty());
        // Every per-variable rule lies inside the SetReal row of its interface.
        for s in [Slot::Parameter(0), Slot::State(0), Slot::Input(0)] {
            assert_eq!(settable_in(s) & !(row_of(Fn::SetReal).me | row_of(Fn::SetReal).cs), 0);
        }
    }

    #[test]
    fn a_refusal_is_one_sentence_with_expected_and_actual() {
        let e = guard(Fn::DoStep, Cs, Inst).unwrap_err();
        assert_eq!(
            e,
            "fmi2DoStep is not allowed in state Instantiated; expected StepComplete."
        );
        let e = guard(Fn::DoStep, Me, Ev).unwrap_err();
        assert_eq!(
            e,
            "fmi2DoStep is a Co-Simulation function and this instance is ModelExchange."
        );
        assert_eq!(State::from_bits(State::Terminated as u32), Some(State::Terminated));
        assert_eq!(State::from_bits(3), None);
    }
}
